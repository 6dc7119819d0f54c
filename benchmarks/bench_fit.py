"""Benchmark of the soil fit (issue 21): forward cost and accuracy, the 120 s fit, coverage.

    python benchmarks/bench_fit.py [--workers N] [--seeds N] [--quick] [--plot FILE.png]

Prints

1. the forward kernel (:func:`railvib.physics.soil.point_load_grid`): time of one evaluation
   of a new soil at 5 distances (3, 5, 10, 20, 30 m) × 197 frequencies (2–100 Hz, 0.5 Hz), the
   (ξ, ω) pairs it evaluates, and its largest and median relative error against
   ``LayeredSoil.point_load_transfer`` with ``DEFAULT_QUADRATURE.refined()``, for site W and
   soils across the fit's bounds (h 0.8–30 m, v_S 80–3000 m/s, D 0.3–10 %, two layers);
2. the "done when" fit: synthetic 1 dB-noise data of site W's one-layer soil (11 m, 270 m/s
   over 1000 m/s) from the refined forward model, 3–30 m, 2–100 Hz in 0.5 Hz steps, fitted by
   ``railvib.fit_soil(layers=1, workers=N)``: time, evaluations, errors of h, v_S1, v_S2, whether
   the 90 % intervals contain the truth, misfit in units of the noise;
3. coverage over seeds (``--seeds``, default 8): the same soil at 2 Hz steps (50 frequencies,
   a cheaper data set), noise seeds 1…N: per parameter the fraction of intervals that contain
   the truth, and the joint coverage (the truth's χ² within χ²_min + Δχ²_0.90(k)), the
   quantity the method makes 90 %.

Timings are wall-clock (and, for the kernel, the process's CPU time) on this machine, no
assertion; the machine's load average is printed with them: on a shared machine the wall-clock
times grow with the load.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np

import railvib
from railvib.analyses.fit import delta_chi2, fit_problem
from railvib.io.transfer_data import TransferData
from railvib.physics.soil import (
    DEFAULT_QUADRATURE,
    HalfSpace,
    Layer,
    LayeredSoil,
    point_load_grid,
    point_load_integrals,
)

DISTANCES = np.array([3.0, 5.0, 10.0, 20.0, 30.0])
TRUTH = LayeredSoil(
    layers=(Layer(thickness=11.0, shear_wave_velocity=270.0),),
    halfspace=HalfSpace(shear_wave_velocity=1000.0),
)


def _soil(h, v1, v2, d1=0.025, d2=0.025, nu=1 / 3):
    layer = Layer(thickness=h, shear_wave_velocity=v1, damping=d1, poisson_ratio=nu)
    return LayeredSoil(layers=(layer,), halfspace=HalfSpace(shear_wave_velocity=v2, damping=d2))


def kernel_soils() -> dict:
    two = LayeredSoil(
        layers=(
            Layer(thickness=3.0, shear_wave_velocity=150.0),
            Layer(thickness=8.0, shear_wave_velocity=300.0, damping=0.02),
        ),
        halfspace=HalfSpace(shear_wave_velocity=800.0, density=2300.0),
    )
    return {
        "site W 11 m 270/1000": TRUTH,
        "2 m 100/400": _soil(2.0, 100.0, 400.0),
        "30 m 150/2500 D 1/5 %": _soil(30.0, 150.0, 2500.0, 0.01, 0.05),
        "0.8 m 300/500 D 5/1 %": _soil(0.8, 300.0, 500.0, 0.05, 0.01),
        "5 m 80/3000 D 0.3 %": _soil(5.0, 80.0, 3000.0, 0.003, 0.003),
        "20 m 600/700 nu 0.45 D 10 %": _soil(20.0, 600.0, 700.0, 0.1, 0.1, 0.45),
        "two layers 3/8 m 150/300/800": two,
        "half-space 200": HalfSpace(shear_wave_velocity=200.0),
    }


def kernel(frequencies: np.ndarray) -> None:
    print(
        "1. forward kernel: 5 distances x",
        frequencies.size,
        f"frequencies, a new soil each time (load average {os.getloadavg()[0]:.1f})",
    )
    print(f"   {'soil':<30} {'ms':>7} {'cpu ms':>7} {'pairs':>8} {'max rel':>9} {'median':>9}")
    for name, soil in kernel_soils().items():
        reference = soil.point_load_transfer(
            DISTANCES[:, None], frequencies[None, :], quadrature=DEFAULT_QUADRATURE.refined()
        )
        times, cpu = [], []
        for _ in range(5):
            start, start_cpu = time.perf_counter(), time.process_time()
            value = point_load_grid(soil, DISTANCES, frequencies)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        pairs = point_load_integrals(soil, frequencies, DISTANCES[-1]).pairs
        error = np.abs(value - reference) / np.abs(reference)
        print(
            f"   {name:<30} {1e3 * min(times):7.1f} {1e3 * min(cpu):7.1f} {pairs:8d} "
            f"{error.max():9.2e} {np.median(error):9.1e}"
        )


def synthetic(soil, frequencies: np.ndarray, noise: float, seed: int) -> TransferData:
    """Mobility levels of ``soil`` (refined forward model) with Gaussian noise in dB."""
    transfer = soil.point_load_transfer(
        DISTANCES[:, None], frequencies[None, :], quadrature=DEFAULT_QUADRATURE.refined()
    )
    level = 20.0 * np.log10(np.abs(transfer) * 2.0 * np.pi * frequencies)
    level += noise * np.random.default_rng(seed).standard_normal(level.shape)
    distance, frequency = np.meshgrid(DISTANCES, frequencies, indexing="ij")
    return TransferData(
        distance=distance.ravel(),
        frequency=frequency.ravel(),
        level=level.ravel(),
        std=None,
        band=np.zeros(level.size, dtype=bool),
        quantity="mobility",
        source=f"seed {seed}",
    )


TRUE_VALUES = {
    "layers[0].thickness": 11.0,
    "layers[0].shear_wave_velocity": 270.0,
    "layers[0].damping": 0.025,
    "layers[0].poisson_ratio": 1 / 3,
    "halfspace.shear_wave_velocity": 1000.0,
    "halfspace.damping": 0.025,
}


def _cpu_seconds() -> float:
    """CPU time of this process and of its finished children (the Dask workers), s."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def done_when(workers: int, plot: str | None = None) -> None:
    frequencies = np.arange(2.0, 100.0 + 1e-9, 0.5)
    data = synthetic(TRUTH, frequencies, 1.0, seed=2026)
    print(
        f"\n2. one-layer fit, 1 dB noise, 5 distances x {frequencies.size} frequencies, "
        f"{workers} workers (load average before: {os.getloadavg()[0]:.1f})"
    )
    before = _cpu_seconds()
    result = railvib.fit_soil(data, layers=1, seed=1, workers=workers)
    cpu = _cpu_seconds() - before
    print(
        f"   {result.seconds:.1f} s wall (load average after: {os.getloadavg()[0]:.1f}), "
        f"{cpu:.1f} s CPU of this process and its workers, {result.evaluations} evaluations"
    )
    print(f"   {result.verdict()}")
    if plot:
        from railvib.shells.fit_cli import plot_fit

        plot_fit(result, plot)
    limits = {
        "layers[0].thickness": 0.05,
        "layers[0].shear_wave_velocity": 0.05,
        "halfspace.shear_wave_velocity": 0.10,
    }
    for name, value in result.values.items():
        truth = TRUE_VALUES[name]
        low, high = result.intervals[name]
        verdict = f"(limit {limits[name]:.0%})" if name in limits else ""
        print(
            f"   {name:<30} {value:10.4g} error {value / truth - 1:+7.2%} {verdict:<12} "
            f"90 % [{low:.4g}, {high:.4g}] contains truth: {low <= truth <= high}"
        )


