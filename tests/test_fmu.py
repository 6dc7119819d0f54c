"""Tests of the RailVib FMU (build_fmu.py, fmu_src/): built once, driven by fmpy and libcosimpy.

The FMU is built in a separate process. The bundle itself (railvib/ and models/ inside the FMU)
is tested by simulating it in fresh processes whose import path holds neither this source tree
nor PYTHONPATH; the behaviour tests drive instances in this process through fmpy's low-level
FMU2Slave (the FMU imports its own railvib privately, even here: a test that replaces the
engine's ``predict_case`` replaces it in that copy's model module, :func:`fmu_model`). Outputs are
compared with ``railvib.predict`` of the source tree.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("pythonfmu", reason="the FMU tests need pythonfmu (pip install -e '.[fmu]')")
fmpy = pytest.importorskip("fmpy", reason="the FMU tests need fmpy (pip install -e '.[fmu]')")

from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402
from fmu_helpers import (  # noqa: E402
    BAD_INPUTS,
    DEFAULTS,
    FMI_DISCARD,
    FMI_ERROR,
    FMI_OK,
    OUTPUT_NAMES,
    ROOT,
    FreshJobs,
    Slave,
    assert_outputs_equal,
    build_fmu,
    fmu_messages,
    outputs,
    reference,
    runner_arguments,
    signal_arguments,
)

import railvib  # noqa: E402
from railvib.physics.bands import band_centres  # noqa: E402

HELPERS = Path(__file__).resolve().parent / "fmu_helpers.py"
# Few distinct parameter sets: a prediction costs seconds; references are memoised, and the
# FMU's process-wide cache serves repeated sets to new instances.
FAR = {"distance": 30.0}
FAR_SLOW = {"distance": 30.0, "train_speed": 25.0}
SITE_W = {"scenario": "site_w"}
COSIM_STEP_NS = 100_000_000  # 0.1 s: libcosim counts integer nanoseconds
# The passage as a time signal (issue 8; tested in the block at the end): variables beyond the
# band-spectrum contract above
SIGNAL_PARAMETERS = {"passage_start"}
# measured excitation (issue 15), checked in the block at the end
EXCITATION_PARAMETERS = {"unevenness"} | {f"axle_box_acceleration[{i}]" for i in range(1, 26)}
SITE_PARAMETERS = {"soil"}  # issue 21
BUILDING_PARAMETERS = {"building", "storey"}  # issue 31 (tests/test_fmu_building.py)
TRACK_PARAMETERS = {"track"}  # issue 32, checked in the block at the end
SIGNAL_OUTPUTS = {"v_ground": "m/s", "a_ground": "m/s2"}
# ... and the assessment of that passage (issue 14)
SIGNAL_OUTPUTS |= {"KB_F": "1", "KB_Fmax": "1", "VdB_max": "dB"}
# ... and in a building (issue 31): 25 bands each of v_floor and Lp, and three maxima
BUILDING_OUTPUTS = {
    f"{name}[{i}]": unit for name, unit in (("v_floor", "m/s"), ("Lp", "dB")) for i in range(1, 26)
}
BUILDING_OUTPUTS |= {"LpA_max": "dB", "KB_Fmax_floor": "1", "VdB_max_floor": "dB"}


@pytest.fixture(scope="module")
def fmu(built_fmu) -> Path:
    return built_fmu  # the session's one build (tests/conftest.py)


@pytest.fixture(scope="module")
def unzipdir(fmu, tmp_path_factory) -> Path:
    return Path(fmpy.extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp("unzip"))))


@pytest.fixture(scope="module")
def fresh(fmu, unzipdir, tmp_path_factory):
    """The fresh-process runs, started at once in the background (see FreshJobs)."""
    cosim_good = {
        "initial": {},
        "step_ns": COSIM_STEP_NS,
        "until_ns": 5 * COSIM_STEP_NS,
        "change": FAR,
        "until2_ns": 10 * COSIM_STEP_NS,
    }
    cosim_bad = {"initial": {"train_speed": 150.0}, "step_ns": COSIM_STEP_NS, "until_ns": 5e8}
    folder = tmp_path_factory.mktemp("fresh")
    site = _write_site_soil(folder / "site.toml")
    track = _write_track(folder / "my_track.toml")
    jobs = FreshJobs(
        {
            "bundle": runner_arguments(fmu, {}),
            "cosim": [HELPERS, "cosim", fmu, json.dumps(cosim_good)],
            "early": runner_arguments(fmu, {"train_speed": 150.0}),
            "cycles": [HELPERS, "cycles", unzipdir, 200],
            "cosim_bad": [HELPERS, "cosim", fmu, json.dumps(cosim_bad)],
            "site_soil": runner_arguments(fmu, {"soil": str(site.resolve())}),
            "track_file": runner_arguments(fmu, {"track": str(track.resolve())}),
        },
        folder,
    )
    yield jobs
    jobs.stop()


@pytest.fixture(scope="module")
def model_description(fmu):
    return read_model_description(str(fmu))


@pytest.fixture
def slave(unzipdir, model_description):
    with Slave(unzipdir, model_description) as instance:
        yield instance


def fmu_model(unzipdir: Path):
    """The model module (``railvib_fmu_model``, which the FMI 2.0 and 3.0 slaves share) that
    the instances of the FMU in ``unzipdir`` use in this process (loaded privately, under the
    build's name)."""
    import sys

    build = json.loads((unzipdir / "resources" / "railvib_build.json").read_text())
    return sys.modules[f"_railvib_fmu_{build['build_id']}.railvib_fmu_model"]


def _is_under(path: str | None, folder: Path) -> bool:
    return path is not None and Path(path).resolve().is_relative_to(folder.resolve())


def _computed(instance: Slave) -> int:
    return sum("computed the prediction" in text for _, _, text in instance.messages)


# ----------------------------------------------------------------------------------------------
# The model description and the bundle
# ----------------------------------------------------------------------------------------------


def test_model_description_is_valid_and_complete(fmu, model_description, fresh):
    assert validate_fmu(str(fmu)) == []
    md = model_description
    assert md.modelName == "RailVib"
    assert md.coSimulation.modelIdentifier == "RailVib"
    assert md.defaultExperiment is not None
    assert float(md.defaultExperiment.stopTime) > float(md.defaultExperiment.startTime)
    assert {unit.name for unit in md.unitDefinitions} >= {"m/s", "m", "N", "kg", "Hz", "1"}
    variables = {v.name: v for v in md.modelVariables}
    assert all(v.description for v in md.modelVariables)

    expected = {
        # name: (variability, unit, min, max)
        "train_speed": ("tunable", "m/s", 1.0, 100.0),
        "stiffness_scatter": ("tunable", "1", 0.0, 0.95),
        "distance": ("tunable", "m", 1.0, 200.0),
        "scenario": ("fixed", None, None, None),
        "wheelset_mass": ("fixed", "kg", 0.0, 1e4),
        "axle_load": ("fixed", "N", 0.0, 5e5),
        "realisations": ("fixed", None, 0, 100_000),
        "seed": ("fixed", None, 0, 2**31 - 1),
    }
    parameters = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert parameters == (
        set(expected)
        | SIGNAL_PARAMETERS
        | EXCITATION_PARAMETERS
        | SITE_PARAMETERS
        | BUILDING_PARAMETERS
        | TRACK_PARAMETERS
    )
    for name, (variability, unit, low, high) in expected.items():
        variable = variables[name]
        assert variable.variability == variability, name
        assert variable.unit == unit, name
        if low is not None:
            assert float(variable.min) == low and float(variable.max) == high, name
            assert low <= float(variable.start) <= high, name
        if variable.type == "String":
            assert variable.start == DEFAULTS[name] == "standard"
        else:
            assert float(variable.start) == pytest.approx(DEFAULTS[name], rel=1e-15), name
    assert float(variables["train_speed"].start) == pytest.approx(160 / 3.6, rel=1e-15)

    outputs = [v for v in md.modelVariables if v.causality == "output"]
    names = [v.name for v in outputs]
    assert len(names) == len(set(names))  # the band outputs (v_floor, Lp too) and the others
    assert set(names) == set(OUTPUT_NAMES) | set(SIGNAL_OUTPUTS) | set(BUILDING_OUTPUTS)
    units = {"v_total": "m/s", "v_dynamic": "m/s", "v_static": "m/s", "F_dynamic": "N"}
    units.update(SIGNAL_OUTPUTS)
    units.update({name.split("[")[0]: unit for name, unit in BUILDING_OUTPUTS.items()})
    for variable in outputs:
        base = variable.name.split("[")[0]
        assert variable.unit == {**units, "f_centre": "Hz", "v_rms": "m/s"}[base]
    f_centre = [float(variables[f"f_centre[{i}]"].start) for i in range(1, 26)]
    np.testing.assert_allclose(f_centre, band_centres(), rtol=1e-15)
    calculated = [v for v in outputs if v.variability != "constant"]
    assert (
        len(md.initialUnknowns)
        == len(calculated)
        == (101 + len(SIGNAL_OUTPUTS) + len(BUILDING_OUTPUTS))
    )
    assert len(md.outputs) == len(outputs)


def test_bundle_holds_railvib_models_and_slave(fmu):
    import zipfile

    names = zipfile.ZipFile(fmu).namelist()
    for required in (
        "modelDescription.xml",
        "binaries/linux64/RailVib.so",
        "resources/railvib_fmu.py",
        "resources/railvib_fmu_spec.py",
        "resources/railvib/__init__.py",
        "resources/railvib/engine/predict.py",
        "resources/models/scenarios/standard.toml",
        "resources/models/scenarios/site_w.toml",
    ):
        assert required in names, required
    sources = {p.relative_to(ROOT).as_posix() for p in (ROOT / "railvib").rglob("*.py")}
    assert sources <= {name.removeprefix("resources/") for name in names}


def test_bundled_bytecode_is_that_of_the_bundled_sources(fmu):
    """Every bundled module has the bytecode this interpreter looks for beside it, checked
    against its source's hash (PEP 552): never a stale cache of another source, nor a time
    stamp that extraction would not keep."""
    import importlib.util
    import zipfile

    with zipfile.ZipFile(fmu) as archive:
        names = set(archive.namelist())
        sources = sorted(n for n in names if n.startswith("resources/") and n.endswith(".py"))
        expected = {importlib.util.cache_from_source(name): name for name in sources}
        assert {n for n in names if n.endswith(".pyc")} == set(expected)
        for compiled, source in expected.items():
            data = archive.read(compiled)
            assert data[:4] == importlib.util.MAGIC_NUMBER, compiled
            assert int.from_bytes(data[4:8], "little") == 0b11, compiled  # hash-based, checked
            assert data[8:16] == importlib.util.source_hash(archive.read(source)), compiled


# ----------------------------------------------------------------------------------------------
# Behaviour, through fmpy's low-level API
# ----------------------------------------------------------------------------------------------


def test_outputs_are_valid_right_after_initialisation(slave):
    slave.initialise()
    assert slave.time == 0.0
    assert_outputs_equal(outputs(slave), reference())
    np.testing.assert_allclose(outputs(slave)["f_centre"], band_centres(), rtol=1e-15)
    assert slave.errors() == []


def test_tunable_parameters_changed_between_steps(slave):
    slave.initialise()
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference())
    for change, expected in (({"distance": 30.0}, FAR), ({"train_speed": 25.0}, FAR_SLOW)):
        before = outputs(slave)
        slave.set(**change)
        assert_outputs_equal(outputs(slave), before)  # outputs change at the step
        assert slave.step() == FMI_OK
        assert_outputs_equal(outputs(slave), reference(**expected))
        assert np.any(outputs(slave)["v_total"] != before["v_total"])
    assert slave.errors() == []


