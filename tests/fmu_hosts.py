"""Host patterns of FMI integrators, each run by ``tests/test_fmu_hosts.py`` in a fresh process.

    python -P tests/fmu_hosts.py CASE FMU [ARGUMENT ...]

prints one JSON report on stdout (outputs, last times, logged messages) and exits 0; an abort
at exit shows as the process's return code. The cases use fmpy's ``simulate_fmu``,
``FMU2Slave`` and ``FMU3Slave`` and libcosimpy as integrators do; none imports this source
tree's railvib, so the FMU runs the railvib bundled in it. Most cases take an FMI 2.0 or an
FMI 3.0 RailVib (:func:`open_instance` picks the instance class by the FMU's FMI version) and
report outputs under FMI 2.0's names (``v_total[3]``; an FMI 3.0 array is flattened).
"""

from __future__ import annotations

import functools
import json
import shutil
import sys

N_BANDS = 25
BANDS = [f"{name}[{i}]" for name in ("v_total", "F_dynamic") for i in range(1, N_BANDS + 1)]
OUTPUTS = [*BANDS, "v_rms"]
#: A building's outputs (issue 31): its bands and the maxima of the passage through it.
FLOOR_BANDS = [f"{name}[{i}]" for name in ("v_floor", "Lp") for i in range(1, N_BANDS + 1)]
FLOOR_OUTPUTS = [*OUTPUTS, *FLOOR_BANDS, "LpA_max", "KB_Fmax_floor", "VdB_max_floor"]
COSIM_STEP_NS = 100_000_000  # 0.1 s


@functools.cache
def is_fmi3(path) -> bool:
    """Is the FMU (file or unzipped folder) an FMI 3.0 one?"""
    from fmpy import read_model_description

    return read_model_description(str(path)).fmiVersion.startswith("3")


def open_instance(unzipdir, name: str, *, logging: bool = True):
    """An :class:`Instance` (FMI 2.0) or :class:`Instance3` (FMI 3.0) of the FMU in ``unzipdir``."""
    return (Instance3 if is_fmi3(unzipdir) else Instance)(unzipdir, name, logging=logging)


def flatten(values: dict) -> dict:
    """``{name: array or float}`` to FMI 2.0's flat names ``{name[i]: float}`` (and scalars)."""
    flat = {}
    for name, value in values.items():
        if isinstance(value, list | tuple):
            flat.update({f"{name}[{i}]": float(v) for i, v in enumerate(value, start=1)})
        else:
            flat[name] = float(value)
    return flat


def base_names(names) -> list[str]:
    """FMI 2.0's flat names to the FMI 3.0 variables that hold them (``v_total[3]``: v_total)."""
    return list(dict.fromkeys(name.partition("[")[0] for name in names))


class Instance:
    """One FMU2Slave from ``unzipdir`` with its messages; ``logging`` is fmi2Instantiate's."""

    def __init__(self, unzipdir, name: str, *, logging: bool = True):
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

        self.description = read_model_description(str(unzipdir))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.messages: list[dict] = []
        self.time = 0.0

        def logger(_environment, _instance, status, category, message):
            self.messages.append(
                {
                    "status": int(status),
                    "category": (category or b"").decode("utf-8", "replace"),
                    "message": (message or b"").decode("utf-8", "replace"),
                }
            )

        self._logger = fmi2CallbackLoggerTYPE(logger)  # kept alive with the instance
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = self._logger
        self._callbacks = callbacks
        self.fmu = FMU2Slave(
            guid=self.description.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=callbacks, loggingOn=logging)

    def set(self, **values) -> None:
        for name, value in values.items():
            variable = self.variables[name]
            if variable.type == "Real":
                self.fmu.setReal([variable.valueReference], [float(value)])
            elif variable.type == "Integer":
                self.fmu.setInteger([variable.valueReference], [int(value)])
            else:
                self.fmu.setString([variable.valueReference], [str(value)])

    def set_raw_string(self, name: str, data: bytes) -> None:
        """fmi2SetString with bytes as they are (fmpy would encode a str as UTF-8)."""
        from fmpy.fmi2 import fmi2String, fmi2ValueReference

        references = (fmi2ValueReference * 1)(self.variables[name].valueReference)
        values = (fmi2String * 1)(data)
        status = self.fmu.fmi2SetString(self.fmu.component, references, 1, values)
        self.messages.append({"status": -1, "category": "setString", "message": str(status)})

    def initialise(self, **values) -> None:
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(**values)
        self.fmu.exitInitializationMode()
        self.time = 0.0

    def step(self, size: float = 0.1) -> int:
        from fmpy.fmi1 import FMICallException

        try:
            self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=size)
        except FMICallException as error:
            return int(error.status)
        self.time += size
        return 0

    def outputs(self, names=OUTPUTS) -> dict:
        references = [self.variables[name].valueReference for name in names]
        return dict(zip(names, self.fmu.getReal(references), strict=True))

    def free(self, *, terminate: bool = True) -> None:
        if terminate:
            self.fmu.terminate()
        self.fmu.freeInstance()


