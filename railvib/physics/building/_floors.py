"""A floor panel's modes under a moving support: centre response, mean square, reaction force.

The panel's supports (its walls) move vertically by u_s; its deflection relative to them is a
sum of modes w = Σ_n φ_n(x, y) q_n with (viscous modal damping ζ)

    q_n = Γ_n u_s,   Γ_n(ω) = P_n ω² / (ω_n² − ω² + 2iζ ω_n ω),   P_n = L_n / m_n,

L_n = μ∫φ_n dA its participation, m_n = μ∫φ_n² dA its modal mass (μ the mass per area). Hence

- centre response (the floor's receiver):   w_c / u_s = 1 + Σ φ_n(c) Γ_n;
- spatial mean square (what radiates sound), the modes being orthogonal:
  <|w|²> / |u_s|² = 1 + 2 Re Σ <φ_n> Γ_n + Σ <φ_n²> |Γ_n|²;
- force on the supports:  F = −ω² (M + Σ_n (L_n²/m_n) ω² / (ω_n² − ω² + 2iζ ω_n ω)) u_s, M = μS
  (Σ L_n²/m_n → M over all modes: a rigid panel moves as one mass).

Mode shapes (normalised to <φ²> = 1 over the panel):

- simply supported: φ_mn = 2 sin(mπx/a) sin(nπy/b), ω_mn = π² ((m/a)² + (n/b)²) √(B/μ), exact
  (Leissa 1969, NASA SP-160, eq. 4.20);
- clamped: products of clamped–clamped beam functions X_m(x) Y_n(y) with the Rayleigh quotient
  ω² = (B/μ) ((β_m/a)⁴ + (β_n/b)⁴ + 2 J_m J_n / (a²b²)), J = a² ∫X'²/∫X² (Warburton 1954's
  method): a clamped square gives ω = 36.11/a² √(B/μ) against Leissa's 35.99 (+0.3 %);
- a measured floor: its one mode with the shape of a simply supported panel's fundamental, so
  that its centre response depends on f_1 and ζ only, and the effective mass L²/m =
  (256/π⁴) m_c of a centre-normalised modal mass m_c.

Modes with ω_n up to :data:`MODE_LIMIT` (1 kHz, beyond the top band's 282 Hz) and orders up to
:data:`MAX_ORDER` are kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...base.memo import memoize
from ._parts import Floor

__all__ = ["MODE_LIMIT", "FloorModes", "floor_modes"]

#: Highest modal frequency kept, Hz.
MODE_LIMIT = 1000.0
#: Highest mode order in each direction.
MAX_ORDER = 25
#: Roots β of cos β cosh β = 1 (clamped–clamped beam), then (2m + 1)π/2.
_CLAMPED_ROOTS = (4.730040745, 7.853204624, 10.995607838, 14.137165491, 17.278759657)


@dataclass(frozen=True, eq=False)
class FloorModes:
    """A panel's modes: angular frequencies (rad/s) and shape constants, arrays (n_modes,).

    Attributes
    ----------
    omega : ndarray
        ω_n, rad/s.
    participation : ndarray
        P_n = L_n/m_n, 1.
    centre : ndarray
        φ_n at the panel's centre, 1.
    mean, mean_square : ndarray
        <φ_n> and <φ_n²> over the panel, 1.
    effective_mass : ndarray
        L_n²/m_n, kg.
    mass : float
        The panel's mass M = μS, kg.
    damping_ratio : float
        ζ of every mode.
    """

    omega: np.ndarray
    participation: np.ndarray
    centre: np.ndarray
    mean: np.ndarray
    mean_square: np.ndarray
    effective_mass: np.ndarray
    mass: float
    damping_ratio: float

    def gains(self, omega: np.ndarray) -> np.ndarray:
        """Γ_n(ω) = P_n ω²/(ω_n² − ω² + 2iζ ω_n ω), shape (n_f, n_modes)."""
        w = np.asarray(omega, dtype=float)[:, None]
        return self.participation * w**2 / self._denominator(w)

    def _denominator(self, w: np.ndarray) -> np.ndarray:
        wn = self.omega[None, :]
        return wn**2 - w**2 + 2.0j * self.damping_ratio * wn * w

    def centre_ratio(self, omega: np.ndarray) -> np.ndarray:
        """w_c/u_s, (n_f,)."""
        return 1.0 + self.gains(omega) @ self.centre

    def mean_square_ratio(self, omega: np.ndarray) -> np.ndarray:
        """<|w|²>/|u_s|², (n_f,)."""
        gains = self.gains(omega)
        return 1.0 + 2.0 * np.real(gains @ self.mean) + (np.abs(gains) ** 2) @ self.mean_square

    def impedance(self, omega: np.ndarray) -> np.ndarray:
        """F/u_s = −ω² (M + Σ L²/m ω²/(ω_n² − ω² + 2iζω_nω)), N/m, (n_f,)."""
        w = np.asarray(omega, dtype=float)
        dynamic = (w[:, None] ** 2 / self._denominator(w[:, None])) @ self.effective_mass
        return -(w**2) * (self.mass + dynamic)


def _simply_supported(orders: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per order m: the mode's frequency factor (mπ)², its mean <X> and centre value X(½)."""
    mean = np.where(orders % 2 == 1, 2.0 * np.sqrt(2.0) / (orders * np.pi), 0.0)
    centre = np.sqrt(2.0) * np.sin(0.5 * orders * np.pi)
    return (orders * np.pi) ** 2, mean, centre


