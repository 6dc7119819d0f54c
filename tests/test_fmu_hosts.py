"""RailVib.fmu in the patterns integrators use, each in a fresh process (``tests/fmu_hosts.py``).

The FMU is built once, outside this source tree, and every case runs in a fresh Python process
that does not see this tree (``python -P``, a temporary working directory, no PYTHONPATH), as
a user's script or tool would: loops of ``simulate_fmu``, instances from several extractions,
resets, tunable changes, FMU state, libcosim executions, the coupled system as an SSP file,
instantiate/free cycles, two different builds in one process, and bad input with logging off.
Each case's outputs are compared with ``railvib.predict`` of this tree for the same
parameters (relative 1e-9), and every process must exit with code 0: an abort at exit, after
all output was written, fails the test too.

``--fmu-repeats N`` (default 2) sets how many fresh processes run the two-extraction case; the
issue's check is ``pytest tests/test_fmu_hosts.py --fmu-repeats 20``.
"""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pythonfmu", reason="the FMU tests need pythonfmu (pip install -e '.[fmu]')")
pytest.importorskip("fmpy", reason="the FMU tests need fmpy (pip install -e '.[fmu]')")

from fmu_helpers import (  # noqa: E402
    DEFAULTS,
    FreshJobs,
    build_fmu,
    reference,
    signal_arguments,
)

import railvib  # noqa: E402

HOSTS = Path(__file__).resolve().parent / "fmu_hosts.py"
ROOT = HOSTS.parent.parent
RTOL = 1e-9
FMI_OK, FMI_DISCARD, FMI_ERROR = 0, 2, 3
#: The second build's changes (two_builds): its railvib version and its standard scenario's
#: wheel/rail unevenness (formula 26), so that its outputs differ from the first build's.
OTHER_VERSION = "0.1.0+other-build"
OTHER_UNEVENNESS = 0.03e-3


def _other_build(fmu: Path, destination: Path) -> Path:
    """A different build of RailVib.fmu: other railvib code (version) and models, new id."""
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(destination, "w") as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "resources/railvib/__init__.py":
                old = f'__version__ = "{railvib.__version__}"'.encode()
                assert old in data
                data = data.replace(old, f'__version__ = "{OTHER_VERSION}"'.encode())
            elif item.filename == "resources/models/scenarios/standard.toml":
                old = b"unevenness_amplitude = 0.01e-3"
                assert old in data
                data = data.replace(old, f"unevenness_amplitude = {OTHER_UNEVENNESS!r}".encode())
            elif item.filename == "resources/railvib_build.json":
                info = json.loads(data)
                info["build_id"] = "0ther0build0000f"
                data = json.dumps(info).encode()
            target.writestr(item, data)
    return destination


@pytest.fixture(scope="module")
def shipped(tmp_path_factory) -> dict[str, Path]:
    """RailVib.fmu as shipped, the other build, Building.fmu and the coupled system's SSP."""
    import sys

    folder = tmp_path_factory.mktemp("shipped")
    fmu = build_fmu(folder / "RailVib.fmu")
    sys.path.insert(0, str(ROOT / "examples" / "building"))
    sys.path.insert(0, str(ROOT / "examples"))
    from build_building_fmu import build as build_building
    from coupled_system_ssp import write_ssp

    building = build_building(folder / "Building.fmu")
    return {
        "fmu": fmu,
        "other": _other_build(fmu, folder / "RailVibOther.fmu"),
        "ssp": write_ssp(folder / "CoupledSystem.ssp", fmu, building),
    }


@pytest.fixture(scope="module")
def hosts(shipped, tmp_path_factory, request):
    """Every case started at once in the background, one fresh process after the other."""
    fmu = shipped["fmu"]
    repeats = request.config.getoption("--fmu-repeats")
    jobs = {
        "loop": [HOSTS, "loop", fmu],
        "lifecycle": [HOSTS, "lifecycle", fmu],
        "state": [HOSTS, "state", fmu],
        "logging_off": [HOSTS, "logging_off", fmu],
        "two_builds": [HOSTS, "two_builds", fmu, shipped["other"]],
        "cosim": [HOSTS, "cosim", fmu],
        "ssp": [HOSTS, "ssp", shipped["ssp"]],
        "cycles": [HOSTS, "cycles", fmu, 200],
    }
    for index in range(repeats):
        jobs[f"two_extractions_{index}"] = [HOSTS, "two_extractions", fmu]
    runner = FreshJobs(jobs, tmp_path_factory.mktemp("hosts"))
    yield runner
    runner.stop()


