"""Build dist/RailVib.fmu (FMI 2.0, pythonfmu) or dist/RailVib-fmi3.fmu (FMI 3.0, pythonfmu3).

    python build_fmu.py                       # build and validate dist/RailVib.fmu
    python build_fmu.py --fmi 3               # build and validate dist/RailVib-fmi3.fmu
    python build_fmu.py --run                 # build, then simulate it and print the band table
    python build_fmu.py --run --scenario site_w --speed-kmh 100 --scatter 0.3 --distance 20
    python build_fmu.py --cross-check out/cross-check  # + a tool-chain validation submission
    python build_fmu.py --host-env                     # the environment for C-based tools

The FMU holds the entry module ``fmu_src/railvib_fmu.py`` (FMI 3.0: ``railvib_fmu3.py``), the
slave adaptor ``railvib_fmu_slave.py`` (``railvib_fmu3_slave.py``), the model side both share
``railvib_fmu_model.py``, its interface ``railvib_fmu_spec.py``, wrapper workarounds
``railvib_fmu_host.py`` and the private loader ``railvib_fmu_loader.py``, the ``railvib``
package, the ``models/`` folder and ``railvib_build.json`` (the build's identity) under
``resources/``: it runs in any Python 3.11+ that has numpy and scipy, without railvib
installed.
``--run`` simulates the built file in a fresh Python process whose import path holds neither
this source tree nor an installed railvib ahead of the FMU's resources, so it exercises the FMU
as shipped (it prints where railvib was imported from).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent
SOURCE = ROOT / "fmu_src"
RUNNER = SOURCE / "railvib_fmu_run.py"
BUNDLED = (ROOT / "railvib", ROOT / "models")
#: The modules both FMUs bundle: the shared model side, the interface, the wrapper workarounds
#: and the private loader (railvib_fmu_loader.py).
SHARED_HELPERS = tuple(
    SOURCE / f"railvib_fmu_{name}.py" for name in ("model", "spec", "host", "loader")
)


@dataclass(frozen=True, kw_only=True)
class Flavour:
    """What one FMI version's FMU is built from and with.

    ``script`` is the entry module pythonfmu's builder gets, ``slave`` the adaptor of the shared
    model; ``wrapper`` the builder package, pinned to the ``supported`` versions (their C
    wrappers are the ones the entry and ``railvib_fmu_host.py`` know); ``capabilities`` the
    model-description flags beyond the builder's defaults.
    """

    fmi: int
    script: Path
    slave: Path
    wrapper: str
    supported: tuple[str, ...]
    capabilities: dict
    destination: Path

    @property
    def helpers(self) -> tuple[Path, ...]:
        return (self.slave, *SHARED_HELPERS)

    @property
    def private_modules(self) -> tuple[str, ...]:
        """The top-level modules each build imports privately (railvib_fmu_loader.py): never
        shared with the host's modules of the same names, nor with another build's."""
        return ("railvib", *(path.stem for path in self.helpers))


FLAVOURS = {
    2: Flavour(
        fmi=2,
        script=SOURCE / "railvib_fmu.py",
        slave=SOURCE / "railvib_fmu_slave.py",
        wrapper="pythonfmu",
        supported=("0.7.0",),
        capabilities={"canGetAndSetFMUstate": True, "canSerializeFMUstate": True},
        destination=ROOT / "dist" / "RailVib.fmu",
    ),
    3: Flavour(
        fmi=3,
        script=SOURCE / "railvib_fmu3.py",
        slave=SOURCE / "railvib_fmu3_slave.py",
        wrapper="pythonfmu3",
        supported=("0.3.4",),
        # pythonfmu3's Python API writes canHandleVariableCommunicationStepSize="false" unless
        # it is given (a stale loop variable in Fmi3SlaveBase.to_xml); RailVib handles any step
        capabilities={
            "canGetAndSetFMUState": True,
            "canSerializeFMUState": True,
            "canHandleVariableCommunicationStepSize": True,
        },
        destination=ROOT / "dist" / "RailVib-fmi3.fmu",
    ),
}
#: FMI 2.0's, as before FMI 3.0 came (the default).
SCRIPT = FLAVOURS[2].script
HELPERS = FLAVOURS[2].helpers
DEFAULT_DESTINATION = FLAVOURS[2].destination


class BuildError(RuntimeError):
    """The FMU could not be built, or the built FMU is not valid."""


def build(
    destination: Path | str | None = None,
    *,
    validate: bool = True,
    tables: bool = True,
    fmi: int = 2,
) -> Path:
    """Build the FMI ``fmi`` (2 or 3) FMU at ``destination`` (a ``.fmu`` path) and return it.

    ``destination`` defaults to ``dist/RailVib.fmu`` (FMI 2.0) or ``dist/RailVib-fmi3.fmu``
    (FMI 3.0). ``railvib/`` and ``models/`` are copied without caches (``__pycache__``,
    ``*.pyc``) into a staging folder that the builder (pythonfmu, or pythonfmu3) bundles under
    ``resources/``; then the bytecode of every bundled module is added (:func:`add_bytecode`).
    With ``tables`` the bundled scenarios' soil tables are brought up to date
    (:func:`prepare_tables`) and bundled in ``models/tables/`` (about 19 MB: the FMU starts
    without computing them); without, they are left out (an FMU of about 1.4 MB that computes
    them at its first prediction). With ``validate`` the model description is checked with
    ``fmpy.validation.validate_fmu``; any problem is a BuildError.
    """
    if fmi not in FLAVOURS:
        raise BuildError(f"fmi must be one of {sorted(FLAVOURS)}, got {fmi!r}")
    flavour = FLAVOURS[fmi]
    destination = Path(destination or flavour.destination).resolve()
    if destination.suffix != ".fmu":
        raise BuildError(f"destination must be a .fmu file, got {destination}")
    destination.parent.mkdir(parents=True, exist_ok=True)
    # The builder imports the slave to write its model description: railvib from this tree.
    for path in (str(SOURCE), str(ROOT)):
        if path not in sys.path:
            sys.path.insert(0, path)
    wrapper_version = _wrapper_version(flavour)
    if tables:
        prepare_tables()
    left_out = ("__pycache__", "*.pyc") if tables else ("__pycache__", "*.pyc", "tables")
    with tempfile.TemporaryDirectory(prefix="railvib_fmu_build_") as staging:
        staging = Path(staging)
        project_files = []
        for folder in BUNDLED:
            if not folder.is_dir():
                raise BuildError(f"{folder} is missing: it must be bundled in the FMU")
            target = staging / folder.name
            shutil.copytree(folder, target, ignore=shutil.ignore_patterns(*left_out))
            project_files.append(target)
        project_files.extend(flavour.helpers)
        info = staging / BUILD_INFO
        identity = build_info(project_files, wrapper_version, flavour)
        info.write_text(json.dumps(identity, indent=1) + "\n")
        project_files.append(info)
        built = _run_builder(flavour, destination, project_files, staging)
        add_bytecode(built, staging / "bytecode")
    if validate:
        from fmpy.validation import validate_fmu

        problems = validate_fmu(str(built))
        if problems:
            raise BuildError(f"{built} is not a valid FMU:\n" + "\n".join(problems))
    return built


def add_bytecode(fmu: Path, scratch: Path) -> list[str]:
    """Add to ``fmu`` the bytecode of each of its ``resources/**.py``; the names added.

    Python compiles a module without bytecode at its first import, and an FMU is extracted
    afresh for every run: compiling railvib's 1.2 MB of source was about 0.5 s of CPU of each
    first instantiate on this project's machine. Each ``.py`` gets the ``.pyc`` that this
    interpreter looks for beside it (``__pycache__/<name>.cpython-311.pyc``), compiled from
    the bytes in the FMU with PEP 552's checked hash: the interpreter uses it only while the
    source's hash matches (an edited source is compiled again), and never looks at time stamps
    (extraction does not keep them). Another Python version looks for another name and
    compiles the sources as before. (The builders leave out every ``__pycache__`` they find,
    hence this step after them.)
    """
    import py_compile
    import zipfile
    from importlib.util import cache_from_source

    added = []
    with zipfile.ZipFile(fmu, "a", compression=zipfile.ZIP_DEFLATED) as archive:
        sources = [
            name
            for name in archive.namelist()
            if name.startswith("resources/") and name.endswith(".py")
        ]
        for name in sources:
            source = scratch / name
            source.parent.mkdir(parents=True, exist_ok=True)
            source.write_bytes(archive.read(name))
            compiled = Path(cache_from_source(str(source)))
            py_compile.compile(
                str(source),
                cfile=str(compiled),
                dfile=name,
                doraise=True,
                invalidation_mode=py_compile.PycInvalidationMode.CHECKED_HASH,
            )
            target = compiled.relative_to(scratch).as_posix()
            archive.write(compiled, target)
            added.append(target)
    return added


def _run_builder(flavour: Flavour, destination: Path, project_files: list, staging: Path) -> Path:
    """Run ``flavour``'s builder; the FMU lands at ``destination`` (renamed into place)."""
    if flavour.fmi == 2:
        from pythonfmu.builder import FmuBuilder

        built = FmuBuilder.build_FMU(
            flavour.script, dest=destination, project_files=project_files, **flavour.capabilities
        )
        return Path(built)
    from pythonfmu3.builder import FmuBuilder as Fmu3Builder

    # pythonfmu3 takes a folder and names the file after the model (RailVib.fmu)
    folder = staging / "out"
    built = Fmu3Builder.build_FMU(
        flavour.script, dest=folder, project_files=project_files, **flavour.capabilities
    )
    shutil.move(str(built), str(destination))
    return destination


def prepare_tables(models: Path = ROOT / "models") -> list[Path]:
    """Write ``models/tables/<scenario>.npz`` for every scenario of ``models`` unless up to date.

    Each holds the soil tables of a prediction at the FMU's default train speed and at the
    FMU's default distance and the scenario's distances, and of the passage signal at the
    default distance (:mod:`railvib.io.scenario_tables`). The FMU bundles them with ``models/``
    and the library loads them with the scenario, so neither computes them at start-up. Returns
    the files (re)written.
    """
    from railvib_fmu_spec import DEFAULT_DISTANCE, DEFAULT_SPEED, SIGNAL_SAMPLING_RATE

    from railvib.analyses.table_builder import write_scenario_tables
    from railvib.io.models import list_models, load_scenario, using_models

    written = []
    with using_models(models):
        buildings = sorted(list_models()["buildings"])
        for name in sorted(list_models()["scenarios"]):
            distances = dict.fromkeys((DEFAULT_DISTANCE, *load_scenario(name).distances))
            path, changed = write_scenario_tables(
                name,
                speed=DEFAULT_SPEED,
                distances=list(distances),
                sampling_rate=SIGNAL_SAMPLING_RATE,
                buildings=buildings,
            )
            if changed:
                written.append(path)
    return written


#: The build's identity, beside the slave in resources/ (read by railvib_fmu.py).
BUILD_INFO = "railvib_build.json"


def _wrapper_version(flavour: Flavour = FLAVOURS[2]) -> str:
    """The installed version of ``flavour``'s builder package; BuildError if not supported."""
    import importlib

    try:
        version = importlib.import_module(flavour.wrapper).__version__
    except ImportError:
        version = None
    if version not in flavour.supported:
        found = (
            f"{flavour.wrapper} {version} is installed"
            if version
            else (f"{flavour.wrapper} is not installed")
        )
        raise BuildError(
            f"{found}; the FMI {flavour.fmi}.0 build supports {flavour.wrapper} "
            f"{', '.join(flavour.supported)} (its C wrapper needs the workarounds in "
            f"fmu_src/{flavour.script.name}): pip install -e '.[fmu]'"
        )
    return version


def build_info(
    project_files: list[Path], pythonfmu_version: str, flavour: Flavour = FLAVOURS[2]
) -> dict:
    """The build's identity: a hash of every bundled file, and what it was built with.

    Two builds of the same files with the same builder have the same ``build_id`` (and may
    share their loaded modules in one process); any change of code or models gives a new one.
    ``wrapper``/``pythonfmu`` name the builder package and its version, ``slave`` the slave
    module the loader imports, ``fmi`` the FMI version.
    """
    import numpy

    digest = hashlib.sha256(f"{flavour.wrapper} {pythonfmu_version}\n".encode())
    for path in [flavour.script, *project_files]:
        files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
        for file in files:
            relative = file.relative_to(path.parent).as_posix()
            digest.update(f"{relative}\n".encode() + hashlib.sha256(file.read_bytes()).digest())
    return {
        "build_id": digest.hexdigest()[:16],
        "railvib": _railvib_version(),
        "pythonfmu": pythonfmu_version,
        "python": f"{sys.version_info.major}.{sys.version_info.minor}",
        "python_executable": sys.executable,
        "numpy": numpy.__version__,
        "modules": list(flavour.private_modules),
        "slave": flavour.slave.stem,
        "wrapper": flavour.wrapper,
        "fmi": f"{flavour.fmi}.0",
    }


def _railvib_version() -> str:
    text = (ROOT / "railvib" / "__init__.py").read_text(encoding="utf-8")
    return re.search(r'^__version__ = "([^"]+)"', text, re.MULTILINE).group(1)


def run(fmu: Path, start_values: dict[str, object], *, stop_time: float = 1.0) -> int:
    """Simulate ``fmu`` with ``start_values`` in a fresh process and print its band table.

    The process runs ``fmu_src/railvib_fmu_run.py`` with ``python -P`` (no script directory on
    the path), in a temporary working directory and without PYTHONPATH, so that ``import
    railvib`` inside the FMU finds the bundled copy. Returns the process's exit status.
    """
    command = [sys.executable, "-P", str(RUNNER), str(fmu), "--stop-time", str(stop_time)]
    for name, value in start_values.items():
        command += ["--start", f"{name}={value}"]
    environment = {
        key: value
        for key, value in os.environ.items()
        if key not in ("PYTHONPATH", "RAILVIB_MODELS", "PYTHONSAFEPATH")
    }
    with tempfile.TemporaryDirectory(prefix="railvib_fmu_run_") as cwd:
        return subprocess.run(command, cwd=cwd, env=environment, check=False).returncode


def host_environment() -> dict[str, str]:
    """The environment a C-based FMI tool needs to run RailVib.fmu with THIS Python.

    RailVib.so (pythonfmu's wrapper, and pythonfmu3's in RailVib-fmi3.fmu: the same for both)
    does not link libpython: the tool must preload it
    (``LD_PRELOAD``). The interpreter it starts must find its standard library
    (``PYTHONHOME`` = this Python's base installation, never a virtual environment) and numpy
    and scipy (``PYTHONPATH`` = this environment's site-packages). Linux only (macOS and
    Windows are untested). Raises BuildError where this Python has no shared libpython.
    """
    import sysconfig

    library = Path(sysconfig.get_config_var("LIBDIR") or "") / (
        sysconfig.get_config_var("INSTSONAME") or ""
    )
    if not sys.platform.startswith("linux") or not library.is_file():
        raise BuildError(
            f"no shared libpython found for {sys.executable} ({library}): C-based tools need a "
            "Python built with --enable-shared (Linux)"
        )
    paths = dict.fromkeys(sysconfig.get_paths()[key] for key in ("purelib", "platlib"))
    return {
        "LD_PRELOAD": str(library),
        "PYTHONHOME": sys.base_prefix,
        "PYTHONPATH": os.pathsep.join(paths),
    }


def cross_check(fmu: Path, directory: Path) -> int:
    """Write and check the cross-check submission (``fmu_src/railvib_fmu_crosscheck.py``)."""
    from railvib_fmu_crosscheck import check_submission, write_submission

    model = write_submission(fmu, directory.resolve(), version=_railvib_version())
    problems = check_submission(model)
    for problem in problems:
        print(f"build_fmu: cross-check: {problem}", file=sys.stderr)
    if not problems:
        print(f"wrote {model}: the FMU reproduces its reference (fmpy cross-check rules)")
    return 1 if problems else 0


def _parser() -> argparse.ArgumentParser:
    from railvib.shells.arguments import Parser  # exit 2; an option given twice is refused

    parser = Parser(
        description="Build dist/RailVib.fmu; with --run, simulate it with fmpy and print the "
        "one-third-octave band table."
    )
    parser.add_argument(
        "--fmi",
        type=int,
        choices=sorted(FLAVOURS),
        default=2,
        help="FMI version: 2 (pythonfmu, band outputs as scalars v_total[1..25]; the default) "
        "or 3 (pythonfmu3, band outputs as arrays)",
    )
    parser.add_argument(
        "--dest",
        type=Path,
        default=None,
        help=f"where to write the FMU (default {FLAVOURS[2].destination.relative_to(ROOT)}, "
        f"with --fmi 3 {FLAVOURS[3].destination.relative_to(ROOT)})",
    )
    parser.add_argument("--no-validate", action="store_true", help="skip fmpy's validation")
    parser.add_argument(
        "--no-tables",
        action="store_true",
        help="leave the precomputed soil tables out (a 1.4 MB FMU instead of about 20 MB, whose "
        "first prediction computes them: seconds longer)",
    )
    parser.add_argument("--run", action="store_true", help="simulate the built FMU (fmpy)")
    parser.add_argument(
        "--host-env",
        action="store_true",
        help="print (as shell exports) the environment a C-based FMI tool must be started with "
        "to run RailVib.fmu with this Python, and exit",
    )
    parser.add_argument(
        "--cross-check",
        type=Path,
        default=None,
        metavar="DIR",
        help="also write a tool-chain validation submission in the FMI cross-check layout "
        "below DIR (the FMU, a reference result computed by railvib, .opt, ReadMe) and check it",
    )
    for option, _, kind, text in RUN_OPTIONS:
        parser.add_argument(option, type=kind, default=None, help=f"with --run: {text}")
    return parser


#: The options of --run: (option, FMU parameter, type, help); each is checked before any work
#: as the FMU checks its parameter (its range, in km/h for --speed-kmh).
RUN_OPTIONS = (
    ("--scenario", "scenario", str, "scenario name (default: standard)"),
    ("--speed-kmh", "train_speed", float, "train speed, km/h"),
    ("--scatter", "stiffness_scatter", float, "stiffness scatter q, 1"),
    ("--distance", "distance", float, "distance from track, m"),
    ("--wheelset-mass", "wheelset_mass", float, "kg (0 = scenario)"),
    ("--axle-load", "axle_load", float, "N (0 = scenario)"),
    ("--realisations", "realisations", int, "0 = expectation, n = Monte-Carlo"),
    ("--seed", "seed", int, "Monte-Carlo seed"),
)


def run_start_values(arguments: argparse.Namespace) -> dict[str, object]:
    """The FMU's start values of the --run options given, checked before any work as the FMU
    checks them (railvib_fmu_spec.check_start_values: the option and the value as the user
    gave them, the range in the option's unit); an option of --run without --run is refused."""
    given = {
        name: (option, getattr(arguments, option[2:].replace("-", "_")))
        for option, name, _, _ in RUN_OPTIONS
        if getattr(arguments, option[2:].replace("-", "_")) is not None
    }
    if given and not arguments.run:
        raise ValueError(f"{next(iter(given.values()))[0]} is an option of --run")
    if str(SOURCE) not in sys.path:
        sys.path.insert(0, str(SOURCE))
    from railvib_fmu_spec import check_start_values

    return check_start_values(given)


def _cross_check_without_tables(arguments) -> int:
    """The cross-check submission, with an FMU built without tables: the FMI cross-check
    repository takes FMUs of at most 10 MB (its results equal those with tables, bit for bit)."""
    with tempfile.TemporaryDirectory(prefix="railvib_cross_check_") as folder:
        fmu = build(
            Path(folder) / "RailVib.fmu",
            validate=not arguments.no_validate,
            tables=False,
            fmi=arguments.fmi,
        )
        return cross_check(fmu, arguments.cross_check)


def main(argv: list[str] | None = None) -> int:
    arguments = _parser().parse_args(argv)
    try:
        start_values = run_start_values(arguments)
    except ValueError as error:  # a refused option: before anything is built
        print(f"build_fmu.py: error: {error}", file=sys.stderr)
        return 2
    if arguments.host_env:
        try:
            environment = host_environment()
        except BuildError as error:
            print(f"build_fmu: {error}", file=sys.stderr)
            return 1
        print("# start the C-based tool (fmusim, an FMI Library host, ...) with:")
        for name, value in environment.items():
            print(f"export {name}={shlex.quote(value)}")
        return 0
    try:
        fmu = build(
            arguments.dest,
            validate=not arguments.no_validate,
            tables=not arguments.no_tables,
            fmi=arguments.fmi,
        )
    except BuildError as error:
        print(f"build_fmu: {error}", file=sys.stderr)
        return 1
    print(f"built {fmu}", flush=True)
    if arguments.cross_check is not None:
        status = _cross_check_without_tables(arguments)
        if status or not arguments.run:
            return status
    if not arguments.run:
        return 0
    return run(fmu, start_values)


if __name__ == "__main__":
    sys.exit(main())
