import importlib.util
import os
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


class Background:
    """Slow jobs of the session (FMU builds, fresh-process runs), run one after the other in a
    background thread from the first test on, so that they overlap the in-process tests (on two
    cores each side keeps one). ``result(name)`` waits for the job and returns its value (or
    raises its exception); a job not queued at the start is run when it is asked for.

    The jobs are the builds the collected tests need, then those a collected test module
    offers by a function ``background_jobs(items, config, tmp_path_factory, environment)`` (its
    collected items) that returns ``{name: callable}``, in collection order. A job's processes
    get ``environment``, the session's at its start, and a working directory of the job's
    choice: a test that changes this process's (``monkeypatch.setenv("RAILVIB_MODELS", ...)``,
    ``chdir``) while a job starts a process must not change what the job runs.
    """

    def __init__(self, jobs: dict, folder: Path):
        self.folder = folder  # where the builds go
        self._jobs = dict(jobs)
        self._results: dict = {}
        self._done = {name: threading.Event() for name in self._jobs}
        self._stopped = False
        self._thread = threading.Thread(target=self._run, args=(list(self._jobs),), daemon=True)
        self._thread.start()

    def _run(self, names: list[str]) -> None:
        for name in names:
            if self._stopped:
                self._results[name] = (False, RuntimeError(f"background job {name!r} not run"))
                self._done[name].set()
                continue
            try:
                self._results[name] = (True, self._jobs[name]())
            except BaseException as error:  # noqa: BLE001 - raised by result()
                self._results[name] = (False, error)
            self._done[name].set()

    def stop(self) -> None:
        """Start no further job; wait for the one running (its processes end with it)."""
        self._stopped = True
        self._thread.join()

    def result(self, name: str, job=None):
        if name not in self._done:  # not foreseen at the session's start: run now
            self._jobs[name] = job
            self._done[name] = threading.Event()
            self._run([name])
        self._done[name].wait()
        ok, value = self._results[name]
        if not ok:
            raise value
        return value


def _build_job(name: str, folder: Path, environment: dict | None = None):
    file_name, options = _SHIPPED[name]

    def build() -> Path:
        from fmu_helpers import build_fmu

        return build_fmu(folder / name / file_name, *options, environment=environment)

    return build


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
def background(request, tmp_path_factory):
    """The session's :class:`Background` jobs, started at the first test."""
    items = request.session.items
    needed = {name for item in items for name in item.fixturenames}
    names = [name for name in _SHIPPED if name in needed]
    if importlib.util.find_spec("fmpy") is None:  # the FMU tests skip
        names = []
    if names:
        _prepare_tables()
    folder = tmp_path_factory.mktemp("shipped")
    environment = dict(os.environ)
    jobs = {name: _build_job(name, folder, environment) for name in names}
    modules: dict = {}
    for item in items:
        if getattr(item, "module", None) is not None:
            modules.setdefault(item.module, []).append(item)
    for module, collected in modules.items():
        offer = getattr(module, "background_jobs", None)
        if offer is not None:
            jobs.update(offer(collected, request.config, tmp_path_factory, environment))
    jobs_in_background = Background(jobs, folder)
    yield jobs_in_background
    jobs_in_background.stop()  # a session stopped early (-x) leaves no job's process behind


@pytest.fixture(scope="session")
def built_fmu(background) -> Path:
    """RailVib.fmu (FMI 2.0) as ``build_fmu.py`` makes it, outside the source tree: built once
    per session for every module that runs it as shipped (test_fmu, test_fmu3, test_fmu_hosts,
    test_c_host, test_examples, test_sweep, test_dask_runs). No test changes the file: a test
    that needs a changed FMU writes a copy of its own."""
    pytest.importorskip("fmpy")
    return background.result("built_fmu", _build_job("built_fmu", background.folder))


@pytest.fixture(scope="session")
def built_fmu3(background) -> Path:
    """RailVib-fmi3.fmu (FMI 3.0, ``build_fmu.py --fmi 3``), built once per session like
    :func:`built_fmu`."""
    pytest.importorskip("fmpy")
    return background.result("built_fmu3", _build_job("built_fmu3", background.folder))
