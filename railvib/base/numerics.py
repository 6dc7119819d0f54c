"""The numerical settings of railvib, in one place: every quadrature and grid, with its accuracy.

None of these is physics: each one trades accuracy for time. A prediction or a passage signal
takes all of them from one :class:`Numerics` (the case's, :func:`numerics`), which scales them
together by one factor, the *refinement* (``predict(..., refinement=...)``, the command line's
``--refinement``; default 1, allowed [0.25, 4]): every step is divided by it, every node count
and cut-off multiplied by it. The converged reference of the accuracy contract is refinement 8
(the same mechanism outside the public range; tests/test_contract.py, ``--contract``).

The settings at refinement 1 (:data:`NUMERICS`), and what each is accurate to
-----------------------------------------------------------------------------
Each figure is the setting's own error, measured with everything else fixed (tests and
benchmarks named); the contract below is what they give together in the band values.

- ``soil`` (:class:`Quadrature`: 2 nodes per damping width of a pole in H_S (relative step at
  most 1.5 %), 2 per period of J₀(ξ r_max), cut-off 12 ω/v_S,min; 3 per width in the strip
  integral (at most 1 %); strip tables 4 per width where poles lie (2 on a half-space), 4 %
  elsewhere): H_S changes by at most 1e-5 (median 2e-7) when every step is halved (3–50 m,
  1–250 Hz, site W and a 200 m/s half-space); H_SS by at most 2e-4 at a layered soil's mode
  peak (site W, 150 Hz; 1e-4 on a half-space), its table interpolation is within 1.8e-4
  (half-space) and 6e-5 (site W) of direct evaluation (tests/test_soil.py,
  tests/test_soil_strip.py). The cut-off is the one setting that must not be coarser: at 6
  ω/v_S,min the bands move by 1.6e-4.
- ``source_lines``: the same settings for H_S on a passage signal's source lines
  (:mod:`railvib.engine.source_lines`): within 2e-6 of its largest value against 8 nodes per
  period (tests/test_signal.py).
- ``line_nodes_per_period`` (16): a slow passage's H_S is computed on a frequency step of
  1/(16 τ_max) and interpolated by a spline in f (τ_max the longest travel time): at 10 m/s the
  signal within 6e-6 rms, at 1 m/s 1.2e-6 (:func:`railvib.engine.source_lines.source_transfer`).
- ``track`` (:class:`WavenumberQuadrature`, panels of 0.04 ξ_c, 12 tail nodes: about 1 600
  nodes per frequency): K_T of a track on a soil (its strip stiffness or its fitted Winkler
  support, both damped by radiation: no sharp peak in ξ); on a Winkler support of damping
  2e4 N s/m² (loss factor about 0.1) within 2e-9 of the residue solution, but 10 % off at 2e3
  (loss factor 0.01). ``explicit_track`` (panels of 0.01 ξ_c, 48 tail nodes: about 6 500
  nodes): K_T on an explicit support, which may be that weakly damped: 6e-5 there, 1e-15 from
  loss factor 0.1 (tests/test_track.py; the library's ``track_compliance`` default).
- ``static_track`` (panels of 0.1 ξ_c): the static, smooth integrand of H_kT (formula 15):
  the bands do not move when its panels are halved.
- ``moving_load_panels`` (40, 80, 160, 320 panels of 6 Gauss nodes on ξ_x/ξ in (0, 16), the
  fewest that keep 12 nodes per period of cos(ξ_x x)): the quasi-static response within 1e-6
  of a 4× refined rule (:func:`railvib.physics.pulses.moving_load_transfer`); with half the
  panels the bands where it is nearly evanescent (ξ x near 60) move by 6e-2.
- ``filter_nodes`` (48): Gauss–Legendre nodes of the axle-pulse filter's mean and variance over
  the random support (:func:`railvib.physics.pulses.filter_statistics`): 1e-10 against 384;
  ``filter_table_nodes`` (257): its table over rand for the stochastic simulation and the
  signal, linear between nodes: 1e-5 (q = 0.5); ``log_filter_ratio`` (1.01): a slow passage's
  filter spline in log f, within 1e-7.
- ``points_per_band`` (16, :class:`railvib.physics.bands.BandGrid`): the frequency grid of every
  spectrum; the train's axle-sequence spectrum is integrated exactly against the linear
  interpolant between its nodes (the band grid's error: below). ``track_points_per_band``
  (16): K_T at the grid's own nodes; on a layered soil it is not smooth enough in frequency
  for fewer (interpolated from 8 points per band: 2e-4 in the one-layer soil's bands; from
  12: 1.3e-5).

- ``footing_per_octave`` (8: 0.25 Hz to 332 Hz), ``footing_cells_per_wavelength`` (6),
  ``footing_radius_points`` (16): a building's rigid-footing problem
  (:mod:`railvib.physics.building._foundation`) is solved at 8 frequencies per octave (cubic
  Lagrange in log f between them; against 32, the band levels of |H|² of the foundation and
  the floors on site W within 0.65 dB for the house, 0.78 dB for the flats, 1.3 dB for the
  raft frame, below 80 Hz within 0.5 dB), on a
  lattice of at least 6 cells per shear wavelength of the top medium (against 12, within
  0.5 dB below 80 Hz) with the soil's H_S tabulated at 16 radius steps per shear wavelength
  (cubic interpolation, about 1e-3 of H_S's regular part); tests/test_building_physics.py,
  benchmarks/bench_building.py --accuracy.
- ``building_signal_per_octave`` (96): the building's transfer that filters a passage signal
  is computed at 96 frequencies per octave and interpolated to the FFT's lines (a floor
  resonance of 1 % damping spans 3 steps) (:mod:`railvib.engine.building`).

The contract
------------
The default bands of ``predict`` against refinement 8 on the same band grid, every part (total,
static, dynamic, quasi-static, scattered, dynamic load), every band, 3, 10 and 30 m, six soils
(a half-space, one layer, two layers over a half-space; each soft and stiff; 160 km/h, q = 0.5):
within 1e-4 relative (0.001 dB), tests/test_contract.py (``--contract``; the measured figures in
benchmarks/results-numerics-2026-12-24.txt and the README's performance table). The band grid's
own error, 16 against 64 points per band: see the README.

Kept fixed (not scaled): a footing's lattice cap of 700 cells per quarter (a dense solve per
frequency whose cost grows with the cube of the cells: beyond it the resolution is reduced and
:attr:`railvib.physics.building._foundation.FootingTable.resolution` says so), the floors'
modal sums (modes to 1 kHz, orders to 25), the strip's Gauss points per interval and near
intervals, the Chebyshev and Lagrange orders of the soil's interpolants (their errors are 1e-8
and below, documented in :mod:`railvib.physics.soil`), the Winkler fit's 8 fixed-point
iterations and 40 frequencies (they define the fitted support), the fit's own
:class:`GridQuadrature` (:func:`railvib.fit_soil`; about 1e-3, documented there).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields, replace
from functools import cached_property

import numpy as np

from .validate import check_int, check_positive, check_range, shown

__all__ = [
    "GRID_QUADRATURE",
    "NUMERICS",
    "TOP_BAND_EDGE",
    "GridQuadrature",
    "Numerics",
    "Quadrature",
    "WavenumberQuadrature",
    "numerics",
]

#: The upper edge of the top band (250 Hz), 1000 · 10^(−11/20) Hz
#: (:func:`railvib.physics.bands.band_edges`): the footing frequencies reach past it.
TOP_BAND_EDGE = 1000.0 * 10.0 ** (-11.0 / 20.0)


# --------------------------------------------------------------------------- the soil's integrals
@dataclass(frozen=True, kw_only=True)
class Quadrature:
    """Step sizes and cut-offs of the soil's wavenumber quadratures (H_S and H_SS).

    Parameters
    ----------
    points_per_width : float
        Nodes per damping width of a pole in the point-load integral: relative step
        ε = D_min / points_per_width, 1.
    max_relative_step : float
        Upper bound of ε, 1.
    pole_free_damping : float
        For a half-space (Rayleigh pole subtracted) ε is computed with at least this damping, 1.
    points_per_period : float
        Nodes per period of J₀(ξ r_max) in the point-load integral, 1.
    truncation : float
        Cut-off of the remainder ξ_max = truncation · ω / v_S,min, 1.
    strip_points_per_width : float
        Nodes per damping width of a pole in the strip integral (ε_strip = D / this), 1.
    strip_max_relative_step : float
        Upper bound of the strip quadrature's relative step, 1.
    table_points_per_width : float
        Table points per damping width of the strip compliance over ξ_y (ε_table = D / this);
        only where poles can lie, 1.
    smooth_table_points_per_width : float
        The same for a half-space, whose sharp Rayleigh-pole part is evaluated exactly and not
        tabulated, 1.
    table_max_relative_step : float
        Upper bound of the table's relative step (everywhere else), 1.
    gauss_points : int
        Gauss–Legendre points per interval of the strip's product integration near ξ_y (in
        u = sqrt(ξ² − ξ_y²)); further up at most 2, in ξ (:mod:`railvib.physics.soil._strip`).
    """

    points_per_width: float = 2.0
    max_relative_step: float = 0.015
    pole_free_damping: float = 0.0075
    points_per_period: float = 2.0
    truncation: float = 12.0
    strip_points_per_width: float = 3.0
    strip_max_relative_step: float = 0.01
    table_points_per_width: float = 4.0
    smooth_table_points_per_width: float = 2.0
    table_max_relative_step: float = 0.04
    gauss_points: int = 3

    def __post_init__(self) -> None:
        for item in fields(self):
            if item.name == "gauss_points":
                continue
            check_positive(item.name, getattr(self, item.name))
        check_range("max_relative_step", self.max_relative_step, 0.0, 0.1, low_open=True)
        check_int("gauss_points", self.gauss_points, 1, 16)

    def refined(self, factor: float = 2.0) -> Quadrature:
        """All steps divided by ``factor`` and the cut-off multiplied by it."""
        factor = check_positive("factor", factor)
        return replace(
            self,
            points_per_width=self.points_per_width * factor,
            max_relative_step=self.max_relative_step / factor,
            points_per_period=self.points_per_period * factor,
            truncation=self.truncation * factor,
            strip_points_per_width=self.strip_points_per_width * factor,
            strip_max_relative_step=self.strip_max_relative_step / factor,
            table_points_per_width=self.table_points_per_width * factor,
            smooth_table_points_per_width=self.smooth_table_points_per_width * factor,
            table_max_relative_step=self.table_max_relative_step / factor,
        )


# --------------------------------------------------------------------------- the track's integrals
@dataclass(frozen=True, kw_only=True)
class WavenumberQuadrature:
    """Quadrature over the track wavenumber ξ for the integrals of formulas 4 and 15.

    The integrands are even in ξ, decay like 1/(EI ξ⁴) and have narrow peaks where a bending
    wave propagates along the track (peak width about η ξ_p / 4 for a loss factor η). They are
    integrated on (0, ∞) in the scaled variable s = ξ / ξ_c, with ξ_c a characteristic
    wavenumber per frequency:

    - s in (0, s_dense): Gauss–Legendre panels of width h (8 nodes each), geometrically graded
      towards s = 0 (the static strip stiffness of a continuous soil vanishes like 1/ln(1/ξ));
    - s in (s_dense, ∞): the map s = s_dense / u, u in (0, 1], with Gauss–Legendre nodes in u;
      the integrand times ds/du behaves like u² there, so a few dozen nodes are exact.

    Accuracy of the default (h = 0.01, 8 nodes, s_dense = 8, 48 tail nodes: about 6500 nodes
    per frequency), against the residue solution of a beam on a Kelvin foundation
    (tests/test_track.py): relative error below 1e-9 where the propagating wave has a loss
    factor of 0.1 or more, below 1e-4 down to a loss factor of about 0.01 (the narrowest peak
    then spans about one panel).

    Parameters
    ----------
    panel_width : float
        Width h of the Gauss–Legendre panels in units of ξ_c, 1.
    dense_extent : float
        End s_dense of the panel region in units of ξ_c, 1.
    nodes_per_panel : int
        Gauss–Legendre nodes per panel.
    tail_nodes : int
        Gauss–Legendre nodes of the mapped tail.
    grading_levels : int
        Number of geometrically graded panels (factor 4) inside the first panel.
    """

    panel_width: float = 0.01
    dense_extent: float = 8.0
    nodes_per_panel: int = 8
    tail_nodes: int = 48
    grading_levels: int = 6

    def __post_init__(self) -> None:
        check_positive("panel_width", self.panel_width)
        check_positive("dense_extent", self.dense_extent)
        check_int("nodes_per_panel", self.nodes_per_panel, 1, 64)
        check_int("tail_nodes", self.tail_nodes, 1, 4096)
        check_int("grading_levels", self.grading_levels, 0, 40)
        if self.panel_width >= self.dense_extent:
            raise ValueError(
                f"panel_width must be below dense_extent = {shown(self.dense_extent)}, "
                f"got {shown(self.panel_width)}"
            )

    def refined(self, factor: float = 2.0) -> WavenumberQuadrature:
        """This rule with ``factor`` times narrower panels and ``factor`` times more tail nodes
        (rounded up)."""
        factor = check_positive("factor", factor)
        return replace(
            self,
            panel_width=self.panel_width / factor,
            tail_nodes=max(1, math.ceil(self.tail_nodes * factor - 1e-9)),
        )

    @cached_property
    def rule(self) -> tuple[np.ndarray, np.ndarray]:
        """Nodes s and weights w with Σ w g(s) ≈ ∫_0^∞ g(s) ds."""
        x, w = np.polynomial.legendre.leggauss(self.nodes_per_panel)
        h = self.panel_width
        graded = h * 4.0 ** -np.arange(self.grading_levels, 0, -1)
        breaks = np.concatenate(([0.0], graded, np.arange(h, self.dense_extent + 0.5 * h, h)))
        breaks[-1] = self.dense_extent
        left, right = breaks[:-1, None], breaks[1:, None]
        nodes = 0.5 * (left + right) + 0.5 * (right - left) * x
        weights = 0.5 * (right - left) * w
        u, wu = np.polynomial.legendre.leggauss(self.tail_nodes)
        u = 0.5 * (u + 1.0)
        wu = 0.5 * wu
        tail_nodes = self.dense_extent / u
        tail_weights = wu * self.dense_extent / u**2
        return (
            np.concatenate((nodes.ravel(), tail_nodes)),
            np.concatenate((weights.ravel(), tail_weights)),
        )


# --------------------------------------------------------------------------- the fit's grid
@dataclass(frozen=True, kw_only=True)
class GridQuadrature:
    """Numerical settings of :func:`railvib.physics.soil.point_load_grid` (a fit's forward model,
    about 1e-3; not scaled by the refinement).

    Parameters
    ----------
    points_per_width : float
        Nodes per damping width of a pole: relative step ε = D_min / points_per_width, 1.
    max_relative_step : float
        Upper bound of ε, 1.
    min_relative_step : float
        Lower bound of ε, 1 (default 0: none). A floor makes the cost independent of the
        damping, at the price of accuracy where D_min < points_per_width · floor (a cheap
        model that only steers a search).
    points_per_period : float
        Nodes per period of J₀(ξ r_max), 1.
    truncation : float
        End of the remainder's taper, truncation · ω / v_S,min (it starts at half of it), 1.
    layer_cutoff : float
        The taper ends no lower than layer_cutoff / h_top (the deeper media change H_zz by about
        e^{−2ξh_top}), 1.
    group_ratio : float
        Frequencies within this ratio of a group's lowest share one wavenumber grid, > 1.
    """

    points_per_width: float = 1.2
    max_relative_step: float = 0.05
    min_relative_step: float = 0.0
    points_per_period: float = 2.5
    truncation: float = 5.0
    layer_cutoff: float = 12.0
    group_ratio: float = 1.25

    def __post_init__(self) -> None:
        for item in fields(self):
            if item.name != "min_relative_step":
                check_positive(item.name, getattr(self, item.name))
        check_range("max_relative_step", self.max_relative_step, 0.0, 0.1, low_open=True)
        check_range("min_relative_step", self.min_relative_step, 0.0, self.max_relative_step)
        check_range("group_ratio", self.group_ratio, 1.0, 4.0, low_open=True)

    def refined(self, factor: float = 2.0) -> GridQuadrature:
        """All steps divided by ``factor`` and the cut-offs multiplied by it."""
        factor = check_positive("factor", factor)
        return replace(
            self,
            points_per_width=self.points_per_width * factor,
            max_relative_step=self.max_relative_step / factor,
            min_relative_step=self.min_relative_step / factor,
            points_per_period=self.points_per_period * factor,
            truncation=self.truncation * factor,
            layer_cutoff=self.layer_cutoff * factor,
        )


#: The fit's forward model (:func:`railvib.fit_soil`, :mod:`railvib.physics.soil._grid`).
GRID_QUADRATURE = GridQuadrature()


# --------------------------------------------------------------------------- all of a case's
def _count(value: int, factor: float, low: int = 1) -> int:
    """``value · factor`` rounded to the nearest integer, at least ``low``."""
    return max(low, int(math.floor(value * factor + 0.5)))


@dataclass(frozen=True, kw_only=True)
class Numerics:
    """Every numerical setting of a prediction and a passage signal (module docstring).

    Attributes
    ----------
    refinement : float
        The factor these settings are refined by from :data:`NUMERICS`, 1.
    soil, source_lines : Quadrature
        The soil's integrals: predict's, and a passage's on its source lines.
    line_nodes_per_period : float
        Nodes per period of a slow passage's H_S in frequency (its travel time), 1.
    track, explicit_track, static_track : WavenumberQuadrature
        The track's integrals: K_T (formula 4) on a soil (radiation-damped) and on an explicit
        support (which may be weakly damped), and the static H_kT (formula 15).
    moving_load_panels : tuple of int
        The panel counts of the moving-load integral, ascending (the last at ξ x = 60).
    filter_nodes : int
        Gauss–Legendre nodes over rand of the axle-pulse filter's mean and variance.
    filter_table_nodes : int
        Nodes over rand of the filter's table (stochastic simulation, passage signals).
    log_filter_ratio : float
        Ratio of neighbouring frequencies of a slow passage's filter spline, > 1.
    points_per_band : int
        Sub-intervals per one-third-octave band of the frequency grid.
    track_points_per_band : int
        Sub-intervals per band on which K_T is computed and then interpolated.
    footing_per_octave : int
        Frequencies per octave of a building's footing problem (0.25 Hz to 332 Hz).
    footing_cells_per_wavelength : float
        Lattice cells of the footing problem per shear wavelength of the top medium.
    footing_radius_points : int
        Radius steps per shear wavelength of the footing's table of H_S.
    building_signal_per_octave : int
        Frequencies per octave of the building's transfer that filters a passage signal.
    """

    refinement: float = 1.0
    soil: Quadrature = Quadrature()
    source_lines: Quadrature = Quadrature()
    line_nodes_per_period: float = 16.0
    track: WavenumberQuadrature = WavenumberQuadrature(panel_width=0.04, tail_nodes=12)
    explicit_track: WavenumberQuadrature = WavenumberQuadrature()
    static_track: WavenumberQuadrature = WavenumberQuadrature(panel_width=0.1)
    moving_load_panels: tuple[int, ...] = (40, 80, 160, 320)
    filter_nodes: int = 48
    filter_table_nodes: int = 257
    log_filter_ratio: float = 1.01
    points_per_band: int = 16
    track_points_per_band: int = 16
    footing_per_octave: int = 8
    footing_cells_per_wavelength: float = 6.0
    footing_radius_points: int = 16
    building_signal_per_octave: int = 96

    def refined(self, factor: float) -> Numerics:
        """Every setting refined by ``factor`` (> 0): steps divided, counts multiplied."""
        factor = check_positive("refinement", factor)
        return Numerics(
            refinement=self.refinement * factor,
            soil=self.soil.refined(factor),
            source_lines=self.source_lines.refined(factor),
            line_nodes_per_period=self.line_nodes_per_period * factor,
            track=self.track.refined(factor),
            explicit_track=self.explicit_track.refined(factor),
            static_track=self.static_track.refined(factor),
            moving_load_panels=tuple(_count(p, factor) for p in self.moving_load_panels),
            filter_nodes=_count(self.filter_nodes, factor, 4),
            filter_table_nodes=_count(self.filter_table_nodes - 1, factor, 8) + 1,
            log_filter_ratio=1.0 + (self.log_filter_ratio - 1.0) / factor,
            points_per_band=_count(self.points_per_band, factor),
            track_points_per_band=_count(self.track_points_per_band, factor),
            footing_per_octave=_count(self.footing_per_octave, factor),
            footing_cells_per_wavelength=self.footing_cells_per_wavelength * factor,
            footing_radius_points=_count(self.footing_radius_points, factor),
            building_signal_per_octave=_count(self.building_signal_per_octave, factor),
        )

    @property
    def footing_frequencies(self) -> np.ndarray:
        """The frequencies of a building's footing problem, Hz: ``footing_per_octave`` per
        octave from 0.25 Hz to the second above the top band's upper edge (281.8 Hz), the
        last one the cubic interpolation there uses (at 8 per octave 332 Hz; a passage
        signal synthesises no line above that edge)."""
        per_octave = self.footing_per_octave
        last = int(np.floor(per_octave * np.log2(TOP_BAND_EDGE / 0.25))) + 2
        return 0.25 * 2.0 ** (np.arange(last + 1) / per_octave)


#: The settings at refinement 1: railvib's defaults.
NUMERICS = Numerics()


@functools.lru_cache(maxsize=32)
def numerics(refinement: float = 1.0) -> Numerics:
    """The settings at ``refinement`` (> 0; the public range [0.25, 4] is checked by the case
    layer): :data:`NUMERICS` itself at 1, else :meth:`Numerics.refined`."""
    refinement = check_positive("refinement", refinement)
    return NUMERICS if refinement == 1.0 else NUMERICS.refined(refinement)
