"""Strip-load compliance H_SS(ξ_y, ω) of a track of width b (paper A2, A3).

    H_SS(ξ_y, ω) = (1/2π) ∫_{−∞}^{∞} H_zz(sqrt(ξ_x² + ξ_y²), ω) p²(ξ_x) dξ_x,
    p(ξ_x) = sin(ξ_x b/2) / (ξ_x b/2).

Method
------
1. The closed-form parts of H_zz (:mod:`._spectral`) are integrated exactly with the kernels of
   :mod:`._kernels` (static strip S(η), the regularised expansion terms, the Rayleigh pole).
2. The remainder ΔH is integrated in ξ = sqrt(ξ_x² + ξ_y²) (Abel form),
   (1/π) ∫_{ξ_y}^∞ ΔH(ξ) p²(sqrt(ξ² − ξ_y²)) ξ dξ / sqrt(ξ² − ξ_y²), by product integration:
   ΔH is interpolated by local cubic Lagrange polynomials between nodes ξ_n shared by all
   frequencies. On the 24 intervals above ξ_y, where ξ/sqrt(ξ² − ξ_y²) is steep, each
   interval is integrated in u = sqrt(ξ² − ξ_y²) by 3 Gauss–Legendre points (the inverse
   square root disappears, p²(u) is smooth); above them by 2 Gauss–Legendre points in ξ
   (error about (1/48)⁴ of an interval), where the Lagrange basis at the points does not
   depend on ξ_y and a block of rows is one product with a sparse matrix. This gives a matrix
   W(ξ_y, ξ_n) independent of frequency: H_SS for all table wavenumbers and frequencies is one
   product W · ΔH(ξ_n, ω). The nodes are geometric with relative step D/6 (at most 1 %) in the
   band where poles and branch points can lie (0.5 ω_lo/v_P,max … 1.5 ω_hi/v_S,min), 1 % above
   it (where the remainder is tapered off, between ½ and 1 of max(12 ω/v_S,min, 20/h_top)) and
   4 % below it. The band is built for a canonical frequency range (0.5–300 Hz, or whole
   octaves beyond), not for the frequencies of a call, so W is computed once per soil, width
   and wavenumber range and then reused from :data:`transfer_cache` (the track model asks for
   a few frequencies at a time). ΔH(ξ_n, ω) is evaluated at the fine nodes only inside each
   frequency's own pole window and interpolated from a 2 % grid elsewhere
   (:func:`._spectral.tabulate_remainder`, error about 1e-8 of its largest value; what it
   evaluates below 0.8 ω/v_P,max comes from a Chebyshev interpolant in ξ², 4e-16); its columns
   are cached per soil and frequency, so the track model's tables, the ξ_y = 0 table and the
   Winkler fit evaluate the layered kernel once per frequency. Quadrature error: about 1e-7
   against independent adaptive quadrature of H_zz; as the change when all steps are halved,
   up to 2e-4 at a mode's peak of a layered soil (site W, 150 Hz, 3 points per damping width;
   1e-5 with 6) and 1e-4 on a half-space (test bound 3e-4; tests/test_soil_strip.py). The
   track's K_T integrates it over ξ: the band values stay within 1e-5 of the converged ones
   (the contract, :mod:`railvib.base.numerics`).
3. When more wavenumbers are asked for than a table has points, the remainder plus the smooth
   closed-form parts are tabulated on a geometric ξ_y grid covering the requested range
   (widened to whole decades): relative step D/6 in the pole band (a layered soil's modes make
   peaks of width ≈ D ξ there), D/2 for a half-space (its sharp Rayleigh-pole part is not
   tabulated but evaluated exactly at every requested point), 4 % elsewhere; the table is
   interpolated by cubic Lagrange polynomials in ln ξ_y. Interpolation error against direct
   evaluation at the requested points: below 3e-4 (median 1e-8) for the half-space and the
   layered site-W soil at 1–300 Hz, 1e-3…100 rad/m (tests, benchmark).
"""

