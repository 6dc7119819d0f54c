"""The documentation cannot drift from the code (issue 34).

- every ``python`` and ``pycon`` block of the guide pages runs, in page order in one namespace,
  and a ``pycon`` block's shown outputs are checked (doctest);
- every command of a ``bash`` block (``railvib ...`` in process through the CLI's ``main``,
  ``python SCRIPT`` of the repository in a fresh process) runs and exits 0, and a ``text``
  block that starts with ``$ railvib ...`` is run and its output compared, numbers to the digits
  shown;
- every file, folder or module path the docs name exists;
- the generated tables (``docs/tables.py``) hold every option of every subcommand, every FMU
  variable, every model key and every public name.

A block is run as written unless an HTML comment just before it says otherwise:

- ``<!-- docs-test: replace "OLD" "NEW" -->`` runs it in reduced form (several may stand one
  after the other; every OLD must occur in the block);
- ``<!-- docs-test: skip REASON -->`` does not run it (the reason is reported; used where a
  block needs what the suite does not start, e.g. a Dask scheduler at a host of your own).
"""

from __future__ import annotations

import contextlib
import doctest
import importlib
import io
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))

import tables  # noqa: E402  (docs/tables.py)

#: The pages whose examples are run: the getting-started page and the user's guide.
GUIDE = sorted([ROOT / "README.md", DOCS / "getting_started.md", *(DOCS / "guide").glob("*.md")])
#: Every page whose paths are checked: the docs' own Markdown, the README, models/README.md.
PAGES = sorted(
    {
        *DOCS.glob("*.md"),
        *DOCS.glob("*/*.md"),
        ROOT / "README.md",
        ROOT / "models" / "README.md",
    }
    - set(DOCS.glob("_generated/*.md"))
)

_FENCE = re.compile(r"^```(?P<lang>[\w{}-]*)[^\n]*\n(?P<code>.*?)^```[ \t]*$", re.M | re.S)
_MARKER = re.compile(r"<!--\s*docs-test:\s*(?P<what>skip|replace)\b(?P<rest>.*?)-->", re.S)


