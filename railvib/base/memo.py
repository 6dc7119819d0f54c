"""The one cache of railvib: every result kept in memory, per process, bounded in bytes.

Transfer functions and predictions depend only on their inputs (frozen, hashable parameter
objects, a :class:`~railvib.engine.case.Case`, numpy arrays), so they are kept in one
least-recently-used store, :data:`CACHE`, under keys made of those inputs:

- the soil's tables (point-load transfers, strip compliances, mode velocities), under the stable
  string keys of :func:`railvib.physics.soil._cache.cache_key` (these can be saved to and loaded
  from an ``.npz`` file: :meth:`Cache.save`, :meth:`Cache.load`);
- derived track and pulse quantities, through :func:`memoize` (key: the function and its
  arguments, arrays by dtype, shape and bytes);
- whole predictions and passage signals, through :func:`cached` (key: the case);
- the scenarios read from model files (:func:`railvib.load_scenario`, key: the file, checked
  against the contents of every file it was built from).

One policy: the store holds at most :attr:`Cache.max_bytes` bytes of arrays (1 GB by default;
an entry without arrays counts :data:`OBJECT_BYTES`), evicting the least recently used entries
first. Cached arrays are read-only, so no caller can change a cached value by accident.
:func:`clear_caches` empties it (the next prediction is cold); :func:`cache_info` tells its size.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import threading
import zipfile
from collections import OrderedDict
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import Any

import numpy as np

from .files import write_atomically
from .validate import check_positive

#: Bytes counted for a cached value that holds no arrays (a scenario, a small object).
OBJECT_BYTES = 1024
#: Default bound of the process-wide cache, bytes.
DEFAULT_MAX_BYTES = 1e9
_KEY_PREFIX = "k_"
_VERSION = "version"


def _arrays(value: Any):
    """The numpy arrays inside ``value`` (arrays, tuples, lists, dicts, dataclass fields)."""
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, tuple | list):
        for item in value:
            yield from _arrays(item)
    elif isinstance(value, dict):
        for item in value.values():
            yield from _arrays(item)
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for field in dataclasses.fields(value):
            yield from _arrays(getattr(value, field.name))


def _freeze(value: Any) -> int:
    """Make the arrays of ``value`` read-only; returns the bytes they hold."""
    total = 0
    for array in _arrays(value):
        array.flags.writeable = False
        total += array.nbytes
    return total or OBJECT_BYTES


class Cache:
    """Least-recently-used store of results, bounded in bytes.

    Parameters
    ----------
    max_bytes : float
        Memory bound of the stored values, bytes (default 1 GB); the last stored value is kept
        even if it alone exceeds it.
    """

    def __init__(self, max_bytes: float = DEFAULT_MAX_BYTES) -> None:
        self.max_bytes = check_positive("max_bytes", max_bytes, unit="bytes")
        self._entries: OrderedDict[Hashable, tuple[Any, int]] = OrderedDict()
        self._nbytes = 0
        self.hits = 0
        self.misses = 0
        self._lock = threading.RLock()  # hosts may step FMU instances in parallel threads

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._entries

    @property
    def nbytes(self) -> int:
        """Bytes held by the stored values."""
        return self._nbytes

    def get_or_compute(
        self, key: Hashable, compute: Callable[[], Any], *, copy: bool = True
    ) -> Any:
        """The value stored under ``key``, computed (and stored) on the first request.

        An array result is stored as a read-only copy; any other result keeps its type, with
        its arrays made read-only: it is shared by every caller. ``copy=False`` stores an
        array result itself, made read-only: for an array that ``compute`` made afresh and
        nothing else holds (a soil table of tens of MB is then not copied).
        """
        with self._lock:
            entry = self._entries.get(key)
            if entry is not None:
                self._entries.move_to_end(key)
                self.hits += 1
                return entry[0]
            self.misses += 1
        value = compute()  # outside the lock: a long computation blocks no other lookup
        if isinstance(value, np.ndarray) and copy or not _is_object(value):
            value = np.array(value)
        self._store(key, value)
        return value

    def get(self, key: Hashable, default: Any = None) -> Any:
        """The value stored under ``key`` (counted as a hit), else ``default`` (not counted)."""
        with self._lock:
            entry = self._entries.get(key)
            if entry is None:
                return default
            self._entries.move_to_end(key)
            self.hits += 1
            return entry[0]

    def put(self, key: Hashable, value: Any) -> Any:
        """Store ``value`` under ``key`` (its arrays made read-only); returns it."""
        self._store(key, value)
        return value

    def _store(self, key: Hashable, value: Any) -> None:
        size = _freeze(value)
        with self._lock:
            old = self._entries.pop(key, None)
            if old is not None:
                self._nbytes -= old[1]
            self._entries[key] = (value, size)
            self._nbytes += size
            while len(self._entries) > 1 and self._nbytes > self.max_bytes:
                _, (_, evicted) = self._entries.popitem(last=False)
                self._nbytes -= evicted

    def keys(self) -> list[Hashable]:
        """The keys held, least recently used first."""
        with self._lock:
            return list(self._entries)

    def discard(self, keys) -> int:
        """Forget the entries of ``keys`` (those not held are passed over); their number."""
        count = 0
        with self._lock:
            for key in list(keys):
                entry = self._entries.pop(key, None)
                if entry is not None:
                    self._nbytes -= entry[1]
                    count += 1
        return count

    def clear(self) -> None:
        """Forget every stored result (and the hit/miss counts)."""
        with self._lock:
            self._entries.clear()
            self._nbytes = 0
            self.hits = self.misses = 0

    def forget(self, kinds: tuple[str, ...]) -> int:
        """Drop the whole results of :func:`cached` of the given kinds (e.g. "prediction");
        returns their number. The tables they were computed from stay."""
        with self._lock:
            keys = [
                key
                for key in self._entries
                if isinstance(key, tuple) and len(key) == 2 and key[0] in kinds
            ]
            for key in keys:
                self._nbytes -= self._entries.pop(key)[1]
        return len(keys)

    def info(self) -> dict:
        """Entries, bytes held, the bound, hits and misses."""
        return {
            "entries": len(self._entries),
            "nbytes": self._nbytes,
            "max_bytes": self.max_bytes,
            "hits": self.hits,
            "misses": self.misses,
        }

    def save(
        self, path: str | Path, *, kinds: tuple[str, ...] | None = None, version: str = ""
    ) -> Path:
        """Write the stored arrays with string keys (the soil's tables) to the ``.npz`` file
        ``path``, atomically; returns the path.

        Parameters
        ----------
        path : str or Path
            Target file, ending in ``.npz``.
        kinds : tuple of str, optional
            Only the keys ``"<kind>-..."`` of these kinds (default: every string key).
        version : str
            Stored with the tables; :meth:`load` with another ``version`` loads nothing.

        The file's bytes depend only on the stored arrays and ``version`` (no time stamps),
        so equal tables give equal files.
        """
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"path must end in .npz, got {str(path)!r}")
        with self._lock:
            arrays = {
                _KEY_PREFIX + key: value
                for key, (value, _) in self._entries.items()
                if isinstance(key, str)
                and isinstance(value, np.ndarray)
                and (kinds is None or key.partition("-")[0] in kinds)
            }
        arrays[_VERSION] = np.array(version)
        return write_atomically(path, lambda stream: _write_npz(stream, arrays))

    def load(self, path: str | Path, *, version: str | None = None) -> int:
        """Add the results of an ``.npz`` file written by :meth:`save` that are not held yet;
        returns their number.

        With ``version``, a file saved with another version adds nothing (returns 0). A key
        already held is not read again (keys are made of everything the value depends on).
        """
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"path must name an existing .npz file, got {str(path)!r}")
        count = 0
        try:
            with np.load(path, allow_pickle=False) as data:
                saved = str(data[_VERSION]) if _VERSION in data.files else ""
                if version is not None and saved != version:
                    return 0
                for name in data.files:
                    key = name[len(_KEY_PREFIX) :]
                    if name.startswith(_KEY_PREFIX) and key not in self._entries:
                        self._store(key, data[name])  # read afresh: nothing else holds it
                        count += 1
        except (OSError, ValueError, zipfile.BadZipFile) as error:
            raise ValueError(f"{path}: not a table file written by railvib ({error})") from None
        return count


def _write_npz(stream, arrays: dict[str, np.ndarray]) -> None:
    """An uncompressed ``.npz`` of ``arrays`` in sorted order with a fixed time stamp."""
    with zipfile.ZipFile(stream, "w", compression=zipfile.ZIP_STORED) as archive:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asarray(arrays[name]))


def _is_object(value: Any) -> bool:
    """True for results stored as they are (tuples, dataclasses, objects), False for data
    that becomes an array (lists and numbers)."""
    return not isinstance(value, list | int | float | complex | np.generic)


CACHE = Cache()
"""The process-wide cache: soil tables, derived quantities, predictions and signals."""


def _key(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return ("ndarray", value.shape, value.dtype.str, value.tobytes())
    if isinstance(value, list | tuple):
        return (type(value).__name__, tuple(_key(v) for v in value))
    hash(value)  # TypeError for unhashable arguments: the call is then not cached
    return value


def memoize(function: Callable | None = None, *, kind: str | None = None) -> Callable:
    """Decorator: keep a function's results in :data:`CACHE`, keyed by its arguments.

    Arguments must be hashable or arrays (by dtype, shape and bytes); a call with another
    argument is computed and not cached. With ``kind``, the key is the string
    ``"<kind>-<digest>"`` of the function's name and its arguments (arrays by dtype, shape and
    bytes, everything else by its ``repr``: frozen dataclasses and floats exactly): equal in
    every process, so that an array result can be saved with the soil's tables
    (:meth:`Cache.save`) and loaded by another process.
    """

    def decorate(function: Callable) -> Callable:
        name = f"{function.__module__}.{function.__qualname__}"

        @functools.wraps(function)
        def cached_call(*args: Any, **kwargs: Any) -> Any:
            try:
                key = (
                    name,
                    tuple(_key(a) for a in args),
                    tuple(sorted((k, _key(v)) for k, v in kwargs.items())),
                )
                hash(key)
            except TypeError:
                return function(*args, **kwargs)
            if kind is not None:
                parts = (name, *args, *sorted(kwargs.items()))
                stable = stable_key(kind, *parts, refuse_addresses=True)
                key = key if stable is None else stable
            return CACHE.get_or_compute(key, lambda: function(*args, **kwargs))

        return cached_call

    return decorate(function) if function is not None else decorate


def stable_key(kind: str, *parts: object, refuse_addresses: bool = False) -> str | None:
    """``"<kind>-<digest>"``: SHA-256 over ``kind`` and the parts (arrays by dtype, shape and
    bytes, anything else by its ``repr``), the same in every process for equal parts. With
    ``refuse_addresses``, None if a part's ``repr`` names a memory address (a function: not the
    same in another process, and another function may get its address later)."""
    digest = hashlib.sha256(kind.encode())
    for part in parts:
        if isinstance(part, np.ndarray):
            array = np.ascontiguousarray(part)
            digest.update(f"{array.dtype.str}{array.shape}".encode())
            digest.update(array.tobytes())
        else:
            text = repr(part)
            if refuse_addresses and " at 0x" in text:
                return None
            digest.update(text.encode())
        digest.update(b"|")
    return f"{kind}-{digest.hexdigest()[:40]}"


def cached(kind: str, case: Hashable, compute: Callable[[], Any]) -> Any:
    """The result ``kind`` (e.g. "prediction") of ``case``, from :data:`CACHE` or computed.

    An unhashable case is computed and not cached.
    """
    try:
        key = (kind, case)
        hash(key)
    except TypeError:
        return compute()
    return CACHE.get_or_compute(key, compute)


#: The kinds of whole results :func:`cached` stores.
RESULT_KINDS = ("prediction", "passage_signal")


def forget_results() -> int:
    """Drop the cached whole predictions and signals, keep the tables (for warm benchmarks)."""
    return CACHE.forget(RESULT_KINDS)


def clear_caches() -> None:
    """Empty railvib's in-memory cache: the next prediction is computed from scratch (cold).

    The cache holds the soil's transfer-function tables, derived track and pulse quantities and
    whole predictions and passage signals, per process (:func:`cache_info`).
    """
    CACHE.clear()


def cache_info() -> dict:
    """The size of railvib's in-memory cache.

    Returns
    -------
    dict
        ``entries`` (count), ``nbytes`` (bytes of arrays held), ``max_bytes`` (the bound, bytes;
        least recently used entries are evicted beyond it), ``hits`` and ``misses`` (since the
        last :func:`clear_caches`).
    """
    return CACHE.info()
