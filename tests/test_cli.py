"""End-to-end tests of the ``railvib`` command line, each in a fresh ``python -m
railvib.shells.cli``.

Predictions run on a coarse grid (2 points per band) with the Winkler track support, so that
every call takes a second or two; the numbers are checked for form, not for physics (that is
tests/test_predict.py's job).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FAST = ["--points-per-band", "2", "--support", "winkler"]
N_BANDS = 25  # 1 ... 250 Hz


def run_cli(*arguments: str, cwd: Path) -> subprocess.CompletedProcess:
    """``python -m railvib.shells.cli ARGUMENTS`` with the source tree on the path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env["MPLBACKEND"] = "Agg"
    return subprocess.run(
        [sys.executable, "-m", "railvib.shells.cli", *arguments],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


BAD_INPUTS = [
    (["--speed-kmh", "-10"], ["--speed-kmh", "-10", "[3.6, ", "km/h"]),
    (["--speed", "200"], ["--speed", "200", "[1, 170) m/s", "shear-wave"]),
    (["--scatter", "1.5"], ["--scatter", "1.5", "[0, 0.95]"]),
    (["--scenario", "nope"], ["unknown scenario 'nope'", "site_w", "standard"]),
    (["--distance", "abc"], ["--distance", "not a number", "'abc'"]),
    (["--distance", "0"], ["--distance", "(0, 200] m", "got 0"]),
    (["--distance", "1e7"], ["--distance", "(0, 200] m", "got 10000000.0"]),
    (["--realisations", "0"], ["--realisations", "[1, 100000]", "got 0"]),
    (["--refinement", "8"], ["--refinement", "[0.25, 4]", "got 8"]),
    (["--output", "missing/out.csv"], ["--output", "does not exist", "missing"]),
    (["--plot", "plot.txt"], ["--plot", ".png", "plot.txt"]),
    (["--format", "xml"], ["--format", "invalid choice", "'xml'"]),
]


def _bad_call(arguments: list[str]) -> list[str]:
    target = ["--output", "out.csv"] if "--output" not in arguments else []
    return ["predict", *FAST, *target, *arguments]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    """Every command of this module, run concurrently (each in its own folder)."""
    workdir = tmp_path_factory.mktemp("cli")
    calls = {
        "table": (
            "predict", "--scenario", "standard", "--speed-kmh", "160", "--scatter", "0.5",
            "--distance", "3", "10", *FAST,
        ),
        "json": (
            "predict", "--scenario", "site_w", "--speed-kmh", "100", "--distance", "30",
            "--format", "json", "--output", str(workdir / "prediction.json"),
            "--plot", str(workdir / "prediction.png"), *FAST,
        ),
        "csv": (
            "predict", "--scenario", "standard", "--speed", "40", "--scatter", "0.3",
            "--distance", "5", "--format", "csv", "--method", "monte-carlo",
            "--realisations", "3", *FAST,
        ),
        "models": ("models",),
    }  # fmt: skip
    folders = {name: workdir for name in calls}
    with ThreadPoolExecutor(max_workers=4) as pool:
        futures = {name: pool.submit(run_cli, *calls[name], cwd=folders[name]) for name in calls}
        results = {name: future.result() for name, future in futures.items()}
    results["workdir"] = workdir
    results["folders"] = folders
    return results


def test_table_lists_every_band_and_component_with_units(runs):
    table_run = runs["table"]
    assert table_run.returncode == 0, table_run.stderr
    text = table_run.stdout
    assert "scenario standard" in text and "160 km/h" in text and "q = 0.5" in text
    for heading in ("f/Hz", "v_total/(m/s)", "v_quasi/(m/s)", "v_scatt/(m/s)", "F_dyn/N"):
        assert heading in text
    for distance in ("distance 3 m", "distance 10 m"):
        assert distance in text
    rows = [line.split() for line in text.splitlines() if line[:7].strip().replace(".", "")]
    band_rows = [r for r in rows if len(r) == 7 and r[0].replace(".", "").isdigit()]
    assert len(band_rows) == 2 * N_BANDS
    assert band_rows[0][0] == "1" and band_rows[N_BANDS - 1][0] == "250"
    for row in band_rows:
        values = [float(v) for v in row[1:]]
        assert all(math.isfinite(v) and v >= 0.0 for v in values)
        # total is the energy sum of static and dynamic
        total, static, dynamic = values[0], values[1], values[4]
        assert total == pytest.approx(math.hypot(static, dynamic), rel=1e-3, abs=1e-15)


def test_json_output_file_and_plot(runs):
    result = runs["json"]
    out, plot = runs["workdir"] / "prediction.json", runs["workdir"] / "prediction.png"
    assert result.returncode == 0, result.stderr
    assert result.stdout == ""  # the data went to --output
    payload = json.loads(out.read_text())
    assert payload["scenario"] == "site_w"
    assert payload["speed_km_per_h"] == pytest.approx(100.0)
    assert payload["distances_m"] == [30.0]
    assert payload["units"]["velocity"].startswith("m/s")
    assert payload["settings"]["support"] == "winkler"
    bands = payload["bands"]
    assert len(bands) == N_BANDS
    assert [row["band_centre_Hz"] for row in bands][:3] == [1.0, 1.25, 1.6]
    for row in bands:
        assert row["distance_m"] == 30.0
        assert row["v_total_m_per_s"] >= row["v_dynamic_m_per_s"] >= 0.0
        assert row["F_dynamic_N"] >= 0.0
    assert plot.read_bytes()[:8] == PNG_MAGIC
    leftovers = [p.name for p in out.parent.iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []


def test_csv_output_has_unit_named_columns(runs):
    csv_run = runs["csv"]
    assert csv_run.returncode == 0, csv_run.stderr
    rows = list(csv.DictReader(io.StringIO(csv_run.stdout)))
    assert len(rows) == N_BANDS
    assert list(rows[0]) == [
        "distance_m",
        "band_centre_Hz",
        "v_total_m_per_s",
        "v_static_m_per_s",
        "v_quasi_static_m_per_s",
        "v_scattered_m_per_s",
        "v_dynamic_m_per_s",
        "F_dynamic_N",
    ]
    assert all(float(r["v_scattered_m_per_s"]) >= 0.0 for r in rows)
    assert any(float(r["v_scattered_m_per_s"]) > 0.0 for r in rows)  # q = 0.3 scatters


def test_models_lists_every_kind_and_set(runs):
    result = runs["models"]
    assert result.returncode == 0, result.stderr
    text = result.stdout
    for kind in ("tracks:", "soils:", "vehicles:", "scenarios:", "buildings:", "criteria:"):
        assert kind in text
    assert "roughness:" in text and "  iso3095 " in text and "  din4150_2 " in text
    for name in ("ballast", "ballast_usp_10", "ballast_100ei", "homogeneous_150", "site_w"):
        assert f"  {name} " in text
    assert "standard_train" in text and "standard " in text


def run_in_process(arguments: list[str]) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of the CLI's ``main`` in this process (argparse's usage
    errors exit through SystemExit, as they do from ``python -m railvib.shells.cli``)."""
    from railvib.shells.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(arguments)
        except SystemExit as exit:
            code = exit.code
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize(("arguments", "expected"), BAD_INPUTS)
def test_bad_input_exits_2_with_a_clear_message_and_writes_nothing(
    arguments, expected, tmp_path, monkeypatch
):
    """Through ``main`` in this process (a crash would raise here): each fresh process cost a
    second of imports for an argument check; test_usage_errors_exit_2 and
    test_output_into_a_folder_is_refused still exit 2 from a fresh process."""
    monkeypatch.chdir(tmp_path)
    code, out, err = run_in_process(_bad_call(arguments))
    assert code == 2, (out, err)
    assert "Traceback" not in err
    assert "railvib: error:" in err
    for fragment in expected:
        assert fragment in err
    assert out == ""
    assert list(tmp_path.rglob("*")) == []  # no output, no plot, no temporary file


def test_output_into_a_folder_is_refused(tmp_path):
    (tmp_path / "folder").mkdir()
    result = run_cli("predict", *FAST, "--output", "folder", cwd=tmp_path)
    assert result.returncode == 2
    assert "--output must name a file" in result.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["folder"]


def test_usage_errors_exit_2(tmp_path):
    assert run_cli(cwd=tmp_path).returncode == 2
    result = run_cli("figures", "--out", "figs", "--only", "fig99", cwd=tmp_path)
    assert result.returncode == 2
    assert "fig99" in result.stderr and "fig3" in result.stderr
    assert not (tmp_path / "figs").exists()


@pytest.mark.parametrize(
    ("arguments", "option"),
    [
        (["predict", "--scenario", "standard", "--plot", "{tmp}/bands.png"], "--plot"),
        (["figures", "--out", "{tmp}/figures", "--quick"], "railvib figures"),
    ],
)
def test_a_missing_optional_package_is_one_line_and_exit_2(tmp_path, arguments, option):
    """Without matplotlib: a one-line message naming the package and the extra, exit 2."""
    arguments = [argument.format(tmp=tmp_path) for argument in arguments]
    code = (
        "import sys\n"
        "sys.modules['matplotlib'] = None  # import matplotlib -> ModuleNotFoundError\n"
        "from railvib.shells.cli import main\n"
        f"sys.exit(main({arguments!r}))\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False, timeout=120
    )
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert lines == [
        f"railvib: error: {option} needs matplotlib, which is not installed: "
        "pip install 'railvib[plot]'"
    ]
    assert list(tmp_path.iterdir()) == []  # refused before any work


def _subcommands():
    import argparse

    from railvib.shells.cli import _parser

    parser = _parser()
    (commands,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, commands.choices


def _sample(action) -> str:
    """A value the option's type and choices take (the test parses, it does not run)."""
    if action.choices:
        return str(next(iter(action.choices)))
    return "1" if action.type is not None and action.type.__name__ in ("finite", "integer") else "x"


def test_every_option_of_every_subcommand_given_twice_is_refused_or_takes_both():
    """Issue 29: ``--distance 10 --distance 30`` used only 30 m. Every option that takes one
    value is refused when given twice (exit 2, naming it and both values); every option that
    takes several (or one per occurrence, like mitigation's --track) takes the values of every
    occurrence."""
    import argparse

    parser, subcommands = _subcommands()
    checked = 0
    for name, subparser in subcommands.items():
        required = []
        for action in subparser._actions:
            if not action.option_strings and action.dest != "help":
                required.append("x")  # a positional: a file name
            elif action.required:
                required += [action.option_strings[0], _sample(action)]
        for action in subparser._actions:
            if not action.option_strings or action.nargs == 0:  # positionals, flags, --help
                continue
            flag, value = action.option_strings[0], _sample(action)
            argv = [name, *required, flag, value, flag, value]
            if action.nargs in ("+", "*") or isinstance(action, argparse._AppendAction):
                parsed = parser.parse_args(argv)  # several values, or one per occurrence
                converted = action.type(value) if action.type else value
                occurrences = argv.count(flag)  # a required option is in ``required`` too
                assert getattr(parsed, action.dest) == [converted] * occurrences, (name, flag)
            else:
                result = run_cli_in_process(parser, argv)
                assert result == (2, f"argument {flag}: given twice"), (name, flag)
            checked += 1
    assert checked > 60  # every subcommand's options, not a few


def run_cli_in_process(parser, argv: list[str]) -> tuple[int, str]:
    import contextlib

    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr), pytest.raises(SystemExit) as caught:
        parser.parse_args(argv)
    message = stderr.getvalue().strip().splitlines()[-1]
    assert message.startswith("railvib: error: "), message
    return caught.value.code, message.removeprefix("railvib: error: ").partition(" (")[0]


def test_a_repeated_distance_takes_both_in_predict_and_is_refused_in_assess(tmp_path):
    both = run_cli("predict", *FAST, "--distance", "10", "--distance", "30", cwd=tmp_path)
    assert both.returncode == 0, both.stderr
    assert "distance 10 m" in both.stdout and "distance 30 m" in both.stdout
    refused = run_cli("assess", "--distance", "10", "--distance", "30", cwd=tmp_path)
    assert refused.returncode == 2
    assert "argument --distance: given twice (10, then 30); it takes one value" in refused.stderr
    assert refused.stdout == "" and list(tmp_path.iterdir()) == []
