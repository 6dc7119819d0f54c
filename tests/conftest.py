import importlib.util
import sys
import threading
from pathlib import Path

import pytest

# analytic reference solutions live beside the tests, in tests/reference/
sys.path.insert(0, str(Path(__file__).parent))


def pytest_addoption(parser):
    parser.addoption(
        "--fmu-repeats",
        type=int,
        default=2,
        help="fresh processes of the FMU's two-extraction host case (tests/test_fmu_hosts.py); "
        "20 before an FMU change is called done",
    )
    parser.addoption(
        "--property-cases",
        type=int,
        default=0,
        help="cases of the finite-results property test (tests/test_finite.py) drawn over the "
        "whole public range, refinement up to 4 (default 0: a seeded handful, refinement <= 1)",
    )
    parser.addoption(
        "--property-seed",
        type=int,
        default=29,
        help="seed of the finite-results property test's cases",
    )
    parser.addoption(
        "--contract",
        action="store_true",
        default=False,
        help="the full accuracy contract (tests/test_contract.py): six soils, every band, "
        "against refinement 8 (about an hour in all, 1.3-2.3 GB per soil)",
    )
    parser.addoption(
        "--contract-record",
        default=None,
        help="append the contract's figures (JSON lines) to this file",
    )
    parser.addoption(
        "--dask-repeats",
        type=int,
        default=1,
        help="fresh runs of the README's FMU sweep (tests/test_dask_runs.py); 10 before a change "
        "of the Dask machinery is called done",
    )


#: The FMU variants the suite runs as shipped, each built once per session: fixture name,
#: file name, build_fmu.py options.
_SHIPPED = {
    "built_fmu": ("RailVib.fmu", ()),
    "built_fmu3": ("RailVib-fmi3.fmu", ("--fmi", "3")),
}


class _Builds:
    """The session's FMU builds, made one after the other in a background thread from the
    first test on, so that they overlap the in-process tests (on two cores each side keeps
    one); a fixture of :data:`_SHIPPED` waits for its build."""

    def __init__(self, folder: Path, names: list[str]):
        self._folder = folder
        self._results: dict[str, Path | BaseException] = {}
        self._done = {name: threading.Event() for name in names}
        self._thread = threading.Thread(target=self._run, args=(names,), daemon=True)
        self._thread.start()

    def _run(self, names: list[str]) -> None:
        from fmu_helpers import build_fmu

        for name in names:
            file_name, options = _SHIPPED[name]
            try:
                self._results[name] = build_fmu(self._folder / name / file_name, *options)
            except BaseException as error:  # noqa: BLE001 - handed to the fixture that waits
                self._results[name] = error
            self._done[name].set()

    def get(self, name: str) -> Path:
        if name not in self._done:  # not foreseen at the session's start: built now
            self._done[name] = threading.Event()
            self._run([name])
        self._done[name].wait()
        result = self._results[name]
        if isinstance(result, BaseException):
            raise result
        return result


def _prepare_tables() -> None:
    """``models/tables/`` up to date before any test runs (what the first FMU build would write
    mid-session: every in-process test then sees the same tables, whatever the builds' timing).
    In a fresh process, so that this process's cache stays cold."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    code = (
        "import sys; sys.path[:0] = [sys.argv[1], sys.argv[2]]; "
        "import build_fmu; build_fmu.prepare_tables()"
    )
    completed = subprocess.run(
        [sys.executable, "-c", code, str(root / "fmu_src"), str(root)],
        cwd=root,
        capture_output=True,
        text=True,
        check=False,
    )
    if completed.returncode != 0:
        raise RuntimeError(f"preparing models/tables failed:\n{completed.stderr[-4000:]}")


@pytest.fixture(scope="session", autouse=True)
def _shipped_builds(request, tmp_path_factory):
    """Starts the builds the session's collected tests need (none: nothing is built)."""
    needed = {name for item in request.session.items for name in item.fixturenames}
    names = [name for name in _SHIPPED if name in needed]
    if importlib.util.find_spec("fmpy") is None:  # the FMU tests skip
        names = []
    if names:
        _prepare_tables()
    return _Builds(tmp_path_factory.mktemp("shipped"), names)


@pytest.fixture(scope="session")
def built_fmu(_shipped_builds) -> Path:
    """RailVib.fmu (FMI 2.0) as ``build_fmu.py`` makes it, outside the source tree: built once
    per session for every module that runs it as shipped (test_fmu, test_fmu3, test_fmu_hosts,
    test_c_host, test_examples, test_sweep, test_dask_runs). No test changes the file: a test
    that needs a changed FMU writes a copy of its own."""
    pytest.importorskip("fmpy")
    return _shipped_builds.get("built_fmu")


@pytest.fixture(scope="session")
def built_fmu3(_shipped_builds) -> Path:
    """RailVib-fmi3.fmu (FMI 3.0, ``build_fmu.py --fmi 3``), built once per session like
    :func:`built_fmu`."""
    pytest.importorskip("fmpy")
    return _shipped_builds.get("built_fmu3")