def test_step_without_change_does_not_recompute(slave):
    slave.initialise()
    computed = _computed(slave)
    started = time.perf_counter()
    for _ in range(200):
        assert slave.step() == FMI_OK
    per_step = (time.perf_counter() - started) / 200
    assert _computed(slave) == computed
    assert per_step < 2e-3, f"a step without change took {per_step * 1e6:.0f} µs"
    slave.set(distance=30.0)
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference(**FAR))
    computed = _computed(slave)
    slave.set(distance=DEFAULTS["distance"])  # back: from the instance's cache
    assert slave.step() == FMI_OK and _computed(slave) == computed
    assert_outputs_equal(outputs(slave), reference())


def test_monte_carlo_realisations_and_seed(slave):
    values = {"realisations": 2, "seed": 7}
    slave.initialise(**values)
    assert_outputs_equal(outputs(slave), reference(**values))
    assert np.any(outputs(slave)["v_static"] != reference()["v_static"])


def test_two_instances_stay_independent(unzipdir, model_description):
    with (
        Slave(unzipdir, model_description, "first") as first,
        Slave(unzipdir, model_description, "second") as second,
    ):
        first.initialise()
        second.initialise(**SITE_W)
        assert_outputs_equal(outputs(first), reference())
        assert_outputs_equal(outputs(second), reference(**SITE_W))
        first.set(distance=30.0)
        assert first.step() == FMI_OK and second.step() == FMI_OK
        assert_outputs_equal(outputs(first), reference(**FAR))
        assert_outputs_equal(outputs(second), reference(**SITE_W))
        assert second.get("distance") == DEFAULTS["distance"]
        assert second.get("scenario") == "site_w" and first.get("scenario") == "standard"
        first.set(train_speed=math.nan)  # a refusal in one instance leaves the other alone
        assert first.step() == FMI_DISCARD and second.step() == FMI_OK
        assert first.errors() and first.name in first.errors()[-1] and second.errors() == []
        first.free()
        assert second.step() == FMI_OK
        assert_outputs_equal(outputs(second), reference(**SITE_W))


