"""Vehicle–track interaction: dynamic axle loads per irregularity (paper §3.2, formulas 6–8, 15).

A rigid wheelset (K_V = −m_W ω²) rolls over an irregularity s at the wheel–rail contact; the
contact force follows from the two dynamic stiffnesses in series (formula 6),
``F_T = K_V K_T / (K_V + K_T) · s = H_V s``; for an effective irregularity s* from a stiffness
variation the static track stiffness K_T0 replaces K_T in the numerator (formula 7, H_V*). The
force on the soil is ``F_S = H_T F_T`` (formula 8).
"""

from __future__ import annotations

import numpy as np

from ..base.numerics import WavenumberQuadrature
from ..base.validate import as_frequencies, check_positive
from .support import SupportKind
from .track import Track
from .track_response import (
    DEFAULT_QUADRATURE,
    STATIC_QUADRATURE,
    _stiffness_variation_filter,
    static_track_stiffness,
    track_force_transfer,
    track_stiffness,
)
from .vehicle import Vehicle


def _check_vehicle(vehicle: object) -> Vehicle:
    if not isinstance(vehicle, Vehicle):
        raise ValueError(f"vehicle must be a railvib Vehicle, got {type(vehicle).__name__}")
    return vehicle


def vehicle_track_transfer(
    vehicle: Vehicle,
    track: Track,
    soil: object,
    f: object,
    *,
    effective: bool = False,
    support: SupportKind = "continuous",
    quadrature: WavenumberQuadrature = DEFAULT_QUADRATURE,
) -> np.ndarray:
    """Vehicle–track transfer H_V = F_T / s (formula 6) or H_V* = F_T / s* (formula 7), N/m.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (its wheelset mass m_W, kg).
    track : Track
        The track.
    soil : soil, support or callable
        What the track rests on (see :mod:`railvib.physics.track_response`).
    f : array_like
        Frequencies, Hz, >= 0.
    effective : bool
        False: H_V for geometric irregularities; True: H_V* (static K_T0 in the numerator) for
        effective irregularities from stiffness variations.
    support : {"continuous", "winkler"}
        How a soil object supports the track.
    quadrature : WavenumberQuadrature
        Wavenumber quadrature of K_T.
    """
    vehicle = _check_vehicle(vehicle)
    f = as_frequencies(f)
    k_vehicle = vehicle.dynamic_stiffness(f)
    k_track = track_stiffness(track, soil, f, support=support, quadrature=quadrature)
    if not effective:
        return contact_transfers(k_vehicle, k_track)[0]
    static = static_track_stiffness(track, soil, support=support, quadrature=quadrature)
    return contact_transfers(k_vehicle, k_track, static)[1]


def contact_transfers(
    k_vehicle: np.ndarray, k_track: np.ndarray, k_static: complex | None = None
) -> tuple[np.ndarray, np.ndarray | None]:
    """H_V and H_V* (formulas 6, 7), N/m, from the dynamic stiffnesses of vehicle and track.

    ``H_V = K_V K_T / (K_V + K_T)`` and ``H_V* = K_V K_T0 / (K_V + K_T)``; H_V* is None when
    the static track stiffness ``k_static`` (K_T0, N/m) is not given. The stiffnesses (N/m)
    broadcast against each other.
    """
    denominator = k_vehicle + k_track
    effective = None if k_static is None else k_vehicle * k_static / denominator
    return k_vehicle * k_track / denominator, effective


def force_transfer(
    vehicle: Vehicle,
    track: Track,
    soil: object,
    f: object,
    *,
    effective: bool = False,
    support: SupportKind = "continuous",
    quadrature: WavenumberQuadrature = DEFAULT_QUADRATURE,
) -> np.ndarray:
    """Force on the soil per irregularity F_S / s = H_T H_V (formula 8), N/m.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    track : Track
        The track.
    soil : soil, support or callable
        What the track rests on.
    f : array_like
        Frequencies, Hz, >= 0.
    effective : bool
        Use H_V* (formula 7) for effective irregularities s* instead of H_V.
    support : {"continuous", "winkler"}
        How a soil object supports the track.
    quadrature : WavenumberQuadrature
        Wavenumber quadrature of K_T.

    Returns
    -------
    ndarray of complex
        F_S / s, N/m, shape of ``f``.
    """
    transfer = vehicle_track_transfer(
        vehicle, track, soil, f, effective=effective, support=support, quadrature=quadrature
    )
    return track_force_transfer(track, soil, f, support=support) * transfer


def stiffness_transfer(
    vehicle: Vehicle,
    track: Track,
    soil: object,
    f: object,
    speed: float,
    *,
    support: SupportKind = "winkler",
    quadrature: WavenumberQuadrature = STATIC_QUADRATURE,
) -> np.ndarray:
    """Effective rail irregularity per relative support-stiffness variation H_kT (formula 15), m.

    ``s* / (k_1/k_0) = F_0 (k_0 / 2π) ∫ e₁ᵀ (EI ξ⁴ + K_0)⁻¹ e_n e_nᵀ (EI (ξ−ξ_V)⁴ + K_0)⁻¹ e₁ dξ``
    at ξ_V = ω / v_T, with the static axle load F_0 of ``vehicle`` and k_0 the support's static
    (Winkler) stiffness. Real and positive (returned as complex for uniformity).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (its static axle load F_0, N).
    track : Track
        The track.
    soil : soil, support or callable
        What the track rests on.
    f : array_like
        Frequencies, Hz, >= 0.
    speed : float
        Train speed v_T, m/s, > 0.
    support : {"winkler", "continuous"}
        How a soil object supports the track; the Winkler fit by default, because formula 15
        perturbs a local support stiffness (see :func:`railvib.stiffness_variation_filter`).
    quadrature : WavenumberQuadrature
        Wavenumber quadrature.
    """
    vehicle = _check_vehicle(vehicle)
    f = as_frequencies(f)
    speed = check_positive("speed", speed, unit="m/s")
    return _stiffness_transfer(vehicle, track, soil, f, speed, support, quadrature)


def _stiffness_transfer(
    vehicle: Vehicle,
    track: Track,
    soil: object,
    f: np.ndarray,
    speed: float,
    support: SupportKind = "winkler",
    quadrature: WavenumberQuadrature = STATIC_QUADRATURE,
) -> np.ndarray:
    """:func:`stiffness_transfer` of checked arguments (the engine's kernel)."""
    per_load = _stiffness_variation_filter(track, soil, f, speed, support, quadrature)
    return vehicle.axle_load * per_load
