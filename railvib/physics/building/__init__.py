"""The building the vibration reaches: foundation on the site's soil, walls, floors, room noise.

Frequency domain, vertical motion, time factor exp(+iωt), SI units. A :class:`Building`
(:mod:`._parts`) stands on strip footings or a raft at the ground surface (basements, i.e.
embedded foundations, are out of scope); its response to the train's free field is

1. **the foundation** (:mod:`._foundation`, :mod:`._footing`): rigid in vertical translation on
   the same soil model that carries the waves, its dynamic stiffness K_s(ω) from the mixed
   boundary problem over the footprint with the soil's own point-load transfer H_S (so a fitted
   soil changes the building's response too); the incident wave averaged over the footprint
   with the pressure of the footing's motion (kinematic interaction, the surface wave's
   wavelength at each frequency);
2. **the walls and floors** (:mod:`._structure`, :mod:`._floors`): walls as axial members from
   storey to storey, each storey's floor panels with their plate modes acting back on the walls
   and, through them, on the foundation (inertial interaction);
3. **the room** (:mod:`._noise`): ground-borne noise from the floor's mean-square velocity by the
   diffuse-field formula, A-weighted.

:func:`building_transfer` gives the ratios of the foundation's, each storey's wall's and each
floor centre's vertical velocity to the free-field vertical velocity at the foundation's edge
nearest the track (``distance`` from the track's centre line); :func:`foundation_stiffness`
the stiffness of a rigid circle or square alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...base.memo import memoize
from ...base.numerics import NUMERICS, Numerics
from ...base.validate import ArgumentError, as_frequencies, check_choice, check_positive
from ._floors import FloorModes, floor_modes
from ._footing import Lattice, lattice_solution, regular_table, ring_stiffness, surface_medium
from ._foundation import (
    FootingTable,
    footing_table,
    kinematic_factor,
)
from ._noise import a_weighted_total, a_weighting, level_offset, radiation_efficiency, room_level
from ._parts import Building, Floor, Foundation, Plan, Walls
from ._structure import node_displacements

__all__ = [
    "Building",
    "BuildingTransfer",
    "Floor",
    "FloorModes",
    "FootingTable",
    "Foundation",
    "Plan",
    "Walls",
    "a_weighted_total",
    "a_weighting",
    "building_transfer",
    "floor_modes",
    "footing_table",
    "foundation_stiffness",
    "level_offset",
    "radiation_efficiency",
    "room_level",
]

#: Cells per half-width of :func:`foundation_stiffness`'s square (16 × 16 per quarter).
SQUARE_CELLS = 16


@dataclass(frozen=True, kw_only=True)
class BuildingTransfer:
    """Ratios of the building's vertical velocities to the free field, complex, 1.

    Attributes
    ----------
    frequencies : ndarray
        Hz, (n_f,).
    foundation : ndarray
        Foundation / free field at the foundation's edge nearest the track, (n_f,).
    wall : ndarray
        The walls at each storey's floor supports / free field, (n_storeys, n_f); row k − 1 is
        storey k.
    floor : ndarray
        Each storey's floor centre / free field, (n_storeys, n_f).
    floor_mean_square : ndarray
        Each storey's floor spatial mean-square velocity / |free field|², real, (n_storeys, n_f)
        (what radiates into the room).
    soil_stiffness : ndarray
        The foundation's dynamic stiffness on the soil K_s, N/m, (n_f,).
    input_motion : ndarray
        The massless foundation's motion (kinematic interaction) / free field, (n_f,).
    """

    frequencies: np.ndarray
    foundation: np.ndarray
    wall: np.ndarray
    floor: np.ndarray
    floor_mean_square: np.ndarray
    soil_stiffness: np.ndarray
    input_motion: np.ndarray


def _check_soil(soil: object) -> object:
    if not hasattr(soil, "point_load_transfer"):
        raise ArgumentError(
            f"soil must be a railvib soil (HalfSpace or LayeredSoil), got {type(soil).__name__}",
            argument="soil",
            value=soil,
        )
    return soil


def building_transfer(
    building: Building, soil: object, frequencies: object, *, distance: float
) -> BuildingTransfer:
    """The building's response to the free field of a train, per frequency.

    Parameters
    ----------
    building : Building
        The building (``railvib.load_building``).
    soil : HalfSpace or LayeredSoil
        The soil the building stands on (the prediction's soil).
    frequencies : array_like
        Frequencies, Hz, > 0.
    distance : float
        From the track's centre line to the foundation's edge nearest the track, m, > 0.

    Returns
    -------
    BuildingTransfer
    """
    if not isinstance(building, Building):
        raise ArgumentError(
            f"building must be a Building, got {type(building).__name__}",
            argument="building",
            value=building,
        )
    f = as_frequencies(frequencies, "frequencies", allow_zero=False)
    distance = check_positive("distance", distance, unit="m")
    return _building_transfer(building, _check_soil(soil), np.atleast_1d(f), distance)


def _building_transfer(
    building: Building,
    soil: object,
    f: np.ndarray,
    distance: float,
    numerics: Numerics = NUMERICS,
) -> BuildingTransfer:
    """:func:`building_transfer` of checked arguments (the engine's kernel) with the footing
    settings of ``numerics`` (the case's): the response to a unit input motion (cached per
    building, soil, frequencies and settings) times the input motion at ``distance``, the only
    part that depends on it."""
    response = unit_response(building, soil, np.asarray(f, dtype=float), numerics)
    motion = kinematic_factor(
        response.weights, response.column_width, response.wavenumber, distance
    )
    return BuildingTransfer(
        frequencies=response.frequencies,
        foundation=motion * response.nodes[:, 0],
        wall=motion * response.nodes[:, 1:].T,
        floor=motion * response.floor,
        floor_mean_square=np.abs(motion) ** 2 * response.floor_mean_square,
        soil_stiffness=response.stiffness,
        input_motion=motion,
    )


@dataclass(frozen=True, kw_only=True)
class UnitResponse:
    """The building on the soil per unit input motion (u_kin = 1), at frequencies (Hz):
    the footing's stiffness and weights interpolated, the surface wave's complex wavenumber,
    the nodes' displacements (n_f, n + 1), the floor centres' (n_storeys, n_f) and their mean
    squares."""

    frequencies: np.ndarray
    stiffness: np.ndarray
    weights: np.ndarray
    column_width: float
    wavenumber: np.ndarray
    nodes: np.ndarray
    floor: np.ndarray
    floor_mean_square: np.ndarray


@memoize
def unit_response(
    building: Building, soil: object, f: np.ndarray, numerics: Numerics = NUMERICS
) -> UnitResponse:
    """:class:`UnitResponse` of ``building`` on ``soil`` (the chain is linear in the input
    motion, so every distance scales it by its own u_kin), its footing solved with the
    settings of ``numerics``."""
    omega = 2.0 * np.pi * f
    table = footing_table(building.plan, building.foundation, soil, numerics)
    stiffness, weights, slowness = table.interpolate(f)
    wavenumber = omega * slowness * (1.0 - 1.0j * surface_medium(soil).damping)
    foundation = building.foundation
    mass = foundation.density * foundation.thickness * table.area
    nodes = node_displacements(building, omega, stiffness, np.ones(f.size), mass)
    wall = nodes[:, 1:].T
    modes = [floor_modes(floor) for floor in building.floors]
    floor = np.array([wall[k] * m.centre_ratio(omega) for k, m in enumerate(modes)])
    mean_square = np.array(
        [np.abs(wall[k]) ** 2 * m.mean_square_ratio(omega) for k, m in enumerate(modes)]
    )
    for array in (stiffness, weights, wavenumber, nodes, floor, mean_square):
        array.setflags(write=False)
    return UnitResponse(
        frequencies=f,
        stiffness=stiffness,
        weights=weights,
        column_width=table.column_width,
        wavenumber=wavenumber,
        nodes=nodes,
        floor=floor,
        floor_mean_square=mean_square,
    )


def foundation_stiffness(soil: object, frequencies: object, *, shape: str, size: float):
    """Vertical dynamic stiffness of a rigid footing at the surface of ``soil``, N/m.

    The mixed boundary problem under a uniform displacement solved with the soil's own
    point-load transfer (:mod:`railvib.physics.building._footing`).

    Parameters
    ----------
    soil : HalfSpace or LayeredSoil
    frequencies : array_like
        Hz, > 0.
    shape : {"circle", "square"}
        A circle of radius ``size`` (24 graded rings) or a square of half-width ``size``
        (16 × 16 cells per quarter).
    size : float
        Radius or half-width, m, > 0.

    Returns
    -------
    ndarray of complex
        K(ω), the shape of ``frequencies``.
    """
    f = as_frequencies(frequencies, "frequencies", allow_zero=False)
    check_choice("shape", shape, ("circle", "square"))
    size = check_positive("size", size, unit="m")
    soil = _check_soil(soil)
    flat = np.atleast_1d(f).ravel()
    if shape == "circle":
        return ring_stiffness(soil, flat, size).reshape(f.shape)
    i, j = np.meshgrid(np.arange(SQUARE_CELLS), np.arange(SQUARE_CELLS), indexing="ij")
    lattice = Lattice(size / SQUARE_CELLS, i.ravel(), j.ravel())
    table = regular_table(soil, flat, 2.0 * np.sqrt(2.0) * size + lattice.h)
    solution = lattice_solution(soil, lattice, table, np.arange(flat.size))
    return solution.stiffness.reshape(f.shape)
