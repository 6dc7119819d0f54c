"""Closed-form integrals of the strip-load kernel sinc²(u) = (sin u / u)² (paper A2).

For the strip compliance (1/π) ∫₀^∞ f(sqrt(ξ_x² + ξ_y²)) p²(ξ_x) dξ_x, p = sinc(ξ_x b/2), the
closed-form parts of H_zz need (u = ξ_x b/2, η = ξ_y b/2, each derived from
g(λ) = ∫₀^∞ (1 − cos λu)/u² k(u) du with g'' = ∫₀^∞ cos(λu) k(u) du, g(0) = g'(0) = 0):

- S(η)  = ∫ sinc²(u) (u² + η²)^{−1/2} du = IK₀(2η)/η − Q(2η)/(2η²),
- G₃(η) = ∫ sinc²(u) (u² + η²)^{−3/2} du = −(1/η) S'(η) = IK₀(2η)/η³ − Q(2η)/η⁴,
- G₅(η) = ∫ sinc²(u) (u² + η²)^{−5/2} du = −(1/3η) G₃'(η) = (2η²K₀(2η) + 3η IK₀(2η) − 4Q(2η))/(3η⁶),
- L₁(ζ) = ∫ sinc²(u) / (u² + ζ²) du = 2π ψ(2ζ),    ψ(w) = (w − 1 + e^{−w})/w³ (complex ζ, Re ζ ≥ 0),
- L₂(ζ) = ∫ sinc²(u) / (u² + ζ²)² du = −(2π/ζ) ψ'(2ζ),

with IK₀(x) = ∫₀^x K₀(t) dt and Q(x) = 1 − x K₁(x). Where the forms cancel (small arguments)
series are used: Q(x) = −(x²/2)(L − ½) − (x⁴/16)(L − 5/4), L = ln(x/2) + γ_E (x < 5e-3,
error < 1e-13), and the Taylor series of ψ, ψ' (|w| < 0.05, error < 1e-14).

S, G₃ and G₅ depend on η alone, not on the soil: :func:`strip_kernels` interpolates them from
one table of these formulas (their logarithms, cubic Lagrange in ln η on a step of 1/512,
η in [1e-9, 1e6]; within 3e-11 of the formulas for η ≥ 0.01, within 2e-10 below, where
the formulas' own terms cancel (G₅ most, near the switch of Q to its series at 2η = 5e-3);
tests/test_soil_strip.py),
built once per process and held in railvib's one cache; outside the table it evaluates them.
The special functions (IK₀ above all) cost about 20 times the interpolation, and a new soil's
strip tables ask for them at some 650 000 arguments.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from ._cache import cache_key, transfer_cache

_SERIES_Q = 5e-3
_SERIES_PSI = 0.05
#: The table of S, G₃, G₅ (:func:`strip_kernels`): its range of ln η and its step.
KERNEL_TABLE_RANGE = (np.log(1e-9), np.log(1e6))
KERNEL_TABLE_STEP = 1.0 / 512.0


def complex_expm1(z: np.ndarray) -> np.ndarray:
    """e^z − 1 for complex z, accurate for small |z|."""
    z = np.asarray(z, dtype=complex)
    x, y = z.real, z.imag
    real = np.expm1(x) * np.cos(y) - 2.0 * np.sin(0.5 * y) ** 2
    return real + 1j * np.exp(x) * np.sin(y)


def one_minus_xk1(x: np.ndarray) -> np.ndarray:
    """Q(x) = 1 − x K₁(x) for x > 0, without cancellation at small x."""
    x = np.asarray(x, dtype=float)
    small = x < _SERIES_Q
    safe = np.where(small, 1.0, x)
    direct = 1.0 - safe * special.k1(safe)
    tiny = np.where(small, x, 1.0)
    log_term = np.log(0.5 * tiny) + np.euler_gamma
    series = -0.5 * tiny**2 * (log_term - 0.5) - tiny**4 / 16.0 * (log_term - 1.25)
    return np.where(small, series, direct)


def _integral_k0(x: np.ndarray) -> np.ndarray:
    return special.iti0k0(x)[1]


def strip_kernels(eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(S, G₃, G₅)(η) for η > 0: interpolated from :func:`kernel_table` inside its range
    (relative error below 2e-10), evaluated (:func:`evaluate_strip_kernels`) outside it."""
    eta = np.asarray(eta, dtype=float)
    start, stop = KERNEL_TABLE_RANGE
    position = (np.log(eta) - start) * (1.0 / KERNEL_TABLE_STEP)
    table = kernel_table()
    # the stencil of 4 nodes index − 1 … index + 2 around each point
    inside = (position >= 1.0) & (position < table.shape[2] - 3)
    if not np.all(inside):
        result = np.empty((3,) + eta.shape)
        if np.any(inside):
            result[:, inside] = _interpolated(position[inside], table)
        result[:, ~inside] = evaluate_strip_kernels(eta[~inside])
        return result[0], result[1], result[2]
    result = _interpolated(position, table)
    return result[0], result[1], result[2]