# ----------------------------------------------------------------------------------------------
# Bad input
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "value", "fragments"), BAD_INPUTS)
def test_bad_start_value_is_refused(slave, name, value, fragments):
    slave.initialise(**{name: value})  # the setter returns fmi2OK: pythonfmu has no error
    errors = slave.errors()
    assert errors and all(fragment in errors[0] for fragment in fragments), errors
    assert [s for s, _, t in slave.messages if t == errors[0]] == [FMI_ERROR]
    assert slave.get(name) == DEFAULTS[name]  # refused: the parameter keeps its value
    values = outputs(slave)  # nothing computed while a refusal is pending: 0, never NaN
    assert all(np.all(values[k] == 0.0) for k in ("v_total", "v_static", "F_dynamic", "v_rms"))
    assert slave.step() == FMI_DISCARD  # the importer's error status
    assert slave.time == 0.0
    assert any("step refused" in text and fragments[0] in text for text in slave.errors())
    slave.set(**{name: DEFAULTS[name]})  # a valid value clears the refusal
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference())


def test_bad_tunable_value_between_steps(slave):
    slave.initialise()
    assert slave.step() == FMI_OK
    before = outputs(slave)
    slave.set(train_speed=math.nan)
    assert "train_speed must lie in [1, 100] m/s, got nan" in slave.errors()[-1]
    assert slave.get("train_speed") == DEFAULTS["train_speed"]
    for _ in range(2):
        assert slave.step() == FMI_DISCARD
        assert_outputs_equal(outputs(slave), before)  # unchanged, never NaN
    slave.set(**FAR_SLOW)
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference(**FAR_SLOW))


def test_fixed_parameter_after_initialisation_is_refused(slave):
    slave.initialise()
    slave.set(scenario="site_w")
    assert "fixed parameter" in slave.errors()[-1] and "scenario = 'site_w'" in slave.errors()[-1]
    assert slave.get("scenario") == "standard"
    assert slave.step() == FMI_DISCARD
    slave.set(scenario="standard")  # its own value is accepted and clears the refusal
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference())