def _trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    """The trapezoidal rule over the samples y(x) (scipy.integrate.trapezoid's sum, without
    importing scipy.integrate, whose import pulls in scipy.optimize: a fifth of a fresh
    process's start)."""
    return np.sum(np.diff(x) * (y[1:] + y[:-1]) / 2.0)


def _clamped_beam(order: int, samples: int = 4001) -> tuple[float, float, float, float]:
    """β, J = ∫X'²/∫X², <X>, X(½) of the clamped–clamped beam function of ``order`` on [0, 1],
    normalised to <X²> = 1 (trapezoidal rule on ``samples`` points: 1e-7 for order ≤ 25)."""
    beta = (
        _CLAMPED_ROOTS[order - 1] if order <= len(_CLAMPED_ROOTS) else (2 * order + 1) * np.pi / 2
    )
    x = np.linspace(0.0, 1.0, samples)
    # X = cosh βx − cos βx − σ(sinh βx − sin βx), σ = (cosh β − cos β)/(sinh β − sin β);
    # cosh βx − σ sinh βx = ½(1 − σ)e^{βx} + ½(1 + σ)e^{−βx} with (1 − σ)e^β written without
    # the cancellation of 1 − σ (σ → 1 like e^{−β})
    decay = np.exp(-beta)
    sigma = (1.0 + decay**2 - 2.0 * np.cos(beta) * decay) / (
        1.0 - decay**2 - 2.0 * np.sin(beta) * decay
    )
    lead = (np.cos(beta) - np.sin(beta) - decay) / (0.5 * (1.0 - decay**2) - np.sin(beta) * decay)
    growing = 0.5 * lead * np.exp(beta * (x - 1.0))
    decaying = 0.5 * (1.0 + sigma) * np.exp(-beta * x)
    shape = growing + decaying - np.cos(beta * x) + sigma * np.sin(beta * x)
    slope = beta * (growing - decaying + np.sin(beta * x) + sigma * np.cos(beta * x))
    norm = np.sqrt(_trapezoid(shape**2, x))
    shape, slope = shape / norm, slope / norm
    return (
        beta,
        float(_trapezoid(slope**2, x)),
        float(_trapezoid(shape, x)),
        float(shape[samples // 2]),
    )


def _clamped(orders: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    values = np.array([_clamped_beam(int(m)) for m in orders])
    return values[:, 0], values[:, 1], values[:, 2], values[:, 3]


@memoize
def floor_modes(floor: Floor) -> FloorModes:
    """The modes of ``floor`` (see the module's description)."""
    mass = floor.mass_per_area * floor.area
    if floor.measured:
        mean = np.array([8.0 / np.pi**2])
        return FloorModes(
            omega=np.array([2.0 * np.pi * floor.natural_frequency]),
            participation=mean,
            centre=np.array([2.0]),
            mean=mean,
            mean_square=np.ones(1),
            effective_mass=np.array([256.0 / np.pi**4 * floor.modal_mass]),
            mass=mass,
            damping_ratio=floor.damping_ratio,
        )
    a, b = floor.span_x, floor.span_y
    scale = np.sqrt(floor.bending_stiffness / floor.mass_per_area)
    orders = np.arange(1, MAX_ORDER + 1)
    if floor.support == "simply_supported":
        factor, mean, centre = _simply_supported(orders)
        omega = scale * (factor[:, None] / a**2 + factor[None, :] / b**2)
    else:
        beta, slope, mean, centre = _clamped(orders)
        omega = scale * np.sqrt(
            (beta[:, None] / a) ** 4
            + (beta[None, :] / b) ** 4
            + 2.0 * slope[:, None] * slope[None, :] / (a * b) ** 2
        )
    mean2 = mean[:, None] * mean[None, :]
    keep = omega <= 2.0 * np.pi * MODE_LIMIT
    keep[0, 0] = True  # the fundamental always
    return FloorModes(
        omega=omega[keep],
        participation=mean2[keep],
        centre=(centre[:, None] * centre[None, :])[keep],
        mean=mean2[keep],
        mean_square=np.ones(int(keep.sum())),
        effective_mass=mass * mean2[keep] ** 2,
        mass=mass,
        damping_ratio=floor.damping_ratio,
    )
