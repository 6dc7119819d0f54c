"""Stiffness matrices of layers over a half-space (P–SV waves), stable for any thickness.

The P–SV problem of a surface load with radial wavenumber ξ is the plane-strain problem with
wavenumber ξ along x (the Hankel transforms of u_r and u_z obey the same ODE in depth z), so
the plane-strain stiffness matrices of Kausel & Roësset apply. Variables are the scaled
displacements (ū, w) = (i u_x, u_z) and tractions (τ̄, σ) = (i τ_xz, σ_zz), z downwards; in
them the matrices are symmetric, and the zz entry of their inverse is H_zz.

Partial waves (per unit potential, ``d`` the distance from the reference interface):

    P down:  (ξ, −ν_P, −2Gξν_P, G(2ξ² − s)) e^{−ν_P d}
    S down:  (−ν_S, ξ, G(2ξ² − s), −2Gξν_S) e^{−ν_S d}

Upgoing waves are the mirror images (ū, w, τ̄, σ) → (ū, −w, −τ̄, σ) referred to the bottom
interface. Only decaying exponentials appear (|e^{−νd}| ≤ 1): no overflow for thick layers or
large ξ. At low frequency the P and S columns coincide (ν_P → ν_S → ξ); the second column is
therefore replaced by the divided difference (P + S)/(ν_P − ν_S), whose entries are written
without cancellation (they stay finite at ω = 0, where they give the static z e^{−ξz} solution).
With it the same formulas give the static stiffness exactly.

The mirror symmetry splits a layer's 4×4 stiffness into two 2×2 blocks K± for the symmetric and
antisymmetric motions; the stack is condensed from the half-space upwards with 2×2 algebra:
K_top = K_s − K_a (K_s + M K_below M)⁻¹ K_a, K_s = (K₊ + K₋)/2, K_a = (K₊ − K₋)/2,
M = diag(1, −1).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ._halfspace import halfspace_compliance
from ._media import Medium, vertical_wavenumber
from ._spectral import in_kernel_blocks

_DECOUPLED = 18.0


class Mat2(NamedTuple):
    """A field of 2×2 matrices [[a, b], [c, d]] stored entry by entry."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray

    def __add__(self, other: Mat2) -> Mat2:  # type: ignore[override]
        return Mat2(self.a + other.a, self.b + other.b, self.c + other.c, self.d + other.d)

    def __sub__(self, other: Mat2) -> Mat2:
        return Mat2(self.a - other.a, self.b - other.b, self.c - other.c, self.d - other.d)

    def scale(self, factor: float) -> Mat2:
        return Mat2(factor * self.a, factor * self.b, factor * self.c, factor * self.d)

    def matmul(self, other: Mat2) -> Mat2:
        return Mat2(
            self.a * other.a + self.b * other.c,
            self.a * other.b + self.b * other.d,
            self.c * other.a + self.d * other.c,
            self.c * other.b + self.d * other.d,
        )

    def inverse(self) -> Mat2:
        scale = 1.0 / (self.a * self.d - self.b * self.c)
        return Mat2(self.d * scale, -self.b * scale, -self.c * scale, self.a * scale)

    def mirrored(self) -> Mat2:
        """M X M with M = diag(1, −1)."""
        return Mat2(self.a, -self.b, -self.c, self.d)

    def zz_of_inverse(self) -> np.ndarray:
        """Entry (2, 2) of the inverse, a / det."""
        return self.a / (self.a * self.d - self.b * self.c)


