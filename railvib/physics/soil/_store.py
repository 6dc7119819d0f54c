"""Precomputed soil tables on disk: computed once, loaded by every process whose code agrees.

The soil's expensive results (strip tables, point-load tables, mode velocities) live in
railvib's one cache under content keys (:func:`railvib.physics.soil._cache.cache_key`): the kind of
result, the soil, the quadrature settings, the input arrays and :data:`CODE_VERSION`, a digest
of the source of :mod:`railvib.physics` and of the numpy and scipy versions.
:func:`save_tables`
writes those tables to an ``.npz`` file; :func:`load_tables` adds a file's tables to the cache
if it was written by the same soil code (else nothing: a stale file is never used, the tables
are computed again). Loaded tables are the very arrays the same calls would compute, so a
result is the same, bit for bit, with or without them. (A table's values depend by a few ulp on
what is computed together, e.g. which frequencies share one call: a process whose cache was
filled by other calls can differ from one that loaded the tables by that rounding.)

``build_fmu.py`` writes ``models/tables/<scenario>.npz`` for every bundled scenario (rebuilt when
stale) and the FMU bundles them; :func:`railvib.load_scenario` loads the file of its scenario, so
the FMU, the library and every sweep worker start with the bundled scenarios' tables.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import scipy

from ...base.memo import CACHE


def _code_version() -> str:
    """SHA-256 (16 hex digits) over the numpy and scipy versions and the source files of
    :mod:`railvib.physics` (the soil, and the track whose K_T the tables hold too) and of the
    numerical settings and interpolation of :mod:`railvib.base`, in name order."""
    digest = hashlib.sha256(f"numpy {np.__version__} scipy {scipy.__version__}".encode())
    root = Path(__file__).parents[2]
    sources = sorted((root / "physics").rglob("*.py"))
    sources += [root / "base" / "numerics.py", root / "base" / "interpolation.py"]
    for source in sources:
        digest.update(source.relative_to(root).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()[:16]


#: Digest of the soil code: part of every table key and of every table file.
CODE_VERSION = _code_version()

#: The kinds of results a table file holds: what a prediction needs from the soil (and the
#: track's K_T on it, :func:`railvib.physics.track_response.track_compliance`), the point-load
#: integral's distance-independent part (the table builder keeps the predictions' only), the
#: fitted Winkler support (every prediction on the soil needs it, whatever its speed), and is
#: expensive to compute (the strip's quadrature matrices and per-frequency parts are only steps
#: towards the strip tables); "footing": a building's foundation solved on the soil
#: (:func:`railvib.physics.building._foundation.footing_table`, its key holds the building
#: code's version too).
TABLE_KINDS = (
    "strip_table",
    "point_load",
    "point_nodes",
    "point_integrands",
    "fundamental_mode",
    "dispersion",
    "track_compliance",
    "winkler_fit",
    "footing",
)


def save_tables(path: str | Path) -> Path:
    """Write the soil tables now in railvib's cache to the ``.npz`` file ``path``.

    Parameters
    ----------
    path : str or Path
        Target file, ending in ``.npz``; written atomically (no partial file on failure).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    return CACHE.save(path, kinds=TABLE_KINDS, version=CODE_VERSION)


def load_tables(path: str | Path) -> int:
    """Add the tables of ``path`` (written by :func:`save_tables`) to railvib's cache.

    Parameters
    ----------
    path : str or Path
        An ``.npz`` file written by :func:`save_tables`.

    Returns
    -------
    int
        The number of tables added; 0 if the file was written by other soil code (stale).

    Raises
    ------
    ValueError
        If ``path`` is not a table file.
    """
    return CACHE.load(path, version=CODE_VERSION)
