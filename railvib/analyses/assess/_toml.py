"""Reading the criteria files: numbers, tables and periods, with messages naming file and key."""

from __future__ import annotations

import math
from pathlib import Path

from ...io.models import _display

__all__ = ["number", "ordered_triple", "period_hours", "period_range", "periods_table", "table"]


def number(value: object, where: str, path: Path, *, low: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{_display(path)}: {where} must be a finite number, got {value!r}")
    if not value > low:
        raise ValueError(f"{_display(path)}: {where} must lie in ({low:g}, inf), got {value!r}")
    return float(value)


def table(data: dict, key: str, path: Path) -> dict:
    value = data.get(key)
    if not isinstance(value, dict):
        raise ValueError(f"{_display(path)}: missing table [{key}]")
    return value


def period_hours(span: tuple[int, int]) -> int:
    """Hours of the period [start, end) of the day, over midnight if end < start."""
    return (span[1] - span[0]) % 24


def periods_table(data: dict, path: Path, names: tuple[str, ...]) -> dict:
    """The ``[periods]`` table: each name -> (start hour, end hour), integers in [0, 23]."""
    spans = table(data, "periods", path)
    periods = {}
    for name in names:
        span = spans.get(name)
        if (
            not isinstance(span, list)
            or len(span) != 2
            or not all(
                isinstance(h, int) and not isinstance(h, bool) and 0 <= h <= 23 for h in span
            )
            or span[0] == span[1]
        ):
            raise ValueError(
                f"{_display(path)}: periods.{name} must be [start hour, end hour], two different "
                f"integers in [0, 23], got {span!r}"
            )
        periods[name] = (span[0], span[1])
    hours = sorted(h for p in periods.values() for h in period_range(p))
    if hours != list(range(24)):
        raise ValueError(f"{_display(path)}: periods must cover each hour once, got {spans!r}")
    return periods


def period_range(span: tuple[int, int]) -> list[int]:
    """The hours (their starts) of the period [start, end), over midnight if end < start."""
    return [(span[0] + k) % 24 for k in range(period_hours(span))]


def ordered_triple(value: object, where: str, path: Path, names: tuple[str, str, str]):
    """Three guide values [x, y, z] with z <= x <= y (e.g. [A_u, A_o, A_r] or [A1, A2, A3])."""
    listed = ", ".join(names)
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"{_display(path)}: {where} must be [{listed}], got {value!r}")
    x, y, z = (number(v, where, path) for v in value)
    if not z <= x <= y:
        order = f"{names[2]} <= {names[0]} <= {names[1]}"
        raise ValueError(f"{_display(path)}: {where} must satisfy {order}, got {value!r}")
    return x, y, z
