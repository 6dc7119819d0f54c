"""Tests of railvib.shells.figures: the whole ``railvib figures`` command on the quick setting.

One run of ``python -m railvib.shells.cli figures --quick --realisations 5`` (a fresh process, as a
user would call it) must write every expected PNG and CSV file, complete and well formed; the
library function is checked for its argument handling and for leaving nothing half-written.
"""

from __future__ import annotations

import csv
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from railvib.shells.figures import FIGURES, PANELS, expected_files, figure_names, reproduce  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
#: Every CSV column ends in its unit (SI, spelled out: m_per_s for m/s, 1 for dimensionless).
UNIT = re.compile(r"_(Hz|1|m|N|N_per_m|m_per_s|m_per_s2|m_per_s_per_N)$")


def _quick_run(out: Path, environment: dict | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ if environment is None else environment)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env["MPLBACKEND"] = "Agg"
    return subprocess.run(
        [sys.executable, "-m", "railvib.shells.cli", "figures", "--out", str(out), "--quick",
         "--realisations", "5"],
        env=env, cwd=out.parent, capture_output=True, text=True, timeout=600,
    )  # fmt: skip


def background_jobs(items, config, tmp_path_factory, environment) -> dict:
    """The command's run, in a fresh process in the session's background (tests/conftest.py)
    while other modules' tests run (if a collected test needs it)."""
    if not any("quick_run" in item.fixturenames for item in items):
        return {}
    out = tmp_path_factory.mktemp("figures") / "gallery"
    return {"figures-quick": lambda: (_quick_run(out, environment), out)}


@pytest.fixture(scope="module")
def quick_run(background, tmp_path_factory):
    """The fresh process's result and its folder."""
    out = tmp_path_factory.mktemp("figures-late") / "gallery"
    return background.result("figures-quick", lambda: (_quick_run(out), out))


def test_figures_command_writes_every_file(quick_run):
    result, out = quick_run
    assert result.returncode == 0, result.stderr[-3000:]
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(expected_files())
    assert f"wrote {len(names)} files" in result.stdout


def test_progress_is_reported_on_stderr(quick_run):
    result, _ = quick_run
    lines = [line for line in result.stderr.splitlines() if line.startswith("[")]
    assert any("100.0 %" in line for line in lines)
    for name in FIGURES:
        assert any(f" {name} " in line for line in lines), name


def test_png_files_are_complete(quick_run):
    _, out = quick_run
    for name in FIGURES:
        data = (out / f"{name}.png").read_bytes()
        assert data[:8] == PNG_MAGIC, name
        assert data[-8:-4] == b"IEND", name  # the last chunk is there: the file is whole
        assert 10_000 < len(data) < 600_000, (name, len(data))


def test_csv_files_have_unit_named_columns_and_finite_values(quick_run):
    _, out = quick_run
    for name, letters in PANELS.items():
        for letter in letters:
            path = out / f"{name}{letter}.csv"
            with path.open(newline="") as stream:
                rows = list(csv.reader(stream))
            header, body = rows[0], rows[1:]
            assert len(set(header)) == len(header), path.name
            for column in header:
                assert UNIT.search(column), (path.name, column)
            assert header[0] in ("frequency_Hz", "nominal_band_centre_Hz"), path.name
            assert len(body) >= 12, path.name
            for row in body:
                assert len(row) == len(header)
                values = [float(v) for v in row]
                assert all(math.isfinite(v) for v in values), (path.name, row)
            frequency = [float(row[0]) for row in body]
            assert frequency == sorted(frequency)
            if header[0] == "nominal_band_centre_Hz":
                assert frequency[0] == 1.0 and frequency[-1] == 250.0


def test_only_selects_figures_case_insensitively(tmp_path):
    written = reproduce(tmp_path, only=["FIG3"], progress=False, quick=True)
    assert sorted(p.name for p in written) == ["fig3.png", "fig3a.csv", "fig3b.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(expected_files(["fig3"]))
    assert figure_names(["figa2", "fig3", "fig3"]) == ["fig3", "figA2"]


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"only": ["fig2"]}, "only must name figures among fig3"),
        ({"only": []}, "at least one figure"),
        ({"realisations": 0}, "realisations must be an integer in [1, 100000]"),
        ({"method": "exact"}, "method must be"),
    ],
)
def test_bad_arguments_are_refused_before_any_work(tmp_path, arguments, message):
    out = tmp_path / "figures"
    with pytest.raises(ValueError, match=re.escape(message)):
        reproduce(out, progress=False, quick=True, **arguments)
    assert not out.exists()


def test_out_dir_must_be_a_folder(tmp_path):
    path = tmp_path / "file"
    path.write_text("x")
    with pytest.raises(ValueError, match="must be a folder"):
        reproduce(path, only=["fig3"], progress=False, quick=True)


def test_a_failing_figure_leaves_no_partial_file(tmp_path, monkeypatch):
    import railvib.shells.figures as figures

    def broken(run):
        raise RuntimeError("computation failed")

    monkeypatch.setitem(figures.FIGURES, "fig4", (broken, 1.0))
    with pytest.raises(RuntimeError, match="computation failed"):
        reproduce(tmp_path, only=["fig3", "fig4"], progress=False, quick=True)
    # fig3 was finished before the failure and stays; nothing of fig4, no temporary files
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(expected_files(["fig3"]))
