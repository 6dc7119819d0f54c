"""Point-load transfer function H_S(r, ω) = (1/2π) ∫₀^∞ H_zz(ξ, ω) J₀(ξr) ξ dξ (paper A1).

Method
------
1. The closed-form parts of H_zz (:mod:`._spectral`) are transformed analytically (static part
   → Boussinesq-like a₀ e^{−κr}/r, expansion terms → exponentials, Rayleigh pole of a
   half-space → −(iπ/2) H₀⁽²⁾(ξ_R r), outgoing for exp(+iωt); see :func:`analytic_parts`).
2. The remainder (smooth where the pole was subtracted, decaying like ξ⁻⁷) is integrated by the
   trapezoidal rule in a mapped variable t, on one wavenumber grid shared by all frequencies:
   t(ξ) = asinh(ξ/ξ_c)/ε + ξ/Δ, nodes at t = 0, 1, 2, …, weights dξ/dt, ξ_c a quarter of the
   smallest wavenumber ω_min/v_P,max. The step is thus ε·ξ (relative) at small ξ, where the
   poles and branch points of low frequencies lie, and at most Δ = 2π/(n_J r_max) (n_J = 4
   nodes per period of J₀ at the largest distance, rounded up to 2^(k/2) m so that nearby
   distance sets share the grid) at large ξ. The integrand is analytic in a
   strip about the real axis whose width is set by the damping (poles and branch points lie
   about D·ξ below the axis), so the trapezoidal rule converges like exp(−2πD/ε); ε = D/3 (at
   most 1 %; for a half-space, whose pole is subtracted, D is taken as at least 0.0075) gives
   a quadrature error below 1e-8. Undamped branch points of a half-space converge
   algebraically (about ε^1.5; D = 0 reaches 1e-4). The remainder is tapered off smoothly
   (C^∞ window) between ½ and 1 of ξ_max(ω) = max(12 ω/v_S,min, 20/h_top). For a layered
   soil H_zz is evaluated only at the nodes of each frequency's pole window
   [0.8 ω/v_P,max, 2.4 ω/v_S,min]; above it the remainder is interpolated from a 3 % grid,
   below it by Chebyshev polynomials in ξ² (:data:`POINT_SMOOTHING`; 5e-10 of H_S).
3. With one grid, the integral for all distances and frequencies is one product
   J₀(r ξᵀ) · (weights · ξ · remainder): no loop over (r, f) pairs. The second factor does not
   depend on the distances and is cached per soil, frequencies and grid: a table for another
   distance set on the same grid costs only the Bessel functions and the product.

Accuracy reached with the default settings (tests/test_soil.py, benchmarks/bench_soil.py):
relative change below 1e-5 (median 1e-9) when every step is halved and the cut-off doubled,
for the half-space and the layered site-W soil at 3–50 m and 1–250 Hz; the layered route and
the half-space route (pole subtracted) agree to 1e-5 on a layered soil made of the half-space.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from ...base.numerics import Quadrature
from ._cache import cache_key, transfer_cache
from ._spectral import Smoothing, SpectralModel, frequency_chunks, tabulate_remainder, taper


def wavenumber_map(xi: np.ndarray, centre: float, step: float, period: float) -> np.ndarray:
    """t(ξ) = asinh(ξ/ξ_c)/ε + ξ/Δ."""
    return np.arcsinh(xi / centre) / step + xi / period


def _map_derivative(xi: np.ndarray, centre: float, step: float, period: float) -> np.ndarray:
    return 1.0 / (step * np.sqrt(xi * xi + centre * centre)) + 1.0 / period


def mapped_grid(
    centre: float, step: float, period: float, extent: float
) -> tuple[np.ndarray, np.ndarray]:
    """Trapezoidal nodes ξ_n = ξ(t = n) up to ``extent`` and their weights dξ/dt (rad/m)."""
    count = int(np.ceil(wavenumber_map(extent, centre, step, period))) + 1
    target = np.arange(count, dtype=float)
    # t is increasing and concave: Newton from a point left of the root converges monotonically
    xi = np.minimum(centre * np.sinh(0.5 * step * target), 0.5 * period * target)
    for _ in range(200):
        residual = wavenumber_map(xi, centre, step, period) - target
        xi = xi - residual / _map_derivative(xi, centre, step, period)
        if np.max(np.abs(residual)) < 1e-10:
            break
    weights = 1.0 / _map_derivative(xi, centre, step, period)
    weights[0] *= 0.5
    weights[-1] *= 0.5
    return xi, weights


def relative_step(model: SpectralModel, settings: Quadrature) -> float:
    """ε: the relative wavenumber step that resolves the poles of the least damped medium."""
    damping = model.min_damping
    if model.pole is not None:
        damping = max(damping, settings.pole_free_damping)
    return min(settings.max_relative_step, damping / settings.points_per_width)


def snapped_radius(r_max: float) -> float:
    """``r_max`` rounded up to 2^(k/2) m: the distance a point-load grid is made for, so that
    tables of nearby distance sets share one grid (at most 41 % finer than they need). A
    prediction's receivers and the passages at each of them then share it too: excitation
    points spanning ±50 m give r_max in (50, 64] m for every receiver closer than 40 m."""
    return float(2.0 ** (np.ceil(2.0 * np.log2(r_max) - 1e-9) / 2.0))


#: Interpolation of the remainder outside each frequency's pole window: above it 10-point
#: Lagrange in ln ξ on a 3 % grid, below 0.8 ω/v_P,max Chebyshev in ξ² (24 points). H_S
#: changes by at most 5e-10 against evaluating the remainder at every node, site W and a 3 m
#: layer, 3–64 m, 0.3–282 Hz (tests/test_soil.py; 1e-11 with 8 points on a 1 % grid, which
#: evaluates H_zz at a fifth more pairs), with 4 times fewer evaluations of a layered soil's
#: H_zz.
POINT_SMOOTHING = Smoothing(step=0.03, points=10, low_points=24, smooth_below=False)
#: Where the interpolation's geometric grid starts, in multiples of the grid's centre ξ_c:
#: its nodes are placed from there. Nothing below the window is interpolated from it
#: (``smooth_below=False``: every node there is evaluated).
DIRECT_BELOW = 4.0


def remainder_integrands(
    model: SpectralModel,
    settings: Quadrature,
    r_max: float,
    smoothing: Smoothing | None = POINT_SMOOTHING,
) -> tuple[np.ndarray, tuple[tuple[np.ndarray, np.ndarray], ...]]:
    """The wavenumber grid for distances up to ``r_max`` (m) and, per chunk of frequencies,
    (frequency indices, w_n · taper · ξ_n (H_zz − closed-form parts) on the chunk's nodes):
    everything of the point-load integral that does not depend on the distance.

    The remainder is evaluated at the nodes of each frequency's pole window and interpolated
    elsewhere (``smoothing``, :func:`._spectral.tabulate_remainder`); ``smoothing=None``
    evaluates it at every node (the reference of the tests).
    """
    xi, chunks, _ = _integrands(model, settings, r_max, smoothing)
    return xi, chunks


def _integrands(model, settings, r_max, smoothing=POINT_SMOOTHING) -> tuple:
    """:func:`remainder_integrands` and the flat array of :func:`pack_integrands`: the chunks'
    values are written into it (each chunk a view), so that packing them copies nothing."""
    step = relative_step(model, settings)
    centre = 0.25 * float(np.min(model.k_low))
    period = 2.0 * np.pi / (settings.points_per_period * r_max)
    limits = model.remainder_cutoff(settings.truncation)
    xi, weights = mapped_grid(centre, step, period, float(np.max(limits)))
    blocks = [
        (index, int(np.searchsorted(xi, limits[index[-1]], side="right")))
        for index in frequency_chunks(xi, limits)
    ]
    flat = np.empty(sum(live * index.size for index, live in blocks), dtype=complex)
    chunks, start = [], 0
    for index, live in blocks:
        nodes = xi[:live]
        if smoothing is None:
            tapered = model.weighted_remainder(nodes[:, None], index)
            tapered = tapered * taper(nodes[:, None] / limits[index])
        else:
            tapered = tabulate_remainder(
                model,
                nodes,
                limits,
                index,
                direct_below=DIRECT_BELOW * centre,
                weighted=True,
                smoothing=smoothing,
            )
        values = flat[start : start + live * index.size].reshape(live, index.size)
        np.multiply(weights[:live, None], tapered, out=values)
        chunks.append((index, values))
        start += live * index.size
    return xi, tuple(chunks), flat


def pack_integrands(integrands: tuple) -> tuple[np.ndarray, np.ndarray]:
    """The nodes and the chunks' values of :func:`remainder_integrands` as two arrays (the
    values of all chunks, each raveled, one after the other)."""
    xi, chunks = integrands
    flat = [np.ravel(values) for _, values in chunks]
    return xi, np.concatenate(flat) if flat else np.zeros(0, dtype=complex)


def unpack_integrands(model: SpectralModel, settings: Quadrature, xi, flat) -> tuple:
    """:func:`remainder_integrands` from :func:`pack_integrands`'s arrays: the chunks are those
    of the nodes and the model's cut-offs (:func:`._spectral.frequency_chunks`), as computed."""
    limits = model.remainder_cutoff(settings.truncation)
    chunks, start = [], 0
    for index in frequency_chunks(xi, limits):
        live = int(np.searchsorted(xi, limits[index[-1]], side="right"))
        stop = start + live * index.size
        chunks.append((index, flat[start:stop].reshape(live, index.size)))
        start = stop
    return xi, tuple(chunks)


