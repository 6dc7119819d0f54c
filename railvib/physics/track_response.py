"""Track quantities from the multi-beam-on-soil model (paper formulas 4, 5, 12, 15–18).

All functions take frequencies in Hz, return complex numpy arrays of the same shape (time factor
exp(+iωt)) and accept as ``soil`` anything :func:`railvib.physics.support.track_support`
understands: a half-space or layered soil (continuous strip stiffness by default,
``support="winkler"`` for its fitted Winkler approximation), a
:class:`~railvib.physics.support.WinklerSupport`, or a function k_S(ω, ξ) in N/m².
"""

from __future__ import annotations

import numpy as np

from ..base.memo import memoize
from ..base.numerics import NUMERICS, WavenumberQuadrature
from ..base.validate import as_frequencies, as_real_array, check_positive
from .support import Support, SupportKind, track_support
from .track import ReducedTrack, Track, chain_response

#: Frequencies evaluated together, to bound the memory of the (frequency × node) arrays.
FREQUENCY_CHUNK = 32
#: The default quadratures of the functions below (:data:`railvib.base.numerics.NUMERICS`):
#: K_T's that resolves a weakly damped support too (``explicit_track``; the engine takes the
#: coarser ``track`` for a track on a soil, damped by radiation), and the static H_kT's.
DEFAULT_QUADRATURE = NUMERICS.explicit_track
STATIC_QUADRATURE = NUMERICS.static_track


def resolve_support(track: Track, soil: object, support: SupportKind) -> Support:
    """The support of ``track`` on ``soil`` (see :func:`railvib.physics.support.track_support`)."""
    if not isinstance(track, Track):
        raise ValueError(f"track must be a railvib Track, got {type(track).__name__}")
    return track_support(
        soil, width=track.width, bending_stiffness=track.bending_stiffness, kind=support
    )


def _series(*stiffnesses: float) -> float:
    return 1.0 / sum(1.0 / k for k in stiffnesses)


def _characteristic_wavenumbers(
    reduced: ReducedTrack, support: Support, omega: np.ndarray, static_coupling: float
) -> np.ndarray:
    """ξ_c(ω), rad/m: the larger of the static decay wavenumber and the free bending wavenumber."""
    top_bending = reduced.bending_stiffness[0]
    static = (_series(static_coupling, support.reference_stiffness) / top_bending) ** 0.25
    free = (reduced.mass.sum() * omega**2 / top_bending) ** 0.25
    return np.maximum(static, free)


def _compliance_at_contact(
    track: Track,
    support: Support,
    omega: np.ndarray,
    quadrature: WavenumberQuadrature,
    *,
    static: bool = False,
) -> np.ndarray:
    """u_R / F_T = (1/π) ∫_0^∞ e₁ᵀ A⁻¹(ω, ξ) e₁ dξ (formula 4), m/N, for a 1-D ``omega``."""
    reduced = track.reduced()
    s, w = quadrature.rule
    scale = _characteristic_wavenumbers(reduced, support, omega, track.static_coupling_stiffness)
    result = np.empty(omega.shape, dtype=complex)
    for start in range(0, omega.size, FREQUENCY_CHUNK):
        part = slice(start, start + FREQUENCY_CHUNK)
        om = omega[part, None]
        xi = scale[part, None] * s[None, :]
        soil = support.static(xi) if static else support(om, xi)
        receptance, _ = chain_response(reduced, om, xi, soil, static=static)
        result[part] = scale[part] * (receptance @ w) / np.pi
    return result


def track_compliance(
    track: Track,
    soil: object,
    f: object,
    *,
    support: SupportKind = "continuous",
    quadrature: WavenumberQuadrature = DEFAULT_QUADRATURE,
) -> np.ndarray:
    """Dynamic compliance of the track at the wheel–rail contact 1/K_T(ω) (formula 4), m/N.

    Parameters
    ----------
    track : Track
        The track (whole track: the load is the axle load).
    soil : soil, support or callable
        What the track rests on (see module docstring).
    f : array_like
        Frequencies, Hz, >= 0 (0 gives the static compliance).
    support : {"continuous", "winkler"}
        How a soil object supports the track.
    quadrature : WavenumberQuadrature
        Wavenumber quadrature (defaults reach a relative accuracy of about 1e-5).

    Returns
    -------
    ndarray of complex
        u_R / F_T, m/N, shape of ``f``.
    """
    return _track_compliance(track, soil, as_frequencies(f), support, quadrature)