def test_prediction_refused_by_railvib_discards_the_step(slave, unzipdir, monkeypatch):
    slave.initialise()
    assert slave.step() == FMI_OK
    before = outputs(slave)

    def refuse(case, **kwargs):
        raise ValueError("speed must lie in (0, 170) m/s, got 30.0")

    monkeypatch.setattr(fmu_model(unzipdir), "predict_case", refuse)
    slave.set(train_speed=30.0)
    assert slave.step() == FMI_DISCARD
    message = slave.errors()[-1]
    assert "railvib.predict refused" in message and "train_speed = 30 m/s" in message
    assert "speed must lie in (0, 170) m/s" in message
    assert_outputs_equal(outputs(slave), before)
    assert slave.step() == FMI_DISCARD  # the same values are not tried again
    monkeypatch.undo()
    slave.set(**FAR_SLOW)
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference(**FAR_SLOW))


def test_non_finite_prediction_never_reaches_the_outputs(slave, unzipdir, monkeypatch):
    def poisoned(case, **kwargs):
        values = np.full(25, 1e-6)
        values[3] = np.nan
        return SimpleNamespace(
            band_centres=band_centres(),
            total=values,
            dynamic=values,
            static=values,
            dynamic_load=np.ones(25),
            floor=None,
            noise=None,
        )

    monkeypatch.setattr(fmu_model(unzipdir), "predict_case", poisoned)
    slave.initialise(distance=12.0)  # a value no test computed: the first prediction fails
    values = outputs(slave)
    assert all(np.all(values[k] == 0.0) for k in ("v_total", "v_static", "F_dynamic"))
    assert "not finite" in slave.errors()[-1]
    assert slave.step() == FMI_DISCARD
    monkeypatch.undo()
    slave.set(**FAR)
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference(**FAR))


def test_simulate_fmu_stopping_early_is_detected(unzipdir):
    messages = []

    def logger(_environment, _instance, status, _category, message):
        messages.append((status, message.decode()))

    good = simulate_fmu(str(unzipdir), stop_time=1.0, output_interval=0.25, output=["v_rms"])
    assert good["time"][-1] == 1.0
    bad = simulate_fmu(
        str(unzipdir),
        start_values={"distance": 500.0},
        stop_time=1.0,
        output_interval=0.25,
        output=["v_rms"],
        debug_logging=True,
        logger=logger,
    )
    assert bad["time"][-1] != 1.0  # no exception: only the last time tells
    assert np.all(np.isfinite(bad["v_rms"]))
    refusal = "distance must lie in [1, 200] m, got 500.0"
    assert any(status == FMI_ERROR and refusal in text for status, text in messages)


# ----------------------------------------------------------------------------------------------
# The FMU as shipped, in fresh processes (started by the ``fresh`` fixture, collected here)
# ----------------------------------------------------------------------------------------------


def test_built_fmu_in_fresh_process_equals_predict(fresh):
    report = fresh.json("bundle")
    assert report["error"] is None, report["error"]
    assert report["complete"] and report["last_time"] == report["stop_time"]
    assert not [m for m in report["messages"] if m["status"] >= FMI_ERROR], report["messages"]
    # the FMU imported the railvib bundled in its resources, not this source tree
    assert _is_under(report["railvib_file"], Path(report["unzipdir"]) / "resources")
    assert not _is_under(report["railvib_file"], ROOT)
    assert report["parameters"]["train_speed"] == DEFAULTS["train_speed"]
    assert_outputs_equal(report["outputs"], reference(), rtol=1e-10)


def test_stopping_early_is_detected_in_fresh_process(fresh):
    report = fresh.json("early")
    assert report["error"] is None  # fmpy does not raise on fmi2Discard ...
    assert report["last_time"] == 0.0 and not report["complete"]  # ... it stops early
    refusal = "train_speed must lie in [1, 100] m/s, got 150.0"
    assert any(refusal in m["message"] for m in report["messages"])
    assert all(math.isfinite(value) for value in report["outputs"].values())


def test_instantiate_free_cycles_keep_memory_bounded(fresh):
    result = fresh.json("cycles")
    growth = result["rss_end"] - result["rss_start"]
    assert growth < 100e6, f"RSS grew by {growth / 1e6:.1f} MB over 200 cycles"
    assert result["sys_path_growth"] == 0  # one resources/ entry on sys.path, not one per cycle


def _cosim_report(fresh, name: str) -> dict:
    completed = fresh.result(name)
    assert completed.returncode == 0, f"the libcosim host died:\n{completed.stderr[-3000:]}"
    report = fresh.json(name)
    if "skip" in report:
        pytest.skip(f"libcosimpy: {report['skip']} (pip install -e '.[cosim]')")
    return report


def test_libcosimpy_runs_the_fmu_with_the_same_outputs(fresh):
    report = _cosim_report(fresh, "cosim")
    assert report["ok"] == [True, True], report
    assert report["times_ns"] == [5 * COSIM_STEP_NS, 10 * COSIM_STEP_NS]
    assert report["state"] == "STOPPED"
    assert_outputs_equal(report["outputs"][0], reference(), rtol=1e-10)
    assert_outputs_equal(report["outputs"][1], reference(**FAR), rtol=1e-10)  # tunable change
    assert report["railvib_file"] and not _is_under(report["railvib_file"], ROOT)


def test_libcosimpy_host_survives_bad_input(fresh):
    report = _cosim_report(fresh, "cosim_bad")  # the process returned: the host survived
    assert report["ok"] == [False] and report["state"] == "ERROR"
    assert report["times_ns"] == [0]
    assert all(
        value == 0.0 or name.startswith("f_centre") for name, value in report["outputs"][0].items()
    )


# ----------------------------------------------------------------------------------------------
# The passage as a time signal: v_ground, a_ground, passage_start (issue 8)
# ----------------------------------------------------------------------------------------------