def coverage(seeds: int, workers: int) -> None:
    frequencies = np.arange(2.0, 100.0 + 1e-9, 2.0)
    print(
        f"\n3. coverage over {seeds} noise seeds, 1 dB, 5 distances x {frequencies.size} "
        "frequencies"
    )
    inside = {name: 0 for name in TRUE_VALUES}
    joint = 0
    for seed in range(1, seeds + 1):
        data = synthetic(TRUTH, frequencies, 1.0, seed=seed)
        result = railvib.fit_soil(data, layers=1, seed=seed, workers=workers)
        problem = fit_problem(data, layers=1)
        truth_chi2 = problem.score(problem.space.coordinates(TRUTH))[0]
        best_chi2 = problem.score(problem.space.coordinates(result.soil))[0]
        free = len(problem.space.parameters)
        within = truth_chi2 <= best_chi2 + delta_chi2(free)
        joint += within
        for name, truth in TRUE_VALUES.items():
            low, high = result.intervals[name]
            inside[name] += low <= truth <= high
        print(
            f"   seed {seed}: {result.seconds:5.1f} s, misfit {result.misfit_ratio:.3f} x "
            f"noise, truth chi2 - best {truth_chi2 - best_chi2:6.2f} (limit "
            f"{delta_chi2(free):.2f})"
        )
    for name, count in inside.items():
        print(f"   {name:<30} interval contains truth in {count}/{seeds}")
    print(f"   joint 90 % region contains truth in {joint}/{seeds}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--quick", action="store_true", help="kernel only")
    parser.add_argument("--plot", help="write the plot of the one-layer fit (PNG)")
    args = parser.parse_args()
    kernel(np.arange(2.0, 100.0 + 1e-9, 0.5))
    if args.quick:
        return
    done_when(args.workers, args.plot)
    coverage(args.seeds, args.workers)


if __name__ == "__main__":
    main()
