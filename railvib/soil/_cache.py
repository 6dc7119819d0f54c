"""The one place where soil results are cached: per process, and optionally on disk (.npz).

Every expensive soil result (point-load transfer tables, strip-compliance tables, the
fundamental-mode velocities of a layered soil) is stored in a :class:`TransferCache` under a
key made of what determines it: the kind of result, the soil (its frozen dataclass ``repr``,
exact for floats), the quadrature settings, extra scalars (such as the width) and the bytes of
the input arrays (distances, frequencies). Equal inputs therefore give the same key in every
process, which is what makes saving and loading meaningful. The cache holds complex or real
arrays only, and evicts the least recently used ones beyond ``max_bytes``.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .._validate import check_positive

_KEY_PREFIX = "k_"


def cache_key(kind: str, *parts: object) -> str:
    """A stable key: SHA-256 over ``kind`` and the parts (arrays by dtype, shape and bytes)."""
    digest = hashlib.sha256(kind.encode())
    for part in parts:
        if isinstance(part, np.ndarray):
            array = np.ascontiguousarray(part)
            digest.update(f"{array.dtype.str}{array.shape}".encode())
            digest.update(array.tobytes())
        else:
            digest.update(repr(part).encode())
        digest.update(b"|")
    return f"{kind}-{digest.hexdigest()[:40]}"


class TransferCache:
    """Least-recently-used store of soil results, with save to and load from ``.npz``.

    Parameters
    ----------
    max_bytes : float
        Memory bound of the stored arrays, bytes (default 1 GB).
    """

    def __init__(self, max_bytes: float = 1e9) -> None:
        self.max_bytes = check_positive("max_bytes", max_bytes, unit="bytes")
        self._entries: OrderedDict[str, np.ndarray] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: str) -> bool:
        return key in self._entries

    @property
    def nbytes(self) -> int:
        """Bytes held by the stored arrays."""
        return sum(value.nbytes for value in self._entries.values())

    def get_or_compute(self, key: str, compute: Callable[[], np.ndarray]) -> np.ndarray:
        """The array stored under ``key``, computed (and stored) on the first request.

        The returned array is read-only: it is shared by every caller.
        """
        if key in self._entries:
            self._entries.move_to_end(key)
            self.hits += 1
            return self._entries[key]
        self.misses += 1
        value = np.array(compute())
        value.setflags(write=False)
        self._store(key, value)
        return value

    def _store(self, key: str, value: np.ndarray) -> None:
        self._entries[key] = value
        self._entries.move_to_end(key)
        while len(self._entries) > 1 and self.nbytes > self.max_bytes:
            self._entries.popitem(last=False)

    def clear(self) -> None:
        """Forget every stored result (and the hit/miss counts)."""
        self._entries.clear()
        self.hits = self.misses = 0

    def save(self, path: str | Path) -> Path:
        """Write every stored result to the ``.npz`` file ``path``; returns the path."""
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"path must end in .npz, got {str(path)!r}")
        arrays = {_KEY_PREFIX + key: value for key, value in self._entries.items()}
        np.savez_compressed(path, **arrays)
        return path

    def load(self, path: str | Path) -> int:
        """Add the results of an ``.npz`` file written by :meth:`save`; returns their number."""
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"path must name an existing .npz file, got {str(path)!r}")
        count = 0
        with np.load(path, allow_pickle=False) as data:
            for name in data.files:
                if name.startswith(_KEY_PREFIX):
                    value = np.array(data[name])
                    value.setflags(write=False)
                    self._store(name[len(_KEY_PREFIX) :], value)
                    count += 1
        return count


transfer_cache = TransferCache()
"""The process-wide cache used by :class:`HalfSpace` and :class:`LayeredSoil`."""
