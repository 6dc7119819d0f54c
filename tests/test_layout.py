"""The code's layout stays readable: short functions, modules of one part each (issue 12).

A function over 120 lines or a module over 700 lines in ``railvib/`` or ``fmu_src/`` is a
sign that it does several things; split it into named helpers instead of raising the limits.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("railvib", "fmu_src")
MAX_FUNCTION_LINES = 120
MAX_MODULE_LINES = 700


def _sources() -> list[Path]:
    return sorted(path for folder in FOLDERS for path in (ROOT / folder).rglob("*.py"))


def test_the_sources_are_found():
    names = {path.name for path in _sources()}
    assert {"case.py", "predict.py", "railvib_fmu_slave.py"} <= names


def test_no_function_is_longer_than_120_lines():
    long = []
    for path in _sources():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f"{path.relative_to(ROOT)}: {node.name} ({lines} lines)")
    assert long == []


def test_no_module_is_longer_than_700_lines():
    long = [
        f"{path.relative_to(ROOT)} ({lines} lines)"
        for path in _sources()
        if (lines := len(path.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES
    ]
    assert long == []


# ----------------------------------------------------------------------------------------------
# Packages by layer (issue 20): the folders say what a module is; no import circles
# ----------------------------------------------------------------------------------------------
LAYERS = ("shells", "analyses", "engine", "io", "physics", "base")
#: The most modules directly in railvib/ (the rest lives in the layers' packages).
MAX_TOP_MODULES = 12


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, modules) -> set[str]:
    """The railvib modules ``path`` imports, wherever the import stands (deferred ones and
    those under ``if TYPE_CHECKING:`` included), resolved to module names: ``from P import n``
    imports the module ``P.n`` where there is one, else ``P`` (a name defined in ``P``)."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.startswith("railvib"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join([*base, *([node.module] if node.module else [])])
            elif (node.module or "").startswith("railvib"):
                target = node.module
            else:
                continue
            for alias in node.names:
                found.add(
                    f"{target}.{alias.name}" if f"{target}.{alias.name}" in modules else target
                )
    return found


def _graph() -> dict[str, set[str]]:
    paths = sorted((ROOT / "railvib").rglob("*.py"))
    modules = {_module_name(path): path for path in paths}
    return {name: _imports(path, modules) & set(modules) for name, path in modules.items()}


def test_railvib_is_packages_by_layer_with_few_modules_at_its_top():
    top = sorted(path.name for path in (ROOT / "railvib").glob("*.py"))
    assert len(top) <= MAX_TOP_MODULES, top
    packages = {
        path.name for path in (ROOT / "railvib").iterdir() if (path / "__init__.py").is_file()
    }
    assert packages == set(LAYERS)


def test_no_layer_imports_a_layer_above_it():
    rank = {layer: index for index, layer in enumerate(LAYERS)}
    upward = [
        f"{module} -> {target}"
        for module, targets in _graph().items()
        if module.count(".") >= 1
        for target in targets
        if target.count(".") >= 1 and rank[target.split(".")[1]] < rank[module.split(".")[1]]
    ]
    assert upward == []


def test_no_import_circle_counting_deferred_imports():
    graph = _graph()
    # The package railvib itself (its __init__) imports the public API from the layers; a
    # module that imported it back would close a circle: none may.
    assert [module for module, targets in graph.items() if "railvib" in targets] == []
    state: dict[str, int] = {}
    circles = []

    def visit(module: str, path: list[str]) -> None:
        state[module] = 1
        for target in sorted(graph[module]):
            if state.get(target) == 1:
                circles.append(path[path.index(target) :] + [target])
            elif target not in state:
                visit(target, [*path, target])
        state[module] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert circles == []


def test_the_circle_check_finds_a_circle(tmp_path, monkeypatch):
    """The check above can fail: two modules that import each other are a circle."""
    package = tmp_path / "railvib"
    (package / "base").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "base" / "__init__.py").write_text("")
    (package / "base" / "a.py").write_text("def f():\n    from .b import g\n")
    (package / "base" / "b.py").write_text("from .a import f\n")
    monkeypatch.setattr(__import__(__name__), "ROOT", tmp_path)
    graph = _graph()
    assert graph["railvib.base.a"] == {"railvib.base.b"}
    assert graph["railvib.base.b"] == {"railvib.base.a"}
    with __import__("pytest").raises(AssertionError):
        test_no_import_circle_counting_deferred_imports()


def _parameters_named(name: str) -> list[str]:
    """The functions in railvib/ and fmu_src/ with a parameter called ``name``."""
    found = []
    for path in _sources():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                arguments = node.args
                every = arguments.posonlyargs + arguments.args + arguments.kwonlyargs
                if name in {argument.arg for argument in every}:
                    found.append(f"{path.relative_to(ROOT).as_posix()}:{node.name}")
    return sorted(found)


def test_an_option_is_spelt_out_in_the_two_public_signatures_only():
    assert _parameters_named("pulse_filter") == [
        "railvib/engine/predict.py:predict",
        "railvib/engine/signal.py:passage_signal",
    ]
    assert _parameters_named("unevenness") == [
        "railvib/engine/excitation.py:roughness_spectrum",
        "railvib/engine/predict.py:predict",
        "railvib/engine/signal.py:passage_signal",
    ]


def test_importing_railvib_and_its_command_line_loads_no_optional_package():
    """Deferred imports stand only where they defer an optional package: importing railvib
    (the FMU does) and the command line must not load one."""
    import subprocess
    import sys

    code = (
        "import sys, railvib, railvib.shells.cli\n"
        "print(sorted(m for m in ('dask', 'distributed', 'xarray', 'matplotlib', 'fmpy') "
        "if m in sys.modules))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"
