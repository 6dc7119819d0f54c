"""RailVib as an FMI 3.0 co-simulation slave (pythonfmu3 0.3.4): the adaptor of the shared model.

The model side (parameters, refusal of bad values, outputs, the lazy passage signal, FMU state)
is ``railvib_fmu_model.RailVibModel``, shared with the FMI 2.0 slave (``railvib_fmu_slave.py``);
this module registers its variables in FMI 3.0's form and passes pythonfmu3's calls on:

- the band outputs ``f_centre``, ``v_total``, ``v_dynamic``, ``v_static``, ``F_dynamic`` and the
  parameter ``axle_box_acceleration`` are Float64 arrays whose one dimension is the structural
  parameter ``n_bands`` (25, the only value accepted); Integer parameters are Int32; ``time`` is
  the independent variable FMI 3.0 asks for. Only types whose calls pythonfmu3 implements are
  declared (Float64, Int32, UInt64, String): its Float32, Int8/16, UInt8/16/32, Binary and Clock
  functions throw C++ exceptions out of C functions;
- every array has an explicit getter and setter (pythonfmu3's default array setter calls
  ``np.reshape(..., newshape=...)``, which numpy 2.4 removed);
- messages: pythonfmu3 passes a message logged with ``debug=False`` to the host whatever
  ``loggingOn`` says and drops ``debug=True`` ones while it is off, so errors are logged the
  first way and information the second;
- pythonfmu3 turns every Python exception into ``fmi3Fatal`` and then uses objects it has
  released (the next call into the instance may crash the host), so nothing here raises to it:
  a refused value is logged with status ``fmi3Error``, its setter returns ``fmi3OK`` (pythonfmu3
  cannot return ``fmi3Error`` from a setter) and ``fmi3DoStep`` returns ``fmi3Discard`` until a
  valid value is set; a get or set on a value reference of another type, an unknown one, or
  with the wrong number of values is refused with an error message instead of a fatal
  ``TypeError``; a String that is not valid UTF-8 is refused like any other bad value
  (``railvib_fmu_host.guarded_string_setter``: pythonfmu3's ``fmi3SetString`` decodes the way
  pythonfmu 0.7's does);
- pythonfmu3 never passes ``fmi3EnterInitializationMode``'s start time to Python: the instance
  takes t = 0 until the first ``fmi3DoStep`` tells it the time (only ``v_ground``, ``a_ground``
  and ``KB_F`` depend on it);
- ``fmi3Reset`` makes a new Python instance (pythonfmu3's ``Reset``), with the start values.
"""

from __future__ import annotations

import ctypes

from pythonfmu3 import (
    Boolean,
    DefaultExperiment,
    Dimension,
    Enumeration,
    Float64,
    Fmi3Causality,
    Fmi3Initial,
    Fmi3Slave,
    Fmi3Status,
    Fmi3Variability,
    Int32,
    Int64,
    String,
    UInt64,
)
from railvib_fmu_host import finalise_before_unloading, guarded_string_setter
from railvib_fmu_model import RailVibModel, build_mismatch, import_everything
from railvib_fmu_spec import (
    MODEL_NAME,
    N_BANDS,
    OUTPUTS,
    PARAMETERS,
    decorate_fmi3,
    output_description,
    parameter_description,
)

import railvib

__all__ = ["RailVib", "exported_class", "import_everything"]

_TYPES = {"Real": Float64, "Integer": Int32, "String": String}
_VARIABILITY = {
    "constant": Fmi3Variability.constant,
    "continuous": Fmi3Variability.continuous,
    "discrete": Fmi3Variability.discrete,
}
#: The structural parameter that sizes every array (its value reference is 0).
BANDS_PARAMETER = "n_bands"
#: FMI 3 get/set functions this slave guards, with the variable classes each serves (RailVib
#: declares no Int64, Enumeration or Boolean: a call of those is always refused).
_GUARDED = {
    "float64": Float64,
    "int32": Int32,
    "int64": (Int64, Enumeration),
    "uint64": UInt64,
    "boolean": Boolean,
    "string": String,
}


