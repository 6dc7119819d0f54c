"""RailVib: the railvib prediction as an FMI 2.0 co-simulation slave (pythonfmu 0.7).

A thin shell over :func:`railvib.predict` and :func:`railvib.signal.passage_signal`: the
parameters are the arguments of one prediction (train speed, stiffness scatter, receiver
distance, scenario, vehicle overrides, Monte-Carlo settings), the outputs its one-third-octave
band spectra and the ground velocity and acceleration of one passage in simulation time
(``v_ground``, ``a_ground``). The band spectra do not depend on time: they, and the passage's
signal (sampled at 4096 Hz, one support realisation seeded by ``seed``), are computed when
initialisation ends, and again at the first step after a parameter changed. A step then only
compares the parameter values and interpolates the signal at the step's end time t:
``v_ground(t) = v(t - passage_start + start)``, linear between samples, zero outside the
passage window, so the value at a time does not depend on the steps that led there.
``passage_start`` is tunable and needs no recomputation; ``realisations`` does not change the
signal.

Caching: predictions and signals are kept per instance and, since they are pure functions of
the parameter values, also per process for all instances (bounded, least recently used first
out; the arrays are read-only). railvib itself caches its soil transfer functions per process,
so a new train speed reuses the soil's, and a value seen before costs nothing.

Bad input never stops the host. pythonfmu turns every Python exception into ``fmi2Fatal``, which
libcosim answers by aborting the whole process, so nothing here raises to pythonfmu. Instead:

- a setter refuses a value that is out of range, not finite, of the wrong type, an unknown
  scenario, or a new value of a fixed parameter after initialisation: the value is not taken
  (the parameter keeps its last accepted value) and a message naming the variable, the value
  and the range is logged with status ``fmi2Error`` (category ``logStatusError``; importers pass
  it on when the instance was created with debug logging on). The setter itself returns
  ``fmi2OK``: pythonfmu 0.7 cannot return ``fmi2Error`` without ``fmi2Fatal``;
- while a refusal is pending nothing is computed, and every ``fmi2DoStep`` logs the message
  again and returns ``fmi2Discard`` (fmpy's ``simulate_fmu`` then stops early, without an
  exception); the same while railvib refuses the combination of accepted values;
- an accepted value of the refused parameter (for a fixed one after initialisation: its current
  value) clears its refusal, and stepping resumes.

Outputs are never NaN: a prediction that is not finite everywhere is refused like an error; the
outputs keep their last valid values, and are 0 before the first successful prediction.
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
    PREDICTION_PARAMETERS,
    SIGNAL_PARAMETERS,
    SIGNAL_SAMPLING_RATE,
    decorate,
    output_description,
)

import railvib
from railvib.bands import band_centres
from railvib.models import list_models, load_scenario
from railvib.signal import passage_signal

_TYPES = {"Real": Real, "Integer": Integer, "String": String}

#: Predictions kept per instance, and per process for all instances together (the key is every
#: parameter value; a prediction is a pure function of them, its arrays are read-only).
CACHE_SIZE = 64
SHARED_CACHE_SIZE = 256


class _Predictions:
    """A bounded map from parameter values to outputs that forgets the least recently used."""

    def __init__(self, size: int):
        self.size = size
        self._entries: OrderedDict[tuple, dict] = OrderedDict()

    def get(self, key: tuple) -> dict | None:
        outputs = self._entries.get(key)
        if outputs is not None:
            self._entries.move_to_end(key)
        return outputs

    def put(self, key: tuple, outputs: dict) -> None:
        self._entries[key] = outputs
        self._entries.move_to_end(key)
        while len(self._entries) > self.size:
            self._entries.popitem(last=False)

    def clear(self) -> None:
        self._entries.clear()


_SHARED = _Predictions(SHARED_CACHE_SIZE)
#: Ground-velocity signals, per instance and per process (a signal holds some 10^5 samples).
SIGNAL_CACHE_SIZE = 8
SHARED_SIGNAL_CACHE_SIZE = 16
_SHARED_SIGNALS = _Predictions(SHARED_SIGNAL_CACHE_SIZE)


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
        self._cache = _Predictions(CACHE_SIZE)
        self._signals = _Predictions(SIGNAL_CACHE_SIZE)
        self._signal = None
        self._ground = (0.0, 0.0)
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
            elif output.continuous:
                variability = Fmi2Variability.continuous
            else:
                variability = Fmi2Variability.discrete
            for band, name in enumerate(output.names()):
                if output.name == "f_centre":
                    getter = lambda j=band: self._centres[j]  # noqa: E731
                elif output.continuous:  # v_ground, a_ground
                    index = 0 if output.name == "v_ground" else 1
                    getter = lambda j=index: self._ground[j]  # noqa: E731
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

    def setup_experiment(self, start_time, stop_time, tolerance):
        self._start_time = float(start_time)

    def exit_initialization_mode(self):
        self._initialised = True
        if not self._refused:  # else nothing is computed: the first step discards
            if self._update():
                self._follow(getattr(self, "_start_time", 0.0))

    def do_step(self, current_time, step_size):
        if self._refused:
            for message in self._refused.values():
                self._error(f"step refused at t = {current_time:g} s: {message}")
            return False
        if not self._update():
            return False
        self._follow(current_time + step_size)
        return True

    def terminate(self):
        self._cache.clear()
        self._signals.clear()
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
        return tuple(self._values[name] for name in PREDICTION_PARAMETERS)

    def _signal_key(self) -> tuple:
        return tuple(self._values[name] for name in SIGNAL_PARAMETERS)

    # ------------------------------------------------------------------------------------------
    # Prediction
    # ------------------------------------------------------------------------------------------

    def _update(self) -> bool:
        """Make the outputs those of the current parameters; False (and a log) if impossible."""
        key = self._key()
        if key == self._computed_key:
            return True
        if self._failure is not None and self._failure[0] == key:
            self._error(self._failure[1])
            return False
        try:
            scenario = self._scenario(self._values["scenario"])
            source = str(getattr(scenario, "source", ""))
            shared_key = (source, key)
            outputs = self._cache.get(key) or _SHARED.get(shared_key)
            if outputs is None:
                started = time.perf_counter()
                outputs = self._predict(scenario)
                elapsed = time.perf_counter() - started
                self._log(f"computed the prediction for {self._describe()} in {elapsed:.3f} s")
                _SHARED.put(shared_key, outputs)
        except Exception as error:  # railvib refuses the combination, or fails
            message = (
                f"railvib.predict refused the parameters ({self._describe()}): "
                f"{type(error).__name__}: {error}; the outputs keep their last valid values "
                "(fmi2DoStep returns fmi2Discard until a parameter changes)"
            )
            self._failure = (key, message)
            self._error(message)
            return False
        signal_key = self._signal_key()
        try:
            signal = self._signals.get(signal_key) or _SHARED_SIGNALS.get((source, signal_key))
            if signal is None:
                started = time.perf_counter()
                signal = self._synthesise(scenario)
                elapsed = time.perf_counter() - started
                self._log(
                    f"computed the ground-velocity signal for {self._describe()} in "
                    f"{elapsed:.3f} s ({signal.time.size} samples, {signal.duration:.3f} s)"
                )
                _SHARED_SIGNALS.put((source, signal_key), signal)
        except Exception as error:
            message = (
                f"railvib.signal.passage_signal refused the parameters ({self._describe()}): "
                f"{type(error).__name__}: {error}; the outputs keep their last valid values "
                "(fmi2DoStep returns fmi2Discard until a parameter changes)"
            )
            self._failure = (key, message)
            self._error(message)
            return False
        self._cache.put(key, outputs)
        self._signals.put(signal_key, signal)
        self._out = outputs
        self._signal = signal
        self._computed_key = key
        self._failure = None
        return True

    def _synthesise(self, scenario):
        """The ground-velocity signal of the current parameters (railvib.signal)."""
        values = self._values
        signal = passage_signal(
            scenario=scenario,
            speed=values["train_speed"],
            stiffness_scatter=values["stiffness_scatter"],
            distance=values["distance"],
            wheelset_mass=values["wheelset_mass"] or None,
            axle_load=values["axle_load"] or None,
            seed=values["seed"],
            sampling_rate=SIGNAL_SAMPLING_RATE,
        )
        if not (np.all(np.isfinite(signal.velocity)) and np.all(np.isfinite(signal.acceleration))):
            raise ValueError("the ground-velocity signal is not finite")
        return signal

    def _follow(self, t: float) -> None:
        """Set v_ground and a_ground to the signal at simulation time ``t`` (s).

        Signal time tau = t - passage_start + start: the passage window [start, end] of the
        signal begins at passage_start. Linear between samples, zero outside the window: a
        function of t alone, so the host's step size cannot change it.
        """
        signal = self._signal
        if signal is None:
            return
        tau = t - self._values["passage_start"]  # seconds into the passage window
        position = tau * signal.sampling_rate
        last = signal.time.size - 1
        if not 0.0 <= position <= last:
            self._ground = (0.0, 0.0)
            return
        k = min(int(position), last - 1)
        w = position - k
        v, a = signal.velocity, signal.acceleration
        self._ground = (
            float((1.0 - w) * v[k] + w * v[k + 1]),
            float((1.0 - w) * a[k] + w * a[k + 1]),
        )

    def _predict(self, scenario) -> dict:
        values = self._values
        realisations = values["realisations"]
        prediction = railvib.predict(
            scenario=scenario,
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
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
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
