"""The one place where railvib caches results in memory.

Transfer functions depend only on their inputs (frozen, hashable parameter objects and numpy
arrays), so results are kept per process, keyed by those inputs, in small LRU caches: the FMU and
parameter sweeps call the same soil and track quantities over and over with one frequency grid.
Results are returned read-only, so no caller can change a cached value by accident.
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

import numpy as np

_CACHES: list[OrderedDict] = []


def _key(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return ("ndarray", value.shape, value.dtype.str, value.tobytes())
    if isinstance(value, list | tuple):
        return (type(value).__name__, tuple(_key(v) for v in value))
    hash(value)  # TypeError for unhashable arguments: the call is then not cached
    return value


def _read_only(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        value.flags.writeable = False
    elif isinstance(value, tuple):
        for item in value:
            _read_only(item)
    return value


def memoize(maxsize: int = 16) -> Callable:
    """Decorator: cache a function's results by its (hashable or array) arguments."""

    def decorate(function: Callable) -> Callable:
        cache: OrderedDict = OrderedDict()
        _CACHES.append(cache)

        @functools.wraps(function)
        def cached(*args: Any, **kwargs: Any) -> Any:
            try:
                key = (
                    tuple(_key(a) for a in args),
                    tuple(sorted((name, _key(v)) for name, v in kwargs.items())),
                )
            except TypeError:
                return function(*args, **kwargs)
            if key in cache:
                cache.move_to_end(key)
                return cache[key]
            result = _read_only(function(*args, **kwargs))
            cache[key] = result
            if len(cache) > maxsize:
                cache.popitem(last=False)
            return result

        return cached

    return decorate


def clear_caches() -> None:
    """Empty every railvib in-memory cache (e.g. for cold-start benchmarks)."""
    for cache in _CACHES:
        cache.clear()
