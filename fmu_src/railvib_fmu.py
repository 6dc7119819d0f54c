"""RailVib: the railvib prediction as an FMI 2.0 co-simulation slave (pythonfmu 0.7).

A thin shell over :func:`railvib.predict`: the parameters are the arguments of one prediction
(train speed, stiffness scatter, receiver distance, scenario, vehicle overrides, Monte-Carlo
settings), the outputs its one-third-octave band spectra. Nothing changes with time: the outputs
are computed when initialisation ends and again at the first step after a parameter changed;
a step without a change only compares the parameters with those of the last prediction.

Bad input never stops the host. pythonfmu turns every Python exception into ``fmi2Fatal``, which
some importers (libcosim) answer by aborting the whole process, so nothing here raises to
pythonfmu. Instead:

- a setter refuses a value that is out of range, not finite, of the wrong type, an unknown
  scenario, or a fixed parameter set after initialisation: the value is not taken (the parameter
  keeps its last accepted value), and a message naming the variable, the value and the range is
  logged with status ``fmi2Error`` (category ``logStatusError``; importers show it when the
  instance was created with debug logging on);
- while a refusal is pending, and while railvib refuses the combination of accepted parameters
  (e.g. a train speed above 0.85 of the soil's slowest shear-wave velocity), every ``fmi2DoStep``
  logs the message again and returns ``fmi2Discard``; the outputs keep their last valid values;
- setting an accepted value of the refused parameter clears its refusal, and stepping resumes.

Outputs are never NaN: a prediction that is not finite everywhere is refused like an error, and
before the first successful prediction the outputs are 0.
"""

from __future__ import annotations

import sys
import time
from collections import OrderedDict

import numpy as np
from pythonfmu import (
    DefaultExperiment,
    Fmi2Causality,
    Fmi2Slave,
    Fmi2Variability,
    Integer,
    Real,
    String,
)
from pythonfmu.enums import Fmi2Status
from railvib_fmu_spec import (
    MODEL_NAME,
    N_BANDS,
    OUTPUTS,
    PARAMETER,
    PARAMETERS,
    decorate,
    output_description,
)

import railvib
from railvib.bands import band_centres
from railvib.models import list_models, load_scenario

_TYPES = {"Real": Real, "Integer": Integer, "String": String}

#: Predictions kept per instance (the key is every parameter value).
CACHE_SIZE = 64


def _scenario_names() -> list[str]:
    return sorted(list_models()["scenarios"])


