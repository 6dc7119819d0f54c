"""Named parameter sets in ``models/``: tracks, soils, vehicles and scenarios, loaded by name.

The sets are plain TOML files (read with :mod:`tomllib`), one per set, in four folders::

    models/tracks/<name>.toml      a track factory and its keyword overrides
    models/soils/<name>.toml       a half-space, optionally under layers
    models/vehicles/<name>.toml    the parameters of a Vehicle
    models/scenarios/<name>.toml   track + soil + vehicle by name, irregularities, excitation
                                   points, speeds and distances

``models/README.md`` documents the format and every set. All values are SI (m, s, kg, N).

Where ``models/`` is found (:func:`models_directory`): the directory named by the environment
variable ``RAILVIB_MODELS`` if it is set; else the ``models/`` folder beside the ``railvib``
package directory (the source tree, and the FMU, which bundles ``railvib/`` and ``models/`` side
by side); else ``<sys.prefix>/share/railvib/models`` (an installed wheel).

Every problem with a file is a :class:`ValueError` whose message names the file, the key and the
problem, e.g. ``models/soils/site_w.toml: layers[0].shear_wave_velocity: must lie in (0, inf)
m/s, got -270.0``. Values are checked by the classes they build (Track, HalfSpace, Vehicle, ...),
so a file is refused for exactly the reasons a call in Python would be.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import math
import os
import re
import sys
import tomllib
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from ..base.memo import CACHE
from ..base.tables import (
    _arguments,
    _call,
    _check_keys,
    _convert,
    _description,
    _display,
    _require,
    _toml_type,
)
from ..base.validate import ArgumentError, as_real_array, shown
from ..physics.irregularity import IrregularitySpectra
from ..physics.pulses import ExcitationPoints
from ..physics.soil import HalfSpace, Layer, LayeredSoil
from ..physics.track import Track, TrackExcitation, ballast_track, single_beam_track
from ..physics.track_types import floating_slab_track, slab_track
from ..physics.vehicle import Vehicle
from .scenario_tables import load_scenario_tables

__all__ = [
    "ENVIRONMENT_VARIABLE",
    "KINDS",
    "LISTED_KINDS",
    "TRACK_FACTORIES",
    "Scenario",
    "list_models",
    "load_scenario",
    "model_names",
    "load_soil",
    "load_track",
    "load_vehicle",
    "models_directory",
    "track_path",
    "using_models",
]

#: Environment variable that, when set, names the models directory.
ENVIRONMENT_VARIABLE = "RAILVIB_MODELS"

#: The model kinds, each a sub-folder of the models directory.
KINDS = ("tracks", "soils", "vehicles", "scenarios", "buildings")
#: Every folder of the models directory that :func:`list_models` lists: the model kinds, the
#: standards' criteria (``railvib.analyses.assess``) and the roughness spectra
#: (``unevenness``); ``tables/`` (generated soil tables) is not a set of models.
LISTED_KINDS = (*KINDS, "criteria", "roughness")

#: Track factories a track file may name in ``factory``.
TRACK_FACTORIES: dict[str, Callable[..., Track]] = {
    "ballast_track": ballast_track,
    "single_beam_track": single_beam_track,
    "slab_track": slab_track,
    "floating_slab_track": floating_slab_track,
}
#: The keys of a track file besides its factory's parameters.
_TRACK_KEYS = ("description", "factory", "excitation")

_SINGULAR = {
    "tracks": "track",
    "soils": "soil",
    "vehicles": "vehicle",
    "scenarios": "scenario",
    "buildings": "building",
}
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*\Z")


# ----------------------------------------------------------------------------------------------
# Scenario
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A complete prediction case: track, soil, train, irregularities, speeds and distances.

    Parameters
    ----------
    name : str
        Name of the scenario (the file name without ``.toml``).
    description : str
        One-line description.
    track : Track
        The track (rail at the top, on the soil at the bottom).
    soil : HalfSpace or LayeredSoil
        The soil under the track and between track and receivers.
    vehicle : Vehicle
        The train: wheelset mass, axle load and axle layout.
    irregularities : IrregularitySpectra
        Irregularity spectra of the dynamic loads (formula 26); its ``sleeper_spacing`` (m) must
        equal the track's sleeper distance.
    points : ExcitationPoints
        Discrete excitation points of the static loads; their ``spacing`` (m) must equal the
        track's sleeper distance (one point, with its own random support, per sleeper).
    speeds : sequence of float
        Train speeds v_T, m/s, each in (0, inf); at least one.
    distances : sequence of float
        Distances x of the receivers from the track, m, each in (0, inf); at least one.
    source : pathlib.Path or None
        The file the scenario was read from (None if built in Python).
    """

    name: str
    description: str
    track: Track
    soil: HalfSpace | LayeredSoil
    vehicle: Vehicle
    irregularities: IrregularitySpectra
    points: ExcitationPoints
    speeds: tuple[float, ...]
    distances: tuple[float, ...]
    source: Path | None = None

    def __post_init__(self) -> None:
        for field_name, kind in (
            ("name", str),
            ("description", str),
            ("track", Track),
            ("soil", HalfSpace | LayeredSoil),
            ("vehicle", Vehicle),
            ("irregularities", IrregularitySpectra),
            ("points", ExcitationPoints),
        ):
            value = getattr(self, field_name)
            if not isinstance(value, kind):
                raise ArgumentError(
                    f"{field_name} must be {_kind_name(kind)}, got {type(value).__name__}",
                    argument=field_name,
                    value=value,
                    allowed=_kind_name(kind),
                )
        for field_name in ("speeds", "distances"):
            unit = "m/s" if field_name == "speeds" else "m"
            values = as_real_array(
                field_name, getattr(self, field_name), unit=unit, low=0.0, low_open=True
            )
            if values.ndim != 1:
                raise ArgumentError(
                    f"{field_name} must be a one-dimensional sequence ({unit})",
                    argument=field_name,
                    value=getattr(self, field_name),
                )
            object.__setattr__(self, field_name, tuple(float(value) for value in values))
        spacing = self.track.sleeper_spacing
        for field_name, value in (
            ("irregularities.sleeper_spacing", self.irregularities.sleeper_spacing),
            ("points.spacing", self.points.spacing),
        ):
            if not math.isclose(value, spacing, rel_tol=1e-9):
                raise ArgumentError(
                    f"{field_name} must equal the track's sleeper distance "
                    f"sleeper_spacing = {shown(spacing)} m, got {shown(value)} m",
                    argument=field_name,
                    value=value,
                    allowed=f"{shown(spacing)} m",
                )
        if self.source is not None:
            object.__setattr__(self, "source", Path(self.source))


