"""The documentation's generated pages: made from the code's own declarations, so they cannot drift.

``python docs/tables.py [DIR]`` writes them (default ``docs/_generated/``); the Sphinx build
(``docs/conf.py``) runs :func:`write_all` before it reads the sources, and the drift tests
(``tests/test_docs.py``) check that the pages hold what the declarations say. Made here:

- ``options.md``: the options of ``railvib.predict`` and ``railvib.passage_signal``, from their
  one declaration (``railvib.engine.options.OPTIONS``);
- ``cli.md``: every subcommand of ``railvib`` with its options, from the command line's own
  argparse parser (flags, values, defaults and help texts as ``--help`` prints them);
- ``fmu_variables.md``: every variable of the FMUs, from ``fmu_src/railvib_fmu_spec.py``
  (``PARAMETERS``, ``OUTPUTS``; ranges from the case layer's ``FMU_LIMITS``);
- ``model_keys.md``: the keys of every model file kind, from the classes and factories the
  loaders call (their keyword parameters, defaults, and the units and descriptions of their
  NumPy-style docstrings);
- ``api.md``: the API reference, one entry for every name in ``railvib.__all__`` (a name the
  groups below do not place lands under "Other", never nowhere) and the engine's entry points.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import inspect
import os
import re
import sys
from collections.abc import Callable, Iterable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _path in (ROOT, ROOT / "fmu_src"):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

GENERATED = Path(__file__).resolve().parent / "_generated"

#: The API reference's groups: a title and the names of ``railvib.__all__`` it holds.
API_GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    (
        "Predictions and passage signals",
        ("predict", "Prediction", "passage_signal", "PassageSignal", "BandGrid"),
    ),
    ("Assessment", ("assess",)),
    (
        "Sweeps, uncertainty, site identification",
        ("sweep", "SweepResult", "uncertainty", "fit_soil"),
    ),
    ("Mitigation and buildings", ("insertion_loss", "InsertionLoss", "load_building", "Building")),
    (
        "Model files",
        (
            "load_scenario",
            "Scenario",
            "load_track",
            "load_soil",
            "load_vehicle",
            "list_models",
        ),
    ),
    (
        "The physical parts",
        (
            "Track",
            "ballast_track",
            "HalfSpace",
            "Layer",
            "LayeredSoil",
            "WinklerSupport",
            "Vehicle",
            "IrregularitySpectra",
            "track_stiffness",
            "support_filter",
            "force_transfer",
            "building_transfer",
            "foundation_stiffness",
        ),
    ),
    ("Errors and the cache", ("ArgumentError", "NonFiniteResult", "cache_info", "clear_caches")),
)

#: The engine's documented entry points (beside ``railvib.__all__``).
ENGINE_ENTRIES: tuple[str, ...] = (
    "railvib.engine.case.prediction_case",
    "railvib.engine.case.Case",
    "railvib.engine.case.fmu_case",
    "railvib.engine.predict.predict_case",
    "railvib.engine.signal.passage_signal_case",
    "railvib.engine.options.Option",
)


# ----------------------------------------------------------------------------------------------
# Markdown helpers
# ----------------------------------------------------------------------------------------------


def _cell(text: object) -> str:
    """``text`` for one cell of a Markdown table (pipes escaped, one line)."""
    return " ".join(str(text).split()).replace("|", "\\|")


def table(header: Iterable[str], rows: Iterable[Iterable[object]]) -> str:
    """A Markdown table."""
    header = list(header)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(value) for value in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _code(text: object) -> str:
    return f"`{text}`" if str(text) else ""


# ----------------------------------------------------------------------------------------------
# predict's options
# ----------------------------------------------------------------------------------------------


def options_page() -> str:
    """The options of predict and passage_signal, from ``railvib.engine.options.OPTIONS``."""
    from railvib.engine.options import OPTIONS

    scopes = {"both": "both", "prediction": "predict", "signal": "passage_signal"}
    rows = [
        (
            _code(option.name),
            scopes[option.scope],
            option.unit or "–",
            option.allowed,
            _code(repr(option.default)) if option.default is not None else "–",
            _code(option.option) if option.option else "–",
            option.help,
        )
        for option in OPTIONS
    ]
    header = ("option", "of", "unit", "allowed", "default", "command line", "meaning")
    return (
        "# Options of predict and passage_signal\n\n"
        "Generated from their one declaration, `railvib.engine.options.OPTIONS`; the command "
        "line's flags and the FMU's ranges are made from the same entries.\n\n"
        + table(header, rows)
    )


# ----------------------------------------------------------------------------------------------
# The command line
# ----------------------------------------------------------------------------------------------


def command_parser() -> argparse.ArgumentParser:
    """The ``railvib`` command line's parser, as ``railvib`` builds it."""
    from railvib.shells import cli

    return cli._parser()


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The subcommands of ``parser`` by name, in the order ``--help`` lists them."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _values(action: argparse.Action) -> str:
    if action.nargs == 0:
        return ""
    if action.choices is not None:
        values = "{" + ",".join(str(choice) for choice in action.choices) + "}"
    else:
        values = action.metavar or action.dest.upper()
    if isinstance(values, tuple):
        values = " ".join(values)
    if action.nargs in ("+", "*"):
        return f"{values} [...]"
    if isinstance(action.nargs, int) and action.nargs > 1:
        return " ".join([values] * action.nargs)
    return values