def exported_class(build: dict, builds: dict) -> type:
    """The slave class for ``build``, or a class that refuses to instantiate, with the reason
    (``railvib_fmu_model.build_mismatch``)."""
    reason = build_mismatch(build, [entry["build"] for entry in builds.values()])
    if reason is None:
        return RailVib
    return type("RailVibRefused", (_Refused,), {"reason": reason})


class _Refused(Fmi3Slave):
    """Instantiating this build is refused: raises with :attr:`reason` (pythonfmu3 passes the
    exception's text to the host's logger as it fails ``fmi3InstantiateCoSimulation``)."""

    reason = ""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        raise RuntimeError(self.reason)


class RailVib(RailVibModel, Fmi3Slave):
    fmi = "fmi3"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        finalise_before_unloading(self.resources, MODEL_NAME, "x86_64-linux")
        self.modelName = MODEL_NAME
        self.author = "railvib"
        self.license = "MIT"
        self.version = railvib.__version__
        self.description = (
            "Train-induced ground vibration (Auersch 2022) in one-third-octave bands 1-250 Hz: "
            "ground velocity at a distance from the track, static and dynamic parts, dynamic "
            "axle loads (band outputs as FMI 3 arrays)"
        )
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.1)
        self.set_string = guarded_string_setter(self._set_strings, self._refuse_undecodable_vr)
        self._init_model()
        self._n_bands = N_BANDS
        self._register_structure()
        self._register_parameters()
        self._register_outputs()

    # ------------------------------------------------------------------------------------------
    # Variables
    # ------------------------------------------------------------------------------------------

    def _register_structure(self) -> None:
        self.register_variable(
            UInt64(
                BANDS_PARAMETER,
                start=N_BANDS,
                causality=Fmi3Causality.structuralParameter,
                variability=Fmi3Variability.fixed,
                description=f"Number of one-third-octave bands, 1-250 Hz: the size of every "
                f"array (only {N_BANDS} is accepted)",
                getter=lambda: self._n_bands,
                setter=self._set_bands,
            )
        )
        self.register_variable(
            Float64(
                "time",
                causality=Fmi3Causality.independent,
                variability=Fmi3Variability.continuous,
                description="Simulation time",
                getter=lambda: self._time,
            )
        )

    def _dimensions(self) -> list:
        return [Dimension(valueReference=str(self._bands_reference()))]

    def _bands_reference(self) -> int:
        return next(vr for vr, v in self.vars.items() if v.name == BANDS_PARAMETER)

    def _register_parameters(self) -> None:
        for parameter in PARAMETERS:
            extra = {"dimensions": self._dimensions()} if parameter.size > 1 else {}
            if parameter.size > 1:
                getter = lambda n=parameter.name: list(self._value(n))  # noqa: E731
            else:
                getter = lambda n=parameter.name: self._value(n)  # noqa: E731
            variable = _TYPES[parameter.kind](
                parameter.name,
                causality=Fmi3Causality.parameter,
                variability=Fmi3Variability.tunable if parameter.tunable else Fmi3Variability.fixed,
                description=parameter_description(parameter),
                getter=getter,
                setter=lambda value, n=parameter.name: self._set(n, value),
                **extra,
            )
            self.register_variable(variable)

    def _register_outputs(self) -> None:
        for output in OUTPUTS:
            if output.constant:
                variability = "constant"
            else:
                variability = "continuous" if output.continuous else "discrete"
            extra = {"dimensions": self._dimensions()} if output.banded else {}
            if output.constant:  # exact: pythonfmu3 would list it as an initial unknown
                extra["initial"] = Fmi3Initial.exact
            if output.banded:
                getter = lambda n=output.name: self._output(n).tolist()  # noqa: E731
            else:
                getter = lambda n=output.name: self._output(n)  # noqa: E731
            self.register_variable(
                Float64(
                    output.name,
                    causality=Fmi3Causality.output,
                    variability=_VARIABILITY[variability],
                    description=output_description(output, None),
                    getter=getter,
                    **extra,
                )
            )

    def _set_bands(self, value) -> None:
        if value == N_BANDS:
            self._refused.pop(BANDS_PARAMETER, None)
            return
        message = (
            f"{BANDS_PARAMETER} = {value!r} refused: RailVib has {N_BANDS} one-third-octave "
            f"bands (1-250 Hz), {BANDS_PARAMETER} must be {N_BANDS}; it keeps {N_BANDS} "
            "(fmi3DoStep returns fmi3Discard until a valid value is set)"
        )
        self._refused[BANDS_PARAMETER] = message
        self._error(message)

    # ------------------------------------------------------------------------------------------
    # Messages
    # ------------------------------------------------------------------------------------------

    def _error(self, message: str) -> None:
        self.log(f"{self.instance_name}: {message}", Fmi3Status.error)

    def _log(self, message: str) -> None:
        self.log(f"{self.instance_name}: {message}", Fmi3Status.ok, debug=True)

    # ------------------------------------------------------------------------------------------
    # FMI 3.0 (pythonfmu3's calls)
    # ------------------------------------------------------------------------------------------

    def to_xml(self, model_options=None):
        root = super().to_xml(model_options or {})
        return decorate_fmi3(root)

    def exit_initialization_mode(self):
        self._exit_initialisation()

    def do_step(self, current_time, step_size):
        return self._step(current_time, step_size)

    def terminate(self):
        self._terminate()

    def _guarded(self, what: str, vrs, values=None) -> bool:
        """Are ``vrs`` (and the number of ``values``) right for ``fmi3<What>``? Else log."""
        kind = _GUARDED[what]
        name = f"fmi3{'Set' if values is not None else 'Get'}{what.capitalize()}"
        for vr in vrs:
            variable = self.vars.get(vr)
            if not isinstance(variable, kind):
                found = f"{variable.name}, {type(variable).__name__}" if variable else "unknown"
                self._error(f"{name} on value reference {vr} ({found}); ignored")
                return False
        if values is not None:
            needed = sum(self.vars[vr].size(self.vars) for vr in vrs)
            if len(values) != needed:
                self._error(f"{name}: {len(values)} values for {needed}; ignored")
                return False
        return True

    def _get(self, what: str, vrs, fill) -> list:
        """pythonfmu3's ``get_<what>`` of ``vrs``, or ``fill`` per value after an error."""
        if self._guarded(what, vrs):
            return getattr(super(), f"get_{what}")(vrs)
        return [fill() for vr in vrs for _ in range(self._size(vr))]

    def _put(self, what: str, vrs, values) -> None:
        """pythonfmu3's ``set_<what>``, unless the call is wrong (then an error message)."""
        if self._guarded(what, vrs, values):
            getattr(super(), f"set_{what}")(vrs, values)

    def get_float64(self, vrs):
        return self._get("float64", vrs, float)

    def get_int32(self, vrs):
        return self._get("int32", vrs, int)

    def get_int64(self, vrs):
        return self._get("int64", vrs, int)

    def get_uint64(self, vrs):
        return self._get("uint64", vrs, ctypes.c_uint64)

    def get_boolean(self, vrs):
        return self._get("boolean", vrs, bool)

    def get_string(self, vrs):
        return self._get("string", vrs, str)

    def set_float64(self, vrs, values):
        self._put("float64", vrs, values)

    def set_int32(self, vrs, values):
        self._put("int32", vrs, values)

    def set_int64(self, vrs, values):
        self._put("int64", vrs, values)

    def set_uint64(self, vrs, values):
        self._put("uint64", vrs, values)

    def set_boolean(self, vrs, values):
        self._put("boolean", vrs, values)

    def _size(self, vr: int) -> int:
        variable = self.vars.get(vr)
        return variable.size(self.vars) if hasattr(variable, "size") else 1

    def _set_strings(self, vrs, values) -> None:
        for vr, value in zip(vrs, values, strict=True):
            variable = self.vars.get(vr)
            if not isinstance(variable, String):
                self._error(f"fmi3SetString on value reference {vr}, not a String; ignored")
            else:
                variable.setter(value)

    def _refuse_undecodable_vr(self, vr: int) -> None:
        variable = self.vars.get(vr)
        if isinstance(variable, String):
            self._refuse_undecodable(variable.name)
        else:
            self._error(f"fmi3SetString on value reference {vr}, not a String; ignored")
