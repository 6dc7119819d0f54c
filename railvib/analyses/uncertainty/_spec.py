"""The spec of an uncertainty run: the fixed case, the assessment, the uncertain inputs.

A spec is a TOML file (or the same content as a dict)::

    scenario = "site_w"          # its soil is the base that the soil inputs change
    speed_kmh = 160.0            # or a [vary] entry
    distance = [10.0, 30.0]      # m
    [assessment]                 # optional; the options and defaults of `railvib assess`
    passages_day = 120           # or timetable = "trains.csv" (or 24 hourly counts)
    passages_night = 20
    [vary]
    layer1_thickness = { distribution = "uniform", low = 9.0, high = 13.0 }
    layer1_shear_wave_velocity = { distribution = "lognormal", median = 270.0, cov = 0.15 }

Every key and value is checked here, and every drawn sample through the case layer
(:func:`railvib.engine.case.prediction_case`), before any computation: a refusal is a
ValueError naming the key (``[vary] layer3_thickness: ...``) and the problem.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...base.validate import ArgumentError
from ...engine.case import check_speed, prediction_case
from ...engine.excitation import roughness_spectrum
from ...io.measured import read_axle_box_csv
from ...io.models import load_scenario
from ...physics.bands import BandGrid
from ...physics.excitation import RoughnessSpectrum
from ...physics.soil import HalfSpace, Layer, LayeredSoil
from ..assess._criteria import CRITERIA, load_criteria
from ..assess._traffic import Timetable, read_timetable
from ._building import BUILDING_INPUTS, applicable, building_with, read_building

__all__ = ["ASSESSMENT_DEFAULTS", "INPUTS", "Distribution", "Spec", "read_spec"]

#: The distributions and their parameters (in this order).
DISTRIBUTIONS = {
    "fixed": ("value",),
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "lognormal": ("median", "cov"),
}
#: The inputs a spec may vary that are not soil properties (name: unit).
INPUTS = {
    "speed_kmh": "km/h",
    "stiffness_scatter": "1",
    "unevenness_offset_dB": "dB",
    "axle_box_offset_dB": "dB",
}
#: Soil properties: input suffix -> (field, unit); layerN_<suffix> and halfspace_<suffix>.
LAYER_FIELDS = {"thickness": "m", "shear_wave_velocity": "m/s", "damping": "1"}
HALFSPACE_FIELDS = {"shear_wave_velocity": "m/s", "damping": "1"}
#: The assessment's options and their defaults (those of ``railvib assess``; None: not given).
ASSESSMENT_DEFAULTS = {
    "area": "residential",
    "din_table": "rail",
    "passages_day": None,
    "passages_night": None,
    "timetable": None,
    "fta_category": 2,
    "ns_class": "C",
    "sbr_function": "dwelling",
    "sbr_situation": "new",
    "bs6472_building": "residential",
}
#: Largest numbers of passages in the evaluation times (16 h and 8 h of 30 s cycles).
MAX_PASSAGES = {"day": 1920, "night": 960}
TOP_KEYS = (
    "description",
    "scenario",
    "speed_kmh",
    "stiffness_scatter",
    "distance",
    "assessment",
    "vary",
    "sampling",
    "sampling_rate",
    "points_per_band",
    "unevenness",
    "axle_box_acceleration",
    "building",
    "storey",
)
#: The input of a soil ensemble (the index of the ensemble's model drawn).
ENSEMBLE_INPUT = "soil_model"


@dataclass(frozen=True, kw_only=True)
class Distribution:
    """One input's distribution: ``kind`` (fixed, uniform, normal, lognormal) and parameters."""

    name: str
    kind: str
    parameters: dict

    @property
    def fixed(self) -> bool:
        return self.kind == "fixed"

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """The input's values at the probabilities ``u`` in (0, 1) (inverse CDF)."""
        p = self.parameters
        if self.kind == "fixed":
            return np.full(np.shape(u), float(p["value"]))
        if self.kind == "uniform":
            return p["low"] + (p["high"] - p["low"]) * np.asarray(u)
        from scipy import stats  # deferred: an FMU's start imports this module, draws nothing

        if self.kind == "normal":
            return stats.norm.ppf(u, loc=p["mean"], scale=p["std"])
        sigma = math.sqrt(math.log1p(p["cov"] ** 2))
        return stats.lognorm.ppf(u, s=sigma, scale=p["median"])