def _report(hosts, name: str) -> dict:
    """The case's JSON report; the process must have exited with code 0."""
    completed = hosts.result(name)
    assert completed.returncode == 0, (
        f"{name}: the host process exited with {completed.returncode}\n{completed.stderr[-3000:]}"
    )
    return json.loads(completed.stdout.strip().splitlines()[-1])


def _assert_equal(outputs: dict, expected: dict, what: str) -> None:
    """FMU outputs (``v_total[i]``, ``F_dynamic[i]``, ``v_rms``) against a reference."""
    for name, key in (("v_total", "v_total"), ("F_dynamic", "F_dynamic")):
        values = np.array([outputs[f"{name}[{i}]"] for i in range(1, 26)])
        np.testing.assert_allclose(values, expected[key], rtol=RTOL, err_msg=f"{what}: {name}")
    assert outputs["v_rms"] == pytest.approx(expected["v_rms"], rel=RTOL), what


def _errors(messages: list[dict]) -> list[str]:
    return [m["message"] for m in messages if m["status"] >= FMI_ERROR]


def test_a_loop_of_simulate_fmu_calls_gives_each_speed_its_own_result(hosts):
    runs = _report(hosts, "loop")["runs"]
    assert [run["last_time"] for run in runs] == [1.0, 1.0, 1.0]  # no early stop
    for run in runs:
        _assert_equal(run["outputs"], reference(train_speed=run["train_speed"]), "loop")
    assert len({run["outputs"]["v_rms"] for run in runs}) == 3


@pytest.mark.parametrize("index", [0])
def test_two_extractions_alive_at_once_step_interleaved(hosts, index):
    report = _report(hosts, f"two_extractions_{index}")
    assert report["statuses"] == [FMI_OK] * 6
    assert not _errors(report["messages"])
    _assert_equal(report["outputs"][0], reference(), "first extraction")
    second = reference(distance=30.0, stiffness_scatter=0.2)
    _assert_equal(report["outputs"][1], second, "second extraction")


def test_every_two_extraction_process_exits_cleanly(hosts, request):
    """``--fmu-repeats`` fresh processes of the two-extraction case: exit code 0 each."""
    codes = [
        hosts.result(f"two_extractions_{index}").returncode
        for index in range(request.config.getoption("--fmu-repeats"))
    ]
    assert codes == [0] * len(codes)


def test_tunable_change_reset_and_a_new_instance_after_deleting_the_extraction(hosts):
    report = _report(hosts, "lifecycle")
    assert report["statuses"] == [FMI_OK] * 4
    assert not _errors(report["messages"])
    expected = [
        reference(),
        reference(train_speed=30.0),
        reference(axle_load=150e3, distance=20.0),  # after fmi2Reset: fixed ones set again
        reference(distance=20.0),  # instantiated after the first extraction was deleted
    ]
    for outputs, wanted, what in zip(
        report["outputs"], expected, ("start", "tunable", "reset", "again"), strict=True
    ):
        _assert_equal(outputs, wanted, what)


def _ground_at(t: float, **parameters) -> tuple[float, float]:
    """v_ground, a_ground of the FMU's signal at simulation time t, from this tree's railvib."""
    signal = railvib.passage_signal(**signal_arguments(**parameters))
    v, a = signal.at(signal.start + t - parameters.get("passage_start", 0.0))
    return float(v), float(a)


def test_fmu_state_rolls_back_outputs_and_the_signal(hosts):
    report = _report(hosts, "state")
    assert not _errors(report["messages"])
    names = ("v_ground", "a_ground")
    saved, restored = report["at_save"], report["restored"]
    assert saved == restored  # outputs and the signal's time, as they were
    assert saved == report["from_bytes"]  # a serialised state restores in another instance
    assert report["moved"]["v_rms"] != saved["v_rms"]  # the state really had moved on
    _assert_equal(saved, reference(), "saved")
    # the saved point is t = 0.1 s with passage_start = -1 s; one step after the roll-back
    expected_saved = _ground_at(0.1, passage_start=-1.0)
    expected_next = _ground_at(0.2, passage_start=-1.0)
    assert tuple(saved[n] for n in names) == pytest.approx(expected_saved, rel=1e-12)
    after = report["after_restore_step"]
    assert tuple(after[n] for n in names) == pytest.approx(expected_next, rel=1e-12)


