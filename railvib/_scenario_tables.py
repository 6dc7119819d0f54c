"""Precomputed soil tables of the scenarios in ``models/``: written once, loaded with the scenario.

``models/tables/<scenario>.npz`` holds the soil tables (:mod:`railvib.soil._store`) that a
prediction and a passage signal of ``models/scenarios/<scenario>.toml`` need at the FMU's default
train speed and at the given receiver distances; ``<scenario>.json`` beside it records the soil
code's version and a digest of the scenario and settings it was made for. ``build_fmu.py``
writes them (again only when stale) and bundles them; :func:`railvib.load_scenario` loads the
file of the scenario it reads (:func:`load_scenario_tables`), so a fresh process (the FMU, a
sweep worker, a script) starts with the tables instead of computing them. A table file of other
soil code, or a damaged one, is ignored: the tables are then computed as without it.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Sequence
from pathlib import Path

from ._files import write_text_atomically
from .soil._store import CODE_VERSION, load_tables, save_tables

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


def _inputs_digest(scenario, speed: float, distances: Sequence[float], rate: float) -> str:
    text = f"{scenario!r}|{speed!r}|{tuple(distances)!r}|{rate!r}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def write_scenario_tables(
    name: str, *, speed: float, distances: Sequence[float], sampling_rate: float
) -> tuple[Path, bool]:
    """Compute and write the tables of scenario ``name`` unless the files are up to date.

    Parameters
    ----------
    name : str
        A scenario of the models directory (:func:`railvib.models.models_directory`).
    speed : float
        Train speed of the prediction and signal computed, m/s (the tables hardly depend on it:
        only the moving load's strip values, which are not stored, do).
    distances : sequence of float
        Receiver distances, m: one prediction at each (the point-load tables are per distance
        set), the signal at the first.
    sampling_rate : float
        Sampling rate of the passage signal, Hz.

    Returns
    -------
    (pathlib.Path, bool)
        The table file and whether it was (re)written.
    """
    from ._memo import clear_caches
    from .models import _model_path, load_scenario
    from .predict import predict
    from .signal import passage_signal

    scenario = load_scenario(name)
    path = table_file(_model_path("scenarios", name))
    stamp = {
        "code_version": CODE_VERSION,
        "inputs": _inputs_digest(scenario, speed, distances, sampling_rate),
    }
    record = path.with_suffix(".json")
    if path.is_file() and record.is_file():
        try:
            if json.loads(record.read_text()) == stamp:
                return path, False
        except (OSError, ValueError):
            pass
    clear_caches()
    arguments = {"scenario": scenario, "speed": speed, "stiffness_scatter": 0.5}
    for distance in distances:
        predict(**arguments, distance=distance)
    passage_signal(**arguments, distance=distances[0], sampling_rate=sampling_rate)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_tables(path)
    write_text_atomically(record, json.dumps(stamp, indent=1) + "\n")
    clear_caches()
    return path, True
