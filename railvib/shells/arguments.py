"""What the command line's subcommands share: the parser (exit 2, an option given twice), number
types of argparse, the train speed option, checks of output paths before any work (writable, a
plot's suffix, matplotlib there), optional packages, and writing an output file atomically.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import math
import os
import sys
import tempfile
from pathlib import Path

from ..base.files import write_text_atomically
from ..engine.case import check_speed
from ..engine.options import OPTION
from ..io.models import load_soil

__all__ = [
    "Parser",
    "add_soil",
    "add_cluster",
    "add_option",
    "add_speed",
    "case_options",
    "OPTIONAL_PACKAGES",
    "check_plot_path",
    "check_writable",
    "finite",
    "integer",
    "missing_extra",
    "require",
    "require_packages",
    "train_speed",
    "with_soil",
    "write_atomically",
    "write_dataset",
]


#: The options given so far in one parse (a namespace attribute, removed when the parse ends).
_GIVEN = "_railvib_options_given"


class _Store(argparse._StoreAction):
    """argparse's ``store``, for an option given more than once: one that takes one value is
    refused (argparse would keep the last value without a word), one that takes several
    (``nargs`` ``+`` or ``*``) takes the values of every occurrence, in order."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = vars(namespace).setdefault(_GIVEN, set())
        if self.dest in given:
            if self.nargs not in ("+", "*"):
                twice = f"{_shown(getattr(namespace, self.dest))}, then {_shown(values)}"
                raise argparse.ArgumentError(self, f"given twice ({twice}); it takes one value")
            values = [*getattr(namespace, self.dest), *values]
        given.add(self.dest)
        setattr(namespace, self.dest, values)


def _shown(value: object) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


class Parser(argparse.ArgumentParser):
    """argparse for railvib's commands (and its scripts): a usage error prints the usage and a
    one-line message and exits with 2; an option given twice is refused if it takes one value
    and takes all the values given if it takes several (:class:`_Store`, for every option of
    every subcommand made with this class)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.register("action", None, _Store)
        self.register("action", "store", _Store)

    def parse_known_args(self, args=None, namespace=None):
        namespace, rest = super().parse_known_args(args, namespace)
        vars(namespace).pop(_GIVEN, None)
        return namespace, rest

    def error(self, message: str) -> None:  # pragma: no cover - argparse calls exit
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog.split()[0]}: error: {message}\n")


_PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")


def finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None


def train_speed(args: argparse.Namespace, scenario) -> float:
    """The train speed in m/s, checked by the case layer (:func:`railvib.engine.case.check_speed`:
    positive and subsonic for the scenario's soil) in the user's unit."""
    if args.speed is not None:
        return check_speed(args.speed, scenario.soil)
    if args.speed_kmh is not None:
        return check_speed(args.speed_kmh, scenario.soil, name="speed_kmh", unit="km/h") * (
            1.0 / 3.6
        )
    return scenario.speeds[-1] if scenario.speeds else 160 / 3.6


def add_soil(parser: argparse.ArgumentParser) -> None:
    """``--soil NAME|PATH``: a soil of models/soils or a soil file instead of the scenario's."""
    parser.add_argument(
        "--soil",
        metavar="NAME|PATH",
        help="soil instead of the scenario's: a name in models/soils or the path of a soil file "
        "(e.g. the site.toml of railvib fit-soil)",
    )


def with_soil(scenario, soil: str | None):
    """``scenario`` with the soil ``--soil`` names (unchanged without one)."""
    if soil is None:
        return scenario
    return dataclasses.replace(scenario, soil=load_soil(soil))


def check_plot_path(path: Path) -> None:
    """Refuse a ``--plot`` path before any work: its suffix, its folder, matplotlib."""
    if path.suffix.lower() not in _PLOT_SUFFIXES:
        raise ValueError(
            f"--plot must end in one of {', '.join(_PLOT_SUFFIXES)}, got {str(path)!r}"
        )
    check_writable("--plot", path)
    require("matplotlib", "--plot")


#: Optional packages by import name, with the extra of railvib's that installs them.
OPTIONAL_PACKAGES = {
    "matplotlib": "plot",
    "dask": "sweep",
    "distributed": "sweep",
    "xarray": "sweep",
    "SALib": "uncertainty",
    "fmpy": "fmu",
}
#: What each extra of railvib's installs (pyproject.toml), of the packages above.
EXTRAS = {
    "sweep": ("dask", "distributed", "xarray"),
    "uncertainty": ("dask", "distributed", "SALib"),
    "plot": ("matplotlib",),
    "fmu": ("fmpy",),
}


def missing_extra(package: str, extra: str, option: str | None = None) -> str:
    """The one-line message for an optional ``package`` that is not installed."""
    what = f"{option} needs" if option else "this command needs"
    return f"{what} {package}, which is not installed: pip install 'railvib[{extra}]'"


def require_packages(command: str, extra: str, packages: dict[str, str | None]) -> None:
    """Refuse ``command`` (ValueError, exit 2) before any work if any of ``packages`` is
    missing, naming every missing one at once and the extras that install them all: the
    command's own ``extra`` for those it has, each package's own extra for the others.

    ``packages`` maps an import name to the option that needs it (None: the command itself).
    """
    missing = [name for name in packages if not _installed(name)]
    if not missing:
        return
    extras = [extra] if any(name in EXTRAS[extra] for name in missing) else []
    for name in missing:
        if name not in EXTRAS[extra] and OPTIONAL_PACKAGES[name] not in extras:
            extras.append(OPTIONAL_PACKAGES[name])
    named = [f"{name} (for {packages[name]})" if packages[name] else name for name in missing]
    listed = named[0] if len(named) == 1 else f"{', '.join(named[:-1])} and {named[-1]}"
    verb = "is" if len(named) == 1 else "are"
    raise ValueError(
        f"{command} needs {listed}, which {verb} not installed: "
        f"pip install 'railvib[{','.join(extras)}]'"
    )


def _installed(package: str) -> bool:
    try:
        return importlib.util.find_spec(package) is not None
    except (ImportError, ValueError):
        return False


def require(package: str, option: str) -> None:
    """Refuse ``option`` (ValueError, exit 2) before any work if ``package`` is missing."""

    try:
        found = importlib.util.find_spec(package) is not None
    except (ImportError, ValueError):
        found = False
    if not found:
        raise ValueError(missing_extra(package, OPTIONAL_PACKAGES[package], option))


def check_writable(option: str, path: Path) -> None:
    """Refuse, before any computation, a path whose file could not be written."""
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ValueError(f"{option} must name a file, got the folder {str(path)!r}")
    if not folder.is_dir():
        raise ValueError(f"{option} folder does not exist: {str(folder)!r} (for {str(path)!r})")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{option} folder is not writable: {str(folder)!r} (for {str(path)!r})")
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{option} file is not writable: {str(path)!r}")


def write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, then rename.

    Parameters
    ----------
    path : pathlib.Path
        Target file; its folder must exist.
    text : str
        The content (UTF-8).

    Raises
    ------
    ValueError
        If the folder does not exist or cannot be written.
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"--output folder does not exist: {str(path.parent)!r}")
    try:
        write_text_atomically(path, text)
    except OSError as error:
        raise ValueError(f"cannot write {str(path)!r}: {error.strerror}") from None