class Instance3(Instance):
    """One FMU3Slave from ``unzipdir``, with :class:`Instance`'s interface (FMI 3.0 calls).

    Arrays are set from sequences; :meth:`outputs` reads each FMI 3.0 array once and returns
    FMI 2.0's flat names, so that the cases and their checks serve both versions.
    """

    def __init__(self, unzipdir, name: str, *, logging: bool = True):
        from fmpy import read_model_description
        from fmpy.fmi3 import FMU3Slave

        self.description = read_model_description(str(unzipdir))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.messages: list[dict] = []
        self.time = 0.0

        def logger(_environment, status, category, message):
            self.messages.append(
                {
                    "status": int(status),
                    "category": (category or b"").decode("utf-8", "replace"),
                    "message": (message or b"").decode("utf-8", "replace"),
                }
            )

        self.fmu = FMU3Slave(
            guid=self.description.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(loggingOn=logging, logMessage=logger)

    def size(self, name: str) -> int:
        variable = self.variables[name]
        return 25 if variable.dimensions else 1

    def set(self, **values) -> None:
        for name, value in values.items():
            variable = self.variables[name]
            reference = [variable.valueReference]
            if variable.type == "Float64":
                array = isinstance(value, list | tuple)
                self.fmu.setFloat64(reference, [float(v) for v in value] if array else [value])
            elif variable.type == "Int32":
                self.fmu.setInt32(reference, [int(value)])
            elif variable.type == "UInt64":
                self.fmu.setUInt64(reference, [int(value)])
            else:
                self.fmu.setString(reference, [str(value)])

    def set_raw_string(self, name: str, data: bytes) -> None:
        """fmi3SetString with bytes as they are (fmpy would encode a str as UTF-8)."""
        from fmpy.fmi3 import fmi3String, fmi3ValueReference

        references = (fmi3ValueReference * 1)(self.variables[name].valueReference)
        values = (fmi3String * 1)(data)
        status = self.fmu.fmi3SetString(self.fmu.component, references, 1, values, 1)
        self.messages.append({"status": -1, "category": "setString", "message": str(status)})

    def initialise(self, **values) -> None:
        self.fmu.enterInitializationMode(startTime=0.0)
        self.set(**values)
        self.fmu.exitInitializationMode()
        self.time = 0.0

    def outputs(self, names=OUTPUTS) -> dict:
        values = {}
        for name in base_names(names):
            read = self.fmu.getFloat64([self.variables[name].valueReference], self.size(name))
            values[name] = read if self.size(name) > 1 else read[0]
        flat = flatten(values)
        return {name: flat[name] for name in names}


# ----------------------------------------------------------------------------------------------
# Cases
# ----------------------------------------------------------------------------------------------


def case_loop(fmu: str) -> dict:
    """Three ``simulate_fmu`` calls in one process (the first thing an fmpy user writes)."""
    from fmpy import simulate_fmu

    names = base_names(OUTPUTS) if is_fmi3(fmu) else OUTPUTS
    runs = []
    for kmh in (100.0, 160.0, 200.0):
        result = simulate_fmu(
            fmu,
            start_values={"train_speed": kmh / 3.6},
            stop_time=1.0,
            output_interval=0.5,
            output=names,
        )
        last = result[-1]
        values = {name: last[name].tolist() for name in names}
        runs.append(
            {
                "train_speed": kmh / 3.6,
                "last_time": float(last["time"]),
                "outputs": flatten(values),
            }
        )
    return {"runs": runs}


def case_two_extractions(fmu: str) -> dict:
    """Two FMU2Slave instances from two unzip folders alive at once, steps interleaved."""
    from fmpy import extract

    folders = [extract(fmu), extract(fmu)]
    first = open_instance(folders[0], "first")
    second = open_instance(folders[1], "second")
    first.initialise()
    second.initialise(distance=30.0, stiffness_scatter=0.2)
    statuses = []
    for _ in range(3):
        statuses += [first.step(), second.step()]
    report = {
        "statuses": statuses,
        "outputs": [first.outputs(), second.outputs()],
        "messages": first.messages + second.messages,
    }
    first.free()
    second.free()
    for folder in folders:
        shutil.rmtree(folder, ignore_errors=True)
    return report


def case_lifecycle(fmu: str) -> dict:
    """Tunable change, fmi2Reset with new parameters, and a new instance after deleting."""
    from fmpy import extract

    folder = extract(fmu)
    instance = open_instance(folder, "lifecycle")
    instance.initialise()
    report = {"statuses": [instance.step()], "outputs": [instance.outputs()]}
    instance.set(train_speed=30.0)  # tunable, between steps
    report["statuses"].append(instance.step())
    report["outputs"].append(instance.outputs())
    instance.fmu.reset()  # fixed parameters may be set again
    instance.initialise(axle_load=150e3, distance=20.0)
    report["statuses"].append(instance.step())
    report["outputs"].append(instance.outputs())
    instance.free()
    shutil.rmtree(folder)  # the host deletes the first extraction, then instantiates anew
    folder = extract(fmu)
    again = open_instance(folder, "again")
    again.initialise(distance=20.0)
    report["statuses"].append(again.step())
    report["outputs"].append(again.outputs())
    report["messages"] = instance.messages + again.messages
    again.free()
    shutil.rmtree(folder)
    return report


def case_state(fmu: str) -> dict:
    """fmi2GetFMUstate / SetFMUstate / serialisation: roll back instead of re-initialising."""
    from fmpy import extract

    folder = extract(fmu)
    instance = open_instance(folder, "state")
    instance.initialise(passage_start=-1.0)
    instance.step()
    names = [*OUTPUTS, "v_ground", "a_ground"]
    saved, saved_time = instance.fmu.getFMUState(), instance.time
    at_save = instance.outputs(names)
    serialised = bytes(instance.fmu.serializeFMUState(saved))
    for _ in range(3):
        instance.step()
    instance.set(distance=25.0)
    instance.step()
    moved = instance.outputs(names)
    instance.fmu.setFMUState(saved)
    instance.time = saved_time  # the host rolls its clock back with the state
    restored = instance.outputs(names)
    instance.step()
    after_restore_step = instance.outputs(names)
    instance.fmu.freeFMUState(saved)
    other = open_instance(folder, "state-copy")
    other.initialise(distance=12.0)
    state = other.fmu.deserializeFMUState(serialised)
    other.fmu.setFMUState(state)
    other.fmu.freeFMUState(state)
    from_bytes = other.outputs(names)
    report = {
        "at_save": at_save,
        "moved": moved,
        "restored": restored,
        "after_restore_step": after_restore_step,
        "from_bytes": from_bytes,
        "serialised_bytes": len(serialised),
        "messages": instance.messages + other.messages,
    }
    instance.free()
    other.free()
    shutil.rmtree(folder)
    return report


def case_building(fmu: str) -> dict:
    """A building set as integrators set it: simulate_fmu loops over buildings and storeys, two
    instances (with and without a building) stepped in turn, a tunable change, a reset to
    another building, a state rolled back, and a building and a storey refused."""
    from fmpy import extract, simulate_fmu

    names = base_names(FLOOR_OUTPUTS) if is_fmi3(fmu) else FLOOR_OUTPUTS
    loop = []
    for building, storey in (("house_masonry_2storey", 2), ("rc_frame_6storey", 6)):
        start = {"scenario": "site_w", "building": building, "storey": storey}
        result = simulate_fmu(
            fmu, start_values=start, stop_time=0.2, output_interval=0.1, output=names
        )
        last = result[-1]
        outputs = flatten({name: last[name].tolist() for name in names})
        loop.append({"start": start, "last_time": float(last["time"]), "outputs": outputs})
    folder = extract(fmu)
    house = open_instance(folder, "house")
    free = open_instance(folder, "free")
    house.initialise(scenario="site_w", building="house_masonry_2storey", storey=2)
    free.initialise(scenario="site_w")
    statuses = [house.step(), free.step(), house.step(), free.step()]
    report = {"loop": loop, "outputs": [house.outputs(FLOOR_OUTPUTS), free.outputs(FLOOR_OUTPUTS)]}
    house.set(distance=20.0)  # tunable
    statuses.append(house.step())
    report["tunable"] = house.outputs(FLOOR_OUTPUTS)
    saved = house.fmu.getFMUState()
    house.set(distance=30.0)
    statuses.append(house.step())
    house.fmu.setFMUState(saved)
    house.fmu.freeFMUState(saved)
    report["restored"] = house.outputs(FLOOR_OUTPUTS)
    house.fmu.reset()
    house.initialise(scenario="site_w", building="flats_masonry_4storey", storey=3)
    statuses.append(house.step())
    report["reset"] = house.outputs(FLOOR_OUTPUTS)
    refused = open_instance(folder, "refused")
    refused.set(building="castle")
    refused.initialise(scenario="site_w", building="house_masonry_2storey", storey=5)
    statuses.append(refused.step())
    report["statuses"] = statuses
    report["messages"] = house.messages + free.messages
    report["refused_messages"] = refused.messages
    for instance in (house, free, refused):
        instance.free()
    shutil.rmtree(folder)
    return report


def case_logging_off(fmu: str) -> dict:
    """Errors reach the host with loggingOn = False; bad strings are refused like bad values."""
    from fmpy import extract

    folder = extract(fmu)
    instance = open_instance(folder, "quiet", logging=False)
    instance.set(distance=500.0)  # out of range
    instance.set_raw_string("scenario", b"site\xff\xfe")  # not UTF-8
    instance.set(scenario="x" * 5000)  # oversized
    instance.initialise()
    statuses = [instance.step()]
    instance.set(distance=10.0)
    statuses.append(instance.step())
    instance.free()
    loud = open_instance(folder, "loud", logging=True)
    loud.set_raw_string("scenario", b"\xc3\x28")
    loud.initialise()
    loud_statuses = [loud.step()]
    loud.set(scenario="standard")
    loud_statuses.append(loud.step())
    report = {
        "statuses": statuses,
        "loud_statuses": loud_statuses,
        "messages": instance.messages,
        "loud_messages": loud.messages,
        "outputs": loud.outputs(),
    }
    loud.free()
    shutil.rmtree(folder)
    return report


def case_two_builds(first: str, second: str) -> dict:
    """Two different builds of RailVib.fmu in one process: each must run its own code."""
    from fmpy import extract

    folders = [extract(first), extract(second)]
    instances = [open_instance(folder, f"build{i}") for i, folder in enumerate(folders)]
    for instance in instances:
        instance.initialise()
    statuses = [instance.step() for instance in instances]
    report = {
        "statuses": statuses,
        "outputs": [instance.outputs() for instance in instances],
        "messages": [instance.messages for instance in instances],
        "builds": {
            key: {"railvib": entry["slave"].railvib.__version__, "file": entry["slave"].__file__}
            for key, entry in sys.modules["_railvib_fmu_builds"].builds.items()
        },
    }
    for instance in instances:
        instance.free()
    return report


#: Every output of RailVib, under FMI 2.0's names (v_total[1] ... and the scalars).
EVERY_OUTPUT = [
    *(
        f"{name}[{i}]"
        for name in ("f_centre", "v_total", "v_dynamic", "v_static", "F_dynamic")
        for i in range(1, N_BANDS + 1)
    ),
    "v_rms",
    "v_ground",
    "a_ground",
    "KB_F",
    "KB_Fmax",
    "VdB_max",
]


def case_fmi2_and_fmi3(fmi2: str, fmi3: str) -> dict:
    """An FMI 2.0 and an FMI 3.0 RailVib in one process, alive at once, steps interleaved."""
    from fmpy import extract

    folders = [extract(fmi2), extract(fmi3)]
    names = ("two", "three")
    instances = [open_instance(f, n) for f, n in zip(folders, names, strict=True)]
    values = {"passage_start": -1.0, "distance": 15.0}  # the passage is on at t = 0
    for instance in instances:
        instance.initialise(**values)
    statuses, outputs = [], [[], []]
    for _ in range(3):
        for index, instance in enumerate(instances):
            statuses.append(instance.step(0.05))
            outputs[index].append(instance.outputs(EVERY_OUTPUT))
    report = {
        "statuses": statuses,
        "outputs": outputs,
        "messages": [instance.messages for instance in instances],
        "builds": sorted(
            entry["build"]["wrapper"]
            for entry in sys.modules["_railvib_fmu_builds"].builds.values()
        ),
    }
    for instance in instances:
        instance.free()
    for folder in folders:
        shutil.rmtree(folder, ignore_errors=True)
    return report


def case_bad_calls(fmu: str) -> dict:
    """FMI 3.0 calls a host should not make: each is refused with a message, none is fatal."""
    from fmpy import extract
    from fmpy.fmi1 import FMICallException

    folder = extract(fmu)
    instance = Instance3(folder, "bad", logging=False)
    vr = {name: v.valueReference for name, v in instance.variables.items()}
    fmu_ = instance.fmu
    calls = {
        "setFloat64 on a String": lambda: fmu_.setFloat64([vr["scenario"]], [1.0]),
        "getFloat64 of a String": lambda: fmu_.getFloat64([vr["scenario"]]),
        "setInt32 on a Float64": lambda: fmu_.setInt32([vr["distance"]], [3]),
        "getInt64 (none declared)": lambda: fmu_.getInt64([vr["seed"]]),
        "setBoolean (none declared)": lambda: fmu_.setBoolean([vr["seed"]], [True]),
        "getString of a Float64": lambda: fmu_.getString([vr["distance"]]),
        "setFloat64 unknown reference": lambda: fmu_.setFloat64([9999], [1.0]),
        "setFloat64 too few values": lambda: fmu_.setFloat64([vr["axle_box_acceleration"]], [1.0]),
        "n_bands = 24": lambda: fmu_.setUInt64([vr["n_bands"]], [24]),
        "negative band": lambda: instance.set(axle_box_acceleration=[1.0] * 24 + [-2.0]),
    }
    statuses = {}
    for name, call in calls.items():
        try:
            call()
            statuses[name] = 0
        except FMICallException as error:
            statuses[name] = int(error.status)
    instance.initialise()
    step_refused = instance.step()
    instance.set(n_bands=25, axle_box_acceleration=[0.0] * 25)
    step_cleared = instance.step()
    report = {
        "statuses": statuses,
        "step_refused": step_refused,
        "step_cleared": step_cleared,
        "outputs": instance.outputs(),
        "messages": instance.messages,
    }
    instance.free()
    shutil.rmtree(folder)
    return report


def case_cycles(fmu: str, count: str) -> dict:
    """Instantiate/free ``count`` times (every 10th also initialised and stepped); RSS."""
    from fmpy import extract

    folder = extract(fmu)
    open_instance(folder, "warm-up").free(terminate=False)
    warm = open_instance(folder, "warm-init")
    warm.initialise()
    warm.step()
    warm.free()
    rss = [_rss()]
    paths = len(sys.path)
    for index in range(int(count)):
        instance = open_instance(folder, f"cycle{index}")
        if index % 10 == 0:
            instance.initialise()
            instance.step()
            instance.free()
        else:
            instance.free(terminate=False)
        if index % 10 == 9:
            rss.append(_rss())
    shutil.rmtree(folder)
    return {"rss": rss, "sys_path_growth": len(sys.path) - paths}


def _rss() -> int:
    import os

    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def case_cosim(fmu: str) -> dict:
    """libcosim: two executions one after the other, then one execution with two slaves."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)

    def execution(slaves: list[tuple[str, dict]]) -> list[dict]:
        run = CosimExecution.from_step_size(COSIM_STEP_NS)
        observer = CosimObserver.create_last_value()
        run.add_observer(observer)
        indices = []
        for name, values in slaves:
            index = run.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name=name))
            variables = {v.name.decode(): v for v in run.slave_variables(index)}
            for key, value in values.items():
                run.real_initial_value(index, variables[key].reference, float(value))
            indices.append((index, variables))
        ok = bool(run.simulate_until(5 * COSIM_STEP_NS))
        results = []
        for index, variables in indices:
            references = [variables[name].reference for name in OUTPUTS]
            values = observer.last_real_values(index, references)
            outputs = dict(zip(OUTPUTS, map(float, values), strict=True))
            results.append({"ok": ok, "outputs": outputs})
        return results

    first = execution([("a", {})])
    second = execution([("b", {"distance": 30.0})])
    pair = execution([("c", {}), ("d", {"train_speed": 30.0})])
    return {"runs": first + second + pair}


def case_ssp(ssp: str) -> dict:
    """The coupled example's system as an SSP file: fmpy.ssp and libcosim, floor velocity."""
    import numpy as np
    from fmpy.ssp.simulation import simulate_ssp
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    stop, step = 0.6, 0.001
    result = simulate_ssp(ssp, stop_time=stop, step_size=step)
    names = result.dtype.names
    floor_name = next(name for name in names if name.endswith("v_floor"))
    fmpy_floor = np.asarray(result[floor_name], dtype=float)
    fmpy_time = np.asarray(result["time"], dtype=float)

    log_output_level(CosimLogLevel.ERROR)
    run = CosimExecution.from_ssp_file(ssp, step_size=int(round(step * 1e9)))
    observer = CosimObserver.create_last_value()
    run.add_observer(observer)
    slaves = {info.name.decode(): info.index for info in run.slave_infos()}
    building = slaves["building"]
    floor = next(v for v in run.slave_variables(building) if v.name.decode() == "v_floor")
    times, values, ok = [], [], True
    for _ in range(int(round(stop / step))):
        ok = ok and bool(run.step())
        times.append(run.status().current_time / 1e9)
        values.append(float(observer.last_real_values(building, [floor.reference])[0]))
    return {
        "fmpy": {"time": fmpy_time.tolist(), "v_floor": fmpy_floor.tolist()},
        "libcosim": {"ok": ok, "time": times, "v_floor": values},
    }


CASES = {
    "loop": case_loop,
    "two_extractions": case_two_extractions,
    "lifecycle": case_lifecycle,
    "state": case_state,
    "logging_off": case_logging_off,
    "two_builds": case_two_builds,
    "cycles": case_cycles,
    "building": case_building,
    "fmi2_and_fmi3": case_fmi2_and_fmi3,
    "bad_calls": case_bad_calls,
    "cosim": case_cosim,
    "ssp": case_ssp,
}


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in CASES:
        print(f"usage: fmu_hosts.py {{{','.join(CASES)}}} FMU [ARGUMENT ...]", file=sys.stderr)
        return 2
    report = CASES[argv[0]](*argv[1:])
    print(json.dumps(report, allow_nan=False), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
