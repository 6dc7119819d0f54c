"""H_S(r, ω) on a grid of distances × frequencies at a moderate, documented accuracy (paper A1).

What it is for
--------------
Fitting a soil to measured transfer functions (:func:`railvib.fit_soil`) and tabulating the
transfer functions of many soils (an ensemble) need the point-load transfer of a new soil at a
few distances and at the measured frequencies, thousands of times. Each such evaluation is one
wavenumber integral per frequency, shared by all distances (only the Bessel factor depends on
the distance), at the given frequencies only, with no strip tables. The quadrature is the one
of :mod:`._hankel` (closed-form static, asymptotic and pole parts; trapezoidal rule on the
mapped grid t(ξ) = asinh(ξ/ξ_c)/ε + ξ/Δ for the remainder), with three changes:

- settings for an accuracy of about 1e-3 instead of 1e-8 (:class:`GridQuadrature`: relative
  step ε = D_min/1.2, trapezoidal error about exp(−2π·1.2) ≈ 5e-4 per pole; 2.5 nodes per
  period of J₀(ξ r_max); the remainder tapered off between 2.5 and 5 ω/v_S,min, or 6 and
  12 / h_top, where e^{−2ξh} of the deeper media has fallen below 1e-5);
- one grid per group of frequencies within a ratio of 1.25 (ξ_c a quarter of the group's
  smallest ω/v_P,max), so that a high frequency does not carry the fine small-ξ nodes of the
  lowest one;
- the Bessel products summed by numpy's einsum (not BLAS), so that the result is the same bit
  for bit whatever the number of BLAS threads of the process (a fit on 1 or 2 Dask workers).

Accuracy (against :meth:`LayeredSoil.point_load_transfer` with
``DEFAULT_QUADRATURE.refined()``, 3–30 m, 2–100 Hz, benchmarks/bench_fit.py): largest relative
error 5.4e-4 for site W (median 1e-4, 0.005 dB), at most 1.5e-3 (0.013 dB) for one- and
two-layer soils with h 0.8–30 m, v_S 80–3000 m/s, D 0.3–10 % and a half-space;
:meth:`GridQuadrature.refined` halves every step (tests/test_fit.py: the error then falls by
3 at least). Cost: about the number of (ξ, ω) pairs × 0.4–0.6 µs, some 72,000 pairs for site W
at 5 distances × 197 frequencies (38 ms of CPU, measured on this 2-core machine at a load of
8.7); it grows like 1/D_min and, for thin top layers, like 1/h_top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from ...base.numerics import GRID_QUADRATURE, GridQuadrature
from ...base.validate import as_real_array, check_positive
from ._hankel import analytic_parts, mapped_grid
from ._spectral import SpectralModel, taper


@dataclass(frozen=True, eq=False)
class PointLoadIntegrals:
    """The distance-independent part of H_S for one soil at frequencies ``f``.

    ``groups`` holds, per group of frequencies, (frequency indices, wavenumber nodes ξ_n,
    w_n · taper · ξ_n (H_zz − closed-form parts)); :meth:`transfer` adds the Bessel factor.
    """

    f: np.ndarray
    r_max: float
    model: SpectralModel
    groups: tuple

    @property
    def pairs(self) -> int:
        """(ξ, ω) pairs at which H_zz was evaluated (the cost of the integrals)."""
        return int(sum(integrand.size for _, _, integrand in self.groups))

    def transfer(self, r: np.ndarray) -> np.ndarray:
        """H_S(r_i, f_j), m/N, shape (n_r, n_f), for distances 0 < r ≤ ``r_max`` (m, 1-D)."""
        r = np.asarray(r, dtype=float)
        table = np.empty((r.size, self.f.size), dtype=complex)
        for index, xi, integrand in self.groups:
            bessel = special.j0(r[:, None] * xi[None, :])
            # einsum, not BLAS: the sum order does not depend on the process's BLAS threads
            table[:, index] = np.einsum("rn,nf->rf", bessel, integrand, optimize=False)
        table /= 2.0 * np.pi
        return table + analytic_parts(self.model, r)


def _groups(f: np.ndarray, ratio: float):
    start = 0
    while start < f.size:
        stop = int(np.searchsorted(f, f[start] * ratio * (1.0 + 1e-12), side="right"))
        yield np.arange(start, max(stop, start + 1))
        start = max(stop, start + 1)


def _integrals(soil: object, f: np.ndarray, r_max: float, settings: GridQuadrature):
    model = soil._spectral_model(2.0 * np.pi * f)
    step = min(settings.max_relative_step, model.min_damping / settings.points_per_width)
    step = max(step, settings.min_relative_step)
    period = 2.0 * np.pi / (settings.points_per_period * r_max)
    limits = settings.truncation * model.k_high
    if np.isfinite(model.top_thickness):
        limits = np.maximum(limits, settings.layer_cutoff / model.top_thickness)
    groups = []
    for index in _groups(f, settings.group_ratio):
        centre = 0.25 * float(model.k_low[index[0]])
        xi, weights = mapped_grid(centre, step, period, float(np.max(limits[index])))
        nodes = xi[:, None]
        window = weights[:, None] * taper(nodes / limits[index])
        groups.append((index, xi, window * model.weighted_remainder(nodes, index)))
    return PointLoadIntegrals(f=f, r_max=r_max, model=model, groups=tuple(groups))


def _checked_soil(soil: object) -> object:
    if not hasattr(soil, "_spectral_model"):
        raise ValueError(f"soil must be a HalfSpace or a LayeredSoil, got {type(soil).__name__}")
    soil._check_quadrature_damping("point_load_grid")
    return soil


def _settings(quadrature: GridQuadrature | None) -> GridQuadrature:
    if quadrature is None:
        return GRID_QUADRATURE
    if not isinstance(quadrature, GridQuadrature):
        raise ValueError(f"quadrature must be a GridQuadrature, got {type(quadrature).__name__}")
    return quadrature


def point_load_integrals(
    soil: object, f: object, r_max: float, *, quadrature: GridQuadrature | None = None
) -> PointLoadIntegrals:
    """The distance-independent work of H_S for ``soil`` at the frequencies ``f``.

    Parameters
    ----------
    soil : HalfSpace or LayeredSoil
        The soil (a layered soil needs D ≥ 0.001 in every medium).
    f : array_like
        Frequencies, Hz, > 0, 1-D, strictly ascending.
    r_max : float
        Largest distance the integrals serve, m, > 0 (it sets the step of the grid).
    quadrature : GridQuadrature, optional
        Numerical settings (default :data:`GRID_QUADRATURE`).

    Returns
    -------
    PointLoadIntegrals
        ``.transfer(r)`` gives H_S (m/N) at any distances up to ``r_max``.
    """
    f = _ascending(f)
    r_max = check_positive("r_max", r_max, unit="m")
    return _integrals(_checked_soil(soil), f, r_max, _settings(quadrature))


def point_load_grid(
    soil: object, r: object, f: object, *, quadrature: GridQuadrature | None = None
) -> np.ndarray:
    """H_S(r_i, f_j) = (1/2π) ∫₀^∞ H_zz(ξ, ω_j) J₀(ξ r_i) ξ dξ on the grid r × f (paper A1).

    One wavenumber integral per frequency serves all distances; accuracy about 1e-3 (see
    :mod:`railvib.soil._grid`; :class:`GridQuadrature` sets it).

    Parameters
    ----------
    soil : HalfSpace or LayeredSoil
        The soil.
    r : array_like
        Distances, m, > 0, 1-D.
    f : array_like
        Frequencies, Hz, > 0, 1-D, strictly ascending.
    quadrature : GridQuadrature, optional
        Numerical settings (default :data:`GRID_QUADRATURE`).

    Returns
    -------
    ndarray of complex
        H_S, m/N, shape (len(r), len(f)) (time factor exp(+iωt)).
    """
    r = as_real_array("r", r, unit="m", low=0.0, low_open=True)
    if r.ndim != 1:
        raise ValueError(f"r must be 1-D, got shape {r.shape}")
    f = _ascending(f)
    soil = _checked_soil(soil)
    return _integrals(soil, f, float(np.max(r)), _settings(quadrature)).transfer(r)


def _ascending(f: object) -> np.ndarray:
    f = as_real_array("f", f, unit="Hz", low=0.0, low_open=True)
    if f.ndim != 1 or np.any(np.diff(f) <= 0.0):
        raise ValueError("f must be a 1-D array of strictly ascending frequencies in Hz")
    return f