def option_rows(parser: argparse.ArgumentParser) -> list[tuple[str, str, str]]:
    """(flags, values, help) of every option and argument of ``parser`` but ``--help``."""
    formatter = parser._get_formatter()
    rows = []
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction | argparse._SubParsersAction):
            continue
        flags = ", ".join(action.option_strings) or action.dest
        text = formatter._expand_help(action) if action.help else ""
        rows.append((flags, _values(action), text))
    return rows


def _usage(parser: argparse.ArgumentParser) -> str:
    """The usage line as ``--help`` prints it on a terminal 80 columns wide."""
    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "80"
    try:
        return parser.format_usage().strip()
    finally:
        if saved is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = saved


def cli_page() -> str:
    """Every subcommand of ``railvib`` and its options, from the parser itself."""
    parser = command_parser()
    parts = [
        "# Command-line reference\n\n"
        "Generated from the parser of `railvib` itself (`railvib.shells.cli`): the flags, "
        "values and help texts are those `railvib COMMAND --help` prints. Every command exits "
        "with code 2 on bad arguments or input, naming the value and its allowed range.\n"
    ]
    for name, sub in subcommands(parser).items():
        parts.append(f"\n## railvib {name}\n\n{_cell(sub.description or '')}\n\n")
        parts.append(f"```text\n{_usage(sub)}\n```\n\n")
        rows = [(_code(flags), _code(values), text) for flags, values, text in option_rows(sub)]
        parts.append(table(("option", "values", "meaning"), rows))
    return "".join(parts)


# ----------------------------------------------------------------------------------------------
# The FMU's variables
# ----------------------------------------------------------------------------------------------


def _short(value: object) -> str:
    """A start value as the table shows it (a float to 6 figures)."""
    return f"{value:.6g}" if isinstance(value, float) else repr(value)


def fmu_rows() -> list[tuple[str, ...]]:
    """One row per FMU variable (an array or a band set once), from the spec's own
    ``variable_table``: name, causality, variability, unit, range, start, description."""
    import railvib_fmu_spec as spec

    rows = []
    for name, causality, variability, unit, allowed, description in spec.variable_table():
        parameter = spec.PARAMETER.get(name.partition("[")[0]) if causality == "parameter" else None
        start = _code(_short(parameter.start)) if parameter is not None else "–"
        if parameter is not None and parameter.limits is None:
            allowed = "a string"
        rows.append(
            (_code(name), causality, variability, unit or "–", allowed or "–", start, description)
        )
    return rows


def fmu_page() -> str:
    """The FMUs' variables, from ``fmu_src/railvib_fmu_spec.py``."""
    header = ("name", "causality", "variability", "unit", "range", "start", "description")
    return (
        "# FMU variables\n\n"
        "Generated from the FMUs' one declaration, `fmu_src/railvib_fmu_spec.py` (`PARAMETERS`, "
        "`OUTPUTS`); the ranges are the case layer's (`railvib.engine.options.FMU_LIMITS`). In "
        "RailVib.fmu (FMI 2.0) a band output or array parameter `x[1..25]` is 25 scalars "
        "`x[1]` ... `x[25]`; in RailVib-fmi3.fmu (FMI 3.0) it is one Float64 array `x` of 25 "
        "(Integer is Int32 there).\n\n" + table(header, fmu_rows())
    )


