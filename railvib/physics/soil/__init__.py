"""Soil: homogeneous and layered half-spaces by wavenumber integrals (paper Appendix A).

Classes (frozen, keyword-only, hashable dataclasses; SI units; time factor exp(+iωt))
------------------------------------------------------------------------------------
``HalfSpace(shear_wave_velocity, poisson_ratio=1/3, density=2000.0, damping=0.025)``
``Layer(thickness, shear_wave_velocity, poisson_ratio=1/3, density=2000.0, damping=0.025)``
``LayeredSoil(layers=(Layer, ...), halfspace=HalfSpace)`` (layers top first, stored as a tuple)

Hysteretic damping D gives complex moduli G* = G(1 + 2iD) and M* = M(1 + 2iD). Both soils offer
the same methods: ``surface_compliance(xi, f)`` (H_zz, m³/N), ``point_load_transfer(r, f)``
(H_S, m/N), ``line_load_transfer(x, f, *, length, spacing)`` (m/N·m^½),
``strip_compliance(xi, f, width)`` (H_SS, m²/N), ``strip_stiffness(xi, f, width)`` (N/m²),
``winkler_fit(width, wavenumber, f_range=(2, 80))`` ((k_W N/m², c_W N·s/m²)); LayeredSoil also
``fundamental_mode_velocity(f)``, ``equivalent_velocity(f)`` and
``dispersion_approximation(r, f)`` (Fig. A1). Every method takes an optional keyword
``quadrature=Quadrature(...)`` (numerical settings, declared with all others in
:mod:`railvib.base.numerics`; :meth:`Quadrature.refined` divides all steps by its factor).

Methods and reached accuracy
----------------------------
- H_zz: closed form for the half-space (rationalised where the Rayleigh denominator cancels, so
  f = 0 is exact); for layers the stiffness-matrix method with decaying exponentials only and a
  divided-difference second column that is regular at ω = 0 (:mod:`._layered`), so static and
  thick-layer / high-ξ cases are stable (no overflow, no NaN). Checked against the closed form
  (layers of the half-space's material: 1e-9) and Burmister's static layer on a rigid base (1e-4,
  the base being 1e8 times stiffer). Where the top layer decouples (Re ν_S h > 18) its closed
  form is used.
- H_S: static, asymptotic and (half-space) Rayleigh-pole parts in closed form, the remainder by
  the trapezoidal rule on one mapped wavenumber grid for all (r, f) and a J₀ matrix product
  (:mod:`._hankel`). A layered soil's H_zz is evaluated only in each frequency's pole window
  [0.8 ω/v_P,max, 2.4 ω/v_S,min]: below it the remainder is a Chebyshev interpolant in ξ²
  (24 values), above it a 10-point Lagrange interpolant on a 3 % grid; against evaluating
  every node, 5e-10 (tests/test_soil.py). Relative change under refinement (steps halved,
  cut-off doubled) below 1e-5, median 2e-7 (3–50 m, 1–250 Hz, site W and a 200 m/s
  half-space, the settings of :data:`railvib.base.numerics.NUMERICS`). Boussinesq limit,
  v_R/v_S = 0.9325 and r^−½ decay are tested. D = 0 works for a half-space (algebraic
  convergence at the branch points, ~1e-4); a layered soil needs D ≥ 0.001 in every medium.
- H_SS: closed-form strip integrals of those parts plus product integration of the remainder
  with a frequency-independent matrix, tabulated over ξ_y and interpolated (:mod:`._strip`);
  the layered kernel is evaluated at the fine nodes only in each frequency's pole window
  (elsewhere interpolated from a 2 % grid, 1e-8 of the remainder, whose values below
  0.8 ω/v_P,max come from the Chebyshev interpolant, 4e-16) and once per frequency.
  Against independent adaptive quadrature of H_zz: 1e-7; interpolation against direct
  evaluation: below 3e-4 (median 1e-8) for 1–300 Hz, 1e-3…100 rad/m; f = 0 with ξ > 0 is the
  static strip (against scipy quadrature of the closed-form static integrand: 1e-10); ξ = 0,
  f > 0 is the 2-D line load; ξ = 0, f = 0 raises ValueError.
- Winkler fit: k_W = Re k_S(ξ, 0); c_W = Σ ω Im k_S / Σ ω² over 40 frequencies in f_range.
- Dispersion approximation: the half-space with the top layer's ν, ρ, D and
  v_S(ω) = c₁(ω)/(v_R/v_S), c₁ the fundamental Rayleigh mode's phase velocity (:mod:`._dispersion`).

Kernel evaluations run in blocks of 8192 pairs (cache-sized; the complex square root is taken in
real arithmetic, :func:`._media.vertical_wavenumber`). A new layered soil's cold prediction and
an uncertainty sample: benchmarks/bench_new_soil.py, side by side with an earlier commit.

Timing (benchmarks/bench_soil.py, this 2-core machine while other jobs ran; unloaded about 30 %
less): H_S 6 distances × 500 frequencies, half-space 1.1 s, site W 1.2 s cold, < 1 ms cached;
H_S for ~1000 distances (pulse superposition, up to 71 m) × 1000 frequencies, half-space 3.7 s;
strip stiffness on 500 × 3000 (ξ, f), half-space 2.0 s, site W 4.7 s cold, 35 ms cached
(2026-12-16 with a load of about 9 on the 2 cores: half-space 3.4 s, site W 6.7 s, the previous
strip algorithm 3.8 s and 9.1 s in the same conditions). The
strip's quadrature matrix depends only on the soil, width and decade range of ξ (grids are built
for 0.5–300 Hz, or whole octaves beyond), so later calls with other frequencies reuse it.

Caching
-------
:data:`transfer_cache` is railvib's one cache (:mod:`railvib.base.memo`, LRU bounded at 1 GB, also
holding derived track quantities and whole predictions): it holds every point-load table, strip
table, strip quadrature matrix, strip result and mode-velocity set, keyed by the kind of result,
the soil's ``repr``, the settings and the bytes of the input arrays; equal inputs give equal keys
in every process. ``transfer_cache.save("soil.npz")`` and ``transfer_cache.load("soil.npz")``
write and read the soil's tables; ``railvib.clear_caches()`` empties the cache.

:func:`point_transfer_table` gives H_S at the excitation points of the track for a set of
receivers (the table the axle pulses and the dynamic loads are summed over).

Where the model and the paper's words differ
--------------------------------------------
- Site W (11 m at 270 m/s over 1000 m/s): small low-frequency amplitudes, a strong rise between
  5 and 10 Hz and a moderate resonance, as the paper says; the model's resonance (amplification
  over the 270 m/s half-space, 2–4×) lies at 10.6–11.3 Hz for 3–30 m, near but below the paper's
  12.5 Hz (the layer's P resonance v_P1/4h is 12.3 Hz, its S resonance 6.1 Hz).
- Fig. A1 ("good agreement" of the dispersion approximation): the model's approximation agrees
  within 30 % below 4 Hz (r ≥ 16 m) and on average above 40 Hz, but around the layer resonance
  (8–15 Hz for h = 4 m, 125/350 m/s) it is lower than the exact layered H_S, by up to a factor
  5: a velocity alone cannot carry the amplification of the slow fundamental mode there.
"""

from ...base.numerics import GRID_QUADRATURE, NUMERICS, GridQuadrature, Quadrature
from ._cache import TransferCache, transfer_cache
from ._grid import PointLoadIntegrals, point_load_grid, point_load_integrals
from ._hankel import snapped_radius
from ._points import point_transfer_table
from ._soils import HalfSpace, Layer, LayeredSoil

#: The soil's default numerical settings (:data:`railvib.base.numerics.NUMERICS`'s ``soil``).
DEFAULT_QUADRATURE = NUMERICS.soil

__all__ = [
    "DEFAULT_QUADRATURE",
    "GRID_QUADRATURE",
    "GridQuadrature",
    "HalfSpace",
    "Layer",
    "LayeredSoil",
    "PointLoadIntegrals",
    "Quadrature",
    "TransferCache",
    "point_load_grid",
    "point_load_integrals",
    "point_transfer_table",
    "snapped_radius",
    "transfer_cache",
]
