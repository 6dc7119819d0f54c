"""KB_F, VdB and v_w against values computed here from the standards' definitions.

The expected values are closed forms of the analogue definitions (weighting magnitudes, the
steady state of the exponential running mean square, Parseval for an impulse), not outputs of
railvib; the check values of issue 14 must hold to 0.5 %.
"""

import math
import pickle

import numpy as np
import pytest
from scipy import integrate, signal

from railvib.analyses.assess import (
    KBFRunning,
    kb_f,
    kb_fmax,
    kb_weighting,
    v_w,
    v_w_max,
    vdb,
    vdb_max,
)

TAU = 0.125
F0 = 5.6


def _butter2(s, wc, high):
    d = s * s + math.sqrt(2.0) * wc * s + wc * wc
    return s * s / d if high else wc * wc / d


def h_kb_analog(f):
    """|H| of DIN 45669-1 KB with the building-range band limits, from the definition."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    band = _butter2(s, 2 * np.pi * 0.8, True) * _butter2(s, 2 * np.pi * 100.0, False)
    return np.abs(band / (1.0 - 1j * F0 / np.asarray(f, dtype=float)))


def w_m_acceleration(f):
    """|W_m| for acceleration from the ISO 8041 parameter form (general a-v transition)."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w1, w2 = 2 * np.pi * 10**-0.1, 2 * np.pi * 100.0
    w3 = w4 = 1.0 / 0.028
    q4 = 0.5
    band = _butter2(s, w1, True) * _butter2(s, w2, False)
    transition = (1 + s / w3) / (1 + s / (q4 * w4) + (s / w4) ** 2)
    return np.abs(band * transition)


def _steady(fs, seconds, settle):
    t = np.arange(int(seconds * fs)) / fs
    return t, t >= settle


@pytest.mark.parametrize("fs", [1024.0, 4096.0])
def test_16_hz_sine_gives_issue_check_values(fs):
    t, steady = _steady(fs, 12.0, 4.0)
    k = kb_f(1e-3 * np.sin(2 * np.pi * 16.0 * t), fs)[steady]
    rms = h_kb_analog(16.0) / math.sqrt(2.0)  # KB of a 1 mm/s amplitude sine
    ripple = rms * math.sqrt(1 + 1 / math.sqrt(1 + (2 * 2 * np.pi * 16.0 * TAU) ** 2))
    assert rms == pytest.approx(0.667, rel=5e-3)  # the issue's numbers from the definition
    assert ripple == pytest.approx(0.680, rel=5e-3)
    assert math.sqrt(np.mean(k**2)) == pytest.approx(rms, rel=5e-3)
    assert k.max() == pytest.approx(ripple, rel=5e-3)


def test_4_hz_sine_gives_0411():
    fs = 1024.0
    t, steady = _steady(fs, 12.0, 4.0)
    k = kb_f(1e-3 * np.sin(2 * np.pi * 4.0 * t), fs)[steady]
    rms = h_kb_analog(4.0) / math.sqrt(2.0)
    assert rms == pytest.approx(0.411, rel=5e-3)
    assert math.sqrt(np.mean(k**2)) == pytest.approx(rms, rel=5e-3)
    top = rms * math.sqrt(1 + 1 / math.sqrt(1 + (2 * 2 * np.pi * 4.0 * TAU) ** 2))
    assert k.max() == pytest.approx(top, rel=5e-3)


def test_1_mm_s_rms_sine_gives_919_vdb():
    fs = 1024.0
    t = np.arange(int(5 * fs)) / fs
    level = vdb(1e-3 * math.sqrt(2) * np.sin(2 * np.pi * 16.0 * t), fs)
    expected = 20 * math.log10(1e-3 / 2.54e-8)
    assert expected == pytest.approx(91.9, abs=0.05)
    assert level[int(1.5 * fs) :] == pytest.approx(expected, abs=0.01)
    assert vdb_max(1e-3 * math.sqrt(2) * np.sin(2 * np.pi * 16.0 * t), fs) == pytest.approx(
        expected, abs=0.01
    )


