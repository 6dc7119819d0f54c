"""What RailVib.fmu does about pythonfmu 0.7.0's C wrapper: the host's logger, strings, imports.

The wrapper (``binaries/<platform>/RailVib.so``, pythonfmu's shipped ``PySlaveInstance.cpp``
and ``fmi2.cpp``) has three habits that the slave works around from the Python side:

- **Messages with loggingOn = False.** The wrapper passes a message to the host only while debug
  logging is on, so an error would never reach a host that instantiated with
  ``loggingOn = fmi2False``. FMI 2.0 lets an FMU log error messages whatever ``loggingOn``
  says. :class:`HostLogger` reads, from the wrapper's logger object (whose address pythonfmu
  hands the slave as its ``logger`` argument), the debug-logging flag and the host's
  ``fmi2CallbackFunctions``; while the flag is off, error messages are passed to the host's
  logger function directly. The object's layout is checked against the instance name it holds
  before anything is read from it; if it does not match, messages go the wrapper's way only.
- **Strings that are not UTF-8.** ``fmi2SetString`` decodes every value as UTF-8 before it calls
  the slave; an undecodable value leaves a NULL item in the list and a pending
  ``UnicodeDecodeError``, which ends in ``fmi2Fatal``. :func:`guarded_string_setter` makes
  ``set_string`` an instance attribute, which Python's attribute lookup finds without
  consulting the pending error; it clears the error, refuses the NULL items (never touching
  them) like any other bad value, and passes the others on.
- **Exit.** The wrapper keeps its interpreter state in a static ``std::shared_ptr<PyState>``
  whose destructor it registers with ``__cxa_atexit`` when it is loaded, and it has an unload
  destructor (``onLibraryUnload`` in ``.fini_array``) that calls ``finalizePythonInterpreter``,
  i.e. ``pyState = nullptr``. At ``exit()`` the exit handlers run first and free the
  shared_ptr's 128-byte control block but leave the pointer; ``_dl_fini`` then runs
  ``onLibraryUnload``, which decrements a count inside the freed block: a 4-byte write into
  the heap (a free chunk's ``bk`` link when the chunk is binned). The next ``free`` that meets
  it aborts with ``corrupted double-linked list`` (Python hosts: fmpy, libcosim; seen in
  libgfortran's ``close_units``), or, in a C host, where the same exit also finalises the
  interpreter, ``Py_FinalizeEx`` dies with SIGSEGV: after all output was written, in 1 of 3 to
  5 of 6 runs. Found with valgrind and gdb (a copy that ``dlclose`` really unloads runs the two
  in the safe order; the first copy is never unloaded: its GNU_UNIQUE symbols pin it).
  :func:`finalise_before_unloading` registers the wrapper's own ``finalizePythonInterpreter``
  with the same exit handlers at the first instantiate, after the wrapper's destructor was
  registered, so that it runs before it: ``pyState`` is then empty and both destructors find
  nothing to free. It takes (and keeps) a handle to the loaded copy, which pins it, so the
  handler can never point into an unloaded library.
- **Imports.** See ``railvib_fmu.py``: each build loads its own modules privately.

pythonfmu3 0.3.4's wrapper (RailVib-fmi3.fmu, ``binaries/x86_64-linux/RailVib.so``) shares the
last three habits: its ``fmi3SetString`` decodes the same way (:func:`guarded_string_setter`
serves it unchanged), it has the same static ``pyState`` and unload destructor (measured with
valgrind: the same invalid read and write in ``finalizePythonInterpreter`` at every exit; a C
host aborted in 20 of 20 runs; :func:`finalise_before_unloading` with ``platform =
"x86_64-linux"``), and it imports the entry module by name (``railvib_fmu3.py``). It does pass
an error message to the host whatever ``loggingOn`` says (only messages logged as debug are
dropped), so :class:`HostLogger` is not needed there.
"""

from __future__ import annotations

import ctypes
import importlib
import os
import pkgutil
import sys
from pathlib import Path

#: Byte offsets in the wrapper's ``Fmi2Logger`` (libstdc++, x86-64): vtable pointer, then
#: ``bool debugLogging_``, ``std::string instanceName_`` (data pointer, length), the category
#: vector, and ``const fmi2CallbackFunctions* f_``.
_DEBUG_FLAG, _NAME_DATA, _NAME_LENGTH, _CALLBACKS = 8, 16, 24, 72
#: In ``fmi2CallbackFunctions``: the logger function first, ``componentEnvironment`` fifth.
_LOGGER_FUNCTION, _ENVIRONMENT = 0, 32

_LOGGER_TYPE = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p
)


def _pointer_at(address: int) -> int:
    return ctypes.c_void_p.from_address(address).value or 0


