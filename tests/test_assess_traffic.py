"""Traffic by the hour and the verdicts that need it: timetable sums, "not judged", every period.

A timetable with a different count in every hour makes each period's sum unique, so a wrong
hour or a wrong period boundary shows. The assessments are cheap (standard scenario, 10 m,
3 seeds) and share the model caches with tests/test_assess_passages.py.
"""

import csv
import io
import json

import numpy as np
import pytest

from railvib.analyses.assess import (
    Timetable,
    kb_ftr,
    load_criteria,
    passage_assessment,
    read_timetable,
    vdv_period,
)
from railvib.analyses.assess._traffic import traffic
from railvib.shells.cli import main

CASE = {"scenario": "standard", "speed": 160 / 3.6, "distance": 10.0, "seeds": (4, 1, 7)}
TRAINS = tuple(float(h + 1) for h in range(24))  # hour h: h + 1 trains


def hours(start, end):
    return [(start + k) % 24 for k in range((end - start) % 24)]


def test_every_standards_periods_are_summed_from_the_timetable():
    table = Timetable(trains=TRAINS)
    by_hand = {
        "DIN 4150-2": {"day": sum(range(7, 23)), "night": 23 + 24 + sum(range(1, 7))},
        "SBR-B": {"day": sum(range(8, 20)), "evening": 20 + 21 + 22 + 23, "night": 24 + 28},
        "BS 6472-1": {"day": sum(range(8, 24)), "night": 24 + 28},
    }
    names = {"DIN 4150-2": "din4150_2", "SBR-B": "sbr_b", "BS 6472-1": "bs6472_1"}
    flow = traffic(timetable=table)
    for standard, periods in by_hand.items():
        criteria = load_criteria(names[standard])
        for period, expected in periods.items():
            span = criteria.periods[period]
            assert sum(TRAINS[h] for h in hours(*span)) == expected  # the test's own sum
            assert flow.count(standard == "DIN 4150-2", criteria.periods, period) == expected
        assert sum(periods.values()) == sum(TRAINS)  # the periods cover the day once
    assert flow.per_day() == 300.0


def test_without_a_timetable_only_din_counts_are_known():
    flow = traffic(passages_day=120, passages_night=None)
    din, sbr = load_criteria("din4150_2"), load_criteria("sbr_b")
    assert flow.count(True, din.periods, "day") == 120
    assert flow.count(True, din.periods, "night") is None
    assert flow.count(False, sbr.periods, "evening") is None
    assert flow.per_day() is None
    assert "--passages-night or --timetable" in flow.missing(True, "night", "22-06 h")
    assert "--timetable" in flow.missing(False, "evening", "19-23 h")
    with pytest.raises(ValueError, match="either a timetable .* or the DIN 4150-2 counts"):
        traffic(passages_day=3, timetable=Timetable(trains=TRAINS))


def test_read_timetable(tmp_path):
    path = tmp_path / "t.csv"
    rows = "\n".join(f"{h},{TRAINS[h]:g}" for h in range(23, -1, -1))  # any order
    path.write_text(f"# trains by the hour\nhour,trains\n{rows}\n", encoding="utf-8")
    assert read_timetable(path).trains == TRAINS
    lines = [f"{h},{TRAINS[h]:g}" for h in range(24)]
    bad = [
        (lines[:-1], "must give every hour 0-23 once; missing: 23"),
        ([*lines, "5,1"], "line 25: hour 5 is given twice"),
        (["24,1", *lines[1:]], "column 1: hour must be an integer in [0, 23], got '24'"),
        (["0,-1", *lines[1:]], "column 2: trains must be a number in [0, 120], got '-1'"),
        (["0,121", *lines[1:]], "got '121'"),
        (["0,nan", *lines[1:]], "got 'nan'"),
        (["0,1,2", *lines[1:]], "line 1: expected 2 columns (hour, trains), got 3"),
    ]
    for content, message in bad:
        path.write_text("\n".join(content) + "\n", encoding="utf-8")
        with pytest.raises(ValueError) as error:
            read_timetable(path)
        assert message in str(error.value) and str(path) in str(error.value)
    with pytest.raises(ValueError, match="timetable file .* does not exist"):
        read_timetable(tmp_path / "missing.csv")


@pytest.fixture(scope="module")
def by_the_hour():
    return passage_assessment(**CASE, timetable=Timetable(trains=TRAINS))


@pytest.fixture(scope="module")
def without_counts():
    return passage_assessment(**CASE)


def test_each_rating_takes_its_periods_trains(by_the_hour):
    st, din, sbr = by_the_hour.statistics, load_criteria("din4150_2"), load_criteria("sbr_b")
    for period, n in (("day", 232.0), ("night", 68.0)):  # 7 + ... + 22; 23 + 24 + 1 + ... + 6
        assert st["trains"]["DIN 4150-2"][period] == n
        assert st[f"KB_FTr_{period}"] == pytest.approx(
            kb_ftr(by_the_hour.kb_fti, n, din.hours(period))
        )
    tops = by_the_hour.kb_fti  # V_eff = KB_F mm/s, the same 30 s cycles
    for period, n in (("day", 162.0), ("evening", 86.0), ("night", 52.0)):
        energy = np.mean(np.sum(tops**2, axis=-1))
        expected = np.sqrt(n * 30.0 / (sbr.hours(period) * 3600.0) * energy)
        assert st["V_per_mm_per_s"][period] == pytest.approx(expected, rel=1e-12)
    for period, n in (("day", 248.0), ("night", 52.0)):
        fourth = np.mean(by_the_hour.vdv**4)
        assert st["VDV"][period] == pytest.approx((n * fourth) ** 0.25, rel=1e-12)
        assert st["VDV"][period] == pytest.approx(vdv_period(by_the_hour.vdv, n))
    rows = {(v.standard, v.quantity): v for v in by_the_hour.verdicts}
    assert len(rows) == 14
    assert "not judged" not in {v.verdict for v in rows.values()}
    assert rows[("FTA 2018", "VdB_max")].guide.endswith("frequent events)")