def test_vdb_window_is_one_second_trailing():
    fs = 1000.0
    v = np.zeros(5000)
    v[1000:1500] = 1e-3  # 0.5 s of 1 mm/s: mean square over 1 s = half
    level = vdb(v, fs)
    full = 20 * math.log10(1e-3 * math.sqrt(0.5) / 2.54e-8)
    assert level[1499:2000] == pytest.approx(full, abs=1e-9)  # the whole burst in the window
    assert level.max() == pytest.approx(full, abs=1e-9)
    assert level[2499:] == pytest.approx(0.0)  # the window (n - 999 ... n) has left the burst
    assert level[2498] > 0.0
    assert level[:1000] == pytest.approx(0.0)


def test_weighting_magnitude_matches_the_definition():
    f = np.array([1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 40.0, 80.0])
    for fs, tol_40, tol_80 in ((1024.0, 1.5e-3, 8e-3), (4096.0, 1e-4, 5e-4)):
        _, h = signal.sosfreqz(kb_weighting(fs), worN=f, fs=fs)
        error = np.abs(np.abs(h) / h_kb_analog(f) - 1.0)
        assert error[f <= 40].max() < tol_40
        assert error[-1] < tol_80


def _analog_kb_system():
    """The analogue KB chain (band limits and H_KB) as one transfer function, rad/s."""
    parts = [
        signal.butter(2, 2 * np.pi * 0.8, "highpass", analog=True),
        signal.butter(2, 2 * np.pi * 100.0, "lowpass", analog=True),
        signal.butter(1, 2 * np.pi * F0, "highpass", analog=True),
    ]
    num, den = np.array([1.0]), np.array([1.0])
    for b, a in parts:
        num, den = np.polymul(num, b), np.polymul(den, a)
    return signal.lti(num, den)


def test_impulse_response_and_parseval():
    """An impulse of area A: KB_F^2(t) = (1/tau) int exp(-(t-xi)/tau) (A g(xi))^2 dxi with g the
    analogue impulse response, and int KB_F^2 dt = int KB^2 dt = A^2 int |H|^2 df (Parseval)."""
    fs = 4096.0
    v = np.zeros(int(4 * fs))
    n0 = int(0.5 * fs)
    area = 1e-6  # m: 1 mm/s for 1 ms
    v[n0] = area * fs
    k = kb_f(v, fs)
    assert np.all(k[:n0] == 0.0)

    # analogue reference on a fine grid
    dt = 1 / (8 * fs)
    xi = np.arange(int(3.4 / dt)) * dt
    _, g = signal.impulse(_analog_kb_system(), T=xi)
    kb2 = (area * g / 1e-3) ** 2
    weighted = np.concatenate(
        [
            [0.0],
            np.cumsum(
                0.5
                * (kb2[1:] + kb2[:-1])
                * np.exp(xi[1:] / TAU)
                * (1 - np.exp(-dt / TAU))
                * TAU
                / dt
            ),
        ]
    )
    reference = np.sqrt(np.exp(-xi / TAU) * weighted * dt / TAU)
    t = (np.arange(v.size) - n0) / fs
    check = (t > 0.02) & (t < 3.3)
    expected = np.interp(t[check], xi, reference)
    assert k[check] == pytest.approx(expected, rel=1e-2)

    def h2(f):
        return h_kb_analog(f) ** 2 if f > 0 else 0.0

    energy = 2 * sum(
        integrate.quad(h2, a, b, limit=200)[0] for a, b in ((0, 1), (1, 100), (100, 2000))
    )
    energy += 2 * 100.0**4 / (3 * 2000.0**3)  # tail above 2 kHz: |H|^2 ~ (100/f)^4
    energy *= (area / 1e-3) ** 2
    # the bilinear warping lowers the digital energy near the 100 Hz corner: 0.4 % at 4096 Hz
    assert np.sum(k**2) / fs == pytest.approx(energy, rel=5e-3)


def test_silent_record_is_zero_and_finite():
    fs = 1024.0
    v = np.zeros(2048)
    assert np.all(kb_f(v, fs) == 0.0)
    assert np.all(v_w(v, fs) == 0.0)
    assert np.all(vdb(v, fs) == 0.0)  # the 0 VdB floor, not -inf
    assert kb_fmax(v, fs) == 0.0 and v_w_max(v, fs) == 0.0 and vdb_max(v, fs) == 0.0