def cached_integrands(
    soil: object, model: SpectralModel, settings: Quadrature, radius: float, f: np.ndarray
) -> tuple:
    """:func:`remainder_integrands` of the soil at ``f`` for ``radius``, cached as two
    arrays under string keys (the nodes, and the chunks' values in one flat array), so that a
    scenario's tables can hold those of its prediction: another receiver distance (up to about
    40 m, the same grid) then needs the Bessel products only."""
    nodes_key = cache_key("point_nodes", soil, settings, radius, f)
    values_key = cache_key("point_integrands", soil, settings, radius, f)
    nodes, values = transfer_cache.get(nodes_key), transfer_cache.get(values_key)
    if nodes is not None and values is not None:
        return unpack_integrands(model, settings, nodes, values)
    nodes, _, values = _integrands(model, settings, radius)  # packed as computed
    transfer_cache.put(values_key, values)
    transfer_cache.put(nodes_key, nodes)
    return unpack_integrands(model, settings, nodes, values)  # read-only views of the cached


def point_load_table(
    model: SpectralModel,
    r: np.ndarray,
    settings: Quadrature,
    integrands: tuple | None = None,
) -> np.ndarray:
    """H_S(r, ω) for every distance ``r`` (m, 1-D) and every model frequency, m/N.

    ``integrands`` (:func:`remainder_integrands` for a radius of at least ``max(r)``) may be
    given to reuse the distance-independent work; by default they are computed for
    :func:`snapped_radius` of ``max(r)``.
    """
    r = np.asarray(r, dtype=float)
    if integrands is None:
        integrands = remainder_integrands(model, settings, snapped_radius(float(np.max(r))))
    xi, chunks = integrands
    bessel = special.j0(r[:, None] * xi[None, :])
    table = np.empty((r.size, model.omega.size), dtype=complex)
    for index, integrand in chunks:
        live = integrand.shape[0]
        # one real product for both parts: the complex integrand viewed as interleaved floats
        pairs = np.ascontiguousarray(integrand).view(np.float64)
        table[:, index] = (bessel[:, :live] @ pairs).view(complex)
    table /= 2.0 * np.pi
    return table + analytic_parts(model, r)