# ----------------------------------------------------------------------------------------------
# The model files' keys
# ----------------------------------------------------------------------------------------------

_PARAMETER_LINE = re.compile(r"^(?P<names>[A-Za-z_][\w, ]*?)\s*:\s*(?P<type>.*)$")


def docstring_parameters(target: Callable) -> dict[str, tuple[str, str]]:
    """``{name: (type, description)}`` from the Parameters section of a NumPy-style docstring
    (``a, b : float`` lines give both names the same entry)."""
    lines = []
    for line in inspect.cleandoc(target.__doc__ or "").splitlines():
        if lines and lines[-1].rstrip().endswith(",") and not lines[-1].startswith(" "):
            lines[-1] = f"{lines[-1].rstrip()} {line.strip()}"  # a list of names over lines
        else:
            lines.append(line)
    result: dict[str, tuple[str, str]] = {}
    inside = False
    current: list[str] = []
    for index, line in enumerate(lines):
        underline = index + 1 < len(lines) and set(lines[index + 1].strip()) == {"-"}
        if underline:
            inside = line.strip() in ("Parameters", "Attributes")
            continue
        if not inside or set(line.strip()) == {"-"}:
            continue
        match = _PARAMETER_LINE.match(line) if not line.startswith(" ") else None
        if match:
            current = [name.strip() for name in match["names"].split(",")]
            for name in current:
                result[name] = (match["type"].strip(), "")
        elif current and line.strip():
            for name in current:
                kind, text = result[name]
                result[name] = (kind, f"{text} {line.strip()}".strip())
    for name, (kind, text) in result.items():  # "As for :func:`other`.": other's entry
        match = re.fullmatch(r"As for :func:`(\w+)`\.?", text)
        other = getattr(inspect.getmodule(target), match[1], None) if match else None
        if other is not None:
            result[name] = docstring_parameters(other).get(name, (kind, text))
    return result


def keyword_parameters(target: Callable) -> dict[str, object]:
    """``{name: default}`` of the keyword parameters of a dataclass or function
    (``inspect.Parameter.empty`` where one is required), as the loaders read them."""
    if dataclasses.is_dataclass(target):
        result = {}
        for field in dataclasses.fields(target):
            if not field.init:
                continue
            if field.default is not dataclasses.MISSING:
                result[field.name] = field.default
            elif field.default_factory is not dataclasses.MISSING:
                result[field.name] = field.default_factory()
            else:
                result[field.name] = inspect.Parameter.empty
        return result
    return {
        name: parameter.default
        for name, parameter in inspect.signature(target).parameters.items()
        if parameter.kind in (parameter.KEYWORD_ONLY, parameter.POSITIONAL_OR_KEYWORD)
    }


def _default(value: object) -> str:
    if value is inspect.Parameter.empty:
        return "required"
    if dataclasses.is_dataclass(value) or callable(value):
        return type(value).__name__ if dataclasses.is_dataclass(value) else "–"
    return _code(repr(value))


def key_rows(target: Callable, exclude: Iterable[str] = ()) -> list[tuple[str, str, str, str]]:
    """(key, type, default, description) for every keyword parameter of ``target``."""
    documented = docstring_parameters(target)
    rows = []
    for name, default in keyword_parameters(target).items():
        if name in exclude:
            continue
        kind, text = documented.get(name, ("", ""))
        rows.append((_code(name), kind, _default(default), text))
    return rows


def model_sections() -> list[tuple[str, str, Callable, tuple[str, ...]]]:
    """(heading, where the keys go, the class or factory the loader calls, keys not from it)."""
    from railvib.io import models
    from railvib.physics import building
    from railvib.physics.irregularity import IrregularitySpectra
    from railvib.physics.pulses import ExcitationPoints
    from railvib.physics.soil import HalfSpace, Layer
    from railvib.physics.track import TrackExcitation
    from railvib.physics.vehicle import Vehicle

    sections = [
        (
            f'Tracks: factory = "{name}"',
            f'`models/tracks/*.toml` with `factory = "{name}"`',
            factory,
            (),
        )
        for name, factory in models.TRACK_FACTORIES.items()
    ]
    sections += [
        (
            "Tracks: [excitation]",
            "the optional `[excitation]` table of a track file",
            TrackExcitation,
            (),
        ),
        ("Soils: [[layers]]", "each `[[layers]]` table of `models/soils/*.toml`", Layer, ()),
        ("Soils: [halfspace]", "the `[halfspace]` table of `models/soils/*.toml`", HalfSpace, ()),
        ("Vehicles", "`models/vehicles/*.toml`", Vehicle, ()),
        (
            "Scenarios: [irregularities]",
            "the `[irregularities]` table of `models/scenarios/*.toml`",
            IrregularitySpectra,
            (),
        ),
        ("Scenarios: [points]", "the `[points]` table of a scenario", ExcitationPoints, ()),
        ("Buildings: [plan]", "the `[plan]` table of `models/buildings/*.toml`", building.Plan, ()),
        ("Buildings: [foundation]", "the `[foundation]` table", building.Foundation, ()),
        ("Buildings: [walls]", "the `[walls]` table", building.Walls, ()),
        ("Buildings: [floor]", "the `[floor]` table and each `[[storey]]`", building.Floor, ()),
    ]
    return sections


