"""The insertion loss's cost (issue 32): what a measure adds to the reference, cold and warm.

    python benchmarks/bench_mitigation.py [--rounds 3] [--measures ballast_usp_20 ...]

Each figure is the median of ``--rounds`` fresh processes (one BLAS thread, as on a Dask worker);
in each, on soils no table was made for (site W with its layer changed), 160 km/h, at 10, 20 and
30 m, one after the other (so that the machine's load hits the parts of one round alike):

- **1 cold pred.**: one cold ``predict`` on the ballast track at the three distances (on a soil
  of its own): the unit of the target, a measure may cost at most one of these more than the
  reference;
- **reference**: the reference's share of an insertion loss, cold: ``predict`` on the ballast
  track and the three passages behind KB_Fmax and VdB_max;
- **measure**: the measure's share after it (its predict and passages, the soil's tables of the
  reference's width made), and **ratio** = measure / 1 cold pred. (target: at most 1);
- **assembly**: ``railvib.insertion_loss`` after both (its predictions and passages cached);
  **warm**: the same call again (target: under 50 ms); **tables**: the call with the soil's and
  the tracks' tables kept but the predictions, passages and insertion losses dropped.

Nothing is asserted: the figures go into docs/guide/mitigation.md and
``benchmarks/results-mitigation-*.txt``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
MEASURES = ("ballast_usp_20", "ballast_mat_soft", "slab_track", "floating_slab_12hz")

_RUN = """
import dataclasses, json, sys, time
import railvib
from railvib.base.memo import CACHE
measure = sys.argv[1]
site = railvib.load_scenario("site_w")
def variant(thickness, velocity):
    layer = dataclasses.replace(site.soil.layers[0], thickness=thickness,
                                shear_wave_velocity=velocity)
    soil = dataclasses.replace(site.soil, layers=(layer,))
    return dataclasses.replace(site, soil=soil)
speed, distances = 160 / 3.6, [10.0, 20.0, 30.0]
ballast = railvib.load_track("ballast")
def share(scenario, track):
    railvib.predict(scenario=scenario, track=track, speed=speed, distance=distances)
    for x in distances:
        railvib.passage_signal(scenario=scenario, track=track, speed=speed, distance=x)
def timed(call):
    started = time.perf_counter()
    call()
    return time.perf_counter() - started
result = {}
unit = variant(10.61, 277.0)  # a soil for the unit only
result["prediction"] = timed(lambda: railvib.predict(scenario=unit, track=ballast, speed=speed,
                                                     distance=distances))
scenario = variant(10.37, 263.0)
result["reference"] = timed(lambda: share(scenario, ballast))
result["measure"] = timed(lambda: share(scenario, railvib.load_track(measure)))
def call():
    return railvib.insertion_loss(ballast, measure, scenario=scenario, speed=speed,
                                  distance=distances)
result["assembly"] = timed(call)  # predictions and passages cached: the IL itself
result["warm"] = timed(call)
CACHE.forget(("prediction", "passage_signal", "insertion_loss"))
result["tables_warm"] = timed(call)
print(json.dumps(result))
"""


def _fresh(what: str) -> dict:
    environment = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    completed = subprocess.run(
        [sys.executable, "-c", _RUN, what],
        cwd=ROOT,
        env=environment,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(completed.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--measures", nargs="+", default=list(MEASURES))
    args = parser.parse_args()
    runs: dict[str, list[dict]] = {}
    for _ in range(args.rounds):  # interleaved, so that a change of the load hits all alike
        for measure in args.measures:
            runs.setdefault(measure, []).append(_fresh(measure))
    print(f"site W (layer 10.37 m, 263 m/s), 160 km/h, 10/20/30 m; medians of {args.rounds}")
    print(
        f"{'measure':<20} {'1 cold pred.':>12} {'reference':>10} {'measure':>9} {'ratio':>6} "
        f"{'assembly':>9} {'warm':>8} {'tables':>7}"
    )
    for measure in args.measures:
        rows = runs[measure]

        def median(key: str, rows=rows) -> float:
            return float(np.median([row[key] for row in rows]))

        ratio = float(np.median([row["measure"] / row["prediction"] for row in rows]))
        print(
            f"{measure:<20} {median('prediction'):11.2f}s {median('reference'):9.2f}s "
            f"{median('measure'):8.2f}s {ratio:6.2f} {1e3 * median('assembly'):7.1f}ms "
            f"{1e3 * median('warm'):6.2f}ms {median('tables_warm'):6.2f}s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
