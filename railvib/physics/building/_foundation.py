"""The building's foundation on the soil: its dynamic stiffness and its input motion.

The foundation is rigid in vertical translation (rocking and torsion are not modelled: the
building's response is its vertical motion). Its footprint (strip footings under every wall
line, or a raft) is a lattice of square cells of a doubly symmetric plan
(:class:`._footing.Lattice`); at each frequency of :data:`FOOTING_FREQUENCIES` the rigid-footing
problem is solved (:func:`._footing.lattice_solution`) on the coarsest lattice that has at least
:data:`CELLS_PER_WAVELENGTH` cells per shear wavelength of the top medium (both at refinement 1:
the case's :class:`railvib.base.numerics.Numerics` scales them), within
:data:`MAX_CELLS` cells per quarter (beyond that the finest lattice within it is used and the
resolution is reduced, :attr:`FootingTable.resolution`). The lattices are nested (each level
halves the cells of the one before), so the footprint is the same at every frequency: the plan
is snapped to the coarsest cell (half the footing width for strips, 1/16 of the raft's shorter
side), an error of at most that half cell in each outer dimension.

**Kinematic interaction.** The free field of the train is a wave arriving across the track,
u_ff(x) = u_ff(d) √(d/x) e^{−ik(x − d)} (line-source spreading; k = ω/c (1 − iD), c the phase
velocity of the soil's own point-load transfer H_S over distances of the footprint's size, the
surface wave's wherever it dominates, and D the top medium's damping), x the distance from the
track and d the foundation's edge nearest it. A
rigid, massless foundation then moves by the pressure-weighted average of the free field over
its footprint, u_kin = ∫ p u_ff dA / ∫ p dA (the blocked force over the stiffness; by
reciprocity the pressure p of the footing's own motion weights the incident field). The weights
are kept as a profile across the track on the finest lattice's columns and interpolated in
frequency like the stiffness (cubic in log f); the incident wave is integrated exactly over
each column.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...base.interpolation import geometric_lagrange
from ...base.memo import memoize
from ...base.numerics import NUMERICS, Numerics
from ..soil import transfer_cache
from ..soil._cache import cache_key
from ._footing import (
    Lattice,
    RegularTable,
    lattice_solution,
    regular_table,
    static_coefficient,
    surface_medium,
)
from ._parts import Foundation, Plan

__all__ = [
    "CELLS_PER_WAVELENGTH",
    "FOOTING_FREQUENCIES",
    "MAX_CELLS",
    "FootingTable",
    "footing_table",
    "foundation_lattice",
]

#: Frequencies of the footing problem, Hz: 8 per octave from 0.25 Hz to 332 Hz, the last one
#: the cubic interpolation at the top band's upper edge (281.8 Hz) uses (beyond them the
#: stiffness and weights are held at the end values; a passage signal synthesises no
#: line above 281.8 Hz). The
#: pressure under strip footings some metres apart changes with the waves between them, on a
#: frequency scale of c/d. Between them cubic Lagrange in log f (:meth:`FootingTable.interpolate`):
#: against 32 per octave the band levels of |H|² (foundation, floors of storey 1 and the top
#: storey, site W, 10 m) differ by at most 0.65 dB for the house, 0.78 dB for the flats and
#: 1.3 dB for the raft frame (its bands above 150 Hz; 16 per octave: 1.05 dB), below 80 Hz by
#: at most 0.5 dB; a cubic spline instead: 0.59, 0.87, 1.71 dB; 4 per octave at the finest
#: lattice's frequencies: up to 1.5 dB more (benchmarks/results-building-2026-12-24.txt).
#: (``Numerics.footing_frequencies`` at refinement 1.)
FOOTING_FREQUENCIES = NUMERICS.footing_frequencies
#: Lattice cells per shear wavelength of the top medium (``Numerics.footing_cells_per_wavelength``
#: at refinement 1).
CELLS_PER_WAVELENGTH = NUMERICS.footing_cells_per_wavelength
#: Largest number of quarter cells of a lattice (a dense complex system of that size per
#: frequency: 700 cells take about 0.1 s).
MAX_CELLS = 700
#: Raft: coarsest cells per half of its shorter side.
_RAFT_CELLS = 8


@dataclass(frozen=True, eq=False)
class _Footprint:
    """The coarsest lattice of a foundation and its outer half-extents (m)."""

    lattice: Lattice
    half_depth: float
    half_length: float

    def level(self, level: int) -> Lattice:
        """The lattice with cells halved ``level`` times."""
        n = 2**level
        sub = np.arange(n)
        ix = (self.lattice.ix[:, None, None] * n + sub[None, :, None]).repeat(n, axis=2)
        iy = (self.lattice.iy[:, None, None] * n + sub[None, None, :]).repeat(n, axis=1)
        return Lattice(self.lattice.h / n, ix.ravel(), iy.ravel())

    @property
    def area(self) -> float:
        """The footprint's area, m²."""
        return 4.0 * self.lattice.cells * self.lattice.h**2


