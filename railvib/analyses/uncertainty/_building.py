"""A building in an uncertainty spec: the building and storey, and the inputs that vary it.

A spec with ``building = "NAME"`` (a name in ``models/buildings`` or a building file beside the
spec) and ``storey = K`` judges every verdict on that storey's floor; its ``[vary]`` table may
then also sample

- ``floor_natural_frequency`` (Hz): the fundamental of a measured floor (``natural_frequency``);
- ``floor_thickness`` (m): the thickness of a plate floor (its frequency follows, ∝ h for a
  plate without added mass);
- ``floor_damping_ratio`` (1): every mode's damping ratio;
- ``foundation_width`` (m): the strip footings' width (a raft's projection beyond the outer
  walls, times two);

each applied to every storey's floor. A value outside its part's range (a damping ratio of 1,
a negative width) is refused through the part's own check, naming the input.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ...base.validate import ArgumentError
from ...engine.building import resolve_building
from ...physics.building import Building

__all__ = ["BUILDING_INPUTS", "applicable", "building_with", "read_building"]

#: The inputs of a building: name -> unit.
BUILDING_INPUTS = {
    "floor_natural_frequency": "Hz",
    "floor_thickness": "m",
    "floor_damping_ratio": "1",
    "foundation_width": "m",
}
#: The part's field each input replaces.
_FLOOR_FIELDS = {
    "floor_natural_frequency": "natural_frequency",
    "floor_thickness": "thickness",
    "floor_damping_ratio": "damping_ratio",
}


def read_building(data: dict, where: str, path) -> tuple[Building | None, int]:
    """The spec's ``building`` (a file relative to the spec's folder) and ``storey``."""
    name = data.get("building")
    storey = data.get("storey", 1)
    if name is None:
        if "storey" in data:
            raise ValueError(f'{where}: storey: needs a building (building = "NAME")')
        return None, 1
    if not isinstance(name, str) or not name:
        raise ValueError(f"{where}: building: must name a building, got {name!r}")
    if path is not None and name.endswith(".toml") and not Path(name).is_absolute():
        name = str(Path(path).parent / name)
    try:
        return resolve_building(name, storey)
    except ValueError as error:
        key = "storey" if getattr(error, "argument", "") == "storey" else "building"
        raise ValueError(f"{where}: {key}: {error}") from None


def applicable(name: str, building: Building | None) -> str | None:
    """Why the input ``name`` does not apply to ``building`` (None: it applies)."""
    if building is None:
        return 'needs a building in the spec (building = "NAME")'
    floors = building.floors
    if name == "floor_natural_frequency" and not all(floor.measured for floor in floors):
        return (
            "applies to measured floors (natural_frequency); this building's are plates: "
            "vary floor_thickness"
        )
    if name == "floor_thickness" and any(floor.measured for floor in floors):
        return (
            "applies to plate floors; this building has measured floors: vary "
            "floor_natural_frequency"
        )
    return None


def building_with(building: Building, values: dict) -> Building:
    """``building`` with the sampled inputs of ``values`` applied (the others ignored)."""
    floor_changes = {
        field: float(values[name]) for name, field in _FLOOR_FIELDS.items() if name in values
    }
    changed = building
    try:
        if floor_changes:
            floors = tuple(dataclasses.replace(f, **floor_changes) for f in building.floors)
            changed = dataclasses.replace(changed, floors=floors)
        if "foundation_width" in values:
            foundation = dataclasses.replace(
                building.foundation, footing_width=float(values["foundation_width"])
            )
            changed = dataclasses.replace(changed, foundation=foundation)
    except ArgumentError as error:
        name = next(
            (
                n
                for n, f in (*_FLOOR_FIELDS.items(), ("foundation_width", "footing_width"))
                if f == error.argument
            ),
            error.argument,
        )
        raise ArgumentError(
            f"{name}: {error}", argument=name, value=error.value, allowed=error.allowed
        ) from None
    return changed
