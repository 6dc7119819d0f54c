"""Argument checks shared by all modules.

Every check raises :class:`ArgumentError` (a :class:`ValueError`) with a message that names the
argument, the offending value and the allowed range, so that a user (or an FMU host's logger) can
tell at once what to change; the exception carries the same three as attributes, so that a caller
(the model-file reader, the FMU) can name its own key without reading the message.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np


class ArgumentError(ValueError):
    """A refused argument: ``str(error)`` is the message users see.

    Attributes
    ----------
    argument : str
        Name of the refused argument (as the function calls it, e.g. ``"speed"`` or
        ``"rail.mass"``).
    value : object
        The refused value.
    allowed : str
        The allowed range or choices, as the message states them (e.g. ``"[0, 0.95]"``).
    """

    def __init__(self, message: str, *, argument: str, value: object, allowed: str = "") -> None:
        super().__init__(message)
        self.argument = argument
        self.value = value
        self.allowed = allowed


def check_choice(name: str, value: object, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``; the message lists them."""
    if value not in choices:
        listed = " or ".join(f"{choice!r}" for choice in choices)
        allowed = ", ".join(choices)
        raise ArgumentError(
            f"{name} must be {listed}, got {shown(value)}",
            argument=name,
            value=value,
            allowed=allowed,
        )
    return value


def shown(value: object) -> str:
    """``value`` as a message shows it: its ``repr``, a numpy scalar as the Python value it holds
    (``3.0``, not ``np.float64(3.0)``), an array by its shape."""
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape}"
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def check_real(name: str, value: object) -> float:
    """Return ``value`` as a float; refuse booleans, non-numbers and NaN."""
    if isinstance(value, bool) or not isinstance(value, Real | np.floating | np.integer):
        raise _refused(name, value, "a real number", f"must be a real number, got {shown(value)}")
    value = float(value)
    if math.isnan(value):
        raise _refused(name, value, "a real number", "must be a real number, got nan")
    return value


def check_positive(name: str, value: object, *, unit: str = "", allow_inf: bool = False) -> float:
    """Return ``value`` as a float if it lies in (0, inf) (or (0, inf] with ``allow_inf``)."""
    value = check_real(name, value)
    upper = "inf]" if allow_inf else "inf)"
    if not value > 0.0 or (math.isinf(value) and not allow_inf):
        allowed = f"(0, {upper}{_unit(unit)}"
        raise _refused(name, value, allowed, f"must lie in {allowed}, got {value!r}")
    return value


def check_non_negative(name: str, value: object, *, unit: str = "") -> float:
    """Return ``value`` as a float if it lies in [0, inf)."""
    value = check_real(name, value)
    if not (0.0 <= value < math.inf):
        allowed = f"[0, inf){_unit(unit)}"
        raise _refused(name, value, allowed, f"must lie in {allowed}, got {value!r}")
    return value


def check_range(
    name: str,
    value: object,
    low: float,
    high: float,
    *,
    unit: str = "",
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``value`` as a float if it lies between ``low`` and ``high``.

    The interval is closed unless ``low_open`` / ``high_open`` say otherwise; the message
    shows it in interval notation, e.g. ``[0, 0.5)``.
    """
    value = check_real(name, value)
    above = value > low if low_open else value >= low
    below = value < high if high_open else value <= high
    if not (above and below):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        allowed = f"{interval}{_unit(unit)}"
        raise _refused(name, value, allowed, f"must lie in {allowed}, got {value!r}")
    return value


def check_int(name: str, value: object, low: int, high: int) -> int:
    """Return ``value`` as an int if it is an integer in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        allowed = f"[{low}, {high}]"
        raise _refused(name, value, allowed, f"must be an integer in {allowed}, got {shown(value)}")
    value = int(value)
    if not low <= value <= high:
        allowed = f"[{low}, {high}]"
        raise _refused(name, value, allowed, f"must be an integer in {allowed}, got {value}")
    return value


def as_frequencies(f: object, name: str = "f", *, allow_zero: bool = True) -> np.ndarray:
    """Return frequencies (Hz) as a float array; refuse empty, non-finite or negative values.

    Scalars become 0-d arrays, so functions of frequency broadcast as numpy does.
    """
    return as_real_array(name, f, unit="Hz", low=0.0, low_open=not allow_zero)


def as_real_array(
    name: str,
    values: object,
    *,
    unit: str = "",
    low: float = -math.inf,
    low_open: bool = False,
) -> np.ndarray:
    """Return ``values`` as a finite float array, each element >= ``low`` (> with ``low_open``)."""
    if np.iscomplexobj(values):
        raise _refused(
            name,
            values,
            "real numbers",
            f"must be an array of real numbers{_unit(unit)}, got complex values",
        )
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        message = f"must be an array of real numbers{_unit(unit)}"
        raise _refused(name, values, "real numbers", message) from None
    if array.size == 0:
        raise _refused(name, values, "not empty", "must not be empty")
    if not np.all(np.isfinite(array)):
        message = f"must be finite{_unit(unit)}, got non-finite values"
        raise _refused(name, values, "finite", message)
    if math.isfinite(low):
        bad = array <= low if low_open else array < low
        if np.any(bad):
            interval = f"{'(' if low_open else '['}{low:g}, inf)"
            allowed = f"{interval}{_unit(unit)}"
            value = float(array[bad].flat[0])
            raise _refused(name, value, allowed, f"must lie in {allowed}, got {value!r}")
    return array


def _refused(name: str, value: object, allowed: str, problem: str) -> ArgumentError:
    """The error for argument ``name``: message "<name> <problem>"."""
    return ArgumentError(f"{name} {problem}", argument=name, value=value, allowed=allowed)


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""