class _Waves(NamedTuple):
    """Wavenumbers and the regular column vectors of one medium at (ξ, ω)."""

    xi: np.ndarray
    nu_p: np.ndarray
    nu_s: np.ndarray
    delta: np.ndarray | None  # a layer's only
    modulus: np.ndarray
    shear_term: np.ndarray  # G* (2ξ² − s)
    p_column: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    s_column: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None  # a layer's only
    regular_column: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _waves(
    xi: np.ndarray,
    omega: np.ndarray,
    medium: Medium,
    nu_s: np.ndarray | None = None,
    layer: bool = True,
) -> _Waves:
    """The waves of ``medium`` at the pairs (ξ, ω); ``nu_s`` its ν_S there if known already;
    without ``layer`` (a half-space) the S column and δ, which only a layer needs, are None."""
    s = medium.shear_wavenumber_squared(omega)
    gamma = np.asarray(medium.gamma, dtype=float)
    modulus = medium.complex_modulus
    xi2 = xi * xi
    nu_p = vertical_wavenumber(xi2, gamma * s)
    nu_s = vertical_wavenumber(xi2, s) if nu_s is None else nu_s
    nu_sum = nu_p + nu_s
    delta = s * (1.0 - gamma) / nu_sum if layer else None
    ratio = nu_sum * (1.0 / (1.0 - gamma))
    shear_term = modulus * (2.0 * xi2 - s)
    bending = (-2.0 * modulus) * xi  # −2G*ξ
    # the two reciprocals 1/(ξ + ν) serve all four entries (divisions are the costly part)
    p_inverse, s_inverse = 1.0 / (xi + nu_p), 1.0 / (xi + nu_s)
    ratio_g = modulus * ratio
    p_column = (xi, -nu_p, bending * nu_p, shear_term)
    s_column = (-nu_s, xi, shear_term, bending * nu_s) if layer else None
    regular_column = (
        ratio * s_inverse,
        (gamma * ratio) * p_inverse,
        ratio_g * ((2.0 * gamma) * xi * p_inverse - 1.0),
        ratio_g * (2.0 * xi * s_inverse - 1.0),
    )
    return _Waves(xi, nu_p, nu_s, delta, modulus, shear_term, p_column, s_column, regular_column)


def _phi1(z: np.ndarray) -> np.ndarray:
    """(e^z − 1)/z for complex z with Re z ≤ 0, accurate near 0 (1 at z = 0)."""
    z = np.asarray(z, dtype=complex)
    x, y = z.real, z.imag
    expm1 = np.expm1(x) * np.cos(y) - 2.0 * np.sin(0.5 * y) ** 2 + 1j * np.exp(x) * np.sin(y)
    small = np.abs(z) < 1e-8
    safe = np.where(small, 1.0, z)
    return np.where(small, 1.0 + 0.5 * z, expm1 / safe)


_DIRECT_DIFFERENCE = 0.25


def _exp_difference(waves: _Waves, distance: float, decay: np.ndarray) -> np.ndarray:
    """(e^{−ν_S d} − e^{−ν_P d}) / (ν_P − ν_S), bounded and exact at ν_P = ν_S (d e^{−ξd}).

    ``decay`` is e^{−ν_P d}. Where |(ν_P − ν_S) d| ≥ 1/4 the quotient is taken directly (the
    difference cancels by at most a factor 5, |e^{−ν d}| ≤ 1); elsewhere through
    φ₁(z) = (e^z − 1)/z, which has no cancellation.
    """
    delta = waves.delta
    small = np.abs(delta) * distance < _DIRECT_DIFFERENCE
    result = (np.exp(-waves.nu_s * distance) - decay) / np.where(small, 1.0, delta)
    if np.any(small):
        parts = (delta, waves.nu_s, waves.nu_p)
        delta, nu_s, nu_p = (np.broadcast_to(v, small.shape)[small] for v in parts)
        forward = delta.real >= 0.0
        base = np.where(forward, nu_s, nu_p)
        exponent = np.where(forward, -delta, delta) * distance
        result[small] = distance * np.exp(-base * distance) * _phi1(exponent)
    return result


def _negative_product_with_inverse(t: tuple, u: tuple, factor: float = 1.0) -> Mat2:
    """−``factor`` T U⁻¹ for 2×2 fields given as entry tuples (a, b, c, d), one reciprocal of
    det U."""
    ua, ub, uc, ud = u
    ta, tb, tc, td = t
    scale = -factor / (ua * ud - ub * uc)
    return Mat2(
        (ta * ud - tb * uc) * scale,
        (tb * ua - ta * ub) * scale,
        (tc * ud - td * uc) * scale,
        (td * ua - tc * ub) * scale,
    )


def halfspace_stiffness(xi: np.ndarray, omega: np.ndarray, medium: Medium) -> Mat2:
    """2×2 surface stiffness of a half-space, N/m³ (scaled variables): −T U⁻¹ of the two
    downgoing columns at the surface."""
    waves = _waves(xi, omega, medium, layer=False)
    p, r = waves.p_column, waves.regular_column
    return _negative_product_with_inverse((p[2], r[2], p[3], r[3]), (p[0], r[0], p[1], r[1]))


