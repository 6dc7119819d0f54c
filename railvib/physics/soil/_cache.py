"""Keys of the soil's results in railvib's one cache (:mod:`railvib.base.memo`).

Every expensive soil result (point-load transfer tables, strip-compliance tables, the
fundamental-mode velocities of a layered soil) is stored in :data:`transfer_cache` (the one
process-wide cache, bounded in bytes) under a key made of what determines it: the kind of
result, the soil (its frozen dataclass ``repr``, exact for floats), the quadrature settings,
extra scalars (such as the width), the bytes of the input arrays (distances, frequencies) and
the version of the soil code (:data:`railvib.physics.soil._store.CODE_VERSION`).
Equal inputs therefore give the same key in every process, which is what makes saving and
loading (``transfer_cache.save``/``load``, ``.npz``) meaningful.
"""

from __future__ import annotations

from ...base.memo import CACHE, Cache, stable_key
from ._store import CODE_VERSION


def cache_key(kind: str, *parts: object) -> str:
    """A stable key (:func:`railvib.base.memo.stable_key`) of ``kind``, the soil code's version
    and the parts (arrays by dtype, shape and bytes)."""
    return stable_key(kind, CODE_VERSION, *parts)


TransferCache = Cache
"""The soil's name of the one cache class (:class:`railvib.base.memo.Cache`)."""

transfer_cache = CACHE
"""The process-wide cache used by :class:`HalfSpace` and :class:`LayeredSoil`: railvib's one
cache (:data:`railvib.base.memo.CACHE`), which also holds derived quantities and predictions."""
