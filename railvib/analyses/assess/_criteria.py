"""Guide values of the standards, from ``models/criteria/*.toml``; each value names its source.

Five sets: ``din4150_2`` (DIN 4150-2 A_u, A_o, A_r by table, area class and day/night),
``fta_2018`` (FTA VdB criteria by land-use category and event frequency), ``ns8176``
(NS 8176 classes A-D of v_w,95), ``sbr_b`` (SBR guideline B A1, A2, A3 by building function,
situation and day/evening/night) and ``bs6472_1`` (BS 6472-1 VDV ranges of adverse comment by
period and building type). The files document their sources; this module checks their structure
and values once, with messages that name the file, the key and the value. The SBR and BS sets
are built by :mod:`._criteria_sbr_bs6472`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ...io.models import _display, _parse, models_directory
from ._criteria_sbr_bs6472 import bs6472, sbr
from ._toml import number as _number
from ._toml import ordered_triple, period_hours, periods_table
from ._toml import table as _table

__all__ = ["DinCriteria", "FtaCriteria", "GuideValues", "NsCriteria", "load_criteria"]

PERIODS = ("day", "night")
#: The criteria sets of ``models/criteria``.
CRITERIA = ("din4150_2", "fta_2018", "ns8176", "sbr_b", "bs6472_1")


@dataclass(frozen=True, kw_only=True)
class GuideValues:
    """DIN 4150-2 guide values of one area class and period (dimensionless KB)."""

    A_u: float
    A_o: float
    A_r: float


@dataclass(frozen=True, kw_only=True)
class DinCriteria:
    """DIN 4150-2 guide values: ``tables[table][area][period]`` and the evaluation settings."""

    tables: dict
    areas: dict
    day_hours: float
    night_hours: float
    cycle: float
    zero_threshold: float
    periods: dict = field(default_factory=dict)
    sources: dict = field(default_factory=dict)
    path: str = ""

    def guide(self, table: str, area: str, period: str) -> GuideValues:
        """The guide values of ``table`` (e.g. "rail"), ``area`` and ``period`` ("day"/"night")."""
        if table not in self.tables:
            raise ValueError(f"table must be one of {', '.join(self.tables)}, got {table!r}")
        if area not in self.tables[table]:
            raise ValueError(f"area must be one of {', '.join(self.areas)}, got {area!r}")
        if period not in PERIODS:
            raise ValueError(f"period must be 'day' or 'night', got {period!r}")
        return self.tables[table][area][period]

    def hours(self, period: str) -> float:
        """Evaluation time T_r of the period, h."""
        return self.day_hours if period == "day" else self.night_hours


@dataclass(frozen=True, kw_only=True)
class FtaCriteria:
    """FTA criteria ``categories[c][frequency]`` in VdB and the event-frequency boundaries."""

    categories: dict
    frequent_above: float
    infrequent_below: float
    reference_velocity: float
    sources: dict = field(default_factory=dict)
    path: str = ""
    noise: dict = field(default_factory=dict)

    def frequency(self, events_per_day: float) -> str:
        """ "frequent" (> frequent_above), "infrequent" (< infrequent_below) or "occasional"."""
        if events_per_day > self.frequent_above:
            return "frequent"
        if events_per_day < self.infrequent_below:
            return "infrequent"
        return "occasional"

    def criterion(self, category: int, events_per_day: float) -> tuple[str, float]:
        """(event frequency, criterion in VdB) for land-use ``category`` and events per day."""
        if category not in self.categories:
            raise ValueError(
                f"fta_category must be one of {', '.join(map(str, self.categories))}, "
                f"got {category!r}"
            )
        label = self.frequency(events_per_day)
        return label, self.categories[category][label]

    def noise_criterion(self, category: int, events_per_day: float) -> tuple[str, float | None]:
        """(event frequency, ground-borne noise criterion in dB(A), or None where the category
        has none) for land-use ``category`` and events per day."""
        label, _ = self.criterion(category, events_per_day)
        return label, self.noise.get(category, {}).get(label)


@dataclass(frozen=True, kw_only=True)
class NsCriteria:
    """NS 8176 class limits of v_w,95 (m/s, ascending A-D) and the statistics settings."""

    classes: dict
    factor: float
    min_passages: int
    sources: dict = field(default_factory=dict)
    path: str = ""

    def classify(self, v_w95: float) -> str:
        """The best class whose limit v_w,95 does not exceed, or "worse than D"."""
        for name, limit in self.classes.items():
            if v_w95 <= limit:
                return name
        return f"worse than {list(self.classes)[-1]}"

    def limit(self, name: str) -> float:
        """The v_w,95 limit of class ``name``, m/s."""
        if name not in self.classes:
            raise ValueError(f"ns_class must be one of {', '.join(self.classes)}, got {name!r}")
        return self.classes[name]


_CACHE: dict[tuple[str, bytes], object] = {}


def criteria_directory() -> Path:
    """``models/criteria`` of :func:`railvib.io.models.models_directory`."""
    return models_directory() / "criteria"


def load_criteria(name: str):
    """Read the criteria set ``name`` (one of :data:`CRITERIA`).

    Returns
    -------
    DinCriteria, FtaCriteria, NsCriteria, SbrCriteria or BsCriteria

    Raises
    ------
    ValueError
        If the name is unknown or the file is malformed (the message names file, key, value).
    """
    builders = {
        "din4150_2": _din,
        "fta_2018": _fta,
        "ns8176": _ns,
        "sbr_b": sbr,
        "bs6472_1": bs6472,
    }
    if name not in builders:
        raise ValueError(f"criteria must be one of {', '.join(builders)}, got {name!r}")
    path = criteria_directory() / f"{name}.toml"
    try:
        data = path.read_bytes()
    except OSError:
        raise ValueError(f"criteria file not found: {_display(path)}") from None
    key = (str(path), data)
    if key not in _CACHE:
        _CACHE[key] = builders[name](_parse(data, path), path)
    return _CACHE[key]


def _din(data: dict, path: Path) -> DinCriteria:
    evaluation = _table(data, "evaluation", path)
    areas = _table(data, "areas", path)
    tables = {}
    for table_name, table in _table(data, "tables", path).items():
        rows = {}
        for area in areas:
            row = table.get(area)
            if not isinstance(row, dict):
                raise ValueError(f"{_display(path)}: tables.{table_name}: missing area {area!r}")
            rows[area] = {
                p: _guide(row.get(p), f"tables.{table_name}.{area}.{p}", path) for p in PERIODS
            }
        tables[table_name] = rows
    sources = {name: table.get("source", "") for name, table in data["tables"].items()}
    sources["evaluation"] = evaluation.get("source", "")
    day_hours = _number(evaluation.get("day_hours"), "evaluation.day_hours", path)
    night_hours = _number(evaluation.get("night_hours"), "evaluation.night_hours", path)
    periods = periods_table(data, path, PERIODS)
    for period, hours in (("day", day_hours), ("night", night_hours)):
        if period_hours(periods[period]) != hours:
            raise ValueError(
                f"{_display(path)}: periods.{period} {list(periods[period])} must span "
                f"evaluation.{period}_hours = {hours:g} h"
            )
    return DinCriteria(
        tables=tables,
        areas=dict(areas),
        day_hours=day_hours,
        night_hours=night_hours,
        cycle=_number(evaluation.get("cycle"), "evaluation.cycle", path),
        zero_threshold=_number(
            evaluation.get("zero_threshold"), "evaluation.zero_threshold", path, low=-1e-300
        ),
        periods=periods,
        sources=sources,
        path=str(path),
    )


def _guide(value: object, where: str, path: Path) -> GuideValues:
    a_u, a_o, a_r = ordered_triple(value, where, path, ("A_u", "A_o", "A_r"))
    return GuideValues(A_u=a_u, A_o=a_o, A_r=a_r)


def _fta(data: dict, path: Path) -> FtaCriteria:
    frequency = _table(data, "event_frequency", path)
    categories, noise = {}, {}
    for key, table in _table(data, "categories", path).items():
        if not key.isdigit():
            raise ValueError(f"{_display(path)}: categories.{key}: a category must be a number")
        categories[int(key)] = {
            label: _number(table.get(label), f"categories.{key}.{label}", path)
            for label in ("frequent", "occasional", "infrequent")
        }
        if "ground_borne_noise" in table:
            levels = table["ground_borne_noise"]
            where = f"categories.{key}.ground_borne_noise"
            if not isinstance(levels, dict):
                raise ValueError(f"{_display(path)}: {where}: must be a table")
            noise[int(key)] = {
                label: _number(levels.get(label), f"{where}.{label}", path)
                for label in ("frequent", "occasional", "infrequent")
            }
    return FtaCriteria(
        categories=categories,
        frequent_above=_number(frequency.get("frequent_above"), "frequent_above", path),
        infrequent_below=_number(frequency.get("infrequent_below"), "infrequent_below", path),
        reference_velocity=_number(data.get("reference_velocity"), "reference_velocity", path),
        sources={str(k): t.get("source", "") for k, t in data["categories"].items()},
        path=str(path),
        noise=noise,
    )


def _ns(data: dict, path: Path) -> NsCriteria:
    statistics = _table(data, "statistics", path)
    table = _table(data, "classes", path)
    classes = {k: _number(v, f"classes.{k}", path) for k, v in table.items() if k != "source"}
    limits = list(classes.values())
    if not classes or limits != sorted(limits):
        raise ValueError(f"{_display(path)}: classes must be ascending limits, got {classes!r}")
    count = statistics.get("min_passages")
    if isinstance(count, bool) or not isinstance(count, int) or count < 2:
        raise ValueError(
            f"{_display(path)}: statistics.min_passages must be an integer >= 2, got {count!r}"
        )
    return NsCriteria(
        classes=classes,
        factor=_number(statistics.get("factor"), "statistics.factor", path),
        min_passages=count,
        sources={"classes": table.get("source", ""), "statistics": statistics.get("source", "")},
        path=str(path),
    )