def _signal(**parameters):
    """railvib.engine.signal.passage_signal for FMU parameter values, at the FMU's sampling rate."""
    from railvib.engine.signal import passage_signal

    return passage_signal(**signal_arguments(**parameters))


def _ground(instance: Slave) -> tuple[float, float]:
    return instance.get("v_ground"), instance.get("a_ground")


def _assert_ground_at(instance: Slave, signal, t: float) -> None:
    """The FMU's v_ground and a_ground are ``signal.at(t)`` to rounding: within 1e-12 of the
    signal's largest |v| and |a|. (This process fills railvib's cache in another order than the
    FMU's copy of railvib: the soil's tables then agree to a few ulp of their largest value, not
    bit for bit, e.g. 3e-16 of the largest |a| after tests/test_checks_once.py.)"""
    v, a = signal.at(t)
    v_fmu, a_fmu = _ground(instance)
    assert v_fmu == pytest.approx(float(v), abs=1e-12 * np.abs(signal.velocity).max())
    assert a_fmu == pytest.approx(float(a), abs=1e-12 * np.abs(signal.acceleration).max())


def _signals_computed(instance: Slave) -> int:
    return sum("computed the ground-velocity signal" in text for _, _, text in instance.messages)


def test_signal_variables_in_model_description(model_description):
    variables = {v.name: v for v in model_description.modelVariables}
    start = variables["passage_start"]
    assert (start.causality, start.variability, start.type) == ("parameter", "tunable", "Real")
    assert start.unit == "s" and float(start.start) == 0.0
    assert float(start.min) == -1e6 and float(start.max) == 1e6
    for name in ("v_ground", "a_ground"):
        variable = variables[name]
        assert (variable.causality, variable.variability) == ("output", "continuous"), name
        assert variable.unit == SIGNAL_OUTPUTS[name] and variable.min is None, name  # signed
        assert variable.description
    assert {"s", "m/s2"} <= {unit.name for unit in model_description.unitDefinitions}


def test_ground_velocity_follows_the_signal_and_is_zero_outside_the_passage(slave):
    slave.initialise(passage_start=1.0)
    expected = _signal()
    assert _ground(slave) == (0.0, 0.0)  # t = 0: before the passage
    step = 0.01
    times, values = [], []
    stop = 1.0 + expected.duration + 0.5
    while slave.time < stop:
        assert slave.step(step) == FMI_OK
        times.append(slave.time)
        values.append(_ground(slave))
    times, values = np.array(times), np.array(values)
    v_ref, a_ref = expected.at(times - 1.0 + expected.start)
    peak = np.abs(expected.velocity).max()
    np.testing.assert_allclose(values[:, 0], v_ref, rtol=0, atol=1e-9 * peak)
    np.testing.assert_allclose(values[:, 1], a_ref, rtol=0, atol=1e-9 * np.abs(a_ref).max())
    before, after = times <= 1.0, times > 1.0 + expected.duration
    assert before.sum() >= 99 and after.sum() >= 40
    assert np.all(values[before] == 0.0) and np.all(values[after] == 0.0)
    during = values[~before & ~after, 0]
    assert np.abs(during).max() > 0.5 * peak
    # the first axle passes the receiver -start after passage_start
    assert expected.start == pytest.approx(
        -50.0 / DEFAULTS["train_speed"] - expected.settings["margin"]
    )
    assert slave.errors() == []


def test_step_size_does_not_change_the_ground_velocity(unzipdir):
    results = [
        simulate_fmu(
            str(unzipdir),
            start_values={"passage_start": 0.25},
            stop_time=2.0,
            output_interval=interval,
            output=["v_ground", "a_ground"],
        )
        for interval in (0.004, 0.01)
    ]
    for result in results:
        assert result["time"][-1] == pytest.approx(2.0)
    fine, coarse = results
    common = np.round(coarse["time"] / 0.02, 9) % 1 == 0  # multiples of 0.02 s
    index = np.searchsorted(fine["time"], coarse["time"][common] - 1e-9)
    np.testing.assert_allclose(fine["time"][index], coarse["time"][common], atol=1e-9)
    for name in ("v_ground", "a_ground"):
        scale = np.abs(coarse[name]).max()
        assert scale > 0.0
        np.testing.assert_allclose(fine[name][index], coarse[name][common], atol=1e-9 * scale)


def test_passage_start_is_tunable_without_recomputing(slave):
    slave.initialise()
    expected = _signal()
    slave.get("v_ground")  # the signal is made when first read (or taken from the cache)
    computed = _signals_computed(slave)
    for _ in range(50):
        assert slave.step(0.01) == FMI_OK
    _assert_ground_at(slave, expected, 0.5 + expected.start)
    v_now = slave.get("v_ground")
    slave.set(passage_start=0.3)  # takes effect at the next step, like every tunable parameter
    assert slave.get("v_ground") == v_now
    assert slave.step(0.01) == FMI_OK
    _assert_ground_at(slave, expected, 0.51 - 0.3 + expected.start)
    slave.set(passage_start=100.0)  # the passage has not begun yet
    assert slave.step(0.01) == FMI_OK and _ground(slave) == (0.0, 0.0)
    assert _signals_computed(slave) == computed
    started = time.perf_counter()
    for _ in range(200):
        assert slave.step(0.001) == FMI_OK
    assert (time.perf_counter() - started) / 200 < 2e-3
    assert slave.errors() == []