@dataclass(frozen=True, kw_only=True)
class Spec:
    """A checked spec (see the module docstring); SI units except ``speed_kmh``."""

    scenario: str
    distances: tuple[float, ...]
    fixed: dict
    inputs: tuple[Distribution, ...]
    assessment: dict
    sampling: str = "lhs"
    sampling_rate: float = 1024.0
    points_per_band: int = 16
    unevenness: object = "paper"
    axle_box_acceleration: np.ndarray | None = None
    ensemble: tuple = ()
    source: str = "spec"
    building: object = None
    storey: int = 1
    _scenario: object = field(default=None, repr=False, compare=False)

    @property
    def varied(self) -> tuple[str, ...]:
        """The names of the inputs that are sampled (not fixed), the ensemble's last."""
        names = tuple(d.name for d in self.inputs if not d.fixed)
        return (*names, ENSEMBLE_INPUT) if self.ensemble else names

    @property
    def names(self) -> tuple[str, ...]:
        """Every input of the samples (fixed ones included), the ensemble's last."""
        names = tuple(d.name for d in self.inputs)
        return (*names, ENSEMBLE_INPUT) if self.ensemble else names

    @property
    def grid(self) -> BandGrid:
        return BandGrid(points_per_band=self.points_per_band)

    def loaded_scenario(self):
        return self._scenario if self._scenario is not None else load_scenario(self.scenario)

    def arguments(self, values: dict) -> dict:
        """The arguments of :func:`railvib.predict` (without ``distance``) for one sample's
        input values (``values``: input name -> value, the ensemble's model by its index)."""
        scenario = self.loaded_scenario()
        every = {**self.fixed, **values}
        soil = self.ensemble[int(every[ENSEMBLE_INPUT])] if self.ensemble else scenario.soil
        soil = _soil_with(soil, every)
        arguments = {
            "scenario": scenario,
            "soil": soil,
            "speed": every["speed_kmh"] / 3.6,
            "stiffness_scatter": every["stiffness_scatter"],
            "grid": self.grid,
        }
        if self.axle_box_acceleration is not None:
            gain = 10.0 ** (every.get("axle_box_offset_dB", 0.0) / 20.0)
            arguments["axle_box_acceleration"] = self.axle_box_acceleration * gain
        else:
            offset = every.get("unevenness_offset_dB", 0.0)
            arguments["unevenness"], irregularities = _unevenness(
                self.unevenness, scenario.irregularities, offset
            )
            if irregularities is not None:
                arguments["irregularities"] = irregularities
        if self.building is not None:
            arguments["building"] = building_with(self.building, every)
            arguments["storey"] = self.storey
        return arguments

    @property
    def judged_on(self) -> str:
        """ "free field", or "floor of storey K of BUILDING"."""
        if self.building is None:
            return "free field"
        return f"floor of storey {self.storey} of {self.building.label}"


def _soil_with(soil, values: dict):
    """The soil with the sampled properties (layerN_*, halfspace_*) replaced."""
    layers = list(soil.layers) if isinstance(soil, LayeredSoil) else []
    halfspace = soil.halfspace if isinstance(soil, LayeredSoil) else soil
    changed = False
    for name, value in values.items():
        if name.startswith("halfspace_"):
            halfspace = _replace(halfspace, name, name.removeprefix("halfspace_"), value)
            changed = True
        elif name.startswith("layer") and "_" in name and name[5 : name.index("_")].isdigit():
            index = int(name[5 : name.index("_")]) - 1
            fieldname = name[name.index("_") + 1 :]
            layers[index] = _replace(layers[index], name, fieldname, value)
            changed = True
    if not changed:
        return soil
    return LayeredSoil(layers=tuple(layers), halfspace=halfspace) if layers else halfspace


def _replace(part, name: str, fieldname: str, value: float):
    try:
        return dataclasses.replace(part, **{fieldname: float(value)})
    except ArgumentError as error:
        raise ArgumentError(
            f"{name}: {error}", argument=name, value=value, allowed=error.allowed
        ) from None


