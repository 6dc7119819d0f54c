"""How a build of RailVib.fmu (FMI 2.0 or FMI 3.0) loads its own code, privately.

Both pythonfmu wrappers import the FMU's entry module by name after putting the instance's
``resources/`` first on ``sys.path``. The import is cached in ``sys.modules``: a second
extraction of the FMU, or a different build of it (another version, or the other FMI
version's RailVib, whose modules have the same names), would get the FIRST build's modules,
with the first ``__file__``. So each build, identified by ``resources/railvib_build.json``
(written by ``build_fmu.py``), loads its slave, railvib and the helpers privately: they never
enter ``sys.modules`` under their own names, so neither the host's railvib nor another build's
can stand in for them, and this FMU's code cannot replace the host's.

The entry modules (``railvib_fmu.py``, ``railvib_fmu3.py``) never import this file by name
(a name would be cached like any other): they execute it from the instance's own
``resources/`` when a build is first met, and keep the build in the process-wide record
:func:`registry`.
"""

import importlib
import sys
import types


def registry() -> dict:
    """The process-wide record of loaded builds, ``sys.modules['_railvib_fmu_builds'].builds``:
    ``{build_id: {"slave": module, "build": build info, "first_resources": folder}}``."""
    found = sys.modules.get("_railvib_fmu_builds")
    if found is None:
        found = types.ModuleType("_railvib_fmu_builds", "RailVib.fmu builds loaded here")
        found.builds = {}
        sys.modules["_railvib_fmu_builds"] = found
    return found.builds


def load_privately(build: dict, here: str) -> dict:
    """Import the build's modules from ``here`` without leaving them in ``sys.modules``.

    Every module whose top-level name is in ``build["modules"]`` (railvib, the slave and its
    helpers) is imported from ``here`` while the process's own modules of those names are set
    aside, then put back. The build's modules are registered under
    ``_railvib_fmu_<build_id>.<name>``, with ``__package__`` to match, so that a relative
    import inside a function finds the build's module, not the host's. The slave module is
    ``build["slave"]`` (``railvib_fmu_slave`` for FMI 2.0, ``railvib_fmu3_slave`` for FMI 3.0).
    """
    tops = set(build["modules"])

    def ours(name: str) -> bool:
        return name.partition(".")[0] in tops

    saved = {name: sys.modules.pop(name) for name in list(sys.modules) if ours(name)}
    sys.path.insert(0, here)
    try:
        importlib.invalidate_caches()
        slave = importlib.import_module(build.get("slave", "railvib_fmu_slave"))
        slave.import_everything()
        private = {name: sys.modules.pop(name) for name in list(sys.modules) if ours(name)}
    finally:
        sys.path.remove(here)
        for name in [name for name in sys.modules if ours(name)]:
            del sys.modules[name]
        sys.modules.update(saved)
    prefix = f"_railvib_fmu_{build['build_id']}"
    for name, module in private.items():
        spec = getattr(module, "__spec__", None)
        if spec is not None:
            spec.name = f"{prefix}.{name}"
            module.__package__ = spec.parent
        sys.modules[f"{prefix}.{name}"] = module
    return {"slave": slave, "build": build, "first_resources": here}


def build_class(build: dict, here: str) -> type:
    """The slave class of ``build`` (loaded from ``here`` if this process has not met it)."""
    builds = registry()
    if build["build_id"] not in builds:
        builds[build["build_id"]] = load_privately(build, here)
    return builds[build["build_id"]]["slave"].exported_class(build, builds)
