r"""The source lines of a passage signal: H_S, the scattered pulses and the dynamic loads' arrivals.

:func:`railvib.engine.signal.passage_signal` needs, on every line f_n = n / T_S of one axle's
source window, the point transfer functions H_S(x, y_j, f_n) of the excitation points, the
scattered axle pulses of one random support and, per band, when the dynamic loads' energy
arrives (module docstring of :mod:`railvib.engine.signal`, steps 1 and 2). A slow train's window
is long and its lines are many (28 000 at 1 m/s): here they are taken in blocks of
``SOURCE_BLOCK`` lines, H_S comes from the soil's own frequency step and a spline
(:func:`source_transfer`) and the axle-pulse filter from a spline in log f
(:func:`line_filter`), so that neither the soil's work nor any (points x lines) array grows
with the window. A fast train's lines fit in one block and take the filter and H_S on the lines
themselves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.numerics import NUMERICS, Numerics
from ..physics.bands import BandGrid
from ..physics.pulses import (
    ExcitationPoints,
    FilterTable,
    LogFrequencyFilter,
    scattered_spectra,
)
from ..physics.soil import point_transfer_table
from .case import Case, slowest_shear_wave_velocity
from .sources import dynamic_sources, filter_function, filter_statistics, grid_transfer

__all__ = [
    "SOURCE_LINE_QUADRATURE",
    "Arrivals",
    "dynamic_density",
    "line_filter",
    "line_statistics",
    "soil_frequencies",
    "soil_line_step",
    "source_lines",
    "source_transfer",
]

#: Sub-samples per grid line when the dynamic loads' density is averaged over the line's cell.
CELL_SAMPLES = 16
#: Source lines per block of the synthesis: a slow train's long source window is taken in
#: blocks of lines, so that no (points x lines) array of all its lines exists (a train faster
#: than about 15 m/s has one block).
SOURCE_BLOCK = 2048
#: The axle-pulse filter is interpolated from a spline in log f where the lines are at least
#: this many times the spline's nodes (:func:`line_filter`).
FILTER_LINES_PER_NODE = 8


def source_lines(case: Case, f: np.ndarray, dynamic, rng: np.random.Generator):
    """The source lines ``f`` in blocks of ``SOURCE_BLOCK`` lines: H_S at the excitation points
    (:func:`source_transfer`), the scattered pulses of one random support on them
    (:func:`railvib.physics.pulses.scattered_spectra`; None without scatter) and the dynamic
    loads' :class:`Arrivals`. The support is drawn as ``scattered_realisations`` draws it."""
    points, q = case.points, case.stiffness_scatter
    transfer_on = _transfer_on_lines(case.soil, case.distances, f, points, case.numerics)
    arrivals = Arrivals.start(dynamic.amplitudes, dynamic.responses[:, 0], f, case.grid, points)
    scattered = None
    if q > 0.0:
        deviation_on = _deviations(case, f, rng.uniform(-1.0, 1.0, size=(1, points.count)))
        scattered = np.empty(f.size, dtype=complex)
    for start in range(0, f.size, SOURCE_BLOCK):
        stop = min(start + SOURCE_BLOCK, f.size)
        low, high = max(start - 1, 0), min(stop + 1, f.size)  # a line either side: group delays
        transfer = transfer_on(slice(low, high))
        inner, part = slice(start - low, stop - low), slice(start, stop)
        if q > 0.0:
            scattered[part] = scattered_spectra(
                transfer[..., inner],
                deviation_on(part),
                f[part],
                points,
                realisations=1,
                axle_load=case.vehicle.axle_load,
                speed=case.speed,
            )[0, 0]
        arrivals.add(transfer[0], f[low:high], inner, part)
    return scattered, arrivals


def _deviations(case: Case, f: np.ndarray, rand: np.ndarray):
    """H_F(f; 1 + q rand_j) − μ(f) of the support ``rand`` on a block ``part`` of the lines
    ``f``, as :func:`railvib.physics.pulses.scattered_spectra` takes it: from a
    :class:`~railvib.physics.pulses.FilterTable` of the block's lines, or for many lines from
    the :class:`~railvib.physics.pulses.LogFrequencyFilter` (:func:`line_filter`)."""
    q, smooth = case.stiffness_scatter, line_filter(case, f)
    if smooth is not None:
        deviation = smooth.deviation(rand)

        def on_spline(part: slice):
            values = deviation(f[part])
            return lambda local: values[local]

        return on_spline
    h_f = filter_function(case)
    mean, _ = filter_statistics(case, h_f, f)
    table_nodes = case.numerics.filter_table_nodes

    def on_lines(part: slice):
        table = FilterTable.build(h_f, f[part], q, nodes=table_nodes)
        block_mean = mean[part]
        return lambda local: table.interpolate(rand, local) - block_mean[local, None, None]

    return on_lines


