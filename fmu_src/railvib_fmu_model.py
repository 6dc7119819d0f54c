"""The model side of RailVib.fmu, shared by its FMI 2.0 and FMI 3.0 slaves.

:class:`RailVibModel` is everything the two FMUs have in common, written once: the parameter
values (declared once, in ``railvib_fmu_spec.PARAMETERS``) and the refusal of bad ones, the
prediction behind the band outputs, the lazily made passage signal behind ``v_ground`` and
the assessment outputs, and the FMU state. It knows nothing of pythonfmu: each FMI version has
a thin adaptor (``railvib_fmu_slave.py`` for pythonfmu 0.7's FMI 2.0, ``railvib_fmu3_slave.py``
for pythonfmu3's FMI 3.0) that registers the variables in its version's form, passes the
wrapper's calls on, and provides :meth:`RailVibModel._error` and :meth:`RailVibModel._log`.

When things are computed:

- the band spectra, when initialisation ends and at the first step after a parameter changed;
- the passage's signal (4096 Hz, one support realisation seeded by ``seed``) only when a host
  first reads ``v_ground`` or ``a_ground`` (or an assessment output) for the current
  parameters: a host that reads only the bands never pays for it. ``v_ground(t) = v(start + t
  - passage_start)`` at the time t of the last communication point (with passage_start as it
  was then), linear between samples, zero outside the passage window, so the value at a time
  does not depend on the steps that led there. ``passage_start`` is tunable and needs no
  recomputation; ``realisations`` does not change the signal.

Models and code: an instance reads the scenarios of ITS OWN ``resources/models`` (or of
``$RAILVIB_MODELS`` if the host sets it) when it is created (the tables of the one it runs at
its first prediction), and uses the railvib bundled in its build, loaded privately by the
entry module: never a railvib the host imported, nor another build's.

Caching: the instance keeps only the outputs of its last prediction and signal; predictions,
signals and every table under them are kept by railvib's one cache (per process and build,
bounded in bytes, :func:`railvib.clear_caches`), so a value seen before costs nothing.

FMU state: the parameter values, refusals, the time of the last communication point and the
outputs; in memory also the signal itself. A serialised state holds the parameters, from which
the signal is made again (same seed, same signal) when it is read.

Bad input never stops the host. Both wrappers turn every Python exception into a fatal status
(and pythonfmu3's then uses objects it has released), so nothing here raises to them:

- a setter refuses a value that is out of range, not finite, of the wrong type, an unknown
  scenario, or a new value of a fixed parameter after initialisation: the value is not taken
  (the parameter keeps its last accepted value) and a message naming the variable, the value
  and the range is logged with status Error, whatever ``loggingOn`` says. The setter itself
  returns OK: neither wrapper can return Error from a setter without a fatal status;
- while a refusal is pending nothing is computed, and every step logs the message again and
  returns Discard; the same while railvib refuses the combination of accepted values;
- an accepted value of the refused parameter (for a fixed one after initialisation: its current
  value) clears its refusal, and stepping resumes.

Outputs are never NaN: a prediction that is not finite everywhere is refused like an error; the
outputs keep their last valid values, and are 0 before the first successful prediction.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import sys
import time
from pathlib import Path

import numpy as np
from railvib_fmu_host import import_everything as _import_package
from railvib_fmu_spec import (
    CASE_NUMBERS,
    MODEL_NAME,
    N_BANDS,
    PARAMETER,
    PARAMETERS,
    PREDICTION_PARAMETERS,
    SIGNAL_PARAMETERS,
    SIGNAL_SAMPLING_RATE,
    STRING_LIMIT,
)

import railvib
from railvib.analyses.assess import kb_f, vdb_max
from railvib.engine.case import check_fmu_argument, check_scenario_name, fmu_case
from railvib.engine.excitation import roughness_spectrum
from railvib.engine.predict import predict_case
from railvib.engine.signal import passage_signal_case
from railvib.io.buildings import load_building
from railvib.io.models import (
    ENVIRONMENT_VARIABLE,
    load_scenario,
    load_soil,
    load_track,
    model_names,
    using_models,
)
from railvib.physics.bands import band_centres

#: What a model's name (a soil, a building, a track) looks like (anything else must be an
#: absolute path).
_SOIL_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")

#: Version of the serialised FMU state (``_fmu_state_to_bytes``).
STATE_FORMAT = 1

#: Outputs that follow the passage's signal (made when first read).
PASSAGE_OUTPUTS = ("v_ground", "a_ground", "KB_F", "KB_Fmax", "VdB_max")
#: The floor's outputs of the passage (0 without a building).
FLOOR_OUTPUTS = ("LpA_max", "KB_Fmax_floor", "VdB_max_floor")
PASSAGE_OUTPUTS += FLOOR_OUTPUTS
#: The banded outputs and the key of each in the instance's outputs.
BAND_KEYS = {"v_total": "total", "v_dynamic": "dynamic", "v_static": "static"}
BAND_KEYS.update({"F_dynamic": "load", "v_floor": "floor", "Lp": "noise"})
#: KB_F is evaluated this long past the passage window, s (8 tau: it decays to 2 % of its value)
KB_TAIL = 1.0


def import_everything() -> list[str]:
    """Import every railvib module now (see ``railvib_fmu_host.import_everything``)."""
    return _import_package(railvib)


def build_mismatch(build: dict, loaded: list[dict]) -> str | None:
    """Why ``build`` cannot run in this process, or None; the message names both sides.

    A build is refused when this interpreter is older than the one it was built with, when its
    numpy major version differs from the running numpy's, or when another build loaded in this
    process came with another version of the same wrapper package (the builds share that
    package, imported once). An FMI 2 and an FMI 3 build (pythonfmu and pythonfmu3) may share
    the process.
    """
    running = f"{sys.version_info.major}.{sys.version_info.minor}"
    built = build.get("python", running)
    if tuple(map(int, built.split("."))) > sys.version_info[:2]:
        return (
            f"RailVib.fmu build {build['build_id']} was built with Python {built} and needs "
            f"Python >= {built}; this host runs Python {running} ({sys.executable})"
        )
    numpy_built = str(build.get("numpy", np.__version__))
    if numpy_built.partition(".")[0] != np.__version__.partition(".")[0]:
        return (
            f"RailVib.fmu build {build['build_id']} was built with numpy {numpy_built}; this "
            f"host's numpy is {np.__version__} (another major version)"
        )
    package = build.get("wrapper", "pythonfmu")
    for other in loaded:
        if other.get("wrapper", "pythonfmu") != package:
            continue
        if other.get("pythonfmu") != build.get("pythonfmu"):
            return (
                f"RailVib.fmu build {build['build_id']} ({package} {build.get('pythonfmu')}) "
                f"cannot share this process with build {other['build_id']} ({package} "
                f"{other.get('pythonfmu')}), already loaded here: their FMI wrappers differ"
            )
    return None


def models_folder(resources: str | None) -> Path | None:
    """``$RAILVIB_MODELS`` if set, else ``<resources>/models`` (None outside an FMU)."""
    configured = os.environ.get(ENVIRONMENT_VARIABLE, "")
    if configured:
        return Path(configured).expanduser()
    if resources:
        return Path(resources) / "models"
    return None


def load_scenarios(folder: Path | None) -> dict:
    """Every scenario in ``folder`` (read now), as ``{name: Scenario or error text}``; not their
    precomputed tables (0.1 s each): see :meth:`RailVibModel._scenario`."""
    with using_models(folder):
        scenarios: dict[str, object] = {}
        for name in model_names("scenarios"):
            try:
                scenarios[name] = load_scenario(name, tables=False)
            except (ValueError, OSError) as error:
                scenarios[name] = str(error)
        return scenarios


class _Passage:
    """The signal behind v_ground with its assessment values (railvib.analyses.assess).

    ``KB_F`` at seconds ``tau`` into the passage window: the running KB_F of the signal,
    evaluated over the window and :data:`KB_TAIL` of silence after it, linear between samples,
    0 outside; ``KB_Fmax`` and ``VdB_max`` are the maxima over that record.
    """

    def __init__(self, signal):
        self.signal = signal
        rate = signal.sampling_rate
        record = np.concatenate([signal.velocity, np.zeros(int(round(KB_TAIL * rate)))])
        self.kb = kb_f(record, rate)
        self.kb.setflags(write=False)
        self.kb_max = float(np.max(self.kb))
        self.vdb_max = float(vdb_max(record, rate))
        self.floor = dict.fromkeys(FLOOR_OUTPUTS, 0.0)
        if signal.floor_velocity is not None:
            floor = np.concatenate([signal.floor_velocity, np.zeros(int(round(KB_TAIL * rate)))])
            self.floor = {
                "LpA_max": float(np.max(signal.room_level_A)),
                "KB_Fmax_floor": float(np.max(kb_f(floor, rate))),
                "VdB_max_floor": float(vdb_max(floor, rate)),
            }
        values = {"KB_Fmax": self.kb_max, "VdB_max": self.vdb_max, **self.floor}
        for name, value in values.items():
            if not np.isfinite(value):
                raise ValueError(f"{name} of the ground-velocity signal is not finite")

    def value(self, name: str, tau: float) -> float:
        if name == "KB_Fmax":
            return self.kb_max
        if name == "VdB_max":
            return self.vdb_max
        if name in self.floor:
            return self.floor[name]
        signal = self.signal
        if name == "KB_F":
            position = tau * signal.sampling_rate
            if not 0.0 <= position <= self.kb.size - 1:
                return 0.0
            k = min(int(position), self.kb.size - 2)
            w = position - k
            return float((1.0 - w) * self.kb[k] + w * self.kb[k + 1])
        v, a = signal.at(signal.start + tau)
        return float(v if name == "v_ground" else a)


def _check_string(name: str, value: object) -> None:
    """Refuse what is not FMI text of 1 to :data:`STRING_LIMIT` characters (ValueError)."""
    if not isinstance(value, str) or not value:
        raise ValueError(f"{name} = {value!r} refused: must be a non-empty string")
    if len(value) > STRING_LIMIT:
        raise ValueError(
            f"{name} = {value[:40]!r}... ({len(value)} characters) refused: at most "
            f"{STRING_LIMIT} characters"
        )


class RailVibModel:
    """The model side of a RailVib slave (see the module docstring); a mixin of the adaptors.

    The adaptor calls :meth:`_init_model` in its constructor (after its wrapper's base class
    set ``instance_name`` and ``resources``) and sets :attr:`fmi` (``"fmi2"`` or ``"fmi3"``, the
    prefix of the FMI functions its messages name). It provides ``_error(message)`` (an error
    that must reach the host whatever ``loggingOn`` says) and ``_log(message)`` (information,
    passed on only with debug logging).
    """

    fmi = "fmi2"

    def _init_model(self) -> None:
        self._models = models_folder(self.resources)
        self._scenarios = load_scenarios(self._models)
        self._with_tables: set[str] = set()  # the scenarios whose tables were added
        self._roughness = {"paper": "paper"}  # unevenness value -> what predict takes
        self._soils = {"": None}  # soil value -> the soil (None: the scenario's)
        self._buildings = {"": None}  # building value -> the building (None: the free field)
        self._tracks = {"": None}  # track value -> the track (None: the scenario's)
        self._values = {parameter.name: parameter.start_value for parameter in PARAMETERS}
        self._refused: dict[str, str] = {}
        self._initialised = False
        self._time = 0.0  # the last communication point, s
        self._tau = 0.0  # seconds into the passage window then (passage_start of that point)
        self._computed_key: tuple | None = None
        self._case_of: tuple | None = None  # (key, the case of those values)
        self._failure: tuple[tuple, str] | None = None
        self._signal = None
        self._signal_key: tuple | None = None
        self._centres = np.asarray(band_centres(), dtype=float)
        self._centres.setflags(write=False)
        zeros = np.zeros(N_BANDS)
        zeros.setflags(write=False)
        self._out = {
            **dict.fromkeys(("total", "dynamic", "static", "load", "floor", "noise"), zeros),
            "rms": 0.0,
        }

    def _error(self, message: str) -> None:  # pragma: no cover - the adaptors define it
        raise NotImplementedError

    def _log(self, message: str) -> None:  # pragma: no cover - the adaptors define it
        raise NotImplementedError

    # ------------------------------------------------------------------------------------------
    # The FMI life cycle (called by the adaptors)
    # ------------------------------------------------------------------------------------------

    def _start(self, start_time: float) -> None:
        self._time = float(start_time)

    def _exit_initialisation(self) -> None:
        self._initialised = True
        self._tau = self._time - self._values["passage_start"]
        self._check_storey()
        if not self._refused:  # else nothing is computed: the first step discards
            self._update()

    def _step(self, current_time: float, step_size: float) -> bool:
        """One communication step; False (Discard) while refused or railvib refuses."""
        if self._refused:
            for message in self._refused.values():
                self._error(f"step refused at t = {current_time:g} s: {message}")
            return False
        if not self._update():
            return False
        self._time = current_time + step_size
        self._tau = self._time - self._values["passage_start"]
        return True

    def _terminate(self) -> None:
        self._signal, self._signal_key = None, None  # made again if read after terminating

    # ------------------------------------------------------------------------------------------
    # Outputs
    # ------------------------------------------------------------------------------------------

    def _output(self, name: str):
        """The output ``name``: an array of the bands for a banded one, else a float."""
        if name == "f_centre":
            return self._centres
        if name in BAND_KEYS:
            return self._out[BAND_KEYS[name]]
        if name in PASSAGE_OUTPUTS:
            return self._passage_output(name)
        return self._out["rms"]  # v_rms

    def _passage_output(self, name: str) -> float:
        """An output of the passage's signal (see :class:`_Passage`); 0 if there is none."""
        passage = self._current_signal()
        if passage is None:
            return 0.0
        return passage.value(name, self._tau)

    # ------------------------------------------------------------------------------------------
    # FMU state
    # ------------------------------------------------------------------------------------------

    def _get_fmu_state(self) -> dict:
        return {
            "format": STATE_FORMAT,
            "model": MODEL_NAME,
            "version": railvib.__version__,
            "values": dict(self._values),
            "refused": dict(self._refused),
            "initialised": self._initialised,
            "time": self._time,
            "tau": self._tau,
            "computed_key": self._computed_key,
            "failure": self._failure,
            "out": self._out,
            "signal": (self._signal_key, self._signal),
        }

    def _set_fmu_state(self, state) -> None:
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            self._error(f"{self.fmi}SetFMUstate: not a RailVib FMU state of this version; ignored")
            return
        self._values = {k: _hashable(v) for k, v in state["values"].items()}
        self._refused = dict(state["refused"])
        self._initialised = bool(state["initialised"])
        self._time = float(state["time"])
        self._tau = float(state["tau"])
        key = state["computed_key"]
        self._computed_key = _hashable(key) if key is not None else None
        failure = state["failure"]
        self._failure = (_hashable(failure[0]), failure[1]) if failure is not None else None
        self._out = state["out"]
        self._signal_key, self._signal = state["signal"]

    @staticmethod
    def _fmu_state_to_bytes(state: dict) -> bytes:
        plain = dict(state)
        out = state["out"]
        plain["out"] = {k: v if k == "rms" else np.asarray(v).tolist() for k, v in out.items()}
        plain["signal"] = None  # made again from the parameters when it is read
        return json.dumps(plain, allow_nan=False).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data: bytes) -> dict:
        try:
            state = json.loads(bytes(data).decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            return {"format": None}
        if not isinstance(state, dict) or state.get("model") != MODEL_NAME:
            return {"format": None}
        out = state.get("out", {})
        for name, value in out.items():
            if name != "rms":
                out[name] = np.asarray(value, dtype=float)
                out[name].setflags(write=False)
        state["signal"] = (None, None)
        return state

    # ------------------------------------------------------------------------------------------
    # Parameters
    # ------------------------------------------------------------------------------------------

    def _value(self, name: str, element: int | None = None):
        """The value of parameter ``name`` (of its element ``element``, 0-based)."""
        value = self._values[name]
        return value if element is None else value[element]

    def _set(self, name: str, value: object, element: int | None = None) -> None:
        """Set parameter ``name`` (or its element ``element``, 0-based) to ``value``, or refuse.

        A refusal is filed under the variable the host set (``name``, or FMI 2's
        ``name[element + 1]``): an accepted value of the same variable clears it, and an
        accepted whole array clears the refusals of its elements too.
        """
        parameter = PARAMETER[name]
        label = name if element is None else f"{name}[{element + 1}]"
        current = self._value(name, element)
        try:
            if self._initialised and not parameter.tunable and not _same(value, current):
                raise ValueError(
                    f"{label} = {parameter.format(value)} refused: {name} is a fixed parameter, "
                    "it can only be set before initialisation ends"
                )
            accepted = self._checked(parameter, value, label)
        except ValueError as error:
            self._refuse(label, str(error), current, parameter)
            return
        self._refused.pop(label, None)
        if element is None:
            if parameter.size > 1:
                for key in [key for key in self._refused if key.startswith(f"{name}[")]:
                    del self._refused[key]
            self._values[name] = accepted
        else:
            values = list(self._values[name])
            values[element] = accepted
            self._values[name] = tuple(values)

    def _checked(self, parameter, value: object, label: str) -> object:
        """``value`` of ``parameter`` as accepted; ValueError naming it, the value and the range.

        Numbers are checked by the case layer (``railvib.engine.case.check_fmu_argument``, the check
        of :func:`railvib.fmu_case`) under the variable's name (each element of an array under
        ``name[i]``); a String must be FMI text of at most :data:`STRING_LIMIT` characters, then
        what its own check (:attr:`_STRING_CHECKS`) accepts.
        """
        if parameter.kind != "String":
            if parameter.size > 1 and label == parameter.name:  # a whole array
                if np.ndim(value) != 1 or len(value) != parameter.size:
                    raise ValueError(
                        f"{label} refused: {parameter.size} values needed, got {np.size(value)}"
                    )
                return tuple(
                    check_fmu_argument(parameter.argument, v, name=f"{label}[{i}]")
                    for i, v in enumerate(value, start=1)
                )
            return check_fmu_argument(parameter.argument, value, name=label)
        if parameter.name in ("soil", "building", "track") and value == "":
            return value  # the scenario's own soil and track; no building
        _check_string(parameter.name, value)
        getattr(self, self._STRING_CHECKS[parameter.name])(value)
        return value

    #: The check of each String parameter's value beyond FMI text (a method name): it raises
    #: ValueError with the message, and reads now what the value names.
    _STRING_CHECKS = {
        "scenario": "_scenario",
        "unevenness": "_read_unevenness",
        "soil": "_soil",
        "building": "_building",
        "track": "_track",
    }

    def _refuse(self, label: str, reason: str, kept: object, parameter) -> None:
        message = (
            f"{reason}; {label} keeps {parameter.format(kept)}"
            f" ({self.fmi}DoStep returns {self.fmi}Discard until a valid value is set)"
        )
        self._refused[label] = message
        self._error(message)

    def _refuse_undecodable(self, name: str) -> None:
        """Refuse a String value of ``name`` that the wrapper could not decode as UTF-8."""
        self._refuse(
            name,
            f"{name} refused: the value is not valid UTF-8 text "
            f"(at most {STRING_LIMIT} characters of a scenario name)",
            self._values[name],
            PARAMETER[name],
        )

    def _scenario(self, name: str):
        """The scenario ``name`` read when the instance was made; ValueError if unknown. Its
        precomputed tables (from this instance's models) are added to railvib's cache at the
        first call; if they cannot be read, the prediction computes the same values."""
        scenario = self._scenarios[check_scenario_name(name, self._scenarios)]
        if isinstance(scenario, str):  # the file is there but broken
            raise ValueError(f"scenario = {name!r} refused: {scenario}")
        if name not in self._with_tables:
            self._with_tables.add(name)
            try:
                with using_models(self._models):
                    load_scenario(name)
            except (ValueError, OSError) as error:
                self._log(f"the precomputed tables of scenario {name!r} were not read: {error}")
        return scenario

    def _read_unevenness(self, value: str):
        """The spectrum ``value`` names, read when first set (the files may not outlive the
        instance) or when a restored FMU state brings a value this instance never read."""
        if value not in self._roughness:
            try:
                with using_models(self._models):
                    self._roughness[value] = roughness_spectrum(value)
            except (ValueError, OSError) as error:
                raise ValueError(f"unevenness = {value!r} refused: {error}") from None
        return self._roughness[value]

    def _soil(self, value: str):
        """The soil ``value`` names (None: the scenario's), read when first set (the file may not
        outlive the instance); ValueError naming the value if it cannot be read."""
        return self._model_file("soil", value, load_soil, self._soils)

    def _building(self, value: str):
        """The building ``value`` names (None: none), read when first set; ValueError naming
        the value if it cannot be read."""
        return self._model_file("building", value, load_building, self._buildings)

    def _track(self, value: str):
        """The track ``value`` names (None: the scenario's), read when first set; ValueError
        naming the value if it cannot be read."""
        return self._model_file("track", value, load_track, self._tracks)

    def _model_file(self, kind: str, value: str, load, read: dict):
        """The model of ``kind`` that ``value`` names: a name in the FMU's models/<kind>s or an
        absolute path, read with ``load`` into ``read`` when first set."""
        if value not in read:
            if not (Path(value).is_absolute() or _SOIL_NAME.fullmatch(value)):
                raise ValueError(
                    f"{kind} = {value!r} refused: must be a name in models/{kind}s or the "
                    f"absolute path of a {kind} file"
                )
            try:
                with using_models(self._models):
                    read[value] = load(Path(value) if Path(value).is_absolute() else value)
            except (ValueError, OSError) as error:
                raise ValueError(f"{kind} = {value!r} refused: {error}") from None
        return read[value]

    def _check_storey(self) -> None:
        """Refuse ``storey`` beyond the building's storeys (when initialisation ends: the two
        fixed parameters may be set in any order before)."""
        try:
            building = self._building(self._values["building"])
        except ValueError:
            return  # the building's own refusal is pending already
        storey = self._values["storey"]
        limit = building.storeys if building is not None else 1
        if not 1 <= storey <= limit:
            label = self._values["building"] or "no building (the free field)"
            self._refuse(
                "storey",
                f"storey = {storey} refused: must lie in [1, {limit}] for {label}",
                storey,
                PARAMETER["storey"],
            )

    def _key(self) -> tuple:
        return tuple(self._values[name] for name in PREDICTION_PARAMETERS)

    # ------------------------------------------------------------------------------------------
    # Prediction and signal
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
            outputs = self._timed("the prediction", self._predict)
        except Exception as error:  # railvib refuses the combination, or fails
            message = (
                f"railvib.predict refused the parameters ({self._describe()}): "
                f"{type(error).__name__}: {error}; the outputs keep their last valid values "
                f"({self.fmi}DoStep returns {self.fmi}Discard until a parameter changes)"
            )
            self._failure = (key, message)
            self._error(message)
            return False
        self._out = outputs
        self._computed_key = key
        self._failure = None
        return True

    def _current_signal(self):
        """The signal of the current parameters, made when first needed (None if impossible)."""
        if self._computed_key is None or self._computed_key != self._key():
            return None  # no valid prediction for these values: the outputs hold
        key = tuple(self._values[name] for name in SIGNAL_PARAMETERS)
        if key == self._signal_key:
            return self._signal
        try:
            signal = _Passage(self._timed("the ground-velocity signal", self._synthesise))
        except Exception as error:
            message = (
                f"railvib.passage_signal refused the parameters ({self._describe()}): "
                f"{type(error).__name__}: {error}; v_ground and a_ground read 0 "
                f"(the next {self.fmi}DoStep returns {self.fmi}Discard)"
            )
            self._failure = (self._key(), message)
            self._computed_key = None
            self._error(message)
            return None
        self._signal, self._signal_key = signal, key
        return signal

    def _timed(self, what: str, compute):
        """``compute()``, logged: computed (and in how long), or from railvib's one cache."""
        misses = railvib.cache_info()["misses"]
        started = time.perf_counter()
        result = compute()
        elapsed = time.perf_counter() - started
        if railvib.cache_info()["misses"] > misses:
            self._log(f"computed {what} for {self._describe()} in {elapsed:.3f} s")
        else:
            self._log(f"took {what} for {self._describe()} from railvib's cache")
        return result

    def _case(self):
        """The case of the current parameter values, made by the case layer
        (:func:`railvib.engine.case.fmu_case`) once per change of them (the prediction and the
        signal of the same values share it)."""
        key = self._key()
        if self._case_of is not None and self._case_of[0] == key:
            return self._case_of[1]
        values = self._values
        scenario = self._scenario(values["scenario"])
        soil = self._soil(values["soil"])
        case = fmu_case(
            scenario=scenario if soil is None else dataclasses.replace(scenario, soil=soil),
            **{parameter.argument: values[parameter.name] for parameter in CASE_NUMBERS},
            unevenness=self._read_unevenness(values["unevenness"]),
            axle_box_acceleration=self._axle_box(),
            building=self._building(values["building"]),
            track=self._track(values["track"]),
        )
        self._case_of = (key, case)
        return case

    def _axle_box(self):
        """The axle-box accelerations (m/s2) per band, or None where all are 0 (not used)."""
        values = np.array(self._values["axle_box_acceleration"], dtype=float)
        return values if np.any(values > 0.0) else None

    def _synthesise(self):
        """The ground-velocity signal of the current parameters (railvib.engine.signal)."""
        signal = passage_signal_case(self._case(), sampling_rate=SIGNAL_SAMPLING_RATE)
        if not (np.all(np.isfinite(signal.velocity)) and np.all(np.isfinite(signal.acceleration))):
            raise ValueError("the ground-velocity signal is not finite")
        return signal

    def _predict(self) -> dict:
        prediction = predict_case(self._case())
        outputs = {
            "total": np.array(prediction.total, dtype=float).reshape(N_BANDS),
            "dynamic": np.array(prediction.dynamic, dtype=float).reshape(N_BANDS),
            "static": np.array(prediction.static, dtype=float).reshape(N_BANDS),
            "load": np.array(prediction.dynamic_load, dtype=float).reshape(N_BANDS),
            "floor": _bands_or_zeros(prediction.floor),
            "noise": _bands_or_zeros(prediction.noise),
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


def _bands_or_zeros(values) -> np.ndarray:
    """A building's band values (25), or zeros without a building."""
    return np.zeros(N_BANDS) if values is None else np.array(values, dtype=float).reshape(N_BANDS)


def _hashable(value):
    """Lists (a JSON-restored state) as tuples, nested; anything else as it is."""
    if isinstance(value, list | tuple):
        return tuple(_hashable(item) for item in value)
    return value


def _same(value: object, current: object) -> bool:
    """Does ``value`` equal the parameter's ``current`` value (arrays element by element)?"""
    if isinstance(current, tuple):
        try:
            return np.ndim(value) == 1 and tuple(float(v) for v in value) == current
        except (TypeError, ValueError):
            return False
    return value == current