def _line_cells(centres: np.ndarray, h: float) -> np.ndarray:
    """Indices of the quarter's cell columns under footings of width 2h centred at
    ``centres`` (≥ 0, multiples of h)."""
    cells = set()
    for centre in np.round(centres / h).astype(int):
        cells.update(i for i in (centre - 1, centre) if i >= 0)
    return np.array(sorted(cells), dtype=int)


def _strip_footprint(plan: Plan, width: float) -> _Footprint:
    h = 0.5 * width
    along = np.abs(np.linspace(-0.5 * plan.depth, 0.5 * plan.depth, plan.walls_along))
    across = np.abs(np.linspace(-0.5 * plan.length, 0.5 * plan.length, plan.walls_across))
    columns = _line_cells(np.round(along / h) * h, h)  # x indices under the along-walls
    rows = _line_cells(np.round(across / h) * h, h)
    nx, ny = int(columns.max()) + 1, int(rows.max()) + 1
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    under = np.isin(i, columns) | np.isin(j, rows)
    return _Footprint(Lattice(h, i[under], j[under]), nx * h, ny * h)


def _raft_footprint(plan: Plan, width: float) -> _Footprint:
    half_x, half_y = 0.5 * (plan.depth + width), 0.5 * (plan.length + width)
    h = min(half_x, half_y) / _RAFT_CELLS
    nx, ny = max(1, round(half_x / h)), max(1, round(half_y / h))
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return _Footprint(Lattice(h, i.ravel(), j.ravel()), nx * h, ny * h)


@memoize
def foundation_lattice(plan: Plan, foundation: Foundation) -> _Footprint:
    """The foundation's coarsest lattice (see the module's description)."""
    if foundation.kind == "strip":
        return _strip_footprint(plan, foundation.footing_width)
    return _raft_footprint(plan, foundation.footing_width)


def _levels(footprint: _Footprint, soil: object, f: np.ndarray, cells: float) -> np.ndarray:
    """The lattice level per frequency: the coarsest with ``cells`` cells per shear wavelength,
    at most the finest within MAX_CELLS."""
    wavelength = surface_medium(soil).shear_wave_velocity / f
    needed = np.ceil(np.log2(np.maximum(cells * footprint.lattice.h / wavelength, 1.0)))
    finest = 0
    while footprint.lattice.cells * 4 ** (finest + 1) <= MAX_CELLS:
        finest += 1
    return np.minimum(needed.astype(int), finest)