def analytic_parts(model: SpectralModel, r: np.ndarray) -> np.ndarray:
    """Hankel transforms (1/2π) ∫ (·) J₀(ξr) ξ dξ of the closed-form parts, (n_r, n_f), m/N.

    a₀/ξ → a₀/r; (ξ² + κ²)^{−3/2} → e^{−κr}/κ; (ξ² + κ²)^{−5/2} → (1 + κr) e^{−κr}/(3κ³);
    1/(ξ² − ξ_R²) → K₀(iξ_R r) = −(iπ/2) H₀⁽²⁾(ξ_R r); 1/(ξ² + β²) → K₀(βr);
    1/(ξ² + β²)² → r K₁(βr)/(2β).
    """
    r = np.asarray(r, dtype=float)[:, None]
    a0 = model.static_coefficient()[None, :]
    static_radius = model.static_radius()[None, :]
    c1, c2, kappa = (part[None, :] for part in model.expansion_terms())
    decay = np.exp(-kappa * r)
    value = (
        a0 * np.exp(-static_radius * r) / r
        + c1 * decay / kappa
        + c2 * (1.0 + kappa * r) * decay / (3.0 * kappa**3)
    )
    if model.pole is not None:
        strength, pole, beta = (part[None, :] for part in model.pole_terms())
        outgoing = -0.5j * np.pi * special.hankel2(0, pole * r)
        regular = special.k0(beta * r) + (pole**2 + beta**2) * r * special.k1(beta * r) / (
            2.0 * beta
        )
        value = value + strength * (outgoing - regular)
    return value / (2.0 * np.pi)
