"""passage_assessment: per-seed values, statistics and verdicts of seeded passages.

Standard scenario, 10 m, 160 km/h, 3 seeds (the passage signals reuse the caches of the
process; the first costs a few seconds).
"""

import math

import numpy as np
import pytest

import railvib
from railvib.analyses.assess import (
    floor_ground_kb,
    kb_f,
    kb_fmax,
    kb_ftr,
    passage_assessment,
    statistical_maximum,
    v_w_max,
    vdb_max,
)

CASE = {"scenario": "standard", "speed": 160 / 3.6, "distance": 10.0}
SEEDS = (4, 1, 7)


@pytest.fixture(scope="module")
def assessed():
    return passage_assessment(
        **CASE, seeds=SEEDS, passages_day=120, passages_night=20, area="residential"
    )


@pytest.fixture(scope="module")
def signal_seed_1():
    return railvib.passage_signal(**CASE, seed=1)


def test_per_seed_values_are_those_of_each_passage(assessed, signal_seed_1):
    assert list(assessed.seeds) == list(SEEDS)
    s = signal_seed_1
    i = SEEDS.index(1)
    assert assessed.kb_fmax[i] == pytest.approx(kb_fmax(s.velocity, s.sampling_rate), rel=1e-12)
    assert assessed.vdb_max[i] == pytest.approx(vdb_max(s.velocity, s.sampling_rate), rel=1e-12)
    assert assessed.v_w_max[i] == pytest.approx(v_w_max(s.velocity, s.sampling_rate), rel=1e-12)
    assert np.all(np.isfinite(assessed.kb_fmax)) and np.all(assessed.kb_fmax > 0)
    assert len(set(np.round(assessed.kb_fmax, 12))) == 3  # other supports, other passages


def test_parseval_ties_kb_to_the_analogue_weighting():
    """int KB_F^2 dt = int KB^2 dt = 2 int |H_KB|^2 |V|^2 df / v_0^2 (V = dt rfft v).

    At 4096 Hz the digital weighting is within 0.05 % of the analogue one up to 80 Hz and close
    above; at 1024 Hz its bilinear warping takes some 2 % off the energy of this passage, whose
    spectrum reaches 250 Hz.
    """
    s = railvib.passage_signal(**CASE, seed=1, sampling_rate=4096.0)
    fs = s.sampling_rate
    v = np.concatenate([s.velocity, np.zeros(int(4 * fs))])  # let the filters ring out
    k = kb_f(v, fs)
    spectrum = np.fft.rfft(v) / fs
    f = np.fft.rfftfreq(v.size, 1 / fs)[1:]
    sq = 2j * np.pi * f
    band = (sq**2 / (sq**2 + math.sqrt(2) * 2 * np.pi * 0.8 * sq + (2 * np.pi * 0.8) ** 2)) * (
        (2 * np.pi * 100) ** 2
        / (sq**2 + math.sqrt(2) * 2 * np.pi * 100 * sq + (2 * np.pi * 100) ** 2)
    )
    h2 = np.abs(band / (1 - 1j * 5.6 / f)) ** 2
    energy = 2 * np.sum(h2 * np.abs(spectrum[1:]) ** 2) * (fs / v.size) / 1e-6
    assert np.sum(k**2) / fs == pytest.approx(energy, rel=2e-3)


def test_statistics_follow_from_the_per_seed_values(assessed):
    st = assessed.statistics
    assert st["KB_Fmax"] == assessed.kb_fmax.max()
    assert st["KB_Fmax_median"] == pytest.approx(np.median(assessed.kb_fmax))
    assert st["VdB_max"] == assessed.vdb_max.max()
    assert st["v_w95"] == pytest.approx(
        assessed.v_w_max.mean() + 1.8 * assessed.v_w_max.std(ddof=1)
    )
    assert st["v_w95"] == pytest.approx(statistical_maximum(assessed.v_w_max))
    cycles = assessed.kb_fti
    assert cycles.shape[0] == 3 and cycles.max(axis=-1) == pytest.approx(assessed.kb_fmax)
    counted = np.where(cycles <= 0.1, 0.0, cycles)
    by_hand = math.sqrt(120 * 30 / (16 * 3600) * np.mean(np.sum(counted**2, axis=-1)))
    assert st["KB_FTr_day"] == pytest.approx(by_hand)
    assert st["KB_FTr_night"] == pytest.approx(kb_ftr(cycles, 20, 8.0))
    assert st["passages"] == 3


