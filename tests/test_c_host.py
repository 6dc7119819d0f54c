"""RailVib.fmu and RailVib-fmi3.fmu in a C-based tool: ``tests/c_host/fmi2_host.c`` and
``tests/c_host/fmi3_host.c``, built here with the system C compiler.

Each host loads its FMU as shipped (built outside this tree, unzipped) with ``dlopen``, in the
environment ``build_fmu.py --host-env`` prints for this Python (libpython preloaded,
PYTHONHOME, PYTHONPATH; the same for both FMI versions: neither wrapper links libpython),
instantiates two instances, sets parameters, steps, reads outputs (the FMI 3.0 host reads the
band outputs as arrays, ``fmi3GetFloat64`` of 25 values) and frees them, twice. Its outputs
must equal ``railvib.predict``, and the process must exit with code 0: before the FMU
registered the wrapper's interpreter finalisation with the C library's exit handlers, 5 of 6
FMI 2.0 runs died with SIGSEGV at exit, and 20 of 20 runs of a minimal pythonfmu3 FMU aborted
(``free(): corrupted unsorted chunks``). ``--fmu-repeats N`` (default 2) runs each N times; the
issue's check is 20.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pythonfmu", reason="the FMU tests need pythonfmu (pip install -e '.[fmu]')")
pytest.importorskip("pythonfmu3", reason="the FMU tests need pythonfmu3 (pip install -e '.[fmu]')")
fmpy = pytest.importorskip("fmpy", reason="the FMU tests need fmpy (pip install -e '.[fmu]')")

from fmu_helpers import ROOT, reference  # noqa: E402

SOURCES = {fmi: Path(__file__).resolve().parent / "c_host" / f"fmi{fmi}_host.c" for fmi in (2, 3)}
#: Instance a: 30 m/s (tunable set in initialisation); b: 20 m. Outputs read after 2 steps.
SETS = {"a": {"train_speed": 30.0}, "b": {"distance": 20.0}}
#: What each host reads: FMI 2.0 scalars; FMI 3.0 arrays whole (name, number of values).
READ = {
    2: (("v_rms", 1), ("v_total[10]", 1), ("F_dynamic[20]", 1), ("f_centre[7]", 1)),
    3: (("v_rms", 1), ("v_total", 25), ("F_dynamic", 25), ("f_centre", 25)),
}
BINARY = {2: "linux64", 3: "x86_64-linux"}


def _compiler() -> str | None:
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


@pytest.fixture(scope="module", params=(2, 3), ids=("fmi2", "fmi3"))
def fmi(request) -> int:
    return request.param


@pytest.fixture(scope="module")
def host(fmi, tmp_path_factory) -> Path:
    compiler = _compiler()
    if compiler is None:
        pytest.skip("no C compiler (cc, gcc, clang or $CC) on this machine")
    binary = tmp_path_factory.mktemp("c_host") / f"fmi{fmi}_host"
    subprocess.run(
        [
            compiler,
            "-O1",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-o",
            str(binary),
            str(SOURCES[fmi]),
            "-ldl",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return binary


@pytest.fixture(scope="module")
def unzipped(fmi, built_fmu, built_fmu3, tmp_path_factory) -> Path:
    fmu = built_fmu3 if fmi == 3 else built_fmu  # the session's builds (tests/conftest.py)
    return Path(fmpy.extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp("unzip"))))


@pytest.fixture(scope="module")
def environment() -> dict[str, str]:
    sys.path.insert(0, str(ROOT))
    from build_fmu import BuildError, host_environment

    try:
        extra = host_environment()
    except BuildError as error:
        pytest.skip(str(error))
    base = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "LD_"))}
    return {**base, **extra}


def _run(fmi: int, host: Path, unzipped: Path, environment: dict):
    description = fmpy.read_model_description(str(unzipped))
    references = {v.name: v.valueReference for v in description.modelVariables}

    def sets(values: dict) -> str:
        return ",".join(f"{references[name]}={value!r}" for name, value in values.items())

    reads = [(references[name], size) for name, size in READ[fmi]]
    resources = unzipped / "resources"
    command = [
        str(host),
        str(unzipped / "binaries" / BINARY[fmi] / "RailVib.so"),
        # FMI 2.0 takes the resources' URI, FMI 3.0 their path (with a trailing separator)
        resources.as_uri() if fmi == 2 else f"{resources}{os.sep}",
        description.guid,
        "2",  # rounds
        "2",  # steps
        "0.1",  # step size, s
        sets(SETS["a"]),
        sets(SETS["b"]),
        ",".join(f"{vr}:{size}" if fmi == 3 else str(vr) for vr, size in reads),
    ]
    run = subprocess.run(
        command, env=environment, cwd=unzipped, capture_output=True, text=True, timeout=600
    )
    names = {references[name]: name for name, _ in READ[fmi]}
    values: dict = {}
    for line in run.stdout.splitlines():
        if fmi == 2:
            round_, instance, reference_, value = line.split()
            name = names[int(reference_)]
        else:  # element i of an array: FMI 2.0's name[i]
            round_, instance, reference_, index, value = line.split()
            name = names[int(reference_)]
            name = f"{name}[{index}]" if dict(READ[3])[name] > 1 else name
        values[(int(round_), instance, name)] = float(value)
    return run, values


def test_c_host_outputs_equal_predict_and_exits_cleanly(fmi, host, unzipped, environment, request):
    repeats = request.config.getoption("--fmu-repeats")
    expected = {name: reference(**values) for name, values in SETS.items()}
    count = sum(size for _, size in READ[fmi])
    codes = []
    for _ in range(repeats):
        run, values = _run(fmi, host, unzipped, environment)
        codes.append(run.returncode)
        assert run.returncode == 0, f"exit {run.returncode}; stderr:\n{run.stderr[-3000:]}"
        assert len(values) == 2 * 2 * count, run.stdout
        for (_, instance, name), value in values.items():
            wanted = expected[instance]
            if "[" in name:
                base, index = name[:-1].split("[")
                wanted_value = float(wanted[base][int(index) - 1])
            else:
                wanted_value = wanted[name]
            assert value == pytest.approx(wanted_value, rel=1e-12), (instance, name)
    assert codes == [0] * repeats