def test_seed_and_parameters_change_the_signal(slave):
    slave.initialise(seed=7, passage_start=-1.0)  # one second into the passage at t = 0
    seven = _signal(seed=7)
    _assert_ground_at(slave, seven, 1.0 + seven.start)  # t = 0 is 1 s after passage_start
    default = _signal()
    v = seven.at(1.0 + seven.start)[0]
    assert not np.isclose(float(default.at(1.0 + default.start)[0]), float(v))
    assert_outputs_equal(outputs(slave), reference(seed=7))  # bands: the expectation
    slave.set(distance=30.0)
    assert slave.step(0.01) == FMI_OK
    far = _signal(seed=7, distance=30.0)
    _assert_ground_at(slave, far, 1.01 + far.start)


# ----------------------------------------------------------------------------------------------
# Tool-chain validation: the cross-check submission (build_fmu.py --cross-check)
# ----------------------------------------------------------------------------------------------


def test_cross_check_submission_is_valid_and_reproduced(fmu, tmp_path):
    import csv
    import sys

    sys.path.insert(0, str(ROOT / "fmu_src"))
    from fmpy.cross_check.validate_vendor_repo import read_csv
    from railvib_fmu_crosscheck import check_submission, compare_result, write_submission

    # the FMU as shipped, with its tables, is over the cross-check repository's 10 MB limit
    oversized = write_submission(fmu, tmp_path / "with_tables", version=railvib.__version__)
    assert [p for p in check_submission(oversized) if "larger than 10 MB" in p]
    # so the submission's FMU is built without them (build_fmu.py --cross-check does this)
    lean = build_fmu(tmp_path / "lean" / "RailVib.fmu", "--no-tables")
    assert lean.stat().st_size < 0.2 * fmu.stat().st_size
    model = write_submission(lean, tmp_path, version=railvib.__version__)
    assert model.relative_to(tmp_path).parts[:3] == ("fmus", "2.0", "cs")
    names = {p.name for p in model.iterdir()}
    assert names == {"RailVib.fmu", "RailVib_ref.csv", "RailVib_ref.opt", "ReadMe.md"}
    with open(model / "RailVib_ref.csv") as stream:
        header = stream.readline().strip().split(",")
        rows = list(csv.reader(stream))
    assert header[0] == '"time"' and 1 < len(header) <= 11
    assert all(name.startswith('"') and name.endswith('"') for name in header)
    # the reference is railvib's, not the FMU's: v_rms is predict's
    v_rms = float(rows[0][header.index('"v_rms"')])
    assert v_rms == pytest.approx(reference()["v_rms"], rel=1e-11)
    result_file = tmp_path / "result.csv"
    assert check_submission(model, result_file=result_file) == []
    # a reference that the FMU does not reproduce is caught, by the comparison check_submission
    # made, with the result of its fresh process (not simulated again)
    text = (model / "RailVib_ref.csv").read_text().splitlines()
    column = header.index('"v_rms"')
    broken = [text[0]]
    for line in text[1:]:
        values = line.split(",")
        values[column] = repr(1.5 * float(values[column]))
        broken.append(",".join(values))
    (model / "RailVib_ref.csv").write_text("\n".join(broken) + "\n")
    problems = compare_result(model, read_csv(str(result_file)))
    assert any("v_rms" in problem for problem in problems), problems


# ----------------------------------------------------------------------------------------------
# Assessment outputs: KB_F, KB_Fmax, VdB_max of the passage v_ground plays (issue 14)
# ----------------------------------------------------------------------------------------------


def test_assessment_outputs_in_model_description(model_description):
    variables = {v.name: v for v in model_description.modelVariables}
    expected = {"KB_F": ("1", "continuous"), "KB_Fmax": ("1", "discrete")}
    expected["VdB_max"] = ("dB", "discrete")
    for name, (unit, variability) in expected.items():
        variable = variables[name]
        assert variable.causality == "output" and variable.variability == variability
        assert variable.unit == unit
    assert "1 uin/s" in variables["VdB_max"].description


def test_assessment_outputs_equal_railvib_assess_of_the_signal(slave):
    from railvib.analyses.assess import kb_f, vdb_max

    slave.initialise(passage_start=0.0)
    signal = _signal()
    rate = signal.sampling_rate
    record = np.concatenate([signal.velocity, np.zeros(int(rate))])  # 1 s of silence after it
    kb = kb_f(record, rate)
    assert slave.get("KB_Fmax") == pytest.approx(float(kb.max()), rel=1e-12)
    assert slave.get("VdB_max") == pytest.approx(float(vdb_max(record, rate)), rel=1e-12)
    checked = 0
    for _ in range(int(signal.duration / 0.25)):
        assert slave.step(0.25) == FMI_OK
        position = slave.time * rate  # seconds into the window, in samples
        k = int(position)
        w = position - k
        expected = (1.0 - w) * kb[k] + w * kb[k + 1]
        assert slave.get("KB_F") == pytest.approx(expected, rel=1e-9, abs=1e-15)
        checked += expected > 0.01
    assert checked > 3  # the passage was really there
    assert 0.0 < slave.get("KB_Fmax") < 10.0


# ----------------------------------------------------------------------------------------------
# Measured excitation: unevenness spectrum and axle-box accelerations (issue 15)
# ----------------------------------------------------------------------------------------------


