"""Bounded resources (issue 29): the case layer's a-priori memory bound holds the measured peak
of a fresh process, and what it cannot hold under the limit is refused before any work: by the
API, the command line (exit 2), a Dask run against its workers' memory limit."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import railvib
from railvib.engine.resources import MEMORY_LIMIT

ROOT = Path(__file__).resolve().parent.parent

#: The child: the bound of one call (railvib.engine.resources, as the case layer computes it)
#: and the peak resident memory of the process that made the call (imports and all).
CHILD = """
import json, sys
import railvib
from railvib.engine.case import prediction_case, signal_case
from railvib.engine.resources import prediction_bytes
from railvib.engine.signal import passage_memory
call, arguments = json.loads(sys.argv[1])
if "points_per_band" in arguments:
    arguments["grid"] = railvib.BandGrid(points_per_band=arguments.pop("points_per_band"))
if call == "predict":
    bound = prediction_bytes(prediction_case(arguments))
    railvib.predict(**arguments)
else:
    bound = passage_memory(signal_case(arguments))
    railvib.passage_signal(**arguments)
# VmHWM: this process's own high-water mark (ru_maxrss also counts the parent's resident
# memory at the fork, which a large pytest process would add)
status = open("/proc/self/status").read().split("VmHWM:")[1].split()[0]
peak = int(status) * 1024
print(json.dumps({"bound": bound, "peak": peak}))
"""

#: The points: the soil's Bessel table (many distances up to the bound), the track's strip
#: tables (a finer grid), a passage's record (a high sampling rate).
POINTS = {
    "distances": ("predict", {"distance": list(np.linspace(5.0, 200.0, 8))}),
    "grid": ("predict", {"scenario": "site_w", "points_per_band": 32}),
    "record": ("passage_signal", {"speed": 20.0, "sampling_rate": 8192.0}),
}


def _measured(name: str, models: Path) -> dict:
    call, arguments = POINTS[name]
    arguments = {"scenario": "standard", "speed": 40.0, "distance": 10.0, **arguments}
    result = subprocess.run(
        [sys.executable, "-c", CHILD, json.dumps([call, arguments])],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "RAILVIB_MODELS": str(models), "PYTHONPATH": str(ROOT)},
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def measured(tmp_path_factory) -> dict:
    """Each point in a fresh process, with models/ copied without its precomputed tables (so
    that every table is computed, as for a new soil)."""
    models = tmp_path_factory.mktemp("models") / "models"
    shutil.copytree(ROOT / "models", models, ignore=shutil.ignore_patterns("tables"))
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {name: pool.submit(_measured, name, models) for name in POINTS}
        return {name: future.result() for name, future in futures.items()}


@pytest.mark.parametrize("name", list(POINTS))
def test_the_bound_holds_the_measured_peak_of_a_fresh_process(measured, name):
    bound, peak = measured[name]["bound"], measured[name]["peak"]
    assert peak <= bound, (name, peak / 1e6, bound / 1e6)
    assert bound < 3.0 * peak  # a bound, not a guess far off: the refusals are not arbitrary


def test_the_bound_grows_with_what_drives_the_cost():
    from railvib.engine.case import prediction_case
    from railvib.engine.resources import prediction_bytes

    def bound(**changes):
        arguments = {"scenario": "standard", "speed": 40.0, "distance": 10.0, **changes}
        return prediction_bytes(prediction_case(arguments))

    reference = bound()
    assert bound(distance=200.0) > reference
    assert bound(distance=list(np.linspace(5.0, 200.0, 50))) > 2 * bound(distance=200.0)
    assert bound(grid=railvib.BandGrid(points_per_band=64)) > 1.5 * reference
    points = railvib.ExcitationPoints(spacing=0.6, length=1000.0)
    assert bound(points=points) > 1.5 * reference


def _undamped_site():
    import dataclasses

    soil = railvib.load_scenario("site_w").soil
    return dataclasses.replace(soil, halfspace=dataclasses.replace(soil.halfspace, damping=0.001))


REFUSED = [
    ("points per band", railvib.predict,
     {"grid": railvib.BandGrid(points_per_band=4096)}, "102401 frequencies (4096 points per band)"),
    ("a soil", railvib.predict, {"scenario": "site_w", "soil": _undamped_site()},
     "a soil with damping down to 0.001"),
    ("a long record", railvib.passage_signal, {"speed": 1.0, "sampling_rate": 100e3},
     "at 100000 Hz"),
    ("a long output", railvib.passage_signal, {"sampling_rate": 100e3, "duration": 1e5},
     "10000000000 samples at 100000 Hz (100000 s"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("what", "call", "changes", "fragment"), REFUSED, ids=[r[0] for r in REFUSED]
)
def test_a_combination_beyond_the_limit_is_refused_before_any_work(what, call, changes, fragment):
    arguments = {"scenario": "standard", "speed": 40.0, "distance": 10.0, **changes}
    arguments["scenario"] = railvib.load_scenario(arguments["scenario"])  # with its tables
    railvib.clear_caches()
    with pytest.raises(railvib.ArgumentError) as caught:
        call(**arguments)
    message = str(caught.value)
    assert "more than railvib's limit of 4 GB" in message and fragment in message, message
    assert float(message.split("about ")[1].split(" GB")[0]) * 1e9 > MEMORY_LIMIT
    assert railvib.cache_info()["entries"] == 0  # nothing was computed


def test_the_command_line_refuses_a_combination_beyond_the_limit_with_exit_2(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "railvib.shells.cli", "predict", "--points-per-band", "4096"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert result.returncode == 2
    assert result.stderr.startswith("railvib: error: predict would need about ")
    assert "4096 points per band" in result.stderr and "Traceback" not in result.stderr


def test_a_dask_sample_beyond_its_workers_memory_limit_is_refused_before_it_runs():
    """A sweep on a cluster whose workers may use 150 MB: every case needs more, the sweep is
    refused naming the case and the limit, and no task reaches the scheduler."""
    distributed = pytest.importorskip("distributed")
    from railvib.analyses.sweep import sweep

    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, memory_limit="150MB",
        dashboard_address=":0",
    ) as cluster:  # fmt: skip
        with pytest.raises(ValueError) as caught:
            sweep(
                scenario="standard",
                speed=[40.0],
                distance=[10.0, 30.0],
                stiffness_scatter=[0.5],
                scheduler=cluster.scheduler_address,
            )
        assert not cluster.scheduler.tasks  # nothing was submitted
    message = str(caught.value)
    assert message.startswith("case 0 (scenario 'standard', speed 144 km/h, distance 10 m")
    budget = 150e6 * 0.95  # memory_limit times Dask's terminate fraction
    assert f"more than a worker may use ({budget / 1e9:.3g} GB" in message, message


def test_an_assessment_whose_records_exceed_the_limit_is_refused_before_any_passage():
    """``railvib assess`` stacks its passages' records: 10 000 seeds at 1024 Hz would need
    about 12 GB; refused before the first passage is computed."""
    from railvib.analyses.assess import passage_assessment

    scenario = railvib.load_scenario("standard")
    railvib.clear_caches()
    with pytest.raises(railvib.ArgumentError) as caught:
        passage_assessment(
            seeds=range(10_000), passages_day=10, scenario=scenario, speed=40.0, distance=10.0
        )
    message = str(caught.value)
    assert message.startswith("the assessment would need about ")
    assert "10000 passages (seeds) of " in message and "fewer seeds" in message
    assert railvib.cache_info()["entries"] == 0
