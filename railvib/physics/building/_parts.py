"""The parts of a building: plan, foundation, walls, floors (frozen, keyword-only, SI units).

A building stands on the ground surface (no basement: embedded foundations are out of scope).
Its plan is a rectangle of ``length`` along the track and ``depth`` across it, with walls on
``walls_along`` lines parallel to the track and ``walls_across`` lines across it, evenly spaced
and including the outer walls. The walls stand on strip footings under every wall line, or on a
raft over the whole plan. Storey k = 1 … n is the k-th suspended floor above the foundation
with the walls below it; a ground slab on the soil is not a storey.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...base.validate import (
    ArgumentError,
    check_choice,
    check_int,
    check_non_negative,
    check_positive,
    check_range,
)

__all__ = ["Building", "Floor", "Foundation", "Plan", "Walls"]

#: Supports of a plate floor along its four edges.
SUPPORTS = ("simply_supported", "clamped")
#: Largest plan dimension and storey count accepted (a building beyond them is not a house on
#: a surface foundation; the footing problem's size grows with the plan's area).
MAX_PLAN = 100.0
MAX_STOREYS = 30


def _check_damping_ratio(name: str, value: object) -> float:
    return check_range(name, value, 0.0, 1.0, high_open=True)


@dataclass(frozen=True, kw_only=True)
class Plan:
    """The building's plan and wall lines.

    Parameters
    ----------
    length : float
        Extent along the track (between the outer walls' centre lines), m, in (0, 100].
    depth : float
        Extent across the track (between the outer walls' centre lines), m, in (0, 100].
    walls_along : int
        Wall lines parallel to the track, evenly spaced over ``depth``, outer walls included,
        in [2, 20].
    walls_across : int
        Wall lines across the track, evenly spaced over ``length``, in [2, 20].
    """

    length: float
    depth: float
    walls_along: int = 2
    walls_across: int = 2

    def __post_init__(self) -> None:
        check_range("length", self.length, 0.0, MAX_PLAN, unit="m", low_open=True)
        check_range("depth", self.depth, 0.0, MAX_PLAN, unit="m", low_open=True)
        check_int("walls_along", self.walls_along, 2, 20)
        check_int("walls_across", self.walls_across, 2, 20)

    @property
    def area(self) -> float:
        """Floor area of a storey, m²."""
        return self.length * self.depth

    @property
    def wall_length(self) -> float:
        """Total length of the wall lines, m (crossings counted once per line)."""
        return self.walls_along * self.length + self.walls_across * self.depth


@dataclass(frozen=True, kw_only=True)
class Foundation:
    """The foundation: strip footings under the wall lines, or a raft under the whole plan.

    Parameters
    ----------
    kind : {"strip", "raft"}
        Strip footings (``footing_width`` wide, centred on every wall line) or a raft (the
        plan plus ``footing_width``/2 beyond the outer walls' centre lines all round).
    footing_width : float
        Width of the strip footings, or the raft's projection beyond the outer centre lines
        times two, m, in (0, 5].
    thickness : float
        Depth of the footings or the raft's thickness, m, in (0, 3]: with ``density`` the
        foundation's mass (it moves rigidly).
    density : float
        Density of the foundation, kg/m³ (reinforced concrete 2400).
    """

    kind: str
    footing_width: float
    thickness: float
    density: float = 2400.0

    def __post_init__(self) -> None:
        check_choice("kind", self.kind, ("strip", "raft"))
        check_range("footing_width", self.footing_width, 0.0, 5.0, unit="m", low_open=True)
        check_range("thickness", self.thickness, 0.0, 3.0, unit="m", low_open=True)
        check_positive("density", self.density, unit="kg/m^3")


@dataclass(frozen=True, kw_only=True)
class Walls:
    """The load-bearing walls (or columns) from storey to storey, as axial members.

    Parameters
    ----------
    cross_section : float
        Load-bearing cross-section per metre of wall line, m²/m (a solid wall: its thickness
        times the solid fraction after openings; columns: their area over their spacing),
        in (0, 2].
    youngs_modulus : float
        Young's modulus E of the wall material, Pa, > 0.
    density : float
        Density ρ of the wall material, kg/m³, > 0 (wave speed c = √(E/ρ)).
    loss_factor : float
        Loss factor η of the material, 1, in [0, 1) (E* = E(1 + iη)).
    storey_height : float
        Height from floor to floor, m, in (0, 10].
    """

    cross_section: float
    youngs_modulus: float
    density: float
    loss_factor: float = 0.02
    storey_height: float = 2.8

    def __post_init__(self) -> None:
        check_range("cross_section", self.cross_section, 0.0, 2.0, unit="m^2/m", low_open=True)
        check_positive("youngs_modulus", self.youngs_modulus, unit="Pa")
        check_positive("density", self.density, unit="kg/m^3")
        check_range("loss_factor", self.loss_factor, 0.0, 1.0, high_open=True)
        check_range("storey_height", self.storey_height, 0.0, 10.0, unit="m", low_open=True)

    @property
    def wave_speed(self) -> float:
        """c = √(E/ρ), m/s."""
        return math.sqrt(self.youngs_modulus / self.density)


@dataclass(frozen=True, kw_only=True)
class Floor:
    """A floor panel: a plate with its modes, or a measured single mode.

    A plate floor gives ``thickness``, ``youngs_modulus``, ``density`` (and ``poisson_ratio``,
    ``support``); a measured floor gives ``natural_frequency`` and ``modal_mass`` instead.
    Both give ``span_x``, ``span_y`` (the panel, also the room's floor) and ``damping_ratio``.

    Parameters
    ----------
    span_x, span_y : float
        The panel's spans between its supports, m, in (0, 30].
    damping_ratio : float
        Modal (viscous) damping ratio ζ of every mode, 1, in [0, 1).
    thickness : float, optional
        Plate thickness h, m, in (0, 2] (a joisted timber floor: the equivalent plate's).
    youngs_modulus : float, optional
        E of the plate, Pa, > 0.
    density : float, optional
        ρ of the plate, kg/m³, > 0.
    poisson_ratio : float
        ν of the plate, 1, in [0, 0.5).
    support : {"simply_supported", "clamped"}
        The edges' support.
    added_mass : float
        Mass per area carried but not stiffening (screed, furniture), kg/m², ≥ 0.
    natural_frequency : float, optional
        A measured floor's fundamental frequency, Hz, in (0, 1000].
    modal_mass : float, optional
        A measured floor's modal mass (centre normalised), kg, > 0.
    surface_mass : float, optional
        A measured floor's mass per area, kg/m² (default: 4 × modal_mass / area, the ratio of
        a simply supported panel's fundamental mode).
    """

    span_x: float
    span_y: float
    damping_ratio: float
    thickness: float | None = None
    youngs_modulus: float | None = None
    density: float | None = None
    poisson_ratio: float = 0.2
    support: str = "simply_supported"
    added_mass: float = 0.0
    natural_frequency: float | None = None
    modal_mass: float | None = None
    surface_mass: float | None = None

    def __post_init__(self) -> None:
        check_range("span_x", self.span_x, 0.0, 30.0, unit="m", low_open=True)
        check_range("span_y", self.span_y, 0.0, 30.0, unit="m", low_open=True)
        _check_damping_ratio("damping_ratio", self.damping_ratio)
        check_range("poisson_ratio", self.poisson_ratio, 0.0, 0.5, high_open=True)
        check_choice("support", self.support, SUPPORTS)
        check_non_negative("added_mass", self.added_mass, unit="kg/m^2")
        plate = ("thickness", "youngs_modulus", "density")
        measured = ("natural_frequency", "modal_mass")
        given = [name for name in plate + measured if getattr(self, name) is not None]
        if self.measured:
            self._check_measured(given, plate)
        elif set(plate) <= set(given):
            check_range("thickness", self.thickness, 0.0, 2.0, unit="m", low_open=True)
            check_positive("youngs_modulus", self.youngs_modulus, unit="Pa")
            check_positive("density", self.density, unit="kg/m^3")
            if self.surface_mass is not None:
                raise ArgumentError(
                    "surface_mass is for a measured floor; a plate's follows from "
                    "thickness, density and added_mass",
                    argument="surface_mass",
                    value=self.surface_mass,
                )
        else:
            missing = [name for name in plate if name not in given]
            raise ArgumentError(
                f"a floor needs {', '.join(missing)} (a plate) or natural_frequency and "
                "modal_mass (a measured floor)",
                argument=missing[0],
                value=None,
            )

    def _check_measured(self, given: list[str], plate: tuple[str, ...]) -> None:
        mixed = [name for name in plate if name in given]
        if mixed:
            raise ArgumentError(
                f"{mixed[0]} cannot be given with natural_frequency and modal_mass: a floor "
                "is a plate or a measured mode",
                argument=mixed[0],
                value=getattr(self, mixed[0]),
            )
        check_range(
            "natural_frequency", self.natural_frequency, 0.0, 1000.0, unit="Hz", low_open=True
        )
        check_positive("modal_mass", self.modal_mass, unit="kg")
        if self.surface_mass is not None:
            check_positive("surface_mass", self.surface_mass, unit="kg/m^2")

    @property
    def measured(self) -> bool:
        """True for a measured single-mode floor."""
        return self.natural_frequency is not None or self.modal_mass is not None

    @property
    def area(self) -> float:
        """The panel's area, m²."""
        return self.span_x * self.span_y

    @property
    def mass_per_area(self) -> float:
        """μ, kg/m²: ρh + added mass (plate) or the measured floor's surface mass."""
        if self.measured:
            if self.surface_mass is not None:
                return self.surface_mass
            return 4.0 * self.modal_mass / self.area
        return self.density * self.thickness + self.added_mass

    @property
    def bending_stiffness(self) -> float | None:
        """B = E h³ / (12 (1 − ν²)), N·m (None for a measured floor)."""
        if self.measured:
            return None
        return self.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson_ratio**2))


@dataclass(frozen=True, kw_only=True)
class Building:
    """A building on a surface foundation.

    Parameters
    ----------
    plan : Plan
        Plan and wall lines.
    foundation : Foundation
        Strip footings or raft.
    walls : Walls
        The walls from storey to storey (the same on every storey).
    floors : tuple of Floor
        The floor of storey k = 1 … n at index k − 1 (at least one, at most 30).
    reverberation_time : float
        T of the rooms, s, in (0, 10] (Sabine absorption A = 0.161 V/T), default 0.5 s.
    name : str
        The model's name (the file name without ``.toml``), for messages and labels.
    """

    plan: Plan
    foundation: Foundation
    walls: Walls
    floors: tuple[Floor, ...]
    reverberation_time: float = 0.5
    name: str = ""

    def __post_init__(self) -> None:
        for attribute, kind in (("plan", Plan), ("foundation", Foundation), ("walls", Walls)):
            if not isinstance(getattr(self, attribute), kind):
                raise ArgumentError(
                    f"{attribute} must be a {kind.__name__}, got "
                    f"{type(getattr(self, attribute)).__name__}",
                    argument=attribute,
                    value=getattr(self, attribute),
                )
        floors = tuple(self.floors) if not isinstance(self.floors, Floor) else (self.floors,)
        if not 1 <= len(floors) <= MAX_STOREYS or not all(isinstance(f, Floor) for f in floors):
            raise ArgumentError(
                f"floors must be 1 to {MAX_STOREYS} Floor objects (one per storey), got "
                f"{self.floors!r}",
                argument="floors",
                value=self.floors,
            )
        object.__setattr__(self, "floors", floors)
        check_range(
            "reverberation_time", self.reverberation_time, 0.0, 10.0, unit="s", low_open=True
        )

    @property
    def storeys(self) -> int:
        """Number of storeys (suspended floors)."""
        return len(self.floors)

    @property
    def label(self) -> str:
        return self.name or "the building"

    def check_storey(self, storey: object, name: str = "storey") -> int:
        """``storey`` as an int in [1, storeys]; :class:`ArgumentError` naming the building."""
        if isinstance(storey, bool) or not isinstance(storey, int):
            check_int(name, storey, 1, self.storeys)
        if not 1 <= storey <= self.storeys:
            allowed = f"[1, {self.storeys}]"
            raise ArgumentError(
                f"{name} must be an integer in {allowed} ({self.label} has {self.storeys} "
                f"storeys), got {storey}",
                argument=name,
                value=storey,
                allowed=allowed,
            )
        return int(storey)
