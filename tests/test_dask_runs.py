"""No Dask run of railvib waits for ever (issue 29): the README's FMU sweep finishes, and a
worker that dies, a task that cannot be deserialised and a scheduler that goes away end the run
within the bound with the cases named, exit 1 and what was done written.

Every run that could wait for ever runs in a subprocess with a timeout (a hang fails the test,
it does not hang the suite), with the bound ``railvib.stall-timeout`` set to a few seconds. The
faults come from clusters the tests start themselves (tests/dask_faults.py: workers that cannot
import railvib, a worker that dies on its n-th task, a scheduler process that is killed); the
local-cluster runs are railvib's own. The FMU is built once for the session, outside the source
tree (tests/conftest.py). No wall-clock time is asserted: the timeouts only turn a hang into a
failure. ``--dask-repeats N`` runs the README's FMU sweep N times (10 before a change of the Dask
machinery is called done; benchmarks/dask_repeats.py does the same from the command line).
"""

from __future__ import annotations

import csv
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

import railvib  # noqa: E402
from railvib.io.models import load_scenario  # noqa: E402

FAULTS = Path(__file__).with_name("dask_faults.py")
#: The bound of the runs under test, s (railvib.stall-timeout; the default is 60 s): short where
#: a run is to end by it, long enough elsewhere that a busy machine cannot make a run stall
#: (a nanny starting a new worker, a worker importing railvib).
BOUND = 5
WIDE_BOUND = 30
#: A run that takes longer than this has hung (its subprocess is killed and the test fails).
HANG = 300
#: The README's FMU sweep: 4 cases, two distances (two tasks per worker of two, four on one).
README_SWEEP = ["sweep", "--scenario", "site_w", "--speed-kmh", "100", "160",
                "--distance", "10", "30", "--scatter", "0.5", "--no-progress"]  # fmt: skip
#: A small library sweep: 2 speeds x 3 distances, three tasks (one per distance) on one worker
#: (Dask gives it two at once, the third when one is done).
SMALL_SWEEP = ["sweep", "--scenario", "standard", "--speed", "30", "40", "--distance", "8",
               "15", "25", "--points-per-band", "4", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="module")
def fmu(built_fmu) -> Path:
    return built_fmu


def railvib_command(arguments: list[str], cwd: Path, *, bound: float = WIDE_BOUND, session=False):
    """``railvib ARGUMENTS`` in a subprocess (its own session, if asked: a process group of its
    own), the bound set through Dask's configuration; the Popen."""
    environment = {**os.environ, "DASK_RAILVIB__STALL_TIMEOUT": str(bound)}
    code = "import sys; from railvib.shells.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen(
        [sys.executable, "-c", code, *map(str, arguments)],
        cwd=cwd,
        env=environment,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=session,
    )


def finish(process, timeout: float = HANG) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``process``; it is killed and the test fails if it has
    not ended within ``timeout`` seconds (a hang)."""
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL) if _own_group(process) else process.kill()
        stdout, stderr = process.communicate()
        pytest.fail(f"the run hung (killed after {timeout} s); stderr:\n{stderr[-3000:]}")
    return process.returncode, stdout, stderr


def _own_group(process) -> bool:
    try:
        return os.getpgid(process.pid) == process.pid
    except ProcessLookupError:
        return False


class FaultyCluster:
    """tests/dask_faults.py FAULT in a process group of its own: ``address``, ``kill()``."""

    def __init__(self, fault: str, *options: str):
        self.process = subprocess.Popen(
            [sys.executable, str(FAULTS), fault, *options],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            start_new_session=True,
        )
        self.address = self.process.stdout.readline().strip()
        if not self.address.startswith("tcp://"):
            self.kill()
            pytest.fail(f"tests/dask_faults.py {fault} did not start")

    def kill(self) -> None:
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=60)

    def __enter__(self) -> FaultyCluster:
        return self

    def __exit__(self, *exc) -> None:
        self.kill()


def group_members(group: int) -> list[str]:
    """The processes of process group ``group`` (pid, state, command), from /proc."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if int(fields[2]) == group:
            found.append(f"{entry.name} {fields[0]} {stat[stat.index('(') + 1 : stat.rindex(')')]}")
    return found


