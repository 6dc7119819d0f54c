"""Material constants of a visco-elastic medium and the wavenumbers of its P and S waves.

Time factor exp(+iωt). Hysteretic damping D enters as complex moduli G* = G (1 + 2iD) and
M* = M (1 + 2iD) (the same factor for shear and P modulus, so γ = G/M stays real). The squared
wavenumbers k² = ω²ρ/G* then have Im k² ≤ 0, and the vertical wavenumbers
ν = sqrt(ξ² − k²) are taken with Re ν ≥ 0 (waves decay with depth) and, on the cut of an
undamped medium, Im ν ≥ 0 (exp(−νz) = exp(−i|ν|z): energy travels downwards).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Medium(NamedTuple):
    """Constants of one homogeneous medium (arrays allowed, broadcast along the frequency axis).

    Fields: shear modulus G (Pa, real), γ = v_S²/v_P² (1), density ρ (kg/m³), damping D (1),
    thickness h (m; ``inf`` for the half-space).
    """

    shear_modulus: np.ndarray | float
    gamma: np.ndarray | float
    density: np.ndarray | float
    damping: np.ndarray | float
    thickness: float = np.inf

    @property
    def complex_modulus(self) -> np.ndarray:
        """G* = G (1 + 2iD), Pa."""
        return self.shear_modulus * (1.0 + 2j * np.asarray(self.damping))

    @property
    def poisson_term(self) -> np.ndarray:
        """1 − ν = 1 / (2 (1 − γ)), the factor of the static compliance (1 − ν)/(G ξ)."""
        return 0.5 / (1.0 - np.asarray(self.gamma))

    @property
    def shear_velocity(self) -> np.ndarray:
        """Undamped v_S = sqrt(G/ρ), m/s."""
        return np.sqrt(np.asarray(self.shear_modulus) / np.asarray(self.density))

    def shear_wavenumber_squared(self, omega: np.ndarray) -> np.ndarray:
        """k_S² = ω²ρ/G*, (rad/m)²; complex with Im ≤ 0 (ρ/G* divided once, not per ω)."""
        return np.asarray(omega) ** 2 * (self.density / self.complex_modulus)


def gamma_from_poisson(poisson_ratio: float) -> float:
    """γ = v_S²/v_P² = (1 − 2ν) / (2 (1 − ν))."""
    return (1.0 - 2.0 * poisson_ratio) / (2.0 * (1.0 - poisson_ratio))


def vertical_wavenumber(xi2: np.ndarray, k2: np.ndarray) -> np.ndarray:
    """ν = sqrt(ξ² − k²) with Re ν ≥ 0 and Im ν ≥ 0 where the medium is undamped.

    ``k2`` has Im ≤ 0, so Im(ξ² − k²) ≥ 0; the absolute value fixes the sign of a zero
    imaginary part, so that an undamped medium takes the outgoing branch +i|ν|.

    The principal root of a + ib (b ≥ 0) in real arithmetic: with m = |a + ib| and
    β = sqrt((m + |a|)/2), ν = β + ib/(2β) for a ≥ 0 and b/(2β) + iβ for a < 0 (no
    cancellation; within 2 ulp of ``np.sqrt``, and 2.6 times faster, the complex square root
    being the kernel's costliest operation). m is sqrt(a² + b²), or ``np.hypot`` where a² + b²
    overflows.
    """
    k2 = np.asarray(k2, dtype=complex)
    a = np.subtract(xi2, k2.real)
    b = np.abs(k2.imag)
    if b.shape != a.shape:  # (broadcast_to costs more than the arithmetic of a block)
        b = np.broadcast_to(b, a.shape)
    with np.errstate(over="ignore"):  # an overflow is found below and taken by hypot
        square = a * a + b * b
    if a.size and not np.max(square) < np.inf:  # overflow (or NaN): the careful modulus
        modulus = np.hypot(a, b)
    else:
        modulus = np.sqrt(square)
    large = np.sqrt(0.5 * (modulus + np.abs(a)))
    small = 0.5 * b / np.where(large > 0.0, large, 1.0)
    positive = a >= 0.0
    result = np.empty(a.shape, dtype=complex)
    result.real = np.where(positive, large, small)
    result.imag = np.where(positive, small, large)
    return result


def rayleigh_velocity_ratio(poisson_ratio: float) -> float:
    """v_R/v_S of an undamped half-space: the root in (0, 1) of the Rayleigh equation.

    (2 − η²)² = 4 sqrt(1 − γη²) sqrt(1 − η²), η = v_R/v_S, squared and divided by η²: the
    cubic x³ − 8x² + 8(3 − 2γ)x − 16(1 − γ) = 0 in x = η², which is −16(1 − γ) < 0 at x = 0 and
    1 at x = 1 and has one root in (0, 1) for 0 ≤ ν < 0.5 (its others, real for small ν, lie
    above 1: for ν = 0 the roots are 3 − √5, 2 and 3 + √5). The root from numpy's companion
    matrix is polished by Newton steps on the cubic to round-off (numpy only: no root finder
    to import at the start of a process).
    """
    gamma = gamma_from_poisson(poisson_ratio)
    coefficients = np.array([1.0, -8.0, 8.0 * (3.0 - 2.0 * gamma), -16.0 * (1.0 - gamma)])
    roots = np.roots(coefficients)
    real = roots.real[(np.abs(roots.imag) < 1e-9) & (roots.real > 0.0) & (roots.real < 1.0)]
    x = float(real[0])
    derivative = np.polyder(coefficients)
    for _ in range(3):
        x -= float(np.polyval(coefficients, x) / np.polyval(derivative, x))
    return math.sqrt(x)
