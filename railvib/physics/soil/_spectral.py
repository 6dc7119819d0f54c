"""What the wavenumber integrals need to know about a soil: H_zz and its closed-form parts.

A :class:`SpectralModel` holds, for a set of circular frequencies, the soil's surface compliance
H_zz(ξ, ω) and the parts of it that are integrated in closed form (per frequency). With the
high-wavenumber expansion H_zz = (a₀/ξ)(1 + β₁k²/ξ² + β₂k⁴/ξ⁴ + …) of the top medium
(a₀ = (1 − ν)/G*, k = k_S, κ = ω/v_S of the top medium) these are

- a₀ (ξ² + κ²)^{−1/2} + c₁ (ξ² + κ²)^{−3/2} + c₂ (ξ² + κ²)^{−5/2}, regular at ξ = 0 for ω > 0
  and equal to the expansion up to O(ξ⁻⁷): c₁ = a₀β₁k² + a₀κ²/2,
  c₂ = a₀β₂k⁴ − (3/8)a₀κ⁴ + (3/2)c₁κ² (at ω = 0 only the static a₀/ξ remains);
- for a homogeneous half-space, the Rayleigh pole, regularised at infinity:
  P (1/(ξ² − ξ_R²) − 1/(ξ² + β²) − (ξ_R² + β²)/(ξ² + β²)²), P = 2ξ_R A, β = |ξ_R|,
  which decays like ξ⁻⁶.

(For a layered soil the top layer dominates at high ξ, the deeper ones only by e^{−2ξh}.) The
remainder H_zz minus these parts decays like ξ⁻⁷, is smooth and even at ξ = 0 for ω > 0 and,
for the half-space, has no pole; it is what the quadratures of :mod:`._hankel` and
:mod:`._strip` integrate.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...base.interpolation import geometric_lagrange
from ._media import Medium

ComplianceFunction = Callable[[np.ndarray, np.ndarray], np.ndarray]
_CHUNK_ELEMENTS = 400_000
#: Pairs (ξ, ω) per evaluation of the kernel (:func:`in_kernel_blocks`: :func:`_flat_remainder`,
#: and the pairs of :func:`._layered.layered_compliance` for its other callers): its long chains
#: of complex operations run about 1.7 times faster when their temporaries stay in the CPU's
#: cache (128 kB each) than on arrays of 400 000 (the results do not depend on it).
KERNEL_CHUNK = 8_192


def in_kernel_blocks(function, xi: np.ndarray, second: np.ndarray, *args) -> np.ndarray:
    """``function(xi, second, *args)`` (complex, elementwise in the 1-D pairs (xi, second)),
    evaluated in blocks of :data:`KERNEL_CHUNK` pairs."""
    values = np.empty(xi.shape, dtype=complex)
    for start in range(0, xi.size, KERNEL_CHUNK):
        part = slice(start, start + KERNEL_CHUNK)
        values[part] = function(xi[part], second[part], *args)
    return values


def expansion_coefficients(gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """β₁, β₂ of H_zz = (a₀/ξ)(1 + β₁ k²/ξ² + β₂ k⁴/ξ⁴ + …) for a half-space, 1.

    From the series of s ν_P / D in s/ξ² (γ = v_S²/v_P²):
    β₁ = (3 − 4γ + 3γ²) / (4(1 − γ)),
    β₂ = (11 − 22γ + 18γ² − 2γ³ − γ⁴) / (16(1 − γ)²).
    """
    g = np.asarray(gamma, dtype=float)
    beta1 = (3.0 - 4.0 * g + 3.0 * g**2) / (4.0 * (1.0 - g))
    beta2 = (11.0 - 22.0 * g + 18.0 * g**2 - 2.0 * g**3 - g**4) / (16.0 * (1.0 - g) ** 2)
    return beta1, beta2


@dataclass(frozen=True, eq=False)
class SpectralModel:
    """H_zz of a soil at the frequencies ``omega`` with its closed-form parts.

    Attributes
    ----------
    omega : ndarray
        Circular frequencies, rad/s, shape (n_f,), ascending.
    compliance : callable
        ``compliance(xi, index)`` → H_zz at wavenumbers ``xi`` (rad/m, shape (n, 1)) and the
        frequencies ``omega[index]``, shape (n, len(index)), m³/N.
    top : Medium
        The top medium (fields scalar or of shape (n_f,)).
    pole : tuple of ndarray or None
        Rayleigh pole ξ_R (rad/m) and residue A per frequency, if subtracted.
    k_low, k_high : ndarray
        Smallest and largest wavenumber of the media, ω/v_P,max and ω/v_S,min, rad/m.
    min_damping : float
        Smallest damping ratio of the media, 1.
    slowness : tuple of float
        (1/v_P,max, 1/v_S,min) over the media and frequencies, s/m: k_low/ω and k_high/ω as
        exact material constants (grids built from them do not depend on the frequencies).
    top_thickness : float
        Thickness of the top layer, m (inf for a half-space): the deeper media influence H_zz
        by about e^{−2ξh}, so the remainder extends to ξ ≈ 20/h.
    identity : str
        What determines ``compliance`` apart from the frequency (the soil's ``repr``), or ""
        when the model is not to be cached: results of the strip quadrature that depend only
        on the soil and one frequency are cached under it and reused by later calls.
    """

    omega: np.ndarray
    compliance: ComplianceFunction
    top: Medium
    pole: tuple[np.ndarray, np.ndarray] | None
    k_low: np.ndarray
    k_high: np.ndarray
    min_damping: float
    slowness: tuple[float, float]
    top_thickness: float = np.inf
    identity: str = ""

    def remainder_cutoff(self, truncation: float) -> np.ndarray:
        """End of the remainder's taper, max(truncation·ω/v_S,min, 20/h_top), rad/m."""
        layered = 20.0 / self.top_thickness if np.isfinite(self.top_thickness) else 0.0
        return np.maximum(truncation * self.k_high, layered)

    def _per_frequency(self, value: np.ndarray) -> np.ndarray:
        return np.broadcast_to(np.asarray(value), self.omega.shape)

    def static_coefficient(self) -> np.ndarray:
        """a₀ = (1 − ν)/G* of the top medium per frequency, m²/N."""
        return self._closed_form[0]

    def static_radius(self) -> np.ndarray:
        """κ = ω/v_S of the top medium per frequency (0 at ω = 0), rad/m."""
        return self._closed_form[1]

    def expansion_terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(c₁, c₂, κ) of the regularised asymptotic terms per frequency (κ = 1 where ω = 0)."""
        return self._closed_form[2]

    def pole_terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(P = 2ξ_R A, ξ_R, β = |ξ_R|) per frequency; P = 0 where there is no pole (ω = 0)."""
        return self._closed_form[3]

    @functools.cached_property
    def _closed_form(self) -> tuple:
        """The per-frequency constants of the closed-form parts, computed once per model (the
        quadratures ask for them block by block); read-only arrays."""
        a0 = self._per_frequency(self.top.poisson_term / self.top.complex_modulus)
        kappa = self._per_frequency(self.omega / self.top.shear_velocity)
        k2 = self._per_frequency(self.top.shear_wavenumber_squared(self.omega))
        beta1, beta2 = expansion_coefficients(self.top.gamma)
        k4 = kappa**4
        c1 = a0 * (beta1 * k2 + 0.5 * kappa**2)
        c2 = a0 * (beta2 * k2**2 - 0.375 * k4) + 1.5 * c1 * kappa**2
        expansion = (c1, c2, np.where(kappa > 0.0, kappa, 1.0))
        if self.pole is None:
            zero = np.zeros(self.omega.shape, dtype=complex)
            poles = (zero, zero + 1j, np.ones(self.omega.shape))
        else:
            pole, residue = self.pole
            live = self.omega > 0.0
            # where there is no pole, ξ_R = i keeps every formula finite (its strength is 0)
            poles = (
                np.where(live, 2.0 * pole * residue, 0.0),
                np.where(live, pole, 1j),
                np.where(live, np.abs(pole), 1.0),
            )
        arrays = (a0, kappa, *expansion, *poles)
        for array in arrays:
            array.setflags(write=False)
        return arrays[0], arrays[1], arrays[2:5], arrays[5:]

    def weighted_remainder(self, xi: np.ndarray, index: np.ndarray) -> np.ndarray:
        """ξ (H_zz minus its closed-form parts) at (ξ, ω[index]), m²/N; shape (n, 1) of ξ ≥ 0.

        Written without dividing by ξ, so that ξ = 0 is allowed where ω > 0.
        """
        return xi * self.compliance(xi, index) - self.weighted_asymptote(xi, index)

    def remainder(self, xi: np.ndarray, index: np.ndarray) -> np.ndarray:
        """H_zz minus its closed-form parts at (ξ, ω[index]), m³/N; shape (n, 1) of ξ > 0."""
        return self.compliance(xi, index) - self.weighted_asymptote(xi, index) / xi

    def weighted_asymptote(self, xi: np.ndarray, index: np.ndarray) -> np.ndarray:
        """ξ times the closed-form parts of H_zz at (ξ, ω[index]), m²/N; shape (n, 1) of ξ."""
        a0 = self.static_coefficient()[index]
        static_radius = self.static_radius()[index]
        c1, c2, kappa = (part[index] for part in self.expansion_terms())
        xi2 = xi * xi
        radius2 = xi2 + kappa**2
        static = a0 * xi / np.sqrt(xi2 + static_radius**2)
        # c₁ ρ⁻³ + c₂ ρ⁻⁵ with one square root instead of two real powers
        cube = 1.0 / (radius2 * np.sqrt(radius2))
        value = static + xi * cube * (c1 + c2 / radius2)
        if self.pole is not None:
            strength, pole, beta = (part[index] for part in self.pole_terms())
            b2 = beta**2
            shape = 1.0 / (xi2 - pole**2) - 1.0 / (xi2 + b2) - (pole**2 + b2) / (xi2 + b2) ** 2
            value = value + xi * strength * shape
        return value


def taper(x: np.ndarray) -> np.ndarray:
    """Smooth (C^∞) window: 1 for x ≤ ½, 0 for x ≥ 1.

    In between, with u = 2(1 − x): e^{−1/u} / (e^{−1/u} + e^{−1/(1−u)}).
    """
    u = np.clip(2.0 * (1.0 - np.asarray(x, dtype=float)), 0.0, 1.0)
    window = (u >= 1.0).astype(float)
    inside = (u > 0.0) & (u < 1.0)
    ramp = u[inside]
    rising = np.exp(-1.0 / ramp)
    window[inside] = rising / (rising + np.exp(-1.0 / (1.0 - ramp)))
    return window


def slice_medium(medium: Medium, index: np.ndarray) -> Medium:
    """The medium's per-frequency fields taken at ``index`` (scalars stay as they are)."""
    fields = (np.asarray(v)[index] if np.ndim(v) else v for v in medium[:4])
    return Medium(*fields, medium.thickness)


# --------------------------------------------------------------------------- tabulation
def tabulate_remainder(
    model: SpectralModel,
    nodes: np.ndarray,
    limits: np.ndarray,
    which: np.ndarray,
    *,
    direct_below: float,
    weighted: bool = False,
    smoothing: Smoothing | None = None,
) -> np.ndarray:
    """ΔH(ξ_n, ω[which]) · taper(ξ_n / limits), (n, len(which)), m³/N (ξ ΔH, m²/N, if
    ``weighted``: then ξ = 0 is allowed). ``nodes`` ascending, ``limits`` per model frequency.

    At each frequency the remainder has its poles and branch points between ω/v_P,max and
    about 1.07 ω/v_S,min (the slowest Rayleigh pole); only there does it need the fine nodes.
    It is evaluated directly at the nodes in the window [½ ω/v_P,max, 2 ω/v_S,min] (widened by
    three coarse steps) and below the pole band (where the nodes are coarse anyway); at the
    other nodes it is interpolated (cubic Lagrange in ln ξ) from a geometric grid of relative
    step :data:`SMOOTH_STEP` = 2 %. There the nearest singularity is at least a factor
    2/1.07 away, ln 1.87 = 0.63 in ln ξ, so the interpolation error is about
    (0.0198/0.63)⁴ ≈ 1e-6 of the local remainder (test: below 1e-6 of the column's largest
    value against direct evaluation, tests/test_soil_strip.py). All (ξ, ω) pairs of a call
    are evaluated in one vectorised pass (in blocks of bounded memory). A half-space's
    closed-form H_zz costs less than the interpolation: it is evaluated at every node.
    ``smoothing`` (default :data:`STRIP_SMOOTHING`, the above) sets the interpolation's grid
    step and order, whether nodes below the window are interpolated at all, and the Chebyshev
    interpolant that replaces evaluations below 0.8 ω/v_P,max (:class:`Smoothing`).
    """
    if model.pole is not None:  # the half-space's closed form is cheaper than interpolation
        return _direct_columns(model, nodes, limits, which, weighted)
    smoothing = STRIP_SMOOTHING if smoothing is None else smoothing
    values = np.zeros((nodes.size, which.size), dtype=complex)
    keep = np.flatnonzero(limits[which] > 0.0)
    if keep.size == 0 or nodes.size == 0:
        return values
    index = which[keep]
    live = np.searchsorted(nodes, limits[index], side="right")
    margin = smoothing.margin
    window_low = _WINDOW[0] * model.k_low[index]
    window_high = _WINDOW[1] * model.k_high[index]
    # every set below is a range of rows per column (nodes and grid ascend): index arrays
    # are built from the ranges, not from (rows × columns) masks
    upper = np.minimum(np.searchsorted(nodes, window_high * margin, side="right"), live)
    if smoothing.smooth_below:
        # direct: [0, below) (under direct_below) and the window [lower, upper), each ≤ live
        below = np.minimum(np.searchsorted(nodes, direct_below, side="left"), live)
        lower = np.searchsorted(nodes, window_low / margin, side="left")
        lower = np.minimum(np.maximum(lower, below), live)
        upper = np.maximum(upper, lower)
        direct = _concatenated(_ranges(0, below), _ranges(lower, upper))
        smooth = _concatenated(_ranges(below, lower), _ranges(upper, live))
    else:  # every node below the window is evaluated (through the Chebyshev interpolant)
        direct = _ranges(0, upper)
        smooth = _ranges(upper, live)
    node_row, node_column = direct
    grid = _smooth_grid(nodes, direct_below, smoothing) if smooth[0].size else np.zeros(0)
    top = nodes[np.maximum(live - 1, 0)] * margin
    some = np.bincount(smooth[1], minlength=keep.size) > 0  # columns with smooth nodes
    first = np.searchsorted(grid, window_high, side="left")
    last = np.where(some, np.searchsorted(grid, top, side="right"), first)
    needed = _ranges(first, np.maximum(last, first))
    if smoothing.smooth_below:
        low_end = np.where(some, np.searchsorted(grid, window_low, side="right"), 0)
        needed = _concatenated(_ranges(0, np.minimum(low_end, first)), needed)
    grid_row, grid_column = needed
    xi = np.concatenate((nodes[node_row], grid[grid_row]))
    column = np.concatenate((node_column, grid_column))
    # a pair's abscissa by number: node n is n, grid point g is nodes.size + g
    codes = np.concatenate((node_row, nodes.size + grid_row))
    flat = _remainder_pairs(model, xi, codes, index[column], weighted, smoothing)
    values[node_row, keep[node_column]] = flat[: node_row.size]
    if grid_row.size:
        coarse = np.zeros((grid.size, keep.size), dtype=complex)
        coarse[grid_row, grid_column] = flat[node_row.size :]
        interpolated = geometric_lagrange(grid, nodes, smoothing.points) @ coarse
        rows, columns = smooth
        values[rows, keep[columns]] = interpolated[rows, columns]
    # the taper is 1 below half of the smallest cut-off and the values 0 beyond each cut-off
    start = int(np.searchsorted(nodes, 0.5 * np.min(limits[index]), side="right"))
    stop = int(np.max(live))
    if stop > start:
        x = nodes[start:stop, None]
        values[start:stop, keep] *= taper(x / limits[index][None, :])
    return values


def _ranges(start, stop) -> tuple[np.ndarray, np.ndarray]:
    """(rows, columns) of the row ranges [start[j], stop[j]) of the columns j (``start`` may be
    a scalar)."""
    stop = np.asarray(stop)
    start = np.broadcast_to(np.asarray(start), stop.shape)
    length = np.maximum(stop - start, 0)
    columns = np.repeat(np.arange(stop.size), length)
    offsets = np.repeat(np.cumsum(length) - length, length)
    rows = np.arange(columns.size) - offsets + np.repeat(start, length)
    return rows, columns


def _concatenated(*parts) -> tuple[np.ndarray, np.ndarray]:
    """The (rows, columns) of several :func:`_ranges` together."""
    return tuple(np.concatenate(arrays) for arrays in zip(*parts, strict=True))


def _remainder_pairs(model, xi, codes, index, weighted, smoothing) -> np.ndarray:
    """ΔH (ξ ΔH if ``weighted``) at the pairs (ξ[k], ω[index[k]]): evaluated, except below
    the low edge of a frequency with more than twice ``smoothing.low_points`` such pairs,
    where its Chebyshev interpolant is used (:func:`_chebyshev_low`). The low edge is
    ``smoothing.low_edge`` ω/v_P,max rounded down to 2^(k/8) rad/m, so that the frequencies
    with the same edge share their interpolation matrix. ``codes`` (integers ≥ 0) number the
    distinct ξ: equal codes, equal ξ."""
    if not smoothing.low_points:
        return _flat_remainder(model, xi, index, weighted)
    edge = _edge_ladder(smoothing.low_edge * model.k_low)
    low = xi < edge[index]
    counts = np.bincount(index[low], minlength=model.omega.size)
    interpolated = counts > 2 * smoothing.low_points  # per model frequency
    low &= interpolated[index]
    result = np.empty(xi.size, dtype=complex)
    result[~low] = _flat_remainder(model, xi[~low], index[~low], weighted)
    if np.any(interpolated):
        pairs = np.flatnonzero(low)
        result[pairs] = _chebyshev_low(
            model, xi[pairs], codes[pairs], index[pairs], edge, smoothing
        )
        if weighted:
            result[pairs] *= xi[pairs]
    return result


def _edge_ladder(edge: np.ndarray) -> np.ndarray:
    """``edge`` (rad/m, ≥ 0) rounded down to the ladder 2^(k/8) (0 stays 0)."""
    positive = edge > 0.0
    exponent = np.floor(8.0 * np.log2(np.where(positive, edge, 1.0))) / 8.0
    return np.where(positive, 2.0**exponent, 0.0)


def _chebyshev_low(model, xi, codes, index, edge, smoothing) -> np.ndarray:
    """ΔH at the pairs (ξ, ω[index]), every ξ below edge[index], by Chebyshev interpolation
    in t = ξ² on [0, edge²] of each frequency (``smoothing.low_points`` points of the first
    kind, barycentric formula; one matrix for all frequencies with the same edge).

    ΔH is even and analytic in ξ; as a function of t its nearest singularity is the branch
    point t = (ω/v_P,max)² (the other branch points and the closed-form parts' −κ² are
    farther), at s = 2t/edge² − 1 ≥ 2/0.8² − 1 = 2.125 for ``edge`` ≤ 0.8 ω/v_P,max: the
    interpolation converges like ρ^−n, ρ ≥ 2.125 + sqrt(2.125² − 1) = 4.0 (24 points:
    about 4e-15 of the largest ΔH on the interval).
    """
    points = smoothing.low_points
    order = np.arange(points)
    angle = (2 * order + 1) * np.pi / (2 * points)
    unit = np.cos(angle)  # Chebyshev points of the first kind in (−1, 1)
    weights = np.where(order % 2 == 0, 1.0, -1.0) * np.sin(angle)
    frequencies, position = _distinct(index, model.omega.size)
    span = edge[frequencies] ** 2
    t = 0.5 * span[:, None] * (1.0 + unit[None, :])  # (n_frequencies, points), all > 0
    samples = _flat_remainder(
        model, np.sqrt(t).ravel(), np.repeat(frequencies, points), weighted=False
    ).reshape(t.shape)
    result = np.empty(xi.size, dtype=complex)
    spans, group = np.unique(span, return_inverse=True)  # per frequency
    pair_group = group[position]
    by_group = np.argsort(pair_group, kind="stable")  # the pairs, group by group
    bounds = np.searchsorted(pair_group[by_group], np.arange(spans.size + 1))
    lookup = np.empty(frequencies.size, dtype=int)
    abscissa = np.zeros(int(np.max(codes)) + 1)  # every pair has a code
    abscissa[codes] = xi  # ξ by code
    for g, value in enumerate(spans):
        members = by_group[bounds[g] : bounds[g + 1]]
        columns = np.flatnonzero(group == g)
        lookup[columns] = np.arange(columns.size)
        column = lookup[position[members]]
        distinct, node = _distinct(codes[members], abscissa.size)
        nodes = abscissa[distinct]
        difference = ((2.0 / value) * (nodes * nodes)[:, None] - 1.0) - unit
        if np.any(difference == 0.0):  # a node on a Chebyshev point takes its sample
            kernel = _exact_kernel(difference, weights)
        else:
            kernel = weights / difference
        kernel /= kernel.sum(axis=1, keepdims=True)
        # one real product for the group's frequencies: samples (points, n) as float pairs
        pairs = np.ascontiguousarray(samples[columns].T).view(np.float64)
        table = (kernel @ pairs).view(complex)  # (n_nodes, n_columns)
        result[members] = table[node, column]
    return result


def _distinct(codes: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """The distinct values of the integers ``codes`` (0 ≤ code < ``size``), ascending, and each
    code's place among them: ``np.unique(codes, return_inverse=True)`` without a sort."""
    present = np.zeros(size, dtype=bool)
    present[codes] = True
    return np.flatnonzero(present), (np.cumsum(present) - 1)[codes]


def _exact_kernel(difference: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Barycentric weights w_k / (s − s_k), with the rows of a node s = s_k set to the unit
    vector of k (the interpolant takes that sample)."""
    exact = difference == 0.0
    kernel = weights / np.where(exact, 1.0, difference)
    hit = np.any(exact, axis=1)
    kernel[hit] = exact[hit]
    return kernel


SMOOTH_STEP = 0.02
_WINDOW = (0.5, 2.0)


@dataclass(frozen=True)
class Smoothing:
    """The interpolation of :func:`tabulate_remainder` outside each frequency's pole window:
    Lagrange polynomials of ``points`` nodes on a geometric grid of relative ``step``.

    The error is about (ln(1 + step) / 0.63)^points of the local remainder (the nearest
    singularity at least ln 1.87 = 0.63 away in ln ξ). ``smooth_below`` False evaluates every
    node below the window too (only the nodes above it are interpolated). With ``low_points``
    > 0 what would be evaluated below ``low_edge`` ω/v_P,max is taken from a Chebyshev
    interpolant in ξ² of that many evaluations (:func:`_chebyshev_low`, about 4e-15 of ΔH).
    """

    step: float
    points: int
    low_points: int = 0
    low_edge: float = 0.8
    smooth_below: bool = True

    @property
    def margin(self) -> float:
        """Factor by which the window is widened: the stencil's reach beyond a node."""
        return (1.0 + self.step) ** (self.points // 2 + 1)


#: The strip's: 2 %, cubic (error about 1e-6 of the local remainder); below 0.8 ω/v_P,max
#: the values it evaluates come from the Chebyshev interpolant (24 evaluations per frequency).
STRIP_SMOOTHING = Smoothing(step=SMOOTH_STEP, points=4, low_points=24)


def _direct_columns(model, nodes, limits, which, weighted) -> np.ndarray:
    """ΔH · taper at every node up to each frequency's cut-off, in blocks of frequencies."""
    values = np.zeros((nodes.size, which.size), dtype=complex)
    order = np.argsort(limits[which], kind="stable")
    order = order[limits[which][order] > 0.0]  # a static half-space has no remainder
    for block in frequency_chunks(nodes, limits[which][order]):
        local = order[block]
        index = which[local]
        live = int(np.searchsorted(nodes, limits[index].max(), side="right"))
        xi = nodes[:live, None]
        function = model.weighted_remainder if weighted else model.remainder
        values[:live, local] = function(xi, index) * taper(xi / limits[index])
    return values


def frequency_chunks(nodes: np.ndarray, sorted_limits: np.ndarray):
    """Index arrays of consecutive frequencies, whose cut-offs ``sorted_limits`` ascend, sized
    so that a chunk's frequencies times the ``nodes`` below its highest cut-off stay within
    ``_CHUNK_ELEMENTS`` (memory of one evaluation of the kernel)."""
    start = 0
    while start < sorted_limits.size:
        live = max(int(np.searchsorted(nodes, sorted_limits[start], side="right")), 1)
        stop = min(sorted_limits.size, start + max(1, _CHUNK_ELEMENTS // live))
        # the chunk's node count is set by its highest frequency: shrink until it fits
        while stop - start > 1:
            top = int(np.searchsorted(nodes, sorted_limits[stop - 1], side="right"))
            if top * (stop - start) <= _CHUNK_ELEMENTS:
                break
            stop = start + max(1, (stop - start) // 2)
        yield np.arange(start, stop)
        start = stop


def _smooth_grid(nodes: np.ndarray, low: float, smoothing: Smoothing) -> np.ndarray:
    """Geometric grid of the smoothing's step from ``low`` to the last node, its margin beyond."""
    margin = smoothing.margin
    low = max(low, nodes[nodes > 0.0][0]) / margin
    high = nodes[-1] * margin
    count = int(np.ceil(np.log(high / low) / np.log1p(smoothing.step))) + 1
    return np.geomspace(low, high, max(count, smoothing.points))


def _flat_remainder(model, xi: np.ndarray, index: np.ndarray, weighted: bool) -> np.ndarray:
    """ΔH (or ξ ΔH) at the pairs (ξ[k], ω[index[k]]), in blocks of bounded memory."""
    function = model.weighted_remainder if weighted else model.remainder
    return in_kernel_blocks(lambda x, i: function(x[None, :], i)[0], xi, index)
