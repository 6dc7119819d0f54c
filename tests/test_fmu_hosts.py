"""RailVib.fmu and RailVib-fmi3.fmu in the patterns integrators use, each in a fresh process.

Both FMUs (FMI 2.0 and FMI 3.0) are built once, outside this source tree, and every case of
``tests/fmu_hosts.py`` runs for each of them (the tests are parametrised by ``fmi``; libcosim
and the SSP system are FMI 2.0 only: libcosimpy 0.0.6 runs FMI 1.0/2.0, adding an FMI 3.0
FMU crashed its process with SIGSEGV when tried) in a fresh Python process
that does not see this tree (``python -P``, a temporary working directory, no PYTHONPATH), as
a user's script or tool would: loops of ``simulate_fmu``, instances from several extractions,
resets, tunable changes, FMU state, libcosim executions, the coupled system as an SSP file,
instantiate/free cycles, two different builds in one process, and bad input with logging off.
Each case's outputs are compared with ``railvib.predict`` of this tree for the same
parameters (relative 1e-9), and every process must exit with code 0: an abort at exit, after
all output was written, fails the test too.

Two cases are new with FMI 3.0: an FMI 2.0 and an FMI 3.0 RailVib alive in one process (every
output equal, to each other and to railvib), and FMI 3.0 calls a host should not make (each
refused with a message, none fatal).

``--fmu-repeats N`` (default 2) sets how many fresh processes run the two-extraction case (per
FMI version); the issue's check is ``pytest tests/test_fmu_hosts.py --fmu-repeats 20``.
"""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pythonfmu", reason="the FMU tests need pythonfmu (pip install -e '.[fmu]')")
pytest.importorskip("pythonfmu3", reason="the FMU tests need pythonfmu3 (pip install -e '.[fmu]')")
pytest.importorskip("fmpy", reason="the FMU tests need fmpy (pip install -e '.[fmu]')")

