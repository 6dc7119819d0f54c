"""Helpers of the FMU tests and of benchmarks/bench_fmu.py: build, drive, run in fresh processes.

- :func:`build_fmu` builds the FMU with ``build_fmu.py`` in a separate process (so the test
  process never imports the slave from ``fmu_src/``);
- :class:`Slave` drives one FMU instance through fmpy's low-level ``FMU2Slave`` and collects
  every message it logs (railvib's one fmpy driver, ``railvib/analyses/fmu_driver.py``);
- :func:`run_fresh` runs a command in a fresh Python process (``python -P``, a temporary working
  directory, no PYTHONPATH), so that the FMU imports the railvib bundled in its resources;
- :func:`reference` is the prediction of the source tree's railvib for FMU parameter values.

Run as a script (in such a fresh process) it offers the parts that need one:
``cycles UNZIPDIR N`` (instantiate/free N times, RSS in JSON) and ``cosim FMU SPEC`` (run the
FMU with libcosimpy, outputs in JSON).
"""

from __future__ import annotations

import functools
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD_SCRIPT = ROOT / "build_fmu.py"
RUNNER = ROOT / "fmu_src" / "railvib_fmu_run.py"
N_BANDS = 25
BANDED = ("v_total", "v_dynamic", "v_static", "F_dynamic", "f_centre", "v_floor", "Lp")
OUTPUT_NAMES = [f"{name}[{i}]" for name in BANDED for i in range(1, N_BANDS + 1)] + ["v_rms"]

#: FMU parameter defaults (the contract; the tests check them against the model description).
DEFAULTS = {
    "train_speed": 160.0 / 3.6,
    "stiffness_scatter": 0.5,
    "distance": 10.0,
    "scenario": "standard",
    "wheelset_mass": 0.0,
    "axle_load": 0.0,
    "realisations": 0,
    "seed": 1,
    "building": "",
    "storey": 1,
}

#: Bad parameter values, for FMI 2.0 and FMI 3.0: name, value, fragments the message must hold
#: (the case layer's message, railvib.engine.case.check_fmu_argument, as railvib.fmu_case refuses,
#: under the variable's name, value, range).
BAD_INPUTS = [
    ("train_speed", 150.0, ["train_speed must lie in [1, 100] m/s, got 150.0"]),
    ("train_speed", 0.5, ["train_speed must lie in [1, 100] m/s, got 0.5"]),
    ("train_speed", math.nan, ["train_speed must lie in [1, 100] m/s, got nan"]),
    ("train_speed", math.inf, ["train_speed must lie in [1, 100] m/s, got inf"]),
    ("stiffness_scatter", 0.99, ["stiffness_scatter must lie in [0, 0.95], got 0.99"]),
    ("stiffness_scatter", -0.1, ["stiffness_scatter must lie in [0, 0.95], got -0.1"]),
    ("distance", 0.5, ["distance must lie in [1, 200] m, got 0.5"]),
    ("distance", 1e4, ["distance must lie in [1, 200] m, got 10000.0"]),
    ("distance", -math.inf, ["distance must lie in [1, 200] m, got -inf"]),
    ("wheelset_mass", -1.0, ["wheelset_mass must lie in [0, 10000] kg, got -1.0"]),
    ("wheelset_mass", math.nan, ["wheelset_mass must lie in [0, 10000] kg, got nan"]),
    ("axle_load", 1e6, ["axle_load must lie in [0, 500000] N, got 1000000.0"]),
    ("realisations", -1, ["realisations must be an integer in [0, 100000], got -1"]),
    ("realisations", 1_000_000, ["realisations must be an integer in [0, 100000], got 1000000"]),
    ("seed", -3, ["seed must be an integer in [0, 2147483647], got -3"]),
    ("scenario", "nowhere", ["scenario must be one of", "(site_w, standard), got 'nowhere'"]),
    ("scenario", "", ["scenario = ''", "non-empty"]),
    ("building", "castle", ["building = 'castle' refused", "unknown building 'castle'"]),
    ("storey", 0, ["storey must be an integer in [1, 30], got 0"]),
]


