"""What the paper states about the track and the vehicle–track interaction (§4.1, §4.2).

Each test checks the model against a sentence of the paper (or the reading notes' list of
results); where the faithful model differs, the test asserts what the model gives and the
docstring says why (see also docs/theory/modelling.md, "Modelling choices").
"""

import numpy as np
import pytest

import railvib
from railvib.physics.soil import HalfSpace

SPEED = 160 / 3.6
PADS = (10e6, 20e6, 40e6, 80e6, 160e6)


@pytest.fixture(scope="module")
def soil():
    return HalfSpace(shear_wave_velocity=200.0)


def half_value_frequency(f, values):
    """First frequency where |values| falls below half its low-frequency value."""
    magnitude = np.abs(values) / np.abs(values[0])
    index = np.argmax(magnitude < 0.5)
    assert magnitude[index] < 0.5, "no cut-off in the frequency range"
    return np.interp(0.5, magnitude[index::-1][:2], f[index::-1][:2])


F = np.linspace(0.5, 60.0, 240)


def test_support_filter_passes_low_and_cuts_high_frequencies(soil):
    """§4.2: s_R/s_S = 1 at low frequency, strongly reduced above about 12 Hz at 160 km/h.

    The model's cut-off of the standard ballast track on the continuous 200 m/s soil lies
    higher than the paper's 12–13 Hz (the continuous strip is stiff at wavelengths of a few
    metres; reading notes, "traps"): the test accepts 10–25 Hz and requires the strong
    fourth-order roll-off.
    """
    h = railvib.support_filter(railvib.ballast_track(), soil, F, SPEED)
    assert abs(h[0]) == pytest.approx(1.0, abs=0.02)
    f_half = half_value_frequency(F, h)
    assert 10.0 < f_half < 25.0
    assert abs(np.interp(2 * f_half, F, np.abs(h))) < 0.12


def test_winkler_cut_off_against_formula_18(soil):
    """Formulas 17–18: on a Winkler support the static track is one beam on the pads, ballast
    and soil springs in series, so H_sT = 1/(1 + (ω/ω_0)⁴) with ω_0 = v_T (k_series/EI)^¼."""
    track = railvib.ballast_track()
    winkler = railvib.physics.support.track_support(
        soil, width=track.width, bending_stiffness=track.bending_stiffness, kind="winkler"
    )
    series = 1.0 / (1.0 / winkler.stiffness + 1.0 / track.static_coupling_stiffness)
    f0 = SPEED * (series / track.bending_stiffness) ** 0.25 / (2 * np.pi)
    f = np.array([0.5 * f0, f0, 2 * f0])
    expected = 1.0 / (1.0 + (f / f0) ** 4)
    np.testing.assert_allclose(railvib.support_filter(track, winkler, f, SPEED), expected)
    assert 12.0 < f0 < 25.0  # the paper uses 13 Hz; the fitted Winkler soil gives more


def test_soft_sleeper_pads_lower_the_cut_off(soil):
    """§4.2: tracks with soft sleeper pads have lower cut-off frequencies (down to 8 Hz)."""
    cut_offs = [
        half_value_frequency(
            F,
            railvib.support_filter(railvib.ballast_track(sleeper_pad_stiffness=k), soil, F, SPEED),
        )
        for k in PADS
    ]
    plain = half_value_frequency(F, railvib.support_filter(railvib.ballast_track(), soil, F, SPEED))
    assert np.all(np.diff(cut_offs) > 0)  # softer pad, lower cut-off
    assert cut_offs[-1] < plain
    assert cut_offs[0] < 0.75 * plain


def test_stiffness_transfer_cut_off_and_low_frequency_level(soil):
    """§4.2: H_kT cuts off somewhat higher than H_sT, between about 12 and 20 Hz; its
    low-frequency value depends on the track and is smaller for softer sleeper pads.

    Holds with the Winkler support of formula 15 (railvib's default for H_kT): 10–23 Hz over
    the pads, above the H_sT cut-off of each track.
    """
    vehicle = railvib.Vehicle()
    low = []
    for k in (*PADS, None):
        track = railvib.ballast_track(sleeper_pad_stiffness=k)
        h_kt = railvib.stiffness_transfer(vehicle, track, soil, F, SPEED)
        f_kt = half_value_frequency(F, h_kt)
        assert 9.0 < f_kt < 25.0, (k, f_kt)
        assert f_kt > half_value_frequency(F, railvib.support_filter(track, soil, F, SPEED))
        low.append(abs(h_kt[0]))
    assert np.all(np.diff(low) > 0)  # softer pads, smaller effective irregularity