def layer_stiffness_blocks(
    xi: np.ndarray, omega: np.ndarray, medium: Medium, nu_s: np.ndarray | None = None
) -> tuple[Mat2, Mat2]:
    """Symmetric and antisymmetric blocks (K_s, K_a) of a layer's 4×4 stiffness, N/m³
    (``nu_s``: the layer's ν_S at the pairs, if known already).

    K = [[K_s, K_a M], [M K_a, M K_s M]] relates the nodal forces (top, bottom) to the
    displacements (top, bottom); M = diag(1, −1). With the mirrored bottom values
    u_b' = M u_b, f_b' = M f_b the layer is symmetric, and sums and differences decouple:
    K± = −(T₀ ± M_t T_h)(E₀ ± M E_h)⁻¹ (E, T: displacement and traction rows of the downgoing
    columns at distance 0 and h; M_t = −M acts on the traction rows). With the decay
    E = e^{−ν_P h} and the divided difference D of the columns at depth h, each entry of these
    sums is p_i (1 ± E) or A_i = r_i (1 + E) + D s_i, B_i = r_i (1 − E) − D s_i.
    """
    waves = _waves(xi, omega, medium, nu_s)
    decay = np.exp(-waves.nu_p * medium.thickness)
    difference = _exp_difference(waves, medium.thickness, decay)
    p, s, r = waves.p_column, waves.s_column, waves.regular_column
    one_plus, one_minus = 1.0 + decay, 1.0 - decay
    a = [r[i] * one_plus + s[i] * difference for i in range(4)]
    b = [r[i] * one_minus - s[i] * difference for i in range(4)]
    half_plus = _negative_product_with_inverse(
        (p[2] * one_minus, b[2], p[3] * one_plus, a[3]),
        (p[0] * one_plus, a[0], p[1] * one_minus, b[1]),
        0.5,
    )
    half_minus = _negative_product_with_inverse(
        (p[2] * one_plus, a[2], p[3] * one_minus, b[3]),
        (p[0] * one_minus, b[0], p[1] * one_plus, a[1]),
        0.5,
    )
    return half_plus + half_minus, half_plus - half_minus


def layered_stiffness(
    xi: np.ndarray,
    omega: np.ndarray,
    layers: Sequence[Medium],
    halfspace: Medium,
    top_nu_s: np.ndarray | None = None,
) -> Mat2:
    """2×2 surface stiffness of layers (top first) over a half-space, N/m³ (``top_nu_s``: the
    top layer's ν_S at the pairs, if known already)."""
    stiffness = halfspace_stiffness(xi, omega, halfspace)
    for number in reversed(range(len(layers))):
        known = top_nu_s if number == 0 else None
        symmetric, antisymmetric = layer_stiffness_blocks(xi, omega, layers[number], known)
        coupling = (symmetric + stiffness.mirrored()).inverse()
        stiffness = symmetric - antisymmetric.matmul(coupling).matmul(antisymmetric)
    return stiffness


def layered_compliance(
    xi: np.ndarray, omega: np.ndarray, layers: Sequence[Medium], halfspace: Medium
) -> np.ndarray:
    """H_zz(ξ, ω) of layers over a half-space, m³/N (zz entry of the inverse stiffness).

    Where the top layer's waves decay over its thickness by more than e^{−18}
    (Re ν_S h > 18, Re ν_S ≤ Re ν_P there), the deeper media change H_zz by less than
    e^{−2·18} relative: the top layer's closed-form half-space compliance is used. Both kinds of
    pairs are evaluated in blocks (:func:`._spectral.in_kernel_blocks`: faster in the CPU's
    cache; the values do not depend on it).
    """
    xi, omega = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(omega, dtype=float))
    if not layers:
        return layered_stiffness(xi, omega, layers, halfspace).zz_of_inverse()
    flat = in_kernel_blocks(_block_compliance, xi.ravel(), omega.ravel(), layers, halfspace)
    return flat.reshape(xi.shape)


def _block_compliance(xi, omega, layers, halfspace) -> np.ndarray:
    """:func:`layered_compliance` of 1-D pairs (a block of them)."""
    top = layers[0]
    # the top layer's ν_S decides and is then reused by its stiffness (one square root less)
    nu_s = vertical_wavenumber(xi * xi, top.shear_wavenumber_squared(omega))
    decoupled = nu_s.real * top.thickness > _DECOUPLED
    if not np.any(decoupled):
        return _stack_compliance(xi, omega, layers, halfspace, nu_s)
    if np.all(decoupled):
        return halfspace_compliance(xi, omega, top)
    result = np.empty(xi.shape, dtype=complex)
    result[decoupled] = halfspace_compliance(xi[decoupled], omega[decoupled], top)
    coupled = ~decoupled
    result[coupled] = _stack_compliance(
        xi[coupled], omega[coupled], layers, halfspace, nu_s[coupled]
    )
    return result


def _stack_compliance(xi, omega, layers, halfspace, top_nu_s=None) -> np.ndarray:
    return layered_stiffness(xi, omega, layers, halfspace, top_nu_s).zz_of_inverse()