def _unevenness(given, irregularities, offset_db: float):
    """The unevenness with its level raised by ``offset_db``: the paper's s_W1 scaled (the
    irregularities returned), or a roughness spectrum's levels shifted."""
    if offset_db == 0.0:
        return given, None
    gain = 10.0 ** (offset_db / 20.0)
    if isinstance(given, RoughnessSpectrum):
        shifted = RoughnessSpectrum(
            wavelength=given.wavelength,
            level=given.level + offset_db,
            name=f"{given.name} {offset_db:+g} dB",
            source=given.source,
        )
        return shifted, None
    amplitude = irregularities.unevenness_amplitude * gain
    return "paper", dataclasses.replace(irregularities, unevenness_amplitude=amplitude)


# --------------------------------------------------------------------------- reading
def read_spec(spec: object, *, soil_ensemble: object = None) -> Spec:
    """A checked :class:`Spec` from a TOML file's path or a dict of its content.

    ``soil_ensemble`` (a path of the JSON file ``railvib fit-soil --ensemble`` writes, or its
    content) makes the soil a draw from the ensemble's accepted models (equal weights).
    """
    if isinstance(spec, dict):
        data, where = spec, "spec"
    elif isinstance(spec, str | Path):
        path = Path(spec)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ValueError(f"spec: no such file {str(path)!r}") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
            raise ValueError(f"{path.name}: not a valid TOML file: {error}") from None
        where = path.name
    else:
        raise ValueError(f"spec must be a TOML file's path or a dict, got {type(spec).__name__}")
    return _checked(data, where, spec if not isinstance(spec, dict) else None, soil_ensemble)


def _fail(where: str, key: str, problem: str) -> ValueError:
    return ValueError(f"{where}: {key}: {problem}")


