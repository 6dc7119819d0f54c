"""An FMU's first step in a fresh process, side by side with a base commit (issue 30 item 3).

    python benchmarks/bench_fmu_start.py [--base REV ...] [--rounds 5] [--speed 30] [--distance 15]

Builds the FMU of this tree and of each base commit (``git archive``, default fb5d012;
``--base`` may be given more than once; each with its own ``build_fmu.py``, which also writes
its scenario tables), then runs, ``--rounds`` times and alternating (base, ..., new, base, ...,
new, ...) per bundled scenario, a fresh Python process that
times from its own start (before fmpy and numpy are imported) to the end of the first
fmi2DoStep: fmpy's import, reading the model description, extraction, instantiation (the
railvib import), initialisation at parameters other than the defaults (``--speed`` m/s and
``--distance`` m: a prediction the bundled tables were not made for) and one step. The driver
uses fmpy only, the same for every FMU. Prints the medians per tree and scenario and their
ratio per round against each base, in wall-clock and in the process's CPU time (no
assertion). A shared machine slows all alike: compare the ratios; the CPU time is what a quiet
machine's wall-clock would be (the step runs on one thread).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from compare_commits import export_tree

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from fmu_helpers import fresh_environment  # noqa: E402

_FIRST_STEP = """
import time
started, cpu_started = time.perf_counter(), time.process_time()
import sys, tempfile
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
fmu, scenario, speed, distance = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
description = read_model_description(fmu)
variables = {v.name: v.valueReference for v in description.modelVariables}
with tempfile.TemporaryDirectory() as folder:
    unzipdir = extract(fmu, unzipdir=folder)
    slave = FMU2Slave(guid=description.guid, unzipDirectory=unzipdir,
                      modelIdentifier=description.coSimulation.modelIdentifier,
                      instanceName="first")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setString([variables["scenario"]], [scenario])
    slave.setReal([variables["train_speed"], variables["distance"]], [speed, distance])
    slave.exitInitializationMode()
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    elapsed, cpu = time.perf_counter() - started, time.process_time() - cpu_started
    total = slave.getReal([variables["v_rms"]])[0]
    slave.terminate()
    slave.freeInstance()
print(elapsed, cpu, total)
"""


def _build(tree: Path, destination: Path) -> Path:
    subprocess.run(
        [sys.executable, str(tree / "build_fmu.py"), "--dest", str(destination)],
        cwd=tree,
        check=True,
        capture_output=True,
        env={**fresh_environment(), "PYTHONPATH": str(tree)},
    )
    return destination


def _first_step(
    fmu: Path, scenario: str, speed: float, distance: float
) -> tuple[float, float, float]:
    with tempfile.TemporaryDirectory(prefix="bench_fmu_start_") as cwd:
        completed = subprocess.run(
            [sys.executable, "-P", "-c", _FIRST_STEP, str(fmu), scenario, repr(speed)]
            + [repr(distance)],
            cwd=cwd,
            env=fresh_environment(),
            capture_output=True,
            text=True,
            check=True,
        )
    elapsed, cpu, total = completed.stdout.split()
    return float(elapsed), float(cpu), float(total)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", action="append", help="base commit (default fb5d012)")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--speed", type=float, default=30.0, help="train_speed, m/s")
    parser.add_argument("--distance", type=float, default=15.0, help="distance, m")
    args = parser.parse_args(argv)
    bases = args.base or ["fb5d012"]
    with tempfile.TemporaryDirectory(prefix="bench_fmu_start_") as folder:
        fmus = {}
        for index, base in enumerate(bases):
            tree = export_tree(base, Path(folder) / f"base{index}")
            fmus[base] = _build(tree, Path(folder) / f"base{index}.fmu")
        fmus["new"] = _build(ROOT, Path(folder) / "new.fmu")
        print(
            f"first step in a fresh process at train_speed {args.speed:g} m/s, distance "
            f"{args.distance:g} m; {args.rounds} rounds, {', '.join(bases)} and new alternating"
        )
        for scenario in ("standard", "site_w"):
            runs: dict[str, list[tuple[float, float]]] = {label: [] for label in fmus}
            totals = {}
            for _ in range(args.rounds):
                for label, fmu in fmus.items():
                    elapsed, cpu, totals[label] = _first_step(
                        fmu, scenario, args.speed, args.distance
                    )
                    runs[label].append((elapsed, cpu))
            for unit, column in (("wall", 0), ("CPU", 1)):
                new = [run[column] for run in runs["new"]]
                for base in bases:
                    old = [run[column] for run in runs[base]]
                    ratios = [b / n for b, n in zip(old, new, strict=True)]
                    print(
                        f"{scenario} ({unit}): base {base} {statistics.median(old):.3f} s, new "
                        f"{statistics.median(new):.3f} s (medians); base/new per round: median "
                        f"{statistics.median(ratios):.2f}, "
                        f"{' '.join(f'{r:.2f}' for r in ratios)}"
                    )
                print(f"  new runs ({unit}) {json.dumps([round(t, 3) for t in new])}")
            print("  v_rms " + ", ".join(f"{label} {totals[label]:.6e}" for label in fmus) + " m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
