"""Precomputed soil tables of the scenarios in ``models/``: found and loaded with the scenario.

``models/tables/<scenario>.npz`` holds the soil tables (:mod:`railvib.physics.soil._store`) that a
prediction and a passage signal of ``models/scenarios/<scenario>.toml`` need at the FMU's default
train speed and at the given receiver distances; ``<scenario>.json`` beside it records the soil
code's version and a digest of the scenario and settings it was made for.
:mod:`railvib.analyses.table_builder` writes them (``build_fmu.py`` calls it, again only when
stale, and bundles them); :func:`railvib.load_scenario` loads the file of the scenario it reads
(:func:`load_scenario_tables`), so a fresh process (the FMU, a sweep worker, a script) starts
with the tables instead of computing them. A table file of other
soil code, or a damaged one, is ignored: the tables are then computed as without it.
"""

from __future__ import annotations

import logging
from pathlib import Path

from ..physics.soil._store import load_tables

_LOG = logging.getLogger("railvib")


def table_file(scenario_path: Path) -> Path:
    """``models/tables/<name>.npz`` for ``models/scenarios/<name>.toml``."""
    return scenario_path.parent.parent / "tables" / f"{scenario_path.stem}.npz"


def load_scenario_tables(scenario_path: Path) -> int:
    """Add the precomputed tables of a scenario file to railvib's cache; their number (0 if
    there is no file, or it is stale or damaged)."""
    path = table_file(scenario_path)
    if not path.is_file():
        return 0
    try:
        return load_tables(path)
    except ValueError as error:
        _LOG.warning("ignored the precomputed tables %s: %s", path, error)
        return 0
