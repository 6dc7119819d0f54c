"""``railvib assess``: the verdict table, JSON, CSV, the plot, and bad input (exit 2).

Run in-process through ``railvib.shells.cli.main`` on a cheap case (standard scenario, 10 m, 3
seeds), so the model caches are shared with tests/test_assess_passages.py.
"""

import csv
import io
import json
import math
import sys

import pytest

from railvib.shells.cli import main

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
CASE = ["assess", "--scenario", "standard", "--speed-kmh", "160", "--distance", "10"]
CASE += ["--seeds", "3", "--passages-day", "120", "--passages-night", "20", "--no-progress"]


def test_table_names_every_quantity_guide_value_and_verdict(capsys):
    assert main(CASE) == 0
    out = capsys.readouterr().out
    for text in (
        "KB_Fmax (day)",
        "KB_FTr (day)",
        "KB_Fmax (night)",
        "KB_FTr (night)",
        "VdB_max",
        "v_w95",
        "A_u = 0.15, A_o = 3",
        "A_u = 0.1, A_o = 0.6",
        "A_r = 0.07",
        "72 VdB (category 2, frequent events)",
        "class C: 0.3 mm/s",
        "satisfied",
        "median",
    ):
        assert text in out, text


def test_json_output_and_plot(tmp_path, capsys):
    out, png = tmp_path / "a.json", tmp_path / "kb.png"
    assert main([*CASE, "--format", "json", "--output", str(out), "--plot", str(png)]) == 0
    assert capsys.readouterr().out == ""
    data = json.loads(out.read_text())
    for key in ("KB_Fmax", "VdB_max", "v_w95"):
        assert math.isfinite(data[key]) and data[key] > 0
    assert set(data["KB_FTr"]) == {"day", "night"}
    assert data["KB_Fmax"] == max(data["per_seed"]["KB_Fmax"])
    assert data["per_seed"]["seed"] == [0, 1, 2]
    assert len(data["verdicts"]) == 14  # DIN 4, FTA, NS, SBR-B 6, BS 6472-1 2
    json.dumps(data, allow_nan=False)
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_csv_has_one_row_per_verdict(capsys):
    assert main([*CASE, "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert len(rows) == 14
    assert set(rows[0]) == {"standard", "quantity", "value", "unit", "guide", "verdict", "note"}
    assert {r["quantity"] for r in rows} >= {"KB_Fmax (day)", "VdB_max", "v_w95"}


BAD = [
    (["--seeds", "1"], ["--seeds", "[2, 10000]", "got 1"]),
    (["--distance", "-1"], ["--distance", "(0, 200] m", "-1"]),
    (["--area", "moon"], ["--area", "residential", "'moon'"]),
    (["--din-table", "x"], ["--din-table", "rail_opnv", "'x'"]),
    (["--passages-day", "-5"], ["--passages-day", "[0, 1920]", "-5"]),
    (["--passages-night", "1000"], ["--passages-night", "[0, 960]", "1000"]),
    (["--fta-category", "4"], ["--fta-category", "1, 2 or 3", "4"]),
    (["--ns-class", "E"], ["--ns-class", "A, B, C, D", "'E'"]),
    (["--sampling-rate", "100"], ["--sampling-rate", "(563.677, 100000] Hz", "100"]),
    (["--speed-kmh", "-5"], ["--speed-kmh", "[3.6, ", "km/h"]),
    (["--scatter", "2"], ["--scatter", "[0, 0.95]", "2"]),
    (["--plot", "kb.txt"], ["--plot", ".png", "kb.txt"]),
    (["--sbr-function", "castle"], ["--sbr-function", "dwelling, care", "'castle'"]),
    (["--sbr-situation", "old"], ["--sbr-situation", "new, existing", "'old'"]),
    (["--bs6472-building", "barn"], ["--bs6472-building", "residential, office", "'barn'"]),
    (["--timetable", "missing.csv"], ["timetable file", "missing.csv", "does not exist"]),
    (["--timetable", "t.csv"], ["either --timetable or --passages-day/--passages-night"]),
    (["--output", "missing/a.json"], ["--output", "does not exist", "missing"]),
]


def _without(argv: list[str], *flags: str) -> list[str]:
    """``argv`` without the ``flags`` and their values."""
    out, skip = [], False
    for item in argv:
        if skip:
            skip = False
        elif item in flags:
            skip = True
        else:
            out.append(item)
    return out


@pytest.mark.parametrize("arguments, expected", BAD)
def test_bad_input_exits_2_naming_value_and_range(arguments, expected, tmp_path, capsys,
                                                  monkeypatch):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    (tmp_path / "t.csv").write_text("".join(f"{h},1\n" for h in range(24)))
    base = _without(CASE, "--passages-night", arguments[0])  # an option is given once
    assert main([*base, *arguments]) == 2
    err = capsys.readouterr().err
    for text in expected:
        assert text in err, (text, err)
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]  # nothing written


def test_plot_without_matplotlib_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    assert main([*CASE, "--plot", str(tmp_path / "kb.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "matplotlib" in err and "plot" in err and "railvib[plot]" in err
    assert len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
