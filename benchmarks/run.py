"""railvib benchmark suite: one table of wall times, peak memory and reached accuracy.

    python benchmarks/run.py            # full run (a few minutes)
    python benchmarks/run.py --quick    # fewer repetitions and smaller sweeps (< 1 minute)

Every case runs in this process: "cold" cases empty railvib's in-memory cache first
(``railvib.clear_caches()``: soil tables, derived quantities, whole predictions), "warm" cases
repeat a call whose transfer functions are cached but whose whole result is not (it is dropped
before each repetition); "cached result" is a repeated call answered from the cache.
Times are medians over repetitions; peak memory is the tracemalloc peak of one more, untimed
run of the case (numpy reports its buffers to tracemalloc). The FMU cases run the FMU benchmark
(benchmarks/bench_fmu.py) in fresh processes and are skipped with --no-fmu.

Targets (issue 7, this 2-core machine): warm predict site W < 1 s, cold < 10 s, layered soil
6 × 500 < 5 s, FMU step without change < 50 µs, peak memory < 1 GB. Issue 13: cold predict on a
new layered soil (3 distances) < 3 s, on a new half-space < 2 s, site W cold peak memory
<= 500 MB; a fresh process's first FMU step < 4 s (site W), < 3 s (standard); a train_speed
change < 0.3 s; the 24-case site-W sweep (4 speeds × 3 distances × 2 scatters) on 2 local Dask
workers < 60 s including their start-up and >= 1.6x faster than on 1 (--no-sweep skips it;
--only-issue-13 runs only the cold-soil and sweep cases).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import railvib  # noqa: E402
from railvib.base.memo import forget_results  # noqa: E402
from railvib.base.numerics import WavenumberQuadrature  # noqa: E402
from railvib.io.models import load_scenario  # noqa: E402
from railvib.physics.passage import BandGrid  # noqa: E402

ROWS: list[tuple[str, str, str, str]] = []


def clear_caches() -> None:
    """Forget every cached result: soil transfer functions, derived quantities, predictions."""
    railvib.clear_caches()


def measure(function: Callable[[], object], *, repeats: int, cold: bool) -> tuple[float, float]:
    """Median wall time (s) of ``function`` over ``repeats`` runs, and its peak traced memory
    (MB) in one more run: tracemalloc slows numpy's allocations (a cold layered-soil prediction
    by about 15 %), so no timed run is traced."""

    def prepare() -> None:
        if cold:
            clear_caches()
        else:
            forget_results()  # warm: the tables are cached, the whole result is computed

    times = []
    for _ in range(repeats):
        prepare()
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    prepare()
    tracemalloc.start()
    function()
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return statistics.median(times), peak


def measure_cached(function: Callable[[], object], *, repeats: int) -> tuple[float, float]:
    """Median wall time (s) of a call answered from railvib's cache (nothing dropped)."""
    times = []
    for _ in range(max(repeats, 5)):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), 0.0


def row(case: str, seconds: float, megabytes: float, accuracy: str = "") -> None:
    ROWS.append((case, _time(seconds), f"{megabytes:8.1f}", accuracy))
    print(f"  {case:<58} {_time(seconds):>10} {megabytes:8.1f} MB  {accuracy}", flush=True)


def _time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds:.2f} s"


def track_cases(repeats: int) -> None:
    scenario = load_scenario("standard")
    track, soil, vehicle = scenario.track, scenario.soil, scenario.vehicle
    f = np.linspace(1.0, 250.0, 500)
    speed = 160 / 3.6
    for support in ("winkler", "continuous"):
        fine = WavenumberQuadrature().refined(2)
        reference = railvib.track_stiffness(track, soil, f, support=support, quadrature=fine)

        def quantities(support=support):
            railvib.track_stiffness(track, soil, f, support=support)
            railvib.vehicle_track_transfer(vehicle, track, soil, f, support=support)
            railvib.support_filter(track, soil, f, speed, support=support)
            railvib.stiffness_transfer(vehicle, track, soil, f, speed, support=support)

        seconds, peak = measure(quantities, repeats=repeats, cold=True)
        error = np.max(
            np.abs(railvib.track_stiffness(track, soil, f, support=support) / reference - 1)
        )
        row(
            f"track K_T, H_V, H_sT, H_kT, 500 f, {support} soil",
            seconds,
            peak,
            f"K_T vs 2x refined: {error:.1e}",
        )


