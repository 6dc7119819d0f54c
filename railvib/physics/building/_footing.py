"""Rigid footings on the soil: the mixed boundary problem under a uniform displacement.

A rigid footing at the surface moves by one displacement u everywhere under it, while the soil
around it is free of stress. Its contact pressure p solves

    u = ∫∫_footing H_S(|x − y|, ω) p(y) dA(y)    for every x under the footing,

with H_S the soil's point-load transfer (:meth:`railvib.HalfSpace.point_load_transfer`, the
wavenumber integral of Appendix A over the layered soil's own H_zz), and the footing's dynamic
stiffness is K(ω) = ∫∫ p dA / u (N/m). It is solved by collocation with piecewise constant
pressure:

- **cells**: rectangles (a lattice of square cells of side h; a doubly symmetric footing is
  solved on a quarter, each cell standing for its four mirror images) or, for a circle, rings;
- **kernel** split as H_S(r) = a₀/(2πr) + R(r): a₀ = (1 − ν)/G* of the top medium is the
  static near field of every soil (:mod:`railvib.physics.soil._spectral`: the ξ⁻¹ term of H_zz
  at high wavenumbers); its cell integrals are closed forms (a rectangle: x asinh(y/|x|) +
  y asinh(x/|y|) at its corners; a disc: complete elliptic integrals). The rest R(r) is regular
  at r = 0 and carries every dynamic and layering effect; it is tabulated from
  ``point_load_transfer`` on a uniform radius grid of at least :data:`RADIUS_POINTS_PER_WAVELENGTH`
  points per shear wavelength of the top medium and interpolated (cubic Lagrange), and taken at
  the cell centre distances (for the cell itself at the mean distance of a square's points from
  its centre, 0.3826 h, which is exact for a linear R);
- **solve**: the compliance between a lattice's cells depends only on their offset, so one
  kernel per offset is tabulated per frequency and the matrix gathered from it; the dense
  complex system is factorised in single precision and refined in double (the footing's
  systems are well conditioned, 10-20: two refinement steps reach a residual of 1e-12, a
  double-precision LU agrees to 1e-13, in about 70 % of its time).

Accuracy (``tests/test_building_footing.py``): a rigid circle on a half-space, 24 graded rings,
static stiffness within 0.1 % of 4GR/(1 − ν), |K(ω)| within 8 % of Lysmer's analog for
a₀ = ωR/v_S ≤ 1 (the analog itself is an approximation of about that size); a rigid square of
16 × 16 cells per quarter within 1.5 % of Gazetas' 4.54 G b/(1 − ν) and within 0.5 % of the
same problem with the cells halved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from ...base.memo import memoize
from ...base.numerics import NUMERICS

__all__ = [
    "RADIUS_POINTS_PER_WAVELENGTH",
    "Lattice",
    "RegularTable",
    "lattice_solution",
    "regular_table",
    "ring_stiffness",
    "surface_medium",
]

#: Radius steps of the regular part's table per shear wavelength of the top medium (cubic
#: interpolation: error about (2π/16)⁴/24 ≈ 1e-3 of the local value of R); at refinement 1
#: (``railvib.base.numerics.Numerics.footing_radius_points``).
RADIUS_POINTS_PER_WAVELENGTH = NUMERICS.footing_radius_points
#: Mean distance of the points of a unit square from its centre, (√2 + asinh 1)/6.
_MEAN_SQUARE_DISTANCE = (np.sqrt(2.0) + np.arcsinh(1.0)) / 6.0


def surface_medium(soil: object) -> object:
    """The medium at the surface: a LayeredSoil's top layer, a half-space itself."""
    layers = getattr(soil, "layers", ())
    return layers[0] if layers else getattr(soil, "halfspace", soil)


def static_coefficient(soil: object) -> complex:
    """a₀ = (1 − ν)/G* of the surface medium, m²/N: H_S → a₀/(2πr) as r → 0 (G* = G(1 + 2iD))."""
    top = surface_medium(soil)
    modulus = top.density * top.shear_wave_velocity**2 * (1.0 + 2.0j * top.damping)
    return (1.0 - top.poisson_ratio) / modulus


