"""Benchmark of the RailVib FMU, driven by fmpy: start-up, steps, instantiate/free cycles.

    python benchmarks/bench_fmu.py [--fmu dist/RailVib.fmu] [--cycles 200]

Builds the FMU (unless ``--fmu`` names one) and measures, each part in a fresh Python process
(so that the first instantiation pays for importing numpy, scipy and railvib, as in a host):

- a fresh process's first step: from the start of the script (before fmpy and numpy are
  imported) to the end of the first fmi2DoStep, per scenario;
- load (read the model description, extract) + instantiate + initialise, per scenario: the
  first instance of the process (imports, cold caches), one at another distance (railvib's
  caches warm, a new prediction), one with the first values again (the FMU's process cache);
- a step without a parameter change (mean of many);
- a step after a train_speed change (a new speed every step, so never from the cache);
- instantiate/free cycles: time per cycle and resident-memory growth.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_STARTED = time.perf_counter()  # a fresh process's first step is timed from here (stdlib only)

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from fmu_helpers import Slave, build_fmu, fresh_environment  # noqa: E402


def measure_start(fmu: Path, scenario: str) -> dict:
    """Load + instantiate + initialise (first and second instance), then step timings."""
    from fmpy import extract, read_model_description

    timings: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="bench_fmu_") as folder:
        started = time.perf_counter()
        model_description = read_model_description(str(fmu))
        unzipdir = extract(str(fmu), unzipdir=folder)
        timings["load_s"] = time.perf_counter() - started
        # first: cold process; other_distance: railvib's caches warm, a new prediction;
        # same_again: the same values as the first, from the FMU's process-wide cache
        cases = (("first", {}), ("other_distance", {"distance": 20.0}), ("same_again", {}))
        for label, values in cases:
            started = time.perf_counter()
            slave = Slave(Path(unzipdir), model_description, f"{label}-{scenario}")
            instantiated = time.perf_counter()
            slave.initialise(scenario=scenario, **values)
            initialised = time.perf_counter()
            assert not slave.errors(), slave.errors()
            timings[f"{label}_instantiate_s"] = instantiated - started
            timings[f"{label}_initialise_s"] = initialised - instantiated
            if label == "first":
                assert slave.step(0.01) == 0, slave.errors()
                timings["first_step_since_start_s"] = time.perf_counter() - _STARTED
            if label != "same_again":
                slave.free()
        steps = []
        for _ in range(2000):
            started = time.perf_counter()
            status = slave.step(0.01)
            steps.append(time.perf_counter() - started)
        assert status == 0, slave.errors()
        timings["step_no_change_s"] = statistics.median(steps)
        changed = []
        for index in range(5):
            slave.set(train_speed=30.0 + index)
            started = time.perf_counter()
            status = slave.step(0.01)
            changed.append(time.perf_counter() - started)
            assert status == 0, slave.errors()
        timings["step_after_speed_change_s"] = statistics.median(changed)
        slave.free()
    return timings


def _fresh(arguments: list[str]) -> dict:
    with tempfile.TemporaryDirectory(prefix="bench_fmu_run_") as cwd:
        completed = subprocess.run(
            [sys.executable, "-P", *map(str, arguments)],
            cwd=cwd,
            env=fresh_environment(),
            capture_output=True,
            text=True,
            check=False,
        )
    if completed.returncode != 0:
        raise RuntimeError(completed.stderr)
    return json.loads(completed.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=Path, default=None, help="an FMU to measure (default: build)")
    parser.add_argument("--cycles", type=int, default=200, help="instantiate/free cycles")
    parser.add_argument("--measure-start", nargs=2, metavar=("FMU", "SCENARIO"), help="internal")
    arguments = parser.parse_args(argv)
    if arguments.measure_start:
        fmu, scenario = arguments.measure_start
        print(json.dumps(measure_start(Path(fmu), scenario)))
        return 0

    with tempfile.TemporaryDirectory(prefix="bench_fmu_build_") as folder:
        fmu = arguments.fmu
        if fmu is None:
            started = time.perf_counter()
            fmu = build_fmu(Path(folder) / "RailVib.fmu")
            print(
                f"build: {time.perf_counter() - started:.2f} s ({fmu.stat().st_size / 1e3:.0f} kB)"
            )
        fmu = fmu.resolve()
        print(f"Python {sys.version.split()[0]}, FMU {fmu.name} (built in a temporary folder)")
        for scenario in ("standard", "site_w"):
            t = _fresh([__file__, "--measure-start", str(fmu), scenario])
            print(
                f"{scenario}: load {t['load_s'] * 1e3:.1f} ms; instantiate + initialise: first "
                f"instance {t['first_instantiate_s'] * 1e3:.1f} ms + {t['first_initialise_s']:.2f} "
                f"s, another distance {t['other_distance_instantiate_s'] * 1e3:.1f} ms + "
                f"{t['other_distance_initialise_s']:.2f} s, the first values again "
                f"{t['same_again_instantiate_s'] * 1e3:.1f} ms + "
                f"{t['same_again_initialise_s'] * 1e3:.1f} ms"
            )
            print(
                f"{scenario}: fresh process to the end of the first step (imports, extraction, "
                f"instantiate, initialise, doStep): {t['first_step_since_start_s']:.2f} s"
            )
            print(
                f"{scenario}: step without change {t['step_no_change_s'] * 1e6:.1f} µs, step "
                f"after a train_speed change {t['step_after_speed_change_s']:.2f} s"
            )
        from fmpy import extract

        unzipdir = extract(str(fmu), unzipdir=str(Path(folder) / "unzip"))
        result = _fresh([ROOT / "tests" / "fmu_helpers.py", "cycles", unzipdir, arguments.cycles])
        growth = (result["rss_end"] - result["rss_start"]) / 1e6
        print(
            f"{result['count']} instantiate/free cycles: {result['per_cycle_s'] * 1e3:.2f} ms per "
            f"cycle, RSS growth {growth:.1f} MB ({growth * 1e3 / result['count']:.0f} kB per "
            f"cycle), sys.path growth {result['sys_path_growth']}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
