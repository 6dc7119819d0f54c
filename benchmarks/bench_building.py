"""The building's cost and accuracy (issue 31): what a building adds, and how far from converged.

    python benchmarks/bench_building.py [--rounds 3] [--accuracy] [--fmu dist/RailVib.fmu]
    python benchmarks/bench_building.py --base REV [--fmu NEW.fmu --fmu-base OLD.fmu]

**Cost** (fresh processes, one BLAS thread as on a Dask worker, alternating with and without a
building, medians of ``--rounds``): after a warm-up on site W, a cold ``predict`` at 10, 20 and
30 m on a soil not seen before (site W with another layer: thickness and shear-wave velocity),
without and with each shipped building; then, warm, a prediction at another speed (the
footing's tables cached, the prediction not) without and with it. With ``--fmu``: a fresh
process's first step of the FMU on site W at 12 m and 40 m/s (not the bundled tables'
parameters), without and with each building. With ``--base REV`` the same runs of that commit's
tree (``git archive`` into a temporary folder, first on the import path) alternate with this
tree's, round by round, and both are printed side by side (and ``--fmu-base`` for its FMU);
the processes' CPU seconds are printed beside the wall seconds (on a shared machine the
ratios and CPU seconds are the figures to read).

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
started, cpu = time.perf_counter(), time.process_time()
railvib.predict(scenario=scenario, soil=soil(10.37, 263.0), speed=speed,
                distance=[10.0, 20.0, 30.0], building=building)
cold, cold_cpu = time.perf_counter() - started, time.process_time() - cpu
started, cpu = time.perf_counter(), time.process_time()
railvib.predict(scenario=scenario, soil=soil(10.37, 263.0), speed=35.0,
                distance=[10.0, 20.0, 30.0], building=building)
warm, warm_cpu = time.perf_counter() - started, time.process_time() - cpu
print(json.dumps({"cold": cold, "warm": warm, "cold_cpu": cold_cpu, "warm_cpu": warm_cpu}))
"""

_FMU = """
import json, sys, time
started, cpu = time.perf_counter(), time.process_time()
import fmpy
fmpy.simulate_fmu(sys.argv[1], start_values={"scenario": "site_w", "distance": 12.0,
                  "train_speed": 40.0, "building": sys.argv[2]}, stop_time=0.01,
                  output_interval=0.01, output=["v_total[16]", "v_floor[16]"])
print(json.dumps({"first_step": time.perf_counter() - started,
                  "first_step_cpu": time.process_time() - cpu}))
"""


def _fresh(code: str, *arguments: str, tree: Path | None = None) -> dict:
    environment = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    if tree is not None:  # the base commit's railvib ahead of this tree's (an editable install)
        environment["PYTHONPATH"] = str(tree)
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


def _medians(runs: list[dict]) -> dict:
    return {key: float(np.median([run[key] for run in runs])) for key in runs[0]}


def _print_cold(label: str, names: tuple, times: dict) -> None:
    print(f"{label}: cold predict at 3 distances on a new layered soil, then warm at another speed")
    print(
        f"{'building':<24} {'cold / s':>9} {'+ / %':>7} {'cpu / s':>8} {'+ / %':>7} "
        f"{'warm / ms':>10} {'+ / ms':>8}"
    )
    base = _medians(times[""])
    for name in names:
        m = _medians(times[name])
        more, more_cpu = m["cold"] / base["cold"] - 1, m["cold_cpu"] / base["cold_cpu"] - 1
        print(
            f"{name or 'free field':<24} {m['cold']:9.2f} {100 * more:7.1f} "
            f"{m['cold_cpu']:8.2f} {100 * more_cpu:7.1f} "
            f"{1e3 * m['warm']:10.1f} {1e3 * (m['warm'] - base['warm']):8.1f}"
        )


def _print_fmu(label: str, names: tuple, first: dict) -> None:
    print(f"\n{label}: FMU, fresh process to the end of the first step (site W, 12 m, 40 m/s)")
    base = _medians(first[""])
    for name in names:
        m = _medians(first[name])
        print(
            f"{name or 'free field':<24} {m['first_step']:9.2f} s  "
            f"(+{m['first_step'] - base['first_step']:.2f} s)  cpu {m['first_step_cpu']:6.2f} s  "
            f"(+{m['first_step_cpu'] - base['first_step_cpu']:.2f} s)"
        )


def cost(
    rounds: int, fmu: Path | None, base: str | None = None, fmu_base: Path | None = None
) -> None:
    names = ("", *BUILDINGS)
    with tempfile.TemporaryDirectory() as folder:
        trees = {"this tree": None}
        if base is not None:
            archive = subprocess.run(
                ["git", "-C", str(ROOT), "archive", base], capture_output=True, check=True
            ).stdout
            subprocess.run(["tar", "-x", "-C", folder], input=archive, check=True)
            trees = {f"base {base}": Path(folder), **trees}
        times = {label: {name: [] for name in names} for label in trees}
        for _ in range(rounds):
            for name in names:
                for label, tree in trees.items():
                    times[label][name].append(_fresh(_COLD, name, tree=tree))
        for label in trees:
            _print_cold(label, names, times[label])
    fmus = {"this tree": fmu} if fmu is not None else {}
    if fmu_base is not None:
        fmus = {f"base {base}": fmu_base, **fmus}
    if not fmus:
        return
    first = {label: {name: [] for name in names} for label in fmus}
    for _ in range(rounds):
        for name in names:
            for label, path in fmus.items():
                first[label][name].append(_fresh(_FMU, str(path.resolve()), name))
    for label in fmus:
        _print_fmu(label, names, first[label])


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
    parser.add_argument("--base", help="also time this commit's tree, alternating with this one")
    parser.add_argument("--fmu-base", type=Path, help="also time this FMU (the base's) alternating")
    arguments = parser.parse_args(argv)
    if arguments.rounds > 0:  # --rounds 0 --accuracy: the accuracy alone
        cost(arguments.rounds, arguments.fmu, arguments.base, arguments.fmu_base)
    if arguments.accuracy:
        accuracy()
    return 0


if __name__ == "__main__":
    sys.exit(main())