def test_median_passage_and_its_record(assessed):
    median = float(np.median(assessed.kb_fmax))
    assert assessed.kb_fmax[list(assessed.seeds).index(assessed.median_seed)] == median
    assert assessed.kb_f_median.max() == pytest.approx(median)
    assert assessed.time.shape == assessed.kb_f_median.shape


def test_verdict_rows_follow_the_rule(assessed):
    rows = {(v.standard, v.quantity): v for v in assessed.verdicts}
    assert len(rows) == 14
    st = assessed.statistics
    guide = assessed.settings["guide_values"]
    for period in ("day", "night"):
        g = guide[period]
        if st["KB_Fmax"] <= g["A_u"]:
            expected = "satisfied"
        elif st["KB_Fmax"] > g["A_o"]:
            expected = "not satisfied"
        else:
            expected = "satisfied" if st[f"KB_FTr_{period}"] <= g["A_r"] else "not satisfied"
        assert rows[("DIN 4150-2", f"KB_Fmax ({period})")].verdict == expected
    assert guide["night"] == {"A_u": 0.1, "A_o": 0.6, "A_r": 0.05}  # railway table, at night
    fta = rows[("FTA 2018", "VdB_max")]
    assert "frequent" in fta.guide  # 140 passages a day
    assert fta.verdict == ("no impact" if st["VdB_max"] <= 72.0 else "impact")
    ns = rows[("NS 8176", "v_w95")]
    assert "only 3 passages" in ns.note


def test_floor_against_ground():
    fs = 1000.0
    t = np.arange(4000) / fs
    ground = 1e-4 * np.sin(2 * np.pi * 8 * t)
    report = floor_ground_kb(ground, 2.0 * ground, fs)
    assert report["ratio"] == pytest.approx(2.0)
    assert report["KB_Fmax_floor"] == pytest.approx(2 * report["KB_Fmax_ground"])
    assert floor_ground_kb(np.zeros(100), np.zeros(100), fs)["ratio"] == 0.0


@pytest.mark.parametrize(
    "arguments, message",
    [
        ({"seeds": [1]}, "between 2 and 10000 seeds, got 1"),
        ({"seeds": [1, 1]}, "distinct"),
        ({"seeds": [1, -2]}, r"seed must be an integer in \[0, "),
        ({"colour": "red"}, "unknown argument.*colour"),
        ({"area": "moon"}, "area must be one of industrial, commercial"),
        ({"din_table": "x"}, "table must be one of general, rail"),
        ({"passages_day": -1}, r"passages_day must lie in \[0, inf\)"),
        ({"fta_category": 5}, "fta_category must be one of 1, 2, 3"),
        ({"ns_class": "Z"}, "ns_class must be one of A, B, C, D"),
        ({"sbr_function": "barn"}, "sbr_function must be one of dwelling, care"),
        ({"sbr_situation": "old"}, "sbr_situation must be one of new, existing"),
        ({"bs6472_building": "barn"}, "bs6472_building must be one of residential, office"),
        ({"timetable": "missing.csv"}, "timetable file 'missing.csv' does not exist"),
        ({"timetable": "missing.csv", "passages_day": 1}, "either a timetable"),
        ({"workers": 0}, r"workers must be an integer in \[1, 64\]"),
    ],
)
def test_bad_arguments_are_refused_before_any_passage(arguments, message):
    call = {**CASE, "seeds": (0, 1), **arguments}
    with pytest.raises(ValueError, match=message):
        passage_assessment(**call)


def test_speed_is_required():
    with pytest.raises(ValueError, match=r"speed \(m/s\) is required"):
        passage_assessment(scenario="standard", distance=10.0, seeds=(0, 1))


def test_too_many_passages_for_the_night():
    with pytest.raises(ValueError, match=r"passages must lie in \[0, 960\]"):
        passage_assessment(**CASE, seeds=(0, 1), passages_night=961)


def test_process_pool_gives_the_serial_result(assessed):
    pooled = passage_assessment(
        **CASE, seeds=SEEDS, passages_day=120, passages_night=20, area="residential", workers=2
    )
    assert pooled.kb_fmax == pytest.approx(assessed.kb_fmax, rel=1e-12)
    assert pooled.v_w_max == pytest.approx(assessed.v_w_max, rel=1e-12)
    numbers = {k: v for k, v in assessed.statistics.items() if isinstance(v, float | int)}
    assert {k: pooled.statistics[k] for k in numbers} == pytest.approx(numbers, rel=1e-12)
    assert pooled.vdv == pytest.approx(assessed.vdv, rel=1e-12)