def sweep_rows(path: Path) -> dict[int, list[dict]]:
    rows: dict[int, list[dict]] = {}
    for row in csv.DictReader(path.open()):
        rows.setdefault(int(row["case"]), []).append(row)
    return rows


def assert_rows_equal_predict(rows: list[dict], scenario: str, points: int = 16) -> None:
    """The band values of one case's rows against railvib.predict (to 1e-9)."""
    from railvib.physics.passage import BandGrid

    first = rows[0]
    prediction = railvib.predict(
        scenario=load_scenario(scenario),
        speed=float(first["speed_m_per_s"]),
        distance=float(first["distance_m"]),
        stiffness_scatter=float(first["stiffness_scatter"]),
        grid=BandGrid(points_per_band=points),
    )
    values = [float(row["v_total_m_per_s"]) for row in rows]
    np.testing.assert_allclose(values, prediction.total, rtol=1e-9, atol=0.0)


# --------------------------------------------------------------------------- the race
def test_the_fmu_sweeps_task_and_plugin_unpickle_without_railvib(tmp_path):
    """What an FMU sweep sends a worker (as Dask pickles it) unpickles where railvib cannot be
    imported: nothing of railvib is imported on the worker's event loop, beside the loading of
    the FMU's own railvib in another thread (the race of issue 29)."""
    from distributed.protocol.pickle import dumps

    from railvib.analyses import sweep_fmu
    from railvib.analyses.cluster import _last_words_plugin, by_value

    blobs = {
        "task": dumps(by_value(sweep_fmu.run_fmu_cases)),
        "plugin": dumps(sweep_fmu.FmuPlugin("p", b"", "")),
        "last words": dumps(_last_words_plugin()),
    }
    path = tmp_path / "blobs.pickle"
    path.write_bytes(pickle.dumps(blobs))
    code = (
        "import pickle, sys; sys.modules['railvib'] = None\n"
        f"blobs = pickle.loads(open({str(path)!r}, 'rb').read())\n"
        "for name, blob in blobs.items(): print(name, type(pickle.loads(blob)).__name__)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[0] == "task function"


def test_fmu_instances_are_made_and_freed_one_at_a_time(monkeypatch):
    """railvib's fmpy driver instantiates and frees one instance at a time in a process: two
    threads of a Dask worker doing it at once failed ("Failed to instantiate model": pythonfmu
    puts the instance's resources/ on sys.path and RailVib's entry takes it off; in 2 x 600
    instantiations once, and a crash in another run). A stand-in for fmpy's FMU2Slave counts
    the threads inside its calls."""
    import threading
    from types import SimpleNamespace

    pytest.importorskip("fmpy")
    import fmpy.fmi2

    from railvib.analyses import fmu_driver

    inside, most, lock = [0], [0], threading.Lock()

    def occupied(*args, **kwargs) -> None:
        with lock:
            inside[0] += 1
            most[0] = max(most[0], inside[0])
        time.sleep(0.02)
        with lock:
            inside[0] -= 1

    class StandIn:
        def __init__(self, **kwargs):
            pass

        instantiate = freeInstance = occupied

    monkeypatch.setattr(fmpy.fmi2, "FMU2Slave", StandIn)
    description = SimpleNamespace(
        modelVariables=[], guid="g", coSimulation=SimpleNamespace(modelIdentifier="m")
    )

    def cycles() -> None:
        for _ in range(10):
            fmu_driver.Slave("unused", description, "standin").free()

    threads = [threading.Thread(target=cycles) for _ in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert most[0] == 1


def test_the_readme_fmu_sweep_finishes_and_leaves_no_process(fmu, tmp_path, request):
    """The README's FMU sweep on railvib's local cluster (one thread per worker, two tasks on
    each of two workers) finishes, equals railvib.predict, and no process of its group is left
    after it exits (multiprocessing's resource tracker used to linger, a zombie, for 2 s)."""
    for number in range(request.config.getoption("--dask-repeats")):
        output = tmp_path / f"sweep-{number}.csv"
        process = railvib_command(
            [*README_SWEEP, "--workers", "2", "--fmu", fmu, "--output", output],
            tmp_path,
            session=True,
        )
        code, _, stderr = finish(process)
        left = group_members(process.pid)
        assert code == 0, stderr
        assert left == [], left
        rows = sweep_rows(output)
        assert sorted(rows) == list(range(4))
    assert_rows_equal_predict(rows[3], "site_w")


def test_an_fmu_sweep_on_two_threads_of_a_worker_without_railvib(fmu, tmp_path):
    """The README's FMU sweep on a worker of two threads that cannot import railvib finishes:
    its tasks arrive by value, and the FMU's build is loaded once, in the plugin's setup (two
    threads used to load it at once). Then an uncertainty run on that worker, whose tasks are
    railvib's (by reference), cannot be deserialised there: the worker closes, the run ends
    within the bound, exit 1, every sample named with the cause and the worker's own error."""
    with FaultyCluster("hide-railvib", "--threads", "2") as cluster:
        output = tmp_path / "sweep.csv"
        process = railvib_command(
            [*README_SWEEP, "--fmu", fmu, "--scheduler", cluster.address, "--output", output],
            tmp_path,
        )
        code, _, stderr = finish(process)
        assert code == 0, stderr
        rows = sweep_rows(output)
        assert sorted(rows) == list(range(4))
        assert_rows_equal_predict(rows[0], "site_w")

        spec = tmp_path / "spec.toml"
        spec.write_text(UNCERTAINTY_SPEC, encoding="utf-8")
        samples = tmp_path / "samples.csv"
        process = railvib_command(
            ["uncertainty", spec, "--samples", "2", "--scheduler", cluster.address,
             "--samples-output", samples, "--no-progress"], tmp_path
        )  # fmt: skip
        code, _, stderr = finish(process)
    assert code == 1, stderr
    for index in range(2):
        line = next(line for line in stderr.splitlines() if f"sample {index} (" in line)
        assert "not completed" in line or "died" in line, line
        assert "Failed to deserialize" in line and "railvib" in line, line
    assert "2 of 2 samples failed or were not completed" in stderr
    assert samples.read_text().count("\n") == 1  # the header: nothing computed, nothing faked


# --------------------------------------------------------------------------- faults
def test_an_fmu_that_cannot_be_loaded_fails_every_case_at_once(tmp_path):
    """A file that is no FMU: the workers' plugin setup fails, and every case is named with
    the worker's error (before, the sweep raised the worker's exception)."""
    broken = tmp_path / "Broken.fmu"
    broken.write_bytes(b"not a zip archive")
    result = railvib.sweep(scenario="standard", speed=[30.0, 40.0], distance=8.0, workers=1,
                           fmu=broken)  # fmt: skip
    assert set(result.failures) == {0, 1}
    for message in result.failures.values():
        assert "failed: the FMU could not be loaded on a worker: BadZipFile" in message, message


def test_a_worker_that_dies_fails_its_cases_and_the_others_are_written(tmp_path):
    """A worker that dies on its second task (the scheduler gives up the tasks it held, as after
    their allowed failures): their cases are named with the cause, exit 1, and the third task,
    computed by the worker the nanny starts anew, is written."""
    with FaultyCluster("die-on-task-2") as cluster:
        output = tmp_path / "sweep.csv"
        process = railvib_command(
            [*SMALL_SWEEP, "--scheduler", cluster.address, "--output", output], tmp_path
        )
        code, _, stderr = finish(process)
    assert code == 1, stderr
    rows = sweep_rows(output)
    failed = set(range(6)) - set(rows)
    assert rows and failed and all(len(r) == 25 for r in rows.values())
    for index in failed:
        line = next(line for line in stderr.splitlines() if f"case {index} (" in line)
        assert "died" in line and "KilledWorker" in line, line
    for case_rows in rows.values():
        assert_rows_equal_predict(case_rows, "standard", points=4)
    assert f"{len(failed)} of 6 cases failed or were not completed" in stderr


def test_a_scheduler_that_goes_away_ends_a_fit_within_the_bound(tmp_path):
    """The scheduler goes away under a fit-soil run: the run ends within the bound, exit 1, the
    cause named, nothing written."""
    from test_fit import ONE_LAYER, synthetic, write_csv

    data = write_csv(synthetic(ONE_LAYER, 1.0, 5), tmp_path / "hammer.csv")
    site = tmp_path / "site.toml"
    with FaultyCluster("none") as cluster:
        process = railvib_command(
            ["fit-soil", data, "--scheduler", cluster.address, "--output", site,
             "--no-progress", *[f"--bounds={k}={low}:{high}" for k, (low, high) in
                                FIT_BOUNDS.items()]], tmp_path, bound=BOUND
        )  # fmt: skip
        _wait_for_a_task(cluster.address, process)
        cluster.kill()
        code, _, stderr = finish(process)
    assert code == 1, stderr
    assert "fit-soil was not completed" in stderr and "nothing is written" in stderr
    assert "batches of candidates were not completed" in stderr
    assert f"the Dask scheduler {cluster.address} has been unreachable for {BOUND} s" in stderr
    assert not site.exists()


def _wait_for_a_task(address: str, process) -> None:
    """Return once a task of ``process``'s run is processing on the cluster at ``address``."""
    with distributed.Client(address, timeout=30) as client:
        deadline = time.monotonic() + HANG
        while not any(client.processing().values()):
            if process.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"the run ended before a task ran:\n{process.communicate()[1]}")
            time.sleep(0.2)


def test_a_local_worker_killed_mid_run_is_replaced_and_the_run_finishes(tmp_path):
    """railvib uncertainty on its own local cluster: the worker process is killed (SIGKILL)
    while it computes; its nanny starts a new one, Dask runs the task again, the run finishes
    with every sample (exit 0), and no process of its group is left after it exits."""
    spec = tmp_path / "spec.toml"
    spec.write_text(UNCERTAINTY_SPEC, encoding="utf-8")
    samples = tmp_path / "samples.csv"
    process = railvib_command(
        ["uncertainty", spec, "--samples", "4", "--workers", "1", "--samples-output", samples,
         "--no-progress"], tmp_path, session=True
    )  # fmt: skip
    worker = _a_computing_worker(process)
    os.kill(worker, signal.SIGKILL)
    code, _, stderr = finish(process)
    left = group_members(process.pid)
    assert code == 0, stderr
    assert left == [], left
    assert {row["sample"] for row in csv.DictReader(samples.open())} == {"0", "1", "2", "3"}


def _a_computing_worker(process) -> int:
    """The pid of a Dask worker process of ``process`` once it uses the CPU (computes)."""
    deadline = time.monotonic() + HANG
    while time.monotonic() < deadline and process.poll() is None:
        for member in group_members(process.pid):
            pid = int(member.split()[0])
            try:
                command = Path(f"/proc/{pid}/cmdline").read_bytes()
                ticks = sum(int(v) for v in Path(f"/proc/{pid}/stat").read_text().split()[13:15])
            except OSError:
                continue
            if b"spawn_main" in command and ticks > 300:  # > 3 s of CPU: railvib imported
                return pid
        time.sleep(0.2)
    pytest.fail(f"no worker computed:\n{process.communicate()[1] if process.poll() else ''}")


# --------------------------------------------------------------------------- configuration
HIDDEN = ("dask", "distributed", "SALib", "xarray", "matplotlib", "fmpy")


@pytest.mark.parametrize(
    ("arguments", "hidden", "message"),
    [
        (["uncertainty", "spec.toml", "--plot", "p.png"], HIDDEN,
         "railvib uncertainty needs distributed, SALib and matplotlib (for --plot), which are "
         "not installed: pip install 'railvib[uncertainty,plot]'"),
        (["uncertainty", "spec.toml"], ("SALib",),
         "railvib uncertainty needs SALib, which is not installed: pip install "
         "'railvib[uncertainty]'"),
        (["uncertainty", "spec.toml", "--netcdf", "u.nc"], ("dask", "distributed", "xarray"),
         "railvib uncertainty needs distributed and xarray (for --netcdf), which are not "
         "installed: pip install 'railvib[uncertainty,sweep]'"),
        (["sweep", "--speed-kmh", "100", "--netcdf", "s.nc", "--fmu", "R.fmu"], HIDDEN,
         "railvib sweep needs distributed, xarray (for --netcdf) and fmpy (for --fmu), which "
         "are not installed: pip install 'railvib[sweep,fmu]'"),
        (["sweep", "--speed-kmh", "100", "--plot", "p.png"], HIDDEN,
         "railvib sweep needs distributed and matplotlib (for --plot), which are not "
         "installed: pip install 'railvib[sweep,plot]'"),
        (["fit-soil", "h.csv", "--workers", "2", "--plot", "p.png"], HIDDEN,
         "railvib fit-soil needs distributed (for --workers) and matplotlib (for --plot), which "
         "are not installed: pip install 'railvib[sweep,plot]'"),
        (["fit-soil", "h.csv", "--scheduler", "tcp://h:1"], HIDDEN,
         "railvib fit-soil needs distributed (for --scheduler), which is not installed: pip "
         "install 'railvib[sweep]'"),
    ],
)  # fmt: skip
def test_missing_packages_are_named_at_once_with_the_extras(
    arguments, hidden, message, monkeypatch, tmp_path, capsys
):
    """Every optional package a command and its options need is named in one message, with
    the extras that install them all (the command's own first): one install, then it runs."""
    import importlib.util

    from railvib.shells.cli import main

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name in hidden else real(name, *a)
    )
    monkeypatch.chdir(tmp_path)
    assert main(arguments) == 2
    assert capsys.readouterr().err.strip() == f"railvib: error: {message}"
    assert not list(tmp_path.iterdir())