def model_keys_page() -> str:
    """The keys of every model file kind, from the classes and factories the loaders call."""
    parts = [
        "# Model file keys\n\n"
        "Generated from the classes and factories that `railvib.io.models` and "
        "`railvib.io.buildings` build from the files: every key is a keyword parameter of "
        "them, under its Python name, with the type, default and description (units included) "
        "of its docstring. A key left out takes the default; an unknown key is refused.\n"
    ]
    for heading, where, target, exclude in model_sections():
        name = f"{target.__module__}.{target.__qualname__}"
        parts.append(f"\n## {heading}\n\nKeys of {where}: the parameters of `{name}`.\n\n")
        parts.append(table(("key", "type", "default", "meaning"), key_rows(target, exclude)))
    return "".join(parts)


# ----------------------------------------------------------------------------------------------
# The API reference
# ----------------------------------------------------------------------------------------------


def api_groups() -> list[tuple[str, list[str]]]:
    """The groups of the API page: every name of ``railvib.__all__`` exactly once."""
    import railvib

    placed = {name for _, names in API_GROUPS for name in names}
    groups = [
        (title, [name for name in names if name in railvib.__all__]) for title, names in API_GROUPS
    ]
    other = sorted(set(railvib.__all__) - placed)
    if other:
        groups.append(("Other", other))
    return groups


def _directive(qualified: str) -> str:
    module, _, name = qualified.rpartition(".")
    target = getattr(importlib.import_module(module), name)
    if inspect.ismodule(target):
        return f"```{{eval-rst}}\n.. automodule:: {target.__name__}\n   :members:\n```\n"
    if inspect.isclass(target):
        return (
            f"```{{eval-rst}}\n.. autoclass:: {qualified}\n   :members:\n"
            "   :exclude-members: __init__, __new__\n```\n"
        )
    return f"```{{eval-rst}}\n.. autofunction:: {qualified}\n```\n"


def api_page() -> str:
    """The API reference: autodoc entries for ``railvib.__all__`` and the engine's entries."""
    parts = [
        "# API reference\n\n"
        "Every name in `railvib.__all__`, from its NumPy-style docstring (units and the "
        "paper's formula numbers in the text). Generated from `railvib.__all__` itself.\n"
    ]
    for title, names in api_groups():
        parts.append(f"\n## {title}\n\n")
        parts += [_directive(f"railvib.{name}") + "\n" for name in names]
    parts.append(
        "\n## The engine's entry points\n\n"
        "The case layer under `predict` and `passage_signal` (docs/architecture.md): a checked, "
        "hashable case made once, computed by the functions below. Scripts that run many cases "
        "(sweeps, the FMU) use them.\n\n"
    )
    parts += [_directive(entry) + "\n" for entry in ENGINE_ENTRIES]
    return "".join(parts)


# ----------------------------------------------------------------------------------------------

PAGES: dict[str, Callable[[], str]] = {
    "options.md": options_page,
    "cli.md": cli_page,
    "fmu_variables.md": fmu_page,
    "model_keys.md": model_keys_page,
    "api.md": api_page,
}


def write_all(directory: Path = GENERATED) -> list[Path]:
    """Write every generated page into ``directory`` (only those whose text changed, so that
    Sphinx rebuilds what changed); return their paths."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in PAGES.items():
        path = directory / name
        text = make()
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
        paths.append(path)
    return paths


if __name__ == "__main__":
    for written in write_all(Path(sys.argv[1]) if len(sys.argv) > 1 else GENERATED):
        print(written)
