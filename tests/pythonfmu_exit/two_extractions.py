"""Instantiate the FMU from two extraction folders, step, free, delete; then exit normally.

The FMU may be an FMI 2.0 or an FMI 3.0 one. The host is written here with ctypes and the
standard library only, making the calls fmpy's FMU2Slave / FMU3Slave make, in their order
(load the library, instantiate, initialise, one step, terminate, free, dlclose): under
valgrind, importing fmpy (and numpy with it) cost about 8 s of CPU per run, and the defect
is the wrapper's, whichever host loads it (the C hosts of tests/c_host show it too).
"""

import _ctypes
import ctypes
import os
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree

FMI2_COSIMULATION = 1
FMI2_LOGGER = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p
)
FMI2_ALLOCATE = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FMI2_FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
FMI2_STEP_FINISHED = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int)
FMI3_LOG = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
FMI3_INTERMEDIATE = ctypes.CFUNCTYPE(
    None,
    ctypes.c_void_p,
    ctypes.c_double,
    ctypes.c_bool,
    ctypes.c_bool,
    ctypes.c_bool,
    ctypes.c_bool,
    ctypes.POINTER(ctypes.c_bool),
    ctypes.POINTER(ctypes.c_double),
)


class Fmi2Callbacks(ctypes.Structure):
    _fields_ = [
        ("logger", FMI2_LOGGER),
        ("allocateMemory", FMI2_ALLOCATE),
        ("freeMemory", FMI2_FREE),
        ("stepFinished", FMI2_STEP_FINISHED),
        ("componentEnvironment", ctypes.c_void_p),
    ]


def _log(*arguments) -> None:
    print("fmu:", *arguments, file=sys.stderr)


_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]
CALLBACKS = Fmi2Callbacks(
    logger=FMI2_LOGGER(_log),
    allocateMemory=FMI2_ALLOCATE(lambda n, size: _libc.calloc(n, size)),
    freeMemory=FMI2_FREE(lambda pointer: _libc.free(pointer)),
    stepFinished=FMI2_STEP_FINISHED(),
    componentEnvironment=None,
)
LOG3 = FMI3_LOG(_log)
NO_UPDATE = FMI3_INTERMEDIATE()


def _check(name: str, status: int) -> None:
    if status != 0:
        raise RuntimeError(f"{name} returned status {status}")


def run_fmi2(library, folder: Path, guid: bytes, name: bytes) -> None:
    library.fmi2Instantiate.restype = ctypes.c_void_p
    library.fmi2Instantiate.argtypes = [
        ctypes.c_char_p,
        ctypes.c_int,
        ctypes.c_char_p,
        ctypes.c_char_p,
        ctypes.POINTER(Fmi2Callbacks),
        ctypes.c_int,
        ctypes.c_int,
    ]
    resources = (folder / "resources").as_uri().encode()
    component = library.fmi2Instantiate(
        name, FMI2_COSIMULATION, guid, resources, ctypes.byref(CALLBACKS), 0, 0
    )
    if not component:
        raise RuntimeError("fmi2Instantiate failed")
    component = ctypes.c_void_p(component)
    library.fmi2SetupExperiment.argtypes = [
        ctypes.c_void_p,
        ctypes.c_int,
        ctypes.c_double,
        ctypes.c_double,
        ctypes.c_int,
        ctypes.c_double,
    ]
    _check("fmi2SetupExperiment", library.fmi2SetupExperiment(component, 0, 0.0, 0.0, 0, 0.0))
    _check("fmi2EnterInitializationMode", library.fmi2EnterInitializationMode(component))
    _check("fmi2ExitInitializationMode", library.fmi2ExitInitializationMode(component))
    library.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    _check("fmi2DoStep", library.fmi2DoStep(component, 0.0, 0.1, 1))
    _check("fmi2Terminate", library.fmi2Terminate(component))
    library.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    library.fmi2FreeInstance(component)


def run_fmi3(library, folder: Path, token: bytes, name: bytes) -> None:
    function = library.fmi3InstantiateCoSimulation
    function.restype = ctypes.c_void_p
    function.argtypes = [
        ctypes.c_char_p,
        ctypes.c_char_p,
        ctypes.c_char_p,
        ctypes.c_bool,
        ctypes.c_bool,
        ctypes.c_bool,
        ctypes.c_bool,
        ctypes.POINTER(ctypes.c_uint32),
        ctypes.c_size_t,
        ctypes.c_void_p,
        FMI3_LOG,
        FMI3_INTERMEDIATE,
    ]
    resources = (str(folder / "resources") + os.sep).encode()
    none = (ctypes.c_uint32 * 0)()
    instance = function(
        name, token, resources, False, False, False, False, none, 0, None, LOG3, NO_UPDATE
    )
    if not instance:
        raise RuntimeError("fmi3InstantiateCoSimulation failed")
    instance = ctypes.c_void_p(instance)
    library.fmi3EnterInitializationMode.argtypes = [
        ctypes.c_void_p,
        ctypes.c_bool,
        ctypes.c_double,
        ctypes.c_double,
        ctypes.c_bool,
        ctypes.c_double,
    ]
    _check(
        "fmi3EnterInitializationMode",
        library.fmi3EnterInitializationMode(instance, False, 0.0, 0.0, False, 0.0),
    )
    _check("fmi3ExitInitializationMode", library.fmi3ExitInitializationMode(instance))
    flags = [ctypes.c_bool() for _ in range(3)]
    last = ctypes.c_double()
    library.fmi3DoStep.argtypes = [
        ctypes.c_void_p,
        ctypes.c_double,
        ctypes.c_double,
        ctypes.c_bool,
        *[ctypes.POINTER(ctypes.c_bool)] * 3,
        ctypes.POINTER(ctypes.c_double),
    ]
    status = library.fmi3DoStep(
        instance, 0.0, 0.1, True, *map(ctypes.byref, flags), ctypes.byref(last)
    )
    _check("fmi3DoStep", status)
    _check("fmi3Terminate", library.fmi3Terminate(instance))
    library.fmi3FreeInstance.argtypes = [ctypes.c_void_p]
    library.fmi3FreeInstance(instance)


def main(fmu: str) -> None:
    with zipfile.ZipFile(fmu) as archive:
        description = ElementTree.fromstring(archive.read("modelDescription.xml"))
    fmi3 = description.get("fmiVersion").startswith("3")
    token = description.get("instantiationToken" if fmi3 else "guid").encode()
    identifier = description.find("CoSimulation").get("modelIdentifier")
    platform = "x86_64-linux" if fmi3 else "linux64"
    for index in range(2):
        folder = Path(tempfile.mkdtemp())
        with zipfile.ZipFile(fmu) as archive:
            archive.extractall(folder)
        library = ctypes.CDLL(str(folder / "binaries" / platform / f"{identifier}.so"))
        (run_fmi3 if fmi3 else run_fmi2)(library, folder, token, f"tiny{index}".encode())
        _ctypes.dlclose(library._handle)  # as fmpy's freeInstance does
        shutil.rmtree(folder, ignore_errors=True)
    print("done", flush=True)


if __name__ == "__main__":
    main(sys.argv[1])
