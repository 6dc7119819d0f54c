"""RailVib-fmi3.fmu's entry module: hands pythonfmu3 this FMU's own slave class, whatever is loaded.

pythonfmu3 0.3.4's C wrapper creates an instance like this (``PySlaveInstance.cpp``): it puts
the instance's ``resources/`` first on ``sys.path``, imports the module named in
``resources/slavemodule.txt`` (this one, ``railvib_fmu3``), finds the class name by matching
each line of THIS FILE, read from the instance's ``resources/``, against
``^class (\\w+)\\(...Fmi3Slave...\\)\\s*:``, and takes that attribute of the imported module.
The line it finds is this one, a line of this docstring, not a class statement:
class RailVib(Fmi3Slave):
The module defines no attribute ``RailVib``: looking it up calls the module's ``__getattr__``
(PEP 562) at every instantiation, which finds the class of the instance's own build:

- The import is cached in ``sys.modules``: a second extraction of the FMU, or a different build
  of it, gets the FIRST module, so this ``__getattr__`` is the first build's, serving every
  build. It only reads the instance's ``resources/railvib_build.json`` (which is first on
  ``sys.path`` at that moment), takes the wrapper's ``resources/`` entry off ``sys.path`` again,
  and lets the instance's own build load its slave and railvib privately
  (``railvib_fmu_loader.py``, executed from the instance's ``resources/``, never imported by
  name): every build, also an FMI 2.0 RailVib in the same process (entry ``railvib_fmu``), runs
  its own code.
- Nothing is defined per instantiation; nothing is loaded lazily from ``resources/`` (the slave
  imports every railvib module and reads the models at once), so a host may delete an
  extraction after freeing its instances.
"""


def __getattr__(name: str):
    """The slave class of the instance being created (``name`` = ``RailVib``)."""
    import json
    import os
    import sys

    if name != "RailVib":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    here = sys.path[0]
    info_path = os.path.join(here, "railvib_build.json")
    if not os.path.isfile(info_path):  # the source tree: plain imports
        from railvib_fmu3_slave import RailVib

        return RailVib
    with open(info_path, encoding="utf-8") as file:
        build = json.load(file)
    imported = sys.modules.get(__name__)
    if imported is not None and imported.__dict__ is globals():  # the wrapper's import
        while here in sys.path:  # pythonfmu3 put it there, once per instance
            sys.path.remove(here)
    builds = sys.modules.get("_railvib_fmu_builds")
    if builds is not None and build["build_id"] in builds.builds:
        return builds.builds[build["build_id"]]["slave"].exported_class(build, builds.builds)
    loader: dict = {}  # a build this process has not met: its own loader, from its resources/
    path = os.path.join(here, "railvib_fmu_loader.py")
    with open(path, encoding="utf-8") as file:
        exec(compile(file.read(), path, "exec"), loader)
    return loader["build_class"](build, here)