@memoize(kind="track_compliance")  # a string key: the scenario tables hold it
def _track_compliance(
    track: Track,
    soil: object,
    f: np.ndarray,
    support: SupportKind = "continuous",
    quadrature: WavenumberQuadrature = DEFAULT_QUADRATURE,
) -> np.ndarray:
    """:func:`track_compliance` of checked frequencies (a float array, Hz, >= 0): the engine's
    kernel (:mod:`railvib.engine.sources`), no argument checks."""
    support_ = resolve_support(track, soil, support)
    omega = 2.0 * np.pi * f.ravel()
    compliance = np.empty(omega.shape, dtype=complex)
    dynamic = omega > 0.0
    compliance[dynamic] = _compliance_at_contact(track, support_, omega[dynamic], quadrature)
    if not np.all(dynamic):
        compliance[~dynamic] = _static_compliance(track, support_, quadrature)
    return compliance.reshape(f.shape)


def _static_compliance(track: Track, support: Support, quadrature: WavenumberQuadrature) -> complex:
    return complex(_compliance_at_contact(track, support, np.zeros(1), quadrature, static=True)[0])


def track_stiffness(
    track: Track,
    soil: object,
    f: object,
    *,
    support: SupportKind = "continuous",
    quadrature: WavenumberQuadrature = DEFAULT_QUADRATURE,
) -> np.ndarray:
    """Dynamic stiffness of the track at the wheel–rail contact K_T(ω) (formula 4), N/m.

    Parameters and accuracy as :func:`track_compliance`, of which this is the inverse.
    """
    return 1.0 / track_compliance(track, soil, f, support=support, quadrature=quadrature)


def static_track_stiffness(
    track: Track,
    soil: object,
    *,
    support: SupportKind = "continuous",
    quadrature: WavenumberQuadrature = DEFAULT_QUADRATURE,
) -> float:
    """Static track stiffness K_T0 at the contact (formula 4 with static stiffnesses), N/m."""
    support_ = resolve_support(track, soil, support)
    return float(1.0 / _static_compliance(track, support_, quadrature).real)


def track_force_transfer(
    track: Track, soil: object, f: object, *, support: SupportKind = "continuous"
) -> np.ndarray:
    """Force transfer of the track H_T = F_S / F_T (formula 5), 1.

    The resultant force on the soil per force on the rail: the ξ = 0 component of the response,
    H_T(ω) = k_S(ω, 0) e_nᵀ K_TS(ω, 0)⁻¹ e₁.

    Parameters
    ----------
    track : Track
        The track.
    soil : soil, support or callable
        What the track rests on.
    f : array_like
        Frequencies, Hz, >= 0 (H_T(0) = 1).
    support : {"continuous", "winkler"}
        How a soil object supports the track.
    """
    return _track_force_transfer(track, soil, as_frequencies(f), support)


def _track_force_transfer(
    track: Track, soil: object, f: np.ndarray, support: SupportKind = "continuous"
) -> np.ndarray:
    """:func:`track_force_transfer` of checked frequencies (the engine's kernel)."""
    support_ = resolve_support(track, soil, support)
    omega = 2.0 * np.pi * f
    xi = np.zeros_like(omega)
    result = np.ones(f.shape, dtype=complex)
    dynamic = omega > 0.0
    if np.any(dynamic):
        om, zero = omega[dynamic], xi[dynamic]
        soil_stiffness = support_(om, zero)
        _, transmission = chain_response(track.reduced(), om, zero, soil_stiffness)
        result[dynamic] = soil_stiffness * transmission
    return result


def support_filter(
    track: Track,
    soil: object,
    f: object,
    speed: float,
    *,
    support: SupportKind = "continuous",
    support_scale: object = 1.0,
) -> np.ndarray:
    """Track filter H_sT = H_F (formulas 12, 16): rail irregularity per support irregularity, 1.

    H_sT(ω = ξ v_T) = e₁ᵀ (EI ξ⁴ + K_TS0(ξ))⁻¹ e_n k_S0(ξ) with static stiffnesses: the moving
    train sees a support error of wavelength λ = v_T / f. By reciprocity the same function
    filters the sharp axle pulse on the rail into the smoother pulse on the soil (formula 16).
    For one beam on a Winkler support it is 1 / (1 + (ω/ω_0)⁴), ω_0 = v_T (k_S / EI)^¼.

    Parameters
    ----------
    track : Track
        The track.
    soil : soil, support or callable
        What the track rests on.
    f : array_like
        Frequencies, Hz, >= 0 (for a continuous soil > 0: its static strip stiffness vanishes
        at ξ = 0, where H_sT = 1 is the limit).
    speed : float
        Train speed v_T, m/s, > 0.
    support : {"continuous", "winkler"}
        How a soil object supports the track.
    support_scale : float or array_like
        Factor on the static support stiffness, 1, > 0 (the randomly varying support of
        formula 24 is ``1 + q·rand``); broadcast against ``f``.

    Returns
    -------
    ndarray of complex
        H_sT, shape of ``np.broadcast(support_scale, f)``.
    """
    f = as_frequencies(f)
    speed = check_positive("speed", speed, unit="m/s")
    scale = as_real_array("support_scale", support_scale, low=0.0, low_open=True)
    return _support_filter(track, soil, f, speed, support, scale)