def _kind_name(kind: object) -> str:
    if isinstance(kind, types.UnionType):
        return " or ".join(arg.__name__ for arg in typing.get_args(kind))
    return "a str" if kind is str else kind.__name__


# ----------------------------------------------------------------------------------------------
# Finding and listing the models
# ----------------------------------------------------------------------------------------------


def models_directory() -> Path:
    """The directory that holds the model files.

    Returns
    -------
    pathlib.Path
        The directory chosen by :func:`using_models`, if any; else ``$RAILVIB_MODELS`` if
        that variable is set and not empty; else ``models/`` beside the
        ``railvib`` package directory; else ``<sys.prefix>/share/railvib/models``.

    Raises
    ------
    FileNotFoundError
        If ``RAILVIB_MODELS`` names no directory, or if no models directory is found.
    """
    chosen = _CHOSEN_DIRECTORY.get()
    if chosen is not None:
        return chosen
    configured = os.environ.get(ENVIRONMENT_VARIABLE, "")
    if configured:
        path = Path(configured).expanduser()
        if not path.is_dir():
            raise FileNotFoundError(
                f"{ENVIRONMENT_VARIABLE}={configured!r} does not name a directory"
            )
        return path.resolve()
    candidates = (
        Path(__file__).resolve().parents[2] / "models",
        Path(sys.prefix) / "share" / "railvib" / "models",
    )
    for candidate in candidates:
        # A folder named models/ beside the package could belong to something else (in
        # site-packages); railvib's has at least its tracks and scenarios.
        if (candidate / "tracks").is_dir() and (candidate / "scenarios").is_dir():
            return candidate
    raise FileNotFoundError(
        "no railvib models directory found; looked in "
        + ", ".join(str(candidate) for candidate in candidates)
        + f"; set {ENVIRONMENT_VARIABLE} to the directory that holds tracks/, soils/, "
        "vehicles/ and scenarios/"
    )


