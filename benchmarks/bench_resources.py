"""Cost of every input whose value drives it, at the edge of its range (docs/resources.md).

    python benchmarks/bench_resources.py              # every case (about an hour on 2 cores)
    python benchmarks/bench_resources.py --quick      # without the slowest cases
    python benchmarks/bench_resources.py --only distance points_per_band

Every case runs in a fresh process (``python benchmarks/bench_resources.py --child SPEC``) with
``RAILVIB_MODELS`` set to a copy of ``models/`` without ``tables/``, so that nothing is cached:
the soil's tables are computed as for a new soil. Printed per case: the input and its value,
wall-clock and CPU time of the call (s; the process's start and imports not counted), the peak
resident memory of the process (VmHWM, MB, the interpreter and its imports included)
and the case layer's a-priori bound of it (``railvib.engine.resources``, MB), or the refusal and
how long the call took to refuse. Where the bound, not a declared range, ends an input's range
(points per band, excitation points, the sampling rate, a passage's duration), the case runs at
the largest value the bound admits with the other inputs at their defaults (found here by
bisection on the bound, which costs milliseconds). Nothing here is a test: the figures are
printed, the bound's margin over the peak is checked by tests/test_resources.py at a few points.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STANDARD = {"scenario": "standard", "speed_kmh": 160.0, "distance": 10.0}

#: (input, what is varied, spec): ``call`` is predict (default), passage_signal, assess or cli.
CASES = [
    ("reference", "predict, standard, 160 km/h, 10 m", {}),
    ("reference", "passage_signal, standard, 160 km/h, 10 m", {"call": "passage_signal"}),
    ("distance", "200 m (the bound), standard", {"distance": 200.0}),
    ("distance", "200 m, site W", {"scenario": "site_w", "distance": 200.0}),
    ("distance", "passage at 200 m, 1 m/s, site W", {"call": "passage_signal", "scenario": "site_w",
                                                      "speed_kmh": 3.6, "distance": 200.0}),
    ("distance", "1e7 m (refused)", {"distance": 1e7}),
    ("distance count", "100 distances, 2 ... 200 m (the bound)",
     {"distance": [2.0 * i for i in range(1, 101)]}),
    ("points per band", "64", {"points_per_band": 64}),
    ("points per band", "largest the bound admits", {"points_per_band": "edge"}),
    ("points per band", "4096 (declared maximum; refused)", {"points_per_band": 4096}),
    ("band grid", "4-63 Hz at 256 points per band", {"f_min": 4.0, "f_max": 63.0,
                                                      "points_per_band": 256}),
    ("excitation points", "1000 m section (1667 points)", {"points_length": 1000.0}),
    ("excitation points", "largest section the bound admits", {"points_length": "edge"}),
    ("realisations", "10 000, monte-carlo", {"method": "monte-carlo", "realisations": 10_000}),
    ("realisations", "100 000 (the maximum), monte-carlo",
     {"method": "monte-carlo", "realisations": 100_000, "slow": True}),
    ("speed", "1 m/s (the minimum), predict", {"speed_kmh": 3.6}),
    ("speed", "1 m/s, passage", {"call": "passage_signal", "speed_kmh": 3.6}),
    ("sampling rate", "100 kHz (the maximum), 160 km/h", {"call": "passage_signal",
                                                          "sampling_rate": 100e3}),
    ("sampling rate", "largest the bound admits at 1 m/s", {"call": "passage_signal",
                                                           "speed_kmh": 3.6,
                                                           "sampling_rate": "edge"}),
    ("sampling rate", "100 kHz at 1 m/s (refused)", {"call": "passage_signal", "speed_kmh": 3.6,
                                                     "sampling_rate": 100e3}),
    ("duration", "1000 s at 1024 Hz", {"call": "passage_signal", "duration": 1000.0}),
    ("duration", "longest the bound admits at 100 kHz", {"call": "passage_signal",
                                                          "sampling_rate": 100e3,
                                                          "duration": "edge"}),
    ("soil", "site W, half-space damping 0.005", {"scenario": "site_w",
                                                   "soil": {"halfspace_damping": 0.005}}),
    ("soil", "site W, half-space damping 0.001 (refused)",
     {"scenario": "site_w", "soil": {"halfspace_damping": 0.001}}),
    ("soil", "v_S = 20 m/s at 1 m/s, 200 m", {"speed_kmh": 3.6, "distance": 200.0,
                                              "soil": {"shear_wave_velocity": 20.0}}),
    ("refinement", "soil quadrature refined 4x (issue 30's option, by its module default)",
     {"refine": 4.0}),
    ("FMU", "passage of the FMU's edge: site W, 1 m/s, 200 m, 4096 Hz",
     {"call": "passage_signal", "scenario": "site_w", "speed_kmh": 3.6, "distance": 200.0,
      "sampling_rate": 4096.0}),
    ("assess seeds", "50 seeds (time and memory grow with the seeds)",
     {"call": "assess", "seeds": 50}),
    ("assess seeds", "300 seeds at 8192 Hz (the stacked records)",
     {"call": "assess", "seeds": 300, "sampling_rate": 8192.0}),
    ("assess seeds", "10 000 seeds (the maximum; refused)", {"call": "assess", "seeds": 10_000}),
    ("CLI", "railvib predict --distance 1e7 (refused)",
     {"call": "cli", "argv": ["predict", "--distance", "1e7"]}),
    ("CLI", "railvib models (the command line's start-up)", {"call": "cli", "argv": ["models"]}),
]  # fmt: skip

#: Where a case's value is "edge": the largest value the bound admits, bisected in (low, high).
EDGES = {
    "points_per_band": (16, 4096, True),
    "points_length": (100.0, 1e5, False),
    "sampling_rate": (1024.0, 100e3, False),
    "duration": (10.0, 1e5, False),
}


# --------------------------------------------------------------------------- the child process
def _arguments(spec: dict) -> tuple[str, dict]:
    """The call and its keyword arguments of a case ``spec`` (JSON values)."""
    import railvib
    from railvib.physics.pulses import ExcitationPoints

    spec = {**STANDARD, **spec}
    call = spec.pop("call", "predict")
    spec.pop("slow", None)
    arguments = {"scenario": spec.pop("scenario"), "speed": spec.pop("speed_kmh") / 3.6}
    grid = {key: spec.pop(key) for key in ("points_per_band", "f_min", "f_max") if key in spec}
    if grid:
        arguments["grid"] = railvib.BandGrid(**grid)
    if "points_length" in spec:
        arguments["points"] = ExcitationPoints(spacing=0.6, length=spec.pop("points_length"))
    if "soil" in spec:
        soil = railvib.load_scenario(arguments["scenario"]).soil
        changes = spec.pop("soil")
        if "halfspace_damping" in changes:
            halfspace = dataclasses.replace(soil.halfspace, damping=changes["halfspace_damping"])
            soil = dataclasses.replace(soil, halfspace=halfspace)
        else:
            soil = dataclasses.replace(soil, **changes)
        arguments["soil"] = soil
    arguments.update(spec)
    return call, arguments


def bound(call: str, arguments: dict) -> float:
    """The case layer's a-priori bound of the call's peak memory, bytes (raises its refusal)."""
    from railvib.engine import resources
    from railvib.engine.case import prediction_case, signal_case
    from railvib.engine.signal import check_signal_memory, passage_memory

    if call == "predict":
        return resources.prediction_bytes(prediction_case(arguments))
    signal = signal_case(arguments)
    check_signal_memory(signal)  # its refusal, as passage_signal refuses it
    return passage_memory(signal)


def assessment_bound(seeds: int, arguments: dict) -> float:
    """The bound of an assessment's stacked records (railvib.engine.resources), bytes."""
    from railvib.engine.case import signal_case
    from railvib.engine.resources import passages_bytes
    from railvib.engine.signal import passage_samples

    return passages_bytes(seeds, passage_samples(signal_case(arguments)))


