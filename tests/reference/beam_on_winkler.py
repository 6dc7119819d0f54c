"""Closed-form solutions for one Euler–Bernoulli beam on a Winkler foundation.

Written from the textbook theory (Hetényi; residue calculus), independently of railvib:
used as references for the track model's wavenumber integrals.
"""

from __future__ import annotations

import numpy as np
from scipy import integrate


def decay_wavenumber(stiffness: float, bending_stiffness: float) -> float:
    """β = (k / 4EI)^¼, rad/m."""
    return (stiffness / (4.0 * bending_stiffness)) ** 0.25


def static_deflection(force: float, stiffness: float, bending_stiffness: float) -> float:
    """Deflection under a point load on an infinite beam on Winkler soil, F β / (2k), m."""
    return force * decay_wavenumber(stiffness, bending_stiffness) / (2.0 * stiffness)


def deflection_line(y: np.ndarray, stiffness: float, bending_stiffness: float) -> np.ndarray:
    """Static deflection per unit load, (β/2k) e^{−β|y|} (cos β|y| + sin β|y|), m/N."""
    beta = decay_wavenumber(stiffness, bending_stiffness)
    a = beta * np.abs(y)
    return beta / (2.0 * stiffness) * np.exp(-a) * (np.cos(a) + np.sin(a))


def receptance(
    omega: np.ndarray, *, bending_stiffness: float, mass: float, stiffness: float, damping: float
) -> np.ndarray:
    """Point receptance u/F of a beam on a Kelvin foundation by residues, m/N.

    u/F = (1/2π) ∫ dξ / (EI (ξ⁴ − λ⁴)), λ⁴ = (m ω² − k − iωc)/EI. With
    1/(ξ⁴ − λ⁴) = (1/2λ²)(1/(ξ² − λ²) − 1/(ξ² + λ²)) and ∫ dξ/(ξ² + a²) = π/a (Re a > 0):
    u/F = (1/(4 EI λ²)) (1/sqrt(−λ²) − 1/sqrt(λ²)) with principal square roots.
    """
    lam4 = (mass * omega**2 - stiffness - 1j * omega * damping) / bending_stiffness
    lam2 = np.sqrt(lam4 + 0j)
    return (1.0 / np.sqrt(-lam2) - 1.0 / np.sqrt(lam2)) / (4.0 * bending_stiffness * lam2)


def filter_function(omega: np.ndarray, speed: float, stiffness: float, bending_stiffness: float):
    """H_F = 1 / (1 + (ω/ω_0)⁴), ω_0 = v (k/EI)^¼ (paper formulas 17, 18)."""
    omega0 = speed * (stiffness / bending_stiffness) ** 0.25
    return 1.0 / (1.0 + (omega / omega0) ** 4)


def stiffness_variation_response(
    wavenumber: float, stiffness: float, bending_stiffness: float
) -> float:
    """Rail deflection change per relative support variation and unit load, m/N.

    A support k(1 + ε cos(ξ_V y)) changes the deflection under the load by
    −ε k ∫ G(y)² cos(ξ_V y) dy to first order (G: the deflection line per unit load), so the
    magnitude per ε is k ∫ G² cos(ξ_V y) dy, computed here by adaptive quadrature in space.
    """
    beta = decay_wavenumber(stiffness, bending_stiffness)

    def integrand(y: float) -> float:
        return deflection_line(y, stiffness, bending_stiffness) ** 2 * np.cos(wavenumber * y)

    value, _ = integrate.quad(integrand, 0.0, 40.0 / beta, limit=400, epsabs=0, epsrel=1e-11)
    return 2.0 * stiffness * value


def dense_chain_receptance(
    bending: np.ndarray,
    mass: np.ndarray,
    couplings: np.ndarray,
    soil: complex,
    omega: float,
    xi: float,
) -> tuple[complex, complex]:
    """e₁ᵀA⁻¹e₁ and e_nᵀA⁻¹e₁ of a chain of beams by a dense linear solve."""
    n = len(bending)
    matrix = np.diag(bending * xi**4 - mass * omega**2).astype(complex)
    for j, k in enumerate(couplings):
        matrix[j, j] += k
        matrix[j + 1, j + 1] += k
        matrix[j, j + 1] -= k
        matrix[j + 1, j] -= k
    matrix[n - 1, n - 1] += soil
    load = np.zeros(n, dtype=complex)
    load[0] = 1.0
    u = np.linalg.solve(matrix, load)
    return u[0], u[-1]