def add_option(parser, name: str, **overrides) -> None:
    """Add the command-line option of the case option ``name`` (its declaration,
    :data:`railvib.engine.options.OPTIONS`: flag, type, choices, default, help with the
    allowed range and the default); ``overrides`` replace argparse keywords."""
    option = OPTION[name]
    value = overrides.get("default", option.default)
    default = f"; default {value}" if value is not None else ""
    keywords = {"default": option.default, "help": f"{option.help}, in {option.allowed}{default}"}
    if option.choices:
        keywords["choices"] = option.choices
        keywords["help"] = f"{option.help}{default}"
    elif option.integer:
        keywords["type"] = integer
    elif option.unit or option.low is not None or option.high is not None:
        keywords["type"] = finite
    else:
        keywords["help"] = f"{option.help}{default}"
    keywords.update(overrides)
    parser.add_argument(option.option, **keywords)


def case_options(args: argparse.Namespace, names) -> dict:
    """The case options ``names`` as the command line gave them (by their flags' names)."""
    return {name: getattr(args, OPTION[name].option[2:].replace("-", "_")) for name in names}


def add_speed(parser, *, nargs: str | None = None, default: str | None = None) -> None:
    """Add the train speed as ``--speed-kmh`` or ``--speed`` (m/s), one of them (``default``
    names what is used without either, for the help text)."""
    option = OPTION["speed"]
    plural = ", one or more" if nargs else ""
    tail = f" (default: {default})" if default else ""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--speed-kmh", type=finite, nargs=nargs, help=f"{option.help}{plural}, km/h{tail}"
    )
    group.add_argument("--speed", type=finite, nargs=nargs, help=f"{option.help}, m/s{plural}")


def write_dataset(dataset, path: Path) -> None:
    """Write an ``xarray.Dataset`` as NetCDF (scipy engine) through a temporary file in the
    same folder, then rename: no half-written file is left behind."""
    handle, temporary = tempfile.mkstemp(dir=path.parent or ".", suffix=".nc.tmp")
    os.close(handle)
    try:
        dataset.to_netcdf(temporary, engine="scipy")
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def add_cluster(parser, *, workers: str) -> None:
    """Add where an analysis runs on Dask: ``--workers N`` local worker processes (``workers``
    names the default, for the help text) or ``--scheduler ADDRESS`` of an existing cluster,
    one of them."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--workers", type=integer, help=f"local Dask worker processes, >= 1 (default: {workers})"
    )
    group.add_argument("--scheduler", help="address of an existing Dask scheduler")
