"""Tests of railvib.physics.irregularity: the site-W irregularity spectra of formula 26."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railvib.physics.bands import band_centres, band_edges, nominal_centres
from railvib.physics.irregularity import (
    IrregularityBands,
    IrregularitySpectra,
    sleeper_passage_irregularity,
    stiffness_variation,
    support_irregularity,
    unevenness,
)

KMH = 1.0 / 3.6
CENTRES = band_centres()


def test_values_at_the_reference_wavelength():
    speed = 100.0 * KMH
    f1 = speed / 1.2  # λ = λ_1
    assert support_irregularity(f1, speed) == pytest.approx(0.02e-3, rel=1e-14)
    assert unevenness(f1, speed) == pytest.approx(0.01e-3, rel=1e-14)
    assert support_irregularity(2.0, 3.0, amplitude=1e-3, reference_wavelength=1.5) == (
        pytest.approx(1e-3)
    )


def test_wavelength_scaling_laws():
    speed = 80.0 * KMH
    s_s, s_w = support_irregularity(CENTRES, speed), unevenness(CENTRES, speed)
    np.testing.assert_allclose(support_irregularity(CENTRES, 2.0 * speed), 4.0 * s_s, rtol=1e-14)
    np.testing.assert_allclose(unevenness(CENTRES, 2.0 * speed), 2.0 * s_w, rtol=1e-14)
    # In frequency: s_S ~ f⁻², s_W ~ f⁻¹ (one decade = factor 100 and 10).
    np.testing.assert_allclose(s_s[:-10] / s_s[10:], 100.0, rtol=1e-12)
    np.testing.assert_allclose(s_w[:-10] / s_w[10:], 10.0, rtol=1e-12)
    # Explicitly against λ = v_T / f.
    wavelength = speed / CENTRES
    np.testing.assert_allclose(s_s, 0.02e-3 * (wavelength / 1.2) ** 2, rtol=1e-14)
    np.testing.assert_allclose(s_w, 0.01e-3 * (wavelength / 1.2), rtol=1e-14)


def test_support_dominates_at_long_wavelengths_and_unevenness_at_short():
    speed = 100.0 * KMH
    s_s, s_w = support_irregularity(CENTRES, speed), unevenness(CENTRES, speed)
    crossover = speed / (0.5 * 1.2)  # s_S = s_W where λ/λ_1 = 1/2
    assert np.all(s_s[CENTRES < crossover] > s_w[CENTRES < crossover])
    assert np.all(s_s[CENTRES > crossover] < s_w[CENTRES > crossover])


def test_stiffness_variation_is_constant():
    np.testing.assert_array_equal(stiffness_variation(CENTRES), np.full(25, 0.2))
    assert stiffness_variation(10.0, relative_amplitude=0.5) == 0.5
    assert stiffness_variation([[1.0, 2.0]]).shape == (1, 2)


@pytest.mark.parametrize(
    ("speed_kmh", "nominal_band", "passing_hz"),
    [(63.0, 31.5, 29.17), (80.0, 40.0, 37.04), (100.0, 50.0, 46.30), (125.0, 63.0, 57.87),
     (160.0, 80.0, 74.07)],
)  # fmt: skip
def test_sleeper_passage_falls_into_the_band_of_v_over_d(speed_kmh, nominal_band, passing_hz):
    speed = speed_kmh * KMH
    assert speed / 0.6 == pytest.approx(passing_hz, abs=0.01)
    s_d = sleeper_passage_irregularity(CENTRES, speed)
    assert np.count_nonzero(s_d) == 1
    k = int(np.flatnonzero(s_d)[0])
    assert nominal_centres()[k] == nominal_band
    assert s_d[k] == pytest.approx(0.012e-3)
    lower, upper = band_edges()
    assert lower[k] <= speed / 0.6 < upper[k]
    # Nominal band labels give the same placement as exact centres.
    np.testing.assert_array_equal(sleeper_passage_irregularity(nominal_centres(), speed), s_d)


def test_sleeper_passage_options():
    # 63 km/h, the paper's "increase at 32 Hz"; a 0.65 m spacing moves it to the 25 Hz band.
    speed = 63.0 * KMH
    s_d = sleeper_passage_irregularity(CENTRES, speed, sleeper_spacing=0.65, amplitude=2e-5)
    assert nominal_centres()[s_d > 0].tolist() == [25.0]
    assert s_d.max() == 2e-5
    # A passing frequency outside the given bands gives zero everywhere.
    assert np.all(sleeper_passage_irregularity(CENTRES[:5], speed) == 0.0)
    assert np.all(sleeper_passage_irregularity(CENTRES, speed, amplitude=0.0) == 0.0)


def test_dataclass_defaults_and_bands():
    spectra = IrregularitySpectra()
    assert spectra.support_amplitude == 0.02e-3
    assert spectra.unevenness_amplitude == 0.01e-3
    assert spectra.reference_wavelength == 1.2
    assert spectra.stiffness_variation == 0.2
    assert spectra.sleeper_spacing == 0.6
    assert spectra.sleeper_amplitude == 0.012e-3
    speed = 160.0 * KMH
    result = spectra.bands(CENTRES, speed)
    assert isinstance(result, IrregularityBands)
    np.testing.assert_array_equal(result.frequency, CENTRES)
    assert result.speed == speed
    np.testing.assert_allclose(result.wavelength, speed / CENTRES)
    np.testing.assert_array_equal(result.support, support_irregularity(CENTRES, speed))
    np.testing.assert_array_equal(result.unevenness, unevenness(CENTRES, speed))
    np.testing.assert_array_equal(result.stiffness, stiffness_variation(CENTRES))
    np.testing.assert_array_equal(result.sleeper, sleeper_passage_irregularity(CENTRES, speed))
    assert set(result.as_dict()) == {"support", "unevenness", "stiffness", "sleeper"}
    with pytest.raises(ValueError):
        result.support[0] = 1.0  # read-only
    with pytest.raises(dataclasses.FrozenInstanceError):
        spectra.support_amplitude = 1.0  # type: ignore[misc]


def test_dataclass_parameters_reach_the_bands():
    spectra = IrregularitySpectra(
        support_amplitude=1e-4,
        unevenness_amplitude=2e-5,
        reference_wavelength=2.0,
        stiffness_variation=0.5,
        sleeper_spacing=0.65,
        sleeper_amplitude=3e-5,
    )
    speed = 20.0
    result = spectra.bands([10.0, 31.5], speed)
    np.testing.assert_allclose(result.support, 1e-4 * (speed / np.array([10.0, 31.5]) / 2.0) ** 2)
    np.testing.assert_allclose(result.unevenness, 2e-5 * (speed / np.array([10.0, 31.5]) / 2.0))
    np.testing.assert_array_equal(result.stiffness, [0.5, 0.5])
    np.testing.assert_array_equal(result.sleeper, [0.0, 3e-5])  # 20 / 0.65 = 30.8 Hz
    with pytest.raises(TypeError):
        IrregularitySpectra(1e-4)  # type: ignore[misc]  # keyword-only


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"support_amplitude": -1e-5}, "support_amplitude must lie in"),
        ({"unevenness_amplitude": np.nan}, "unevenness_amplitude must be a real number"),
        ({"reference_wavelength": 0.0}, "reference_wavelength must lie in"),
        ({"stiffness_variation": 1.0}, r"stiffness_variation must lie in \[0, 1\)"),
        ({"stiffness_variation": -0.1}, "stiffness_variation must lie in"),
        ({"sleeper_spacing": -0.6}, "sleeper_spacing must lie in"),
        ({"sleeper_amplitude": "0.01"}, "sleeper_amplitude must be a real number"),
        ({"sleeper_amplitude": np.inf}, "sleeper_amplitude must lie in"),
    ],
)
def test_dataclass_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        IrregularitySpectra(**kwargs)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: support_irregularity(0.0, 20.0), r"f must lie in \(0, inf\) Hz"),
        (lambda: support_irregularity([1.0, np.nan], 20.0), "f must be finite"),
        (lambda: support_irregularity(10.0, 0.0), "speed must lie in"),
        (lambda: support_irregularity(10.0, 20.0, amplitude=-1.0), "amplitude must lie in"),
        (lambda: unevenness(10.0, -20.0), "speed must lie in"),
        (lambda: unevenness(10.0, 20.0, reference_wavelength=0.0), "reference_wavelength must"),
        (lambda: stiffness_variation(-1.0), "f must lie in"),
        (lambda: stiffness_variation(1.0, relative_amplitude=2.0), "relative_amplitude must lie"),
        (lambda: sleeper_passage_irregularity(10.0, 20.0, sleeper_spacing=0.0), "sleeper_spacing"),
        (lambda: sleeper_passage_irregularity(10.0, True), "speed must be a real number"),
        (lambda: sleeper_passage_irregularity([], 20.0), "f must not be empty"),
        (lambda: IrregularitySpectra().bands([0.0], 20.0), "f_centres must lie in"),
        (lambda: IrregularitySpectra().bands([10.0], np.inf), "speed must lie in"),
        (lambda: support_irregularity(1e-300, 1e10), "f must keep the wavelength ratio"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()
