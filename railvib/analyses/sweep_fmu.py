"""Sweep cases through an FMU with fmpy on Dask workers (``railvib.sweep(..., fmu=PATH)``).

One FMU per worker process: a worker plugin receives the FMU's bytes, extracts them ONCE into
a temporary folder of its own (removed when the worker closes), reads the model description and
makes and frees one instance, so that the FMU's build loads its own railvib (privately: for
that moment the process's railvib modules are set aside and the FMU's ``resources/`` are first
on ``sys.path``) in the plugin's setup, before the worker takes a task; every case is then a
fresh instance from that one folder, driven by railvib's fmpy driver
(:mod:`railvib.analyses.fmu_driver`: instantiate, set the parameters in initialisation mode, one
step, read the outputs, terminate, free). A second extraction folder is never used in a process.

This module imports nothing of railvib (but :func:`prepare`, on the client, railvib's
:mod:`~railvib.analyses.cluster`), and the plugin and the task are sent to the workers by value
(cloudpickle; the task through :class:`railvib.analyses.cluster.by_value`, as Dask would pickle
it by reference): a worker unpickles them without importing railvib, and needs none of its own.
(The task used to be pickled by reference: a worker's event loop then imported railvib to
unpickle the next task while the task thread was loading the build with the host's railvib set
aside, imported the FMU's copy half-way and failed, ``_DeadlockError``, and the worker closed;
with every worker gone the sweep waited for ever. Two threads of one worker also loaded the
build at once.)
"""

from __future__ import annotations

import hashlib
import shutil
import sys
import tempfile
import types
from pathlib import Path

import numpy as np
from distributed.diagnostics.plugin import WorkerPlugin

N_BANDS = 25
#: FMU output arrays → sweep column names.
OUTPUTS = {
    "v_total": "v_total_m_per_s",
    "v_static": "v_static_m_per_s",
    "v_dynamic": "v_dynamic_m_per_s",
    "F_dynamic": "F_dynamic_N",
}
#: The name railvib's fmpy driver is loaded under in a worker (not a railvib module name).
DRIVER_MODULE = "railvib_fmu_driver"


class FmuPlugin(WorkerPlugin):
    """Extracts the FMU once into a worker-local temporary folder (removed on teardown), loads
    railvib's fmpy driver (:mod:`railvib.analyses.fmu_driver`, sent as its source: it imports
    only the standard library and fmpy) under a name of its own, and loads the FMU's build by
    making and freeing one instance (setup runs on the worker's event loop before it takes a
    task: no other thread imports meanwhile). ``failure`` says why a setup failed."""

    def __init__(self, name: str, content: bytes, driver_source: str):
        self.name = name
        self.content = content
        self.driver_source = driver_source
        self.folder: str | None = None
        self.model_description = None
        self.driver = None
        self.failure: str | None = "the FMU was not loaded on this worker"

    def setup(self, worker=None) -> None:
        try:
            self._load()
        except Exception as error:
            self.failure = f"the FMU could not be loaded: {type(error).__name__}: {error}"
            raise
        self.failure = None

    def _load(self) -> None:
        from fmpy import extract, read_model_description  # deferred: the fmu extra

        self.folder = tempfile.mkdtemp(prefix="railvib-fmu-")
        archive = Path(self.folder) / "model.fmu"
        archive.write_bytes(self.content)
        unzipped = extract(str(archive), unzipdir=str(Path(self.folder) / "unzipped"))
        self.unzipped = unzipped
        self.model_description = read_model_description(unzipped)
        self.driver = sys.modules.get(DRIVER_MODULE)
        if self.driver is None:  # one driver (one fmpy logger) per worker process
            self.driver = types.ModuleType(DRIVER_MODULE)
            sys.modules[DRIVER_MODULE] = self.driver
            exec(compile(self.driver_source, DRIVER_MODULE, "exec"), self.driver.__dict__)
        with self.driver.Slave(unzipped, self.model_description, "load") as slave:
            errors = slave.errors()
        if errors:
            raise RuntimeError("the FMU refused to load: " + "; ".join(errors))

    def teardown(self, worker=None) -> None:
        if self.folder is not None:
            shutil.rmtree(self.folder, ignore_errors=True)
            self.folder = None


def prepare(client, path: Path, settings: dict):
    """Register the plugin on every worker; (task function, its settings argument). An error of
    a worker's setup (the FMU could not be loaded) is raised here."""
    import cloudpickle  # deferred: comes with the sweep extra (dask)

    from .cluster import by_value  # deferred: on the client only (railvib's)

    module = __import__(__name__, fromlist=["_"])
    if module.__name__ not in cloudpickle.list_registry_pickle_by_value():
        cloudpickle.register_pickle_by_value(module)
    content = Path(path).read_bytes()
    name = f"railvib-fmu-{hashlib.sha256(content).hexdigest()[:16]}"
    # workers of an earlier sweep with this FMU keep their one extraction folder
    present = client.run(_has_plugin, name)
    if not present or not all(present.values()):
        driver = (Path(__file__).parent / "fmu_driver.py").read_text(encoding="utf-8")
        client.register_plugin(FmuPlugin(name, content, driver), name=name)
    arguments = {
        "plugin": name,
        "scenario": settings["scenario"],
        "realisations": settings["realisations"] if settings["method"] == "monte-carlo" else 0,
        "seed": settings["seed"],
        "soil": settings.get("soil_parameter", ""),
    }
    return by_value(run_fmu_cases), arguments


def _has_plugin(name: str, dask_worker=None) -> bool:
    return name in dask_worker.plugins


def run_fmu_cases(cases: list[tuple], arguments: dict) -> list[tuple[int, dict | None, str | None]]:
    """Worker task: each case (index, speed, distance, scatter) through one FMU instance."""
    from distributed import get_worker  # deferred: the sweep extra

    plugin = get_worker().plugins[arguments["plugin"]]
    if plugin.failure is not None:
        return [(index, None, plugin.failure) for index, *_ in cases]
    results = []
    for index, speed, distance, scatter in cases:
        try:
            results.append((index, _simulate(plugin, speed, distance, scatter, arguments), None))
        except Exception as error:
            results.append((index, None, f"{type(error).__name__}: {error}"))
    return results


def _simulate(plugin: FmuPlugin, speed, distance, scatter, arguments) -> dict:
    driver = plugin.driver
    with driver.Slave(plugin.unzipped, plugin.model_description, "sweep") as slave:
        slave.initialise(
            train_speed=speed,
            stiffness_scatter=scatter,
            distance=distance,
            realisations=arguments["realisations"],
            seed=arguments["seed"],
            scenario=arguments["scenario"],
            **({"soil": arguments["soil"]} if arguments.get("soil") else {}),
        )
        status = slave.step(1e-3)
        errors = slave.errors()
        if errors:
            raise RuntimeError("the FMU refused: " + "; ".join(errors))
        if status != driver.FMI_OK:
            raise RuntimeError(f"fmi2DoStep returned status {status}")
        return {
            column: np.array(driver.band_values(slave, output, N_BANDS), dtype=float)
            for output, column in OUTPUTS.items()
        }
