"""The sources layer: one axle's spectra of a :class:`~railvib.engine.case.Case`, for every output.

:func:`railvib.predict` and :func:`railvib.passage_signal` need the same per-axle quantities;
they are computed here, from a resolved case (no checks: the case layer made them), on top of
the physics modules:

- the soil's point transfer functions H_S(x, y_j, f) of the excitation points
  (:func:`grid_transfer`, :func:`railvib.physics.soil.point_transfer_table`);
- the axle-pulse filter H_F (:func:`filter_function`: the track model's H_sT or the paper's
  simplified filter) and the quasi-static spectrum ``iω F_0 μ(ω) Ĥ_S(x, ω/v_T, ω)/v_T`` of one
  moving axle (:func:`quasi_static`, §3.5);
- the dynamic loads (:func:`dynamic_sources`): per irregularity type the rail-force transfer H
  (the vehicle–track transfers of :mod:`railvib.physics.interaction` times the track filters), the
  band
  amplitude s_b and the response |H H_T|² G at the receivers, with the moving-point weights
  ``G(x, f) = (dy / v_T) Σ_j h_j² |ω H_S(x, y_j, ω)|²`` (:func:`moving_point_weights`).

The expensive pieces (soil tables, track compliances, moving-load transfers) are cached in the
one cache (:mod:`railvib.base.memo`), so a case computes each of them once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.interpolation import geometric_lagrange
from ..base.numerics import NUMERICS, Numerics
from ..physics.bands import BandGrid
from ..physics.interaction import _stiffness_transfer, contact_transfers
from ..physics.passage import train_band_integrals
from ..physics.pulses import (
    ExcitationPoints,
    _filter_statistics,
    _moving_load_transfer,
    paper_filter,
    window_sum,
)
from ..physics.soil import point_transfer_table
from ..physics.support import track_support
from ..physics.track_response import (
    _support_filter,
    _track_compliance,
    _track_force_transfer,
    static_track_stiffness,
)

#: Irregularity types of the dynamic loads, in the order of :attr:`DynamicSources.amplitudes`
#: (with measured axle-box accelerations, one type ``axle_box`` instead:
#: railvib.physics.excitation).
IRREGULARITY_TYPES = ("support", "unevenness", "stiffness", "sleeper")
#: Sub-intervals per band of the grid on which K_T is computed and then interpolated (at
#: refinement 1: :data:`railvib.base.numerics.NUMERICS`).
TRACK_POINTS_PER_BAND = NUMERICS.track_points_per_band


def grid_transfer(case, x: np.ndarray | None = None) -> np.ndarray:
    """H_S(x, y_j, f) on the case's band grid, m/N, shape (n_x, n_points, n_nodes)."""
    x = case.distances if x is None else x
    return point_transfer_table(
        case.soil, x, case.grid.frequencies, case.points, case.numerics.soil
    )


def resolved_support(track, soil, support: str, numerics: Numerics = NUMERICS):
    """What the track rests on as a support object (:func:`railvib.physics.support.track_support`)
    whose soil integrals take the settings ``numerics.soil``; an explicit support as it is."""
    return track_support(
        soil,
        width=track.width,
        bending_stiffness=track.bending_stiffness,
        kind=support,
        quadrature=numerics.soil,
    )


def filter_function(case):
    """The axle-pulse filter H_F(f, scale) of the case (track model's H_sT, or the paper's)."""
    if case.pulse_filter == "paper":
        return paper_filter(case.speed)
    track, speed = case.track, case.speed
    support = resolved_support(track, case.track_soil, case.support, case.numerics)

    def computed(f: np.ndarray, scale: np.ndarray) -> np.ndarray:
        return _support_filter(track, support, f, speed, "continuous", scale)

    return computed


def filter_statistics(case, h_f, f: np.ndarray):
    """μ and σ² of the filter ``h_f`` over the case's random support on ``f``
    (:func:`railvib.physics.pulses.filter_statistics` with the case's nodes)."""
    return _filter_statistics(h_f, f, case.stiffness_scatter, case.numerics.filter_nodes)