def soil_cases(repeats: int) -> None:
    soil = load_scenario("site_w").soil
    r = np.array([3.0, 5.0, 10.0, 20.0, 30.0, 50.0])[:, None]
    f = np.linspace(1.0, 250.0, 500)[None, :]
    seconds, peak = measure(lambda: soil.point_load_transfer(r, f), repeats=repeats, cold=True)
    from railvib.physics.soil import DEFAULT_QUADRATURE

    fine = soil.point_load_transfer(r, f, quadrature=DEFAULT_QUADRATURE.refined(2))
    error = np.max(np.abs(soil.point_load_transfer(r, f) / fine - 1))
    accuracy = f"H_S vs 2x refined: {error:.1e}"
    row("layered soil (site W) H_S, 6 distances x 500 f", seconds, peak, accuracy)


def predict_cases(repeats: int) -> None:
    scenario = load_scenario("site_w")
    distances = np.array(scenario.distances)
    speed = 160 / 3.6

    def run(method: str, realisations: int = 100):
        return railvib.predict(
            scenario=scenario,
            speed=speed,
            stiffness_scatter=0.5,
            distance=distances,
            method=method,
            realisations=realisations,
        )

    for method in ("expectation", "monte-carlo"):
        seconds, peak = measure(lambda m=method: run(m), repeats=max(1, repeats // 2), cold=True)
        row(f"predict site W, 5 distances, {method}, cold", seconds, peak)
        run(method)
        seconds, peak = measure(lambda m=method: run(m), repeats=repeats, cold=False)
        label = "monte-carlo (100 realisations)" if method == "monte-carlo" else method
        row(f"predict site W, 5 distances, {label}, warm", seconds, peak)
    run("expectation")
    seconds, _ = measure_cached(lambda: run("expectation"), repeats=repeats)
    row("predict site W, 5 distances, expectation, cached result", seconds, 0.0)


def scaling_cases(quick: bool) -> None:
    scenario = load_scenario("standard")
    speed = 160 / 3.6

    def fit(xs, ts):
        """Exponent p of t ∝ n^p between the two largest sizes (fixed costs matter less there)."""
        return np.log(ts[-1] / ts[-2]) / np.log(xs[-1] / xs[-2])

    counts = (10, 100, 300) if quick else (10, 100, 300, 1000)
    times = []
    for n in counts:
        railvib.predict(
            scenario=scenario, speed=speed, distance=5.0, method="monte-carlo", realisations=n
        )
        t, _ = measure(
            lambda n=n: railvib.predict(
                scenario=scenario, speed=speed, distance=5.0, method="monte-carlo", realisations=n
            ),
            repeats=1,
            cold=False,
        )
        times.append(t)
    row(
        f"scaling: realisations {counts}, warm",
        times[-1],
        0.0,
        f"exponent {fit(counts, times):.2f}",
    )

    lengths = (30.0, 100.0, 300.0) if quick else (30.0, 100.0, 300.0, 600.0)
    points, times = [], []
    for length in lengths:
        p = railvib.ExcitationPoints(length=length)
        points.append(p.count)

        def run(p=p):
            return railvib.predict(
                scenario=scenario,
                speed=speed,
                distance=5.0,
                points=p,
                method="monte-carlo",
                realisations=50,
            )

        run()  # soil tables for these points cached: time the superposition
        times.append(measure(run, repeats=1, cold=False)[0])
    row(
        f"scaling: excitation points {tuple(points)}, 50 real., warm",
        times[-1],
        0.0,
        f"exponent {fit(points, times):.2f}",
    )

    per_band = (8, 16, 32) if quick else (8, 16, 32, 64)
    sizes, times = [], []
    for m in per_band:
        grid = BandGrid(points_per_band=m)
        sizes.append(grid.frequencies.size)

        def run(grid=grid):
            return railvib.predict(
                scenario=scenario,
                speed=speed,
                distance=5.0,
                grid=grid,
                method="monte-carlo",
                realisations=50,
            )

        run()
        times.append(measure(run, repeats=1, cold=False)[0])
    row(
        f"scaling: frequencies {tuple(sizes)}, 50 real., warm",
        times[-1],
        0.0,
        f"exponent {fit(sizes, times):.2f}",
    )


def cold_soil_cases(repeats: int) -> None:
    """Cold predict on soils no cache has seen (issue 13): a user's layered soil and a
    half-space, 3 distances, expectation method."""
    from railvib.physics.soil import HalfSpace, Layer, LayeredSoil

    scenario = load_scenario("site_w")
    soils = {
        "layered soil (10.3 m, 255/950 m/s)": LayeredSoil(
            layers=(Layer(thickness=10.3, shear_wave_velocity=255.0),),
            halfspace=HalfSpace(shear_wave_velocity=950.0),
        ),
        "half-space (215 m/s)": HalfSpace(shear_wave_velocity=215.0),
    }
    targets = {
        "layered soil (10.3 m, 255/950 m/s)": "target < 3 s",
        "half-space (215 m/s)": "< 2 s",
    }
    for name, soil in soils.items():
        seconds, peak = measure(
            lambda soil=soil: railvib.predict(
                scenario=scenario,
                soil=soil,
                speed=160 / 3.6,
                stiffness_scatter=0.5,
                distance=[10.0, 20.0, 30.0],
            ),
            repeats=repeats,
            cold=True,
        )
        row(f"predict, new {name}, 3 distances, cold", seconds, peak, targets[name])


SWEEP = {
    "scenario": "site_w",
    "speed": [v / 3.6 for v in (100.0, 125.0, 160.0, 200.0)],
    "distance": [10.0, 20.0, 30.0],
    "stiffness_scatter": [0.2, 0.5],
}


def sweep_cases() -> None:
    """The 24-case site-W sweep on 1 and 2 local Dask workers (start-up included), its
    agreement with railvib.predict case by case, and the warm cost of a case in-process; then
    the same sweep with Monte-Carlo cases (100 realisations each), where the cases hold the
    work. The workers start with the bundled scenario's tables (models/tables, brought up to
    date here as build_fmu.py does)."""
    import importlib.util

    if importlib.util.find_spec("distributed") is None:
        print("  (sweep cases skipped: dask.distributed is not installed)")
        return
    sys.path.insert(0, str(ROOT / "fmu_src"))
    from build_fmu import prepare_tables

    prepare_tables()
    times, results = _sweep_times(SWEEP)
    scenario = load_scenario("site_w")
    clear_caches()
    deviation, worst = 0.0, None
    per_case = []
    for case in results[2].cases:
        started = time.perf_counter()
        prediction = railvib.predict(
            scenario=scenario,
            speed=case.speed,
            distance=case.distance,
            stiffness_scatter=case.stiffness_scatter,
        )
        per_case.append(time.perf_counter() - started)
        where = results[2]._position(case)
        for workers in (1, 2):
            value = results[workers].values["v_total_m_per_s"][where]
            error = float(np.max(np.abs(value / prediction.total - 1.0)))
            if error > deviation:
                deviation, worst = error, (workers, case)
    if deviation > 1e-9:
        print(f"  largest deviation from predict: {worst[1]} on {worst[0]} worker(s)")
    failures = len(results[1].failures) + len(results[2].failures)
    accuracy = f"vs predict: {deviation:.1e}, {failures} failed"
    row("sweep site W, 24 cases, 1 local worker (start-up incl.)", times[1], 0.0, accuracy)
    row(
        "sweep site W, 24 cases, 2 local workers (start-up incl.)",
        times[2],
        0.0,
        f"speed-up {times[1] / times[2]:.2f}x (target < 60 s, >= 1.6x)",
    )
    warm = statistics.median(per_case[1:])
    row("predict, one sweep case in-process, warm (median of 23)", warm, 0.0, "")
    times, results = _sweep_times({**SWEEP, "method": "monte-carlo", "realisations": 100})
    failures = len(results[1].failures) + len(results[2].failures)
    row("sweep site W, 24 Monte-Carlo cases (100 real.), 1 worker", times[1], 0.0, "")
    row(
        "sweep site W, 24 Monte-Carlo cases (100 real.), 2 workers",
        times[2],
        0.0,
        f"speed-up {times[1] / times[2]:.2f}x, {failures} failed",
    )


def _sweep_times(arguments: dict) -> tuple[dict, dict]:
    """Wall times (s, cluster start-up and shut-down included) and results on 1 and 2 local
    workers."""
    times, results = {}, {}
    for workers in (1, 2):
        started = time.perf_counter()
        results[workers] = railvib.sweep(**arguments, workers=workers, progress=False)
        times[workers] = time.perf_counter() - started
    return times, results


def fmu_cases() -> None:
    completed = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "bench_fmu.py")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    print(completed.stdout)
    if completed.returncode != 0:
        print(completed.stderr, file=sys.stderr)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions, < 1 minute")
    parser.add_argument("--no-fmu", action="store_true", help="skip the FMU cases")
    parser.add_argument("--no-sweep", action="store_true", help="skip the Dask sweep cases")
    parser.add_argument(
        "--only-issue-13", action="store_true", help="only the cold-soil and sweep cases"
    )
    args = parser.parse_args()
    repeats = 1 if args.quick else 5
    print(
        f"railvib {railvib.__version__} on {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )
    print(f"  {'case':<58} {'time':>10} {'peak':>11}  accuracy")
    if args.only_issue_13:
        cold_soil_cases(1 if args.quick else 3)
        if not args.no_sweep:
            sweep_cases()
        return 0
    track_cases(repeats)
    soil_cases(repeats)
    predict_cases(repeats)
    scaling_cases(args.quick)
    cold_soil_cases(1 if args.quick else 3)
    if not args.no_sweep:
        sweep_cases()
    if not args.no_fmu:
        fmu_cases()
    return 0


if __name__ == "__main__":
    sys.exit(main())