def test_the_uncertainty_api_names_every_missing_package(monkeypatch):
    from railvib.analyses.uncertainty import _require_packages

    for name in ("distributed", "SALib"):
        monkeypatch.setitem(sys.modules, name, None)  # import raises ImportError
    with pytest.raises(ValueError) as raised:
        _require_packages()
    assert str(raised.value) == (
        "railvib uncertainty needs distributed (for its Dask cluster) and SALib (for the "
        "sensitivity), which are not installed: pip install 'railvib[uncertainty]'"
    )


def test_the_bound_is_read_from_daskss_configuration():
    import dask

    from railvib.analyses.cluster import STALL_DEFAULT, stall_timeout

    assert stall_timeout() == STALL_DEFAULT == 60.0
    with dask.config.set({"railvib.stall-timeout": "2 minutes"}):
        assert stall_timeout() == 120.0
    for bad in (0, -1, "soon", 1e7):
        with dask.config.set({"railvib.stall-timeout": bad}):
            with pytest.raises(ValueError, match=r"railvib.stall-timeout must be a duration"):
                stall_timeout()


UNCERTAINTY_SPEC = """\
scenario = "standard"
speed_kmh = 120.0
distance = [8.0]
points_per_band = 4
sampling_rate = 600.0
[assessment]
passages_day = 120
passages_night = 20
area = "residential"
[vary]
stiffness_scatter = { distribution = "uniform", low = 0.45, high = 0.55 }
"""
FIT_BOUNDS = {
    "thickness": (2.0, 20.0),
    "shear_wave_velocity": (100.0, 1500.0),
    "damping": (0.01, 0.06),
}