def _number(where: str, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(where, key, f"must be a finite number, got {value!r}")
    return float(value)


def _checked(data: dict, where: str, path, soil_ensemble) -> Spec:
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise _fail(where, unknown[0], f"unknown key; a spec takes {', '.join(TOP_KEYS)}")
    if not isinstance(data.get("scenario"), str):
        raise _fail(where, "scenario", f"must name a scenario, got {data.get('scenario')!r}")
    try:
        scenario = load_scenario(data["scenario"])
    except ValueError as error:
        raise _fail(where, "scenario", str(error)) from None
    vary = data.get("vary", {})
    if not isinstance(vary, dict):
        raise _fail(where, "vary", "must be a table of input = { distribution = ..., ... }")
    ensemble = _ensemble(soil_ensemble) if soil_ensemble is not None else ()
    building, storey = read_building(data, where, path)
    inputs = _inputs(vary, where, scenario, ensemble, building)
    fixed = _fixed(data, where, vary, scenario)
    distances = _distances(data, where, scenario)
    options = _options(data, where, path)
    spec = Spec(
        scenario=data["scenario"],
        distances=distances,
        fixed=fixed,
        inputs=inputs,
        assessment=_assessment(data.get("assessment", {}), where, path),
        ensemble=ensemble,
        source=where,
        building=building,
        storey=storey,
        _scenario=scenario,
        **options,
    )
    if spec.axle_box_acceleration is None and "axle_box_offset_dB" in vary:
        raise _fail(where, "[vary] axle_box_offset_dB", "needs axle_box_acceleration in the spec")
    if spec.axle_box_acceleration is not None and "unevenness_offset_dB" in vary:
        raise _fail(
            where,
            "[vary] unevenness_offset_dB",
            "measured axle-box accelerations bypass the unevenness: vary axle_box_offset_dB",
        )
    return spec


def _fixed(data: dict, where: str, vary: dict, scenario) -> dict:
    fixed = {}
    for name, default in (("speed_kmh", None), ("stiffness_scatter", 0.5)):
        if name in data and name in vary:
            raise _fail(where, name, "given both as a value and in [vary]; give one")
        if name in vary:
            continue
        if name not in data and default is None:
            if not scenario.speeds:
                raise _fail(where, name, "missing: give the speed (km/h) or a [vary] entry")
            default = scenario.speeds[-1] * 3.6
        fixed[name] = _number(where, name, data.get(name, default))
    return fixed


def _distances(data: dict, where: str, scenario) -> tuple[float, ...]:
    given = data.get("distance", list(scenario.distances) or [10.0])
    values = given if isinstance(given, list) else [given]
    if not values:
        raise _fail(where, "distance", "must hold one or more distances (m)")
    distances = tuple(_number(where, "distance", v) for v in values)
    if any(x <= 0.0 for x in distances):
        raise _fail(where, "distance", f"must be > 0 m, got {given!r}")
    if len(set(distances)) != len(distances):
        raise _fail(where, "distance", f"must be distinct, got {given!r}")
    return distances


def _options(data: dict, where: str, path) -> dict:
    options = {}
    sampling = data.get("sampling", "lhs")
    if sampling not in ("lhs", "sobol"):
        raise _fail(where, "sampling", f"must be 'lhs' or 'sobol', got {sampling!r}")
    options["sampling"] = sampling
    if "sampling_rate" in data:
        options["sampling_rate"] = _number(where, "sampling_rate", data["sampling_rate"])
    if "points_per_band" in data:
        value = data["points_per_band"]
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 4096:
            raise _fail(where, "points_per_band", f"must be an integer in [1, 4096], got {value!r}")
        options["points_per_band"] = value
    if "unevenness" in data:
        options["unevenness"] = data["unevenness"]
        if isinstance(data["unevenness"], str) and data["unevenness"] != "paper":
            try:
                options["unevenness"] = roughness_spectrum(_relative(data["unevenness"], path))
            except ValueError as error:
                raise _fail(where, "unevenness", str(error)) from None
    if "axle_box_acceleration" in data:
        options["axle_box_acceleration"] = _axle_box(data["axle_box_acceleration"], where, path)
    return options


def _relative(name: str, path) -> str:
    """A file name relative to the spec's folder (a models name stays as it is)."""
    if path is None or not name.lower().endswith(".csv") or Path(name).is_absolute():
        return name
    return str(Path(path).parent / name)


def _axle_box(value: object, where: str, path) -> np.ndarray:
    centres = BandGrid().nominal
    if isinstance(value, str):
        try:
            return read_axle_box_csv(_relative(value, path), centres)
        except (OSError, ValueError) as error:
            raise _fail(where, "axle_box_acceleration", str(error)) from None
    if not isinstance(value, list) or len(value) != centres.size:
        raise _fail(
            where,
            "axle_box_acceleration",
            f"must be {centres.size} band rms values in m/s^2 (1-250 Hz) or a CSV file",
        )
    return np.array([_number(where, "axle_box_acceleration", v) for v in value])


def _assessment(table: object, where: str, path) -> dict:
    if not isinstance(table, dict):
        raise _fail(where, "assessment", "must be a table ([assessment])")
    unknown = sorted(set(table) - set(ASSESSMENT_DEFAULTS))
    if unknown:
        keys = ", ".join(ASSESSMENT_DEFAULTS)
        raise _fail(where, f"[assessment] {unknown[0]}", f"unknown key; it takes {keys}")
    settings = {**ASSESSMENT_DEFAULTS, **table}
    for period in ("day", "night"):
        key = f"passages_{period}"
        if settings[key] is None:
            continue
        value = _number(where, f"[assessment] {key}", settings[key])
        if not 0.0 <= value <= MAX_PASSAGES[period]:
            raise _fail(
                where,
                f"[assessment] {key}",
                f"must lie in [0, {MAX_PASSAGES[period]}], got {value:g}",
            )
        settings[key] = value
    settings["timetable"] = _timetable(settings, where, path)
    criteria = {name: load_criteria(name) for name in CRITERIA}
    din, fta, ns = criteria["din4150_2"], criteria["fta_2018"], criteria["ns8176"]
    checks = (
        ("din_table", lambda: din.guide(settings["din_table"], "residential", "day")),
        ("area", lambda: din.guide("rail", settings["area"], "day")),
        ("fta_category", lambda: fta.criterion(settings["fta_category"], 1.0)),
        ("ns_class", lambda: ns.limit(settings["ns_class"])),
        ("sbr_function", lambda: criteria["sbr_b"].limits(settings["sbr_function"], "new", "day")),
        (
            "sbr_situation",
            lambda: criteria["sbr_b"].limits("dwelling", settings["sbr_situation"], "day"),
        ),
        (
            "bs6472_building",
            lambda: criteria["bs6472_1"].building_ranges(settings["bs6472_building"], "day"),
        ),
    )
    for key, check in checks:
        try:
            check()
        except (ValueError, KeyError, TypeError) as error:
            raise _fail(where, f"[assessment] {key}", str(error)) from None
    return settings


def _timetable(settings: dict, where: str, path) -> list | None:
    """The spec's trains by the hour (a CSV file beside the spec, or 24 counts), as a list."""
    value = settings["timetable"]
    if value is None:
        return None
    if settings["passages_day"] is not None or settings["passages_night"] is not None:
        raise _fail(
            where,
            "[assessment] timetable",
            "give either timetable or passages_day/passages_night, not both",
        )
    try:
        if isinstance(value, str):
            return list(read_timetable(_relative(value, path)).trains)
        if isinstance(value, list):
            return list(Timetable(trains=tuple(value)).trains)
    except ValueError as error:
        raise _fail(where, "[assessment] timetable", str(error)) from None
    raise _fail(
        where, "[assessment] timetable", f"must be a CSV file or 24 hourly counts, got {value!r}"
    )


def _input_names(scenario, ensemble) -> dict[str, str]:
    """Every input the scenario allows: name -> unit."""
    names = {**INPUTS, **BUILDING_INPUTS}
    if ensemble:
        return names
    soil = scenario.soil
    layers = soil.layers if isinstance(soil, LayeredSoil) else ()
    for i in range(len(layers)):
        names.update({f"layer{i + 1}_{f}": unit for f, unit in LAYER_FIELDS.items()})
    names.update({f"halfspace_{f}": unit for f, unit in HALFSPACE_FIELDS.items()})
    return names


def _inputs(vary: dict, where: str, scenario, ensemble, building) -> tuple[Distribution, ...]:
    allowed = _input_names(scenario, ensemble)
    inputs = []
    for name, table in vary.items():
        key = f"[vary] {name}"
        if name not in allowed:
            raise _fail(where, key, _unknown_input(name, scenario, ensemble, allowed))
        if name in BUILDING_INPUTS and applicable(name, building) is not None:
            raise _fail(where, key, applicable(name, building))
        inputs.append(_distribution(name, table, where, key))
    return tuple(inputs)


def _unknown_input(name: str, scenario, ensemble, allowed) -> str:
    soil = name.startswith(("layer", "halfspace_"))
    if soil and ensemble:
        return "the soil is drawn from --soil-ensemble; give soil inputs or the ensemble, not both"
    if name.startswith("layer") and "_" in name and name[5 : name.index("_")].isdigit():
        count = len(scenario.soil.layers) if isinstance(scenario.soil, LayeredSoil) else 0
        suffix = name[name.index("_") + 1 :]
        if suffix in LAYER_FIELDS:
            return f"the scenario's soil has {count} layer(s) (layer1 is the top one)"
    return f"unknown input; the inputs are {', '.join(allowed)}"


def _distribution(name: str, table: object, where: str, key: str) -> Distribution:
    if not isinstance(table, dict) or "distribution" not in table:
        raise _fail(where, key, "must be a table { distribution = ..., ... }")
    kind = table["distribution"]
    if kind not in DISTRIBUTIONS:
        raise _fail(
            where, key, f"distribution must be one of {', '.join(DISTRIBUTIONS)}, got {kind!r}"
        )
    expected = DISTRIBUTIONS[kind]
    given = sorted(set(table) - {"distribution"})
    if sorted(expected) != given:
        raise _fail(
            where,
            key,
            f"a {kind} distribution takes {', '.join(expected)}, got {', '.join(given) or 'none'}",
        )
    p = {k: _number(where, f"{key}.{k}", table[k]) for k in expected}
    if kind == "uniform" and not p["low"] < p["high"]:
        raise _fail(
            where, key, f"low must be below high, got low = {p['low']:g}, high = {p['high']:g}"
        )
    for positive in ("std", "median", "cov"):
        if positive in p and not p[positive] > 0.0:
            raise _fail(where, f"{key}.{positive}", f"must be > 0, got {p[positive]:g}")
    return Distribution(name=name, kind=kind, parameters=p)


# --------------------------------------------------------------------------- soil ensemble
def _ensemble(source: object) -> tuple:
    """The soils of an ensemble file ``{"models": [{"soil": {...}, "misfit_dB": x}, ...]}``."""
    import json

    if isinstance(source, dict):
        data, where = source, "soil ensemble"
    else:
        path = Path(source)
        where = path.name
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ValueError(f"--soil-ensemble: no such file {str(path)!r}") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as error:
            raise ValueError(f"{where}: not a JSON file: {error}") from None
    models = data.get("models") if isinstance(data, dict) else None
    if not isinstance(models, list) or not models:
        raise ValueError(f'{where}: must hold {{"models": [{{"soil": ..., "misfit_dB": x}}, ...]}}')
    return tuple(_ensemble_soil(m, f"{where}: models[{i}]") for i, m in enumerate(models))


def _ensemble_soil(model: object, where: str):
    if not isinstance(model, dict) or not isinstance(model.get("soil"), dict):
        raise ValueError(f"{where}: must be a table with a soil table")
    table = model["soil"]
    unknown = sorted(set(table) - {"description", "layers", "halfspace"})
    if unknown or not isinstance(table.get("halfspace"), dict):
        raise ValueError(f"{where}.soil: needs a halfspace table (and layers), got {sorted(table)}")
    halfspace = _part(HalfSpace, table["halfspace"], f"{where}.soil.halfspace")
    layers = table.get("layers", [])
    if not isinstance(layers, list):
        raise ValueError(f"{where}.soil.layers: must be a list of layer tables")
    parts = tuple(_part(Layer, t, f"{where}.soil.layers[{i}]") for i, t in enumerate(layers))
    return LayeredSoil(layers=parts, halfspace=halfspace) if parts else halfspace


def _part(kind, table: object, where: str):
    names = {f.name for f in dataclasses.fields(kind)}
    if not isinstance(table, dict) or set(table) - names:
        extra = sorted(set(table) - names) if isinstance(table, dict) else table
        raise ValueError(f"{where}: unknown key(s) {extra}; it takes {', '.join(sorted(names))}")
    try:
        return kind(**table)
    except (ArgumentError, TypeError) as error:
        raise ValueError(f"{where}: {error}") from None


# --------------------------------------------------------------------------- sampling
def draw(spec: Spec, samples: int, seed: int) -> tuple[np.ndarray, list[dict]]:
    """The samples: a matrix (samples × varied inputs) and per sample every input's value.

    Quasi-random points of scipy.stats.qmc (scrambled Latin hypercube, or scrambled Sobol'
    for ``sampling = "sobol"``, which needs a power of 2), seeded by ``seed``, through each
    input's inverse CDF; the ensemble's model index is ``floor(u n_models)``.
    """
    from scipy.stats import qmc

    varied = [d for d in spec.inputs if not d.fixed]
    dimensions = len(varied) + (1 if spec.ensemble else 0)
    rng = np.random.default_rng(seed)
    if dimensions == 0:
        unit = np.zeros((samples, 0))
    elif spec.sampling == "sobol":
        if samples & (samples - 1):
            raise ValueError(f"samples must be a power of 2 for sampling = 'sobol', got {samples}")
        unit = qmc.Sobol(dimensions, scramble=True, rng=rng).random_base2(int(math.log2(samples)))
    else:
        unit = qmc.LatinHypercube(dimensions, rng=rng).random(samples)
    unit = np.clip(unit, 1e-12, 1.0 - 1e-12)  # the normal's inverse CDF is finite inside (0, 1)
    columns = [d.ppf(unit[:, j]) for j, d in enumerate(varied)]
    if spec.ensemble:
        count = len(spec.ensemble)
        columns.append(np.minimum(np.floor(unit[:, -1] * count), count - 1))
    matrix = np.column_stack(columns) if columns else np.zeros((samples, 0))
    rows = []
    for i in range(samples):
        values = {d.name: float(d.parameters["value"]) for d in spec.inputs if d.fixed}
        values.update({name: float(matrix[i, j]) for j, name in enumerate(spec.varied)})
        if spec.ensemble:
            values[ENSEMBLE_INPUT] = int(matrix[i, -1])
        rows.append(values)
    return matrix, rows


def check_samples(spec: Spec, rows: list[dict]) -> list[dict]:
    """Every sample's predict arguments, each checked by the case layer; a ValueError naming
    the sample, its inputs and the refused value otherwise."""
    checked = []
    for index, values in enumerate(rows):
        try:
            arguments = spec.arguments(values)
            every = {**spec.fixed, **values}
            check_speed(every["speed_kmh"], arguments["soil"], name="speed_kmh", unit="km/h")
            prediction_case({**arguments, "distance": list(spec.distances)})
        except ValueError as error:
            raise ValueError(
                f"{spec.source}: sample {index} ({describe(values)}) is outside the case "
                f"layer's ranges: {error}"
            ) from None
        checked.append(arguments)
    return checked


def describe(values: dict) -> str:
    """A sample's inputs for messages: ``speed_kmh = 160, layer1_thickness = 10.2``."""
    return ", ".join(f"{k} = {v:.6g}" for k, v in values.items())
