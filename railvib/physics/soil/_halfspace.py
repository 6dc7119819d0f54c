"""Closed-form vertical surface compliance of a homogeneous half-space and its Rayleigh pole.

With s = k_S², p = k_P² = γ s, ν_P = sqrt(ξ² − p), ν_S = sqrt(ξ² − s) (see :mod:`._media`):

    H_zz(ξ, ω) = s ν_P / (G* D(ξ)),   D = 4ξ²ν_Pν_S − (2ξ² − s)²        (−D: Rayleigh function)

(vertical displacement per vertical traction, both positive downwards). Static limit
(1 − ν)/(G ξ). For |s| < ξ²/4 the difference D cancels (it is O(s)); there the rationalised
form H_zz = ν_P (4ξ²ν_Pν_S + (2ξ² − s)²) / (G* Q) with
Q = 16ξ⁶(1 − γ) + 16ξ⁴s(γ − 3/2) + 8ξ²s² − s³ is used, which is exact and holds at s = 0.
Q has no zero there (Q/ξ⁶ > 1.4), and the direct form cancels at most by a factor 16 elsewhere.

High-wavenumber expansion: see :func:`._spectral.expansion_coefficients`.

The Rayleigh pole: all wavenumbers scale with the same factor 1/sqrt(1 + 2iD), so the damped
pole is ξ_R = ω / (v_R sqrt(1 + 2iD)) (Im ξ_R < 0, as outgoing waves need), with v_R of the
undamped medium; the residue is A = s ν_P / (G* D'(ξ_R)).
"""

from __future__ import annotations

import numpy as np

from ._media import Medium, vertical_wavenumber


def halfspace_compliance(xi: np.ndarray, omega: np.ndarray, medium: Medium) -> np.ndarray:
    """H_zz(ξ, ω) of the homogeneous half-space, m³/N; ξ ≥ 0, ω ≥ 0 broadcast (not both 0)."""
    xi = np.asarray(xi, dtype=float)
    s = medium.shear_wavenumber_squared(omega)
    gamma = np.asarray(medium.gamma, dtype=float)
    modulus = medium.complex_modulus
    shape = np.broadcast_shapes(xi.shape, np.shape(s), gamma.shape, np.shape(modulus))
    # (broadcast_to costs more than the arithmetic of a kernel block: only where needed)
    xi = xi if xi.shape == shape else np.broadcast_to(xi, shape)
    s = s if np.shape(s) == shape else np.broadcast_to(s, shape)
    result = np.empty(shape, dtype=complex)
    rationalised = np.abs(s) < 0.25 * xi**2
    direct = ~rationalised

    def part(value, where):  # a scalar material constant stays a scalar
        if np.ndim(value) == 0:
            return value
        return (value if np.shape(value) == shape else np.broadcast_to(value, shape))[where]

    result[rationalised] = _rationalised_form(
        xi[rationalised], s[rationalised], part(gamma, rationalised), part(modulus, rationalised)
    )
    result[direct] = _direct_form(xi[direct], s[direct], part(gamma, direct), part(modulus, direct))
    return result


def _direct_form(xi, s, gamma, modulus):
    xi2 = xi * xi
    nu_p = vertical_wavenumber(xi2, gamma * s)
    nu_s = vertical_wavenumber(xi2, s)
    denominator = 4.0 * xi2 * nu_p * nu_s - (2.0 * xi2 - s) ** 2
    return s * nu_p / (modulus * denominator)


def _rationalised_form(xi, s, gamma, modulus):
    xi2 = xi * xi
    nu_p = vertical_wavenumber(xi2, gamma * s)
    nu_s = vertical_wavenumber(xi2, s)
    conjugate = 4.0 * xi2 * nu_p * nu_s + (2.0 * xi2 - s) ** 2
    quartic = (
        16.0 * xi2**3 * (1.0 - gamma) + 16.0 * xi2**2 * s * (gamma - 1.5) + 8.0 * xi2 * s**2 - s**3
    )
    return nu_p * conjugate / (modulus * quartic)


def rayleigh_pole(
    omega: np.ndarray, medium: Medium, velocity_ratio: float
) -> tuple[np.ndarray, np.ndarray]:
    """Damped Rayleigh pole ξ_R (rad/m) and the residue A of H_zz there (m³/N·rad/m).

    ``velocity_ratio`` is v_R/v_S of the undamped medium. Near the pole
    H_zz ≈ A / (ξ − ξ_R) ≈ 2 ξ_R A / (ξ² − ξ_R²). At ω = 0 there is no pole: ξ_R = A = 0.
    """
    omega = np.asarray(omega, dtype=float)
    live = omega > 0.0
    safe = np.where(live, omega, 1.0)
    velocity = medium.shear_velocity * velocity_ratio
    pole = safe / (velocity * np.sqrt(1.0 + 2j * np.asarray(medium.damping)))
    s = medium.shear_wavenumber_squared(safe)
    gamma = np.asarray(medium.gamma, dtype=float)
    pole2 = pole * pole
    nu_p = np.sqrt(pole2 - gamma * s)
    nu_s = np.sqrt(pole2 - s)
    derivative = 8.0 * pole * (nu_p * nu_s - 2.0 * pole2 + s) + 4.0 * pole**3 * (
        nu_s / nu_p + nu_p / nu_s
    )
    residue = s * nu_p / (medium.complex_modulus * derivative)
    return np.where(live, pole, 0.0), np.where(live, residue, 0.0)
