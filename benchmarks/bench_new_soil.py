"""The cost of a new soil, side by side with a base commit: what every uncertainty sample pays.

    python benchmarks/bench_new_soil.py [--base REV] [--rounds 5]

Exports the base commit's tree (``git archive``, default e82965f: before the soil was made
cheaper for issue 22) and runs, ``--rounds`` times and alternating (base, new, base, new, ...),
a fresh process per tree that

1. warms up (imports, the track, the scenario's own soil: a prediction and a passage on site W
   with an 11 m layer), then, each on a soil not seen before (site W, another layer thickness
   and layer shear-wave velocity, as an uncertainty sample draws them),
2. times a cold ``predict`` at 10, 20 and 30 m (issue 22's "cold prediction on a new layered
   soil, 3 distances"),
3. times one sample: ``predict`` at 10 and 30 m and a passage at each distance (seed 3), as
   ``railvib uncertainty`` computes it.

Both run with one BLAS thread, as on a Dask worker (whose nanny sets OPENBLAS_NUM_THREADS=1):
OpenBLAS's idle threads spin on the second core otherwise, and two workers would fight over it.
It prints the medians per tree (wall-clock and the process's CPU time, no assertion), the
ratio base/new of each round's pair (a round runs both trees in turn, so that a drift of the
machine's speed falls on both) and the largest relative difference
of the band spectra (total, static, dynamic) of the two trees' predictions, and of their passage
signals relative to their largest value. A shared machine slows both trees alike: compare the
ratio, not the seconds, when the load is high.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from compare_commits import export_tree, relative_difference

ROOT = Path(__file__).resolve().parent.parent

_RUN = """
import dataclasses, json, sys, time
import numpy as np
import railvib
scenario = railvib.load_scenario("site_w")
def soil(thickness, velocity=None):
    layer = scenario.soil.layers[0]
    velocity = layer.shear_wave_velocity if velocity is None else velocity
    layer = dataclasses.replace(layer, thickness=thickness, shear_wave_velocity=velocity)
    return dataclasses.replace(scenario.soil, layers=(layer,))
speed = 160 / 3.6
railvib.predict(scenario=scenario, soil=soil(11.0), speed=speed, distance=[10.0, 30.0])
railvib.passage_signal(scenario=scenario, soil=soil(11.0), speed=speed, distance=10.0, seed=3)
started, cpu_started = time.perf_counter(), time.process_time()
three = railvib.predict(scenario=scenario, soil=soil(10.37, 263.0), speed=speed,
                        distance=[10.0, 20.0, 30.0])
predicted, cpu_predicted = time.perf_counter(), time.process_time()
new = soil(10.5, 281.0)
sample = railvib.predict(scenario=scenario, soil=new, speed=speed, distance=[10.0, 30.0])
signals = [railvib.passage_signal(scenario=scenario, soil=new, speed=speed, distance=x,
                                  seed=3).velocity for x in (10.0, 30.0)]
finished, cpu_finished = time.perf_counter(), time.process_time()
np.savez(sys.argv[1], total=three.total, static=three.static, dynamic=three.dynamic,
         sample=sample.total, signal_10=signals[0], signal_30=signals[1])
print(json.dumps({"predict_3": predicted - started, "sample": finished - predicted,
                  "predict_3_cpu": cpu_predicted - cpu_started,
                  "sample_cpu": cpu_finished - cpu_predicted}))
"""


def _run(tree: Path, output: Path) -> dict:
    completed = subprocess.run(
        [sys.executable, "-c", _RUN, str(output)],
        check=True, capture_output=True, text=True, cwd=tree,
        env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin", "OPENBLAS_NUM_THREADS": "1",
             "OMP_NUM_THREADS": "1"},
    )  # fmt: skip
    return json.loads(completed.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="e82965f")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        base = export_tree(args.base, Path(folder) / "base")
        trees = {f"base {args.base}": base, "new (work tree)": ROOT}
        times: dict[str, list[dict]] = {name: [] for name in trees}
        for _ in range(args.rounds):
            for name, tree in trees.items():
                times[name].append(_run(tree, Path(folder) / f"{tree.name}.npz"))
        print(
            f"a new soil (site W, other layer thickness and v_S), {args.rounds} fresh processes"
            " per tree:"
        )
        for name, runs in times.items():
            three = np.median([run["predict_3"] for run in runs])
            sample = np.median([run["sample"] for run in runs])
            three_cpu = np.median([run["predict_3_cpu"] for run in runs])
            sample_cpu = np.median([run["sample_cpu"] for run in runs])
            print(
                f"  {name:<18} predict at 3 distances {three:.2f} s ({three_cpu:.2f} s CPU), "
                f"sample {sample:.2f} s ({sample_cpu:.2f} s CPU)"
            )
        base_runs, new_runs = times.values()
        for key in ("predict_3", "sample"):
            for unit in ("", "_cpu"):
                ratios = [
                    b[key + unit] / n[key + unit] for b, n in zip(base_runs, new_runs, strict=True)
                ]
                label = "CPU" if unit else "wall"
                print(
                    f"  {key:<10} base/new per round ({label}): median {np.median(ratios):.2f}, "
                    f"{' '.join(f'{r:.2f}' for r in ratios)}"
                )
        old = np.load(Path(folder) / "base.npz")
        new = np.load(Path(folder) / f"{ROOT.name}.npz")
        for key in old.files:
            # a "signal…" key is measured relative to its largest value
            value = relative_difference(key, new[key], old[key])
            print(f"  {key:<10} largest relative difference new vs base {value:.2e}")


if __name__ == "__main__":
    main()
