"""Closed-form and independently integrated soil solutions, written apart from railvib.physics.soil.

Sources: elasticity textbooks (Boussinesq's point load; the Rayleigh equation rationalised to a
cubic in η² = (v_R/v_S)²; the static compliance of an elastic layer bonded to a rigid base,
Burmister's solution in the wavenumber domain) and plain numerical quadrature of the strip
integral of Appendix A with scipy, which shares no code with the implementation.
"""

from __future__ import annotations

import numpy as np
from scipy import integrate, special


def gamma(poisson_ratio: float) -> float:
    """(v_S/v_P)² = (1 − 2ν)/(2(1 − ν))."""
    return (1.0 - 2.0 * poisson_ratio) / (2.0 * (1.0 - poisson_ratio))


def boussinesq(r: np.ndarray, shear_modulus: complex, poisson_ratio: float) -> np.ndarray:
    """Static surface displacement per vertical point load, (1 − ν)/(2πGr), m/N."""
    return (1.0 - poisson_ratio) / (2.0 * np.pi * shear_modulus * np.asarray(r))


def rayleigh_ratio(poisson_ratio: float) -> float:
    """v_R/v_S from the cubic η⁶ − 8η⁴ + (24 − 16γ)η² − 16(1 − γ) = 0 in η² (γ = v_S²/v_P²).

    The cubic is the squared Rayleigh equation; of its roots in (0, 1) the physical one also
    satisfies the unsquared (2 − η²)² = 4 sqrt(1 − γη²) sqrt(1 − η²).
    """
    g = gamma(poisson_ratio)
    roots = np.roots([1.0, -8.0, 24.0 - 16.0 * g, -16.0 * (1.0 - g)])
    best = None
    for root in roots:
        if abs(root.imag) > 1e-12 or not 0.0 < root.real < 1.0:
            continue
        eta2 = root.real
        residual = (2.0 - eta2) ** 2 - 4.0 * np.sqrt(1.0 - g * eta2) * np.sqrt(1.0 - eta2)
        if best is None or abs(residual) < best[0]:
            best = (abs(residual), np.sqrt(eta2))
    assert best is not None and best[0] < 1e-10
    return float(best[1])


def layer_on_rigid_base(
    xi: np.ndarray, thickness: float, shear_modulus: float, poisson_ratio: float
) -> np.ndarray:
    """Static H_zz(ξ) of an elastic layer bonded to a rigid base, m³/N.

    (1 − ν)/(Gξ) · ((3 − 4ν) sinh 2a − 2a) / ((3 − 4ν) cosh 2a + 2a² + 5 − 12ν + 8ν²), a = ξh.
    Limits: (1 − ν)/(Gξ) for a → ∞ (half-space), h/M (oedometer, M = 2G(1 − ν)/(1 − 2ν)) for
    a → 0.
    """
    nu = poisson_ratio
    a = np.asarray(xi) * thickness
    numerator = (3.0 - 4.0 * nu) * np.sinh(2.0 * a) - 2.0 * a
    denominator = (3.0 - 4.0 * nu) * np.cosh(2.0 * a) + 2.0 * a**2 + 5.0 - 12.0 * nu + 8.0 * nu**2
    return (1.0 - nu) / (shear_modulus * np.asarray(xi)) * numerator / denominator


def static_strip_compliance(
    xi: float, width: float, shear_modulus: float, poisson_ratio: float
) -> float:
    """(1/π) ∫₀^∞ (1 − ν)/(G sqrt(x² + ξ²)) (sin(xb/2)/(xb/2))² dx by scipy quadrature, m²/N.

    Split at X = 40/b: on (0, X) adaptive Gauss–Kronrod; on (X, ∞), with
    sin²(ax) = (1 − cos 2ax)/2, the non-oscillating part in closed form,
    ∫_X^∞ dx/(x² sqrt(x² + ξ²)) = (sqrt(X² + ξ²)/X − 1)/ξ², and the cosine part by QAWF.
    """
    a = 0.5 * width
    head_end = 40.0 / width

    def head(x: float) -> float:
        return np.sinc(a * x / np.pi) ** 2 / np.sqrt(x * x + xi * xi)

    head_value = integrate.quad(head, 0.0, head_end, limit=500, epsabs=0.0, epsrel=1e-12)[0]
    plain = (np.sqrt(head_end**2 + xi**2) / head_end - 1.0) / xi**2

    def envelope(x: float) -> float:
        return 1.0 / (x * x * np.sqrt(x * x + xi * xi))

    oscillating = integrate.quad(envelope, head_end, np.inf, weight="cos", wvar=2.0 * a)[0]
    tail = (plain - oscillating) / (2.0 * a * a)
    return (1.0 - poisson_ratio) / (np.pi * shear_modulus) * (head_value + tail)


def strip_compliance_by_quadrature(
    compliance, xi: float, f: float, width: float, breakpoints: np.ndarray, nodes: int = 12
) -> complex:
    """(1/π) ∫₀^∞ H_zz(sqrt(x² + ξ²), f) p²(x) dx by Gauss–Legendre panels between breakpoints.

    Direct integration over x = ξ_x (no substitution, nothing subtracted): ``compliance(kappa,
    f)`` is any vectorised H_zz (m³/N), evaluated once on all nodes. Beyond the last breakpoint
    X the integrand is taken as its static tail (1 − ν)/(G* κ) · sin²(xb/2)/(xb/2)², whose
    integral (1/π) a₀ (2/b²) / (2X²) (the mean of sin² is ½) is added; its error is below
    1e-8 of the total for X ≥ 2000 rad/m.
    """
    a = 0.5 * width
    points, weights = special.roots_legendre(nodes)
    left, right = breakpoints[:-1, None], breakpoints[1:, None]
    x = (0.5 * (left + right) + 0.5 * (right - left) * points[None, :]).ravel()
    w = (0.5 * (right - left) * weights[None, :]).ravel()
    values = compliance(np.sqrt(x * x + xi * xi), f) * np.sinc(a * x / np.pi) ** 2
    end = breakpoints[-1]
    static = end * compliance(end, f)  # a₀ at the last breakpoint (H_zz → a₀/κ)
    tail = static / (width**2 * end**2)
    return (np.sum(w * values) + tail) / np.pi
