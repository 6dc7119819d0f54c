"""Fundamental Rayleigh mode of a layered soil and the dispersion approximation (paper Fig. A1).

The approximation replaces the layered soil by a homogeneous half-space whose shear-wave
velocity depends on frequency: v_S(ω) = c₁(ω) / (v_R/v_S)(ν), where c₁ is the phase velocity of
the fundamental Rayleigh mode of the layered soil (undamped) and v_R/v_S the Rayleigh ratio of
the top layer's Poisson ratio; density, Poisson ratio and damping are the top layer's. At low
frequencies c₁ tends to the half-space's Rayleigh velocity, at high frequencies to the top
layer's, so the approximation goes from the stiff to the soft soil as the wavelength shrinks.

The mode is the real pole of H_zz with the largest wavenumber in (ω/v_S,halfspace, ω/(0.8
v_S,min)): H_zz of the undamped soil is real there (every wave in the half-space decays with
depth). It is bracketed on a geometric scan of 400 points (from the high-wavenumber side) and
refined by 30 bisections (to a relative width of 4e-12) on the sign of H_zz; a bracket is taken
as a pole when |H_zz| at the refined bracket exceeds 1e3 times its value at the scan points (a
zero of H_zz, also a sign change, gives small values instead). Where no trapped fundamental
mode exists (e.g. a stiff layer over a softer half-space at high frequencies) the half-space's
own velocity is used.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

_SCAN_POINTS = 400
_BISECTIONS = 30
_POLE_GROWTH = 1e3


def fundamental_wavenumber(
    compliance: Callable[[np.ndarray, np.ndarray], np.ndarray],
    omega: np.ndarray,
    lowest: np.ndarray,
    highest: np.ndarray,
) -> np.ndarray:
    """ξ₁(ω) of the fundamental mode, rad/m (NaN where none is found in (lowest, highest)).

    ``compliance(xi, omega)`` is the undamped H_zz, broadcasting; ``lowest``/``highest`` are the
    per-frequency bounds of the search.
    """
    omega = np.asarray(omega, dtype=float)
    fraction = np.geomspace(1.0, 1e-6, _SCAN_POINTS)  # from the top of the interval down
    ratio = highest / lowest
    scan = lowest[None, :] * ratio[None, :] ** fraction[:, None] * (1.0 + 1e-9)
    values = compliance(scan, omega[None, :]).real
    result = np.full(omega.shape, np.nan)
    pending = np.ones(omega.shape, dtype=bool)
    change = np.sign(values[:-1]) != np.sign(values[1:])
    change &= np.isfinite(values[:-1]) & np.isfinite(values[1:])
    for row in range(_SCAN_POINTS - 1):
        candidates = pending & change[row]
        if not np.any(candidates):
            continue
        columns = np.flatnonzero(candidates)
        upper, lower = scan[row, columns], scan[row + 1, columns]
        root, is_pole = _refine(compliance, omega[columns], lower, upper, values, row, columns)
        found = columns[is_pole]
        result[found] = root[is_pole]
        pending[found] = False
        if not np.any(pending):
            break
    return result


def _refine(compliance, omega, lower, upper, values, row, columns):
    sign_lower = np.sign(values[row + 1, columns])
    scale = np.maximum(np.abs(values[row, columns]), np.abs(values[row + 1, columns]))
    for _ in range(_BISECTIONS):
        middle = 0.5 * (lower + upper)
        value = compliance(middle, omega).real
        same = np.sign(value) == sign_lower
        lower = np.where(same, middle, lower)
        upper = np.where(same, upper, middle)
    ends = np.minimum(np.abs(compliance(lower, omega)), np.abs(compliance(upper, omega)))
    return 0.5 * (lower + upper), ends > _POLE_GROWTH * scale
