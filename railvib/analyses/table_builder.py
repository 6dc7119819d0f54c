"""Writing the precomputed soil tables of a scenario (:mod:`railvib.io.scenario_tables` finds
and loads them): one prediction per receiver distance and one passage signal, computed with an
empty cache, whose soil tables are then saved with a stamp of the code and inputs they are of.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path

from ..base.files import write_text_atomically
from ..base.memo import CACHE, clear_caches
from ..engine.predict import predict
from ..engine.signal import passage_signal
from ..io.buildings import load_building
from ..io.models import _model_path, load_scenario
from ..io.scenario_tables import table_file
from ..physics.building._foundation import CODE_VERSION as BUILDING_CODE_VERSION
from ..physics.soil._store import CODE_VERSION, save_tables

__all__ = ["write_scenario_tables"]


def _inputs_digest(scenario, speed: float, distances: Sequence[float], rate: float) -> str:
    text = f"{scenario!r}|{speed!r}|{tuple(distances)!r}|{rate!r}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def write_scenario_tables(
    name: str,
    *,
    speed: float,
    distances: Sequence[float],
    sampling_rate: float,
    buildings: Sequence[str] = (),
) -> tuple[Path, bool]:
    """Compute and write the tables of scenario ``name`` unless the files are up to date.

    Parameters
    ----------
    name : str
        A scenario of the models directory (:func:`railvib.io.models.models_directory`).
    speed : float
        Train speed of the prediction and signal computed, m/s (the tables hardly depend on it:
        only the moving load's strip values, which are not stored, do).
    distances : sequence of float
        Receiver distances, m: one prediction at each (the point-load tables are per distance
        set), the signal at the first.
    sampling_rate : float
        Sampling rate of the passage signal, Hz.
    buildings : sequence of str
        Buildings of the models directory: each one's foundation on the scenario's soil is
        solved and stored too (a prediction with it at the first distance).

    Returns
    -------
    (pathlib.Path, bool)
        The table file and whether it was (re)written.
    """

    scenario = load_scenario(name)
    path = table_file(_model_path("scenarios", name))
    stamp = {
        "code_version": CODE_VERSION,
        "inputs": _inputs_digest(scenario, speed, distances, sampling_rate),
        "buildings": [f"{name}: {load_building(name)!r}" for name in buildings],
        "building_code_version": BUILDING_CODE_VERSION,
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
    predictions = set(CACHE.keys())
    passage_signal(**arguments, distance=distances[0], sampling_rate=sampling_rate)
    for building in buildings:
        predict(**arguments, distance=distances[0], building=building)
    # the passage's point-load integrands (on its source lines, three times the predictions')
    # and the buildings' (the footing tables are kept) would only make every process that
    # loads the tables slower to start
    CACHE.discard(
        key
        for key in CACHE.keys()
        if key not in predictions and str(key).startswith(("point_integrands-", "point_nodes-"))
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    save_tables(path)
    write_text_atomically(record, json.dumps(stamp, indent=1) + "\n")
    clear_caches()
    return path, True