@dataclass(frozen=True, eq=False)
class FootingTable:
    """The foundation on the soil at the footing frequencies (:data:`FOOTING_FREQUENCIES` at
    refinement 1).

    Attributes
    ----------
    frequencies : ndarray
        Hz, (n,).
    stiffness : ndarray of complex
        K(ω), N/m, (n,).
    weights : ndarray of complex
        The pressure-weighted share of each column across the track, (n, n_columns), each row
        summing to 1; column c spans [c Δ, (c + 1) Δ] from the edge nearest the track.
    slowness : ndarray
        1/c of the soil's surface wave at the footprint's scale, s/m, (n,).
    column_width : float
        Δ, m.
    resolution : ndarray
        Cells per shear wavelength of the lattice used at each frequency.
    area : float
        The footprint's area, m².
    """

    frequencies: np.ndarray
    stiffness: np.ndarray
    weights: np.ndarray
    slowness: np.ndarray
    column_width: float
    resolution: np.ndarray
    area: float

    def interpolate(self, f: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """K (n_f,), weights (n_f, n_columns) and slowness (n_f,) at ``f`` (Hz), cubic Lagrange
        in log f on the table's geometric grid
        (:func:`railvib.base.interpolation.geometric_lagrange`), held beyond the table's ends."""
        matrix = geometric_lagrange(self.frequencies, np.asarray(f, dtype=float))
        return matrix @ self.stiffness, matrix @ self.weights, matrix @ self.slowness


def _column_weights(footprint: _Footprint, lattice: Lattice, pressure: np.ndarray, finest: int):
    """The pressure share of every column of the finest lattice across the whole footprint."""
    columns = round(footprint.half_depth / lattice.h)
    share = np.zeros(2 * columns, dtype=complex)
    # quarter column i lies at +(i + ½)h and its mirror at −(i + ½)h
    np.add.at(share, columns + lattice.ix, pressure)
    np.add.at(share, columns - 1 - lattice.ix, pressure)
    split = 2 ** (finest - round(np.log2(footprint.lattice.h / lattice.h)))
    share = np.repeat(share / split, split)
    return share / np.sum(share)


def _code_version() -> str:
    """SHA-256 (16 hex digits) of this package's sources: part of a footing table's key."""
    digest = hashlib.sha256()
    for source in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()[:16]


#: Digest of the building code (with the soil code's, which every soil table key holds).
CODE_VERSION = _code_version()


def footing_table(
    plan: Plan, foundation: Foundation, soil: object, numerics: Numerics = NUMERICS
) -> FootingTable:
    """The foundation of ``plan`` solved on ``soil`` with the footing settings of ``numerics``
    (:mod:`railvib.base.numerics`), from railvib's one cache under a content key (kind
    ``footing``: saved with a scenario's soil tables, ``build_fmu.py``)."""
    settings = _settings(numerics)
    key = cache_key("footing", soil, plan, foundation, CODE_VERSION, *settings)
    packed = transfer_cache.get_or_compute(
        key, lambda: _pack(_footing_table(plan, foundation, soil, numerics)), copy=False
    )
    return _unpack(packed)


def _settings(numerics: Numerics) -> tuple:
    """What of ``numerics`` a footing table depends on: its frequencies, cells and radius steps
    per wavelength and the soil's quadrature."""
    return (
        numerics.footing_frequencies,
        numerics.footing_cells_per_wavelength,
        numerics.footing_radius_points,
        numerics.soil,
    )


def _pack(table: FootingTable) -> np.ndarray:
    """A footing table as one complex array (a cache entry that can be saved to .npz)."""
    n = table.frequencies.size
    header = np.zeros(n, dtype=complex)
    header[:2] = table.column_width, table.area
    rows = [header, table.frequencies, table.stiffness, table.slowness, table.resolution]
    return np.vstack([np.asarray(row, dtype=complex) for row in rows] + [table.weights.T])


def _unpack(packed: np.ndarray) -> FootingTable:
    return FootingTable(
        frequencies=packed[1].real,
        stiffness=packed[2],
        weights=packed[5:].T,
        slowness=packed[3].real,
        column_width=float(packed[0, 0].real),
        resolution=packed[4].real,
        area=float(packed[0, 1].real),
    )


def _footing_table(
    plan: Plan, foundation: Foundation, soil: object, numerics: Numerics
) -> FootingTable:
    footprint = foundation_lattice(plan, foundation)
    f = numerics.footing_frequencies
    reach = 2.0 * np.hypot(footprint.half_depth, footprint.half_length)
    table = regular_table(
        soil, f, reach, points=numerics.footing_radius_points, quadrature=numerics.soil
    )
    levels = _levels(footprint, soil, f, numerics.footing_cells_per_wavelength)
    finest = int(levels.max())
    stiffness = np.empty(f.size, dtype=complex)
    columns = 2 * round(footprint.half_depth / footprint.lattice.h) * 2**finest
    weights = np.empty((f.size, columns), dtype=complex)
    for level in np.unique(levels):
        at = np.flatnonzero(levels == level)
        lattice = footprint.level(int(level))
        solution = lattice_solution(soil, lattice, table, at)
        stiffness[at] = solution.stiffness
        for row, pressure in zip(at, solution.pressure, strict=True):
            weights[row] = _column_weights(footprint, lattice, pressure, finest)
    wavelength = surface_medium(soil).shear_wave_velocity / f
    return FootingTable(
        frequencies=f,
        stiffness=stiffness,
        weights=weights,
        slowness=_surface_slowness(soil, table, reach),
        column_width=footprint.lattice.h / 2**finest,
        resolution=wavelength / (footprint.lattice.h / 2.0**levels),
        area=footprint.area,
    )


def _surface_slowness(soil: object, table: RegularTable, reach: float) -> np.ndarray:
    """The phase slowness of the soil's surface wave at the footprint's scale, s/m, (n_f,):
    minus the mean gradient of the unwrapped phase of H_S(r) over r in [reach/2, reach], over
    ω, held between 0.8 of the slowest shear wave and the fastest compression wave. The radii
    are at most a tenth of the top medium's shear wavelength apart (the unwrapping's need)."""
    wavelength = surface_medium(soil).shear_wave_velocity / float(np.max(table.frequencies))
    r = np.linspace(0.5 * reach, reach, max(17, int(np.ceil(5.0 * reach / wavelength)) + 1))
    transfer = np.array(
        [table.at(k, r) for k in range(table.frequencies.size)]
    ) + static_coefficient(soil) / (2.0 * np.pi * r)
    phase = np.unwrap(np.angle(transfer), axis=1)
    slope = np.polyfit(r, phase.T, 1)[0]
    omega = 2.0 * np.pi * table.frequencies
    media = [*getattr(soil, "layers", ()), getattr(soil, "halfspace", soil)]
    fastest = max(m.compressional_wave_velocity for m in media)
    slowest = min(m.shear_wave_velocity for m in media)
    return np.clip(-slope / omega, 1.0 / fastest, 1.0 / (0.8 * slowest))


def _sin_over(z: np.ndarray) -> np.ndarray:
    """sin(z)/z of complex z (1 − z²/6 near 0)."""
    small = np.abs(z) < 1e-4
    safe = np.where(small, 1.0, z)
    return np.where(small, 1.0 - z * z / 6.0, np.sin(safe) / safe)


def kinematic_factor(
    weights: np.ndarray, column_width: float, wavenumber: np.ndarray, distance: float
) -> np.ndarray:
    """u_kin/u_ff(d): the weighted average of the incident wave over the columns, (n_f,);
    ``wavenumber`` k = ω/c (1 − iD), rad/m, (n_f,)."""
    columns = weights.shape[-1]
    offset = (np.arange(columns) + 0.5) * column_width  # from the nearest edge
    k = wavenumber[:, None]
    average = _sin_over(0.5 * k * column_width)  # a column's mean of e^{−ik(x − x_c)}
    wave = np.sqrt(distance / (distance + offset)) * np.exp(-1.0j * k * offset) * average
    return np.sum(weights * wave, axis=-1)