from __future__ import annotations

import numpy as np

from ...base.numerics import Quadrature
from ._cache import cache_key, transfer_cache
from ._kernels import strip_kernels, strip_pole_kernel, strip_pole_kernel_2
from ._spectral import SpectralModel, tabulate_remainder

_PAIR_CHUNK = 400_000
#: Intervals above ξ_y integrated in u = sqrt(ξ² − ξ_y²); above them Gauss–Legendre in ξ
#: with FAR_GAUSS_POINTS points per interval.
NEAR_INTERVALS = 24
FAR_GAUSS_POINTS = 2
#: Columns a row's near intervals can reach: from its first stencil start, NEAR_INTERVALS
#: intervals of 4-node stencils.
_NEAR_BAND = NEAR_INTERVALS + 4
CANONICAL_BAND = (0.5, 300.0)


# --------------------------------------------------------------------------- closed-form parts
def smooth_strip(model: SpectralModel, xi_y: np.ndarray, index: np.ndarray, width: float):
    """(1/π) ∫ p² dξ_x of the smooth closed-form parts at (ξ_y, ω[index]), m²/N.

    All closed-form parts except the pole term 1/(ξ² − ξ_R²) (:func:`sharp_pole_strip`).
    ``xi_y`` and ``index`` broadcast; ξ_y = 0 is allowed where ω > 0.
    """
    half = 0.5 * width
    a0 = model.static_coefficient()[index]
    static_radius = model.static_radius()[index]
    c1, c2, kappa = (part[index] for part in model.expansion_terms())
    live = model.omega[index] > 0.0
    # κ is the static radius where ω > 0; at ω = 0 only the static term is used
    eta = np.sqrt(xi_y**2 + np.where(live, kappa, static_radius) ** 2) * half
    defined = eta > 0.0  # η = 0 only at ξ_y = 0, ω = 0 (a table entry never returned)
    static, third, fifth = strip_kernels(np.where(defined, eta, 1.0))
    value = a0 * static + np.where(live, c1 * half**2 * third + c2 * half**4 * fifth, 0.0)
    value = np.where(defined, value, 0.0)
    if model.pole is not None:
        strength, pole, beta = (part[index] for part in model.pole_terms())
        beta_zeta = np.sqrt(xi_y**2 + beta**2) * half
        shape = -half * strip_pole_kernel(beta_zeta)
        shape = shape - (pole**2 + beta**2) * half**3 * strip_pole_kernel_2(beta_zeta)
        value = value + np.where(live, strength * shape, 0.0)
    return value / np.pi


def sharp_pole_strip(model: SpectralModel, xi_y: np.ndarray, index: np.ndarray, width: float):
    """(1/π) ∫ P/(ξ_x² + ξ_y² − ξ_R²) p² dξ_x at (ξ_y, ω[index]), m²/N (0 without a pole).

    Peaked like 1/sqrt(ξ_y² − ξ_R²) at ξ_y ≈ Re ξ_R: evaluated exactly, never interpolated.
    """
    if model.pole is None:
        return np.zeros(np.broadcast_shapes(np.shape(xi_y), np.shape(index)), dtype=complex)
    half = 0.5 * width
    strength, pole, _ = (part[index] for part in model.pole_terms())
    squared = xi_y**2 - pole**2
    zeta = np.sqrt(squared.real + 1j * np.abs(squared.imag)) * half  # Re ζ ≥ 0, Im ζ ≥ 0
    return strength * half * strip_pole_kernel(zeta) / np.pi


def analytic_strip(model: SpectralModel, xi_y: np.ndarray, index: np.ndarray, width: float):
    """All closed-form parts: :func:`smooth_strip` + :func:`sharp_pole_strip`, m²/N."""
    return smooth_strip(model, xi_y, index, width) + sharp_pole_strip(model, xi_y, index, width)


