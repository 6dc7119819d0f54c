"""Simulate a RailVib FMU with fmpy and print its one-third-octave band table (or JSON).

    python -P fmu_src/railvib_fmu_run.py dist/RailVib.fmu --start train_speed=30 --json

Meant for a fresh process (``build_fmu.py --run`` and the tests start it with ``python -P`` in a
temporary directory, without PYTHONPATH): it imports nothing from the railvib source tree, so
``import railvib`` inside the FMU finds the copy bundled in the FMU's ``resources/``. The report
says where railvib came from.

The FMU is instantiated with debug logging on and every message it logs is collected. The run
succeeds (exit status 0) if the simulation reached the stop time and no message has an error
status; otherwise the messages are printed to stderr and the exit status is 1.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

#: The name the driver is loaded under (not a railvib module name).
DRIVER_MODULE = "railvib_fmu_driver"
#: fmi2Status values from which a logged message counts as a failure (error, fatal).
FAILURE_STATUS = 3

COLUMNS = (
    ("f_centre", "f / Hz"),
    ("v_total", "v_total / (m/s)"),
    ("v_dynamic", "v_dynamic / (m/s)"),
    ("v_static", "v_static / (m/s)"),
    ("F_dynamic", "F_dynamic / N"),
)


#: FMI 2 and FMI 3 types of numbers: floating point, integer.
FLOATS = ("Real", "Float64")
INTEGERS = ("Integer", "Int32", "Int64", "UInt64")


def parse_start_values(model_description, items: list[str]) -> dict[str, object]:
    """``name=value`` strings to typed start values (Real/Float64, Integer/Int32, String from
    the FMU; an FMI 3 array takes comma-separated values, ``name=0.5,1,2,...``)."""
    variables = {variable.name: variable for variable in model_description.modelVariables}
    values: dict[str, object] = {}
    for item in items:
        name, separator, text = item.partition("=")
        if not separator or name not in variables:
            raise SystemExit(f"--start {item!r}: expected NAME=VALUE with NAME a variable")
        variable = variables[name]
        kind = variable.type
        if getattr(variable, "dimensions", None):
            values[name] = [float(part) for part in text.split(",")]
        elif kind in FLOATS:
            values[name] = float(text)
        else:
            values[name] = int(text) if kind in INTEGERS else text
    return values


def fmu_railvib_file() -> str | None:
    """Where the railvib of the (last) RailVib.fmu build loaded in this process came from.

    Each build imports its railvib privately (``fmu_src/railvib_fmu.py``), outside
    ``sys.modules['railvib']``; the builds are recorded in ``sys.modules['_railvib_fmu_builds']``.
    """
    builds = getattr(sys.modules.get("_railvib_fmu_builds"), "builds", {})
    files = [entry["slave"].railvib.__file__ for entry in builds.values()]
    return files[-1] if files else None


def load_driver():
    """railvib's fmpy driver (``railvib/analyses/fmu_driver.py``), loaded by its path: it
    imports only the standard library and fmpy, so railvib is not imported from this tree."""
    path = Path(__file__).resolve().parent.parent / "railvib" / "analyses" / "fmu_driver.py"
    found = sys.modules.get(DRIVER_MODULE)
    if found is not None:
        return found
    spec = importlib.util.spec_from_file_location(DRIVER_MODULE, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[DRIVER_MODULE] = module
    spec.loader.exec_module(module)
    return module


def simulate(fmu: str | Path, start_values: dict[str, object], *, stop_time: float = 1.0) -> dict:
    """The driver's :func:`simulate` report, with the file railvib was imported from."""
    report = load_driver().simulate(fmu, start_values, stop_time=stop_time)
    report["railvib_file"] = fmu_railvib_file()
    return report


def succeeded(report: dict) -> bool:
    """True if the run reached its stop time, no FMI call failed and nothing logged an error."""
    failures = [m for m in report["messages"] if m["status"] >= FAILURE_STATUS]
    return report["complete"] and report["error"] is None and not failures


def table(report: dict) -> str:
    """The band table of a report: band centre, v_total, v_dynamic, v_static, F_dynamic."""
    outputs = report["outputs"]
    parameters = report["parameters"]
    scenario = report["start_values"].get("scenario", "standard")
    speed = parameters["train_speed"]
    lines = [
        f"{Path(report['fmu']).name}: scenario {scenario}, train speed {speed * 3.6:g} km/h "
        f"({speed:.6g} m/s), stiffness scatter q = {parameters['stiffness_scatter']:g}, "
        f"distance {parameters['distance']:g} m",
        f"railvib imported from {report['railvib_file']}",
        " ".join(f"{label:>17}" for _, label in COLUMNS),
    ]
    if isinstance(outputs.get("f_centre"), list):  # FMI 3: arrays
        rows = zip(*(outputs[name] for name, _ in COLUMNS), strict=True)
    else:  # FMI 2: one scalar per band
        count = sum(name.startswith("f_centre[") for name in outputs)
        rows = ([outputs[f"{name}[{b}]"] for name, _ in COLUMNS] for b in range(1, count + 1))
    for values in rows:
        lines.append(f"{values[0]:17.4f} " + " ".join(f"{value:17.4e}" for value in values[1:]))
    lines.append(f"{'v_rms':>17} {outputs['v_rms']:17.4e}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fmu", type=Path)
    parser.add_argument("--start", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--stop-time", type=float, default=1.0)
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    arguments = parser.parse_args(argv)

    from fmpy import read_model_description

    start_values = parse_start_values(read_model_description(str(arguments.fmu)), arguments.start)
    report = simulate(arguments.fmu, start_values, stop_time=arguments.stop_time)
    if arguments.json:
        print(json.dumps(report))
        return 0 if succeeded(report) else 1
    if succeeded(report):
        print(table(report))
        return 0
    if not report["complete"]:
        print(
            f"the simulation stopped at t = {report['last_time']} s before the stop time "
            f"{report['stop_time']} s",
            file=sys.stderr,
        )
    if report["error"]:
        print(report["error"], file=sys.stderr)
    for message in report["messages"]:
        if message["status"] >= FAILURE_STATUS:
            print(f"[{message['category']}] {message['message']}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