class RailVib(Fmi2Slave):
    author = "railvib"
    description = (
        "Train-induced ground vibration (Auersch 2022) in one-third-octave bands 1-250 Hz: "
        "ground velocity at a distance from the track, static and dynamic parts, dynamic axle "
        "loads"
    )
    license = "MIT"
    version = railvib.__version__

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.modelName = MODEL_NAME
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.1)
        self._forget_duplicate_resource_paths()

        self._values = {parameter.name: parameter.start for parameter in PARAMETERS}
        self._refused: dict[str, str] = {}
        self._initialised = False
        self._computed_key: tuple | None = None
        self._failure: tuple[tuple, str] | None = None
        self._cache: OrderedDict[tuple, dict] = OrderedDict()
        self._scenarios: dict[str, object] = {}
        self._centres = np.asarray(band_centres(), dtype=float)
        zeros = np.zeros(N_BANDS)
        self._out = {"total": zeros, "dynamic": zeros, "static": zeros, "load": zeros, "rms": 0.0}

        for parameter in PARAMETERS:
            variable = _TYPES[parameter.kind](
                parameter.name,
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.tunable if parameter.tunable else Fmi2Variability.fixed,
                description=parameter.description,
                getter=lambda name=parameter.name: self._values[name],
                setter=lambda value, name=parameter.name: self._set(name, value),
            )
            self.register_variable(variable)
        keys = {
            "v_total": "total",
            "v_dynamic": "dynamic",
            "v_static": "static",
            "F_dynamic": "load",
        }
        for output in OUTPUTS:
            if output.constant:
                variability = Fmi2Variability.constant
            else:
                variability = Fmi2Variability.discrete
            for band, name in enumerate(output.names()):
                if output.name == "f_centre":
                    getter = lambda j=band: self._centres[j]  # noqa: E731
                elif output.banded:
                    getter = lambda key=keys[output.name], j=band: self._out[key][j]  # noqa: E731
                else:
                    getter = lambda: self._out["rms"]  # noqa: E731
                self.register_variable(
                    Real(
                        name,
                        causality=Fmi2Causality.output,
                        variability=variability,
                        description=output_description(output, band + 1 if output.banded else None),
                        getter=getter,
                    )
                )

    # ------------------------------------------------------------------------------------------
    # FMI
    # ------------------------------------------------------------------------------------------

    def to_xml(self, model_options=None):
        root = super().to_xml(model_options or {})
        return decorate(root)

    def exit_initialization_mode(self):
        self._initialised = True
        self._update()  # a pending refusal was logged by its setter; the first step discards

    def do_step(self, current_time, step_size):
        if self._refused:
            for message in self._refused.values():
                self._error(f"step refused at t = {current_time:g} s: {message}")
            return False
        return self._update(current_time)

    def terminate(self):
        self._cache.clear()
        self._scenarios.clear()

    # ------------------------------------------------------------------------------------------
    # Parameters
    # ------------------------------------------------------------------------------------------

    def _set(self, name: str, value: object) -> None:
        parameter = PARAMETER[name]
        try:
            if self._initialised and not parameter.tunable and value != self._values[name]:
                raise ValueError(
                    f"{name} = {parameter.format(value)} refused: {name} is a fixed parameter, "
                    "it can only be set before initialisation ends"
                )
            accepted = parameter.check(value)
            if name == "scenario":
                self._scenario(accepted)
        except ValueError as error:
            message = (
                f"{error}; {name} keeps {parameter.format(self._values[name])}"
                " (fmi2DoStep returns fmi2Discard until a valid value is set)"
            )
            self._refused[name] = message
            self._error(message)
            return
        self._refused.pop(name, None)
        self._values[name] = accepted

    def _scenario(self, name: str):
        """The scenario ``name``, loaded once per instance; ValueError for unknown names."""
        scenario = self._scenarios.get(name)
        if scenario is None:
            names = _scenario_names()
            if name not in names:
                raise ValueError(
                    f"scenario = {name!r} refused: not a scenario in the bundled models/; "
                    f"one of: {', '.join(names)}"
                )
            try:
                scenario = load_scenario(name)
            except (ValueError, OSError) as error:
                raise ValueError(f"scenario = {name!r} refused: {error}") from None
            self._scenarios[name] = scenario
        return scenario

    def _key(self) -> tuple:
        return tuple(self._values[parameter.name] for parameter in PARAMETERS)

    # ------------------------------------------------------------------------------------------
    # Prediction
    # ------------------------------------------------------------------------------------------

    def _update(self, current_time: float | None = None) -> bool:
        """Make the outputs those of the current parameters; False (and a log) if impossible."""
        key = self._key()
        if key == self._computed_key:
            return True
        if self._failure is not None and self._failure[0] == key:
            self._error(self._failure[1])
            return False
        outputs = self._cache.get(key)
        if outputs is None:
            started = time.perf_counter()
            try:
                outputs = self._predict()
            except Exception as error:  # railvib refuses the combination, or fails
                message = (
                    f"railvib.predict refused the parameters ({self._describe()}): "
                    f"{type(error).__name__}: {error}; the outputs keep their last valid values "
                    "(fmi2DoStep returns fmi2Discard until a parameter changes)"
                )
                self._failure = (key, message)
                self._error(message)
                return False
            self._log(f"prediction for {self._describe()} in {time.perf_counter() - started:.3f} s")
            self._cache[key] = outputs
            while len(self._cache) > CACHE_SIZE:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
        self._out = outputs
        self._computed_key = key
        self._failure = None
        return True

    def _predict(self) -> dict:
        values = self._values
        realisations = values["realisations"]
        prediction = railvib.predict(
            scenario=self._scenario(values["scenario"]),
            speed=values["train_speed"],
            stiffness_scatter=values["stiffness_scatter"],
            distance=values["distance"],
            wheelset_mass=values["wheelset_mass"] or None,
            axle_load=values["axle_load"] or None,
            method="monte-carlo" if realisations > 0 else "expectation",
            realisations=max(realisations, 1),
            seed=values["seed"],
        )
        outputs = {
            "total": np.array(prediction.total, dtype=float).reshape(N_BANDS),
            "dynamic": np.array(prediction.dynamic, dtype=float).reshape(N_BANDS),
            "static": np.array(prediction.static, dtype=float).reshape(N_BANDS),
            "load": np.array(prediction.dynamic_load, dtype=float).reshape(N_BANDS),
        }
        outputs["rms"] = float(np.sqrt(np.sum(outputs["total"] ** 2)))
        for name, value in outputs.items():
            if not np.all(np.isfinite(value)):
                raise ValueError(f"the prediction is not finite ({name})")
        return outputs

    def _describe(self) -> str:
        return ", ".join(
            f"{parameter.name} = {parameter.format(self._values[parameter.name])}"
            for parameter in PARAMETERS
        )

    # ------------------------------------------------------------------------------------------
    # Logging and housekeeping
    # ------------------------------------------------------------------------------------------

    def _error(self, message: str) -> None:
        self.log(f"{self.instance_name}: {message}", Fmi2Status.error)

    def _log(self, message: str) -> None:
        self.log(f"{self.instance_name}: {message}", Fmi2Status.ok)

    def _forget_duplicate_resource_paths(self) -> None:
        """pythonfmu puts resources/ in front of sys.path per instance; keep one entry."""
        if not self.resources:
            return
        seen = [i for i, entry in enumerate(sys.path) if entry == self.resources]
        for index in reversed(seen[1:]):
            del sys.path[index]