# --------------------------------------------------------------------------- grids
def geometric_nodes(
    low: float,
    high: float,
    band: tuple[float, float],
    fine: float,
    coarse: float,
    below: float | None = None,
) -> np.ndarray:
    """Geometric nodes from ``low`` to ``high``: relative step ``fine`` inside ``band``,
    ``coarse`` above it and ``below`` (default ``coarse``) under it."""
    below = coarse if below is None else below
    edges = sorted({low, high, *(min(max(b, low), high) for b in band)})
    pieces = []
    for left, right in zip(edges[:-1], edges[1:], strict=True):
        if right <= left:
            continue
        middle = 0.5 * (left + right)
        inside = band[0] <= middle <= band[1]
        step = fine if inside else (below if middle < band[0] else coarse)
        count = max(1, int(np.ceil(np.log(right / left) / np.log1p(step))))
        pieces.append(np.geomspace(left, right, count + 1)[:-1])
    pieces.append(np.array([high]))
    return np.concatenate(pieces)


def canonical_frequencies(model: SpectralModel) -> tuple[float, float] | None:
    """Frequency range (Hz) the wavenumber grids are built for: at least 0.5–300 Hz, else whole
    octaves around the model's positive frequencies (None if there are none).

    Grids then depend on the soil and on this range only, not on the frequencies of a call, so
    that the frequency-independent quadrature matrix and the remainder values are reused by
    every call (the track model asks for a few frequencies at a time). 0.5 Hz covers the
    band-grid nodes of ``predict`` (from 0.89 Hz), so all its calls share one grid.
    """
    live = model.omega > 0.0
    if not np.any(live):
        return None
    f = model.omega[live] / (2.0 * np.pi)
    low, high = CANONICAL_BAND
    if np.min(f) < low:
        low = 2.0 ** np.floor(np.log2(np.min(f)))
    if np.max(f) > high:
        high = 2.0 ** np.ceil(np.log2(np.max(f)))
    return float(low), float(high)


def _per_omega(model: SpectralModel) -> tuple[float, float]:
    return model.slowness


def pole_band(model: SpectralModel) -> tuple[float, float]:
    """Wavenumbers where poles and branch points can lie at the canonical frequencies, rad/m:
    0.5 ω_low/v_P,max … 1.5 ω_high/v_S,min ((inf, inf) if ω = 0 only)."""
    frequencies = canonical_frequencies(model)
    if frequencies is None:
        return (np.inf, np.inf)
    low, high = _per_omega(model)
    return 0.5 * low * 2.0 * np.pi * frequencies[0], 1.5 * high * 2.0 * np.pi * frequencies[1]


def node_extent(model: SpectralModel, settings: Quadrature) -> float:
    """Largest wavenumber of the remainder at the canonical frequencies, rad/m."""
    frequencies = canonical_frequencies(model)
    layered = 20.0 / model.top_thickness if np.isfinite(model.top_thickness) else 0.0
    if frequencies is None:
        return layered
    dynamic = settings.truncation * _per_omega(model)[1] * 2.0 * np.pi * frequencies[1]
    return max(dynamic, layered)


def snapped_range(low: float, high: float) -> tuple[float, float]:
    """[low, high] widened to whole decades."""
    return 10.0 ** np.floor(np.log10(low)), 10.0 ** np.ceil(np.log10(high))


def damping_step(model: SpectralModel, settings: Quadrature, per_width: float, cap: float):
    """Relative step resolving the pole widths D·ξ with ``per_width`` points."""
    damping = model.min_damping
    if model.pole is not None:
        damping = max(damping, settings.pole_free_damping)
    return min(cap, damping / per_width)


# --------------------------------------------------------------------------- product integration
def _lagrange_denominators(nodes: np.ndarray) -> np.ndarray:
    """Π_{m≠k} (x_k − x_m) of every 4-node stencil starting at s = 0 … n − 4, shape (n − 3, 4)."""
    stencils = nodes[np.arange(nodes.size - 3)[:, None] + np.arange(4)[None, :]]
    denominators = np.ones(stencils.shape)
    for k in range(4):
        for m in range(4):
            if m != k:
                denominators[:, k] *= stencils[:, k] - stencils[:, m]
    return denominators


