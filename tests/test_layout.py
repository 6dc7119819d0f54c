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
    assert {"_case.py", "predict.py", "railvib_fmu_slave.py"} <= names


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