class HostLogger:
    """The host's FMI logger, reached past the wrapper's debug-logging filter (see module doc).

    ``HostLogger.attach(address, instance_name)`` returns None when the wrapper's logger object
    at ``address`` does not have the expected layout.
    """

    def __init__(self, address: int, instance_name: bytes):
        self._address = address
        self._name = instance_name

    @classmethod
    def attach(cls, address: object, instance_name: str) -> HostLogger | None:
        if not isinstance(address, int) or address <= 0 or ctypes.sizeof(ctypes.c_void_p) != 8:
            return None
        name = instance_name.encode("utf-8", "replace")
        try:
            length = ctypes.c_size_t.from_address(address + _NAME_LENGTH).value
            data = _pointer_at(address + _NAME_DATA)
            if length != len(name) or not data or ctypes.string_at(data, length) != name:
                return None
            callbacks = _pointer_at(address + _CALLBACKS)
            if not callbacks or not _pointer_at(callbacks + _LOGGER_FUNCTION):
                return None
        except (OSError, ValueError):
            return None
        return cls(address, name)

    def debug_logging(self) -> bool:
        """The wrapper's current debug-logging flag (``loggingOn``/``fmi2SetDebugLogging``)."""
        return bool(ctypes.c_bool.from_address(self._address + _DEBUG_FLAG).value)

    def error(self, status: int, category: str, message: str) -> None:
        """Pass ``message`` to the host's logger now (printf-escaped, as FMI asks)."""
        callbacks = _pointer_at(self._address + _CALLBACKS)
        function = _LOGGER_TYPE(_pointer_at(callbacks + _LOGGER_FUNCTION))
        environment = _pointer_at(callbacks + _ENVIRONMENT)
        text = message.replace("%", "%%").encode("utf-8", "replace")
        function(environment or None, self._name, status, category.encode(), text)


_PYERR_CLEAR = ctypes.pythonapi.PyErr_Clear
_LIST_ITEM = ctypes.pythonapi.PyList_GetItem
_LIST_ITEM.restype = ctypes.c_void_p
_LIST_ITEM.argtypes = (ctypes.py_object, ctypes.c_ssize_t)


def guarded_string_setter(set_strings, refuse):
    """A ``set_string(vrs, values)`` that survives values the wrapper could not decode.

    ``set_strings(vrs, values)`` takes the decodable ones; ``refuse(vr)`` is told the value
    reference of each undecodable one. The items of ``values`` that are NULL are never read
    (reading one from Python would crash the process).
    """

    def set_string(vrs, values, _clear=_PYERR_CLEAR, _item=_LIST_ITEM):
        _clear()  # the wrapper's pending UnicodeDecodeError, if any
        good_vrs, good_values = [], []
        for index, vr in enumerate(vrs):
            if _item(values, index) is None:  # NULL: not valid UTF-8
                refuse(vr)
            else:
                good_vrs.append(vr)
                good_values.append(values[index])
        set_strings(good_vrs, good_values)

    return set_string


#: The shells around railvib's engine (command line, figures, plots, Dask sweeps): the FMU never
#: runs them, and importing them would cost a host matplotlib and dask at every start.
SHELL_MODULES = ("shells", "analyses.sweep_fmu")


def import_everything(package) -> list[str]:
    """Import every submodule of ``package`` now but the shells; the names skipped.

    An FMU may be unzipped into a folder that the host deletes while the imported modules live
    on: nothing may be imported from it later. The shell modules (:data:`SHELL_MODULES`, with
    their submodules) and modules that need a missing optional package are skipped: the FMU
    does not use them.
    """
    shells = {f"{package.__name__}.{name}" for name in SHELL_MODULES}
    skipped = []
    pending = [package]
    while pending:
        parent = pending.pop()
        for info in pkgutil.iter_modules(parent.__path__, parent.__name__ + "."):
            if info.name in shells:
                skipped.append(info.name)
                continue
            try:
                module = importlib.import_module(info.name)
            except ImportError as error:
                if error.name is None or error.name.partition(".")[0] == package.__name__:
                    raise
                skipped.append(info.name)
                continue
            if info.ispkg:
                pending.append(module)
    return skipped


#: The wrapper copies whose finalisation is registered, with the handles that pin them.
_FINALISING: dict[str, ctypes.CDLL] = {}


def finalise_before_unloading(resources: str | None, model: str, platform: str = "linux64") -> bool:
    """Register the wrapper's ``finalizePythonInterpreter`` with ``atexit`` (once per library).

    ``resources`` is the instance's resources folder; the wrapper is
    ``../binaries/<platform>/<model>.so`` beside it (``linux64`` in an FMI 2.0 FMU,
    ``x86_64-linux`` in an FMI 3.0 one: pythonfmu3 0.3.4's wrapper has the same static
    ``pyState`` and unload destructor, and the same defect at exit), already loaded by the host
    (it is looked up with ``RTLD_NOLOAD``, never loaded again). Returns True if it is
    registered (now or before); False where it cannot be (not Linux, the library not found or
    not loaded).
    """
    if not resources or not sys.platform.startswith("linux"):
        return False
    library = Path(resources).parent / "binaries" / platform / f"{model}.so"
    try:
        key = str(library.resolve(strict=True))
    except OSError:
        return False
    if key in _FINALISING:
        return True
    try:
        wrapper = ctypes.CDLL(key, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
        finalise = ctypes.cast(wrapper.finalizePythonInterpreter, ctypes.c_void_p).value
        # atexit() itself is not exported by glibc; __cxa_atexit with no DSO handle is the
        # same registration (the argument is ignored by the function, which takes none)
        register = ctypes.CDLL(None).__cxa_atexit
        register.argtypes = (ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
        if register(finalise, None, None) != 0:
            return False
    except (OSError, AttributeError):
        return False
    _FINALISING[key] = wrapper
    return True