@pytest.mark.parametrize("f", [2.0, 8.0, 16.0, 40.0])
def test_w_m_weighted_velocity_against_iso_8041_acceleration_weighting(f):
    """v_w of a sine = |W_m(f)| 2 pi f V / (2 pi f_4) / sqrt 2, f_4 = 1/(2 pi 0.028 s)."""
    fs = 2048.0
    t, steady = _steady(fs, 30.0, 15.0)
    amplitude = 1e-3
    w = v_w(amplitude * np.sin(2 * np.pi * f * t), fs)[steady]
    f4 = 1 / (2 * np.pi * 0.028)
    expected = w_m_acceleration(f) * (2 * np.pi * f * amplitude) / (2 * np.pi * f4) / math.sqrt(2)
    assert math.sqrt(np.mean(w**2)) == pytest.approx(expected, rel=5e-3)
    # slow time weighting: the ripple of a 1 s exponential mean square
    ripple = math.sqrt(1 + 1 / math.sqrt(1 + (2 * 2 * np.pi * f * 1.0) ** 2))
    assert w.max() == pytest.approx(expected * ripple, rel=5e-3)


def test_stacked_records_equal_single_ones():
    fs = 1024.0
    rng = np.random.default_rng(3)
    v = rng.normal(size=(3, 3000)) * 1e-4
    stacked = kb_f(v, fs)
    for i in range(3):
        assert stacked[i] == pytest.approx(kb_f(v[i], fs), rel=1e-12, abs=1e-15)
    assert kb_fmax(v, fs) == pytest.approx(stacked.max(axis=-1))


def test_running_equals_record_in_any_chunks():
    fs = 4096.0
    rng = np.random.default_rng(7)
    v = rng.normal(size=6000) * 2e-4
    reference = kb_f(v, fs)
    running = KBFRunning(fs)
    pieces, i = [], 0
    for size in rng.integers(1, 400, size=100):
        pieces.append(running.update(v[i : i + size]))
        i += size
        if i >= v.size:
            break
    pieces.append(running.update(v[i:]))
    out = np.concatenate(pieces)
    assert out == pytest.approx(reference, rel=1e-10, abs=1e-14)
    assert running.maximum == pytest.approx(reference.max(), rel=1e-12)
    assert running.value == pytest.approx(reference[-1], rel=1e-10)
    one_by_one = KBFRunning(fs)
    singles = np.array([one_by_one.step(float(x)) for x in v[:500]])
    assert singles == pytest.approx(reference[:500], rel=1e-10, abs=1e-14)
    assert one_by_one.update(v[500:510]) == pytest.approx(reference[500:510], rel=1e-10)


def test_running_state_snapshot_and_reset():
    fs = 1024.0
    rng = np.random.default_rng(1)
    v = rng.normal(size=2000) * 1e-4
    a = KBFRunning(fs)
    a.update(v[:700])
    snapshot = a.state
    assert snapshot.shape == (KBFRunning.STATE_SIZE,)
    copy = pickle.loads(pickle.dumps(a))  # an FMU may serialise the whole object
    rest = a.update(v[700:])
    assert copy.update(v[700:]) == pytest.approx(rest, rel=1e-12)
    b = KBFRunning(fs)
    b.state = snapshot
    assert b.update(v[700:]) == pytest.approx(rest, rel=1e-12)
    a.reset()
    assert a.maximum == 0.0 and a.value == 0.0
    assert a.update(v) == pytest.approx(kb_f(v, fs), rel=1e-10, abs=1e-14)
    assert a.update([]).size == 0


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: kb_f(np.zeros(10), 100.0), r"sampling_rate must lie in \[500, 100000\] Hz"),
        (lambda: vdb([0.0, np.nan], 1024.0), "velocity must be finite"),
        (lambda: KBFRunning(1e6), "sampling_rate must lie in"),
        (lambda: KBFRunning(1024.0).update(np.zeros((2, 2))), "scalar or 1-D"),
        (lambda: setattr(KBFRunning(1024.0), "state", np.zeros(3)), r"shape \(8,\)"),
        (lambda: KBFRunning(1024.0).step(math.nan), "sample must be finite"),
        (lambda: KBFRunning(1024.0).step("1"), "sample must be a real number"),
    ],
)
def test_bad_input_names_value_and_range(call, message):
    with pytest.raises(ValueError, match=message):
        call()