_CHOSEN_DIRECTORY: contextvars.ContextVar[Path | None] = contextvars.ContextVar(
    "railvib_models_directory", default=None
)


@contextlib.contextmanager
def using_models(directory: str | os.PathLike | None):
    """Within the ``with`` block, :func:`models_directory` is ``directory`` (None: unchanged).

    For a caller that carries its own models, such as the FMU (its ``resources/models``): the
    choice holds for the current thread (a context variable) and ends with the block.

    Raises
    ------
    FileNotFoundError
        If ``directory`` is not None and names no directory.
    """
    if directory is None:
        yield
        return
    path = Path(directory).expanduser()
    if not path.is_dir():
        raise FileNotFoundError(f"models directory {str(path)!r} does not name a directory")
    token = _CHOSEN_DIRECTORY.set(path.resolve())
    try:
        yield
    finally:
        _CHOSEN_DIRECTORY.reset(token)


def list_models() -> dict[str, dict[str, str]]:
    """Every model set with its one-line description.

    Returns
    -------
    dict
        ``{kind: {name: description}}`` for the kinds ``tracks``, ``soils``, ``vehicles``,
        ``scenarios``, ``buildings``, ``criteria`` and ``roughness`` (:data:`LISTED_KINDS`, in
        that order), names sorted; a kind without a folder maps to ``{}``.

    Raises
    ------
    ValueError
        If a file is not valid TOML or has no one-line ``description``.
    """
    directory = models_directory()
    listing: dict[str, dict[str, str]] = {}
    for kind in LISTED_KINDS:
        listing[kind] = {}
        for name in model_names(kind, directory):
            path = directory / kind / f"{name}.toml"
            listing[kind][name] = _description(_read(path), path)
    return listing


def model_names(kind: str, directory: Path | None = None) -> list[str]:
    """The names of the models of ``kind`` (in :data:`LISTED_KINDS`, else ValueError) in
    ``directory`` (default :func:`models_directory`), sorted, without reading a file."""
    if kind not in LISTED_KINDS:
        raise ValueError(f"kind must be one of {', '.join(LISTED_KINDS)}, got {kind!r}")
    folder = (directory or models_directory()) / kind
    if not folder.is_dir():
        return []
    return sorted(path.stem for path in folder.glob("*.toml") if _NAME.match(path.stem))


def _model_path(kind: str, name: object, *, referrer: Path | None = None, key: str = "") -> Path:
    """The file of model ``name`` of ``kind``; unknown names list the available ones."""
    where = f"{_display(referrer)}: {key}: " if referrer is not None else ""
    singular = _SINGULAR[kind]
    if not isinstance(name, str):
        raise ValueError(f"{where}a {singular} name must be a string, got {_toml_type(name)}")
    directory = models_directory()
    path = directory / kind / f"{name}.toml"
    if not _NAME.match(name) or not path.is_file():
        available = ", ".join(model_names(kind, directory)) or "none"
        raise ValueError(
            f"{where}unknown {singular} {name!r}; available in {_display(directory / kind)}: "
            f"{available}"
        )
    return path


# ----------------------------------------------------------------------------------------------
# Loading
# ----------------------------------------------------------------------------------------------


def load_track(name: str | os.PathLike) -> Track:
    """Load the track ``models/tracks/<name>.toml``, or a track file by its path.

    Parameters
    ----------
    name : str or os.PathLike
        Name of the track set, e.g. ``"ballast"`` or ``"floating_slab_12hz"``; or the path of
        a track file in the same format (a ``pathlib.Path``, or a string ending in ``.toml``
        or holding a folder separator).

    Returns
    -------
    Track
        The track built by the file's ``factory`` with its parameters (SI units), with the
        file's ``[excitation]`` table (if any) as its ``excitation``.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the available ones) or a bad file (the message
        names the file, the key and the problem).
    """
    path = track_path(name)
    return _track(_read(path), path)


def track_path(name: str | os.PathLike) -> Path:
    """The file of track ``name``: a path (see :func:`load_track`) or a name in models/tracks."""
    return _named_or_path("tracks", name)


