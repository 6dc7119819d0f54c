"""The case layer: the user's arguments, resolved and checked once, as one hashable value.

:func:`prediction_case` and :func:`signal_case` turn the arguments of :func:`railvib.predict`
and :func:`railvib.passage_signal` (a scenario or explicit parts, speed, scatter, distances,
options) into a :class:`Case` (a :class:`SignalCase`): the parts resolved (a scenario's parts,
explicit overrides, the vehicle's overridden wheelset mass and axle load, defaults), every value
checked against its range with the messages users see, and the result frozen and hashable. A
case is the key of the whole-result cache (:mod:`railvib.base.memo`), and the one argument of the
computing layers below (:mod:`railvib.engine.sources`, the kernels of :mod:`railvib.predict` and
:mod:`railvib.engine.signal`), which do not check again.

A refused argument raises :class:`railvib.ArgumentError` (a ``ValueError``) that carries the
argument's name, value and allowed range; the CLI, the model files and the FMU name their own
option, key or variable from it. :func:`fmu_case` is the FMU's entry: its parameter values (0 for
"the scenario's value", 0 realisations for the closed-form expectation) to a case.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from numbers import Integral

import numpy as np

from ..base.numerics import Numerics, numerics
from ..base.validate import (
    ArgumentError,
    as_real_array,
    check_positive,
    check_range,
    check_real,
)
from ..io.models import Scenario, load_scenario, model_names
from ..physics.bands import BandGrid
from ..physics.irregularity import IrregularitySpectra
from ..physics.pulses import ExcitationPoints
from ..physics.track import Track
from ..physics.track_types import track_excitation
from ..physics.vehicle import Vehicle
from .building import resolve_building
from .excitation import resolve_excitation
from .options import (
    DEFAULT_STIFFNESS_SCATTER,
    FMU_LIMITS,
    MAX_DISTANCE,
    MAX_DISTANCES,
    OPTION,
    OPTIONS,
    Limits,
    defaults,
)
from .resources import check_prediction

__all__ = [
    "MIN_SPEED",
    "SUBSONIC_FRACTION",
    "ArgumentError",
    "Case",
    "FMU_LIMITS",
    "Limits",
    "SignalCase",
    "check_distances",
    "check_fmu_argument",
    "check_sampling_rate",
    "check_scatter",
    "check_scenario_name",
    "check_seed",
    "check_speed",
    "fmu_case",
    "prediction_case",
    "signal_case",
    "speed_limit",
]

#: Fraction of the slowest shear-wave velocity of the soil below which railvib models a train.
SUBSONIC_FRACTION = 0.85
#: Allowed range of the support stiffness scatter q (formula 24), 1 (:data:`OPTIONS`).
SCATTER_RANGE = (OPTION["stiffness_scatter"].low, OPTION["stiffness_scatter"].high)
#: Allowed number of Monte-Carlo realisations (:data:`OPTIONS`).
REALISATIONS_RANGE = (OPTION["realisations"].low, OPTION["realisations"].high)
#: Largest sampling rate of a passage signal, Hz.
MAX_SAMPLING_RATE = OPTION["sampling_rate"].high
#: Allowed range of a random seed (numpy's generators take any non-negative integer; the CLI
#: and the FMU pass 64-bit, resp. FMI's 32-bit integers).
SEED_RANGE = (OPTION["seed"].low, OPTION["seed"].high)
#: Lowest train speed of a case, m/s (the declared option's, the FMU's train_speed minimum).
MIN_SPEED = OPTION["speed"].low
#: Units the speed checks can state their range in, with the factor from m/s.
SPEED_UNITS = {"m/s": 1.0, "km/h": 3.6}
#: The options of the dynamic loads' excitation input (:mod:`railvib.engine.excitation`).
EXCITATION_OPTIONS = ("unevenness", "axle_box_acceleration")
#: The model's parts: arguments of predict and passage_signal that are not options.
PARTS = ("scenario", "track", "soil", "vehicle", "irregularities", "points", "grid")


@dataclass(frozen=True, kw_only=True)
class Case:
    """One resolved, checked prediction case (hashable: the key of the result cache).

    Attributes
    ----------
    track, soil, vehicle, irregularities, points :
        The resolved parts (the vehicle with its overrides applied).
    track_soil : object
        What the track rests on in the track model: ``soil``, or an explicit support.
    support : {"continuous", "winkler"}
        How ``track_soil`` supports the track ("continuous" for an explicit support).
    speed : float
        Train speed v_T, m/s, subsonic.
    stiffness_scatter : float
        q of formula 24, in [0, 0.95].
    distance : tuple of float
        Receiver distances, m, > 0.
    scalar : bool
        True if the user gave one distance as a scalar (results then drop the distance axis).
    method, realisations, seed, pulse_filter, reference_time, grid :
        As for :func:`railvib.predict`.
    excitation : railvib.physics.excitation.Excitation or None
        The resolved ``unevenness`` / ``axle_box_acceleration`` input of the dynamic loads
        (None: the paper's irregularities, formula 26).
    refinement : float
        The factor on every numerical setting (:mod:`railvib.base.numerics`); the grid's
        default has its ``points_per_band``. Outside the public range (refinement 8, the
        contract's reference) through ``dataclasses.replace`` only.
    building : railvib.physics.building.Building or None
        The building the vibration reaches (None: the free field only).
    storey : int
        The building's storey whose floor and room are reported (1 without a building).
    """

    track: Track
    soil: object
    track_soil: object
    support: str
    vehicle: Vehicle
    irregularities: IrregularitySpectra
    points: ExcitationPoints
    speed: float
    stiffness_scatter: float
    distance: tuple[float, ...]
    scalar: bool = False
    method: str = OPTION["method"].default
    realisations: int = OPTION["realisations"].default
    seed: object = OPTION["seed"].default
    pulse_filter: str = OPTION["pulse_filter"].default
    reference_time: float = OPTION["reference_time"].default
    grid: BandGrid = BandGrid()
    excitation: object = None
    refinement: float = OPTION["refinement"].default
    building: object = None
    storey: int = 1

    @property
    def numerics(self) -> Numerics:
        """The numerical settings of the case (:func:`railvib.base.numerics.numerics`)."""
        return numerics(self.refinement)

    @property
    def distances(self) -> np.ndarray:
        """The distances as an array, m, shape (n_x,)."""
        return np.array(self.distance, dtype=float)

    @property
    def description(self) -> str:
        """The case in words, for messages (the soil by its exact ``repr``)."""
        distances = ", ".join(f"{x:g}" for x in self.distance)
        method = (
            self.method
            if self.method == "expectation"
            else (f"{self.method} ({self.realisations} realisations, seed {self.seed})")
        )
        inside = (
            ""
            if self.building is None
            else f", building {self.building.label!r}, storey {self.storey}"
        )
        return (
            f"the case speed {self.speed:g} m/s, stiffness_scatter {self.stiffness_scatter:g}, "
            f"distance {distances} m, {method}, pulse_filter {self.pulse_filter}, support "
            f"{self.support_label}, refinement {self.refinement:g}, {self.grid.points_per_band} "
            f"points per band, track {self.track.name!r}, soil {self.soil!r}{inside}"
        )

    @property
    def support_label(self) -> str:
        """The support as the results' settings name it."""
        return self.support if self.track_soil is self.soil else repr(self.track_soil)

    @property
    def reproducible(self) -> bool:
        """True if the result is a function of the case alone (no fresh random numbers)."""
        return self.method == "expectation" or _fixed_seed(self.seed)


@dataclass(frozen=True, kw_only=True)
class SignalCase:
    """A :class:`Case` with one receiver and the sampling of a passage signal.

    Attributes
    ----------
    case : Case
        The model (one distance).
    sampling_rate : float
        f_s, Hz, in (2 × upper edge of the top band, 100 kHz].
    duration : float or None
        Length of the signal, s (None: the passage window).
    """

    case: Case
    sampling_rate: float
    duration: float | None = None

    @property
    def reproducible(self) -> bool:
        """True if the signal is a function of the case alone (an integer seed)."""
        return _fixed_seed(self.case.seed)


def _fixed_seed(seed: object) -> bool:
    return isinstance(seed, Integral) and not isinstance(seed, bool)


def prediction_case(arguments: Mapping[str, object]) -> Case:
    """The :class:`Case` of :func:`railvib.predict`'s arguments (same meaning, same checks).

    Parameters
    ----------
    arguments : mapping
        predict's keyword arguments: the model's parts (:data:`PARTS`) and options
        (:data:`railvib.engine.options.OPTIONS` of predict); an absent option takes its
        declared default. ``speed`` is required.

    Raises
    ------
    ArgumentError
        For the first refused argument, in the order of predict's parameter list.
    TypeError
        For a name that is neither a part nor an option of predict.
    """
    a = _arguments(arguments, "prediction")
    common = _common(a)
    OPTION["method"].check(a["method"])
    realisations = OPTION["realisations"].check(a["realisations"])
    OPTION["pulse_filter"].check(a["pulse_filter"])
    common.update(_support(a["support"], common["soil"]))
    reference_time = OPTION["reference_time"].check(a["reference_time"])
    refinement = OPTION["refinement"].check(a["refinement"])
    grid = _grid(a["grid"], refinement)
    case = Case(
        **common,
        method=a["method"],
        realisations=realisations,
        seed=a["seed"],
        pulse_filter=a["pulse_filter"],
        reference_time=reference_time,
        grid=grid,
        excitation=resolve_excitation(a, n_bands=grid.centres.size),
        refinement=refinement,
    )
    np.random.default_rng(a["seed"])  # numpy's own refusal of a seed it cannot use
    check_prediction(case)  # its estimated memory, before any work (engine.resources)
    return case


def signal_case(arguments: Mapping[str, object]) -> SignalCase:
    """The :class:`SignalCase` of :func:`railvib.passage_signal`'s arguments (a mapping, as for
    :func:`prediction_case`).

    ``duration`` is checked to be positive here; that it covers the passage window is checked
    by :func:`railvib.passage_signal`, which computes the window.
    """
    a = _arguments(arguments, "signal")
    common = _common(a)
    _one_distance(common["distance"], a["distance"])
    OPTION["pulse_filter"].check(a["pulse_filter"])
    common.update(_support(a["support"], common["soil"]))
    refinement = OPTION["refinement"].check(a["refinement"])
    grid = _grid(a["grid"], refinement)
    excitation = resolve_excitation(a, n_bands=grid.centres.size)
    case = Case(
        **common,
        seed=a["seed"],
        pulse_filter=a["pulse_filter"],
        grid=grid,
        excitation=excitation,
        refinement=refinement,
    )
    return with_sampling(case, a["sampling_rate"], a["duration"])


def _grid(grid: BandGrid | None, refinement: float) -> BandGrid:
    """The given grid, or the default bands with the refinement's points per band."""
    if grid is not None:
        return grid
    return BandGrid(points_per_band=numerics(refinement).points_per_band)


def _arguments(arguments: Mapping[str, object], scope: str) -> dict:
    """``arguments`` with every part and option of ``scope`` present (the declared defaults)."""
    known = {**dict.fromkeys(PARTS), **defaults(scope)}
    unknown = sorted(set(arguments) - set(known))
    if unknown:
        raise TypeError(f"unexpected argument {unknown[0]!r}; the arguments are {', '.join(known)}")
    if "speed" not in arguments:
        raise TypeError("missing the required argument 'speed' (m/s)")
    return {**known, **arguments}


def with_sampling(case: Case, sampling_rate: float, duration: float | None = None) -> SignalCase:
    """The :class:`SignalCase` of ``case`` (one distance) sampled at ``sampling_rate`` (Hz).

    The options of a prediction only (method, realisations, reference time: a signal is one
    realisation) take their declared defaults, so that a prediction's case and the signal's
    case of the same model are one signal.
    """
    _one_distance(case.distance, case.distance)
    case = replace(case, **_PREDICTION_ONLY)
    fs = check_sampling_rate(sampling_rate, case.grid)
    if duration is not None:
        duration = check_positive("duration", duration, unit="s")
    return SignalCase(case=case, sampling_rate=fs, duration=duration)


def check_sampling_rate(
    sampling_rate: object, grid: BandGrid | None = None, *, name: str = "sampling_rate"
) -> float:
    """A passage signal's sampling rate (Hz) as a float in (2 × the top band's upper edge of
    ``grid`` (default: the standard bands), :data:`MAX_SAMPLING_RATE`]."""
    f_top = float((BandGrid() if grid is None else grid).edges[1][-1])
    return check_range(
        name, sampling_rate, 2.0 * f_top, MAX_SAMPLING_RATE, unit="Hz", low_open=True
    )


#: The options of predict that passage_signal has not, at their declared defaults.
_PREDICTION_ONLY = {
    option.name: option.default for option in OPTIONS if option.scope == "prediction"
}


def _one_distance(distances: tuple, given: object) -> None:
    if len(distances) != 1:
        shape = np.shape(np.asarray(given, dtype=float))
        raise ArgumentError(
            f"distance must be one distance (m), got shape {shape}",
            argument="distance",
            value=given,
            allowed="one distance",
        )


def fmu_case(
    *,
    scenario: object,
    speed: float,
    stiffness_scatter: float,
    distance: float,
    wheelset_mass: float = 0.0,
    axle_load: float = 0.0,
    realisations: int = 0,
    seed: int = 1,
    building: object = None,
    storey: int = 1,
    track: Track | None = None,
    **excitation: object,
) -> Case:
    """The case of an FMU's parameter values (one receiver, the default grid and options).

    Each value is checked against its range in :data:`FMU_LIMITS` (the FMU's min/max) by
    :func:`check_fmu_argument`, the check an FMU's setters call, then as by
    :func:`prediction_case`.

    Parameters
    ----------
    scenario : str or Scenario
        Name of a scenario of the models directory (``railvib.list_models()["scenarios"]``;
        within ``railvib.io.models.using_models(folder)``, of that folder), or a loaded one.
    speed : float
        Train speed, m/s, in [1, 100] and subsonic for the scenario's soil.
    stiffness_scatter : float
        q, in [0, 0.95].
    distance : float
        Receiver distance, m, in [1, 200].
    wheelset_mass, axle_load : float
        Vehicle overrides, kg in [0, 10000] and N in [0, 500000]; 0 keeps the scenario's
        vehicle.
    realisations : int
        0: the closed-form expectation; n in [1, 100000]: the Monte-Carlo mean of n random
        supports.
    seed : int
        Seed of the random generator, in [0, 2^31 - 1] (an FMI Integer).
    building : str, os.PathLike, Building or None
        The building at ``distance`` (None: the free field), as for predict.
    storey : int
        Its storey, in [1, 30] and at most its storeys.
    track : Track or None
        A track instead of the scenario's (None: the scenario's); the excitation points and
        irregularities follow it, as for predict.
    **excitation
        The excitation options of predict (``unevenness``, ``axle_box_acceleration``: a
        spectrum or its name, band accelerations in m/s² or None), checked as by predict.

    Raises
    ------
    ArgumentError
        Naming the refused argument (``scenario``, ``speed``, ``stiffness_scatter``,
        ``distance``, ``wheelset_mass``, ``axle_load``, ``realisations``, ``seed``).
    TypeError
        For an excitation keyword that is not an excitation option.
    """
    unknown = sorted(set(excitation) - set(EXCITATION_OPTIONS))
    if unknown:
        raise TypeError(f"fmu_case got an unexpected argument {unknown[0]!r}")
    loaded = bundled_scenario(scenario)
    values = {
        "speed": speed,
        "stiffness_scatter": stiffness_scatter,
        "distance": distance,
        "wheelset_mass": wheelset_mass,
        "axle_load": axle_load,
        "realisations": realisations,
        "seed": seed,
        "storey": storey,
    }
    values = {argument: check_fmu_argument(argument, value) for argument, value in values.items()}
    realisations = values["realisations"]
    return prediction_case(
        {
            "scenario": loaded,
            "speed": values["speed"],
            "stiffness_scatter": values["stiffness_scatter"],
            "distance": values["distance"],
            "wheelset_mass": values["wheelset_mass"] or None,
            "axle_load": values["axle_load"] or None,
            "method": "monte-carlo" if realisations > 0 else "expectation",
            "realisations": max(realisations, 1),
            "seed": values["seed"],
            "building": building,
            "storey": values["storey"],
            "track": track,
            **excitation,
        }
    )


def check_fmu_argument(argument: str, value: object, *, name: str | None = None):
    """``value`` of :func:`fmu_case`'s ``argument`` checked against :data:`FMU_LIMITS`.

    Parameters
    ----------
    argument : str
        A key of :data:`FMU_LIMITS` (the case argument an FMU parameter maps to).
    value : object
        The value.
    name : str, optional
        What the message calls the value (an FMU's variable name; default ``argument``).

    Returns
    -------
    float or int
        The value, converted.

    Raises
    ------
    ArgumentError
        Naming ``name``, the value and the allowed range.
    """
    return FMU_LIMITS[argument].check(argument if name is None else name, value)


def bundled_scenario(name: object):
    """The scenario ``name`` of the models directory (``railvib.io.models.models_directory``,
    e.g. an FMU's resources), read once until one of its files changes."""

    if isinstance(name, Scenario):  # already loaded (e.g. by an FMU when it was instantiated)
        return name
    check_scenario_name(name, model_names("scenarios"))

    return load_scenario(name)  # read once, until a file changes (railvib's one cache)


def check_scenario_name(name: object, names) -> str:
    """``name`` if it is one of the scenario ``names`` (of a models folder, or an FMU's)."""
    names = list(names)
    if not isinstance(name, str) or name not in names:
        raise ArgumentError(
            f"scenario must be one of the bundled scenarios ({', '.join(names)}), got {name!r}",
            argument="scenario",
            value=name,
            allowed=", ".join(names),
        )
    return name


def track_scatter(value: object, track: Track) -> object:
    """The case's q: ``value``, or for None the track's own (its excitation's), else
    :data:`DEFAULT_STIFFNESS_SCATTER`."""
    if value is not None:
        return value
    own = None if track.excitation is None else track.excitation.stiffness_scatter
    return DEFAULT_STIFFNESS_SCATTER if own is None else own


def check_scatter(value: object, *, name: str = "stiffness_scatter") -> float:
    """The support stiffness scatter q as a float in :data:`SCATTER_RANGE`."""
    return OPTION["stiffness_scatter"].check(value, name=name)


def check_distances(value: object, *, name: str = "distance") -> np.ndarray:
    """Receiver distances (m) as a float array, each in (0, :data:`MAX_DISTANCE`], at most
    :data:`MAX_DISTANCES` of them (the bounds and their reasons: docs/resources.md)."""
    x = as_real_array(name, value, unit="m")
    allowed = OPTION["distance"].allowed
    outside = (x <= 0.0) | (x > MAX_DISTANCE)
    if np.any(outside):
        bad = float(x[outside].flat[0])
        why = " (the range railvib's model is meant for, docs/resources.md)" if bad > 0 else ""
        raise ArgumentError(
            f"{name} must lie in {allowed}{why}, got {bad!r}",
            argument=name,
            value=bad,
            allowed=allowed,
        )
    if x.size > MAX_DISTANCES:
        raise ArgumentError(
            f"{name} must hold at most {MAX_DISTANCES} distances, got {x.size}",
            argument=name,
            value=value,
            allowed=f"at most {MAX_DISTANCES} distances in {allowed}",
        )
    return x


def check_seed(seed: object, *, name: str = "seed") -> int:
    """``seed`` as an int in :data:`SEED_RANGE` (the command line's seeds)."""
    return OPTION["seed"].check(seed, name=name)


# --------------------------------------------------------------------------- the checks
def _common(a: dict) -> dict:
    """Parts, vehicle overrides, then speed, scatter and distances (in this order): the checks
    predict and passage_signal share."""
    track, soil, vehicle, irregularities, points = resolve_parts(
        a["scenario"], a["track"], a["soil"], a["vehicle"], a["irregularities"], a["points"]
    )
    common = {
        "track": track,
        "soil": soil,
        "vehicle": override_vehicle(vehicle, a["wheelset_mass"], a["axle_load"]),
        "irregularities": irregularities,
        "points": points,
        "speed": check_speed(a["speed"], soil),
        "stiffness_scatter": check_scatter(track_scatter(a["stiffness_scatter"], track)),
    }
    x = check_distances(a["distance"])
    building, storey = resolve_building(a["building"], a["storey"])
    return {
        **common,
        "distance": tuple(float(value) for value in x.ravel()),
        "scalar": x.ndim == 0,
        "building": building,
        "storey": storey,
    }


def _support(support: object, soil: object) -> dict:
    """The track's support: a name for the soil's own, or an explicit support object."""
    if isinstance(support, str):
        return {"track_soil": soil, "support": OPTION["support"].check(support)}
    return {"track_soil": support, "support": "continuous"}


def resolve_parts(scenario, track, soil, vehicle, irregularities, points):
    """A scenario's parts, overridden by the explicit ones, with the defaults filled in; the
    irregularities and excitation points not given explicitly follow the track."""
    given = (irregularities, points)
    if scenario is not None:
        if isinstance(scenario, str):
            scenario = load_scenario(scenario)
        track = scenario.track if track is None else track
        soil = scenario.soil if soil is None else soil
        vehicle = scenario.vehicle if vehicle is None else vehicle
        irregularities = scenario.irregularities if irregularities is None else irregularities
        points = scenario.points if points is None else points
    if track is None or soil is None:
        raise ArgumentError(
            "predict needs a track and a soil: give scenario=..., or track and soil",
            argument="track" if track is None else "soil",
            value=None,
            allowed="a Track and a soil",
        )
    if not isinstance(track, Track):
        raise ArgumentError(
            f"track must be a railvib Track, got {type(track).__name__}",
            argument="track",
            value=track,
            allowed="a railvib Track",
        )
    vehicle = Vehicle() if vehicle is None else vehicle
    if not isinstance(vehicle, Vehicle):
        raise ArgumentError(
            f"vehicle must be a railvib Vehicle, got {type(vehicle).__name__}",
            argument="vehicle",
            value=vehicle,
            allowed="a railvib Vehicle",
        )
    irregularities = IrregularitySpectra() if irregularities is None else irregularities
    points = ExcitationPoints() if points is None else points
    derived = track_excitation(track, irregularities, points)  # issue 32
    irregularities = derived[0] if given[0] is None else irregularities
    points = derived[1] if given[1] is None else points
    return track, soil, vehicle, irregularities, points


def override_vehicle(vehicle: Vehicle, wheelset_mass, axle_load) -> Vehicle:
    """``vehicle`` with the given wheelset mass (kg) and axle load (N); None keeps its own."""
    changes = {}
    if wheelset_mass is not None:
        changes["wheelset_mass"] = wheelset_mass
    if axle_load is not None:
        changes["axle_load"] = axle_load
    return replace(vehicle, **changes) if changes else vehicle


def slowest_shear_wave_velocity(soil: object) -> float | None:
    """The smallest shear-wave velocity of the soil's layers and half-space, m/s (None if the
    soil does not tell its velocities)."""
    layers = getattr(soil, "layers", ())
    halfspace = getattr(soil, "halfspace", soil)
    velocities = [layer.shear_wave_velocity for layer in layers]
    if hasattr(halfspace, "shear_wave_velocity"):
        velocities.append(halfspace.shear_wave_velocity)
    return min(velocities) if velocities else None


def speed_limit(soil: object) -> float:
    """Highest train speed railvib models on ``soil``, m/s: 0.85 of its slowest v_S (inf if
    the soil does not tell its velocities)."""
    slowest = slowest_shear_wave_velocity(soil)
    return math.inf if slowest is None else SUBSONIC_FRACTION * slowest


def check_speed(speed: object, soil: object, *, name: str = "speed", unit: str = "m/s") -> float:
    """``speed`` (in ``unit``, "m/s" or "km/h") as a float if it is at least
    :data:`MIN_SPEED` (the FMU's lowest ``train_speed``) and below :func:`speed_limit` of the
    soil; the message states the range in ``unit``."""
    speed = check_real(name, speed)
    check_subsonic(speed, soil, name=name, unit=unit)
    return speed


def check_subsonic(speed: float, soil: object, *, name: str = "speed", unit: str = "m/s") -> None:
    """Refuse a train speed (in ``unit``) below :data:`MIN_SPEED` or at or above
    :func:`speed_limit` of the soil."""
    factor = SPEED_UNITS[unit]
    low = MIN_SPEED * factor
    limit = speed_limit(soil) * factor
    if not low <= speed < limit:
        why = (
            f"at least {MIN_SPEED:g} m/s, the FMU's lowest train_speed; below "
            f"{SUBSONIC_FRACTION:g} of the slowest shear-wave velocity "
            f"{limit / SUBSONIC_FRACTION:g} {unit}: railvib models subsonic trains"
            if math.isfinite(limit)
            else f"at least {MIN_SPEED:g} m/s, the FMU's lowest train_speed"
        )
        raise ArgumentError(
            f"{name} must lie in [{low:g}, {limit:g}) {unit} ({why}), got {speed!r}",
            argument=name,
            value=speed,
            allowed=f"[{low:g}, {limit:g}) {unit}",
        )