def kernel_table() -> np.ndarray:
    """The cubic pieces of ln (S, G₃, G₅) in ln η, shape (3, 4, n): on [t_i, t_i + step],
    t_i = KERNEL_TABLE_RANGE[0] + i · step, the Lagrange polynomial through the nodes
    i − 1 … i + 2 is Σ_k table[:, k, i] x^k, x = (ln η − t_i)/step; from the closed forms
    (:func:`evaluate_strip_kernels`), built once and held in the one cache."""
    start, stop = KERNEL_TABLE_RANGE
    key = cache_key("strip_kernel_table", start, stop, KERNEL_TABLE_STEP)

    def compute() -> np.ndarray:
        count = int(np.ceil((stop - start) / KERNEL_TABLE_STEP)) + 1
        eta = np.exp(start + KERNEL_TABLE_STEP * np.arange(count))
        f = np.log(np.stack(evaluate_strip_kernels(eta)))
        before, here, after, next_after = (np.roll(f, 1 - k, axis=1) for k in range(4))
        return np.stack(
            (
                here,
                after - before / 3.0 - here / 2.0 - next_after / 6.0,
                0.5 * (before + after) - here,
                (next_after - before) / 6.0 + 0.5 * (here - after),
            ),
            axis=1,
        )  # the pieces next to the table's ends (wrapped by roll) are never used

    return transfer_cache.get_or_compute(key, compute, copy=False)


def _interpolated(position: np.ndarray, table: np.ndarray) -> np.ndarray:
    """exp of the cubic pieces ``table`` (3, 4, n) at the fractional node numbers ``position``
    (1 ≤ position < n − 3), shape (3, …)."""
    index = position.astype(np.intp)
    x = position - index
    result = np.empty((3,) + position.shape)
    for j, (c0, c1, c2, c3) in enumerate(table):
        value = c3.take(index)
        value *= x
        value += c2.take(index)
        value *= x
        value += c1.take(index)
        value *= x
        value += c0.take(index)
        result[j] = value
    return np.exp(result, out=result)


def evaluate_strip_kernels(eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(S, G₃, G₅)(η) for η > 0 from the closed forms, sharing the special-function values."""
    eta = np.asarray(eta, dtype=float)
    x = 2.0 * eta
    integral = _integral_k0(x)
    q = one_minus_xk1(x)
    static = integral / eta - q / (2.0 * eta**2)
    third = integral / eta**3 - q / eta**4
    fifth = (2.0 * eta**2 * special.k0(x) + 3.0 * eta * integral - 4.0 * q) / (3.0 * eta**6)
    return static, third, fifth


def strip_static_kernel(eta: np.ndarray) -> np.ndarray:
    """S(η) = ∫₀^∞ sinc²(u) / sqrt(u² + η²) du, η > 0."""
    return strip_kernels(eta)[0]


def strip_kernel_3(eta: np.ndarray) -> np.ndarray:
    """G₃(η) = ∫₀^∞ sinc²(u) (u² + η²)^{−3/2} du, η > 0."""
    return strip_kernels(eta)[1]


def strip_kernel_5(eta: np.ndarray) -> np.ndarray:
    """G₅(η) = ∫₀^∞ sinc²(u) (u² + η²)^{−5/2} du, η > 0."""
    return strip_kernels(eta)[2]


def _psi(w: np.ndarray) -> np.ndarray:
    """ψ(w) = (w − 1 + e^{−w}) / w³ for real or complex w with Re w ≥ 0, w ≠ 0."""
    w = np.asarray(w)
    expm1 = complex_expm1 if np.iscomplexobj(w) else np.expm1
    small = np.abs(w) < _SERIES_PSI
    safe = np.where(small, 1.0, w)
    result = (safe + expm1(-safe)) / safe**3
    if np.any(small):
        t = w[small]
        series = 0.5 / t - 1.0 / 6.0 + t / 24.0 - t**2 / 120.0 + t**3 / 720.0 - t**4 / 5040.0
        result[small] = series + t**5 / 40320.0
    return result


def _psi_prime(w: np.ndarray) -> np.ndarray:
    """ψ'(w) for real w > 0."""
    w = np.asarray(w, dtype=float)
    small = w < _SERIES_PSI
    safe = np.where(small, 1.0, w)
    expm1 = np.expm1(-safe)
    result = -expm1 / safe**3 - 3.0 * (safe + expm1) / safe**4
    if np.any(small):
        t = w[small]
        series = -0.5 / t**2 + 1.0 / 24.0 - t / 60.0 + t**2 / 240.0 - t**3 / 1260.0
        result[small] = series + t**4 / 8064.0
    return result


def strip_pole_kernel(zeta: np.ndarray) -> np.ndarray:
    """L₁(ζ) = ∫₀^∞ sinc²(u) / (u² + ζ²) du for real or complex ζ with Re ζ ≥ 0, ζ ≠ 0."""
    return 2.0 * np.pi * _psi(2.0 * np.asarray(zeta))


def strip_pole_kernel_2(zeta: np.ndarray) -> np.ndarray:
    """L₂(ζ) = ∫₀^∞ sinc²(u) / (u² + ζ²)² du for real ζ > 0."""
    zeta = np.asarray(zeta, dtype=float)
    return -2.0 * np.pi / zeta * _psi_prime(2.0 * zeta)