def load_soil(name: str | os.PathLike) -> HalfSpace | LayeredSoil:
    """Load the soil ``models/soils/<name>.toml``, or a soil file by its path.

    Parameters
    ----------
    name : str or os.PathLike
        Name of the soil set, e.g. ``"homogeneous_200"`` or ``"site_w"``; or the path of a
        soil file in the same format (a ``pathlib.Path``, or a string ending in ``.toml`` or
        holding a folder separator), e.g. the ``site.toml`` that ``railvib fit-soil`` writes.

    Returns
    -------
    HalfSpace or LayeredSoil
        A half-space if the file has no ``layers``, else the layers over the half-space.

    Raises
    ------
    ValueError
        For an unknown name or a bad file (file, key and problem named).
    """
    path = soil_path(name)
    return _soil(_read(path), path)


def soil_path(name: str | os.PathLike) -> Path:
    """The file of soil ``name``: a path (see :func:`load_soil`) or a name in models/soils."""
    return _named_or_path("soils", name)


def _named_or_path(kind: str, name: str | os.PathLike) -> Path:
    """A file's path (a ``pathlib.Path``, or a string ending in ``.toml`` or holding a folder
    separator), or the file of a name in ``models/<kind>``."""
    if isinstance(name, os.PathLike) or (
        isinstance(name, str) and (name.endswith(".toml") or "/" in name or os.sep in name)
    ):
        path = Path(name)
        if not path.is_file():
            raise ValueError(f"{_SINGULAR[kind]} file {str(path)!r} does not exist")
        return path
    return _model_path(kind, name)


def load_vehicle(name: str) -> Vehicle:
    """Load the vehicle ``models/vehicles/<name>.toml``.

    Parameters
    ----------
    name : str
        Name of the vehicle set, e.g. ``"standard_train"``.

    Returns
    -------
    Vehicle
        Wheelset mass (kg), axle load (N) and axle layout (m) of the train.

    Raises
    ------
    ValueError
        For an unknown name or a bad file (file, key and problem named).
    """
    path = _model_path("vehicles", name)
    return _vehicle(_read(path), path)


def load_scenario(name: str, *, tables: bool = True) -> Scenario:
    """Load the scenario ``models/scenarios/<name>.toml`` with the models it refers to.

    The result is memoised per scenario file and the contents of every file it was built from:
    loading again returns the same (immutable) object until one of those files changes. The
    scenario's precomputed soil tables (``models/tables/<name>.npz``, written by
    ``build_fmu.py``; see :mod:`railvib.io.scenario_tables`) are added to railvib's cache if they
    exist and were made by this soil code (once per scenario read).

    Parameters
    ----------
    name : str
        Name of the scenario, e.g. ``"standard"`` or ``"site_w"``.
    tables : bool
        Add the scenario's precomputed tables (default); False reads the models only (the FMU's
        start: a later call with True adds them, for the scenario it runs).

    Returns
    -------
    Scenario
        Track, soil, vehicle, irregularities, excitation points, speeds (m/s), distances (m).

    Raises
    ------
    ValueError
        For an unknown name (the message lists the available scenarios) or a bad file, in the
        scenario or in a model it refers to (file, key and problem named).
    """
    path = _model_path("scenarios", name)
    key = ("scenario file", path)
    cached = CACHE.get(key)
    if cached is not None and all(_contents(used) == data for used, data in cached[0]):
        scenario = cached[1]
    else:
        reader = _Reader()
        scenario = _scenario(reader(path), path, reader)
        CACHE.put(key, (tuple(reader.contents.items()), scenario))
    loaded = ("scenario tables", path)  # the scenario read when they were last added
    if tables and CACHE.get(loaded) is not scenario:
        load_scenario_tables(path)
        CACHE.put(loaded, scenario)
    return scenario


def _contents(path: Path) -> bytes | None:
    try:
        return path.read_bytes()
    except OSError:
        return None


class _Reader:
    """Reads files and remembers their contents (the key of the scenario cache)."""

    def __init__(self) -> None:
        self.contents: dict[Path, bytes] = {}

    def __call__(self, path: Path) -> dict:
        data = path.read_bytes()
        self.contents[path] = data
        return _parse(data, path)


def _read(path: Path) -> dict:
    return _parse(path.read_bytes(), path)