def line_filter(case: Case, f: np.ndarray) -> LogFrequencyFilter | None:
    """The axle-pulse filter of the case on a spline in log f for the lines ``f``, or None.

    Where the lines (equally spaced) are at least ``FILTER_LINES_PER_NODE`` times the nodes of
    a :class:`~railvib.physics.pulses.LogFrequencyFilter` over their range (a slow train's long
    window: at 1 m/s 56 000 lines for 1 100 nodes), that filter (its values within 1e-7);
    otherwise None: the filter on the lines themselves (a train faster than about 10 m/s).
    """
    if f.size < 2:
        return None
    settings = case.numerics
    ratio = settings.log_filter_ratio
    nodes = LogFrequencyFilter.node_count(float(f[0]), float(f[-1]), ratio)
    if f.size < FILTER_LINES_PER_NODE * nodes:
        return None
    return LogFrequencyFilter.build(
        filter_function(case),
        float(f[0]),
        float(f[-1]),
        case.stiffness_scatter,
        ratio=ratio,
        statistics_nodes=settings.filter_nodes,
        table_nodes=settings.filter_table_nodes,
    )


def line_statistics(case: Case, f: np.ndarray):
    """μ and σ² of the case's axle-pulse filter on the lines ``f``: from :func:`line_filter`'s
    spline for many lines, None otherwise (then the filter on the lines: ``quasi_static``)."""
    smooth = line_filter(case, f)
    return None if smooth is None else smooth.statistics(f)


#: Nodes per period 1/tau of the soil's grid for the point transfer functions: H_S(r, f) varies
#: in f like exp(-i 2 pi f tau), tau = r / c the travel time of its slowest waves (at
#: refinement 1: :data:`railvib.base.numerics.NUMERICS`).
SOIL_NODES_PER_PERIOD = NUMERICS.line_nodes_per_period
#: The slowest waves' speed as a fraction of the slowest shear-wave velocity (below the
#: Rayleigh wave's 0.93 of a soil with Poisson's ratio 1/3).
SLOWEST_WAVE_FRACTION = 0.85


def soil_line_step(
    soil: object, x: np.ndarray, points: ExcitationPoints, per_period: float = SOIL_NODES_PER_PERIOD
) -> float:
    """The frequency step, Hz, on which H_S at the excitation points is computed and then
    interpolated: 1 / (``per_period`` tau_max) (16 at refinement 1), tau_max = r_max /
    (0.85 v_S,min) the longest travel time from a point (r_max = sqrt(x_max^2 + y_max^2));
    inf for a soil without velocities (then the table is computed on the lines themselves)."""
    slowest = slowest_shear_wave_velocity(soil)
    if slowest is None:
        return np.inf
    r_max = float(np.hypot(np.max(x), np.max(np.abs(points.positions))))
    return SLOWEST_WAVE_FRACTION * slowest / (per_period * r_max)


def source_transfer(
    soil: object, x: np.ndarray, f: np.ndarray, points, numerics: Numerics = NUMERICS
) -> np.ndarray:
    """H_S(sqrt(x^2 + y_j^2), f) on the source lines ``f`` (equally spaced), (n_x, n_j, n_f).

    The table is computed with ``numerics.source_lines`` (:data:`SOURCE_LINE_QUADRATURE` at
    refinement 1). Where the lines are at least
    as coarse as :func:`soil_line_step`, it is computed on them (fast trains); on finer lines
    (slow trains, whose windows are long) it is computed on the soil's step and interpolated
    by a cubic spline in f (real and imaginary parts), so that the soil's work does not grow
    with the signal's length. Accuracy against the direct table
    (site W, 30 m, seed 1): at 10 m/s the signal differs by 6e-6 rms and its band levels by at
    most 0.003 dB, at 1 m/s by 1.2e-6 rms and 1e-6 dB (``benchmarks/bench_uncertainty.py
    --low-speed`` prints the 10 m/s figures); the spline's own error is 4e-4 of the table's
    largest value on a half-space (tests/test_signal.py).
    """
    return _transfer_on_lines(soil, x, f, points, numerics)(slice(None))


#: The wavenumber quadrature of H_S on the source lines: the default's, with 2 nodes per period
#: of J₀(ξ r_max) instead of 4. The poles are resolved by the relative step, which this does
#: not change; it thins out the nodes at high wavenumbers, where the remainder is small and
#: smooth. The table changes by 2e-9 of its largest value (against 8 nodes per period; the
#: default's 4 give 2e-10, 1 node gives 1e-8; site W and a half-space, 3 and 30 m,
#: 0.3–282 Hz, tests/test_signal.py), a passage signal by less than 1e-10 of its rms (site W,
#: 160 km/h, 10 and 30 m), and the soil work of a passage falls by a fifth (site W's new soils:
#: 1.20 s to 0.96 s for the 832 + 845 lines of the passages at 10 and 30 m). ``predict`` keeps
#: the default. (:data:`railvib.base.numerics.NUMERICS`'s ``source_lines``.)
SOURCE_LINE_QUADRATURE = NUMERICS.source_lines


