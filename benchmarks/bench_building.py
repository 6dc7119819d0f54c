"""The building's cost and accuracy (issue 31): what a building adds, and how far from converged.

    python benchmarks/bench_building.py [--rounds 3] [--accuracy] [--fmu dist/RailVib.fmu]

**Cost** (fresh processes, one BLAS thread as on a Dask worker, alternating with and without a
building, medians of ``--rounds``): after a warm-up on site W, a cold ``predict`` at 10, 20 and
30 m on a soil not seen before (site W with another layer: thickness and shear-wave velocity),
without and with each shipped building; then, warm, a prediction at another speed (the
footing's tables cached, the prediction not) without and with it. With ``--fmu``: a fresh
process's first step of the FMU on site W at 12 m and 40 m/s (not the bundled tables'
parameters), without and with each building.

**Accuracy** (``--accuracy``, in this process): the band levels of |H_foundation|² and of the top
storey's |H_floor|² (10 lg of their band means on the prediction's grid) of each shipped
building on site W at 10 m, against the same computed with every numerical setting of the
footing refined: twice the footing frequencies per octave, twice the cells per wavelength (and
the cell cap raised to 3000), twice the radius steps of the regular part's table. Prints the
largest difference per setting and building, in dB, and per band for the raft.

Nothing is asserted: the figures go into docs/guide/building.md and
``benchmarks/results-building-*.txt``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BUILDINGS = ("house_masonry_2storey", "flats_masonry_4storey", "rc_frame_6storey")

_COLD = """
import dataclasses, json, sys, time
import railvib
building = sys.argv[1] or None
scenario = railvib.load_scenario("site_w")
def soil(thickness, velocity):
    layer = dataclasses.replace(scenario.soil.layers[0], thickness=thickness,
                                shear_wave_velocity=velocity)
    return dataclasses.replace(scenario.soil, layers=(layer,))
speed = 160 / 3.6
railvib.predict(scenario=scenario, speed=speed, distance=[10.0, 30.0])
started = time.perf_counter()
railvib.predict(scenario=scenario, soil=soil(10.37, 263.0), speed=speed,
                distance=[10.0, 20.0, 30.0], building=building)
cold = time.perf_counter() - started
started = time.perf_counter()
railvib.predict(scenario=scenario, soil=soil(10.37, 263.0), speed=35.0,
                distance=[10.0, 20.0, 30.0], building=building)
warm = time.perf_counter() - started
print(json.dumps({"cold": cold, "warm": warm}))
"""

_FMU = """
import json, sys, time
started = time.perf_counter()
import fmpy
fmpy.simulate_fmu(sys.argv[1], start_values={"scenario": "site_w", "distance": 12.0,
                  "train_speed": 40.0, "building": sys.argv[2]}, stop_time=0.01,
                  output_interval=0.01, output=["v_total[16]", "v_floor[16]"])
print(json.dumps({"first_step": time.perf_counter() - started}))
"""


def _fresh(code: str, *arguments: str) -> dict:
    environment = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    with tempfile.TemporaryDirectory() as folder:
        completed = subprocess.run(
            [sys.executable, "-c", code, *arguments],
            cwd=folder,
            env=environment,
            capture_output=True,
            text=True,
            check=True,
        )
    return json.loads(completed.stdout.strip().splitlines()[-1])


def cost(rounds: int, fmu: Path | None) -> None:
    names = ("", *BUILDINGS)
    times = {name: [] for name in names}
    for _ in range(rounds):
        for name in names:
            times[name].append(_fresh(_COLD, name))
    print("cold predict at 3 distances on a new layered soil, then warm at another speed")
    print(f"{'building':<24} {'cold / s':>9} {'+ / %':>7} {'warm / ms':>10} {'+ / ms':>8}")
    base_cold = np.median([t["cold"] for t in times[""]])
    base_warm = np.median([t["warm"] for t in times[""]])
    for name in names:
        cold = np.median([t["cold"] for t in times[name]])
        warm = np.median([t["warm"] for t in times[name]])
        print(
            f"{name or 'free field':<24} {cold:9.2f} {100 * (cold / base_cold - 1):7.1f} "
            f"{1e3 * warm:10.1f} {1e3 * (warm - base_warm):8.1f}"
        )
    if fmu is None:
        return
    first = {
        name: [_fresh(_FMU, str(fmu.resolve()), name) for _ in range(rounds)] for name in names
    }
    print("\nFMU: fresh process to the end of the first step (site W, 12 m, 40 m/s)")
    base = np.median([t["first_step"] for t in first[""]])
    for name in names:
        value = np.median([t["first_step"] for t in first[name]])
        print(f"{name or 'free field':<24} {value:9.2f} s  (+{value - base:.2f} s)")


def accuracy() -> None:
    import dataclasses

    import railvib
    import railvib.physics.building._foundation as foundation
    from railvib.base.numerics import NUMERICS
    from railvib.io.buildings import load_building
    from railvib.physics.bands import BandGrid
    from railvib.physics.building import _building_transfer

    soil = railvib.load_soil("site_w")
    grid = BandGrid()
    cap = foundation.MAX_CELLS

    def levels(name, max_cells=cap, **settings):
        foundation.MAX_CELLS = max_cells
        railvib.clear_caches()
        numerics = dataclasses.replace(NUMERICS, **settings)
        t = _building_transfer(load_building(name), soil, grid.frequencies, 10.0, numerics)
        return [10 * np.log10(grid.band_means(np.abs(h) ** 2)) for h in (t.foundation, t.floor[-1])]

    settings = {
        "frequencies x2": {"footing_per_octave": 2 * NUMERICS.footing_per_octave},
        "cells x2": {
            "footing_cells_per_wavelength": 2 * NUMERICS.footing_cells_per_wavelength,
            "max_cells": 3000,
        },
        "radius steps x2": {"footing_radius_points": 2 * NUMERICS.footing_radius_points},
    }
    print("\nband levels of |H|^2, largest difference to the refined setting, dB")
    print(f"{'building':<24} {'setting':<16} {'foundation':>10} {'top floor':>10}")
    try:
        for name in BUILDINGS:
            base = levels(name)
            for label, change in settings.items():
                refined = levels(name, **change)
                errors = [np.max(np.abs(a - b)) for a, b in zip(base, refined, strict=True)]
                print(f"{name:<24} {label:<16} {errors[0]:10.2f} {errors[1]:10.2f}")
                if name == "rc_frame_6storey" and label == "cells x2":
                    print("  per band (foundation):", np.round(base[0] - refined[0], 1).tolist())
    finally:
        foundation.MAX_CELLS = cap


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--accuracy", action="store_true", help="also the accuracy figures")
    parser.add_argument("--fmu", type=Path, help="also time this FMU's first step")
    arguments = parser.parse_args(argv)
    cost(arguments.rounds, arguments.fmu)
    if arguments.accuracy:
        accuracy()
    return 0


if __name__ == "__main__":
    sys.exit(main())
