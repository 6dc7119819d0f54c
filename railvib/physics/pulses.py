"""Moving static axle loads: axle pulses on a regular and on a randomly varying support (§3.5).

One axle of static load F_0 passes the excitation points y_j (spacing dy, the sleeper distance)
and gives each an impulse F_0 dt, dt = dy / v_T, smoothed by the track filter H_F(ω) and delayed
by t_j = y_j / v_T (formulas 19, 20). The displacement spectrum at the receiver (x, y = 0) is

    u(x, ω) = F_0 dt Σ_j h(y_j) H_F(ω; k_j) H_S(x, y_j, ω) exp(−iω t_j),

with the Hanning window h (formula 25) and the soil transfer function H_S (Appendix A). With an
independent random support stiffness k_j = k_0 (1 + q·rand_j) per point (formula 24) write
H_F(ω; k_j) = μ(ω) + δ_j(ω), μ = E[H_F], σ² = E|δ_j|². Then

    u = μ(ω) F_0 dt Σ_j h_j H_S,j e^{−iωt_j}  +  F_0 dt Σ_j h_j H_S,j e^{−iωt_j} δ_j,
        (quasi-static part)                      (scattered axle pulses)

and the expected energy is |quasi-static|² + σ² (F_0 dt)² Σ_j h_j² |H_S,j|² (the reading notes'
closed form): the cross term has zero mean. railvib computes both parts this way, and the paper's
stochastic simulation (realisations of rand_j, a batched matrix product) as the reference method.

Sleeper passage, counted once. Sampling the load at the sleeper distance makes the quasi-static
sum a comb with lines at f = v_T / dy and harmonics (74 Hz at 160 km/h): the sleeper-passage
excitation, which the paper counts separately as the effective irregularity s_D of the dynamic
loads. railvib therefore evaluates the quasi-static part as the continuous integral over an
infinitely long regular track (no comb, no window needed: the moving load is subsonic),

    u_qs(x, ω) = μ(ω) F_0 (1/v_T) ∫ H_S(x, y, ω) e^{−iωy/v_T} dy = μ F_0 Ĥ_S(x, ω/v_T, ω) / v_T,

in the wavenumber domain (:func:`moving_load_transfer`), and keeps the discrete points only for
the scattered part, where the point spacing is physical (one random support per sleeper).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import special

from ..base.memo import memoize
from ..base.numerics import NUMERICS
from ..base.validate import (
    ArgumentError,
    as_real_array,
    check_int,
    check_positive,
    check_range,
    shown,
)
from .soil import point_transfer_table  # noqa: F401 - its former home; a soil quantity
from .support import soil_kernel

#: ξ x beyond which the quasi-static response is below e^{-60} of its static value and set to 0
_EVANESCENT_LIMIT = 60.0
#: The panel counts of Gauss–Legendre panels (6 nodes) of the moving-load integral on ξ_x/ξ in
#: (0, 16): each frequency gets the fewest that keep 12 nodes per period of cos(ξ_x x) at its
#: largest ξ x (the last, 320, at ξ x = 60; 40 for ξ x up to 7.5); at refinement 1
#: (:data:`railvib.base.numerics.NUMERICS`).
_MOVING_LOAD_RULES = NUMERICS.moving_load_panels


@dataclass(frozen=True, kw_only=True)
class ExcitationPoints:
    """The discrete excitation points of the track (paper §3.5.2).

    Parameters
    ----------
    spacing : float
        Distance dy between points, m (the sleeper distance, 0.6 m). Physical for the scattered
        pulses: each point has its own random support.
    length : float
        Length L of the track section, m (100 m), symmetric about the receiver, with the Hanning
        window cos²(π y / L) on the point terms (formula 25).
    """

    spacing: float = 0.6
    length: float = 100.0

    def __post_init__(self) -> None:
        check_positive("spacing", self.spacing, unit="m")
        check_positive("length", self.length, unit="m")
        if self.length < 2.0 * self.spacing:
            raise ArgumentError(
                f"length must be at least 2 * spacing = {shown(2 * self.spacing)} m, "
                f"got {shown(self.length)}",
                argument="length",
                value=self.length,
                allowed=f"[{shown(2 * self.spacing)}, inf) m",
            )

    @property
    def positions(self) -> np.ndarray:
        """Point positions y_j = j·dy, |y_j| <= L/2, m."""
        half = int(np.floor(0.5 * self.length / self.spacing + 1e-9))
        return self.spacing * np.arange(-half, half + 1)

    @property
    def window(self) -> np.ndarray:
        """Hanning weights h(y_j) = cos²(π y_j / L)."""
        return np.cos(np.pi * self.positions / self.length) ** 2

    @property
    def count(self) -> int:
        """Number of points (n + 1)."""
        return int(self.positions.size)


FilterFunction = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""H_F(f, scale): the track filter at frequencies f (Hz) for support stiffness factors ``scale``
(broadcast against f)."""


