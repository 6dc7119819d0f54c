"""Building model files: ``models/buildings/<name>.toml`` (or a file's path) → Building.

The format (every value SI; ``models/README.md`` documents it with the shipped buildings)::

    description = "one line"
    storeys = 2                    # suspended floors above the foundation, [1, 30]
    reverberation_time = 0.5       # s, the rooms' (optional, default 0.5)

    [plan]                         # Plan: length, depth, walls_along, walls_across
    [foundation]                   # Foundation: kind, footing_width, thickness, density
    [walls]                        # Walls: cross_section, youngs_modulus, density, ...
    [floor]                        # Floor of every storey: a plate or a measured mode

    [[storey]]                     # optional: storey ``number`` overrides keys of [floor]
    number = 2
    thickness = 0.16

An override that gives ``natural_frequency``/``modal_mass`` replaces the plate's keys of
``[floor]`` (and the other way round). Every key is checked: an unknown key, a value outside
its range, a storey number beyond ``storeys`` are refused naming the file, the key, the value
and the range, as the classes of :mod:`railvib.physics.building` refuse them.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..base.memo import memoize
from ..base.tables import _arguments, _call, _check_keys, _description, _display, _require
from ..base.validate import check_int
from ..physics.building import Building, Floor, Foundation, Plan, Walls
from ..physics.building._parts import MAX_STOREYS
from .models import _model_path, _parse

__all__ = ["building_path", "load_building"]

_PLATE_KEYS = ("thickness", "youngs_modulus", "density", "poisson_ratio", "support", "added_mass")
_MEASURED_KEYS = ("natural_frequency", "modal_mass", "surface_mass")
_TOP_KEYS = (
    "description",
    "storeys",
    "reverberation_time",
    "plan",
    "foundation",
    "walls",
    "floor",
    "storey",
)


def building_path(name: str | os.PathLike) -> Path:
    """The file of building ``name``: a path (a ``pathlib.Path``, or a string ending in
    ``.toml`` or holding a folder separator) or a name in ``models/buildings``."""
    if isinstance(name, os.PathLike) or (
        isinstance(name, str) and (name.endswith(".toml") or "/" in name or os.sep in name)
    ):
        path = Path(name)
        if not path.is_file():
            raise ValueError(f"building file {str(path)!r} does not exist")
        return path
    return _model_path("buildings", name)


def load_building(name: str | os.PathLike) -> Building:
    """Load the building ``models/buildings/<name>.toml``, or a building file by its path.

    Parameters
    ----------
    name : str or os.PathLike
        A name in ``models/buildings`` (``railvib.list_models()["buildings"]``), or a path.

    Returns
    -------
    Building

    Raises
    ------
    ValueError
        For an unknown name (the available ones listed) or a bad file (file, key, value and
        range named).
    """
    path = building_path(name)
    data = path.read_bytes()
    return _parsed_building(str(path.resolve()), data)


@memoize
def _parsed_building(path: str, data: bytes) -> Building:
    """The building of a file's ``data`` (memoised by path and contents: a changed file is
    read again)."""
    return _building(_parse(data, Path(path)), Path(path))


def _part(kind: type, data: dict, key: str, path: Path) -> object:
    table = _require(data, key, "", path, dict)
    arguments = _arguments(kind, table, path, f"{key}.")
    return _call(kind, arguments, path, f"{key}.", blame=arguments)


def _storey_floors(data: dict, path: Path, storeys: int) -> tuple[Floor, ...]:
    base = _require(data, "floor", "", path, dict)
    tables = [dict(base) for _ in range(storeys)]
    wheres = ["floor."] * storeys
    for index, entry in enumerate(data.get("storey", [])):
        where = f"storey[{index}]."
        if not isinstance(entry, dict):
            raise ValueError(f"{_display(path)}: storey[{index}]: must be a table")
        number = _require(entry, "number", where, path, int)
        try:
            check_int("number", number, 1, storeys)
        except ValueError:
            raise ValueError(
                f"{_display(path)}: {where}number: must be an integer in [1, {storeys}] (the "
                f"building has storeys = {storeys}), got {number}"
            ) from None
        overrides = {key: value for key, value in entry.items() if key != "number"}
        replaced = _MEASURED_KEYS if set(overrides) & set(_PLATE_KEYS) else ()
        if set(overrides) & {"natural_frequency", "modal_mass"}:
            replaced = _PLATE_KEYS
        merged = {k: v for k, v in tables[number - 1].items() if k not in replaced}
        tables[number - 1] = {**merged, **overrides}
        wheres[number - 1] = where
    floors = []
    for table, where in zip(tables, wheres, strict=True):
        arguments = _arguments(Floor, table, path, where)
        floors.append(_call(Floor, arguments, path, where, blame=arguments))
    return tuple(floors)


def _building(data: dict, path: Path) -> Building:
    _description(data, path)
    _check_keys(data, _TOP_KEYS, "", path)
    storeys = _require(data, "storeys", "", path, int)
    if isinstance(storeys, bool) or not 1 <= storeys <= MAX_STOREYS:
        raise ValueError(
            f"{_display(path)}: storeys: must be an integer in [1, {MAX_STOREYS}], got {storeys}"
        )
    if not isinstance(data.get("storey", []), list):
        raise ValueError(f"{_display(path)}: storey: must be an array of tables ([[storey]])")
    arguments = {
        "plan": _part(Plan, data, "plan", path),
        "foundation": _part(Foundation, data, "foundation", path),
        "walls": _part(Walls, data, "walls", path),
        "floors": _storey_floors(data, path, storeys),
        "name": path.stem,
    }
    if "reverberation_time" in data:
        arguments["reverberation_time"] = data["reverberation_time"]
    return _call(Building, arguments, path, "", blame=["reverberation_time"])
