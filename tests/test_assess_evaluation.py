"""DIN 4150-2 evaluation, the decision rule, NS 8176 statistics and the criteria files.

Cases are constructed so that the expected values follow from the definitions by hand.
"""

import math
import shutil

import numpy as np
import pytest

from railvib.analyses.assess import (
    GuideValues,
    din_verdict,
    kb_fti,
    kb_ftm,
    kb_ftr,
    load_criteria,
    statistical_maximum,
)
from railvib.io.models import models_directory


def test_kb_fti_takes_the_maximum_of_each_30_s_cycle():
    fs = 10.0
    k = np.zeros(int(65 * fs))  # 65 s: cycles 0-30, 30-60 and a partial 60-65 s
    k[100], k[250], k[400], k[640] = 0.3, 0.5, 0.2, 0.7
    assert kb_fti(k, fs) == pytest.approx([0.5, 0.2, 0.7])
    stacked = kb_fti(np.vstack([k, 2 * k]), fs)
    assert stacked.shape == (2, 3)
    assert stacked[1] == pytest.approx([1.0, 0.4, 1.4])


def test_kb_ftm_counts_cycles_at_or_below_01_as_zero():
    assert kb_ftm([0.05, 0.1, 0.2, 0.3]) == pytest.approx(math.sqrt((0.04 + 0.09) / 4))
    assert kb_ftm([0.1, 0.1]) == 0.0


def test_kb_ftr_of_passages_in_the_evaluation_time():
    # 120 passages by day, each one 30 s cycle with KB_FTi = 0.2:
    # KB_FTr^2 = 120 * 30 s / 57600 s * 0.04 = 0.0025
    assert kb_ftr([0.2], 120, 16.0) == pytest.approx(0.05)
    # the seed average of the per-passage sums, one row per passage
    rows = np.array([[0.2, 0.05], [0.4, 0.3]])  # sums of squares 0.04 and 0.25
    expected = math.sqrt(20 * 30 / (8 * 3600) * (0.04 + 0.25) / 2)
    assert kb_ftr(rows, 20, 8.0) == pytest.approx(expected)
    # KB_FTr = KB_FTm sqrt(T_e / T_r) for one passage of N cycles
    cycles = np.array([0.3, 0.2, 0.5])
    t_e, t_r = 3 * 30.0, 16 * 3600.0
    assert kb_ftr(cycles, 1, 16.0) == pytest.approx(kb_ftm(cycles) * math.sqrt(t_e / t_r))
    assert kb_ftr([0.2], 0, 8.0) == 0.0


def test_kb_ftr_refuses_more_passages_than_fit():
    assert kb_ftr([0.2], 960, 8.0) == pytest.approx(0.2)  # every cycle of the night
    with pytest.raises(ValueError, match=r"passages must lie in \[0, 480\]"):
        kb_ftr([0.2, 0.2], 481, 8.0)


GUIDE = GuideValues(A_u=0.15, A_o=3.0, A_r=0.07)


@pytest.mark.parametrize(
    "kb_fmax, kb_ftr_value, satisfied, step",
    [
        (0.1, 5.0, True, "A_u"),  # below A_u: satisfied whatever KB_FTr
        (0.15, 5.0, True, "A_u"),  # at A_u: still satisfied
        (3.5, 0.0, False, "A_o"),  # above A_o: not satisfied whatever KB_FTr
        (3.0, 0.05, True, "A_r"),  # at A_o: KB_FTr decides
        (0.5, 0.07, True, "A_r"),
        (0.5, 0.08, False, "A_r"),
    ],
)
def test_decision_rule(kb_fmax, kb_ftr_value, satisfied, step):
    verdict = din_verdict(kb_fmax, kb_ftr_value, GUIDE)
    assert verdict.satisfied is satisfied
    assert step in verdict.reason


def test_statistical_maximum_of_known_samples():
    assert statistical_maximum([1, 2, 3, 4, 5]) == pytest.approx(3 + 1.8 * math.sqrt(2.5))
    assert statistical_maximum([2.0, 2.0, 2.0]) == pytest.approx(2.0)
    rng = np.random.default_rng(0)
    x = rng.normal(10.0, 2.0, size=200_000)  # mean + 1.8 sigma of a normal sample
    assert statistical_maximum(x) == pytest.approx(10 + 1.8 * 2, rel=2e-3)
    with pytest.raises(ValueError, match="at least 2 passages"):
        statistical_maximum([1.0])


def test_din_tables_hold_the_issue_values():
    din = load_criteria("din4150_2")
    assert vars(din.guide("general", "residential", "day")) == {
        "A_u": 0.15,
        "A_o": 3.0,
        "A_r": 0.07,
    }
    assert vars(din.guide("general", "residential", "night")) == {
        "A_u": 0.1,
        "A_o": 0.2,
        "A_r": 0.05,
    }
    # railways other than public transport (6.5.3.4): A_o = 0.6 at night in every area
    assert {din.guide("rail", a, "night").A_o for a in din.areas} == {0.6}
    # public transport railways (6.5.3.3): A_u and A_r 1.5 times Table 1
    for area in din.areas:
        for period in ("day", "night"):
            g, o = din.guide("general", area, period), din.guide("rail_opnv", area, period)
            assert o.A_u == pytest.approx(1.5 * g.A_u) and o.A_r == pytest.approx(1.5 * g.A_r)
    assert (din.day_hours, din.night_hours, din.cycle, din.zero_threshold) == (16, 8, 30, 0.1)
    assert all(din.sources.values())


def test_fta_and_ns_criteria():
    fta = load_criteria("fta_2018")
    assert fta.criterion(2, 71) == ("frequent", 72.0)
    assert fta.criterion(2, 70) == ("occasional", 75.0)
    assert fta.criterion(2, 30) == ("occasional", 75.0)
    assert fta.criterion(2, 29) == ("infrequent", 80.0)
    assert fta.criterion(1, 500)[1] == 65.0
    assert fta.reference_velocity == 2.54e-8
    ns = load_criteria("ns8176")
    assert ns.classify(0.1e-3) == "A" and ns.classify(0.25e-3) == "C"
    assert ns.classify(0.7e-3) == "worse than D"
    assert (ns.factor, ns.min_passages) == (1.8, 15)
    with pytest.raises(ValueError, match="ns_class must be one of A, B, C, D"):
        ns.limit("E")
    with pytest.raises(ValueError, match="fta_category must be one of 1, 2, 3"):
        fta.criterion(4, 10)
    with pytest.raises(ValueError, match="criteria must be one of"):
        load_criteria("iso9999")


def test_malformed_criteria_file_names_file_key_and_value(tmp_path, monkeypatch):
    shutil.copytree(models_directory(), tmp_path / "models")
    path = tmp_path / "models" / "criteria" / "din4150_2.toml"
    text = path.read_text(encoding="utf-8")
    path.write_text(
        text.replace("residential = { day = [0.15, 3.0, 0.07]", "residential = { day = [0.15]", 1),
        encoding="utf-8",
    )
    monkeypatch.setenv("RAILVIB_MODELS", str(tmp_path / "models"))
    with pytest.raises(ValueError, match=r"din4150_2.toml: tables.general.residential.day must"):
        load_criteria("din4150_2")
    path.write_text(text.replace("cycle = 30.0", "cycle = -1.0"), encoding="utf-8")
    with pytest.raises(ValueError, match=r"evaluation.cycle must lie in \(0, inf\), got -1.0"):
        load_criteria("din4150_2")
