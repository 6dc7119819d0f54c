"""BS 6472-1:2008: W_b, VDV, eVDV and the ranges of adverse comment, from their definitions.

The W_b magnitudes are ISO 8041-1:2017 Annex B Table B.1's design-goal factors (four significant
figures, at the true one-third-octave centres 10^(n/10) Hz; as transcribed in the public
jmrplens/phonometry test data) and ISO 8041's factor at the reference frequency 100 rad/s
(0.8126, ZETLAB's weighting-filter table); the analogue weighting below is written here from
the ISO 8041 parameters, not taken from railvib. VDV closed forms: a sinusoid a sin(2 pi f t)
over t seconds has integral a_w^4 dt = (3 t / 8) (a |W_b(f)|)^4.
"""

import math

import numpy as np
import pytest
from scipy import signal

import railvib
from railvib.analyses.assess import (
    a_w,
    evdv,
    load_criteria,
    vdv,
    vdv_period,
    wb_response,
    wb_weighting,
)

#: ISO 8041-1:2017 Table B.1, W_b: band number n (centre 10^(n/10) Hz) -> factor.
TABLE_B1 = {
    -10: 0.02494, -9: 0.03941, -8: 0.06198, -7: 0.09645, -6: 0.1464, -5: 0.2113, -4: 0.28,
    -3: 0.3347, -2: 0.3666, -1: 0.3808, 0: 0.3853, 1: 0.3864, 2: 0.3916, 3: 0.4168, 4: 0.496,
    5: 0.6653, 6: 0.885, 7: 1.026, 8: 1.054, 9: 1.026, 10: 0.9745, 11: 0.9042, 12: 0.8144,
    13: 0.7088, 14: 0.5973, 15: 0.4906, 16: 0.395, 17: 0.3118, 18: 0.2389, 19: 0.1734,
    20: 0.1154, 21: 0.06929, 22: 0.03818, 23: 0.01999, 24: 0.0102, 25: 0.005154, 26: 0.002591,
}  # fmt: skip


