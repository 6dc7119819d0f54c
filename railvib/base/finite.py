"""No NaN or inf reaches a user: every public result is checked for finite values where it is made.

A non-finite value in a result is a numerical failure, never an answer: :func:`check_finite`
(an array with its coordinates: frequencies, distances, times) and :func:`check_fields` (every
number of a result object: dataclass fields, dicts, tuples, arrays) raise
:class:`NonFiniteResult`, which names the quantity, the case it was computed for and where
(which frequencies, distances or fields) the values are not finite.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

__all__ = ["NonFiniteResult", "check_fields", "check_finite"]

#: Coordinates a message lists at most (then "... and N more").
_SHOWN = 8


class NonFiniteResult(ArithmeticError):
    """A result holds NaN or inf.

    Attributes
    ----------
    quantity : str
        What is not finite (e.g. ``Prediction.total``).
    case : str
        The case it was computed for.
    where : str
        The coordinates of the non-finite values (e.g. ``band centre 160, 200 Hz``).
    """

    def __init__(self, quantity: str, case: str, where: str) -> None:
        self.quantity, self.case, self.where = quantity, case, where
        super().__init__(
            f"{quantity} is not finite (NaN or inf) at {where}, for {case}: a numerical "
            "failure of railvib, not a result (please report it with this message)"
        )


def _listed(values: np.ndarray, unit: str) -> str:
    shown = ", ".join(f"{v:.6g}" for v in values[:_SHOWN])
    more = f" and {values.size - _SHOWN} more" if values.size > _SHOWN else ""
    return f"{shown}{more}{' ' + unit if unit else ''}"


def check_finite(
    quantity: str,
    values: object,
    *,
    case: str,
    axes: Sequence[tuple[str, object, str]] = (),
) -> None:
    """Raise :class:`NonFiniteResult` if ``values`` holds NaN or inf.

    Parameters
    ----------
    quantity : str
        What the values are, as the message names them.
    values : array_like
        Real or complex numbers.
    case : str
        The case they were computed for, as the message names it.
    axes : sequence of (name, coordinates, unit)
        The coordinates of the trailing axes of ``values`` (e.g. ``("band centre", centres,
        "Hz")`` for the last); the message lists those of the non-finite values.
    """
    array = np.asarray(values)
    finite = np.isfinite(array)
    if np.all(finite):
        return
    bad = np.nonzero(~finite)
    parts = [f"{int(np.sum(~finite))} of {array.size} values"]
    for offset, (name, coordinates, unit) in enumerate(reversed(list(axes)), start=1):
        if offset > array.ndim:
            break
        index = np.unique(bad[array.ndim - offset])
        parts.append(f"{name} {_listed(np.asarray(coordinates, dtype=float)[index], unit)}")
    raise NonFiniteResult(quantity, case, "; ".join(parts))


def check_fields(quantity: str, result: object, *, case: str) -> None:
    """Raise :class:`NonFiniteResult` naming the first field of ``result`` (a dataclass, dict,
    tuple, list, array or number; strings, None and other objects are passed over) that holds
    NaN or inf."""
    for path, value in _numbers(quantity, result):
        array = np.asarray(value)
        if not np.all(np.isfinite(array)):
            count = int(np.sum(~np.isfinite(array)))
            raise NonFiniteResult(path, case, f"{count} of {array.size} values")


def _numbers(path: str, value: object):
    """(path, number or numeric array) of every number inside ``value``."""
    if isinstance(value, bool) or value is None or isinstance(value, str | bytes):
        return
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            yield path, value
        elif value.dtype.kind == "O":
            for index, item in enumerate(value.ravel()):
                yield from _numbers(f"{path}[{index}]", item)
    elif isinstance(value, float | complex | np.floating | np.complexfloating):
        yield path, value
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from _numbers(f"{path}[{key!r}]", item)
    elif isinstance(value, tuple | list):
        for index, item in enumerate(value):
            yield from _numbers(f"{path}[{index}]", item)
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for item in dataclasses.fields(value):
            yield from _numbers(f"{path}.{item.name}", getattr(value, item.name))
