"""A tool-chain validation submission for RailVib.fmu in the FMI cross-check layout.

    python build_fmu.py --cross-check DIR

writes ``DIR/fmus/2.0/cs/<platform>/railvib/<version>/RailVib/`` (with ``--fmi 3``:
``DIR/fmus/3.0/cs/x86_64-linux/...``, FMI 3.0's platform tuple) with

- ``RailVib.fmu``: the FMU as built;
- ``RailVib_ref.csv``: the reference result, time in the first column and at most ten quoted
  variable names, computed by railvib itself (``railvib.predict`` for the band outputs,
  ``railvib.passage_signal(...).at`` for ``v_ground`` and ``a_ground``), not by the FMU. An
  FMI 3.0 FMU names an array ``v_total``, not ``v_total[5]``, and the cross-check CSV has one
  column per variable: its reference holds the scalar outputs only;
- ``RailVib_ref.opt``: ``StartTime``, ``StopTime``, ``StepSize``, ``RelTol``;
- ``ReadMe.md``: what the reference is and how it was made.

It then checks the folder with fmpy's cross-check rules (``validate_test_fmu``: file sizes,
the model description, the FMI version and type the folder names, the ``.opt`` file, every
CSV column a variable of the FMU; it serves FMI 3.0 folders as well, though fmpy's repository
validator skips them, as the cross-check repository never took FMI 3.0 submissions) and simulates
the copied FMU with fmpy in a fresh process (``python -P``, no PYTHONPATH) at the ``.opt``
settings, comparing the result with the reference by fmpy's ``validate_result``: a tool that
imports RailVib.fmu should reproduce the reference the same way. Run as a script, this module
is that fresh process (``simulate FMU OPT CSV``).
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

#: The reference case: the FMU's default parameters (standard scenario, 160 km/h, 10 m).
COLUMNS = (
    "v_ground",
    "a_ground",
    "v_rms",
    "v_total[5]",
    "v_total[10]",
    "v_total[15]",
    "v_total[20]",
    "F_dynamic[20]",
)
#: The reference columns of the FMI 3.0 FMU: its scalar outputs.
COLUMNS_FMI3 = ("v_ground", "a_ground", "v_rms", "KB_Fmax", "VdB_max")
STEP_SIZE = 2e-3  # s, the communication step and the CSV's rows
REL_TOL = 1e-6


def reference_rows(
    step: float = STEP_SIZE, columns: tuple[str, ...] = COLUMNS
) -> tuple[float, list[str], list[list[float]]]:
    """(stop time, column names, rows) of the reference: railvib's own results.

    The band outputs are ``railvib.predict`` of the FMU's default parameters; ``v_ground`` and
    ``a_ground`` at time t are ``passage_signal(...).at(start + t)`` (``passage_start = 0``), the
    FMU's documented mapping; ``KB_Fmax`` and ``VdB_max`` are ``railvib.assess``'s of that
    signal followed by one second of silence. The stop time covers the whole passage window.
    """
    import numpy as np
    from railvib_fmu_spec import DEFAULT_SPEED, PARAMETER, SIGNAL_SAMPLING_RATE

    import railvib
    from railvib.analyses.assess import kb_f, vdb_max

    arguments = {
        "scenario": railvib.load_scenario(PARAMETER["scenario"].start),
        "speed": DEFAULT_SPEED,
        "stiffness_scatter": PARAMETER["stiffness_scatter"].start,
        "distance": PARAMETER["distance"].start,
        "seed": PARAMETER["seed"].start,
    }
    prediction = railvib.predict(**arguments)
    signal = railvib.passage_signal(**arguments, sampling_rate=SIGNAL_SAMPLING_RATE)
    stop = math.ceil(signal.duration / 0.1) * 0.1
    times = np.arange(round(stop / step) + 1) * step
    v, a = signal.at(signal.start + times)
    total = np.ravel(prediction.total)
    bands = {
        "v_rms": float(np.sqrt(np.sum(total**2))),
        **{f"v_total[{i}]": float(total[i - 1]) for i in (5, 10, 15, 20)},
        "F_dynamic[20]": float(np.ravel(prediction.dynamic_load)[19]),
    }
    if {"KB_Fmax", "VdB_max"} & set(columns):
        rate = signal.sampling_rate
        record = np.concatenate([signal.velocity, np.zeros(int(round(rate)))])
        bands["KB_Fmax"] = float(np.max(kb_f(record, rate)))
        bands["VdB_max"] = float(vdb_max(record, rate))
    rows = []
    for k, t in enumerate(times):
        values = {"v_ground": float(v[k]), "a_ground": float(a[k]), **bands}
        rows.append([float(t)] + [values[name] for name in columns])
    return float(stop), list(columns), rows


def write_submission(fmu: Path, directory: Path, *, version: str) -> Path:
    """Write the cross-check folder for ``fmu`` below ``directory``; return the model folder.

    The FMI version (2.0 or 3.0) is read from the FMU's model description.
    """
    fmi = _fmi_version(fmu)
    platform = _platform(fmi)
    model = directory / "fmus" / fmi / "cs" / platform / "railvib" / version / "RailVib"
    model.mkdir(parents=True, exist_ok=True)
    stop, names, rows = reference_rows(columns=COLUMNS if fmi == "2.0" else COLUMNS_FMI3)
    shutil.copy2(fmu, model / "RailVib.fmu")
    header = ",".join(f'"{name}"' for name in ["time", *names])
    body = "\n".join(",".join(f"{value:.12g}" for value in row) for row in rows)
    _write(model / "RailVib_ref.csv", f"{header}\n{body}\n")
    options = f"StartTime, 0.0\nStopTime, {stop!r}\nStepSize, {STEP_SIZE!r}\nRelTol, {REL_TOL!r}\n"
    _write(model / "RailVib_ref.opt", options)
    _write(model / "ReadMe.md", _readme(stop, names, version, fmi))
    return model


def check_submission(model: Path, *, result_file: Path | None = None) -> list[str]:
    """fmpy's cross-check rules for ``model``, and the FMU's result against the reference.

    The FMU is simulated in a fresh process; its result is written to ``result_file`` if given
    (else to a temporary file), so that it can be compared again (:func:`compare_result`).
    """
    from fmpy.cross_check.validate_vendor_repo import read_csv, validate_test_fmu

    problems = list(validate_test_fmu(str(model)))
    if problems:
        return problems
    with tempfile.TemporaryDirectory(prefix="railvib_cross_check_") as folder:
        result_file = Path(folder) / "result.csv" if result_file is None else Path(result_file)
        environment = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
        command = [
            sys.executable,
            "-P",
            str(Path(__file__).resolve()),
            "simulate",
            str(model / "RailVib.fmu"),
            str(model / "RailVib_ref.opt"),
            str(result_file),
        ]
        run = subprocess.run(
            command, cwd=folder, env=environment, capture_output=True, text=True, check=False
        )
        if run.returncode != 0:
            return [f"simulating {model / 'RailVib.fmu'} failed ({run.returncode}): {run.stderr}"]
        result = read_csv(str(result_file))
    return compare_result(model, result)


def compare_result(model: Path, result) -> list[str]:
    """The differences of a simulated ``result`` (a structured array, time first) from the
    reference of ``model`` (fmpy's ``validate_result``, then ``RelTol`` per column)."""
    import numpy as np
    from fmpy.cross_check import validate_result
    from fmpy.cross_check.validate_vendor_repo import read_csv
    from fmpy.util import read_ref_opt_file

    reference = read_csv(str(model / "RailVib_ref.csv"))
    options = read_ref_opt_file(str(model / "RailVib_ref.opt"))
    problem = validate_result(result, reference, options["StartTime"], options["StopTime"])
    if problem:
        return [f"the FMU's result does not match RailVib_ref.csv: {problem}"]
    problems = []
    for name in reference.dtype.names[1:]:
        scale = max(float(np.max(np.abs(reference[name]))), 1e-300)
        deviation = float(np.max(np.abs(result[name] - reference[name]))) / scale
        if deviation > options["RelTol"]:
            problems.append(f"{name}: the FMU differs from the reference by {deviation:.2e}")
    return problems


def simulate(fmu: str, options_file: str, result_file: str) -> None:
    """Simulate ``fmu`` with fmpy at the ``.opt`` settings (railvib's fmpy driver, loaded by
    its path); write the reference's columns."""
    from fmpy.util import read_ref_opt_file, write_csv
    from railvib_fmu_run import load_driver

    options = read_ref_opt_file(options_file)
    columns = COLUMNS if _fmi_version(Path(fmu)) == "2.0" else COLUMNS_FMI3
    result = load_driver().time_series(
        fmu,
        start_time=options["StartTime"],
        stop_time=options["StopTime"],
        step=options["StepSize"],
        output=list(columns),
    )
    write_csv(result_file, result)


def _fmi_version(fmu: Path) -> str:
    from fmpy import read_model_description

    return "3.0" if read_model_description(str(fmu)).fmiVersion.startswith("3") else "2.0"


def _platform(fmi: str = "2.0") -> str:
    """The platform folder: fmpy's ``linux64`` style for FMI 2.0, the tuple for FMI 3.0."""
    from fmpy import platform, platform_tuple

    return platform if fmi == "2.0" else platform_tuple


def _write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (a temporary file beside it, then renamed)."""
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def _readme(stop: float, names: list[str], version: str, fmi: str = "2.0") -> str:
    builder = "pythonfmu" if fmi == "2.0" else "pythonfmu3; band outputs as arrays"
    return f"""# RailVib.fmu {version}: cross-check reference

RailVib.fmu (FMI {fmi} co-simulation, built with {builder}; it needs a Python 3.11+ with numpy
and scipy, see the railvib README) predicts train-induced ground vibration after Auersch 2022.

The reference `RailVib_ref.csv` is the FMU's default case (scenario `standard`, 160 km/h,
stiffness scatter 0.5, receiver at 10 m, seed 1, `passage_start` = 0), from t = 0 to
{stop:g} s in steps of {STEP_SIZE:g} s. It was computed by railvib's Python API, not by the FMU:

- `v_rms`, `v_total[i]`, `F_dynamic[i]` (constant over time) by `railvib.predict`;
- `v_ground`, `a_ground` by `railvib.passage_signal(..., sampling_rate=4096)`, sampled at the
  output times t through `signal.at(signal.start + t)`;
- `KB_Fmax`, `VdB_max` (constant) by `railvib.assess` of that signal and 1 s of silence.

Columns: time, {", ".join(names)}. A tool that imports the FMU and runs it with the settings of
`RailVib_ref.opt` (communication step = StepSize, default parameters) should reproduce the
reference to RelTol; `build_fmu.py --cross-check` checks it with fmpy.
"""


if __name__ == "__main__":
    if len(sys.argv) != 5 or sys.argv[1] != "simulate":
        raise SystemExit("usage: railvib_fmu_crosscheck.py simulate FMU OPT CSV")
    sys.path.insert(0, str(Path(__file__).resolve().parent))  # the runner (not railvib)
    simulate(*sys.argv[2:])
