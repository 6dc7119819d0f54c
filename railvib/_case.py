"""The case layer: the user's arguments, resolved and checked once, as one hashable value.

:func:`prediction_case` and :func:`signal_case` turn the arguments of :func:`railvib.predict`
and :func:`railvib.passage_signal` (a scenario or explicit parts, speed, scatter, distances,
options) into a :class:`Case` (a :class:`SignalCase`): the parts resolved (a scenario's parts,
explicit overrides, the vehicle's overridden wheelset mass and axle load, defaults), every value
checked against its range with the messages users see, and the result frozen and hashable. A
case is the key of the whole-result cache (:mod:`railvib._memo`), and the one argument of the
computing layers below (:mod:`railvib._sources`, the kernels of :mod:`railvib.predict` and
:mod:`railvib.signal`), which do not check again.

A refused argument raises :class:`railvib.ArgumentError` (a ``ValueError``) that carries the
argument's name, value and allowed range; the CLI, the model files and the FMU name their own
option, key or variable from it. :func:`fmu_case` is the FMU's entry: its parameter values (0 for
"the scenario's value", 0 realisations for the closed-form expectation) to a case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from numbers import Integral

import numpy as np

from ._validate import (
    ArgumentError,
    as_real_array,
    check_choice,
    check_int,
    check_positive,
    check_range,
)
from .bands import BandGrid
from .excitation import resolve_excitation
from .irregularity import IrregularitySpectra
from .pulses import ExcitationPoints
from .track import Track
from .vehicle import Vehicle

__all__ = [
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
#: Allowed range of the support stiffness scatter q (formula 24), 1.
SCATTER_RANGE = (0.0, 0.95)
#: Allowed number of Monte-Carlo realisations.
REALISATIONS_RANGE = (1, 100_000)
#: Largest sampling rate of a passage signal, Hz.
MAX_SAMPLING_RATE = 100e3
METHODS = ("expectation", "monte-carlo")
SUPPORTS = ("continuous", "winkler")
PULSE_FILTERS = ("track", "paper")
#: Allowed range of a random seed (numpy's generators take any non-negative integer; the CLI
#: and the FMU pass 64-bit, resp. FMI's 32-bit integers).
SEED_RANGE = (0, 2**63 - 1)
#: Units the speed checks can state their range in, with the factor from m/s.
SPEED_UNITS = {"m/s": 1.0, "km/h": 3.6}


@dataclass(frozen=True)
class Limits:
    """The closed range [low, high] of one FMU parameter (``unit`` as its messages state it)."""

    low: float
    high: float
    unit: str = ""
    integer: bool = False

    @property
    def allowed(self) -> str:
        """The range as the messages state it, e.g. ``[1, 100] m/s``."""
        if self.integer:
            return f"[{self.low}, {self.high}]"
        return f"[{self.low:g}, {self.high:g}]" + (f" {self.unit}" if self.unit else "")

    def check(self, name: str, value: object) -> float | int:
        """``value`` as a float (an int); :class:`ArgumentError` naming ``name``, the value and
        :attr:`allowed` if it is not a number in the range (NaN included)."""
        if self.integer:
            return check_int(name, value, self.low, self.high)
        if isinstance(value, float | np.floating) and math.isnan(value):
            message = f"{name} must lie in {self.allowed}, got nan"
            raise ArgumentError(message, argument=name, value=value, allowed=self.allowed)
        return check_range(name, value, self.low, self.high, unit=self.unit)


#: The ranges of :func:`fmu_case`'s arguments, which an FMU's parameters map to (the FMU
#: states them as min/max in its model description and refuses a value outside them when it
#: is set), and of the FMU's own ``passage_start`` and each axle-box acceleration band. Speed
#: must also be subsonic for the scenario's soil (checked when the case is made).
FMU_LIMITS = {
    "speed": Limits(1.0, 100.0, "m/s"),
    "stiffness_scatter": Limits(*SCATTER_RANGE),
    "distance": Limits(1.0, 200.0, "m"),
    "wheelset_mass": Limits(0.0, 1e4, "kg"),
    "axle_load": Limits(0.0, 500e3, "N"),
    "realisations": Limits(0, REALISATIONS_RANGE[1], integer=True),
    "seed": Limits(0, 2**31 - 1, integer=True),  # an FMI 2 Integer (int32)
    "passage_start": Limits(-1e6, 1e6, "s"),
    "axle_box_acceleration": Limits(0.0, 1e4, "m/s2"),  # one band's rms value
}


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
    excitation : railvib.excitation.Excitation or None
        The resolved ``unevenness`` / ``axle_box_acceleration`` input of the dynamic loads
        (None: the paper's irregularities, formula 26).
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
    method: str = "expectation"
    realisations: int = 100
    seed: object = 1
    pulse_filter: str = "track"
    reference_time: float = 2.0
    grid: BandGrid = BandGrid()
    excitation: object = None

    @property
    def distances(self) -> np.ndarray:
        """The distances as an array, m, shape (n_x,)."""
        return np.array(self.distance, dtype=float)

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


def prediction_case(
    *,
    speed: float,
    stiffness_scatter: float = 0.5,
    distance: object = 10.0,
    scenario: object | None = None,
    track: Track | None = None,
    soil: object | None = None,
    vehicle: Vehicle | None = None,
    irregularities: IrregularitySpectra | None = None,
    points: ExcitationPoints | None = None,
    wheelset_mass: float | None = None,
    axle_load: float | None = None,
    method: str = "expectation",
    realisations: int = 100,
    seed: int | None = 1,
    pulse_filter: str = "track",
    support: object = "continuous",
    reference_time: float = 2.0,
    grid: BandGrid | None = None,
    unevenness: object = "paper",
    axle_box_acceleration: object = None,
) -> Case:
    """The :class:`Case` of :func:`railvib.predict`'s arguments (same meaning, same checks).

    Raises
    ------
    ArgumentError
        For the first refused argument, in the order of predict's parameter list.
    """
    common = _common(
        speed, stiffness_scatter, distance, scenario, track, soil, vehicle, irregularities, points
    )
    common = _overrides(common, wheelset_mass, axle_load)
    check_choice("method", method, METHODS)
    common.update(_support(support, common["soil"]))
    check_choice("pulse_filter", pulse_filter, PULSE_FILTERS)
    realisations = check_int("realisations", realisations, *REALISATIONS_RANGE)
    reference_time = check_positive("reference_time", reference_time, unit="s")
    grid = BandGrid() if grid is None else grid
    case = Case(
        **common,
        method=method,
        realisations=realisations,
        seed=seed,
        pulse_filter=pulse_filter,
        reference_time=reference_time,
        grid=grid,
        excitation=resolve_excitation(unevenness, axle_box_acceleration, n_bands=grid.centres.size),
    )
    np.random.default_rng(seed)  # numpy's own refusal of a seed it cannot use
    return case


def signal_case(
    *,
    speed: float,
    sampling_rate: float = 1024.0,
    duration: float | None = None,
    stiffness_scatter: float = 0.5,
    distance: float = 10.0,
    scenario: object | None = None,
    track: Track | None = None,
    soil: object | None = None,
    vehicle: Vehicle | None = None,
    irregularities: IrregularitySpectra | None = None,
    points: ExcitationPoints | None = None,
    wheelset_mass: float | None = None,
    axle_load: float | None = None,
    seed: int | None = 1,
    pulse_filter: str = "track",
    support: object = "continuous",
    grid: BandGrid | None = None,
    unevenness: object = "paper",
    axle_box_acceleration: object = None,
) -> SignalCase:
    """The :class:`SignalCase` of :func:`railvib.passage_signal`'s arguments.

    ``duration`` is checked to be positive here; that it covers the passage window is checked
    by :func:`railvib.passage_signal`, which computes the window.
    """
    common = _common(
        speed, stiffness_scatter, distance, scenario, track, soil, vehicle, irregularities, points
    )
    common = _overrides(common, wheelset_mass, axle_load)
    _one_distance(common["distance"], distance)
    common.update(_support(support, common["soil"]))
    check_choice("pulse_filter", pulse_filter, PULSE_FILTERS)
    grid = BandGrid() if grid is None else grid
    excitation = resolve_excitation(unevenness, axle_box_acceleration, n_bands=grid.centres.size)
    case = Case(**common, seed=seed, pulse_filter=pulse_filter, grid=grid, excitation=excitation)
    return with_sampling(case, sampling_rate, duration)


def with_sampling(case: Case, sampling_rate: float, duration: float | None = None) -> SignalCase:
    """The :class:`SignalCase` of ``case`` (one distance) sampled at ``sampling_rate`` (Hz)."""
    _one_distance(case.distance, case.distance)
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
) -> Case:
    """The case of an FMU's parameter values (one receiver, the default grid and options).

    Each value is checked against its range in :data:`FMU_LIMITS` (the FMU's min/max) by
    :func:`check_fmu_argument`, the check an FMU's setters call, then as by
    :func:`prediction_case`.

    Parameters
    ----------
    scenario : str or Scenario
        Name of a scenario of the models directory (``railvib.list_models()["scenarios"]``;
        within ``railvib.models.using_models(folder)``, of that folder), or a loaded one.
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

    Raises
    ------
    ArgumentError
        Naming the refused argument (``scenario``, ``speed``, ``stiffness_scatter``,
        ``distance``, ``wheelset_mass``, ``axle_load``, ``realisations``, ``seed``).
    """
    loaded = bundled_scenario(scenario)
    values = {
        "speed": speed,
        "stiffness_scatter": stiffness_scatter,
        "distance": distance,
        "wheelset_mass": wheelset_mass,
        "axle_load": axle_load,
        "realisations": realisations,
        "seed": seed,
    }
    values = {argument: check_fmu_argument(argument, value) for argument, value in values.items()}
    realisations = values["realisations"]
    return prediction_case(
        scenario=loaded,
        speed=values["speed"],
        stiffness_scatter=values["stiffness_scatter"],
        distance=values["distance"],
        wheelset_mass=values["wheelset_mass"] or None,
        axle_load=values["axle_load"] or None,
        method="monte-carlo" if realisations > 0 else "expectation",
        realisations=max(realisations, 1),
        seed=values["seed"],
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
    """The scenario ``name`` of the models directory (``railvib.models.models_directory``,
    e.g. an FMU's resources), read once until one of its files changes."""
    from .models import Scenario, _names, models_directory

    if isinstance(name, Scenario):  # already loaded (e.g. by an FMU when it was instantiated)
        return name
    check_scenario_name(name, _names(models_directory(), "scenarios"))
    from .models import load_scenario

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


def check_scatter(value: object, *, name: str = "stiffness_scatter") -> float:
    """The support stiffness scatter q as a float in :data:`SCATTER_RANGE`."""
    return check_range(name, value, *SCATTER_RANGE)


def check_distances(value: object, *, name: str = "distance") -> np.ndarray:
    """Receiver distances (m) as a float array, each > 0."""
    return as_real_array(name, value, unit="m", low=0.0, low_open=True)


def check_seed(seed: object, *, name: str = "seed") -> int:
    """``seed`` as an int in :data:`SEED_RANGE` (the command line's seeds)."""
    return check_int(name, seed, *SEED_RANGE)


# --------------------------------------------------------------------------- the checks
def _common(speed, scatter, distance, scenario, track, soil, vehicle, irregularities, points):
    """Parts, speed, scatter and distances: the checks predict and passage_signal share."""
    track, soil, vehicle, irregularities, points = resolve_parts(
        scenario, track, soil, vehicle, irregularities, points
    )
    return {
        "track": track,
        "soil": soil,
        "vehicle": vehicle,
        "irregularities": irregularities,
        "points": points,
        "speed": speed,
        "stiffness_scatter": scatter,
        "distance": distance,
    }


def _overrides(common: dict, wheelset_mass, axle_load) -> dict:
    """Apply the vehicle overrides, then check speed, scatter and distances (in this order)."""
    common["vehicle"] = override_vehicle(common["vehicle"], wheelset_mass, axle_load)
    common["speed"] = check_speed(common["speed"], common["soil"])
    common["stiffness_scatter"] = check_scatter(common["stiffness_scatter"])
    x = check_distances(common["distance"])
    common["scalar"] = x.ndim == 0
    common["distance"] = tuple(float(value) for value in x.ravel())
    return common


def _support(support: object, soil: object) -> dict:
    """The track's support: a name for the soil's own, or an explicit support object."""
    if isinstance(support, str):
        return {"track_soil": soil, "support": check_choice("support", support, SUPPORTS)}
    return {"track_soil": support, "support": "continuous"}


def resolve_parts(scenario, track, soil, vehicle, irregularities, points):
    """A scenario's parts, overridden by the explicit ones, with the defaults filled in."""
    if scenario is not None:
        if isinstance(scenario, str):
            from .models import load_scenario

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
    points = ExcitationPoints(spacing=track.sleeper_spacing) if points is None else points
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
    """``speed`` (in ``unit``, "m/s" or "km/h") as a float if it is positive and below
    :func:`speed_limit` of the soil; the message states the range in ``unit``."""
    speed = check_positive(name, speed, unit=unit)
    check_subsonic(speed, soil, name=name, unit=unit)
    return speed


def check_subsonic(speed: float, soil: object, *, name: str = "speed", unit: str = "m/s") -> None:
    """Refuse a train speed (in ``unit``) at or above :func:`speed_limit` of the soil."""
    factor = SPEED_UNITS[unit]
    limit = speed_limit(soil) * factor
    if speed >= limit:
        raise ArgumentError(
            f"{name} must lie in (0, {limit:g}) {unit} ({SUBSONIC_FRACTION:g} of the slowest "
            f"shear-wave velocity {limit / SUBSONIC_FRACTION:g} {unit}: railvib models subsonic "
            f"trains), got {speed!r}",
            argument=name,
            value=speed,
            allowed=f"(0, {limit:g}) {unit}",
        )
