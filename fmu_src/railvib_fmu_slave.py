"""RailVib as an FMI 2.0 co-simulation slave (pythonfmu 0.7): the adaptor of the shared model.

The model side (parameters, refusal of bad values, outputs, the lazy passage signal, FMU state)
is ``railvib_fmu_model.RailVibModel``, shared with the FMI 3.0 slave (``railvib_fmu3_slave.py``);
this module registers its variables in FMI 2.0's form and passes pythonfmu's calls on:

- every band output is 25 scalars ``name[1]`` ... ``name[25]`` (FMI 2 has no arrays), and so is
  the array parameter ``axle_box_acceleration``; each has its own getter (and setter);
- pythonfmu 0.7 turns every Python exception into ``fmi2Fatal`` and cannot return ``fmi2Error``
  from a setter: a refused value is logged with status ``fmi2Error`` (straight to the host's
  logger while debug logging is off, see ``railvib_fmu_host.py``) and the setter returns
  ``fmi2OK``; the next ``fmi2DoStep`` returns ``fmi2Discard``;
- a String that is not valid UTF-8 (which the wrapper cannot decode) is refused like any other
  bad value (``railvib_fmu_host.guarded_string_setter``).
"""

from __future__ import annotations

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
from railvib_fmu_host import HostLogger, finalise_before_unloading, guarded_string_setter
from railvib_fmu_model import RailVibModel, build_mismatch, import_everything
from railvib_fmu_spec import (
    MODEL_NAME,
    OUTPUTS,
    PARAMETERS,
    decorate,
    output_description,
    parameter_description,
)

import railvib

__all__ = ["RailVib", "exported_class", "import_everything"]

_TYPES = {"Real": Real, "Integer": Integer, "String": String}


def exported_class(build: dict, builds: dict) -> type:
    """The slave class for ``build``, or a class that refuses to instantiate, with the reason
    (``railvib_fmu_model.build_mismatch``)."""
    reason = build_mismatch(build, [entry["build"] for entry in builds.values()])
    if reason is None:
        return RailVib
    return type("RailVibRefused", (_Refused,), {"reason": reason})


class _Logging:
    """Messages to the host: pythonfmu's queue, and for errors the host's logger directly."""

    def _attach_logger(self, kwargs: dict) -> None:
        self._host = HostLogger.attach(kwargs.get("logger"), self.instance_name)

    def _error(self, message: str) -> None:
        text = f"{self.instance_name}: {message}"
        host = getattr(self, "_host", None)
        if host is not None and not host.debug_logging():  # the wrapper would drop it
            host.error(int(Fmi2Status.error), "logStatusError", text)
        else:
            self.log(text, Fmi2Status.error)

    def _log(self, message: str) -> None:
        self.log(f"{self.instance_name}: {message}", Fmi2Status.ok)


class _Refused(_Logging, Fmi2Slave):
    """Instantiating this build is refused: logs :attr:`reason` and raises (instantiate fails)."""

    reason = ""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._attach_logger(kwargs)
        if self._host is not None:  # the wrapper never flushes the queue of a failed instance
            self._host.error(int(Fmi2Status.error), "logStatusError", self.reason)
        raise RuntimeError(self.reason)

    def do_step(self, current_time, step_size):
        return False


class RailVib(_Logging, RailVibModel, Fmi2Slave):
    author = "railvib"
    description = (
        "Train-induced ground vibration (Auersch 2022) in one-third-octave bands 1-250 Hz: "
        "ground velocity at a distance from the track, static and dynamic parts, dynamic axle "
        "loads"
    )
    license = "MIT"
    version = railvib.__version__
    fmi = "fmi2"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._attach_logger(kwargs)
        finalise_before_unloading(self.resources, MODEL_NAME, "linux64")
        self.modelName = MODEL_NAME
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.1)
        self.set_string = guarded_string_setter(self._set_strings, self._refuse_undecodable_vr)
        self._init_model()
        self._register_parameters()
        self._register_outputs()

    def _register_parameters(self) -> None:
        for parameter in PARAMETERS:
            variability = Fmi2Variability.tunable if parameter.tunable else Fmi2Variability.fixed
            names = parameter.names()
            for element, name in enumerate(names):
                index = element if len(names) > 1 else None
                variable = _TYPES[parameter.kind](
                    name,
                    causality=Fmi2Causality.parameter,
                    variability=variability,
                    description=parameter_description(
                        parameter, element + 1 if index is not None else None
                    ),
                    getter=lambda n=parameter.name, i=index: self._value(n, i),
                    setter=lambda value, n=parameter.name, i=index: self._set(n, value, i),
                )
                self.register_variable(variable)

    def _register_outputs(self) -> None:
        for output in OUTPUTS:
            if output.constant:
                variability = Fmi2Variability.constant
            elif output.continuous:
                variability = Fmi2Variability.continuous
            else:
                variability = Fmi2Variability.discrete
            for band, name in enumerate(output.names()):
                if output.banded:
                    getter = lambda n=output.name, j=band: float(self._output(n)[j])  # noqa: E731
                else:
                    getter = lambda n=output.name: self._output(n)  # noqa: E731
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
    # FMI 2.0 (pythonfmu's calls)
    # ------------------------------------------------------------------------------------------

    def to_xml(self, model_options=None):
        root = super().to_xml(model_options or {})
        return decorate(root)

    def setup_experiment(self, start_time, stop_time, tolerance):
        self._start(start_time)

    def exit_initialization_mode(self):
        self._exit_initialisation()

    def do_step(self, current_time, step_size):
        return self._step(current_time, step_size)

    def terminate(self):
        self._terminate()

    def _set_strings(self, vrs, values) -> None:
        for vr, value in zip(vrs, values, strict=True):
            variable = self.vars[vr]
            if not isinstance(variable, String):
                self._error(f"fmi2SetString on {variable.name}, which is not a String; ignored")
            else:
                variable.setter(value)

    def _refuse_undecodable_vr(self, vr: int) -> None:
        variable = self.vars.get(vr)
        if isinstance(variable, String):
            self._refuse_undecodable(variable.name)
        else:
            self._error(f"fmi2SetString on value reference {vr}, not a String; ignored")
