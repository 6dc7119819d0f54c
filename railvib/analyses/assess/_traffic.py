"""The trains of an assessment: a timetable by the hour, or DIN 4150-2's day and night counts.

The standards count trains over different periods (DIN 4150-2 06–22/22–06 h, SBR guideline B
07–19/19–23/23–07 h, BS 6472-1 07–23/23–07 h; each criteria file declares its ``[periods]``).
A :class:`Timetable` (the trains in each hour of the day, read from a CSV file with columns
``hour``, 0–23 the hour's start, and ``trains``) gives every standard's period counts by
summing its hours. Without one, ``passages_day``/``passages_night`` are DIN 4150-2's counts
only, and a count that is not given is unknown: :meth:`Traffic.count` returns None, and the
verdict that needs it is not judged (:meth:`Traffic.missing` names the option to give).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from ...base.validate import check_non_negative, check_range
from ...io._csv import data_lines
from ._toml import period_range

__all__ = [
    "MAX_TRAINS_PER_HOUR",
    "Timetable",
    "Traffic",
    "period_trains",
    "read_timetable",
    "traffic",
]

#: Most trains in one hour: one per 30 s cycle of DIN 4150-2 and SBR-B.
MAX_TRAINS_PER_HOUR = 120
#: The option that gives a timetable, and those of DIN 4150-2's counts, as the CLI spells them.
TIMETABLE_OPTION = "--timetable"
DIN_OPTIONS = {"day": "--passages-day", "night": "--passages-night"}


@dataclass(frozen=True, kw_only=True)
class Timetable:
    """Trains per hour of the day: ``trains[h]`` passages in the hour starting at h o'clock."""

    trains: tuple
    source: str = ""

    def __post_init__(self) -> None:
        if len(self.trains) != 24:
            raise ValueError(f"trains must hold 24 hourly counts, got {len(self.trains)}")
        checked = tuple(
            check_range(f"trains[{h}]", n, 0.0, MAX_TRAINS_PER_HOUR)
            for h, n in enumerate(self.trains)
        )
        object.__setattr__(self, "trains", checked)

    def count(self, span: tuple[int, int]) -> float:
        """Trains in the period [start hour, end hour) (over midnight if end < start)."""
        return float(sum(self.trains[h] for h in period_range(span)))

    @property
    def total(self) -> float:
        """Trains in the 24 hours."""
        return float(sum(self.trains))


def read_timetable(path: str | os.PathLike) -> Timetable:
    """A timetable from a CSV file: columns ``hour`` (0–23, the hour's start) and ``trains``.

    An optional header line ``hour,trains``, blank lines and ``#`` comments are allowed; every
    hour 0–23 once; trains a finite number in [0, 120] per hour.

    Raises
    ------
    ValueError
        Naming the file, the line and the value (a missing file, a wrong column count or header,
        an hour not in 0–23 or given twice, a bad count) or the missing hours.
    """
    path = Path(path)
    trains: dict[int, float] = {}
    first = True
    for number, fields in data_lines(path, "timetable"):
        where = f"{path}, line {number}"
        if first and [f.lower() for f in fields] == ["hour", "trains"]:
            first = False
            continue
        first = False
        if len(fields) != 2:
            raise ValueError(f"{where}: expected 2 columns (hour, trains), got {len(fields)}")
        hour = _hour(fields[0], where)
        if hour in trains:
            raise ValueError(f"{where}: hour {hour} is given twice")
        trains[hour] = _trains(fields[1], where)
    missing = [h for h in range(24) if h not in trains]
    if missing:
        raise ValueError(
            f"timetable {str(path)!r} must give every hour 0-23 once; missing: "
            f"{', '.join(map(str, missing))}"
        )
    return Timetable(trains=tuple(trains[h] for h in range(24)), source=str(path))


def _hour(text: str, where: str) -> int:
    if not text.isdigit() or not 0 <= int(text) <= 23:
        raise ValueError(f"{where}, column 1: hour must be an integer in [0, 23], got {text!r}")
    return int(text)