def w_b_analog(f):
    """W_b from the ISO 8041 parameter table (f1 0.4, f2 100, f3 = f4 16, Q4 0.55, f5 2.5,
    Q5 0.9, f6 4, Q6 0.95, K 1.024), written out here."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w = 2 * np.pi * np.array([0.4, 100.0, 16.0, 16.0, 2.5, 4.0])
    w1, w2, w3, w4, w5, w6 = w
    q = 1 / math.sqrt(2)
    band = s**2 / (s**2 + w1 / q * s + w1**2) * w2**2 / (s**2 + w2 / q * s + w2**2)
    transition = (1 + s / w3) / (1 + s / (0.55 * w4) + (s / w4) ** 2)
    step = (1 + s / (0.9 * w5) + (s / w5) ** 2) / (1 + s / (0.95 * w6) + (s / w6) ** 2)
    return 1.024 * band * transition * step * (w5 / w6) ** 2


def test_w_b_magnitude_at_its_defining_frequencies_matches_iso_8041_table_b1():
    bands = np.array(sorted(TABLE_B1))
    f = 10.0 ** (bands / 10.0)
    printed = np.array([TABLE_B1[n] for n in bands])
    half_unit = 0.5 * 10.0 ** (np.floor(np.log10(printed)) - 3)  # of the 4th figure
    for magnitude in (np.abs(w_b_analog(f)), np.abs(wb_response(f))):
        assert np.all(np.abs(magnitude - printed) <= half_unit * 1.02), magnitude - printed
    assert abs(wb_response(100 / (2 * np.pi))) == pytest.approx(0.8126, abs=5e-5)


@pytest.mark.parametrize("fs, to_40, to_80", [(1024.0, 3e-3, 1.3e-2), (4096.0, 2e-4, 8e-4)])
def test_digital_w_b_follows_the_analogue_one(fs, to_40, to_80):
    f = np.geomspace(0.5, 80.0, 300)
    _, h = signal.sosfreqz(wb_weighting(fs), worN=f, fs=fs)
    error = np.abs(np.abs(h) / np.abs(w_b_analog(f)) - 1.0)
    assert error[f <= 40.0].max() < to_40 and error.max() < to_80


@pytest.mark.parametrize("f", [2.0, 4.0, 8.0, 16.0, 31.5, 63.0])
def test_vdv_of_a_sinusoid(f):
    """(integral a_w^4 dt)^(1/4) = (3 t / 8)^(1/4) a |W_b(f)| once the filter has settled."""
    fs, seconds, a = 4096.0, 60.0, 0.05
    t = np.arange(int(seconds * fs)) / fs
    expected = (3 * seconds / 8) ** 0.25 * a * abs(w_b_analog(f))
    assert vdv(a * np.sin(2 * np.pi * f * t), fs) == pytest.approx(expected, rel=1e-3)


def test_vdv_of_n_passages_is_n_to_the_quarter_times_one():
    """A record of N equal passages (silence between) has N^(1/4) times one passage's VDV, and
    the period VDV of N equal passages says the same."""
    fs = 1024.0
    t = np.arange(int(4 * fs)) / fs
    one = 0.02 * np.sin(2 * np.pi * 8 * t) * np.sin(np.pi * t / 4) ** 2  # a 4 s burst
    gap = np.zeros(int(6 * fs))  # a_w rings out within the gap
    for n in (1, 3, 10):
        record = np.concatenate([np.concatenate([one, gap])] * n)
        assert vdv(record, fs) == pytest.approx(n**0.25 * vdv(np.concatenate([one, gap]), fs))
        assert vdv_period([0.3, 0.3, 0.3], n) == pytest.approx(n**0.25 * 0.3, rel=1e-14)
    assert vdv_period([0.1, 0.2], 2) == pytest.approx((0.1**4 + 0.2**4) ** 0.25, rel=1e-14)
    assert vdv_period([0.1, 0.2], 0) == 0.0


def test_evdv_is_the_standards_estimate():
    assert evdv(0.01, 16 * 3600.0) == pytest.approx(1.4 * 0.01 * (16 * 3600.0) ** 0.25)
    fs = 1024.0
    t = np.arange(int(20 * fs)) / fs
    a = 0.05 * np.sin(2 * np.pi * 8 * t)
    rms = float(np.sqrt(np.mean(a_w(a, fs)[int(5 * fs) :] ** 2)))
    assert rms == pytest.approx(0.05 * abs(w_b_analog(8.0)) / math.sqrt(2), rel=1e-3)
    with pytest.raises(ValueError, match="duration must lie in"):
        evdv(0.01, 0.0)


def test_ranges_and_their_edges():
    bs = load_criteria("bs6472_1")
    day = bs.building_ranges("residential", "day")
    night = bs.building_ranges("residential", "night")
    assert day == ((0.2, 0.4), (0.4, 0.8), (0.8, 1.6))
    assert night == tuple((a / 2, b / 2) for a, b in day)  # night: half the day's
    assert bs.building_ranges("office", "day") == tuple((2 * a, 2 * b) for a, b in day)
    assert bs.building_ranges("workshop", "day") == tuple((4 * a, 4 * b) for a, b in day)
    assert bs.building_ranges("office", "night") is None  # the standard gives none
    edges = [
        (0.0, "adverse comment not expected"),
        (0.2, "adverse comment not expected"),
        (0.2000001, "low probability of adverse comment"),
        (0.4, "low probability of adverse comment"),
        (0.4000001, "adverse comment possible"),
        (0.8, "adverse comment possible"),
        (1.6, "adverse comment probable"),
        (1.6000001, "adverse comment very likely"),
    ]
    for value, words in edges:
        assert bs.category(value, day) == words, value
    assert bs.hours("day") == 16 and bs.hours("night") == 8
    assert bs.periods == {"day": (7, 23), "night": (23, 7)}
    with pytest.raises(ValueError, match="bs6472_building must be one of residential"):
        bs.building_ranges("castle", "day")


def test_a_passages_vdv_is_complete_within_its_window():
    """The W_b filter's ringing after a passage's window is negligible: ten more seconds of
    silence leave its VDV unchanged (to 1e-9)."""
    s = railvib.passage_signal(scenario="standard", speed=160 / 3.6, distance=10.0, seed=2)
    a, fs = np.asarray(s.acceleration), s.sampling_rate
    longer = np.concatenate([a, np.zeros(int(10 * fs))])
    assert vdv(longer, fs) == pytest.approx(vdv(a, fs), rel=1e-9)
    assert vdv(a, fs) > 0.05  # a passage that counts (m/s^1.75)
