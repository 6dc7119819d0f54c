"""The cases of the accuracy contract (issue 30): the default settings against the converged
reference, refinement 8 (tests/test_contract.py).

One soil per family and stiffness (a half-space; one layer; two layers over a half-space; each
soft and stiff), under site W's track and train at 160 km/h, q = 0.5, at 3, 10 and 30 m, on the
default band grid (16 points per band: the reference refines every quadrature, not the grid,
whose own error is stated apart).
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from railvib import BandGrid, HalfSpace, Layer, LayeredSoil
from railvib.engine.case import prediction_case
from railvib.engine.predict import predict_case

#: The converged reference's refinement.
REFERENCE = 8.0
#: The band values compared, every part of a Prediction.
PARTS = ("total", "static", "dynamic", "quasi_static", "scattered", "dynamic_load")

SOILS = {
    "halfspace-soft": HalfSpace(shear_wave_velocity=120.0),
    "halfspace-stiff": HalfSpace(shear_wave_velocity=450.0),
    "layer-soft": LayeredSoil(
        layers=(Layer(thickness=7.7, shear_wave_velocity=210.0),),
        halfspace=HalfSpace(shear_wave_velocity=640.0),
    ),
    "layer-stiff": LayeredSoil(
        layers=(Layer(thickness=10.4, shear_wave_velocity=263.0),),
        halfspace=HalfSpace(shear_wave_velocity=1000.0),
    ),
    "two-layers-soft": LayeredSoil(
        layers=(
            Layer(thickness=2.5, shear_wave_velocity=100.0),
            Layer(thickness=6.0, shear_wave_velocity=180.0),
        ),
        halfspace=HalfSpace(shear_wave_velocity=400.0),
    ),
    "two-layers-stiff": LayeredSoil(
        layers=(
            Layer(thickness=4.0, shear_wave_velocity=300.0),
            Layer(thickness=12.0, shear_wave_velocity=600.0),
        ),
        halfspace=HalfSpace(shear_wave_velocity=1500.0),
    ),
}


#: The full form: every band, three distances. The reduced form of the default suite: the
#: bands up to 40 Hz at 10 m against refinement 4 (a sixth of the soil's work).
FULL = {"distance": (3.0, 10.0, 30.0), "f_max": 250.0, "reference": REFERENCE}
REDUCED = {"distance": (10.0,), "f_max": 40.0, "reference": 4.0}


def case(name: str, refinement: float = 1.0, *, distance=FULL["distance"], f_max=250.0):
    """The contract's case of the soil ``name`` at ``refinement`` (8 too: through the case)."""
    arguments = dict(
        scenario="site_w",
        soil=SOILS[name],
        speed=160 / 3.6,
        stiffness_scatter=0.5,
        distance=list(distance),
        grid=BandGrid(f_max=f_max),
    )
    return dataclasses.replace(prediction_case(arguments), refinement=refinement)


def bands(name: str, refinement: float = 1.0, **keywords) -> dict[str, np.ndarray]:
    """The parts of the contract case's prediction."""
    prediction = predict_case(case(name, refinement, **keywords))
    return {part: np.asarray(getattr(prediction, part)) for part in PARTS}


_FRESH = """
import json, resource, sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
import contract_cases
name, refinement, f_max, output = sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
distance = tuple(float(x) for x in sys.argv[6].split(","))
started = time.perf_counter()
values = contract_cases.bands(name, refinement, distance=distance, f_max=f_max)
seconds = time.perf_counter() - started
np.savez(output, **values)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # kB on Linux
print(json.dumps({"seconds": seconds, "peak_bytes": peak}))
"""


def fresh(
    name: str, refinement: float, form: dict, *, environment: dict | None = None
) -> tuple[dict[str, np.ndarray], dict]:
    """:func:`bands` in a fresh process (cold caches, its own peak memory; ``environment``,
    default this process's): the bands and ``{"seconds", "peak_bytes"}``."""
    with tempfile.TemporaryDirectory(prefix="contract_") as folder:
        output = Path(folder) / "bands.npz"
        distance = ",".join(repr(x) for x in form["distance"])
        environment = dict(os.environ if environment is None else environment)
        environment["OPENBLAS_NUM_THREADS"] = "1"
        completed = subprocess.run(
            [sys.executable, "-c", _FRESH, str(Path(__file__).parent), name, repr(refinement)]
            + [repr(form["f_max"]), str(output), distance],
            capture_output=True,
            text=True,
            env=environment,
            cwd=folder,
            check=False,
        )
        if completed.returncode != 0:
            raise RuntimeError(completed.stderr)
        figures = json.loads(completed.stdout.strip().splitlines()[-1])
        with np.load(output) as data:
            return {part: np.array(data[part]) for part in PARTS}, figures


def errors(values: dict, reference: dict) -> dict[str, float]:
    """:func:`relative_error` of every part."""
    return {part: relative_error(values[part], reference[part]) for part in PARTS}


def relative_error(values: np.ndarray, reference: np.ndarray) -> float:
    """max |a/b − 1| over the bands where the reference is not 0 (where it is 0, by the model's
    cut-off of the evanescent quasi-static response, ``values`` must be 0 too: else inf)."""
    zero = reference == 0.0
    if np.any(values[zero] != 0.0):
        return float("inf")
    if np.all(zero):
        return 0.0
    return float(np.max(np.abs(values[~zero] / reference[~zero] - 1.0)))