def _predict_with(**excitation) -> dict:
    prediction = railvib.predict(
        scenario=railvib.load_scenario("standard"),
        speed=DEFAULTS["train_speed"],
        stiffness_scatter=0.5,
        distance=10.0,
        **excitation,
    )
    total = np.ravel(prediction.total)
    return {
        "v_total": total,
        "F_dynamic": np.ravel(prediction.dynamic_load),
        "v_rms": float(np.sqrt(np.sum(total**2))),
    }


def test_unevenness_spectrum_and_axle_box_accelerations_equal_predict(
    slave, unzipdir, model_description
):
    slave.set(unevenness="iso3095")
    slave.initialise()
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), _predict_with(unevenness="iso3095"), rtol=1e-9)
    acceleration = np.linspace(0.5, 3.0, 25)  # m/s², band by band
    with Slave(unzipdir, model_description, "axle-box") as other:
        other.set(**{f"axle_box_acceleration[{i + 1}]": a for i, a in enumerate(acceleration)})
        other.initialise()
        assert other.step() == FMI_OK
        wanted = _predict_with(axle_box_acceleration=acceleration)
        assert_outputs_equal(outputs(other), wanted, rtol=1e-9)
        # the paper's route of section 5.1: each band's load is m_W a (1500 kg, the scenario's)
        np.testing.assert_allclose(outputs(other)["F_dynamic"], 1500.0 * acceleration, rtol=1e-12)


def test_excitation_parameters_in_model_description(model_description):
    variables = {v.name: v for v in model_description.modelVariables}
    unevenness = variables["unevenness"]
    assert (unevenness.type, unevenness.variability, unevenness.start) == (
        "String",
        "fixed",
        "paper",
    )
    for i in range(1, 26):
        variable = variables[f"axle_box_acceleration[{i}]"]
        assert (variable.unit, variable.variability) == ("m/s2", "fixed")
        assert float(variable.start) == 0.0
        assert float(variable.min) == 0.0 and float(variable.max) == 1e4


def test_bad_unevenness_is_refused(slave):
    slave.set(unevenness="no_such_spectrum")
    assert "unevenness = 'no_such_spectrum' refused" in slave.errors()[-1]
    assert "'iso3095'" in slave.errors()[-1]
    slave.initialise()
    assert slave.step() == FMI_DISCARD


# ----------------------------------------------------------------------------------------------
# The site's soil: a soil of models/soils or a soil file (issue 21)
# ----------------------------------------------------------------------------------------------

SITE_SOIL = railvib.LayeredSoil(
    layers=(railvib.Layer(thickness=6.5, shear_wave_velocity=210.0, damping=0.03),),
    halfspace=railvib.HalfSpace(shear_wave_velocity=650.0, density=2250.0),
)


def _write_site_soil(path: Path) -> Path:
    """A soil file as ``railvib fit-soil --output`` writes it."""
    from railvib.io.soil_toml import soil_toml

    path.write_text(soil_toml(SITE_SOIL, "a fitted site"), encoding="utf-8")
    return path


def test_soil_parameter_in_model_description(model_description):
    (soil,) = [v for v in model_description.modelVariables if v.name == "soil"]
    assert (soil.type, soil.causality, soil.variability) == ("String", "parameter", "fixed")
    assert soil.start in ("", None)


def test_soil_parameter_by_name_equals_predict_with_that_soil(slave):
    slave.set(soil="site_w")
    slave.initialise()
    assert slave.step() == FMI_OK
    wanted = _predict_with(soil=railvib.load_soil("site_w"))
    assert_outputs_equal(outputs(slave), wanted, rtol=1e-9)
    assert not np.allclose(wanted["v_total"], _predict_with()["v_total"], rtol=0.05)


def test_soil_file_in_a_fresh_process_equals_predict(fresh):
    """The shipped FMU, in a fresh host process, with an absolute path to a soil file."""
    completed = fresh.result("site_soil")
    assert completed.returncode == 0, completed.stderr[-3000:]
    report = fresh.json("site_soil")
    assert report["error"] is None, report["error"]
    assert report["complete"]
    assert_outputs_equal(report["outputs"], _predict_with(soil=SITE_SOIL), rtol=1e-10)


@pytest.mark.parametrize(
    "value, fragment",
    [
        ("no_such_soil", "unknown soil 'no_such_soil'"),
        ("site.toml", "must be a name in models/soils or the absolute path of a soil file"),
        ("/no/such/site.toml", "does not exist"),
    ],
)
def test_bad_soil_is_refused(slave, value, fragment):
    slave.set(soil=value)
    assert f"soil = {value!r} refused" in slave.errors()[-1]
    assert fragment in slave.errors()[-1]
    slave.initialise()
    assert slave.step() == FMI_DISCARD


def test_a_soil_that_would_exhaust_the_memory_is_refused(slave, tmp_path):
    """Issue 29: a soil file with a half-space damping of 0.001 makes the track's strip tables
    of the standard grid about 30 GB; the FMU refuses the step (the case layer's memory
    bound) instead of taking the host with it."""
    import dataclasses

    from railvib.io.soil_toml import soil_toml

    halfspace = dataclasses.replace(SITE_SOIL.halfspace, damping=0.001)
    path = tmp_path / "undamped.toml"
    path.write_text(soil_toml(dataclasses.replace(SITE_SOIL, halfspace=halfspace), "undamped"))
    slave.set(soil=str(path))
    slave.initialise()
    assert slave.step() == FMI_DISCARD
    message = slave.errors()[-1]
    assert "railvib.predict refused the parameters" in message
    assert "more than railvib's limit of 4 GB" in message