# ------------------------------------------------------------------------------ regular part
@dataclass(frozen=True, eq=False)
class RegularTable:
    """R(r, f) = H_S(r, f) − a₀/(2πr) on the radii kΔr, k = 0 … n + 3, m/N.

    Attributes
    ----------
    step : float
        Δr, m.
    values : ndarray of complex
        (n + 4, n_f); R(0) extrapolated (cubic) from the next four radii.
    frequencies : ndarray
        Hz, (n_f,).
    """

    step: float
    values: np.ndarray
    frequencies: np.ndarray

    def at(self, column: int | np.ndarray, r: np.ndarray) -> np.ndarray:
        """R at radii ``r`` (0 ≤ r ≤ n Δr) and the frequency of ``column`` (cubic Lagrange):
        the shape of ``r``, and for an array of columns one more axis, the columns'."""
        return _interpolate(self.step, self.values[:, column], r)


@memoize
def regular_table(
    soil: object,
    f: np.ndarray,
    r_max: float,
    *,
    points: int = RADIUS_POINTS_PER_WAVELENGTH,
    quadrature: object = None,
) -> RegularTable:
    """The regular part of H_S at frequencies ``f`` (Hz) for radii up to ``r_max`` (m): one
    point-load table on a uniform grid of at least ``points`` steps per shear wavelength of
    the top medium at the highest frequency, and at least 64 steps, with the soil's
    ``quadrature`` (None: its default)."""
    top = surface_medium(soil)
    wavelength = top.shear_wave_velocity / float(np.max(f))
    n = int(np.ceil(r_max / min(wavelength / points, r_max / 64.0)))
    step = r_max / n
    r = step * np.arange(1, n + 4)  # three beyond r_max for the interpolation stencil
    transfer = soil.point_load_transfer(
        r[:, None], np.asarray(f, dtype=float)[None, :], quadrature=quadrature
    )
    regular = transfer - static_coefficient(soil) / (2.0 * np.pi * r[:, None])
    first = 4.0 * regular[0] - 6.0 * regular[1] + 4.0 * regular[2] - regular[3]
    values = np.concatenate([first[None, :], regular])
    values.setflags(write=False)
    return RegularTable(step=step, values=values, frequencies=np.asarray(f, dtype=float))