def _trains(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and 0.0 <= value <= MAX_TRAINS_PER_HOUR):
        raise ValueError(
            f"{where}, column 2: trains must be a number in [0, {MAX_TRAINS_PER_HOUR}], "
            f"got {text!r}"
        )
    return value


@dataclass(frozen=True, kw_only=True)
class Traffic:
    """The trains of an assessment: a timetable, or DIN 4150-2's counts (None: not given)."""

    passages_day: float | None = None
    passages_night: float | None = None
    timetable: Timetable | None = None

    def count(self, din: bool, periods: dict, period: str) -> float | None:
        """Trains in ``period`` of a standard whose ``[periods]`` are ``periods``; ``din``: the
        standard is DIN 4150-2, whose counts may be given directly. None: unknown."""
        if self.timetable is not None:
            return self.timetable.count(periods[period])
        if din:
            return self.passages_day if period == "day" else self.passages_night
        return None

    def per_day(self) -> float | None:
        """Trains in 24 hours (None unless a timetable or both DIN counts are given)."""
        if self.timetable is not None:
            return self.timetable.total
        if self.passages_day is None or self.passages_night is None:
            return None
        return self.passages_day + self.passages_night

    def missing(self, din: bool, period: str, hours: str) -> str:
        """What to give for the count of ``period`` (``hours`` as "06-22 h")."""
        if din:
            return f"needs the trains {hours}: give {DIN_OPTIONS[period]} or {TIMETABLE_OPTION}"
        return f"needs the trains {hours}: give {TIMETABLE_OPTION} (trains by the hour)"

    def missing_per_day(self) -> str:
        """What to give for the trains per day."""
        return (
            f"needs the trains per day: give {DIN_OPTIONS['day']} and {DIN_OPTIONS['night']}, "
            f"or {TIMETABLE_OPTION}"
        )

    @property
    def source(self) -> str:
        """Where the counts come from, in words."""
        if self.timetable is not None:
            return f"timetable {self.timetable.source}".strip()
        given = [
            f"{n:g} trains {p}"
            for p, n in (("by day", self.passages_day), ("by night", self.passages_night))
            if n is not None
        ]
        return "DIN 4150-2 counts: " + ", ".join(given) if given else "no traffic counts given"


def traffic(
    passages_day: object = None, passages_night: object = None, timetable: object = None
) -> Traffic:
    """Check and combine the traffic arguments of an assessment.

    Parameters
    ----------
    passages_day, passages_night : float, optional
        DIN 4150-2's trains 06–22 h and 22–06 h, >= 0; None: not given.
    timetable : Timetable, str or os.PathLike, optional
        Trains by the hour (a :class:`Timetable` or a CSV file, :func:`read_timetable`); then
        ``passages_day``/``passages_night`` must not be given.
    """
    if timetable is not None:
        if passages_day is not None or passages_night is not None:
            raise ValueError(
                "give either a timetable (--timetable) or the DIN 4150-2 counts "
                "(--passages-day/--passages-night), not both: the timetable gives every period"
            )
        if not isinstance(timetable, Timetable):
            timetable = read_timetable(timetable)
        return Traffic(timetable=timetable)
    counts = {}
    for name, value in (("passages_day", passages_day), ("passages_night", passages_night)):
        counts[name] = None if value is None else check_non_negative(name, value)
    return Traffic(**counts)


def period_trains(flow: Traffic, criteria: dict) -> dict:
    """The trains of every standard's periods (None: not given) and per day.

    ``criteria`` holds the loaded ``din4150_2``, ``sbr_b`` and ``bs6472_1`` sets (their
    ``periods``); the result is ``{"DIN 4150-2": {"day": n, "night": n}, "SBR-B": {...},
    "BS 6472-1": {...}, "per_day": n}``.
    """
    din, sbr, bs = criteria["din4150_2"], criteria["sbr_b"], criteria["bs6472_1"]
    return {
        "DIN 4150-2": {p: flow.count(True, din.periods, p) for p in din.periods},
        "SBR-B": {p: flow.count(False, sbr.periods, p) for p in sbr.periods},
        "BS 6472-1": {p: flow.count(False, bs.periods, p) for p in bs.periods},
        "per_day": flow.per_day(),
    }