def paper_filter(speed: float, *, cutoff: float = 13.0, reference_speed: float = 160 / 3.6):
    """The simplified filter of formulas 17–18, H_F = 1 / (1 + (f / f_0)⁴).

    f_0 = cutoff · (v_T / reference_speed) · scale^¼: the paper's 13 Hz for the ballast track at
    160 km/h, proportional to the speed (ω_0 = v_T (k_S/EI)^¼) and to the fourth root of the
    support stiffness factor.

    Parameters
    ----------
    speed : float
        Train speed v_T, m/s.
    cutoff : float
        f_0 at the reference speed, Hz.
    reference_speed : float
        Speed at which f_0 = cutoff, m/s.
    """
    speed = check_positive("speed", speed, unit="m/s")
    f0 = check_positive("cutoff", cutoff, unit="Hz") * speed
    f0 /= check_positive("reference_speed", reference_speed, unit="m/s")

    def filter_function(f: np.ndarray, scale: np.ndarray) -> np.ndarray:
        return (1.0 / (1.0 + (f / (f0 * np.asarray(scale) ** 0.25)) ** 4)).astype(complex)

    return filter_function


def filter_statistics(
    filter_function: FilterFunction,
    f: np.ndarray,
    scatter: float,
    *,
    nodes: int = NUMERICS.filter_nodes,
) -> tuple[np.ndarray, np.ndarray]:
    """Mean μ = E[H_F] and variance σ² = E|H_F − μ|² over k = k_0 (1 + q·rand), rand ~ U(−1, 1).

    Gauss–Legendre quadrature in rand with ``nodes`` nodes: H_F is smooth in the stiffness for
    q < 1: with 48 nodes mean and variance agree with 4× the nodes to 1e-5 (relative) for
    q = 0.5 (tests/test_pulses.py).

    Parameters
    ----------
    filter_function : callable
        H_F(f, scale).
    f : ndarray
        Frequencies, Hz.
    scatter : float
        q, 1, in [0, 1).
    nodes : int
        Quadrature nodes.
    """
    q = check_range("stiffness_scatter", scatter, 0.0, 1.0, high_open=True)
    nodes = check_int("nodes", nodes, 1, 4096)
    return _filter_statistics(filter_function, f, q, nodes)


