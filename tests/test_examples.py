"""Tests of examples/: Building.fmu on its own, and the coupled RailVib + Building simulation.

Both FMUs are built once per module in separate processes; the coupled example runs in a fresh
process (libcosim loads both FMUs into it) on a short case.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pythonfmu", reason="the examples need pythonfmu (pip install -e '.[fmu]')")
fmpy = pytest.importorskip("fmpy", reason="the examples need fmpy (pip install -e '.[fmu]')")

from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402
from fmu_helpers import ROOT, run_fresh  # noqa: E402

EXAMPLES = ROOT / "examples"
BUILDING_BUILD = EXAMPLES / "building" / "build_building_fmu.py"
COUPLED = EXAMPLES / "coupled_simulation.py"


def exact_transmissibility(f: float, natural_frequency: float, damping_ratio: float) -> float:
    eta = f / natural_frequency
    two_zeta_eta = 2.0 * damping_ratio * eta
    return math.sqrt((1.0 + two_zeta_eta**2) / ((1.0 - eta**2) ** 2 + two_zeta_eta**2))


@pytest.fixture(scope="module")
def building(tmp_path_factory) -> Path:
    destination = tmp_path_factory.mktemp("building") / "Building.fmu"
    completed = subprocess.run(
        [sys.executable, str(BUILDING_BUILD), "--dest", str(destination)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert completed.returncode == 0, completed.stderr
    return destination


def _sine_response(building: Path, frequency: float, step: float, values: dict) -> np.ndarray:
    """|v_floor| / |v_base| over the last second of a 4 s sine input of ``frequency``."""
    t = np.arange(0.0, 4.0 + step / 2, step)
    signal = np.zeros(t.size, dtype=[("time", float), ("v_base", float)])
    signal["time"] = t
    signal["v_base"] = 1e-3 * np.sin(2 * np.pi * frequency * t)
    result = simulate_fmu(
        str(building),
        start_values=values,
        stop_time=4.0,
        output_interval=step,
        input=signal,
        output=["v_floor"],
    )
    assert result["time"][-1] == pytest.approx(4.0)
    return np.abs(result["v_floor"][result["time"] > 3.0]).max() / 1e-3


def test_building_fmu_is_valid(building):
    assert validate_fmu(str(building)) == []
    md = read_model_description(str(building))
    assert md.modelName == "Building"
    variables = {v.name: v for v in md.modelVariables}
    assert variables["v_base"].causality == "input"
    assert {"v_floor", "a_floor", "drift"} <= {
        v.name for v in md.modelVariables if v.causality == "output"
    }
    for name, start in (("natural_frequency", 10.0), ("damping_ratio", 0.05)):
        assert variables[name].causality == "parameter"
        assert float(variables[name].start) == start
    assert len(md.initialUnknowns) == 3


@pytest.mark.parametrize(("frequency", "tolerance"), [(12.0, 0.02), (24.0, 0.02), (3.0, 0.02)])
def test_building_follows_the_exact_transmissibility(building, frequency, tolerance):
    values = {"natural_frequency": 12.0, "damping_ratio": 0.1}
    ratio = _sine_response(building, frequency, 5e-4, values)
    assert ratio == pytest.approx(exact_transmissibility(frequency, 12.0, 0.1), rel=tolerance)


def test_building_steps_exactly_whatever_the_step(building):
    # a constant input is held exactly by every step size: the same state at common times
    results = []
    for step in (1e-3, 4e-3):
        t = np.array([0.0, 1.0])
        signal = np.zeros(2, dtype=[("time", float), ("v_base", float)])
        signal["time"], signal["v_base"] = t, 1e-3
        results.append(
            simulate_fmu(
                str(building),
                stop_time=0.4,
                output_interval=step,
                input=signal,
                output=["v_floor", "drift"],
            )
        )
    fine, coarse = results
    index = np.searchsorted(fine["time"], coarse["time"] - 1e-9)
    np.testing.assert_allclose(fine["time"][index], coarse["time"], atol=1e-9)
    for name in ("v_floor", "drift"):
        np.testing.assert_allclose(fine[name][index], coarse[name], rtol=1e-9, atol=1e-15)
    assert np.abs(coarse["drift"]).max() > 0.0


def test_building_refuses_a_bad_parameter(building):
    result = simulate_fmu(
        str(building),
        start_values={"natural_frequency": -1.0},
        stop_time=0.1,
        output_interval=0.01,
        output=["v_floor"],
    )
    assert result["time"][-1] < 0.1  # fmi2Discard: fmpy stops early, without an exception


@pytest.fixture(scope="module")
def railvib(built_fmu) -> Path:
    return built_fmu  # the session's one build (tests/conftest.py)


def test_coupled_example_runs_and_the_building_responds_at_its_natural_frequency(
    railvib, building, tmp_path
):
    pytest.importorskip("libcosimpy", reason="the coupled example needs libcosimpy")
    out = tmp_path / "out"
    arguments = [
        COUPLED,
        "--railvib",
        railvib,
        "--building",
        building,
        "--stop-time",
        "3.5",
        "--passage-start",
        "0.25",
        "--speed-kmh",
        "200",
        "--natural-frequency",
        "16",
        "--out",
        out / "coupled.png",
        "--json",
        tmp_path / "summary.json",
    ]
    completed = run_fresh(arguments, tmp_path, timeout=300)
    assert completed.returncode == 0, completed.stdout + completed.stderr
    assert "transmissibility peaks at" in completed.stdout
    png = out / "coupled.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out.iterdir()) == ["coupled.png"]  # no temporary left
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["samples"] == 3501 and summary["stop_time"] == pytest.approx(3.5)
    assert summary["v_ground_max_before_passage"] == 0.0  # zero before passage_start
    assert summary["v_ground_peak"] > 1e-4 and summary["v_floor_peak"] > 1e-6
    peak = summary["transmissibility_peak_frequency"]
    assert abs(peak - 16.0) <= max(1.5 * summary["resolution"], 1.6), summary
    assert summary["transmissibility_peak"] > 3.0  # 1 / (2 zeta) = 10 for the exact oscillator
    assert summary["KB_Fmax_ground"] > 0.0 and summary["KB_Fmax_floor"] > 0.0  # DIN 4150-2
    assert "KB_Fmax" in completed.stdout
    # RailVib.fmu's own building (house_masonry_2storey, storey 1) beside the oscillator
    assert "RailVib.fmu's own building house_masonry_2storey, storey 1" in completed.stdout
    assert summary["KB_Fmax_floor_railvib"] > 0.0
    bands = {name: np.array(values) for name, values in summary["bands"].items()}
    assert bands["f_centre"].size == 25 and bands["f_centre"][-1] == pytest.approx(251.2, rel=1e-3)
    assert np.all(bands["floor_railvib"] > 0.0) and np.all(np.isfinite(bands["floor_railvib"]))
    # the oscillator amplifies the ground in the band of f_n = 16 Hz (|T| = 10 at f_n), not
    # far above it (|T| < 1 above sqrt(2) f_n: at 50 Hz |T| is about 0.12)
    at = {f: int(np.argmin(np.abs(bands["f_centre"] - f))) for f in (16.0, 50.0)}
    ratio = bands["floor_oscillator"] / bands["ground"]
    assert ratio[at[16.0]] > 2.0 and ratio[at[50.0]] < 1.0, ratio


#: (options, what the message says): refused before anything is built (issue 29: each ended in
#: "RuntimeError: libcosim failed at t = 0 ns" without the FMU's message).
COUPLED_REFUSALS = [
    (["--distance", "-5"], "--distance must lie in [1, 200] m, got -5.0"),
    (["--natural-frequency", "0"], "--natural-frequency must lie in [0.1, 200] Hz, got 0.0"),
    (["--scenario", "sitew"], "--scenario must be one of the bundled scenarios"),
    (["--speed-kmh", "500"], "--speed-kmh must lie in [3.6, 360] km/h, got 500.0"),
    (["--distance", "10", "--distance", "20"], "argument --distance: given twice (10, then 20)"),
    (["--railvib-building", "castle"], "--railvib-building: unknown building 'castle'"),
    (["--storey", "3"], "--storey must be an integer in [1, 2] (house_masonry_2storey has 2"),
]


@pytest.mark.parametrize(("options", "message"), COUPLED_REFUSALS)
def test_the_coupled_example_checks_its_options_before_any_work(tmp_path, options, message):
    missing = [tmp_path / "RailVib.fmu", tmp_path / "Building.fmu"]  # built if it got that far
    arguments = [COUPLED, "--railvib", missing[0], "--building", missing[1], *options]
    completed = run_fresh(arguments, tmp_path, timeout=120)
    assert completed.returncode == 2, completed.stdout + completed.stderr
    assert f"coupled_simulation.py: error: {message}" in completed.stderr
    assert "Traceback" not in completed.stderr
    assert not any(path.exists() for path in missing)


def test_the_coupled_example_names_every_missing_package_and_its_extra(tmp_path):
    hide = "import sys, runpy; sys.modules['libcosimpy'] = sys.modules['matplotlib'] = None; "
    run = f"sys.argv = ['c.py']; runpy.run_path({str(COUPLED)!r}, run_name='__main__')"
    completed = run_fresh(["-c", hide + run], tmp_path, timeout=120)
    assert completed.returncode == 2, completed.stderr
    assert (
        "coupled_simulation.py needs libcosimpy, matplotlib, which are not installed: "
        "pip install 'railvib[cosim,plot]'"
    ) in completed.stderr
    assert "Traceback" not in completed.stderr and "ModuleNotFoundError" not in completed.stderr


def test_a_refused_step_ends_the_coupled_run_with_the_fmus_own_message(railvib, building, tmp_path):
    """Where an FMU refuses a step (values set past the example's own checks), the run names
    libcosim's status and the FMU's own message, not a bare "libcosim failed at t = 0 ns"."""
    pytest.importorskip("libcosimpy", reason="the coupled example needs libcosimpy")
    script = (
        "import sys; from pathlib import Path\n"
        f"sys.path.insert(0, {str(EXAMPLES)!r})\n"
        "from coupled_simulation import SimulationError, simulate\n"
        "for values in ({'railvib_values': {'distance': -5.0}},\n"
        "               {'building_values': {'natural_frequency': 0.0}}):\n"
        "    try:\n"
        f"        simulate(Path({str(railvib)!r}), Path({str(building)!r}), stop_time=0.01,"
        " **values)\n"
        "    except SimulationError as error:\n"
        "        print(error)\n"
    )
    completed = run_fresh(["-c", script], tmp_path, timeout=300)
    assert completed.returncode == 0, completed.stderr
    railvib_line, building_line = completed.stdout.strip().splitlines()
    assert railvib_line.startswith("the co-simulation stopped at t = 0 s (libcosim: ")
    assert "railvib: step refused at t = 0 s: distance must lie in [1, 200] m, got -5.0" in (
        railvib_line
    )
    assert "building: step refused: natural_frequency = 0.0 refused: outside its range" in (
        building_line
    )


def test_the_ssp_example_checks_its_files_before_writing(tmp_path):
    script = EXAMPLES / "coupled_system_ssp.py"
    not_an_fmu = tmp_path / "RailVib.fmu"
    not_an_fmu.write_text("not a zip")
    completed = run_fresh([script, "--railvib", not_an_fmu, "--out", tmp_path / "s.ssp"], tmp_path)
    assert completed.returncode == 2
    assert "--railvib must be an FMU (a zip with modelDescription.xml)" in completed.stderr
    completed = run_fresh(
        [script, "--out", tmp_path / "s.txt", "--out", tmp_path / "t.ssp"], tmp_path
    )
    assert completed.returncode == 2 and "argument --out: given twice" in completed.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["RailVib.fmu"]
