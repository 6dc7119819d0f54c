"""RailVib.fmu's entry module: hands pythonfmu this FMU's own slave class, whatever is loaded.

pythonfmu 0.7.0's C wrapper creates an instance like this (``findClass`` in its
``PySlaveInstance.cpp``): it puts the instance's ``resources/`` first on ``sys.path``, imports
the module named in ``resources/slavemodule.txt`` (this one, ``railvib_fmu``), then executes
THIS FILE'S SOURCE once more, read from the instance's ``resources/``, with the imported
module's ``__dict__`` as globals and a fresh dict as locals, and takes the ``Fmi2Slave``
subclass it finds in those locals, by name, from the imported module. Three consequences the
entry below deals with:

- The import is cached in ``sys.modules``: a second extraction of RailVib.fmu, or a different
  build of it, gets the FIRST module, with the first ``__file__``. Here every build loads its
  own slave and railvib privately (``railvib_fmu_loader.py``, executed from the instance's
  ``resources/``, never imported by name); the class is exported under a per-build name.
- Executing the module source again would define the slave class anew at every instantiate
  (a class and its methods per instance, never freed): here the second execution only looks
  the build's class up; nothing is defined twice.
- After that execution the wrapper calls ``Py_DECREF`` on the module's ``__dict__``, a
  reference it borrowed and does not own: one reference per instantiate too few, until the dict
  is freed while the module still uses it. The second execution gives that reference back
  (the versions with the defect are listed in the entry).

Nothing is imported lazily from ``resources/``: the slave imports every railvib module and
reads the scenarios at once, so a host may delete an extraction after freeing its instances
(an instance reads its scenario's precomputed tables and the model files named by its
parameters while it lives).
"""


def _railvib_fmu_entry(reexecuted: bool, here: str) -> dict:
    """The names this execution of the module exports: ``{name: slave class}``.

    ``reexecuted`` is True when pythonfmu's ``findClass`` executes the source with separate
    locals (then ``globals()`` here is the dict it will drop a reference to, and ``here`` is the
    instance's ``resources/``, which pythonfmu has just put first on ``sys.path``). Everything
    it uses is defined inside it: in a second execution, a global name would be looked up in
    the first build's module.
    """
    import ctypes
    import json
    import os
    import sys

    # pythonfmu versions whose C wrapper drops one reference to this module's dict per instance
    drops_globals = ("0.7.0",)

    info_path = os.path.join(here, "railvib_build.json")
    if not os.path.isfile(info_path):  # the source tree, at build time: plain imports
        from railvib_fmu_slave import RailVib

        return {"RailVib": RailVib}
    with open(info_path, encoding="utf-8") as file:
        build = json.load(file)
    if reexecuted and build.get("pythonfmu") in drops_globals:
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))
    while reexecuted and here in sys.path:  # pythonfmu put it there, once per instance
        sys.path.remove(here)
    builds = sys.modules.get("_railvib_fmu_builds")
    if builds is not None and build["build_id"] in builds.builds:
        cls = builds.builds[build["build_id"]]["slave"].exported_class(build, builds.builds)
    else:  # a build this process has not met: its own loader, from its own resources/
        loader: dict = {}
        path = os.path.join(here, "railvib_fmu_loader.py")
        with open(path, encoding="utf-8") as file:
            exec(compile(file.read(), path, "exec"), loader)
        cls = loader["build_class"](build, here)
    exports = {f"RailVib_{build['build_id']}": cls}
    if not reexecuted:  # a plain import (pythonfmu's builder looks the class up by its name)
        exports["RailVib"] = cls
    return exports


_exports = _railvib_fmu_entry(
    globals() is not locals(),
    __import__("sys").path[0]
    if globals() is not locals()
    else __import__("os").path.dirname(__import__("os").path.abspath(__file__)),
)
globals().update(_exports)
locals().update(_exports)
del _exports