def test_errors_reach_the_host_with_logging_off_and_bad_strings_are_refused(hosts):
    report = _report(hosts, "logging_off")
    quiet = _errors(report["messages"])  # the instance was created with loggingOn = False
    assert any("distance must lie in [1, 200] m, got 500.0" in m for m in quiet)
    assert any("not valid UTF-8" in m and "scenario keeps 'standard'" in m for m in quiet)
    assert any("5000 characters) refused: at most 256" in m for m in quiet)
    assert not [m for m in report["messages"] if m["status"] == FMI_OK]  # no chatter when off
    assert report["statuses"] == [FMI_DISCARD, FMI_DISCARD]  # scenario still refused
    assert report["loud_statuses"] == [FMI_DISCARD, FMI_OK]  # a valid scenario clears it
    assert any("not valid UTF-8" in m for m in _errors(report["loud_messages"]))
    _assert_equal(report["outputs"], reference(), "after the refusal was cleared")


def test_two_different_builds_each_run_their_own_code(hosts):
    report = _report(hosts, "two_builds")
    assert report["statuses"] == [FMI_OK, FMI_OK]
    versions = sorted(entry["railvib"] for entry in report["builds"].values())
    assert versions == sorted([railvib.__version__, OTHER_VERSION])
    files = [entry["file"] for entry in report["builds"].values()]
    assert len(set(files)) == 2  # each build's slave from its own extraction
    _assert_equal(report["outputs"][0], reference(), "first build")
    scenario = railvib.load_scenario("standard")
    irregularities = dataclasses.replace(
        scenario.irregularities, unevenness_amplitude=OTHER_UNEVENNESS
    )
    other = dataclasses.replace(scenario, irregularities=irregularities)
    expected = railvib.predict(
        scenario=other, speed=DEFAULTS["train_speed"], stiffness_scatter=0.5, distance=10.0
    )
    rms = float(np.sqrt(np.sum(np.asarray(expected.total) ** 2)))
    wanted = {
        "v_total": np.ravel(expected.total),
        "F_dynamic": np.ravel(expected.dynamic_load),
        "v_rms": rms,
    }
    _assert_equal(report["outputs"][1], wanted, "second build")


def test_libcosim_executions_one_after_the_other_and_two_slaves_in_one(hosts):
    runs = _report(hosts, "cosim")["runs"]
    assert [run["ok"] for run in runs] == [True] * 4
    expected = [reference(), reference(distance=30.0), reference(), reference(train_speed=30.0)]
    for run, wanted in zip(runs, expected, strict=True):
        _assert_equal(run["outputs"], wanted, "libcosim")


def test_the_coupled_system_as_ssp_gives_one_floor_response_in_fmpy_and_libcosim(hosts):
    report = _report(hosts, "ssp")
    fmpy_run, cosim_run = report["fmpy"], report["libcosim"]
    assert cosim_run["ok"]
    step = 1e-3
    # fmpy labels a row with the step's start, libcosim with its end: the same instants
    np.testing.assert_allclose(np.array(fmpy_run["time"]) + step, cosim_run["time"], atol=1e-12)
    floor = np.array(fmpy_run["v_floor"])
    assert np.abs(floor).max() > 1e-7  # the building moves: the ground signal arrived
    np.testing.assert_allclose(cosim_run["v_floor"], floor, rtol=1e-9, atol=1e-15)


def test_instantiate_free_cycles_keep_memory_bounded(hosts):
    """200 cycles (every 10th initialised and stepped): after 100, below 10 kB per cycle.

    The first hundred cycles warm up the interpreter's and fmpy's allocations (about 4 MB);
    after them RSS grew 1.7 kB per cycle when measured (pythonfmu's wrapper leaks a few small
    objects per instantiate), against 40-50 kB per cycle before each build loaded its slave
    once (issue 11).
    """
    report = _report(hosts, "cycles")
    rss = np.array(report["rss"], dtype=float)  # after every 10th cycle
    growth = rss[-1] - rss[9]
    assert growth < 100 * 10e3, f"RSS grew by {growth / 1e3:.0f} kB over cycles 100-200"
    assert report["sys_path_growth"] == 0