@dataclass(frozen=True)
class Block:
    """One fenced block of a page, with the markers written just before it."""

    page: Path
    line: int
    lang: str
    code: str
    skip: str | None
    replacements: tuple[tuple[str, str], ...]

    @property
    def name(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"

    def reduced(self) -> str:
        code = self.code
        for old, new in self.replacements:
            assert old in code, f"{self.name}: the replaced text {old!r} is not in the block"
            code = code.replace(old, new)
        return code


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` in order."""
    text = page.read_text(encoding="utf-8")
    found = []
    for match in _FENCE.finditer(text):
        before = text[: match.start()]
        markers = []
        for marker in reversed(list(_MARKER.finditer(before))):  # those right before the fence
            if before[marker.end() :].strip() and not _only_markers(before[marker.end() :]):
                break
            markers.append(marker)
        skip = next((m["rest"].strip() for m in markers if m["what"] == "skip"), None)
        replacements = tuple(
            tuple(shlex.split(m["rest"])) for m in reversed(markers) if m["what"] == "replace"
        )
        for pair in replacements:
            assert len(pair) == 2, f"{page}: a replace marker takes two quoted strings: {pair}"
        found.append(
            Block(
                page=page,
                line=before.count("\n") + 1,
                lang=match["lang"],
                code=match["code"],
                skip=skip,
                replacements=replacements,
            )
        )
    return found


def _only_markers(text: str) -> bool:
    return not _MARKER.sub("", text).strip()


@pytest.fixture
def in_scratch(tmp_path, monkeypatch):
    """A scratch working directory that sees the repository's examples/ (what the examples
    read), so that what the examples write lands there."""
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    return tmp_path


# ----------------------------------------------------------------------------------------------
# Python blocks
# ----------------------------------------------------------------------------------------------


# ----------------------------------------------------------------------------------------------
# Command lines
# ----------------------------------------------------------------------------------------------

#: Commands shown for installing, testing and building, which the suite does not run again.
_NOT_RUN = re.compile(r"^(python3? -m (pip|pytest|sphinx)|pip )")


def commands(code: str) -> list[str]:
    """The commands of a shell block: continuation lines joined, comments and ``$`` dropped,
    ``a && b`` split."""
    joined = re.sub(r"\\\n\s*", " ", code)
    result = []
    for line in joined.splitlines():
        line = line.strip().removeprefix("$ ")
        line = re.sub(r"\s+#.*$", "", line) if not line.startswith("#") else ""
        for command in line.split(" && "):
            if command.strip():
                result.append(command.strip())
    return result


def run_command(command: str, cwd: Path) -> tuple[int, str, str]:
    """Run ``command``: ``railvib ...`` through the CLI's main in this process (its caches
    shared, as one user's session would), ``python SCRIPT ...`` in a fresh process."""
    words = shlex.split(command)
    if words[0] == "railvib":
        from railvib.shells.cli import main

        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(words[1:])
            except SystemExit as exit:  # argparse's --help and usage errors
                code = exit.code
        return int(code or 0), out.getvalue(), err.getvalue()
    assert words[0] in ("python", "python3"), f"not a command the docs may show: {command}"
    script = ROOT / words[1]
    assert script.is_file(), f"{command}: no script {words[1]} in the repository"
    result = subprocess.run(
        [sys.executable, str(script), *words[2:]],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    return result.returncode, result.stdout, result.stderr


def runnable(page: Path) -> list[Block]:
    """The blocks of ``page`` that the suite runs: Python, pycon and shell blocks not skipped."""
    kinds = ("python", "pycon", "bash", "console", "sh")
    return [block for block in blocks(page) if block.lang in kinds and block.skip is None]


def _run_python(block: Block, namespace: dict) -> None:
    if block.lang == "python":
        exec(compile(block.reduced(), block.name, "exec"), namespace)
        return
    parser = doctest.DocTestParser()
    test = parser.get_doctest(block.reduced(), namespace, block.name, str(block.page), block.line)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    output = io.StringIO()
    runner.run(test, out=output.write, clear_globs=False)
    assert runner.failures == 0, f"{block.name}:\n{output.getvalue()}"


@pytest.mark.parametrize(
    "page",
    [page for page in GUIDE if runnable(page)],
    ids=lambda page: str(page.relative_to(ROOT)),
)
def test_the_examples_of_the_page_run(page, in_scratch, capsys):
    """Every example of the page, in page order in one scratch folder, as a reader would run
    them: the Python blocks in one namespace (a pycon block's outputs checked), each command of a
    shell block exiting 0 (a later command reads what an earlier one wrote)."""
    namespace: dict = {"__name__": "__main__"}
    for block in runnable(page):
        if block.lang in ("python", "pycon"):
            _run_python(block, namespace)
            continue
        for command in commands(block.reduced()):
            if _NOT_RUN.match(command):
                continue
            code, out, err = run_command(command, in_scratch)
            assert code == 0, f"{block.name}: {command}\nexit {code}\n{out[-2000:]}\n{err[-3000:]}"
    capsys.readouterr()


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _agree(shown: str, actual: str) -> bool:
    """Lines equal but for the numbers, which agree to the last digit shown (± 1 of it)."""
    if _NUMBER.sub("#", shown).split() != _NUMBER.sub("#", actual).split():
        return False
    for a, b in zip(_NUMBER.findall(shown), _NUMBER.findall(actual), strict=True):
        digits = len(a.split("e")[0].partition(".")[2])
        exponent = int(a.split("e")[1]) if "e" in a else 0
        if abs(float(a) - float(b)) > 1.01 * 10.0 ** (exponent - digits):
            return False
    return True


def shown_outputs() -> list[Block]:
    return [
        block
        for page in GUIDE
        for block in blocks(page)
        if block.lang == "text" and block.code.startswith("$ railvib") and block.skip is None
    ]


@pytest.mark.parametrize("block", shown_outputs(), ids=lambda block: block.name)
def test_shown_command_outputs_are_what_the_command_prints(block, in_scratch):
    text = block.reduced()
    first, _, shown = text.partition("\n")
    while first.endswith("\\"):  # a command over several lines
        more, _, shown = shown.partition("\n")
        first = first[:-1] + " " + more.strip()
    code, out, err = run_command(first.removeprefix("$ "), in_scratch)
    assert code == 0, err
    shown_lines = [line for line in shown.splitlines() if line.strip()]
    actual_lines = [line for line in out.splitlines() if line.strip()]
    assert len(shown_lines) == len(actual_lines), out
    for shown_line, actual_line in zip(shown_lines, actual_lines, strict=True):
        assert _agree(shown_line, actual_line), f"shown:  {shown_line}\nprints: {actual_line}"


def test_the_number_comparison_can_fail():
    assert _agree("KB_Fmax 0.2645 (day)", "KB_Fmax 0.26451 (day)")
    assert not _agree("KB_Fmax 0.2645 (day)", "KB_Fmax 0.2660 (day)")
    assert not _agree("KB_Fmax 0.2645 (day)", "KB_Fmax 0.2645 (night)")


# ----------------------------------------------------------------------------------------------
# Paths and modules named in the docs
# ----------------------------------------------------------------------------------------------

_TOP = "railvib|fmu_src|tests|benchmarks|examples|docs|models"
_PATH = re.compile(rf"(?<![\w./-])(?:{_TOP})/[\w.*/<>-]*[\w*/>]")
_MODULE = re.compile(r"(?<![\w./-])railvib(?:\.\w+)+(?![\w-])")  # not a key railvib.x-y
_LINK = re.compile(r"\]\((?!https?:|mailto:|#)([^)\s]+)\)")


def named_paths(page: Path) -> set[str]:
    text = page.read_text(encoding="utf-8")
    return {m.group(0) for m in _PATH.finditer(text)}


def _exists(path: str) -> bool:
    if "<" in path:  # a pattern such as models/tables/<scenario>.npz: its folder must exist
        path = path[: path.index("<")].rpartition("/")[0]
    if "*" in path:
        return any(ROOT.glob(path))
    return (ROOT / path).exists() or path.startswith(("docs/_build", "docs/_generated"))


#: Paths the docs name that are made by a command, not kept in the repository.
_MADE = ("dist/", "models/tables/")


@pytest.mark.parametrize("page", PAGES, ids=lambda page: str(page.relative_to(ROOT)))
def test_every_path_named_in_the_docs_exists(page):
    missing = sorted(
        path
        for path in named_paths(page)
        if not path.startswith(_MADE) and not _exists(path.rstrip("/"))
    )
    assert not missing, f"{page.relative_to(ROOT)} names paths that do not exist: {missing}"


def _resolves(dotted: str) -> bool:
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            target = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            if not hasattr(target, name):
                return False
            target = getattr(target, name)
        return True
    return False


@pytest.mark.parametrize("page", PAGES, ids=lambda page: str(page.relative_to(ROOT)))
def test_every_module_named_in_the_docs_exists(page):
    text = page.read_text(encoding="utf-8")
    names = {m.group(0).rstrip(".") for m in _MODULE.finditer(text)}
    missing = sorted(name for name in names if not _resolves(name))
    assert not missing, (
        f"{page.relative_to(ROOT)} names modules or objects that do not exist: {missing}"
    )


@pytest.mark.parametrize("page", PAGES, ids=lambda page: str(page.relative_to(ROOT)))
def test_every_link_and_image_of_the_docs_exists(page):
    text = page.read_text(encoding="utf-8")
    missing = sorted(
        target
        for target in _LINK.findall(text)
        if not (page.parent / target.partition("#")[0]).exists()
    )
    assert not missing, f"{page.relative_to(ROOT)} links to files that do not exist: {missing}"


_IMAGE = re.compile(r"!\[[^\]]*\]\(([^)\s]+\.png)\)")
_SCRIPTS = [p for p in ROOT.glob("**/*.py") if ".venv" not in p.parts and "tests" not in p.parts]


def image_is_made(image: Path, text: str) -> bool:
    """``image`` is made by a script of the repository (its name is written there) or by a
    command the docs show (``--plot PATH``, ``--out PATH``, ``railvib figures --out DIR``)."""
    relative = image.resolve().relative_to(ROOT).as_posix()
    if relative.startswith("docs/figures/") and "railvib figures --out docs/figures" in text:
        return True
    if re.search(rf"--(plot|out) {re.escape(relative)}\b", text):
        return True
    return any(
        relative in script.read_text(encoding="utf-8")
        or f'"{image.name}"' in script.read_text(encoding="utf-8")
        for script in _SCRIPTS
    )


def test_every_figure_in_the_docs_is_made_by_a_script_of_the_repository():
    text = "\n".join(page.read_text(encoding="utf-8") for page in PAGES)
    for page in PAGES:
        for target in _IMAGE.findall(page.read_text(encoding="utf-8")):
            image = page.parent / target
            assert image_is_made(image, text), f"{page.relative_to(ROOT)}: {target}: no script"


def test_the_path_checks_can_fail(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("see `railvib/excitation.py` and railvib.physics.nothing_here\n")
    assert named_paths(page) == {"railvib/excitation.py"}
    assert not _exists("railvib/excitation.py") and _exists("railvib/physics/excitation.py")
    assert not _resolves("railvib.physics.nothing_here") and _resolves("railvib.physics.bands")
    assert not image_is_made(ROOT / "docs" / "fit_soil.png", "a page without its command")


# ----------------------------------------------------------------------------------------------
# The generated tables
# ----------------------------------------------------------------------------------------------


def test_the_command_line_reference_holds_every_option_of_every_subcommand():
    page = tables.cli_page()
    parser = tables.command_parser()
    assert tables.subcommands(parser), "no subcommands found"
    for name, sub in tables.subcommands(parser).items():
        assert f"## railvib {name}\n" in page
        for action in sub._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert f"`{flag}" in page, (name, flag)


def test_every_option_of_every_subcommand_says_what_it_does():
    """--help reads correctly: every option has a help text, none with a %-format left over."""
    for name, sub in tables.subcommands(tables.command_parser()).items():
        for flags, _, text in tables.option_rows(sub):
            assert text.strip(), f"railvib {name} {flags}: no help text"
            assert "%" not in text.replace(" %", "").replace("%)", ""), (name, flags, text)


def test_the_fmu_table_holds_every_variable_of_the_declaration():
    import railvib_fmu_spec as spec

    page = tables.fmu_page()
    for parameter in spec.PARAMETERS:
        assert f"| `{parameter.name}" in page
        if parameter.limits is not None:
            assert parameter.limits.allowed in page
    for output in spec.OUTPUTS:
        assert f"| `{output.name}" in page


def test_the_model_keys_are_every_key_the_loaders_take_each_with_its_meaning():
    page = tables.model_keys_page()
    for _, _, target, exclude in tables.model_sections():
        rows = tables.key_rows(target, exclude)
        assert rows, target
        for key, _, _, meaning in rows:
            assert meaning, f"{target.__qualname__}: key {key} has no description in its docstring"
            assert f"| {key} |" in page


def test_the_api_reference_holds_every_public_name_once():
    import railvib

    placed = [name for _, names in tables.api_groups() for name in names]
    assert sorted(placed) == sorted(railvib.__all__)
    page = tables.api_page()
    for name in railvib.__all__:
        target = getattr(railvib, name)
        documented = target.__name__ if isinstance(target, type(railvib)) else f"railvib.{name}"
        assert f":: {documented}\n" in page, name


def test_the_docstring_reader_reads_a_numpy_parameters_section():
    def example(*, a=1.0, b=2, c=None):
        """Summary.

        Parameters
        ----------
        a, b : float
            Two numbers,
            m.
        c : str
        """

    documented = tables.docstring_parameters(example)
    assert documented["a"] == ("float", "Two numbers, m.") == documented["b"]
    assert documented["c"] == ("str", "")
    assert tables.keyword_parameters(example) == {"a": 1.0, "b": 2, "c": None}


def _building_table_rows(page: Path) -> list[list[str]]:
    """The rows of the page's table of passage values in buildings (first cell a shipped
    building's name, then storey, distance, KB_Fmax, VdB_max, L_pA,Fmax)."""
    names = {path.stem for path in (ROOT / "models" / "buildings").glob("*.toml")}
    rows = []
    for line in page.read_text(encoding="utf-8").splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] in names and len(cells) == 6:
            rows.append(cells)
    return rows