def soil_frequencies(
    soil: object, x: np.ndarray, f: np.ndarray, points, numerics: Numerics = NUMERICS
) -> np.ndarray:
    """The frequencies (Hz) at which :func:`source_transfer` computes H_S for the source lines
    ``f``: the lines themselves, or for lines finer than :func:`soil_line_step` (at
    ``numerics.line_nodes_per_period``) that step's nodes over their range."""
    step = soil_line_step(soil, x, points, numerics.line_nodes_per_period)
    if f.size < 8 or not np.isfinite(step) or f[1] - f[0] >= step:
        return f
    count = max(4, int(np.ceil((f[-1] - f[0]) / step)) + 1)
    return np.linspace(f[0], f[-1], count)


def _transfer_on_lines(soil: object, x: np.ndarray, f: np.ndarray, points, numerics: Numerics):
    """:func:`source_transfer` as a function of a slice of the lines ``f``: on a slow train's
    fine lines the spline is evaluated block by block, never on all lines at once."""
    nodes = soil_frequencies(soil, x, f, points, numerics)
    table = point_transfer_table(soil, x, nodes, points, numerics.source_lines)
    if nodes is f:
        return lambda part: table[..., part]
    # deferred: scipy.interpolate (and scipy.optimize) only for a slow passage's fine lines
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(nodes, table, axis=-1)
    return lambda part: spline(f[part])


@dataclass
class Arrivals:
    """The dynamic loads of one axle on the source lines, and when each band's energy arrives.

    ``density`` is the energy density of each line (predict's, averaged over the line's cell),
    ``band`` its band index (n_bands: above the bands); per band and excitation point,
    ``energy`` is Σ h_j² |H_S(x, y_j, f)|² over the band's lines with energy and ``moment`` the
    same sum weighted by the group delay of H_S (s), filled block by block (:meth:`add`).
    """

    density: np.ndarray
    band: np.ndarray
    energy: np.ndarray
    moment: np.ndarray
    window: np.ndarray

    @classmethod
    def start(cls, amplitudes, responses, f, grid: BandGrid, points: ExcitationPoints):
        """The density of the lines ``f``, and empty sums."""
        lower, upper = grid.edges
        nodes = grid.frequencies
        band = np.searchsorted(upper, f, side="right")  # band index of each line
        band = np.minimum(band, lower.size - 1)
        # the mean of predict's piecewise density over each line's cell [f_n - df/2, f_n + df/2]
        # (a band narrower than the line spacing keeps its energy)
        df = f[1] - f[0] if f.size > 1 else f[0]
        offsets = (np.arange(CELL_SAMPLES) + 0.5) / CELL_SAMPLES - 0.5
        sub = f[:, None] + df * offsets[None, :]
        sub_band = np.searchsorted(upper, sub, side="right")
        sub_inside = (sub >= lower[0]) & (sub_band < lower.size)
        sub_band = np.minimum(sub_band, lower.size - 1)
        density = np.zeros(sub.shape)
        for amplitude, response in zip(amplitudes, responses, strict=True):
            density += amplitude[sub_band] ** 2 * np.interp(sub, nodes, response)
        density = np.where(sub_inside, 0.5 * density / grid.widths[sub_band], 0.0).mean(axis=1)
        shape = (lower.size, points.count)
        return cls(density, band, np.zeros(shape), np.zeros(shape), points.window**2)

    def add(self, transfer: np.ndarray, f: np.ndarray, inner: slice, part: slice) -> None:
        """Add the lines ``part``: ``transfer`` is H_S(x, y_j, f) on the lines ``f``, which are
        those lines (``inner`` of ``f``) and the next and previous line where there are."""
        weights = self.window[:, None] * np.abs(transfer[:, inner]) ** 2
        step = np.angle(transfer[:, 1:] * np.conj(transfer[:, :-1]))
        delay = -step / (2.0 * np.pi * np.diff(f))[None, :]
        delay = np.concatenate([delay, delay[:, -1:]], axis=1)[:, inner]
        band = self.band[part]
        inside = self.density[part] > 0.0
        for b in np.unique(band[inside]):
            members = inside & (band == b)
            w = weights[:, members]
            self.energy[b] += w.sum(axis=1)
            self.moment[b] += np.sum(w * delay[:, members], axis=1)


def dynamic_density(
    track, soil, track_soil, vehicle, irregularities, points, x, grid, speed, support,
    excitation=None,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The dynamic loads' single-axle energy density on the band grid, as predict integrates it.

    Returns ``(amplitudes, responses)``: per irregularity type (rows, in the order support,
    unevenness, stiffness, sleeper) the band amplitude s_b (m, shape (4, n_bands)) and the
    response |H H_T|² G at the grid nodes (shape (4, n_nodes)), so that predict's dynamic band
    energy is Σ_type s_b² ∫_band response |X|² df / Δf_b (the nodes linear in between)
    (:func:`railvib.engine.sources.dynamic_sources` of the case).
    """
    case = Case(
        track=track,
        soil=soil,
        track_soil=track_soil,
        support=support,
        vehicle=vehicle,
        irregularities=irregularities,
        points=points,
        speed=speed,
        stiffness_scatter=0.0,
        distance=(float(x),),
        grid=grid,
        excitation=excitation,
    )
    dynamic = dynamic_sources(case, grid_transfer(case))
    return dynamic.amplitudes, dynamic.responses[:, 0]
