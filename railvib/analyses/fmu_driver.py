"""Driving an FMI 2.0 or 3.0 co-simulation FMU with fmpy: the one driver of railvib's FMU users.

The FMU runner (``fmu_src/railvib_fmu_run.py``), a sweep's ``fmu=`` path
(:mod:`railvib.analyses.sweep_fmu`), the tests' helpers, the cross-check writer and the
benchmarks all drive RailVib.fmu through this module:

- :class:`Slave`: one instance through fmpy's low-level ``FMU2Slave``, with every message it
  logs collected (debug logging on, so that pythonfmu passes every message on), typed
  ``set``/``get`` by variable name, ``initialise``, ``step`` returning the fmi2Status instead
  of raising, and ``free``; :class:`Slave3` the same through ``FMU3Slave`` (FMI 3.0: arrays
  are set from and read as lists);
- :func:`simulate`: one ``fmpy.simulate_fmu`` run of an FMU file as an fmpy user makes it, as a
  report (outputs and parameters at the last time, whether the stop time was reached, every
  message, a failed FMI call);
- :func:`time_series`: the whole result of one ``fmpy.simulate_fmu`` run (every communication
  point), refused if it stopped before its stop time;
- :func:`band_values`: the 25 values of a band output ``name[1..25]``.

It imports only the standard library and fmpy (imported when first used), so that a process
that must not import railvib (one that checks the FMU as shipped, whose railvib is the copy in
the FMU's resources) can load this file by its path::

    spec = importlib.util.spec_from_file_location("railvib_fmu_driver", path)
"""

from __future__ import annotations

import itertools
import math
import shutil
import threading
from ctypes import byref
from pathlib import Path

__all__ = [
    "FMI_DISCARD",
    "FMI_ERROR",
    "FMI_FATAL",
    "FMI_OK",
    "FMI_WARNING",
    "Slave",
    "Slave3",
    "band_values",
    "messages_of",
    "open_slave",
    "simulate",
    "time_series",
]

FMI_OK, FMI_WARNING, FMI_DISCARD, FMI_ERROR, FMI_FATAL = range(5)

#: Messages of every instance made in this process, by instance name (also of freed ones
#: until they are freed: see :meth:`Slave.free`).
_MESSAGES: dict[str, list[tuple[int, str, str]]] = {}
#: The one ctypes logger callback of this process (fmpy's logger proxy keeps one per process).
_LOGGER: list = []
_COUNTER = itertools.count(1)
#: One instantiation or freeing at a time in this process. pythonfmu's wrapper puts the
#: instance's resources/ first on sys.path, imports the entry module and executes it again, and
#: RailVib's entry takes the path back off: two threads doing so at once fail ("Failed to
#: instantiate model": one thread's entry finds the other's path gone) or crash the process
#: (2 threads x 600 instantiations of RailVib.fmu: 1 failure, and a segmentation fault in
#: another run; none with this lock, 1200 of 1200).
_LIFECYCLE = threading.RLock()


def _file_message(_environment, instance, status, category, message) -> None:
    name = (instance or b"").decode("utf-8", "replace")
    _MESSAGES.setdefault(name, []).append(
        (int(status), (category or b"").decode(), (message or b"").decode("utf-8", "replace"))
    )


def messages_of(name: str) -> list[tuple[int, str, str]]:
    """Every message logged by the live instances named ``name`` (with any number)."""
    return [m for key, found in _MESSAGES.items() if key.startswith(f"{name}-") for m in found]