def quasi_static(case, x: np.ndarray, f: np.ndarray, h_f=None, statistics=None):
    """One axle's quasi-static velocity spectrum V(x, f), m/s·s, with μ and σ² of H_F.

    ``iω F_0 μ(ω) Ĥ_S(x, ω/v_T, ω) / v_T`` (t = 0 when the axle is at y = 0), shape (n_x, n_f);
    returns ``(spectrum, mean, variance)``. ``statistics``, when given, is (μ, σ²) of H_F on
    ``f`` (a slow passage's spline of them); otherwise they are computed from ``h_f`` (default
    the case's filter) on ``f``.
    """
    if statistics is None:
        h_f = filter_function(case) if h_f is None else h_f
        statistics = filter_statistics(case, h_f, f)
    mean, variance = statistics
    omega = 2.0 * np.pi * f
    load = case.vehicle.axle_load
    panels = case.numerics.moving_load_panels
    spectrum = 1j * omega * load * mean * _moving_load_transfer(case.soil, x, f, case.speed, panels)
    return spectrum, mean, variance


def moving_point_weights(
    transfer: np.ndarray, points: ExcitationPoints, f: np.ndarray, speed: float
) -> np.ndarray:
    """G(x, f) = (dy/v_T) Σ_j h_j² |ω H_S(x, y_j, ω)|², (m/s/N)²·s, shape (n_x, n_f)."""
    omega = 2.0 * np.pi * f
    return (points.spacing / speed) * window_sum(transfer, points) * omega**2


@dataclass(frozen=True)
class DynamicSources:
    """One axle's dynamic loads on the band grid (§3.2–3.4), as predict integrates them.

    Attributes
    ----------
    amplitudes : ndarray
        Band amplitude s_b per irregularity type (rows in :data:`IRREGULARITY_TYPES`), m,
        shape (n_types, n_bands) (for measured axle-box accelerations one row, the load in N).
    responses : ndarray
        |H H_T|² G at the grid nodes per type and receiver, shape (n_types, n_x, n_nodes).
    loads : dict
        Dynamic axle load per type, band rms over the band, N, shape (n_bands,).
    """

    amplitudes: np.ndarray
    responses: np.ndarray
    loads: dict

    @property
    def total_load(self) -> np.ndarray:
        """Energy sum of the loads of all types, N, shape (n_bands,)."""
        return np.sqrt(sum(c**2 for c in self.loads.values()))

    def band_energy(
        self, grid: BandGrid, vehicle, speed: float, *, weights: np.ndarray | None = None
    ) -> np.ndarray:
        """The train's dynamic band energy Σ_type s_b² ∫_band response |X|² df / Δf_b,
        (m/s)²·s, shape (n_x, n_bands); with ``weights`` (n_w, n_x, n_f), a building's energy
        weights, that of the response through each, (n_w, n_x, n_bands)."""
        leading = self.responses.shape[1:-1]
        if weights is not None:
            leading = weights.shape[:1] + leading
        energy = np.zeros(leading + (grid.centres.size,))
        for amplitude, response in zip(self.amplitudes, self.responses, strict=True):
            if weights is not None:
                response = weights * response[None]
            integral = train_band_integrals(grid, response, vehicle, speed)
            energy += amplitude**2 * integral / grid.widths
        return energy


def dynamic_sources(case, transfer: np.ndarray) -> DynamicSources:
    """The dynamic loads of the case at its receivers (``transfer``: :func:`grid_transfer`)."""
    grid = case.grid
    transfers, h_t = dynamic_transfers(
        case.track,
        case.track_soil,
        case.vehicle,
        case.irregularities,
        grid,
        case.speed,
        case.support,
        case.excitation,
        case.numerics,
    )
    g = moving_point_weights(transfer, case.points, grid.frequencies, case.speed)
    amplitudes = np.array([amplitude for _, amplitude in transfers.values()], dtype=float)
    responses = np.array([np.abs(h * h_t) ** 2 * g for h, _ in transfers.values()])
    loads = {
        name: amplitude * np.sqrt(grid.band_means(np.abs(h) ** 2))
        for name, (h, amplitude) in transfers.items()
    }
    return DynamicSources(amplitudes=amplitudes, responses=responses, loads=loads)


