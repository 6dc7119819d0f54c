"""Building railvib objects from TOML tables: keys checked, values converted, refusals placed.

:func:`_arguments` checks a table's keys against a constructor's parameters and converts the
values to their annotated types; :func:`_call` calls the constructor and reports a refusal on the
key that caused it: the ``argument`` of the :class:`~railvib.ArgumentError` the case layer's
checks raise, mapped to the file's key (no parsing of message text). Used by
:mod:`railvib.io.models`.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from .validate import ArgumentError


def _display(path: Path) -> str:
    """``path`` relative to the working directory if it lies below it, else absolute."""
    path = Path(path).absolute()
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


@dataclass(frozen=True)
class _Parameter:
    """One keyword parameter of a class or factory: its type hint and whether it is required."""

    hint: object
    required: bool


def _parameters(target: Callable) -> dict[str, _Parameter]:
    """The keyword parameters of a dataclass or a function, with their type hints."""
    try:
        hints = typing.get_type_hints(target)
    except Exception:  # unresolvable annotations: the constructor checks the values itself
        hints = {}
    if dataclasses.is_dataclass(target):
        return {
            field.name: _Parameter(
                hints.get(field.name, typing.Any),
                field.default is dataclasses.MISSING
                and field.default_factory is dataclasses.MISSING,
            )
            for field in dataclasses.fields(target)
            if field.init
        }
    keyword = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return {
        parameter.name: _Parameter(
            hints.get(parameter.name, typing.Any), parameter.default is inspect.Parameter.empty
        )
        for parameter in inspect.signature(target).parameters.values()
        if parameter.kind in keyword
    }


def _toml_type(value: object) -> str:
    names = {bool: "boolean", int: "integer", float: "float", str: "string", list: "array"}
    for kind, label in names.items():
        if type(value) is kind:
            return f"{label} {value!r}" if kind is not list else label
    if isinstance(value, dict):
        return "table"
    return type(value).__name__


def _convert(value: object, hint: object, where: str) -> object:
    """Check a TOML value against a parameter's type hint; integers are accepted as floats."""
    origin = typing.get_origin(hint)
    if origin in (types.UnionType, typing.Union):
        options = [arg for arg in typing.get_args(hint) if arg is not type(None)]
        problems = []
        for option in options:
            try:
                return _convert(value, option, where)
            except ValueError as error:
                problems.append(str(error))
        if len(options) == 1:
            raise ValueError(problems[0])
        raise ValueError(f"{where}: must be {_hint_name(hint)}, got {_toml_type(value)}")
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{where}: must be a number, got {_toml_type(value)}")
        return float(value)
    if hint in (int, str, bool):
        if type(value) is not hint:
            raise ValueError(f"{where}: must be {_hint_name(hint)}, got {_toml_type(value)}")
        return value
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, list):
            raise ValueError(f"{where}: must be {_hint_name(hint)}, got {_toml_type(value)}")
        item = args[0] if len(args) == 2 and args[1] is Ellipsis else typing.Any
        return tuple(_convert(entry, item, f"{where}[{i}]") for i, entry in enumerate(value))
    return value  # anything else: the constructor decides


def _hint_name(hint: object) -> str:
    if typing.get_origin(hint) in (types.UnionType, typing.Union):
        options = [arg for arg in typing.get_args(hint) if arg is not type(None)]
        return " or ".join(_hint_name(option) for option in options)
    if typing.get_origin(hint) is tuple:
        return "an array"
    return {float: "a number", int: "an integer", str: "a string", bool: "a boolean"}.get(
        hint, str(hint)
    )


def _check_keys(table: Mapping, allowed: typing.Iterable[str], where: str, path: Path) -> None:
    """Refuse keys that are not in ``allowed``, suggesting the nearest allowed one."""
    allowed = list(allowed)
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise ValueError(
                f"{_display(path)}: {where}{key}: unknown key; {hint}"
                f"expected one of: {', '.join(sorted(allowed))}"
            )


def _require(table: Mapping, key: str, where: str, path: Path, kind: type | tuple) -> object:
    """The value of a required key, of a TOML type in ``kind``."""
    if key not in table:
        raise ValueError(f"{_display(path)}: {where}{key}: missing required key")
    value = table[key]
    if not isinstance(value, kind):
        expected = {dict: "a table", str: "a string", list: "an array"}
        label = " or ".join(expected.get(k, k.__name__) for k in _tuple(kind))
        raise ValueError(
            f"{_display(path)}: {where}{key}: must be {label}, got {_toml_type(value)}"
        )
    return value


def _tuple(kind: type | tuple) -> tuple:
    return kind if isinstance(kind, tuple) else (kind,)


def _arguments(
    target: Callable, table: Mapping, path: Path, where: str, *, exclude: tuple = ()
) -> dict:
    """Check ``table``'s keys (minus ``exclude``) against ``target``'s parameters, convert them."""
    parameters = _parameters(target)
    values = {key: value for key, value in table.items() if key not in exclude}
    _check_keys(values, [*exclude, *parameters], where, path)
    return {
        key: _convert(value, parameters[key].hint, f"{_display(path)}: {where}{key}")
        for key, value in values.items()
    }


def _call(
    target: Callable, arguments: dict, path: Path, where: str, *, blame: typing.Iterable[str]
) -> object:
    """Call ``target(**arguments)``; a refusal is reported on the key that caused it.

    The key is the refused argument of an :class:`~railvib.ArgumentError` (its ``argument``),
    if it is among ``blame`` (the keys this file gave); else the given keys whose removal (back
    to the default) makes the call succeed.
    """
    parameters = _parameters(target)
    for key, parameter in parameters.items():
        if parameter.required and key not in arguments:
            raise ValueError(f"{_display(path)}: {where}{key}: missing required key")
    try:
        return target(**arguments)
    except (ValueError, TypeError) as error:
        message = str(error)
        blame = [key for key in blame if key in arguments]
        argument = getattr(error, "argument", None) if isinstance(error, ArgumentError) else None
        if argument and _top_key(argument) in blame and message.startswith(f"{argument} "):
            key, problem = argument, message[len(argument) + 1 :]
        else:
            culprits = [
                key
                for key in blame
                if not parameters[key].required
                and _succeeds(target, {k: v for k, v in arguments.items() if k != key})
            ]
            if culprits:
                key = ", ".join(f"{where}{culprit}" for culprit in culprits)
                raise ValueError(f"{_display(path)}: {key}: {message}") from error
            key, problem = "", message
        label = f"{where}{key}" if key else (where.rstrip(".") or "(file)")
        raise ValueError(f"{_display(path)}: {label}: {problem}") from error


def _top_key(argument: str) -> str:
    """The key of a table an argument name starts with: "rail" of "rail.mass", "layers" of
    "layers[0]"."""
    return argument.split(".", 1)[0].split("[", 1)[0]


def _succeeds(target: Callable, arguments: dict) -> bool:
    try:
        target(**arguments)
    except (ValueError, TypeError):
        return False
    return True


def _description(data: dict, path: Path) -> str:
    value = _require(data, "description", "", path, str)
    if not value.strip() or "\n" in value:
        raise ValueError(f"{_display(path)}: description: must be one non-empty line")
    return value.strip()
