"""Benchmark of railvib.physics.soil: time and reached accuracy of the wavenumber integrals.

    python benchmarks/bench_soil.py [--quick]

Prints, for a half-space (v_S = 200 m/s) and the layered site-W soil (11 m at 270 m/s over
1000 m/s), each with ν = 1/3, ρ = 2000 kg/m³, D = 2.5 %:

- point-load transfer H_S at 6 distances (3, 5, 10, 20, 30, 50 m) × 500 frequencies
  (1–250 Hz): cold (empty cache) and cached time, and the accuracy as the relative change when
  every quadrature step is halved and the cut-off doubled (max and median over the grid);
- H_S for a pulse superposition: ~1000 distances sqrt(x² + y_j²) (x = 3…50 m, y_j along 100 m
  at 0.6 m) × 1000 frequencies (1–300 Hz), half-space, cold;
- strip stiffness k_S(ξ, f) for b = 3 m on a 500 × 3000 grid (a track-model request: every
  frequency 1–300 Hz with its own wavenumbers 1e-3…100 rad/m): cold and cached time, and the
  interpolation error against direct evaluation at 200 random grid points.

Timings are wall-clock on this machine (no assertion); ``--quick`` skips the refined runs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from railvib.physics.soil import HalfSpace, Layer, LayeredSoil, Quadrature, transfer_cache


def soils() -> dict[str, object]:
    return {
        "half-space 200 m/s": HalfSpace(shear_wave_velocity=200.0),
        "site W (11 m, 270/1000 m/s)": LayeredSoil(
            layers=(Layer(thickness=11.0, shear_wave_velocity=270.0),),
            halfspace=HalfSpace(shear_wave_velocity=1000.0),
        ),
    }


def timed(function):
    start = time.perf_counter()
    value = function()
    return value, time.perf_counter() - start


def bench_point_load(name: str, soil, quick: bool) -> None:
    r = np.array([3.0, 5.0, 10.0, 20.0, 30.0, 50.0])[:, None]
    f = np.linspace(1.0, 250.0, 500)[None, :]
    transfer_cache.clear()
    value, cold = timed(lambda: soil.point_load_transfer(r, f))
    _, cached = timed(lambda: soil.point_load_transfer(r, f))
    line = f"  H_S 6 x 500      cold {cold:6.2f} s   cached {cached * 1e3:7.2f} ms"
    if not quick:
        fine = soil.point_load_transfer(r, f, quadrature=Quadrature().refined(2.0))
        error = np.abs(value / fine - 1.0)
        line += f"   accuracy max {error.max():.1e}  median {np.median(error):.1e}"
    print(line + f"   finite {bool(np.all(np.isfinite(value)))}")


def bench_pulse_distances(soil) -> None:
    x = np.array([3.0, 5.0, 10.0, 20.0, 30.0, 50.0])
    y = np.arange(-50.0, 50.0 + 1e-9, 0.6)
    r = np.unique(np.sqrt(x[:, None] ** 2 + y[None, :] ** 2))
    f = np.linspace(1.0, 300.0, 1000)
    transfer_cache.clear()
    value, cold = timed(lambda: soil.point_load_transfer(r[:, None], f[None, :]))
    print(
        f"  H_S {r.size} x {f.size}  cold {cold:6.2f} s   (r up to {r.max():.1f} m)"
        f"   finite {bool(np.all(np.isfinite(value)))}"
    )


def bench_strip(soil, quick: bool) -> None:
    width = 3.0
    f = np.linspace(1.0, 300.0, 500)[:, None]
    scale = 1.0 + 0.5 * np.random.default_rng(0).random((500, 1))
    xi = np.geomspace(1e-3, 100.0, 3000)[None, :] * scale
    transfer_cache.clear()
    value, cold = timed(lambda: soil.strip_stiffness(xi, f, width))
    _, cached = timed(lambda: soil.strip_stiffness(xi, f, width))
    line = f"  k_S 500 x 3000   cold {cold:6.2f} s   cached {cached * 1e3:7.2f} ms"
    if not quick:
        rng = np.random.default_rng(1)
        rows, columns = rng.integers(0, 500, 200), rng.integers(0, 3000, 200)
        pairs = zip(rows, columns, strict=True)
        direct = np.array([soil.strip_stiffness(xi[i, j], f[i, 0], width) for i, j in pairs])
        error = np.abs(value[rows, columns] / direct - 1.0)
        line += f"   interpolation max {error.max():.1e}  median {np.median(error):.1e}"
    print(line + f"   finite {bool(np.all(np.isfinite(value)))}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip the accuracy runs")
    quick = parser.parse_args().quick
    for name, soil in soils().items():
        print(name)
        bench_point_load(name, soil, quick)
        if isinstance(soil, HalfSpace):
            bench_pulse_distances(soil)
        bench_strip(soil, quick)


if __name__ == "__main__":
    main()