def _support_filter(
    track: Track,
    soil: object,
    f: np.ndarray,
    speed: float,
    support: SupportKind = "continuous",
    support_scale: object = 1.0,
) -> np.ndarray:
    """:func:`support_filter` of checked arguments (f a float array, speed > 0, scale > 0):
    the engine's kernel, no argument checks."""
    scale = np.asarray(support_scale, dtype=float)
    support_ = resolve_support(track, soil, support)
    xi = 2.0 * np.pi * f / speed
    moving = xi > 0.0
    soil_static = np.zeros(f.shape, dtype=complex)
    soil_static[moving] = support_.static(xi[moving])
    shape = np.broadcast_shapes(scale.shape, f.shape)
    mask = np.broadcast_to(moving, shape)
    soil_b = (soil_static * scale)[mask]
    xi_b = np.broadcast_to(xi, shape)[mask]
    _, transmission = chain_response(track.reduced(), np.zeros(1), xi_b, soil_b, static=True)
    result = np.ones(shape, dtype=complex)
    result[mask] = transmission * soil_b
    return result


def stiffness_variation_filter(
    track: Track,
    soil: object,
    f: object,
    speed: float,
    *,
    support: SupportKind = "winkler",
    quadrature: WavenumberQuadrature = STATIC_QUADRATURE,
) -> np.ndarray:
    """Effective rail irregularity per relative support variation and per axle load, m/N.

    The integral of formula 15 without the factor F_0:
    (k_0 / 2π) ∫ e₁ᵀ (EI ξ⁴ + K_0)⁻¹ e_n e_nᵀ (EI (ξ − ξ_V)⁴ + K_0)⁻¹ e₁ dξ at ξ_V = ω / v_T,
    with static stiffnesses and k_0 the support's reference (Winkler) stiffness. The integrand
    is even in t = ξ − ξ_V/2 and is integrated on t in (0, ∞) with the track quadrature. For
    ξ_V → 0 it is −k_0 ∂u_R/∂k_0, the change of the static rail deflection when the whole support
    gets stiffer (3/4 of the static deflection for one beam on a Winkler support).

    The perturbation k_S = k_0 + k_1 e^{iξ_V y} of formulas 13–15 varies a local support
    stiffness, so a soil object supports the track here by its fitted Winkler approximation by
    default. With ``support="continuous"`` the variation is added to the continuous strip
    stiffness instead; its static value vanishes like 1/ln(1/ξ) at long wavelengths (the
    half-space's static line-load deflection diverges), which makes H_kT(0) about 8 times larger
    and moves its cut-off below that of H_sT, against the paper's Fig. 5b
    (tests/test_track_paper.py).

    Parameters
    ----------
    track, soil, f, speed
        As :func:`support_filter`.
    support : {"winkler", "continuous"}
        How a soil object supports the track (default: the Winkler fit, see above).
    quadrature : WavenumberQuadrature
        Wavenumber quadrature (the integrand is static and smooth: the default panels of 0.05
        ξ_c give a relative error below 1e-7 of the peak value, tests/test_track.py).
    """
    f = as_frequencies(f)
    speed = check_positive("speed", speed, unit="m/s")
    return _stiffness_variation_filter(track, soil, f, speed, support, quadrature)


@memoize()
def _stiffness_variation_filter(
    track: Track,
    soil: object,
    f: np.ndarray,
    speed: float,
    support: SupportKind = "winkler",
    quadrature: WavenumberQuadrature = STATIC_QUADRATURE,
) -> np.ndarray:
    """:func:`stiffness_variation_filter` of checked arguments (the engine's kernel)."""
    support_ = resolve_support(track, soil, support)
    reduced = track.reduced()
    half_shift = (np.pi * f / speed).ravel()
    s, w = quadrature.rule
    decay = _characteristic_wavenumbers(
        reduced, support_, np.zeros(1), track.static_coupling_stiffness
    )[0]
    scale = np.maximum(decay, half_shift)
    result = np.empty(half_shift.shape, dtype=complex)
    for start in range(0, half_shift.size, FREQUENCY_CHUNK):
        part = slice(start, start + FREQUENCY_CHUNK)
        t = scale[part, None] * s[None, :]
        plus = t + half_shift[part, None]
        minus = np.abs(t - half_shift[part, None])
        product = _static_transmission(reduced, support_, plus) * _static_transmission(
            reduced, support_, minus
        )
        result[part] = scale[part] * (product @ w) / np.pi
    return (support_.reference_stiffness * result).reshape(f.shape)


def _static_transmission(reduced: ReducedTrack, support: Support, xi: np.ndarray) -> np.ndarray:
    """e₁ᵀ (EI ξ⁴ + K_TS0(ξ))⁻¹ e_n, m/N per (N/m) line load, for |ξ| > 0."""
    _, transmission = chain_response(reduced, np.zeros(1), xi, support.static(xi), static=True)
    return transmission