def dynamic_transfers(
    track,
    soil,
    vehicle,
    irregularities,
    grid,
    speed,
    support,
    excitation=None,
    numerics: Numerics = NUMERICS,
):
    """Per irregularity type the transfer to the rail force H (N/m) and the band amplitude (m).

    Returns ``(transfers, h_t)``: ``transfers`` maps support, unevenness, stiffness, sleeper to
    (H at the grid nodes, s_b per band); ``h_t`` is the track's force transfer H_T to the soil.
    ``soil`` is what the track rests on (the soil, or an explicit support); ``excitation``
    (:func:`railvib.physics.excitation.resolve_excitation`) replaces the irregularity input;
    ``numerics`` the numerical settings (:mod:`railvib.base.numerics`).
    """
    f = grid.frequencies
    resting = resolved_support(track, soil, support, numerics)
    quadrature = track_quadrature(soil, numerics)
    h_v, h_v_eff = vehicle_track_transfers(vehicle, track, resting, grid, numerics, quadrature)
    h_st = _support_filter(track, resting, f, speed)
    # formula 15 perturbs a local support: on a continuous soil, its Winkler fit (see
    # railvib.stiffness_variation_filter)
    winkler = resolved_support(track, soil, "winkler", numerics)
    h_kt = _stiffness_transfer(vehicle, track, winkler, f, speed, "winkler", numerics.static_track)
    h_t = _track_force_transfer(track, resting, f)
    bands = irregularities._bands(grid.centres, speed)
    transfers = {
        "support": (h_v * h_st, bands.support),
        "unevenness": (h_v, bands.unevenness),
        "stiffness": (h_v_eff * h_kt, bands.stiffness),
        "sleeper": (h_v_eff, bands.sleeper),
    }
    if excitation is not None:  # issue 15: roughness spectrum or axle-box accelerations
        transfers = excitation.transfers(transfers, grid=grid, speed=speed, vehicle=vehicle)
    return transfers, h_t


def track_quadrature(soil, numerics: Numerics = NUMERICS):
    """The wavenumber quadrature of K_T for a track on ``soil``: ``numerics.track`` on a soil
    (its strip stiffness, or its fitted Winkler support: damped by radiation, no sharp peak in
    ξ), ``numerics.explicit_track`` on an explicit support, which may be weakly damped."""
    return numerics.track if hasattr(soil, "winkler_fit") else numerics.explicit_track


def vehicle_track_transfers(
    vehicle, track, support, grid: BandGrid, numerics: Numerics = NUMERICS, quadrature=None
):
    """H_V and H_V* (:func:`railvib.physics.interaction.contact_transfers`) on ``grid``, N/m,
    for the track on ``support`` (:func:`resolved_support`), K_T with ``quadrature`` (default
    ``numerics.track``).

    K_T(ω) is the costliest part of a cold prediction on a continuous soil; it is computed at
    the grid's nodes where the grid has at most ``numerics.track_points_per_band`` points per
    band (the default grid: 16 of 16), else there and interpolated by 6-point Lagrange
    polynomials in log f (:func:`railvib.base.interpolation.geometric_lagrange`). On a layered
    soil K_T is not smooth enough for a coarser grid: from 8 points per band its error is
    2e-4 (the contract's one-layer soil; 1e-5 from 12 points).
    """
    f = grid.frequencies
    points = numerics.track_points_per_band
    quadrature = numerics.track if quadrature is None else quadrature
    if grid.points_per_band > points:
        coarse = BandGrid(points_per_band=points, f_min=grid.f_min, f_max=grid.f_max).frequencies
        values = _track_compliance(track, support, coarse, "continuous", quadrature)
        compliance = geometric_lagrange(coarse, f, 6) @ values
    else:
        compliance = _track_compliance(track, support, f, "continuous", quadrature)
    static = static_track_stiffness(track, support, quadrature=quadrature)
    return contact_transfers(vehicle.dynamic_stiffness(f), 1.0 / compliance, static)