def peak_bytes() -> float:
    """This process's peak resident memory: Linux's VmHWM (its own high-water mark; ru_maxrss
    would also count the resident memory of the parent at the fork), else ru_maxrss."""
    try:
        text = Path("/proc/self/status").read_text()
        return float(text.split("VmHWM:")[1].split()[0]) * 1024
    except (OSError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0


def child(spec: dict) -> dict:
    """Run one case here; its times, peak memory and bound (or its refusal)."""
    if spec.pop("unchecked", False):  # calibration: the bound reported, not applied
        from railvib.engine import resources

        resources.MEMORY_LIMIT = float("inf")
    if "refine" in spec:
        from railvib.physics.soil import _soils

        _soils.DEFAULT_QUADRATURE = _soils.DEFAULT_QUADRATURE.refined(spec.pop("refine"))
    if spec.get("call") == "cli":
        from railvib.shells.cli import main

        started = time.perf_counter()
        status = main(spec["argv"])
        return {"status": status, "wall": time.perf_counter() - started, "cpu": time.process_time()}
    import railvib

    call, arguments = _arguments(spec)
    seeds = arguments.pop("seeds", None)
    started, cpu = time.perf_counter(), time.process_time()
    try:
        estimate = bound("passage_signal" if call == "assess" else call, arguments)
        if call == "assess":
            estimate = max(estimate, assessment_bound(seeds, arguments))
    except ValueError as error:
        return {"refused": str(error), "wall": time.perf_counter() - started}
    started, cpu = time.perf_counter(), time.process_time()
    try:
        if call == "predict":
            railvib.predict(**arguments)
        elif call == "passage_signal":
            railvib.passage_signal(**arguments)
        else:
            from railvib.analyses.assess import passage_assessment

            days = {"passages_day": 120, "passages_night": 12}
            passage_assessment(seeds=range(seeds), **days, **arguments)
    except ValueError as error:  # refused by the call itself (an assessment's records)
        return {"refused": str(error), "wall": time.perf_counter() - started}
    return {
        "wall": time.perf_counter() - started,
        "cpu": time.process_time() - cpu,
        "peak_MB": peak_bytes() / 1e6,
        "bound_MB": estimate / 1e6,
    }


# --------------------------------------------------------------------------- the driver
def edge(spec: dict) -> dict:
    """``spec`` with its "edge" value replaced by the largest value the bound admits."""
    from railvib.engine.resources import MEMORY_LIMIT

    (key,) = (k for k, v in spec.items() if v == "edge")
    low, high, integer = EDGES[key]

    def admitted(value) -> bool:
        call, arguments = _arguments({**spec, key: value})
        try:
            return bound("passage_signal" if call == "assess" else call, arguments) <= MEMORY_LIMIT
        except ValueError:
            return False

    for _ in range(60):
        middle = (low + high) // 2 if integer else (low * high) ** 0.5
        if middle in (low, high) or high / low < 1.001:
            break
        low, high = (middle, high) if admitted(middle) else (low, middle)
    return {**spec, key: low}


def run_child(spec: dict, models: Path) -> dict:
    environment = {**os.environ, "RAILVIB_MODELS": str(models)}
    command = [sys.executable, __file__, "--child", json.dumps(spec)]
    completed = subprocess.run(command, capture_output=True, text=True, env=environment)
    lines = completed.stdout.strip().splitlines()
    if completed.returncode != 0 or not lines:
        return {"error": (completed.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(lines[-1])


def row(name: str, label: str, spec: dict, result: dict) -> str:
    shown = {k: v for k, v in spec.items() if k not in ("call", "slow", "argv")}
    if "refused" in result:
        figures = f"refused in {result['wall']:.3f} s: {result['refused']}"
    elif "error" in result:
        figures = f"failed: {result['error']}"
    elif "status" in result:
        figures = f"exit {result['status']} after {result['wall']:.3f} s of the call"
    else:
        figures = (
            f"{result['wall']:8.1f} s wall {result['cpu']:8.1f} s CPU "
            f"{result['peak_MB']:7.0f} MB peak {result['bound_MB']:7.0f} MB bound"
        )
    return f"{name:<18} {label:<58} {figures}\n{'':<18} {json.dumps(shown)}"


def cli_times(models: Path, rounds: int = 3) -> str:
    """Wall-clock of ``railvib predict --distance 1e7`` (refused) and ``railvib models`` in fresh
    processes, interleaved, median of ``rounds``."""
    environment = {**os.environ, "RAILVIB_MODELS": str(models)}
    times: dict[str, list[float]] = {"predict --distance 1e7": [], "models": []}
    for _ in range(rounds):
        for command in times:
            started = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "railvib.shells.cli", *command.split()],
                capture_output=True,
                env=environment,
                check=False,
            )
            times[command].append(time.perf_counter() - started)
    return ", ".join(f"railvib {c}: {sorted(t)[len(t) // 2]:.2f} s" for c, t in times.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="without the slowest cases")
    parser.add_argument("--only", nargs="+", help="inputs to run (e.g. distance duration)")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    arguments = parser.parse_args()
    if arguments.child is not None:
        print(json.dumps(child(json.loads(arguments.child))))
        return
    with tempfile.TemporaryDirectory(prefix="railvib_resources_") as folder:
        models = Path(folder) / "models"
        shutil.copytree(ROOT / "models", models, ignore=shutil.ignore_patterns("tables"))
        os.environ["RAILVIB_MODELS"] = str(models)
        print(f"# python benchmarks/bench_resources.py{' --quick' if arguments.quick else ''}")
        print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores")
        for name, label, spec in CASES:
            if arguments.only and name.replace(" ", "_") not in arguments.only:
                continue
            if arguments.quick and spec.get("slow"):
                continue
            if "edge" in spec.values():
                spec = edge(spec)
            print(row(name, label, spec, run_child(spec, models)), flush=True)
        if not arguments.only or "CLI" in arguments.only:
            print(f"CLI start and refusal, fresh processes, median of 3: {cli_times(models)}")


if __name__ == "__main__":
    main()