def _interpolate(step: float, table: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Cubic Lagrange interpolation of a table on the grid kΔr (its first axis; any further
    axes are carried along, after those of ``r``) at radii ``r`` ≥ 0."""
    position = np.asarray(r, dtype=float) / step
    start = np.clip(np.floor(position).astype(int) - 1, 0, table.shape[0] - 4)
    t = (position - start).reshape(position.shape + (1,) * (table.ndim - 1))
    w0 = -(t - 1.0) * (t - 2.0) * (t - 3.0) / 6.0
    w1 = t * (t - 2.0) * (t - 3.0) / 2.0
    w2 = -t * (t - 1.0) * (t - 3.0) / 2.0
    w3 = t * (t - 1.0) * (t - 2.0) / 6.0
    return w0 * table[start] + w1 * table[start + 1] + w2 * table[start + 2] + w3 * table[start + 3]


# ------------------------------------------------------------------------------ lattice cells
def _corner_integral(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """F(x, y) = x asinh(y/|x|) + y asinh(x/|y|): ∂²F/∂x∂y = 1/√(x² + y²), F = 0 on the axes."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    ax, ay = np.abs(x), np.abs(y)
    first = np.zeros(x.shape)
    second = np.zeros(x.shape)
    np.multiply(x, np.arcsinh(y / np.where(ax > 0.0, ax, 1.0)), out=first, where=ax > 0.0)
    np.multiply(y, np.arcsinh(x / np.where(ay > 0.0, ay, 1.0)), out=second, where=ay > 0.0)
    return first + second


def unit_cell_integrals(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """∫∫ 1/r dA over the unit square centred at integer offset (a, b) from the origin, 1."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return (
        _corner_integral(a + 0.5, b + 0.5)
        - _corner_integral(a - 0.5, b + 0.5)
        - _corner_integral(a + 0.5, b - 0.5)
        + _corner_integral(a - 0.5, b - 0.5)
    )


@dataclass(frozen=True, eq=False)
class Lattice:
    """Square cells of side ``h`` (m) in the quarter x, y ≥ 0 of a doubly symmetric footing.

    Cell k has its centre at ((i_k + ½)h, (j_k + ½)h); it stands for itself and its mirror
    images in both axes. ``ix``, ``iy``: integer arrays of the cells' indices.
    """

    h: float
    ix: np.ndarray
    iy: np.ndarray

    @property
    def cells(self) -> int:
        return int(self.ix.size)

    def offsets(self) -> tuple[np.ndarray, np.ndarray]:
        """The |Δi|, |Δj| of every (collocation cell, source image) pair, each (4, n, n)."""
        i, j = self.ix, self.iy
        di = np.abs(i[:, None] - i[None, :])
        si = i[:, None] + i[None, :] + 1
        dj = np.abs(j[:, None] - j[None, :])
        sj = j[:, None] + j[None, :] + 1
        return np.stack([di, si, di, si]), np.stack([dj, dj, sj, sj])


@memoize
def _offset_geometry(ix: np.ndarray, iy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The offset grid (a, b) = (0 … 2n_x − 1, 0 … 2n_y − 1) of a lattice (flattened), the index
    of each (collocation cell, source image) pair into it, (4, n, n), and the unit-cell
    integrals of 1/r on it (frequency independent)."""
    da, db = Lattice(1.0, ix, iy).offsets()
    width = int(db.max()) + 1
    a, b = np.divmod(np.arange((int(da.max()) + 1) * width), width)
    index = da * width + db
    singular = unit_cell_integrals(a, b)
    for array in (index, a, b, singular):
        array.setflags(write=False)
    return np.stack([a, b]), index, singular


@dataclass(frozen=True)
class LatticeSolution:
    """A rigid lattice footing at some frequencies.

    Attributes
    ----------
    stiffness : ndarray of complex
        K(ω) = ∫∫ p dA / u, N/m, shape (n_f,).
    pressure : ndarray of complex
        The contact pressure per unit displacement in every quarter cell, Pa/m, (n_f, n_cells)
        (each cell stands for its four mirror images).
    """

    stiffness: np.ndarray
    pressure: np.ndarray


#: Mixed-precision solves (:func:`_solve`): refinement steps at most, and the residual they
#: reach (the displacement's, relative to the unit displacement).
_REFINEMENTS = 5
_RESIDUAL = 1e-12


def lattice_solution(
    soil: object, lattice: Lattice, table: RegularTable, columns: np.ndarray
) -> LatticeSolution:
    """The rigid footing ``lattice`` on ``soil`` at the table's frequencies ``columns``: the
    compliance between cells assembled from one kernel per offset (the lattice is translation
    invariant), solved by :func:`_solve`."""
    (a, b), inverse, singular = _offset_geometry(
        np.asarray(lattice.ix, dtype=np.int64), np.asarray(lattice.iy, dtype=np.int64)
    )
    h = lattice.h
    radius = h * np.hypot(a, b)
    radius[(a == 0) & (b == 0)] = _MEAN_SQUARE_DISTANCE * h
    static = static_coefficient(soil) / (2.0 * np.pi) * h * singular
    columns = np.asarray(columns, dtype=int)
    kernels = np.ascontiguousarray((static[:, None] + h * h * table.at(columns, radius)).T)
    pressure = np.empty((columns.size, lattice.cells), dtype=complex)
    compliance = np.empty((lattice.cells, lattice.cells), dtype=complex)
    for k, kernel in enumerate(kernels):
        np.take(kernel, inverse[0], out=compliance)  # m/Pa: displacement per cell pressure,
        for image in inverse[1:]:  # the four mirror images summed
            compliance += np.take(kernel, image)
        pressure[k] = _solve(compliance)
    stiffness = 4.0 * h * h * np.sum(pressure, axis=1)
    return LatticeSolution(stiffness=stiffness, pressure=pressure)


def _solve(compliance: np.ndarray) -> np.ndarray:
    """p with compliance · p = 1: LU in single precision (half the time of double) refined in
    double until the residual is below :data:`_RESIDUAL` (LAPACK's zcgesv scheme; the
    footing's systems, condition numbers of about 10-20, take two steps and then agree with a
    double-precision solve to 1e-13), a double-precision solve if that fails."""
    from scipy.linalg import lapack  # deferred: a process that solves no footing does not import it

    ones = np.ones(compliance.shape[0])
    factors, pivots, info = lapack.cgetrf(compliance.astype(np.complex64))
    if info == 0:
        p = lapack.cgetrs(factors, pivots, ones.astype(np.complex64))[0].astype(complex)
        for _ in range(_REFINEMENTS):
            residual = ones - compliance @ p
            if np.max(np.abs(residual)) < _RESIDUAL:
                return p
            p += lapack.cgetrs(factors, pivots, residual.astype(np.complex64))[0]
    return np.linalg.solve(compliance, ones)


# ------------------------------------------------------------------------------ rings (circle)
def _disc_integral(r: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """∫∫ 1/|x − y| dA(y) over the disc of ``radius`` at distance r of x from its centre, m:
    4a E(r²/a²) inside, 4r [E(a²/r²) − (1 − a²/r²) K(a²/r²)] outside (E, K complete elliptic
    integrals of parameter m)."""
    r, radius = np.broadcast_arrays(np.asarray(r, float), np.asarray(radius, float))
    inside = r <= radius
    value = np.empty(r.shape)
    value[inside] = 4.0 * radius[inside] * special.ellipe((r[inside] / radius[inside]) ** 2)
    outer, a = r[~inside], radius[~inside]
    m = (a / outer) ** 2
    value[~inside] = 4.0 * outer * (special.ellipe(m) - (1.0 - m) * special.ellipk(m))
    return value


def ring_stiffness(soil: object, f: np.ndarray, radius: float, rings: int = 24) -> np.ndarray:
    """K(ω) of a rigid circular footing of ``radius`` (m) on ``soil``, N/m, shape (n_f,).

    Axisymmetric collocation: ``rings`` annuli graded towards the edge (r_k = a sin(πk/2n)),
    constant pressure on each, collocation at the mid-radii; the static part exact
    (:func:`_disc_integral`), R integrated over each annulus with 6 Gauss points in radius and
    64 in angle.
    """
    edges = radius * np.sin(0.5 * np.pi * np.arange(rings + 1) / rings)
    inner, outer = edges[:-1], edges[1:]
    mid = 0.5 * (inner + outer)
    singular = _disc_integral(mid[:, None], outer[None, :]) - _disc_integral(
        mid[:, None], inner[None, :]
    )
    nodes, weights = np.polynomial.legendre.leggauss(6)
    rho = 0.5 * (outer - inner)[:, None] * nodes + 0.5 * (outer + inner)[:, None]
    rho_weights = 0.5 * (outer - inner)[:, None] * weights * rho
    angles = (np.arange(64) + 0.5) * (2.0 * np.pi / 64)
    distance = np.sqrt(
        mid[:, None, None, None] ** 2
        + rho[None, :, :, None] ** 2
        - 2.0 * mid[:, None, None, None] * rho[None, :, :, None] * np.cos(angles)
    )
    a0 = static_coefficient(soil)
    areas = np.pi * (outer**2 - inner**2)
    table = regular_table(soil, np.asarray(f, dtype=float), 2.0 * radius)
    result = np.empty(len(f), dtype=complex)
    for k in range(len(f)):
        regular = table.at(k, distance)
        averaged = regular.sum(axis=-1) * (2.0 * np.pi / 64) * rho_weights[None]
        compliance = a0 / (2.0 * np.pi) * singular + averaged.sum(axis=-1)
        result[k] = np.sum(np.linalg.solve(compliance, np.ones(rings)) * areas)
    return result