def _lagrange_basis(x: np.ndarray, stencil_nodes: np.ndarray, denominators: np.ndarray):
    """Cubic Lagrange basis at ``x`` (m,) on its stencil (m, 4) with the denominators (m, 4)."""
    d = x[:, None] - stencil_nodes
    d01, d23 = d[:, 0] * d[:, 1], d[:, 2] * d[:, 3]
    numerators = np.stack((d[:, 1] * d23, d[:, 0] * d23, d01 * d[:, 3], d01 * d[:, 2]), axis=1)
    return numerators / denominators


def _stencil_start(interval: np.ndarray, count: int) -> np.ndarray:
    return np.clip(interval - 1, 0, count - 4)


def strip_weights(xi_y: np.ndarray, nodes: np.ndarray, width: float, gauss: int) -> np.ndarray:
    """W with (1/π) ∫_{ξ_y}^∞ f(ξ) p² ξ dξ / sqrt(ξ² − ξ_y²) ≈ Σ_n W[i, n] f(ξ_n).

    ``xi_y`` (shape (n_t,)) lie in [nodes[0], nodes[-1]] or are 0 (then the piece (0, ξ_0)
    takes f(ξ_0), the function being even and smooth there). The first
    :data:`NEAR_INTERVALS` intervals above each ξ_y, where the factor ξ / sqrt(ξ² − ξ_y²) is
    steep, are integrated in u = sqrt(ξ² − ξ_y²) (:func:`_add_near_weights`); every interval
    above them in ξ itself (:func:`_far_weights`), where the Lagrange basis at the Gauss
    points does not depend on ξ_y and the weights are one product with a sparse matrix.
    """
    count = nodes.size
    first = np.clip(np.searchsorted(nodes, xi_y, side="right") - 1, 0, count - 2)
    result = _far_weights(xi_y, nodes, width, min(gauss, FAR_GAUSS_POINTS), first)
    _add_near_weights(result, xi_y, nodes, width, gauss, first)
    result[xi_y == 0.0, 0] += nodes[0]
    result /= np.pi
    return result


def _add_near_weights(result, xi_y, nodes, width, gauss, first) -> None:
    """Add the intervals first … first + NEAR_INTERVALS − 1 of every row (Gauss in u)."""
    count = nodes.size
    points, gauss_weights = np.polynomial.legendre.leggauss(gauss)
    denominators = _lagrange_denominators(nodes)
    per_row = np.minimum(count - 1 - first, NEAR_INTERVALS)
    for block in _row_chunks(per_row):
        rows = np.arange(block.start, block.stop)
        row = np.repeat(rows, per_row[block])
        starts = np.repeat(np.cumsum(per_row[block]) - per_row[block], per_row[block])
        interval = first[row] + np.arange(row.size) - starts
        target = xi_y[row]
        u_left = np.sqrt(np.maximum(np.maximum(nodes[interval], target) ** 2 - target**2, 0.0))
        u_right = np.sqrt(nodes[interval + 1] ** 2 - target**2)
        start = _stencil_start(interval, count)
        stencil = start[:, None] + np.arange(4)[None, :]
        stencil_nodes, stencil_denominators = nodes[stencil], denominators[start]
        half_length = 0.5 * (u_right - u_left)
        middle = 0.5 * (u_right + u_left)
        contributions = np.zeros(stencil.shape)
        for point, weight in zip(points, gauss_weights, strict=True):
            u = middle + half_length * point
            xi = np.sqrt(u * u + target * target)
            kernel = _sinc2(0.5 * width * u) * (weight * half_length)
            basis = _lagrange_basis(xi, stencil_nodes, stencil_denominators)
            contributions += basis * kernel[:, None]
        # summed per row over a band of columns from the row's first stencil start (a row's
        # stencils reach at most _NEAR_BAND columns), then added where the band is inside
        base = _stencil_start(first[block], count)
        band = stencil - base[row - block.start, None]
        local = ((row - block.start)[:, None] * _NEAR_BAND + band).ravel()
        size = (block.stop - block.start) * _NEAR_BAND
        sums = np.bincount(local, contributions.ravel(), size).reshape(-1, _NEAR_BAND)
        columns = base[:, None] + np.arange(_NEAR_BAND)[None, :]
        inside = columns < count
        result[np.broadcast_to(rows[:, None], columns.shape)[inside], columns[inside]] += sums[
            inside
        ]