# ----------------------------------------------------------------------------------------------
# Building and fresh processes
# ----------------------------------------------------------------------------------------------


def fresh_environment() -> dict[str, str]:
    """The environment of a fresh process: no PYTHONPATH, no RAILVIB_MODELS override."""
    drop = ("PYTHONPATH", "RAILVIB_MODELS", "PYTHONSAFEPATH", "PYTHONHOME")
    return {key: value for key, value in os.environ.items() if key not in drop}


def run_fresh(arguments: list[str], cwd: Path, *, timeout: float = 300.0):
    """Run ``python -P ARGUMENTS`` in ``cwd`` with :func:`fresh_environment`."""
    return subprocess.run(
        [sys.executable, "-P", *map(str, arguments)],
        cwd=cwd,
        env=fresh_environment(),
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


class FreshJobs:
    """Commands run in fresh processes, ``workers`` at a time, in background threads.

    The FMU tests start their slow fresh-process runs at once and collect the results at the
    end, so that the runs overlap the in-process tests (one fresh process at a time by
    default, so that on two cores each side keeps one; a module without in-process tests may
    run two). ``result(name)`` waits for the job and returns its CompletedProcess; ``stop()``
    kills the jobs still running.
    """

    def __init__(self, jobs: dict[str, list], cwd: Path, *, timeout: float = 600.0, workers=1):
        import queue
        import threading

        self._jobs = dict(jobs)
        self._cwd = cwd
        self._timeout = timeout
        self._results: dict[str, subprocess.CompletedProcess] = {}
        self._done = {name: threading.Event() for name in self._jobs}
        self._processes: dict[str, subprocess.Popen] = {}
        self._stopped = False
        self._pending: queue.Queue = queue.Queue()
        for name in self._jobs:
            self._pending.put(name)
        self._threads = [threading.Thread(target=self._run, daemon=True) for _ in range(workers)]
        for thread in self._threads:
            thread.start()

    def _run(self) -> None:
        import queue

        while not self._stopped:
            try:
                name = self._pending.get_nowait()
            except queue.Empty:
                break
            self._results[name] = self._run_one(name, self._jobs[name])
            self._done[name].set()

    def _run_one(self, name: str, arguments: list) -> subprocess.CompletedProcess:
        command = [sys.executable, "-P", *map(str, arguments)]
        process = subprocess.Popen(
            command,
            cwd=self._cwd,
            env=fresh_environment(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self._processes[name] = process
        try:
            stdout, stderr = process.communicate(timeout=self._timeout)
            code = process.returncode
        except subprocess.TimeoutExpired:
            process.kill()
            stdout, stderr = process.communicate()
            code, stderr = -9, f"timed out after {self._timeout} s\n{stderr}"
        return subprocess.CompletedProcess(command, code, stdout, stderr)

    def result(self, name: str) -> subprocess.CompletedProcess:
        self._done[name].wait()
        if name not in self._results:
            raise RuntimeError(f"fresh job {name!r} did not run")
        return self._results[name]

    def json(self, name: str) -> dict:
        completed = self.result(name)
        try:
            return json.loads(completed.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            raise RuntimeError(
                f"fresh job {name!r} failed ({completed.returncode}):\n"
                f"{completed.stdout[-2000:]}\n{completed.stderr[-4000:]}"
            ) from None

    def stop(self) -> None:
        self._stopped = True
        for process in list(self._processes.values()):
            if process.poll() is None:
                process.kill()
        for thread in self._threads:
            thread.join(timeout=30)
        for event in self._done.values():  # jobs never started: result() raises
            event.set()


def runner_arguments(fmu: Path, start_values: dict, *, stop_time: float = 1.0) -> list:
    """Arguments of fmu_src/railvib_fmu_run.py that simulate ``fmu`` and print JSON."""
    arguments = [RUNNER, fmu, "--json", "--stop-time", stop_time]
    for name, value in start_values.items():
        text = repr(value) if isinstance(value, float) else str(value)
        arguments += ["--start", f"{name}={text}"]
    return arguments


def build_fmu(destination: Path, *options: str, environment: dict | None = None) -> Path:
    """Build the FMU at ``destination`` with ``build_fmu.py`` (and ``options``) in a separate
    process (with ``environment``, default this process's)."""
    completed = subprocess.run(
        [sys.executable, str(BUILD_SCRIPT), "--dest", str(destination), *options],
        cwd=ROOT,
        env=environment,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    if completed.returncode != 0:
        raise RuntimeError(f"build_fmu.py failed:\n{completed.stdout}\n{completed.stderr}")
    return destination


def simulate_fresh(fmu: Path, start_values: dict, cwd: Path, *, stop_time: float = 1.0) -> dict:
    """Simulate ``fmu`` with fmpy in a fresh process (fmu_src/railvib_fmu_run.py --json)."""
    completed = run_fresh(runner_arguments(fmu, start_values, stop_time=stop_time), cwd)
    try:
        return json.loads(completed.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        raise RuntimeError(
            f"runner failed ({completed.returncode}):\n{completed.stdout}\n{completed.stderr}"
        ) from None


# ----------------------------------------------------------------------------------------------
# Reference values
# ----------------------------------------------------------------------------------------------


def reference(**parameters) -> dict:
    """railvib.predict for FMU parameter values (memoised: each set is computed once).

    See :func:`_reference`; the arrays are read-only.
    """
    values = {**DEFAULTS, **parameters}
    return _reference(tuple(values[name] for name in DEFAULTS))


@functools.cache
def _reference(key: tuple) -> dict:
    result = _predict(**dict(zip(DEFAULTS, key, strict=True)))
    for value in result.values():
        if hasattr(value, "setflags"):
            value.setflags(write=False)
    return result


def _predict(**parameters) -> dict:
    """railvib.predict for FMU parameter values: the arrays the FMU outputs should hold.

    The mapping is the FMU's documented one: wheelset_mass or axle_load 0 = the scenario's
    vehicle; realisations 0 = the closed-form expectation, n >= 1 = n Monte-Carlo realisations.
    """
    import numpy as np

    import railvib
    from railvib.io.models import load_scenario

    values = {**DEFAULTS, **parameters}
    prediction = railvib.predict(
        scenario=load_scenario(values["scenario"]),
        speed=values["train_speed"],
        stiffness_scatter=values["stiffness_scatter"],
        distance=values["distance"],
        wheelset_mass=values["wheelset_mass"] or None,
        axle_load=values["axle_load"] or None,
        method="monte-carlo" if values["realisations"] > 0 else "expectation",
        realisations=max(values["realisations"], 1),
        seed=values["seed"],
        building=values["building"] or None,
        storey=values["storey"],
    )
    total = np.asarray(prediction.total, dtype=float)
    zeros = np.zeros(N_BANDS)
    return {
        "v_total": total,
        "v_dynamic": np.asarray(prediction.dynamic, dtype=float),
        "v_static": np.asarray(prediction.static, dtype=float),
        "F_dynamic": np.asarray(prediction.dynamic_load, dtype=float),
        "f_centre": np.asarray(prediction.band_centres, dtype=float),
        "v_rms": float(np.sqrt(np.sum(total**2))),
        "v_floor": zeros if prediction.floor is None else np.asarray(prediction.floor, float),
        "Lp": zeros if prediction.noise is None else np.asarray(prediction.noise, float),
    }


def signal_arguments(**parameters) -> dict:
    """The passage_signal arguments of FMU parameter values (the signal behind v_ground)."""
    from railvib.io.models import load_scenario

    values = {**DEFAULTS, **parameters}
    return {
        "scenario": load_scenario(values["scenario"]),
        "speed": values["train_speed"],
        "stiffness_scatter": values["stiffness_scatter"],
        "distance": values["distance"],
        "wheelset_mass": values["wheelset_mass"] or None,
        "axle_load": values["axle_load"] or None,
        "seed": values["seed"],
        "sampling_rate": 4096.0,
        "building": values["building"] or None,
        "storey": values["storey"],
    }


def arrays(outputs: dict[str, float]) -> dict:
    """Flat FMU outputs {``v_total[3]``: value} to {``v_total``: array, ``v_rms``: float}."""
    import numpy as np

    result = {
        name: np.array([outputs[f"{name}[{i}]"] for i in range(1, N_BANDS + 1)]) for name in BANDED
    }
    result["v_rms"] = outputs["v_rms"]
    return result


def assert_outputs_equal(outputs: dict, expected: dict, *, rtol: float = 1e-12) -> None:
    """FMU outputs (flat or arrays) equal a :func:`reference`, and are all finite."""
    import numpy as np

    if "v_total" not in outputs:
        outputs = arrays(outputs)
    for name, value in expected.items():
        actual = np.asarray(outputs[name], dtype=float)
        assert np.all(np.isfinite(actual)), f"{name} not finite: {actual}"
        np.testing.assert_allclose(actual, value, rtol=rtol, atol=0.0, err_msg=name)


# ----------------------------------------------------------------------------------------------
# One FMU instance through fmpy's low-level API
# ----------------------------------------------------------------------------------------------


# fmpy's native logger proxy (which formats the variadic message) keeps ONE Python logger for
# the process: the one installed last gets the messages of every instance. So all instances
# share one logger, which files each message under the instance name it carries.
def _driver():
    """railvib's fmpy driver, loaded by its path as the FMU runner loads it (this module runs in
    fresh processes that must not import railvib from the source tree)."""
    sys.path.insert(0, str(ROOT / "fmu_src"))
    try:
        from railvib_fmu_run import load_driver
    finally:
        sys.path.remove(str(ROOT / "fmu_src"))
    return load_driver()


_DRIVER = _driver()
#: One FMU instance driven through fmpy's FMU2Slave, its messages collected (the driver's).
Slave = _DRIVER.Slave
#: The same for an FMI 3.0 FMU (fmpy's FMU3Slave; arrays set and read whole).
Slave3 = _DRIVER.Slave3
#: Every message logged by instances named ``name`` (with any number), also failed ones.
fmu_messages = _DRIVER.messages_of
FMI_OK, FMI_WARNING, FMI_DISCARD, FMI_ERROR, FMI_FATAL = (
    _DRIVER.FMI_OK,
    _DRIVER.FMI_WARNING,
    _DRIVER.FMI_DISCARD,
    _DRIVER.FMI_ERROR,
    _DRIVER.FMI_FATAL,
)


def outputs(slave) -> dict:
    """All band outputs and ``v_rms`` of ``slave`` as arrays (see :func:`arrays`); of an FMI
    3.0 :class:`Slave3`, its arrays as they are."""
    import numpy as np

    if isinstance(slave, Slave3):
        return {name: np.array(slave.get(name)) for name in BANDED} | {"v_rms": slave.get("v_rms")}
    return arrays(dict(zip(OUTPUT_NAMES, slave.reals(OUTPUT_NAMES), strict=True)))


# ----------------------------------------------------------------------------------------------
# Script modes (run in a fresh process)
# ----------------------------------------------------------------------------------------------


def rss_bytes() -> int:
    """Resident set size of this process, bytes (Linux /proc)."""
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def cycles(unzipdir: Path, count: int, *, initialise_every: int = 0) -> dict:
    """Instantiate and free the FMU ``count`` times; RSS and times in a dict.

    The first instantiation (which imports the slave, numpy, scipy and railvib) is the
    warm-up; RSS growth is measured from after it. With ``initialise_every`` = k > 0, every
    k-th cycle also initialises and steps (the first of them computes a prediction, the others
    find it in the process's cache).
    """
    from fmpy import read_model_description

    model_description = read_model_description(str(unzipdir))
    started = time.perf_counter()
    Slave(unzipdir, model_description, "warm-up").free()
    warm_up = time.perf_counter() - started
    rss_start = rss_bytes()
    paths_start = len(sys.path)
    started = time.perf_counter()
    for index in range(count):
        slave = Slave(unzipdir, model_description, f"cycle{index}")
        if initialise_every and index % initialise_every == 0:
            slave.initialise()
            slave.step()
        slave.free()
    elapsed = time.perf_counter() - started
    return {
        "count": count,
        "warm_up_s": warm_up,
        "per_cycle_s": elapsed / count,
        "rss_start": rss_start,
        "rss_end": rss_bytes(),
        "sys_path_growth": len(sys.path) - paths_start,
    }


def cosim(fmu: Path, spec: dict) -> dict:
    """Run ``fmu`` with libcosimpy; ``spec`` has ``initial`` values, ``step_ns``, ``until_ns``
    and optionally ``change`` (values set by an override manipulator) and ``until2_ns``.

    Returns the outputs after each phase, whether each ``simulate_until`` succeeded, the
    execution state and the file railvib was imported from.
    """
    from libcosimpy.CosimEnums import CosimExecutionState, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    step_ns = int(spec["step_ns"])
    execution = CosimExecution.from_step_size(step_ns)
    local = CosimLocalSlave(fmu_path=str(fmu), instance_name="railvib")
    index = execution.add_local_slave(local)
    variables = {v.name.decode(): v for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)

    def set_values(values: dict, setters: dict) -> None:
        for name, value in values.items():
            variable = variables[name]
            kind = CosimVariableType(variable.type)
            ok = setters[kind](index, variable.reference, value)
            if not ok:
                raise RuntimeError(f"libcosim refused to set {name}")

    initial_setters = {
        CosimVariableType.REAL: lambda i, r, v: execution.real_initial_value(i, r, float(v)),
        CosimVariableType.INTEGER: lambda i, r, v: execution.integer_initial_value(i, r, int(v)),
        CosimVariableType.STRING: lambda i, r, v: execution.string_initial_value(i, r, str(v)),
    }
    override_setters = {
        CosimVariableType.REAL: lambda i, r, v: manipulator.slave_real_values(i, [r], [float(v)]),
        CosimVariableType.INTEGER: lambda i, r, v: manipulator.slave_integer_values(
            i, [r], [int(v)]
        ),
    }
    references = [variables[name].reference for name in OUTPUT_NAMES]

    def outputs() -> dict:
        values = observer.last_real_values(index, references)
        return dict(zip(OUTPUT_NAMES, (float(v) for v in values), strict=True))

    set_values(spec.get("initial", {}), initial_setters)
    report = {"ok": [], "outputs": [], "times_ns": []}
    report["ok"].append(bool(execution.simulate_until(int(spec["until_ns"]))))
    report["outputs"].append(outputs())
    report["times_ns"].append(int(execution.status().current_time))
    if "change" in spec:
        set_values(spec["change"], override_setters)
        report["ok"].append(bool(execution.simulate_until(int(spec["until2_ns"]))))
        report["outputs"].append(outputs())
        report["times_ns"].append(int(execution.status().current_time))
    report["state"] = CosimExecutionState(execution.status().state).name
    sys.path.insert(0, str(ROOT / "fmu_src"))
    from railvib_fmu_run import fmu_railvib_file

    report["railvib_file"] = fmu_railvib_file()
    return report


def main(argv: list[str]) -> int:
    mode = argv[0]
    if mode == "cycles":
        every = int(argv[3]) if len(argv) > 3 else 0
        result = cycles(Path(argv[1]), int(argv[2]), initialise_every=every)
    elif mode == "cosim":
        try:
            import libcosimpy  # noqa: F401
        except ImportError as error:
            result = {"skip": f"libcosimpy is not installed ({error})"}
        else:
            result = cosim(Path(argv[1]), json.loads(argv[2]))
    else:
        raise SystemExit(f"unknown mode {mode!r}")
    print(json.dumps(result, allow_nan=False))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