def _callbacks():
    """fmi2 callbacks with the process's logger, which files messages by instance name."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )
    from fmpy.logging import addLoggerProxy

    if not _LOGGER:
        _LOGGER.append(fmi2CallbackLoggerTYPE(_file_message))
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _LOGGER[0]
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks


class Slave:
    """One instance of the FMU extracted to ``unzipdir``, with its log messages collected.

    ``messages`` holds (status, category, text) tuples. The instance name is ``name`` with a
    unique number (messages are filed by instance name). Use it as a context manager, or call
    :meth:`free`.
    """

    def __init__(self, unzipdir: str | Path, model_description, name: str = "instance"):
        from fmpy.fmi2 import FMU2Slave

        self.name = f"{name}-{next(_COUNTER)}"
        self.messages = _MESSAGES.setdefault(self.name, [])
        self.variables = {v.name: v for v in model_description.modelVariables}
        self.time = 0.0
        self._callbacks = _callbacks()  # kept alive as long as the instance
        self.fmu = FMU2Slave(
            guid=model_description.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=model_description.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        with _LIFECYCLE:
            self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self._freed = False
        self._initialised = False

    def errors(self) -> list[str]:
        """The messages logged with status fmi2Error or worse."""
        return [text for status, _, text in self.messages if status >= FMI_ERROR]

    def set(self, **values) -> None:
        """Set variables by name (Real, Integer or String, as the model description types them)."""
        for name, value in values.items():
            variable = self.variables[name]
            reference = [variable.valueReference]
            if variable.type == "Real":
                self.fmu.setReal(reference, [float(value)])
            elif variable.type == "Integer":
                self.fmu.setInteger(reference, [int(value)])
            else:
                self.fmu.setString(reference, [str(value)])

    def get(self, name: str):
        """The value of the variable ``name`` (float, int or str)."""
        variable = self.variables[name]
        reference = [variable.valueReference]
        if variable.type == "Real":
            return self.fmu.getReal(reference)[0]
        if variable.type == "Integer":
            return self.fmu.getInteger(reference)[0]
        return self.fmu.getString(reference)[0].decode()

    def reals(self, names) -> list[float]:
        """The values of the Real variables ``names``, in one fmi2GetReal call."""
        return list(self.fmu.getReal([self.variables[name].valueReference for name in names]))

    def initialise(self, **values) -> None:
        """setupExperiment(0), enter initialisation, set ``values``, exit initialisation."""
        self._initialised = True
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(**values)
        self.fmu.exitInitializationMode()

    def step(self, size: float = 0.1) -> int:
        """One fmi2DoStep of ``size`` seconds from the current time; its fmi2Status."""
        from fmpy.fmi1 import FMICallException

        try:
            self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=size)
        except FMICallException as error:
            return error.status
        self.time += size
        return FMI_OK

    def free(self) -> None:
        """Terminate (if initialised) and free the instance; forget its messages."""
        if not self._freed:
            self._freed = True
            try:
                if self._initialised:
                    self.fmu.terminate()
            finally:
                with _LIFECYCLE:
                    self.fmu.freeInstance()
                _MESSAGES.pop(self.name, None)

    def __enter__(self) -> Slave:
        return self

    def __exit__(self, *exc) -> None:
        self.free()


class Slave3(Slave):
    """One instance of an FMI 3.0 FMU extracted to ``unzipdir`` (fmpy's ``FMU3Slave``), with
    :class:`Slave`'s interface.

    Float64 arrays are set from sequences and read as lists (``get``); Int32, UInt64 and
    String are typed as the model description says. An FMI 3.0 logger has no instance
    argument: each instance has its own, which files its messages under its name.
    """

    def __init__(self, unzipdir: str | Path, model_description, name: str = "instance"):
        from fmpy.fmi3 import FMU3Slave

        self.name = f"{name}-{next(_COUNTER)}"
        self.messages = _MESSAGES.setdefault(self.name, [])
        self.variables = {v.name: v for v in model_description.modelVariables}
        self.time = 0.0
        messages = self.messages

        def log(_environment, status, category, message) -> None:
            text = (message or b"").decode("utf-8", "replace")
            messages.append((int(status), (category or b"").decode(), text))

        self.fmu = FMU3Slave(
            guid=model_description.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=model_description.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        with _LIFECYCLE:
            self.fmu.instantiate(loggingOn=True, logMessage=log)
        self._freed = False
        self._initialised = False

    def size(self, name: str) -> int:
        """The number of values of the variable ``name`` (its dimensions' start values)."""
        count = 1
        for dimension in self.variables[name].dimensions:
            count *= int(dimension.start if dimension.start else dimension.variable.start)
        return count

    def set(self, **values) -> None:
        """Set variables by name (Float64, a sequence for an array; Int32, UInt64, String)."""
        for name, value in values.items():
            variable = self.variables[name]
            reference = [variable.valueReference]
            if variable.type == "Float64":
                array = self.size(name) > 1
                self.fmu.setFloat64(reference, [float(v) for v in value] if array else [value])
            elif variable.type == "Int32":
                self.fmu.setInt32(reference, [int(value)])
            elif variable.type == "UInt64":
                self.fmu.setUInt64(reference, [int(value)])
            else:
                self.fmu.setString(reference, [str(value)])

    def get(self, name: str):
        """The value of the variable ``name`` (a list for an array)."""
        variable = self.variables[name]
        reference = [variable.valueReference]
        if variable.type == "Float64":
            values = self.fmu.getFloat64(reference, self.size(name))
            return values if self.size(name) > 1 else values[0]
        if variable.type == "Int32":
            return self.fmu.getInt32(reference)[0]
        if variable.type == "UInt64":
            return self.fmu.getUInt64(reference)[0]
        value = self.fmu.getString(reference)[0]
        return value.decode() if isinstance(value, bytes) else value

    def reals(self, names) -> list[float]:
        """The values of the Float64 variables ``names`` (arrays flattened), in one call."""
        references = [self.variables[name].valueReference for name in names]
        return list(self.fmu.getFloat64(references, sum(self.size(name) for name in names)))

    def initialise(self, **values) -> None:
        """Enter initialisation (start time 0), set ``values``, exit initialisation."""
        self._initialised = True
        self.fmu.enterInitializationMode(startTime=0.0)
        self.set(**values)
        self.fmu.exitInitializationMode()


def open_slave(unzipdir: str | Path, model_description, name: str = "instance") -> Slave:
    """A :class:`Slave` or, for an FMI 3.0 FMU, a :class:`Slave3`."""
    fmi3 = model_description.fmiVersion.startswith("3")
    return (Slave3 if fmi3 else Slave)(unzipdir, model_description, name)


def band_values(slave: Slave, name: str, n_bands: int = 25) -> list[float]:
    """The values of the band output ``name[1..n_bands]`` of ``slave``."""
    return slave.reals([f"{name}[{i}]" for i in range(1, n_bands + 1)])


def simulate(fmu: str | Path, start_values: dict, *, stop_time: float = 1.0) -> dict:
    """Run ``fmu`` with ``fmpy.simulate_fmu`` from 0 to ``stop_time`` in one communication step.

    Returns a report: the outputs and the numeric parameters at the last time (an FMI 3.0
    array as a list), the last time and whether it equals the stop time (fmpy stops early,
    without an exception, when a step returns fmi2Discard; on fmi3Discard it raises), every
    logged message, and a failure of an FMI call (``error``). The extraction is removed
    afterwards.
    """
    from fmpy import extract, read_model_description, simulate_fmu

    fmu = Path(fmu).resolve()
    model_description = read_model_description(str(fmu))
    variables = model_description.modelVariables
    outputs = [v.name for v in variables if v.causality == "output"]
    parameters = [v.name for v in variables if v.causality == "parameter" and v.type != "String"]
    messages: list[dict] = []

    def logger(*arguments):  # FMI 2: (env, instance, status, ...), FMI 3: (env, status, ...)
        status, category, message = arguments[-3:]
        messages.append(
            {
                "status": int(status),
                "category": (category or b"").decode("utf-8", "replace"),
                "message": (message or b"").decode("utf-8", "replace"),
            }
        )

    unzipdir = extract(str(fmu))
    report: dict = {
        "fmu": str(fmu),
        "unzipdir": str(Path(unzipdir).resolve()),
        "start_values": start_values,
        "stop_time": stop_time,
        "last_time": None,
        "complete": False,
        "outputs": {},
        "parameters": {},
        "messages": messages,
        "error": None,
    }
    try:
        result = simulate_fmu(
            unzipdir,
            start_values=start_values,
            output=outputs + parameters,
            stop_time=stop_time,
            output_interval=stop_time,
            debug_logging=True,
            logger=logger,
        )
        last = result[-1]
        report["last_time"] = float(last["time"])
        report["complete"] = math.isclose(report["last_time"], stop_time)
        report["outputs"] = {name: _plain(last[name]) for name in outputs}
        report["parameters"] = {name: _plain(last[name]) for name in parameters}
    except Exception as error:  # an FMI call failed: report it, do not hide it
        report["error"] = f"{type(error).__name__}: {error}"
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    return report


def _plain(value) -> float | list[float]:
    """A recorded value as JSON takes it: a float, or a list of floats (an FMI 3.0 array)."""
    if getattr(value, "ndim", 0) > 0:
        return [float(v) for v in value]
    return float(value)


def time_series(
    fmu: str | Path, *, start_time: float, stop_time: float, step: float, output: list[str]
):
    """``fmpy.simulate_fmu`` of ``fmu`` with communication step ``step`` (s), ``output``
    recorded at every step (fmpy's structured array, time first).

    Raises
    ------
    RuntimeError
        If the run stopped before ``stop_time`` (a step returned fmi2Discard: fmpy then stops
        without an exception), with the messages of error status the FMU logged.
    """
    from fmpy import simulate_fmu

    errors: list[str] = []

    def logger(*arguments):  # FMI 2: (env, instance, status, ...), FMI 3: (env, status, ...)
        status, _category, message = arguments[-3:]
        if int(status) >= FMI_ERROR:
            errors.append((message or b"").decode("utf-8", "replace"))

    result = simulate_fmu(
        str(fmu),
        start_time=start_time,
        stop_time=stop_time,
        output_interval=step,
        output=list(output),
        debug_logging=True,
        logger=logger,
    )
    last = float(result["time"][-1])
    if not math.isclose(last, stop_time, rel_tol=1e-9, abs_tol=1e-12):
        raise RuntimeError(f"the simulation stopped at t = {last} s of {stop_time} s: {errors}")
    return result