def test_stiffness_transfer_on_continuous_soil_is_dominated_by_long_waves(soil):
    """The documented reason for the Winkler default of H_kT: on the continuous strip the static
    support vanishes at long wavelengths, H_kT(0) grows several-fold and cuts off below H_sT."""
    vehicle = railvib.Vehicle()
    track = railvib.ballast_track()
    winkler = railvib.stiffness_transfer(vehicle, track, soil, F, SPEED)
    continuous = railvib.stiffness_transfer(vehicle, track, soil, F, SPEED, support="continuous")
    assert abs(continuous[0]) > 3 * abs(winkler[0])
    assert half_value_frequency(F, continuous) < half_value_frequency(
        F, railvib.support_filter(track, soil, F, SPEED)
    )


def test_force_transfer_grows_like_mass_times_frequency_squared(soil):
    """§4.1: F_S/s ∝ m_W f² up to about 64 Hz for the standard ballast track.

    Checked against the wheelset's inertia m_W ω² (the limit of a rigid track): within 50 % up
    to 64 Hz for 1000–3000 kg (within 15 % up to 16 Hz), and the ratio of 3000 to 1000 kg stays
    within 25 % of the mass ratio up to 64 Hz; the vehicle–track resonances lie at 100–150 Hz.
    """
    track = railvib.ballast_track()
    f = np.linspace(2.0, 64.0, 63)
    omega = 2 * np.pi * f
    for mass in (1000.0, 1500.0, 2000.0, 3000.0):
        transfer = railvib.force_transfer(railvib.Vehicle(wheelset_mass=mass), track, soil, f)
        ratio = np.abs(transfer) / (mass * omega**2)
        assert np.all(np.abs(ratio - 1.0) < 0.5), mass
        assert np.all(np.abs(ratio[f <= 16.0] - 1.0) < 0.15), mass
    light = railvib.force_transfer(railvib.Vehicle(wheelset_mass=1000.0), track, soil, f)
    heavy = railvib.force_transfer(railvib.Vehicle(wheelset_mass=3000.0), track, soil, f)
    assert np.all(np.abs(np.abs(heavy / light) / 3.0 - 1.0) < 0.25)


def test_track_force_transfer_is_near_one_in_the_mid_frequencies(soil):
    """§3.2: for the standard ballast track H_T ≈ 1 in 8–30 Hz."""
    h_t = railvib.track_force_transfer(railvib.ballast_track(), soil, np.linspace(8, 30, 23))
    assert np.all(np.abs(np.abs(h_t) - 1.0) < 0.35)


def test_soft_sleeper_pads_resonate_and_isolate(soil):
    """§4.1: soft sleeper pads give resonances between 16 and 64 Hz and reduce the force
    above them to less than one tenth of the standard track's.

    The model: every pad has its force maximum in 16–64 Hz (about 19, 24, 34, 44, 56 Hz for
    10 … 160 MN/m). "Less than one tenth" holds above three times the resonance frequency for
    the soft pads of 10 and 20 MN/m, not for 40 MN/m and stiffer (reading notes: the sentence
    holds in part).
    """
    vehicle = railvib.Vehicle()
    f = np.geomspace(8.0, 250.0, 300)
    plain = np.abs(railvib.force_transfer(vehicle, railvib.ballast_track(), soil, f))
    holds = []
    resonances = []
    for k in PADS:
        padded = np.abs(
            railvib.force_transfer(vehicle, railvib.ballast_track(sleeper_pad_stiffness=k), soil, f)
        )
        amplification = padded / plain
        f_res = f[np.argmax(amplification)]
        assert 16.0 <= f_res <= 64.0, (k, f_res)
        resonances.append(f_res)
        above = f >= 3.0 * f_res
        holds.append(bool(np.all(amplification[above] < 0.1)))
    assert np.all(np.diff(resonances) > 0)
    assert holds == [True, True, False, False, False]