def _far_weights(xi_y, nodes, width, gauss, first) -> np.ndarray:
    """Intervals from first + NEAR_INTERVALS up, Gauss–Legendre in ξ.

    The integrand p²(u) ξ/u (u = sqrt(ξ² − ξ_y²)) is analytic on these intervals, its
    singularity at ξ_y lying at least NEAR_INTERVALS interval lengths below: the
    Gauss–Legendre error of each interval is about (1/(2·NEAR_INTERVALS))^(2·gauss) of it
    (2e-7 for 24 intervals, 2 points; the weights change by 4e-9 of their largest product
    with smooth test functions against 3 points in u everywhere). The kernel values
    K[i, (n, g)] for a block of rows times the sparse matrix S[(n, g), m] = w_g L_m(ξ_(n,g))
    give the block's weights.
    """
    from scipy import sparse  # deferred: not every process's first prediction needs it

    count = nodes.size
    points, gauss_weights = np.polynomial.legendre.leggauss(gauss)
    left, right = nodes[:-1], nodes[1:]
    half_length = 0.5 * (right - left)
    xi = (0.5 * (left + right))[:, None] + half_length[:, None] * points[None, :]  # (n−1, g)
    interval = np.arange(count - 1)
    start = _stencil_start(interval, count)
    stencil = start[:, None] + np.arange(4)[None, :]
    basis = np.stack(
        [
            _lagrange_basis(xi[:, g], nodes[stencil], _lagrange_denominators(nodes)[start])
            for g in range(gauss)
        ],
        axis=1,
    )  # (n−1, g, 4)
    weight = half_length[:, None] * gauss_weights[None, :]  # (n−1, g)
    matrix = sparse.csr_matrix(
        (
            (basis * weight[:, :, None]).ravel(),
            (np.repeat(np.arange(xi.size), 4), np.repeat(stencil, gauss, axis=0).ravel()),
        ),
        shape=(xi.size, count),
    )
    result = np.zeros((xi_y.size, count))
    begin = first + NEAR_INTERVALS  # first far interval of each row
    order = np.argsort(xi_y, kind="stable")
    flat_xi, flat_xi2 = xi.ravel(), (xi * xi).ravel()
    half = 0.5 * width
    step = max(1, _PAIR_CHUNK // max(1, xi.size))
    for chunk in range(0, order.size, step):
        rows = order[chunk : chunk + step]
        low = int(begin[rows].min())
        if low >= count - 1:
            continue
        columns = slice(low * gauss, xi.size)
        u = flat_xi2[columns] - (xi_y[rows] ** 2)[:, None]
        np.maximum(u, flat_xi2[columns] * 1e-6, out=u)  # entries below a row's begin: dropped
        np.sqrt(u, out=u)
        kernel = np.sin(half * u)
        kernel /= half * u
        kernel *= kernel
        kernel *= flat_xi[columns]
        kernel /= u
        inactive = (
            np.arange(xi.size - low * gauss)[None, :] < ((begin[rows] - low) * gauss)[:, None]
        )
        kernel[inactive] = 0.0
        result[rows] = (matrix[columns].T @ kernel.T).T
    return result


def _row_chunks(per_row: np.ndarray):
    cumulative = np.cumsum(per_row)
    start = 0
    while start < per_row.size:
        base = cumulative[start] - per_row[start]
        stop = int(np.searchsorted(cumulative, base + _PAIR_CHUNK, side="right"))
        stop = max(stop, start + 1)
        yield slice(start, stop)
        start = stop


def _sinc2(x: np.ndarray) -> np.ndarray:
    return np.sinc(x / np.pi) ** 2


def remainder_values(model: SpectralModel, nodes: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Tapered remainder ΔH(ξ_n, ω) for all nodes and model frequencies, (n, n_f), m³/N.

    The columns are cached per frequency under the model's identity, in two parts: the nodes
    from the pole band up (which depend on the soil, the settings and the canonical band only,
    not on the table's wavenumbers), and the few nodes below the band (which move with the
    smallest table wavenumber: the same for every table of one set of wavenumbers, such as
    the Winkler fit's iterations and the track's frequency chunks). The track model's
    requests, the ξ_y = 0 table and the Winkler fit then evaluate the layered kernel once per
    frequency.
    """
    every = np.arange(model.omega.size)
    if not model.identity:
        return _remainder_columns(model, nodes, limits, every)
    split = int(np.searchsorted(nodes, pole_band(model)[0], side="left"))
    values = np.zeros((nodes.size, model.omega.size), dtype=complex)
    for part in (slice(0, split), slice(split, nodes.size)):
        if part.stop > part.start:
            values[part] = _cached_columns(model, nodes[part], limits)
    return values


def _cached_columns(model: SpectralModel, nodes: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """:func:`_remainder_columns` at ``nodes`` for every model frequency, each frequency's
    column cached under the model's identity, the nodes, ω and its cut-off."""
    prefix = cache_key("strip_remainder", model.identity, nodes)
    keys = [f"{prefix}-{w!r}-{limit!r}" for w, limit in zip(model.omega, limits, strict=True)]
    # the cached columns are read before anything is stored: storing the new ones may evict
    # old ones from the bounded cache (a column found by a membership test and read after the
    # new ones were stored could be gone by then)
    held = [transfer_cache.get(key) for key in keys]
    missing = np.array([j for j, column in enumerate(held) if column is None], dtype=int)
    values = np.zeros((nodes.size, model.omega.size), dtype=complex)
    for j, column in enumerate(held):
        if column is not None:
            values[:, j] = column
    if missing.size:
        computed = _remainder_columns(model, nodes, limits, missing)
        values[:, missing] = computed
        for k, j in enumerate(missing):
            transfer_cache.get_or_compute(keys[j], lambda c=computed[:, k]: c)  # stored as a copy
    return values


def _remainder_columns(
    model: SpectralModel, nodes: np.ndarray, limits: np.ndarray, which: np.ndarray
) -> np.ndarray:
    """ΔH(ξ_n, ω[which]) · taper, (n, len(which)) (:func:`._spectral.tabulate_remainder`)."""
    return tabulate_remainder(model, nodes, limits, which, direct_below=pole_band(model)[0])


def strip_nodes(model: SpectralModel, xi_y: np.ndarray, settings: Quadrature) -> np.ndarray:
    """Nodes ξ_n of the remainder for the table wavenumbers ``xi_y`` (empty if none needed).

    Relative step D/n (``strip_points_per_width``, at most 1 %) in the pole band, 1 % above it
    (the taper region), 4 % below it (where the remainder is smooth).
    """
    positive = xi_y[xi_y > 0.0]
    band = pole_band(model)
    scales = [float(np.min(positive))] if positive.size else []
    if np.isfinite(band[0]):
        scales.append(0.5 * band[0])
    low = 0.5 * min(scales)
    if np.any(xi_y == 0.0):
        low *= 1e-3  # the piece (0, ξ_0) is taken as ξ_0·ΔH(ξ_0): error O((ξ_0 / k)²)
    high = node_extent(model, settings)
    if not high > low:  # a static half-space: H_zz is its closed-form part
        return np.zeros(0)
    fine = damping_step(
        model, settings, settings.strip_points_per_width, settings.strip_max_relative_step
    )
    coarse = max(fine, settings.strip_max_relative_step)
    below = max(fine, settings.table_max_relative_step)
    return geometric_nodes(low, high, band, fine, coarse, below)


def remainder_table(
    model: SpectralModel,
    xi_y: np.ndarray,
    width: float,
    settings: Quadrature,
    used: np.ndarray | None = None,
) -> np.ndarray:
    """(1/π) ∫ ΔH p² dξ_x at the wavenumbers ``xi_y`` (n_t,) for all frequencies, (n_t, n_f);
    with ``used`` (ascending indices into ``xi_y``) only at those rows, (len(used), n_f).

    The frequency-independent matrix W(ξ_y, ξ_n) of all of ``xi_y`` is cached
    (:data:`transfer_cache`); a row's value does not depend on which rows are asked for.
    """
    chosen = np.arange(xi_y.size) if used is None else np.asarray(used)
    table = np.zeros((chosen.size, model.omega.size), dtype=complex)
    nodes = strip_nodes(model, xi_y, settings)
    if nodes.size < 4:
        return table
    inside = xi_y <= nodes[-1]
    wanted = inside[chosen]
    if not np.any(wanted):
        return table
    weights, lead = _table_weights(xi_y[inside], nodes, width, settings)
    limits = model.remainder_cutoff(settings.truncation)
    values = remainder_values(model, nodes, limits)
    # the product at every row inside: cheaper than copying the rows ``used`` reads out of W
    product = sparse_product(weights, values, lead)
    table[wanted] = product[(np.cumsum(inside) - 1)[chosen[wanted]]]
    return table


def _table_weights(rows: np.ndarray, nodes: np.ndarray, width: float, settings: Quadrature):
    """W(ξ_y, ξ_n) of :func:`strip_weights` at ``rows`` and each row's first nonzero column,
    cached (a soil's nodes are the same for every table of its track)."""
    key = cache_key("strip_weights", rows, nodes, width, settings.gauss_points)
    weights = transfer_cache.get_or_compute(
        key, lambda: strip_weights(rows, nodes, width, settings.gauss_points), copy=False
    )
    return weights, transfer_cache.get_or_compute(f"{key}-leads", lambda: row_leads(weights))


def strip_table(
    model: SpectralModel,
    rows: np.ndarray,
    width: float,
    settings: Quadrature,
    used: np.ndarray | None = None,
) -> np.ndarray:
    """Remainder plus smooth closed-form parts of H_SS at ``rows`` × all model frequencies,
    (n_t, n_f), m²/N; with ``used`` (ascending row indices) only those rows are computed, the
    others are 0."""
    chosen = rows if used is None else rows[used]
    remainder = remainder_table(model, rows, width, settings, used)
    frequency = np.arange(model.omega.size)[None, :]
    values = remainder + smooth_strip(model, chosen[:, None], frequency, width)
    if used is None:
        return values
    table = np.zeros((rows.size, model.omega.size), dtype=complex)
    table[used] = values
    return table


def stencil_rows(nodes: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """The rows of a table on ``nodes`` that :func:`interpolate_table` reads at the wavenumbers
    ``xi`` (> 0): the union of their 4-node stencils, ascending."""
    start = np.unique(_log_stencil_start(np.log(nodes), np.log(xi)))
    return np.unique((start[:, None] + np.arange(4)[None, :]).ravel())


def _log_stencil_start(log_nodes: np.ndarray, log_xi: np.ndarray) -> np.ndarray:
    """First node of the 4-node stencil of each ln ξ on the ascending ``log_nodes``."""
    interval = np.searchsorted(log_nodes, log_xi, side="right") - 1
    return _stencil_start(np.clip(interval, 0, log_nodes.size - 2), log_nodes.size)


_PRODUCT_BLOCK = 256


def row_leads(weights: np.ndarray) -> np.ndarray:
    """Index of each row's first nonzero weight (the row's length if it has none)."""
    nonzero = weights != 0.0
    return np.where(np.any(nonzero, axis=1), np.argmax(nonzero, axis=1), weights.shape[1])


def sparse_product(weights: np.ndarray, values: np.ndarray, lead: np.ndarray) -> np.ndarray:
    """``weights @ values`` (real (m, n) times complex (n, k)) over the blocks that can be
    nonzero: row i of W vanishes left of ``lead[i]`` (its wavenumber's interval) and a column
    of ΔH beyond its frequency's cut-off, so the product is taken in blocks of
    :data:`_PRODUCT_BLOCK` nodes, each with the rows that reach it and the columns alive in it
    (the same sums up to the order of their terms). Rows must come in ascending ``lead`` (the
    table's wavenumbers ascend); otherwise the dense product is taken.
    """
    n = weights.shape[1]
    if np.any(np.diff(lead) < 0):
        pairs = np.ascontiguousarray(values).view(np.float64)
        return (weights @ pairs).view(complex)
    alive = values != 0.0
    live = np.where(np.any(alive, axis=0), n - np.argmax(alive[::-1], axis=0), 0)
    column_order = np.argsort(-live, kind="stable")
    live = live[column_order]
    # one real product for both parts: the complex values viewed as interleaved floats
    pairs = np.ascontiguousarray(values[:, column_order]).view(np.float64)
    ordered = np.zeros((weights.shape[0], pairs.shape[1]))
    for start in range(0, n, _PRODUCT_BLOCK):
        stop = min(n, start + _PRODUCT_BLOCK)
        rows = int(np.searchsorted(lead, stop, side="left"))  # rows starting before stop
        columns = int(np.searchsorted(-live, -start, side="left"))  # columns alive past start
        if rows and columns:
            block = weights[:rows, start:stop] @ pairs[start:stop, : 2 * columns]
            ordered[:rows, : 2 * columns] += block
    result = np.empty((weights.shape[0], values.shape[1]), dtype=complex)
    result[:, column_order] = ordered.view(complex)
    return result


# --------------------------------------------------------------------------- table, interpolation
def table_nodes(
    xi_min: float, xi_max: float, model: SpectralModel, settings: Quadrature
) -> np.ndarray:
    """Geometric ξ_y table covering [``xi_min``, ``xi_max``] (widened to whole decades, so that
    calls with similar ranges share it), fine in the pole band, rad/m."""
    xi_min, xi_max = snapped_range(xi_min, xi_max)
    per_width = (
        settings.table_points_per_width
        if model.pole is None
        else settings.smooth_table_points_per_width
    )
    fine = damping_step(model, settings, per_width, settings.table_max_relative_step)
    nodes = geometric_nodes(
        xi_min, xi_max, pole_band(model), fine, settings.table_max_relative_step
    )
    if nodes.size < 4:
        nodes = np.geomspace(xi_min, max(xi_max, 1.01 * xi_min), 4)
    return nodes


def interpolate_table(
    table: np.ndarray,
    nodes: np.ndarray,
    xi: np.ndarray,
    index: np.ndarray,
    distinct: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Cubic Lagrange interpolation in ln ξ of ``table`` (n_t, n_f) at (ξ, frequency index).

    The stencil and its four weights are computed once per distinct ξ (a track's wavenumbers
    repeat at every frequency) and gathered for every point; ``distinct`` may give them as
    ``np.unique(xi, return_inverse=True)`` does.
    """
    distinct, inverse = np.unique(xi, return_inverse=True) if distinct is None else distinct
    log_nodes = np.log(nodes)
    log_xi = np.log(distinct)
    start = _log_stencil_start(log_nodes, log_xi)
    denominators = _lagrange_denominators(log_nodes)[start]
    d = [log_xi - log_nodes[start + k] for k in range(4)]
    d01, d23 = d[0] * d[1], d[2] * d[3]
    numerators = (d[1] * d23, d[0] * d23, d01 * d[3], d01 * d[2])
    flat = table.reshape(-1)
    columns = table.shape[1]
    base = start[inverse] * columns + index
    result = np.zeros(xi.shape, dtype=complex)
    for k in range(4):
        result += (numerators[k] / denominators[:, k])[inverse] * flat[base + k * columns]
    return result