def _filter_statistics(
    filter_function: FilterFunction, f: np.ndarray, q: float, nodes: int = NUMERICS.filter_nodes
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`filter_statistics` of a checked scatter q in [0, 1) and node count (the engine's
    kernel, no argument checks)."""
    if q == 0.0:
        return filter_function(f, np.ones(1)), np.zeros(np.shape(f))
    r, w = np.polynomial.legendre.leggauss(nodes)
    if f.size <= _STATISTICS_CHUNK:
        return _statistics_at(filter_function, f, 1.0 + q * r, 0.5 * w)
    # a long window's many lines: in chunks, no (nodes x lines) temporary of all lines
    mean = np.empty(f.shape, dtype=complex)
    variance = np.empty(f.shape)
    for start in range(0, f.size, _STATISTICS_CHUNK):
        part = slice(start, start + _STATISTICS_CHUNK)
        mean[part], variance[part] = _statistics_at(filter_function, f[part], 1.0 + q * r, 0.5 * w)
    return mean, variance


def _statistics_at(filter_function, f, scales, weights):
    """Mean and variance of H_F(f; scale) over the quadrature's ``scales`` and ``weights``."""
    values = filter_function(f[None, :], scales[:, None])
    mean = weights @ values
    # E|H − μ|², not E|H|² − |μ|²: where H_F hardly varies with the support (low frequencies,
    # H_F ≈ 1) the difference of the two would cancel to round-off
    return mean, weights @ np.abs(values - mean[None, :]) ** 2


#: Frequencies per chunk of :func:`filter_statistics` (a long window's lines).
_STATISTICS_CHUNK = 8192
#: Elements (frequencies x realisations x points) per chunk of :func:`scattered_spectra`.
_SCATTERED_CHUNK = 2_000_000
#: Ratio of neighbouring nodes of :class:`LogFrequencyFilter`.
LOG_FILTER_RATIO = NUMERICS.log_filter_ratio


def moving_load_transfer(soil: object, x: object, f: object, speed: float) -> np.ndarray:
    """Displacement spectrum at distance x per unit load moving along the track, m/N·s.

    Ĥ_S(x, ξ, ω) / v_T with ξ = ω / v_T, where Ĥ_S(x, ξ, ω) = ∫ H_S(x, y, ω) e^{−iξy} dy
    = (1/π) ∫_0^∞ H_zz(sqrt(ξ_x² + ξ²), ω) cos(ξ_x x) dξ_x: the quasi-static response of a point
    load moving at a constant subsonic speed on the track centreline.

    Accuracy: the asymptote A/κ of H_zz (A = κ H_zz at κ = 1e4·max(ξ, ω/100 m/s); for the top
    layer A = (1 − ν)/G*) is integrated in closed form, (A/π) K_0(ξ x); the remainder, smaller
    by (v_T / v_S)² and decaying like κ⁻³ (smooth: κ ≥ ξ exceeds every
    wavenumber of a subsonic soil) is integrated by Gauss–Legendre panels on ξ_x / ξ in (0, 16)
    (6 nodes per panel; per frequency the fewest of 40, 80, 160 or 320 panels that give 12
    nodes per period of cos(ξ_x x) at its largest ξ x, 320 at ξ x = 60), relative error below
    1e-6 (tests/test_pulses.py compares with 4× refinement and with the Fourier transform along
    the track of the point-load transfer function). Where ξ x > 60 the result is set to 0 (below
    e^{−60} of the static value).

    Parameters
    ----------
    soil : object
        Anything with ``surface_compliance(xi, f)`` (half-space, layered soil).
    x : array_like
        Distances from the track, m, > 0, shape (n_x,).
    f : array_like
        Frequencies, Hz, > 0, shape (n_f,).
    speed : float
        Train speed v_T, m/s, below the slowest wave speed of the soil.

    Returns
    -------
    ndarray of complex
        Shape (n_x, n_f).
    """
    x = as_real_array("x", x, unit="m", low=0.0, low_open=True)
    f = as_real_array("f", f, unit="Hz", low=0.0, low_open=True)
    speed = check_positive("speed", speed, unit="m/s")
    return _moving_load_transfer(soil, x, f, speed)


@memoize()
def _moving_load_transfer(
    soil: object,
    x: np.ndarray,
    f: np.ndarray,
    speed: float,
    rules: tuple[int, ...] = _MOVING_LOAD_RULES,
) -> np.ndarray:
    """:func:`moving_load_transfer` of checked arguments (x, f float arrays > 0, speed > 0): the
    engine's kernel (:mod:`railvib.engine.sources`), no argument checks; ``rules`` the panel
    counts (ascending, the last at ξ x = 60: a case's ``numerics.moving_load_panels``)."""
    x, f = np.asarray(x, dtype=float).ravel(), np.asarray(f, dtype=float).ravel()
    result = np.zeros((x.size, f.size), dtype=complex)
    xi = 2.0 * np.pi * f / speed
    live = xi * x.min() < _EVANESCENT_LIMIT
    # panels that give 12 nodes per period of cos(ξ_x x) at the largest ξ x of each frequency
    needed = rules[-1] * np.minimum(xi * x.max(), _EVANESCENT_LIMIT) / _EVANESCENT_LIMIT
    fewer = 0
    for panels in rules:
        block = live & (needed > fewer) & (needed <= panels)
        fewer = panels
        if np.any(block):
            result[:, block] = _moving_load_block(soil, x, f[block], speed, panels)
    return result / speed


def _moving_load_block(
    soil: object, x: np.ndarray, f: np.ndarray, speed: float, panels: int
) -> np.ndarray:
    """v_T times :func:`moving_load_transfer` at frequencies ``f`` with ``panels`` panels."""
    result = np.zeros((x.size, f.size), dtype=complex)
    xi = 2.0 * np.pi * f / speed
    s, w = _panel_rule(16.0, panels, 6)
    kappa = xi[:, None] * np.sqrt(s[None, :] ** 2 + 1.0)
    surface_compliance = soil_kernel(soil, "surface_compliance")  # f, xi are in range here
    compliance = surface_compliance(kappa, f[:, None])
    big = 1e4 * np.maximum(xi, 2.0 * np.pi * f / 100.0)
    asymptote = big * surface_compliance(big, f)
    remainder = (compliance - asymptote[:, None] / kappa) * w
    for i, distance in enumerate(x):
        arg = xi * distance
        near = arg < _EVANESCENT_LIMIT
        oscillation = np.cos(arg[near, None] * s[None, :])
        integral = xi[near] * np.sum(remainder[near] * oscillation, axis=1)
        result[i, near] = (asymptote[near] * special.k0(arg[near]) + integral) / np.pi
    return result


def _panel_rule(extent: float, panels: int, nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss–Legendre rule on (0, extent)."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    h = extent / panels
    left = h * np.arange(panels)[:, None]
    return (left + 0.5 * h * (x + 1.0)).ravel(), np.tile(0.5 * h * w, panels)


def scattered_energy_density(
    transfer: np.ndarray,
    variance: np.ndarray,
    f: np.ndarray,
    points: ExcitationPoints,
    *,
    axle_load: float,
    speed: float,
) -> np.ndarray:
    """Expected |V|² of the scattered axle pulses of one axle, (m/s)²·s², (n_x, n_f).

    σ²(ω) (F_0 dt)² Σ_j h_j² |H_S,j|² ω², dt = dy / v_T.
    """
    dt = points.spacing / speed
    omega = 2.0 * np.pi * f
    return (axle_load * dt) ** 2 * variance * omega**2 * window_sum(transfer, points)


def window_sum(transfer: np.ndarray, points: ExcitationPoints) -> np.ndarray:
    """Σ_j h_j² |H_S(x, y_j, f)|² over the excitation points, (m/N)², shape (n_x, n_f).

    The point sum of the scattered pulses' expected energy and of the dynamic loads' moving-point
    weights G (:func:`railvib.engine.sources.moving_point_weights`).
    """
    return np.einsum("j,xjf->xf", points.window**2, np.abs(transfer) ** 2)


@dataclass(frozen=True)
class FilterTable:
    """H_F tabulated over the random variable rand in [−1, 1] of formula 24, for interpolation.

    Attributes
    ----------
    rand : ndarray
        Uniform nodes in [−1, 1], shape (n,).
    values : ndarray
        H_F(f; 1 + q·rand) at the nodes, shape (n, n_f).
    """

    rand: np.ndarray
    values: np.ndarray

    @classmethod
    def build(
        cls,
        filter_function: FilterFunction,
        f: np.ndarray,
        scatter: float,
        *,
        nodes: int = NUMERICS.filter_table_nodes,
    ) -> FilterTable:
        """Tabulate ``filter_function`` at ``nodes`` uniform values of rand.

        H_F is smooth in the stiffness; linear interpolation between 257 nodes (step 1/128)
        has a relative error of about 1e-5 for q = 0.5 (tests/test_pulses.py).
        """
        rand = np.linspace(-1.0, 1.0, check_int("nodes", nodes, 2, 100_000))
        return cls(rand=rand, values=filter_function(f[None, :], 1.0 + scatter * rand[:, None]))

    def interpolate(self, rand: np.ndarray, part: slice) -> np.ndarray:
        """H_F at the given values of rand for the frequency columns ``part``: (f, *rand.shape)."""
        position = (rand + 1.0) / (self.rand[1] - self.rand[0])
        index = np.clip(np.floor(position).astype(int), 0, self.rand.size - 2)
        weight = position - index
        values = self.values[:, part].T
        return values[:, index] * (1.0 - weight) + values[:, index + 1] * weight


@dataclass(frozen=True)
class LogFrequencyFilter:
    """H_F's mean, variance and deviations on geometric nodes in f, cubic splines in log f.

    Both axle-pulse filters are static: H_F depends on f only through ξ = ω / v_T (the track's
    H_sT) or f / f_0 (the paper's), smoothly and without resonances, so that in log f it has the
    same shape at every speed. A slow train's long window has many lines (56 000 at 1 m/s); its
    mean μ, variance σ² and the deviations H_F(f; 1 + q rand_j) − μ of a drawn support are
    computed on the nodes (about 1 000 from 0.005 to 282 Hz, 1.01 apart) and interpolated by
    cubic splines in log f (real and imaginary parts), instead of H_F at every line for every
    quadrature node and table node. Accuracy against the same quantities on the lines (the
    track filter of site W at 1, 10 and 44 m/s, scales 0.5–1.5): H_F itself within 1e-7 of
    its value and 2e-9 of its largest value; tests/test_pulses.py checks μ, σ² and the
    deviations to 1e-6 of their largest values for the paper's and the track's filter.

    Attributes
    ----------
    nodes : ndarray
        Geometric nodes, Hz.
    mean, variance : ndarray
        μ and σ² at the nodes (:func:`filter_statistics`).
    table : FilterTable or None
        H_F at the nodes over rand (None without scatter).
    """

    nodes: np.ndarray
    mean: np.ndarray
    variance: np.ndarray
    table: FilterTable | None

    @classmethod
    def build(
        cls,
        filter_function: FilterFunction,
        f_low: float,
        f_high: float,
        scatter: float,
        *,
        ratio: float = LOG_FILTER_RATIO,
        statistics_nodes: int = NUMERICS.filter_nodes,
        table_nodes: int = NUMERICS.filter_table_nodes,
    ) -> LogFrequencyFilter:
        """Nodes from ``f_low`` to ``f_high`` (Hz, 0 < f_low < f_high) about ``ratio`` (> 1)
        apart, for the scatter q in [0, 1) (checked by the caller); ``statistics_nodes`` and
        ``table_nodes`` as :func:`filter_statistics`'s and :class:`FilterTable`'s ``nodes``."""
        nodes = np.geomspace(f_low, f_high, cls.node_count(f_low, f_high, ratio))
        mean, variance = _filter_statistics(filter_function, nodes, scatter, statistics_nodes)
        table = None
        if scatter > 0.0:
            table = FilterTable.build(filter_function, nodes, scatter, nodes=table_nodes)
        return cls(nodes=nodes, mean=mean, variance=variance, table=table)

    @staticmethod
    def node_count(f_low: float, f_high: float, ratio: float = LOG_FILTER_RATIO) -> int:
        """The nodes from ``f_low`` to ``f_high`` at most ``ratio`` apart (at least 4)."""
        return max(4, int(np.ceil(np.log(f_high / f_low) / np.log(ratio))) + 1)

    def _spline(self, values: np.ndarray):
        # deferred: scipy.interpolate (and the scipy.optimize it imports) only for a slow
        # passage's long window, not at the start of every process
        from scipy.interpolate import CubicSpline

        return CubicSpline(np.log(self.nodes), values, axis=0)

    def statistics(self, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """μ and σ² (>= 0) at the frequencies ``f`` (Hz, inside the nodes' range)."""
        log_f = np.log(f)
        return self._spline(self.mean)(log_f), np.maximum(self._spline(self.variance)(log_f), 0.0)

    def deviation(self, rand: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
        """H_F(f; 1 + q rand) − μ(f) of the supports ``rand`` (values in [−1, 1]) as a function
        of frequencies f (Hz, inside the nodes' range): shape (n_f, *rand.shape)."""
        spline = self._spline(self.table.interpolate(rand, slice(None)) - self.mean[:, None, None])
        return lambda f: spline(np.log(f))


def scattered_realisations(
    transfer: np.ndarray,
    filter_function: FilterFunction,
    mean: np.ndarray,
    f: np.ndarray,
    points: ExcitationPoints,
    *,
    scatter: float,
    realisations: int,
    rng: np.random.Generator,
    axle_load: float,
    speed: float,
    table: FilterTable | None = None,
) -> np.ndarray:
    """Velocity spectra of the scattered pulses for random supports, m/s·s, (n_r, n_x, n_f).

    For each realisation r, rand_rj ~ U(−1, 1) per point, and
    V_r(x, ω) = iω F_0 dt Σ_j h_j H_S(x, y_j, ω) e^{−iωt_j} (H_F(ω; 1 + q rand_rj) − μ(ω)):
    per frequency one matrix product (realisations × points) @ (points × distances), batched
    over frequencies. H_F at the random supports is interpolated from a :class:`FilterTable`
    (built here unless given). :func:`scattered_spectra` of the drawn rand_rj.
    """
    rand = rng.uniform(-1.0, 1.0, size=(realisations, points.count))
    if table is None:
        table = FilterTable.build(filter_function, f, scatter)

    def deviation(part: slice) -> np.ndarray:
        return table.interpolate(rand, part) - mean[part, None, None]

    return scattered_spectra(
        transfer, deviation, f, points, realisations=realisations, axle_load=axle_load, speed=speed
    )


def scattered_spectra(
    transfer: np.ndarray,
    deviation: Callable[[slice], np.ndarray],
    f: np.ndarray,
    points: ExcitationPoints,
    *,
    realisations: int,
    axle_load: float,
    speed: float,
) -> np.ndarray:
    """:func:`scattered_realisations` of given supports, m/s·s, (realisations, n_x, n_f).

    ``deviation(part)`` is H_F(f; 1 + q rand_rj) − μ(f) of the supports at the frequencies
    ``f[part]``, shape (n_part, realisations, points). The frequencies are taken in chunks: no
    (frequencies × realisations × points) temporary has more than 2 million elements (32 MB),
    however many frequencies there are.
    """
    y = points.positions
    omega = 2.0 * np.pi * f
    result = np.empty((f.size, realisations, transfer.shape[0]), dtype=complex)
    chunk = max(1, _SCATTERED_CHUNK // max(1, realisations * y.size))
    for start in range(0, f.size, chunk):
        part = slice(start, start + chunk)
        delay = np.exp(-1j * omega[part, None] * (y[None, :] / speed))
        # (f, points, distances)
        coefficients = (
            np.transpose(transfer[..., part], (2, 1, 0))
            * (points.window[None, :] * delay)[:, :, None]
        )
        result[part] = deviation(part) @ coefficients
    dt = points.spacing / speed
    return np.transpose(1j * omega[:, None, None] * axle_load * dt * result, (1, 2, 0))