from fmu_helpers import (  # noqa: E402
    DEFAULTS,
    FreshJobs,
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


VERSIONS = (2, 3)
#: The cases that run for both FMI versions.
BOTH = ("loop", "lifecycle", "state", "logging_off", "cycles", "building")
#: Instantiate/free cycles per FMI version: the warm-up, then 100 cycles that are measured.
CYCLES = {2: 200, 3: 300}


@pytest.fixture(scope="module")
def shipped(built_fmu, built_fmu3, tmp_path_factory) -> dict[str, Path]:
    """RailVib.fmu and RailVib-fmi3.fmu as shipped, another build of each, Building.fmu and
    the coupled system's SSP."""
    import sys

    folder = tmp_path_factory.mktemp("shipped")
    fmu, fmu3 = built_fmu, built_fmu3  # the session's builds (tests/conftest.py)
    sys.path.insert(0, str(ROOT / "examples" / "building"))
    sys.path.insert(0, str(ROOT / "examples"))
    from build_building_fmu import build as build_building
    from coupled_system_ssp import write_ssp

    building = build_building(folder / "Building.fmu")
    return {
        "fmu": fmu,
        "other": _other_build(fmu, folder / "RailVibOther.fmu"),
        "fmu3": fmu3,
        "other3": _other_build(fmu3, folder / "RailVibOther-fmi3.fmu"),
        "ssp": write_ssp(folder / "CoupledSystem.ssp", fmu, building),
    }


@pytest.fixture(scope="module")
def hosts(shipped, tmp_path_factory, request):
    """Every case started at once in the background, one fresh process after the other."""
    repeats = request.config.getoption("--fmu-repeats")
    fmus = {2: shipped["fmu"], 3: shipped["fmu3"]}
    others = {2: shipped["other"], 3: shipped["other3"]}
    jobs = {
        "fmi2_and_fmi3": [HOSTS, "fmi2_and_fmi3", fmus[2], fmus[3]],
        "bad_calls": [HOSTS, "bad_calls", fmus[3]],
        "cosim": [HOSTS, "cosim", fmus[2]],
        "ssp": [HOSTS, "ssp", shipped["ssp"]],
    }
    for fmi, fmu in fmus.items():
        for case in BOTH:
            jobs[f"{case}_{fmi}"] = [HOSTS, case, fmu, *([CYCLES[fmi]] if case == "cycles" else [])]
        jobs[f"two_builds_{fmi}"] = [HOSTS, "two_builds", fmu, others[fmi]]
        for index in range(repeats):
            jobs[f"two_extractions_{fmi}_{index}"] = [HOSTS, "two_extractions", fmu]
    runner = FreshJobs(jobs, tmp_path_factory.mktemp("hosts"), workers=2)
    yield runner
    runner.stop()


def _report(hosts, name: str) -> dict:
    """The case's JSON report; the process must have exited with code 0."""
    completed = hosts.result(name)
    assert completed.returncode == 0, (
        f"{name}: the host process exited with {completed.returncode}\n{completed.stderr[-3000:]}"
    )
    return json.loads(completed.stdout.strip().splitlines()[-1])


def _assert_equal(outputs: dict, expected: dict, what: str, *, rtol: float = RTOL) -> None:
    """FMU outputs (``v_total[i]``, ``F_dynamic[i]``, ``v_rms``, and any other band output of
    ``expected``) against a reference."""
    for name in ("v_total", "F_dynamic", "v_dynamic", "v_static", "f_centre", "v_floor", "Lp"):
        if name not in expected or f"{name}[1]" not in outputs:
            continue
        values = np.array([outputs[f"{name}[{i}]"] for i in range(1, 26)])
        np.testing.assert_allclose(values, expected[name], rtol=rtol, err_msg=f"{what}: {name}")
    assert outputs["v_rms"] == pytest.approx(expected["v_rms"], rel=rtol), what


def _errors(messages: list[dict]) -> list[str]:
    return [m["message"] for m in messages if m["status"] >= FMI_ERROR]


@pytest.mark.parametrize("fmi", VERSIONS)
def test_a_loop_of_simulate_fmu_calls_gives_each_speed_its_own_result(hosts, fmi):
    runs = _report(hosts, f"loop_{fmi}")["runs"]
    assert [run["last_time"] for run in runs] == [1.0, 1.0, 1.0]  # no early stop
    for run in runs:
        _assert_equal(run["outputs"], reference(train_speed=run["train_speed"]), "loop")
    assert len({run["outputs"]["v_rms"] for run in runs}) == 3


@pytest.mark.parametrize("fmi", VERSIONS)
def test_two_extractions_alive_at_once_step_interleaved(hosts, fmi):
    report = _report(hosts, f"two_extractions_{fmi}_0")
    assert report["statuses"] == [FMI_OK] * 6
    assert not _errors(report["messages"])
    _assert_equal(report["outputs"][0], reference(), "first extraction")
    second = reference(distance=30.0, stiffness_scatter=0.2)
    _assert_equal(report["outputs"][1], second, "second extraction")


@pytest.mark.parametrize("fmi", VERSIONS)
def test_every_two_extraction_process_exits_cleanly(hosts, request, fmi):
    """``--fmu-repeats`` fresh processes of the two-extraction case: exit code 0 each."""
    codes = [
        hosts.result(f"two_extractions_{fmi}_{index}").returncode
        for index in range(request.config.getoption("--fmu-repeats"))
    ]
    assert codes == [0] * len(codes)


@pytest.mark.parametrize("fmi", VERSIONS)
def test_tunable_change_reset_and_a_new_instance_after_deleting_the_extraction(hosts, fmi):
    report = _report(hosts, f"lifecycle_{fmi}")
    assert report["statuses"] == [FMI_OK] * 4
    assert not _errors(report["messages"])
    expected = [
        reference(),
        reference(train_speed=30.0),
        reference(axle_load=150e3, distance=20.0),  # after fmi2Reset/fmi3Reset: fixed ones again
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


@pytest.mark.parametrize("fmi", VERSIONS)
def test_fmu_state_rolls_back_outputs_and_the_signal(hosts, fmi):
    report = _report(hosts, f"state_{fmi}")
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


@pytest.mark.parametrize("fmi", VERSIONS)
def test_errors_reach_the_host_with_logging_off_and_bad_strings_are_refused(hosts, fmi):
    report = _report(hosts, f"logging_off_{fmi}")
    quiet = _errors(report["messages"])  # the instance was created with loggingOn = False
    assert any("distance must lie in [1, 200] m, got 500.0" in m for m in quiet)
    assert any("not valid UTF-8" in m and "scenario keeps 'standard'" in m for m in quiet)
    assert any("5000 characters) refused: at most 256" in m for m in quiet)
    assert not [m for m in report["messages"] if m["status"] == FMI_OK]  # no chatter when off
    assert report["statuses"] == [FMI_DISCARD, FMI_DISCARD]  # scenario still refused
    assert report["loud_statuses"] == [FMI_DISCARD, FMI_OK]  # a valid scenario clears it
    assert any("not valid UTF-8" in m for m in _errors(report["loud_messages"]))
    _assert_equal(report["outputs"], reference(), "after the refusal was cleared")


@pytest.mark.parametrize("fmi", VERSIONS)
def test_two_different_builds_each_run_their_own_code(hosts, fmi):
    report = _report(hosts, f"two_builds_{fmi}")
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


@pytest.mark.parametrize("fmi", VERSIONS)
def test_instantiate_free_cycles_keep_memory_bounded(hosts, fmi):
    """Instantiate/free cycles (every 10th initialised and stepped): over the last 100, below
    10 kB per cycle.

    The first cycles warm up the interpreter's and fmpy's allocations: about 4 MB over 100
    cycles for FMI 2.0, after which RSS grew 1.7 kB per cycle when measured (pythonfmu's
    wrapper leaks a few small objects per instantiate), against 40-50 kB per cycle before each
    build loaded its slave once (issue 11); for FMI 3.0 the warm-up lasts about 120 cycles
    (10-50 kB per cycle), after which RSS grew 0.1 kB per cycle over 600 cycles when measured.
    """
    report = _report(hosts, f"cycles_{fmi}")
    rss = np.array(report["rss"], dtype=float)  # after every 10th cycle
    growth = rss[-1] - rss[-11]
    last = f"{CYCLES[fmi] - 100}-{CYCLES[fmi]}"
    assert growth < 100 * 10e3, f"RSS grew by {growth / 1e3:.0f} kB over cycles {last}"
    assert report["sys_path_growth"] == 0


def test_an_fmi2_and_an_fmi3_railvib_in_one_process_give_the_same_outputs(hosts):
    """Every output (bands, v_ground, a_ground, the assessment) of the two, alive at once in
    one process with the passage on: equal to each other and to railvib to 1e-12."""
    report = _report(hosts, "fmi2_and_fmi3")
    assert report["statuses"] == [FMI_OK] * 6
    assert report["builds"] == ["pythonfmu", "pythonfmu3"]  # each loaded its own code
    assert not _errors(report["messages"][0]) and not _errors(report["messages"][1])
    values = {"passage_start": -1.0, "distance": 15.0}
    expected = reference(distance=15.0)
    for step, (two, three) in enumerate(zip(*report["outputs"], strict=True), start=1):
        assert two.keys() == three.keys()
        for name in two:
            assert three[name] == pytest.approx(two[name], rel=1e-12, abs=0.0), (step, name)
        _assert_equal(three, expected, "FMI 3", rtol=1e-12)
        v, a = _ground_at(0.05 * step, **values)
        assert (three["v_ground"], three["a_ground"]) == pytest.approx((v, a), rel=1e-12)


def test_fmi3_calls_a_host_should_not_make_are_refused_not_fatal(hosts):
    report = _report(hosts, "bad_calls")  # the process went on after each: exit code 0
    assert report["statuses"] == dict.fromkeys(report["statuses"], FMI_OK)  # none fatal
    errors = _errors(report["messages"])  # with loggingOn = False
    for fragment in (
        "fmi3SetFloat64 on value reference",
        "(scenario, String); ignored",
        "fmi3GetInt64 on value reference",
        "fmi3SetBoolean on value reference",
        "(unknown); ignored",
        "fmi3SetFloat64: 1 values for 25; ignored",
        "n_bands = 24 refused",
        "axle_box_acceleration[25] must lie in [0, 10000] m/s2, got -2.0",
    ):
        assert any(fragment in message for message in errors), (fragment, errors)
    assert report["step_refused"] == FMI_DISCARD  # n_bands and the band still refused
    assert report["step_cleared"] == FMI_OK
    _assert_equal(report["outputs"], reference(), "after the refusals were cleared")


def _floor_maxima(**parameters) -> dict:
    """LpA_max, KB_Fmax_floor, VdB_max_floor of the passage through the building, from this
    tree's passage_signal and assessment (the FMU's 4096 Hz signal, 1 s of silence after)."""
    from railvib.analyses.assess import kb_fmax, vdb_max

    signal = railvib.passage_signal(**signal_arguments(**parameters))
    floor = np.concatenate([signal.floor_velocity, np.zeros(4096)])
    return {
        "LpA_max": float(np.max(signal.room_level_A)),
        "KB_Fmax_floor": float(kb_fmax(floor, 4096.0)),
        "VdB_max_floor": float(vdb_max(floor, 4096.0)),
    }


@pytest.mark.parametrize("fmi", VERSIONS)
def test_a_building_in_the_patterns_integrators_use(hosts, fmi):
    """v_floor and Lp equal railvib.predict's floor and noise through the same building, the
    passage's maxima this tree's; with no building they read 0; a refused building or storey
    is named and the steps discard, nothing fatal."""
    report = _report(hosts, f"building_{fmi}")
    for run in report["loop"]:
        assert run["last_time"] == pytest.approx(0.2)
        start = run["start"]
        expected = reference(**start)
        _assert_equal(run["outputs"], expected, f"loop {start}")
        for name, value in _floor_maxima(**start).items():
            assert run["outputs"][name] == pytest.approx(value, rel=1e-9), name
    house = {"scenario": "site_w", "building": "house_masonry_2storey", "storey": 2}
    _assert_equal(report["outputs"][0], reference(**house), "house")
    free = report["outputs"][1]
    _assert_equal(free, reference(scenario="site_w"), "free field")
    assert all(free[f"v_floor[{i}]"] == 0.0 for i in range(1, 26)) and free["LpA_max"] == 0.0
    _assert_equal(report["tunable"], reference(**house, distance=20.0), "tunable")
    _assert_equal(report["restored"], reference(**house, distance=20.0), "restored")
    flats = {"scenario": "site_w", "building": "flats_masonry_4storey", "storey": 3}
    _assert_equal(report["reset"], reference(**flats), "reset")
    assert report["statuses"] == [FMI_OK] * 7 + [FMI_DISCARD]
    assert not _errors(report["messages"])
    refusals = " ".join(_errors(report["refused_messages"]))
    assert "building = 'castle' refused" in refusals
    assert "storey = 5 refused: must lie in [1, 2] for house_masonry_2storey" in refusals
