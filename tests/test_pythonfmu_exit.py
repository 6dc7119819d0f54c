"""The defect of pythonfmu 0.7.0's and pythonfmu3 0.3.4's wrappers at exit, and that the FMUs'
workaround removes it.

A minimal reproducer without railvib, numpy or scipy: ``tests/pythonfmu_exit/tiny_slave.py``
(``tiny3_slave.py`` for pythonfmu3: the same static ``pyState`` and unload destructor), a
slave with one output, is built twice, without and with the workaround
(``fmu_src/railvib_fmu_host.py``: ``finalise_before_unloading``), and each build is
instantiated from two extraction folders in a fresh process under valgrind (by
``two_extractions.py``: fmpy's calls, made with ctypes, so that the process does not import
fmpy and numpy under valgrind, which took half of its CPU time). Without
the workaround, valgrind reports the wrapper's ``finalizePythonInterpreter`` (run by
``_dl_fini`` at exit) reading a 128-byte block that the wrapper's exit handler freed: the
write that corrupts the heap (see the module docstring of ``railvib_fmu_host``). Whether the
process then aborts depends on the heap's layout (1 run in 3 to 1 in 10), so the exit code
alone cannot show the defect; valgrind shows it in every run. With the workaround the read is
gone.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

pytest.importorskip("pythonfmu", reason="needs pythonfmu (pip install -e '.[fmu]')")
pytest.importorskip("pythonfmu3", reason="needs pythonfmu3 (pip install -e '.[fmu]')")
pytest.importorskip("fmpy", reason="needs fmpy (pip install -e '.[fmu]')")

HERE = Path(__file__).resolve().parent / "pythonfmu_exit"
WORKAROUND = HERE.parent.parent / "fmu_src" / "railvib_fmu_host.py"


#: The builder package and the tiny slave of each FMI version.
TINY = {2: ("pythonfmu", "tiny_slave.py"), 3: ("pythonfmu3", "tiny3_slave.py")}


def _build(destination: Path, *, guarded: bool, fmi: int = 2, environment=None) -> Path:
    destination.mkdir(parents=True)
    files = [WORKAROUND] if guarded else []
    package, script = TINY[fmi]
    command = [
        sys.executable,
        "-c",
        f"from {package}.builder import FmuBuilder; "
        f"FmuBuilder.build_FMU({str(HERE / script)!r}, dest={str(destination)!r}, "
        f"project_files={[str(f) for f in files]!r})",
    ]
    subprocess.run(
        command, check=True, capture_output=True, text=True, cwd=destination, env=environment
    )
    return destination / "Tiny.fmu"


def _under_valgrind(fmu: Path, log: Path) -> subprocess.CompletedProcess:
    command = [
        "valgrind",
        "--error-limit=no",
        f"--log-file={log}",
        sys.executable,
        "-P",
        str(HERE / "two_extractions.py"),
        str(fmu),
    ]
    environment = {"PYTHONMALLOC": "malloc", "PATH": "/usr/bin:/bin"}
    return subprocess.run(
        command,
        capture_output=True,
        text=True,
        timeout=600,
        env=environment,
        cwd=log.parent,
        check=False,
    )


def _reads_freed_memory_at_exit(log: Path) -> bool:
    """Does valgrind report an invalid access in finalizePythonInterpreter?"""
    return any("Invalid" in b and "finalizePythonInterpreter" in b for b in _records(log))


def _records(log: Path) -> list[str]:
    """valgrind's error records: an 'Invalid ...' line and the stack lines under it."""
    records, current = [], []
    for line in log.read_text().splitlines():
        text = line.split("== ", 1)[-1]
        if text.startswith("Invalid"):
            current = [text]
            records.append(current)
        elif current and text.strip():
            current.append(text)
        else:
            current = []
    return ["\n".join(record) for record in records]


def _runs(folder: Path, fmi: int, environment: dict | None = None) -> tuple[dict, dict]:
    """Both builds of ``fmi``'s tiny slave under valgrind, side by side: (runs, logs)."""
    builds = {
        "plain": _build(folder / "plain", guarded=False, fmi=fmi, environment=environment),
        "guarded": _build(folder / "guarded", guarded=True, fmi=fmi, environment=environment),
    }
    logs = {name: folder / f"{name}.valgrind.log" for name in builds}
    with ThreadPoolExecutor(2) as pool:
        futures = {name: pool.submit(_under_valgrind, builds[name], logs[name]) for name in builds}
        runs = {name: future.result() for name, future in futures.items()}
    return runs, logs


def background_jobs(items, config, tmp_path_factory, environment) -> dict:
    """The builds and valgrind runs of each FMI version, in the session's background
    (tests/conftest.py) while other modules' tests run."""
    if shutil.which("valgrind") is None:
        return {}
    versions = [item.callspec.params["fmi"] for item in items if hasattr(item, "callspec")]
    folders = {fmi: tmp_path_factory.mktemp(f"exit{fmi}") for fmi in versions}
    return {
        f"valgrind-{fmi}": (lambda fmi=fmi: _runs(folders[fmi], fmi, environment))
        for fmi in versions
    }


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.parametrize("fmi", (2, 3), ids=("pythonfmu", "pythonfmu3"))
def test_the_workaround_removes_the_wrappers_use_after_free_at_exit(tmp_path, fmi, background):
    runs, logs = background.result(f"valgrind-{fmi}", lambda: _runs(tmp_path, fmi))
    for name, run in runs.items():
        assert "done" in run.stdout, (name, run.stdout, run.stderr)
    assert _reads_freed_memory_at_exit(logs["plain"]), "the defect is no longer there"
    assert not _reads_freed_memory_at_exit(logs["guarded"]), logs["guarded"].read_text()[-3000:]