def _numbers(cell: str) -> list[str]:
    return re.findall(r"\d+(?:\.\d+)?", cell)


@pytest.mark.parametrize("page", [ROOT / "README.md", DOCS / "guide" / "building.md"])
def test_the_building_tables_are_the_figure_scripts_csv(page):
    """The README's and the building guide's site-W tables show docs/building_site_w.csv
    (written by docs/building_figure.py), each number to the digits shown."""
    import csv

    with open(DOCS / "building_site_w.csv", encoding="utf-8") as stream:
        table = {
            (r["building"], r["storey"], float(r["distance_m"])): r for r in csv.DictReader(stream)
        }
    rows = _building_table_rows(page)
    assert len(rows) >= 6, f"{page.name}: no site-W building table found"
    for name, storey, distance, kb, vdb, level in rows:
        row = table[(name, storey, float(_numbers(distance)[0]))]
        csv_values = [
            row["KB_Fmax_free_field"],
            row["KB_Fmax_floor"],
            row["VdB_max_free_field"],
            row["VdB_max_floor"],
            row["LpA_Fmax_dBA"],
        ]
        shown = _numbers(kb) + _numbers(vdb) + _numbers(level)[:1]
        assert len(shown) == 5, f"{page.name}: row {name} {storey} {distance}: {shown}"
        for value, expected in zip(shown, csv_values, strict=True):
            half_digit = 0.5 * 10.0 ** -len(value.partition(".")[2])
            assert abs(float(value) - float(expected)) <= half_digit * (1 + 1e-9), (
                f"{page.name}: {name} storey {storey} at {distance}: {value}, the CSV {expected}"
            )