# ----------------------------------------------------------------------------------------------
# The track: a measure at the track switched on (issue 32)
# ----------------------------------------------------------------------------------------------

#: A track file of the user's: the soft under-ballast mat with another stiffness and its own
#: support errors (the excitation a track file may carry).
TRACK_FILE = """description = "a user's under-ballast mat"
factory = "ballast_track"
mat_stiffness = 9.0e7  # N/m^2
mat_loss_factor = 0.1  # 1

[excitation]
sleeper_amplitude = 0.006e-3  # m
"""


def _write_track(path: Path) -> Path:
    path.write_text(TRACK_FILE, encoding="utf-8")
    return path


def test_track_parameter_in_model_description(model_description):
    (track,) = [v for v in model_description.modelVariables if v.name == "track"]
    assert (track.type, track.causality, track.variability) == ("String", "parameter", "fixed")
    assert track.start in ("", None)


def test_track_parameter_by_name_equals_predict_on_that_track(slave):
    slave.set(track="ballast_mat_soft")
    slave.initialise()
    assert slave.step() == FMI_OK
    wanted = _predict_with(track=railvib.load_track("ballast_mat_soft"))
    assert_outputs_equal(outputs(slave), wanted, rtol=1e-9)
    assert not np.allclose(wanted["v_total"], _predict_with()["v_total"], rtol=0.05)


def test_track_file_in_a_fresh_process_equals_predict(fresh, tmp_path):
    """The shipped FMU, in a fresh host process, with an absolute path to a track file that
    carries its own excitation."""
    completed = fresh.result("track_file")
    assert completed.returncode == 0, completed.stderr[-3000:]
    report = fresh.json("track_file")
    assert report["error"] is None, report["error"]
    assert report["complete"]
    track = railvib.load_track(_write_track(tmp_path / "my_track.toml"))
    assert track.excitation.sleeper_amplitude == 0.006e-3
    assert_outputs_equal(report["outputs"], _predict_with(track=track), rtol=1e-10)


@pytest.mark.parametrize(
    "value, fragment",
    [
        ("no_such_track", "unknown track 'no_such_track'; available in"),
        ("my_track.toml", "must be a name in models/tracks or the absolute path of a track file"),
        ("/no/such/track.toml", "does not exist"),
    ],
)
def test_bad_track_is_refused(slave, value, fragment):
    slave.set(track=value)
    assert f"track = {value!r} refused" in slave.errors()[-1]
    assert fragment in slave.errors()[-1]
    slave.initialise()
    assert slave.step() == FMI_DISCARD


def test_a_refused_track_file_names_its_key_and_range(slave, tmp_path):
    path = tmp_path / "bad_track.toml"
    path.write_text(TRACK_FILE.replace("mat_stiffness = 9.0e7", "mat_stiffness = -9.0e7"))
    slave.set(track=str(path))
    message = slave.errors()[-1]
    assert f"track = {str(path)!r} refused" in message
    assert "bad_track.toml: mat_stiffness: must lie in (0, inf] N/m^2, got -90000000.0" in message


# ----------------------------------------------------------------------------------------------
# Builds that cannot share the process are refused, naming both sides (issue 16)
# ----------------------------------------------------------------------------------------------


def test_a_build_for_another_numpy_is_refused_with_both_versions(fmu, tmp_path):
    import zipfile

    other = tmp_path / "RailVibOldNumpy.fmu"
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(other, "w") as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "resources/railvib_build.json":
                info = json.loads(data)
                info.update(build_id="01dnumpy0000000f", numpy="1.26.4")
                data = json.dumps(info).encode()
            target.writestr(item, data)
    folder = Path(fmpy.extract(str(other), unzipdir=str(tmp_path / "unzip")))
    description = read_model_description(str(folder))
    with pytest.raises(Exception, match="Failed to instantiate"):
        Slave(folder, description, "old-numpy")
    messages = [text for _, _, text in fmu_messages("old-numpy")]
    assert any("numpy 1.26.4" in m and np.__version__ in m for m in messages), messages


def test_outputs_read_after_terminate_keep_their_values(slave):
    slave.initialise(passage_start=-1.0)
    assert slave.step() == FMI_OK
    before = _ground(slave)
    assert before != (0.0, 0.0)
    slave.fmu.terminate()  # fmi2GetReal is allowed in the terminated state
    assert _ground(slave) == before
    slave._initialised = False  # terminated already: free() must not terminate again


def test_a_state_with_a_roughness_spectrum_runs_in_another_instance(
    slave, unzipdir, model_description
):
    """A serialised state names its unevenness by value; the instance it is restored into reads
    that spectrum when it needs it (it had never been set there)."""
    slave.initialise(unevenness="iso3095", distance=FAR["distance"])
    assert slave.step() == FMI_OK
    state = slave.fmu.getFMUState()
    serialised = bytes(slave.fmu.serializeFMUState(state))
    slave.fmu.freeFMUState(state)
    wanted = outputs(slave)
    with Slave(unzipdir, model_description, "state-copy") as other:
        other.initialise(distance=12.0)
        restored = other.fmu.deserializeFMUState(serialised)
        other.fmu.setFMUState(restored)
        other.fmu.freeFMUState(restored)
        other.set(distance=FAR["distance"] + 1.0)  # a new prediction with the state's spectrum
        assert other.step() == FMI_OK, other.errors()
        other.set(distance=FAR["distance"])
        assert other.step() == FMI_OK, other.errors()
        assert_outputs_equal(outputs(other), wanted)
