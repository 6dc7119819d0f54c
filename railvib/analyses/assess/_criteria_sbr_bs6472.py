"""The SBR guideline B and BS 6472-1 criteria sets, ``models/criteria/{sbr_b,bs6472_1}.toml``.

Built for :func:`railvib.analyses.assess.load_criteria` (which caches them); the files name their
sources and mark what could not be confirmed. Every malformed value is refused with the
file, the key and the value.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ...io.models import _display
from ._toml import number as _number
from ._toml import ordered_triple, period_hours, periods_table
from ._toml import table as _table

__all__ = ["BsCriteria", "SbrCriteria", "SbrLimits", "bs6472", "sbr"]

SBR_PERIODS = ("day", "evening", "night")
BS_PERIODS = ("day", "night")


@dataclass(frozen=True, kw_only=True)
class SbrLimits:
    """SBR-B target values of one function, situation and period, mm/s (A3 < A1 < A2)."""

    A1: float
    A2: float
    A3: float


@dataclass(frozen=True, kw_only=True)
class SbrCriteria:
    """SBR-B: ``situations[situation][function][period]`` and the evaluation settings."""

    situations: dict
    functions: dict
    periods: dict
    time_constant: float
    cycle: float
    zero_threshold: float
    sources: dict = field(default_factory=dict)
    path: str = ""

    def limits(self, function: str, situation: str, period: str) -> SbrLimits:
        """A1, A2, A3 (mm/s) of ``function``, ``situation`` ("new"/"existing") and ``period``."""
        if situation not in self.situations:
            raise ValueError(
                f"sbr_situation must be one of {', '.join(self.situations)}, got {situation!r}"
            )
        if function not in self.functions:
            raise ValueError(
                f"sbr_function must be one of {', '.join(self.functions)}, got {function!r}"
            )
        if period not in self.periods:
            raise ValueError(f"period must be one of {', '.join(self.periods)}, got {period!r}")
        return self.situations[situation][function][period]

    def hours(self, period: str) -> int:
        """T_per of the period, h."""
        return period_hours(self.periods[period])


@dataclass(frozen=True, kw_only=True)
class BsCriteria:
    """BS 6472-1: the residential VDV ranges by period, the building multipliers, eVDV."""

    ranges: dict
    labels: tuple
    below: str
    above: str
    buildings: dict
    periods: dict
    evdv_factor: float
    sources: dict = field(default_factory=dict)
    path: str = ""

    def building_ranges(self, building: str, period: str) -> tuple | None:
        """The ranges ((low, high), ...) for ``building`` in ``period``, m/s^1.75; None where
        the standard gives none (offices and workshops at night)."""
        if building not in self.buildings:
            raise ValueError(
                f"bs6472_building must be one of {', '.join(self.buildings)}, got {building!r}"
            )
        if period not in self.periods:
            raise ValueError(f"period must be one of {', '.join(self.periods)}, got {period!r}")
        factor = self.buildings[building].get(period)
        if factor is None:
            return None
        return tuple((factor * low, factor * high) for low, high in self.ranges[period])

    def category(self, vdv: float, ranges: tuple) -> str:
        """The probability of adverse comment of ``vdv`` in ``ranges`` (an edge belongs to the
        lower range)."""
        if vdv <= ranges[0][0]:
            return self.below
        for label, (_, high) in zip(self.labels, ranges, strict=True):
            if vdv <= high:
                return label
        return self.above

    def hours(self, period: str) -> int:
        """Hours of the period."""
        return period_hours(self.periods[period])


def _triple(value: object, where: str, path: Path) -> SbrLimits:
    a1, a2, a3 = ordered_triple(value, where, path, ("A1", "A2", "A3"))
    return SbrLimits(A1=a1, A2=a2, A3=a3)


def sbr(data: dict, path: Path) -> SbrCriteria:
    """Build :class:`SbrCriteria` from the parsed ``sbr_b.toml``."""
    evaluation = _table(data, "evaluation", path)
    functions = _table(data, "functions", path)
    situations = {}
    for situation, table in _table(data, "situations", path).items():
        rows = {}
        for function in functions:
            row = table.get(function)
            if not isinstance(row, dict):
                raise ValueError(
                    f"{_display(path)}: situations.{situation}: missing function {function!r}"
                )
            rows[function] = {
                p: _triple(row.get(p), f"situations.{situation}.{function}.{p}", path)
                for p in SBR_PERIODS
            }
        situations[situation] = rows
    sources = {name: table.get("source", "") for name, table in data["situations"].items()}
    sources["evaluation"] = evaluation.get("source", "")
    return SbrCriteria(
        situations=situations,
        functions=dict(functions),
        periods=periods_table(data, path, SBR_PERIODS),
        time_constant=_number(evaluation.get("time_constant"), "evaluation.time_constant", path),
        cycle=_number(evaluation.get("cycle"), "evaluation.cycle", path),
        zero_threshold=_number(
            evaluation.get("zero_threshold"), "evaluation.zero_threshold", path, low=-1e-300
        ),
        sources=sources,
        path=str(path),
    )


def _ranges(value: object, where: str, path: Path) -> tuple:
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"{_display(path)}: {where} must be 3 ranges [[a, b], ...], got {value!r}")
    edges = []
    for item in value:
        if not isinstance(item, list) or len(item) != 2:
            raise ValueError(
                f"{_display(path)}: {where} must be 3 ranges [[a, b], ...], got {value!r}"
            )
        edges.append(tuple(_number(v, where, path) for v in item))
    flat = [v for pair in edges for v in pair]
    if flat != sorted(flat) or any(a == b for a, b in edges):
        raise ValueError(f"{_display(path)}: {where} must be ascending ranges, got {value!r}")
    return tuple(edges)


def bs6472(data: dict, path: Path) -> BsCriteria:
    """Build :class:`BsCriteria` from the parsed ``bs6472_1.toml``."""
    evaluation = _table(data, "evaluation", path)
    table = _table(data, "ranges", path)
    ranges = {p: _ranges(table.get(p), f"ranges.{p}", path) for p in BS_PERIODS}
    labels = table.get("labels")
    words = [table.get("below"), table.get("above")]
    if not (
        isinstance(labels, list) and len(labels) == 3 and all(isinstance(w, str) for w in labels)
    ):
        raise ValueError(f"{_display(path)}: ranges.labels must be 3 strings, got {labels!r}")
    if not all(isinstance(w, str) and w for w in words):
        raise ValueError(f"{_display(path)}: ranges.below and ranges.above must be strings")
    buildings = {}
    for building, factors in _table(data, "buildings", path).items():
        if not isinstance(factors, dict) or not set(factors) <= set(BS_PERIODS) or not factors:
            raise ValueError(
                f"{_display(path)}: buildings.{building} must give day and/or night multipliers, "
                f"got {factors!r}"
            )
        buildings[building] = {
            p: _number(v, f"buildings.{building}.{p}", path) for p, v in factors.items()
        }
    return BsCriteria(
        ranges=ranges,
        labels=tuple(labels),
        below=words[0],
        above=words[1],
        buildings=buildings,
        periods=periods_table(data, path, BS_PERIODS),
        evdv_factor=_number(evaluation.get("evdv_factor"), "evaluation.evdv_factor", path),
        sources={"ranges": table.get("source", ""), "evaluation": evaluation.get("source", "")},
        path=str(path),
    )