def _parse(data: bytes, path: Path) -> dict:
    """Parse TOML; a syntax error names the file and the line with its text."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ValueError(f"{_display(path)}: not UTF-8 text ({error})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        match = re.search(r"at line (\d+)", message)
        where = "TOML syntax"
        if match:
            number = int(match.group(1))
            lines = text.splitlines()
            line = lines[number - 1].strip() if 0 < number <= len(lines) else ""
            where = f"line {number}" + (f" ({line!r})" if line else "")
        raise ValueError(f"{_display(path)}: {where}: invalid TOML: {message}") from None


# Tracks ---------------------------------------------------------------------------------------


def _track_factory(data: Mapping, path: Path) -> Callable[..., Track]:
    factory = _require(data, "factory", "", path, str)
    if factory not in TRACK_FACTORIES:
        raise ValueError(
            f"{_display(path)}: factory: unknown track factory {factory!r}; expected one of: "
            f"{', '.join(sorted(TRACK_FACTORIES))}"
        )
    return TRACK_FACTORIES[factory]


def _track(data: dict, path: Path) -> Track:
    _description(data, path)
    factory = _track_factory(data, path)
    arguments = _arguments(factory, data, path, "", exclude=_TRACK_KEYS)
    track = _call(factory, arguments, path, "", blame=arguments)
    return _with_excitation(track, data, path, "")


def _with_excitation(track: Track, table: dict, path: Path, where: str) -> Track:
    """``track`` with the ``[excitation]`` table of ``table`` (TrackExcitation), if any."""
    if "excitation" not in table:
        return track
    excitation = _require(table, "excitation", where, path, dict)
    prefix = f"{where}excitation."
    arguments = _arguments(TrackExcitation, excitation, path, prefix)
    excitation = _call(TrackExcitation, arguments, path, prefix, blame=arguments)
    return dataclasses.replace(track, excitation=excitation)


def _track_override(table: dict, scenario: Path, reader: _Reader) -> Track:
    base_path = _model_path("tracks", table.get("model"), referrer=scenario, key="track.model")
    base_data = reader(base_path)
    _track(base_data, base_path)  # the referenced file must be valid on its own
    factory = _track_factory(base_data, base_path)
    base = _arguments(factory, base_data, base_path, "", exclude=_TRACK_KEYS)
    overrides = _arguments(factory, table, scenario, "track.", exclude=("model", "excitation"))
    track = _call(factory, {**base, **overrides}, scenario, "track.", blame=overrides)
    track = _with_excitation(track, base_data, base_path, "")
    return _with_excitation(track, table, scenario, "track.")


# Soils ----------------------------------------------------------------------------------------


def _soil(data: dict, path: Path) -> HalfSpace | LayeredSoil:
    _description(data, path)
    _check_keys(data, ("description", "layers", "halfspace"), "", path)
    halfspace_table = _require(data, "halfspace", "", path, dict)
    halfspace = _halfspace(halfspace_table, {}, path, "halfspace.")
    layers = _layers(data, path, "") if "layers" in data else ()
    return _layered(layers, halfspace, path, "")


def _halfspace(table: dict, base: dict, path: Path, where: str) -> HalfSpace:
    arguments = _arguments(HalfSpace, table, path, where)
    return _call(HalfSpace, {**base, **arguments}, path, where, blame=arguments)


def _layers(data: dict, path: Path, where: str) -> tuple[Layer, ...]:
    tables = _require(data, "layers", where, path, list)
    if not tables or not all(isinstance(table, dict) for table in tables):
        raise ValueError(
            f"{_display(path)}: {where}layers: must be a non-empty array of tables "
            "([[layers]] sections), top layer first"
        )
    layers = []
    for index, table in enumerate(tables):
        prefix = f"{where}layers[{index}]."
        arguments = _arguments(Layer, table, path, prefix)
        layers.append(_call(Layer, arguments, path, prefix, blame=arguments))
    return tuple(layers)


def _layered(
    layers: tuple[Layer, ...], halfspace: HalfSpace, path: Path, where: str
) -> HalfSpace | LayeredSoil:
    if not layers:
        return halfspace
    arguments = {"layers": layers, "halfspace": halfspace}
    return _call(LayeredSoil, arguments, path, where, blame=arguments)


def _soil_override(table: dict, scenario: Path, reader: _Reader) -> HalfSpace | LayeredSoil:
    base_path = _model_path("soils", table.get("model"), referrer=scenario, key="soil.model")
    base_data = reader(base_path)
    base_soil = _soil(base_data, base_path)
    _check_keys(table, ("model", "layers", "halfspace"), "soil.", scenario)
    if "halfspace" in table:
        overrides = _require(table, "halfspace", "soil.", scenario, dict)
        base_halfspace = _arguments(HalfSpace, base_data["halfspace"], base_path, "halfspace.")
        halfspace = _halfspace(overrides, base_halfspace, scenario, "soil.halfspace.")
    else:
        halfspace = base_soil if isinstance(base_soil, HalfSpace) else base_soil.halfspace
    if "layers" in table:  # the scenario's layers replace the file's
        layers = _layers(table, scenario, "soil.")
        return _layered(layers, halfspace, scenario, "soil.")
    layers = _layers(base_data, base_path, "") if "layers" in base_data else ()
    return _layered(layers, halfspace, scenario, "soil.")


# Vehicles -------------------------------------------------------------------------------------


def _vehicle(data: dict, path: Path) -> Vehicle:
    _description(data, path)
    arguments = _arguments(Vehicle, data, path, "", exclude=("description",))
    return _call(Vehicle, arguments, path, "", blame=arguments)


def _vehicle_override(table: dict, scenario: Path, reader: _Reader) -> Vehicle:
    base_path = _model_path("vehicles", table.get("model"), referrer=scenario, key="vehicle.model")
    base_data = reader(base_path)
    _vehicle(base_data, base_path)
    base = _arguments(Vehicle, base_data, base_path, "", exclude=("description",))
    overrides = _arguments(Vehicle, table, scenario, "vehicle.", exclude=("model",))
    return _call(Vehicle, {**base, **overrides}, scenario, "vehicle.", blame=overrides)


# Scenarios ------------------------------------------------------------------------------------

_SCENARIO_KEYS = (
    "description",
    "track",
    "soil",
    "vehicle",
    "irregularities",
    "points",
    "speeds",
    "distances",
)


def _scenario(data: dict, path: Path, reader: _Reader) -> Scenario:
    description = _description(data, path)
    _check_keys(data, _SCENARIO_KEYS, "", path)
    parts: dict[str, object] = {}
    builders = {
        "track": (_track, _track_override),
        "soil": (_soil, _soil_override),
        "vehicle": (_vehicle, _vehicle_override),
    }
    for key, (plain, override) in builders.items():
        reference = _require(data, key, "", path, (str, dict))
        if isinstance(reference, str):
            model_path = _model_path(f"{key}s", reference, referrer=path, key=key)
            parts[key] = plain(reader(model_path), model_path)
        else:
            if "model" not in reference:
                raise ValueError(
                    f"{_display(path)}: {key}.model: missing required key (the name of the "
                    f"{key} in models/{key}s/ that this table overrides)"
                )
            parts[key] = override(reference, path, reader)
    spacings = {"irregularities": "sleeper_spacing", "points": "spacing"}
    for key, target in (("irregularities", IrregularitySpectra), ("points", ExcitationPoints)):
        table = _require(data, key, "", path, dict) if key in data else {}
        arguments = _arguments(target, table, path, f"{key}.")
        spacing = {spacings[key]: parts["track"].sleeper_spacing}  # unless the file gives one
        parts[key] = _call(target, {**spacing, **arguments}, path, f"{key}.", blame=arguments)
    for key, unit in (("speeds", "m/s"), ("distances", "m")):
        values = _require(data, key, "", path, list)
        if not values:
            raise ValueError(f"{_display(path)}: {key}: must hold at least one value ({unit})")
        for index, value in enumerate(values):
            where = f"{_display(path)}: {key}[{index}]"
            number = _convert(value, float, where)
            if not 0.0 < number < math.inf:  # also refuses nan
                raise ValueError(f"{where}: must lie in (0, inf) {unit}, got {number!r}")
        parts[key] = tuple(float(value) for value in values)
    arguments = {"name": path.stem, "description": description, "source": path, **parts}
    return _call(Scenario, arguments, path, "", blame=[*parts, "irregularities", "points"])
