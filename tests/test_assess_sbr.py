"""SBR guideline B: V_eff(t), V_eff,max, V_per and the verdict rule, from their definitions.

V_eff of a steady sinusoid a sin(2 pi f t): the weighted velocity has amplitude a |H(f)|, and the
exponential running mean square of tau = 0.125 s settles to (a|H|)^2/2 (1 - r cos(4 pi f t - phi))
with r = 1/sqrt(1 + (4 pi f tau)^2): V_eff lies within a|H|/sqrt 2 sqrt(1 -+ r), and its square
averages a^2 |H|^2 / 2. |H| is written out here: 1/sqrt(1 + (f_0/f)^2), f_0 = 5.6 Hz, with the
0.8-100 Hz second-order Butterworth band limits of the DIN 45669-1 instrument.
"""

import math

import numpy as np
import pytest

import railvib
from railvib.analyses.assess import (
    kb_fmax,
    kb_fti,
    load_criteria,
    sbr_verdict,
    v_eff,
    v_eff_max,
    v_per,
)

TAU = 0.125


def h_analog(f):
    s = 2j * np.pi * f

    def butter(wc, high):
        d = s * s + math.sqrt(2.0) * wc * s + wc * wc
        return s * s / d if high else wc * wc / d

    band = butter(2 * np.pi * 0.8, True) * butter(2 * np.pi * 100.0, False)
    return abs(band) / math.sqrt(1.0 + (5.6 / f) ** 2)


@pytest.mark.parametrize("f", [4.0, 8.0, 16.0, 40.0])
def test_v_eff_of_a_steady_sinusoid_within_the_ripple_at_2f(f):
    fs, a = 2048.0, 1e-3  # 1 mm/s
    t = np.arange(int(12 * fs)) / fs
    steady = t >= 6.0  # 48 time constants and the band-pass transient long gone
    value = v_eff(a * np.sin(2 * np.pi * f * t), fs)[steady]
    mean = a * h_analog(f) / math.sqrt(2.0)
    r = 1.0 / math.sqrt(1.0 + (4 * np.pi * f * TAU) ** 2)
    assert value.max() == pytest.approx(mean * math.sqrt(1 + r), rel=3e-3)
    assert value.min() == pytest.approx(mean * math.sqrt(1 - r), rel=3e-3)
    whole = int(round(fs / f)) * int(2 * f)  # a whole number of periods, 2 s
    assert np.mean(value[:whole] ** 2) == pytest.approx(mean**2, rel=3e-3)


def test_v_eff_max_of_a_passage_is_its_kb_fmax_in_mm_per_s():
    s = railvib.passage_signal(scenario="standard", speed=160 / 3.6, distance=10.0, seed=2)
    k = kb_fmax(s.velocity, s.sampling_rate)
    assert v_eff_max(s.velocity, s.sampling_rate) == pytest.approx(k * 1e-3, rel=1e-14)
    assert k > 0.1  # a perceptible passage, not a trivial zero


def test_v_per_from_the_cycle_maxima():
    """V_per = sqrt((30 s / T_per) sum v_top^2), n passages n times one passage's sum."""
    fs = 1000.0
    v = np.zeros(int(90 * fs))
    v[int(10 * fs)] = 0.3
    v[int(40 * fs)] = 0.2
    v[int(75 * fs)] = 0.05
    tops = kb_fti(v, fs, 30.0)
    np.testing.assert_array_equal(tops, [0.3, 0.2, 0.05])
    for n, hours in ((1, 12), (25, 4), (90, 8)):
        expected = math.sqrt(n * 30.0 / (hours * 3600.0) * (0.09 + 0.04 + 0.0025))
        assert v_per(tops, n, hours) == pytest.approx(expected, rel=1e-14)
    assert v_per(tops, 0, 4) == 0.0
    with pytest.raises(ValueError, match=r"passages must lie in \[0, 160\]"):
        v_per(tops, 161, 4)  # 4 h hold 480 cycles, 3 per passage


A1, A2, A3 = 0.1, 0.4, 0.05


@pytest.mark.parametrize(
    "v_max, v_period, met, step",
    [
        (0.0, None, True, "<= A1"),
        (A1, 10.0, True, "<= A1"),  # the edge belongs to "met"; V_per does not matter
        (A1 * (1 + 1e-12), A3, True, "V_per <= A3"),
        (A1 * (1 + 1e-12), A3 * (1 + 1e-12), False, "V_per > A3"),
        (A2, A3, True, "V_per <= A3"),
        (A2, 0.06, False, "V_per > A3"),
        (A2 * (1 + 1e-12), 0.0, False, "> A2"),
        (0.2, None, None, "V_per decides"),
        (0.5, None, False, "> A2"),
    ],
)
def test_verdict_rule_at_its_edges(v_max, v_period, met, step):
    decision = sbr_verdict(v_max, v_period, A1, A2, A3)
    assert decision.met is met and step in decision.reason


def test_criteria_hold_the_guidelines_table_1():
    sbr = load_criteria("sbr_b")
    for situation in ("new", "existing"):
        for function in ("dwelling", "care"):
            for period in ("day", "evening"):
                assert vars(sbr.limits(function, situation, period)) == {
                    "A1": 0.1,
                    "A2": 0.4,
                    "A3": 0.05,
                }
            assert vars(sbr.limits(function, situation, "night")) == {
                "A1": 0.1,
                "A2": 0.2,
                "A3": 0.05,
            }
        for function in ("education", "office", "assembly"):
            for period in ("day", "evening", "night"):
                limits = sbr.limits(function, situation, period)
                assert (limits.A1, limits.A2, limits.A3) == (0.15, 0.6, 0.07)
    assert sbr.periods == {"day": (7, 19), "evening": (19, 23), "night": (23, 7)}
    assert [sbr.hours(p) for p in ("day", "evening", "night")] == [12, 4, 8]
    assert (sbr.time_constant, sbr.cycle) == (TAU, 30.0)
    with pytest.raises(ValueError, match="sbr_situation must be one of new, existing"):
        sbr.limits("dwelling", "old", "day")
    with pytest.raises(ValueError, match="sbr_function must be one of dwelling, care"):
        sbr.limits("castle", "new", "day")