def test_verdicts_that_need_counts_are_not_judged_without_them(without_counts, by_the_hour):
    rows = {(v.standard, v.quantity): v for v in without_counts.verdicts}
    st = without_counts.statistics
    din = load_criteria("din4150_2")
    for period in ("day", "night"):
        guide = din.guide("rail", "residential", period)
        rated = rows[("DIN 4150-2", f"KB_FTr ({period})")]
        assert rated.value is None and f"--passages-{period} or --timetable" in rated.note
        decided = not guide.A_u < st["KB_Fmax"] <= guide.A_o
        verdict = rows[("DIN 4150-2", f"KB_Fmax ({period})")].verdict
        assert (verdict != "not judged") == decided
    # at 10 m KB_Fmax lies between A_u and A_o by day, above A_o (0.6) by night
    assert rows[("DIN 4150-2", "KB_Fmax (day)")].verdict == "not judged"
    assert rows[("DIN 4150-2", "KB_Fmax (night)")].verdict == "not satisfied"
    assert rows[("FTA 2018", "VdB_max")].verdict == "not judged"
    for period in ("day", "night"):
        row = rows[("BS 6472-1", f"VDV ({period})")]
        assert row.verdict == "not judged" and "--timetable" in row.note and row.value is None
    for period in ("day", "evening", "night"):
        assert rows[("SBR-B", f"V_per ({period})")].value is None
    # the same passages with counts are judged (the counts, not the passages, were missing)
    assert without_counts.kb_fmax == pytest.approx(by_the_hour.kb_fmax, rel=1e-12)


def test_a_period_without_trains_passes():
    empty_nights = tuple(0.0 if h >= 22 or h < 6 else 5.0 for h in range(24))
    result = passage_assessment(**CASE, timetable=Timetable(trains=empty_nights))
    rows = {(v.standard, v.quantity): v for v in result.verdicts}
    assert result.statistics["KB_FTr_night"] == 0.0
    assert rows[("DIN 4150-2", "KB_Fmax (night)")].verdict == "satisfied"  # KB_Fmax > A_o
    assert "no trains" in rows[("DIN 4150-2", "KB_Fmax (night)")].note
    assert rows[("BS 6472-1", "VDV (night)")].verdict != "not judged"
    assert result.statistics["trains"]["SBR-B"]["night"] == 5.0  # 06-07 h
    silent = passage_assessment(**CASE, timetable=Timetable(trains=(0.0,) * 24))
    assert {v.verdict for v in silent.verdicts if v.standard != "NS 8176"} == {
        "satisfied",
        "no impact",
        "met",
        "adverse comment not expected",
    }


def test_cli_timetable_json_and_csv(tmp_path, capsys):
    path = tmp_path / "trains.csv"
    path.write_text("hour,trains\n" + "".join(f"{h},{TRAINS[h]:g}\n" for h in range(24)))
    base = ["assess", "--scenario", "standard", "--speed-kmh", "160", "--distance", "10"]
    base += ["--seeds", "3", "--no-progress", "--timetable", str(path)]
    assert main([*base, "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    json.dumps(data, allow_nan=False)
    assert data["trains"]["SBR-B"] == {"day": 162.0, "evening": 86.0, "night": 52.0}
    assert set(data["VDV"]) == {"day", "night"} and data["VDV"]["day"] > 0
    quantities = {(r["standard"], r["quantity"]) for r in data["verdicts"]}
    for period in ("day", "evening", "night"):
        assert ("SBR-B", f"V_eff,max ({period})") in quantities
        assert ("SBR-B", f"V_per ({period})") in quantities
    assert {("BS 6472-1", "VDV (day)"), ("BS 6472-1", "VDV (night)")} <= quantities
    assert main([*base, "--format", "csv", "--sbr-function", "office"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert len(rows) == 14
    office = [r for r in rows if r["standard"] == "SBR-B" and "V_eff" in r["quantity"]]
    assert all("A1 = 0.15, A2 = 0.6 mm/s (office, new)" == r["guide"] for r in office)


def test_cli_without_counts_says_not_judged(capsys):
    case = ["assess", "--scenario", "standard", "--speed-kmh", "160", "--distance", "10"]
    assert main([*case, "--seeds", "3", "--no-progress", "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    ftr = [r for r in rows if r["quantity"] == "KB_FTr (day)"][0]
    assert ftr["value"] == "" and "--passages-day or --timetable" in ftr["note"]
    assert [r for r in rows if r["quantity"] == "KB_Fmax (day)"][0]["verdict"] == "not judged"
