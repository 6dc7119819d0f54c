"""Tests of railvib.physics.bands: IEC bands, the formula-23 normalisation, Parseval, band
averages."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import erf

from railvib.physics import bands
from railvib.physics.bands import (
    band_centres,
    band_edges,
    band_energies,
    band_mean_square,
    band_number,
    band_rms_average,
    band_values,
    band_values_from_signal,
    band_widths,
    energy_sum,
    fourier_transform,
    nominal_centres,
)

NOMINAL_1_TO_250 = [
    1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8,
    10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80,
    100, 125, 160, 200, 250,
]  # fmt: skip


# ------------------------------------------------------------------------------------------
# Bands
# ------------------------------------------------------------------------------------------


def test_default_centres_are_the_25_iec_base10_bands():
    centres = band_centres()
    n = np.arange(-30, -5)
    assert centres.shape == (25,)
    np.testing.assert_allclose(centres, 1000.0 * 10.0 ** (n / 10.0), rtol=1e-14)
    assert centres[0] == 1.0
    assert centres[20] == pytest.approx(100.0, rel=1e-14)
    assert centres[-1] == pytest.approx(251.18864315, rel=1e-9)
    assert centres[1] == pytest.approx(1.2589254, rel=1e-7)


def test_nominal_table():
    assert nominal_centres().tolist() == NOMINAL_1_TO_250
    # Nominal labels lie within 2 % of the exact values (IEC rounding to preferred numbers).
    np.testing.assert_allclose(nominal_centres(), band_centres(), rtol=0.02)


def test_selection_by_nominal_frequency():
    assert nominal_centres(31.5, 63.0).tolist() == [31.5, 40, 50, 63]
    assert nominal_centres(31.6, 63.0).tolist() == [40, 50, 63]  # 31.5 is the label, not 31.62
    assert nominal_centres(0.5, 0.8).tolist() == [0.5, 0.63, 0.8]
    assert nominal_centres(1000.0, 2500.0).tolist() == [1000, 1250, 1600, 2000, 2500]
    assert band_centres(8.0, 8.0).tolist() == pytest.approx([7.9432823])
    np.testing.assert_allclose(band_centres(10.0, 100.0), 10.0 ** (np.arange(10, 21) / 10.0))


def test_edges_follow_iec_and_adjacent_bands_share_them():
    lower, upper = band_edges()
    centres = band_centres()
    np.testing.assert_allclose(lower, centres * 10.0 ** (-1.0 / 20.0), rtol=1e-14)
    np.testing.assert_allclose(upper, centres * 10.0 ** (1.0 / 20.0), rtol=1e-14)
    assert np.array_equal(upper[:-1], lower[1:])  # bit-identical shared edges
    np.testing.assert_allclose(np.sqrt(lower * upper), centres, rtol=1e-14)
    assert lower[0] == pytest.approx(0.891251, rel=1e-6)
    assert upper[-1] == pytest.approx(281.8383, rel=1e-7)


def test_bandwidth_is_about_0_23_of_the_centre():
    ratio = band_widths() / band_centres()
    np.testing.assert_allclose(ratio, 10.0**0.05 - 10.0**-0.05, rtol=1e-12)
    np.testing.assert_allclose(ratio, 0.2308, atol=1e-4)  # base-10; base-2 would be 0.2316
    assert abs(ratio[0] - 0.23) < 0.005  # the paper's df_T = 0.23 f


def test_band_number_of_centres_and_edges():
    n = np.arange(-30, -5)
    assert np.array_equal(band_number(band_centres()), n)
    assert np.array_equal(band_number(nominal_centres()), n)
    lower, upper = band_edges()
    assert np.array_equal(band_number(lower * (1 + 1e-12)), n)
    assert np.array_equal(band_number(upper * (1 - 1e-12)), n)


def test_bad_band_ranges_raise():
    with pytest.raises(ValueError, match="f_min"):
        band_centres(-1.0, 250.0)
    with pytest.raises(ValueError, match="f_max"):
        band_centres(10.0, 5.0)
    with pytest.raises(ValueError, match="f_max"):
        band_centres(1.0, np.inf)
    with pytest.raises(ValueError, match="f_min"):
        band_edges(np.nan, 10.0)
    with pytest.raises(ValueError, match="f_min, f_max"):
        band_centres(1.3, 1.5)  # no nominal frequency between 1.25 and 1.6
    with pytest.raises(ValueError, match="f must lie in"):
        band_number([10.0, 0.0])


# ------------------------------------------------------------------------------------------
# Band energies and values
# ------------------------------------------------------------------------------------------


def gaussian_pulse(t, sigma, f0):
    """Gaussian-modulated cosine, v(t) = exp(−t²/(2σ²)) cos(2π f0 t)."""
    return np.exp(-0.5 * (t / sigma) ** 2) * np.cos(2.0 * np.pi * f0 * t)


def gaussian_pulse_spectrum(f, sigma, f0):
    """Its Fourier transform, real: (σ√(2π)/2)(g(f − f0) + g(f + f0)), g(x) = exp(−2π²σ²x²)."""
    g = lambda x: np.exp(-2.0 * (np.pi * sigma * x) ** 2)  # noqa: E731
    return 0.5 * sigma * np.sqrt(2.0 * np.pi) * (g(f - f0) + g(f + f0))


def gaussian_pulse_band_energies(sigma, f0, lower, upper):
    """Closed form of E_b = 2 ∫ |V|² df over [lower, upper] for the Gaussian pulse."""
    a = (
        4.0 * (np.pi * sigma) ** 2
    )  # |V|² = (πσ²/2)(e^{−a(f−f0)²} + 2e^{−a(f²+f0²)} + e^{−a(f+f0)²})

    def gauss_integral(centre):
        root = np.sqrt(a)
        return (
            0.5 * np.sqrt(np.pi / a) * (erf(root * (upper - centre)) - erf(root * (lower - centre)))
        )

    total = (
        gauss_integral(f0) + 2.0 * np.exp(-a * f0**2) * gauss_integral(0.0) + gauss_integral(-f0)
    )
    return 2.0 * 0.5 * np.pi * sigma**2 * total


def test_parseval_for_a_random_band_limited_signal():
    rng = np.random.default_rng(20220131)
    fs, n = 1024.0, 16384  # 16 s, df = 1/16 Hz
    f = np.fft.rfftfreq(n, 1.0 / fs)
    coefficients = rng.normal(size=f.size) + 1j * rng.normal(size=f.size)
    # 0.9–280 Hz, with the last zero sample at least one step inside the outer band edges (the
    # linear interpolant spreads a sample's energy over its two neighbouring cells).
    coefficients[(f < 0.96) | (f > 280.0)] = 0.0
    signal = np.fft.irfft(coefficients, n=n)
    energy_time = np.sum(signal**2) / fs
    values = band_values_from_signal(signal, fs)
    energy_bands = np.sum(values**2) * bands.REFERENCE_TIME
    assert energy_bands == pytest.approx(energy_time, rel=1e-3)
    assert energy_bands == pytest.approx(energy_time, rel=1e-10)  # exact up to rounding
    # The same from the energies of |V|².
    grid, spectrum = fourier_transform(signal, fs)
    assert np.sum(band_energies(grid, np.abs(spectrum) ** 2)) == pytest.approx(
        energy_time, rel=1e-10
    )


def test_fft_band_energies_match_the_analytic_pulse():
    sigma, f0, fs = 0.05, 20.0, 1000.0
    t = np.arange(-1000, 1000) / fs  # ±1 s, the pulse has decayed to e^{-200}
    signal = gaussian_pulse(t, sigma, f0)
    lower, upper = band_edges()
    exact = gaussian_pulse_band_energies(sigma, f0, lower, upper)
    assert np.sum(exact) == pytest.approx(np.sum(signal**2) / fs, rel=1e-9)  # Parseval, analytic

    grid, spectrum = fourier_transform(signal, fs, n_fft=32000)  # df = 1/32 Hz
    from_fft = band_energies(grid, np.abs(spectrum) ** 2)
    significant = exact > 1e-6 * exact.max()
    assert significant.sum() >= 5
    np.testing.assert_allclose(from_fft[significant], exact[significant], rtol=1e-3)
    np.testing.assert_allclose(from_fft, exact, atol=1e-4 * exact.max())  # grid error ~ df²

    # The analytic transform sampled on a fine grid gives the same bands.
    fine = np.linspace(0.0, 300.0, 60001)
    from_analytic = band_energies(fine, gaussian_pulse_spectrum(fine, sigma, f0) ** 2)
    np.testing.assert_allclose(from_analytic[significant], exact[significant], rtol=2e-5)


def test_band_values_relate_to_energies_and_reference_time():
    sigma, f0 = 0.05, 40.0
    f = np.linspace(0.0, 300.0, 30001)
    spectrum = gaussian_pulse_spectrum(f, sigma, f0)
    energies = band_energies(f, spectrum**2)
    np.testing.assert_allclose(band_values(f, spectrum), np.sqrt(energies / 2.0), rtol=1e-12)
    np.testing.assert_allclose(
        band_values(f, spectrum, reference_time=8.0), np.sqrt(energies / 8.0), rtol=1e-12
    )
    # A phase does not change a band value.
    phase = np.exp(-2j * np.pi * f * 0.37)
    np.testing.assert_allclose(band_values(f, spectrum * phase), band_values(f, spectrum))


def test_formula_23_with_spectral_lines_gives_the_same_band_value():
    # Paper's form: sqrt(2 · mean_l |V(f_l)|² · df_ref · df_T) from samples every df_ref = 0.5 Hz.
    sigma, f0 = 0.005, 100.0  # a broad, smooth spectrum (|V|² std 22 Hz) around the 100 Hz band
    centre, (lower, upper) = band_centres(100, 100)[0], band_edges(100, 100)
    lines = np.arange(np.ceil(lower[0] / 0.5), np.floor(upper[0] / 0.5) + 1) * 0.5
    v_lines = gaussian_pulse_spectrum(lines, sigma, f0)
    paper = np.sqrt(2.0 * np.mean(v_lines**2) * 0.5 * (upper[0] - lower[0]))
    f = np.linspace(80.0, 120.0, 40001)
    ours = band_values(f, gaussian_pulse_spectrum(f, sigma, f0), f_min=100, f_max=100)[0]
    assert centre == pytest.approx(100.0)
    assert ours == pytest.approx(paper, rel=2e-3)  # differ only by mean-of-samples vs integral


def test_sine_in_mid_band_gives_amplitude_over_root_two():
    amplitude, fs = 3.0, 1024.0
    # Whole record, frequency on a DFT bin in the middle of the 31.5 Hz band: exact.
    duration = 8.0
    t = np.arange(int(duration * fs)) / fs
    f0 = 31.5  # whole number of cycles in 8 s and in 2 s
    values = band_values_from_signal(amplitude * np.sin(2.0 * np.pi * f0 * t), fs)
    expected = amplitude / np.sqrt(2.0) * np.sqrt(duration / bands.REFERENCE_TIME)
    k = nominal_centres().tolist().index(31.5)
    assert values[k] == pytest.approx(expected, rel=1e-10)
    assert np.sum(np.delete(values, k) ** 2) < 1e-20 * expected**2
    # A 2 s tone burst inside a zero-padded record: leakage outside the band stays small.
    duration = 2.0
    t = np.arange(int(4.0 * duration * fs)) / fs
    burst = np.where(t < duration, amplitude * np.sin(2.0 * np.pi * f0 * t), 0.0)
    values = band_values_from_signal(burst, fs, n_fft=8 * t.size)
    expected = amplitude / np.sqrt(2.0)  # T = T_ref
    assert values[k] == pytest.approx(expected, rel=0.02)
    # Parseval; the sinc² tails beyond the outer band edges hold about 1e-4 of the energy.
    assert np.sqrt(np.sum(values**2)) == pytest.approx(expected, rel=1e-3)


def test_integration_is_exact_for_piecewise_linear_spectra():
    rng = np.random.default_rng(7)
    f = np.sort(np.concatenate([[0.0, 300.0], rng.uniform(0.0, 300.0, 997)]))
    lower, upper = band_edges()
    a, b = 2.0, 0.5
    linear = a + b * f
    expected = 2.0 * (a * (upper - lower) + 0.5 * b * (upper**2 - lower**2))
    np.testing.assert_allclose(band_energies(f, linear), expected, rtol=1e-12)
    np.testing.assert_allclose(band_mean_square(f, np.sqrt(linear)), a + b * 0.5 * (lower + upper))


def test_integration_converges_on_grids_not_aligned_with_edges():
    lower, upper = band_edges()
    sigma, f0 = 0.1, 12.0
    exact = gaussian_pulse_band_energies(sigma, f0, lower, upper)
    errors = []
    for n in (1000, 2000, 4000, 8000):
        f = np.linspace(0.0, 290.0, n) + 0.0123  # irrational-looking offset: edges off the grid
        f[0] = 0.0
        energy = band_energies(f, gaussian_pulse_spectrum(f, sigma, f0) ** 2)
        errors.append(np.max(np.abs(energy - exact)) / exact.max())
    errors = np.array(errors)
    assert errors[-1] < 1e-4
    assert np.all(errors[1:] < errors[:-1])
    np.testing.assert_allclose(errors[:-1] / errors[1:], 4.0, rtol=0.25)  # second order


def test_stacked_spectra_are_independent():
    f = np.linspace(0.0, 300.0, 3001)
    stack = np.stack([np.ones_like(f), 2.0 * np.ones_like(f)])
    values = band_values(f, stack)
    assert values.shape == (2, 25)
    np.testing.assert_allclose(values[1], 2.0 * values[0])
    np.testing.assert_allclose(values[0], np.sqrt(2.0 * band_widths() / 2.0))  # sqrt(E_b/T_ref)
    np.testing.assert_allclose(band_energies(f, stack**2)[1], 8.0 * band_widths())


def test_huge_spectra_do_not_overflow():
    f = np.linspace(0.0, 300.0, 301)
    values = band_values(f, np.full(f.size, 1e200))
    assert np.all(np.isfinite(values))
    np.testing.assert_allclose(values, 1e200 * np.sqrt(band_widths()), rtol=1e-12)
    assert np.all(np.isfinite(band_rms_average(f, np.full(f.size, 1e200))))
    with pytest.raises(ValueError, match="spectrum_squared is too large"):
        band_energies(f, np.full(f.size, 1.7e308))


def test_zero_spectrum_gives_zero_bands():
    f = np.linspace(0.0, 300.0, 301)
    assert np.all(band_values(f, np.zeros(f.size)) == 0.0)
    assert np.all(band_rms_average(f, np.zeros(f.size)) == 0.0)


# ------------------------------------------------------------------------------------------
# Band averages and energy sums
# ------------------------------------------------------------------------------------------


def test_band_mean_square_and_rms_average():
    f = np.linspace(0.5, 300.0, 5000)
    transfer = 3.0 * np.exp(2j * np.pi * f / 7.0)  # |H| = 3, rapidly turning phase
    np.testing.assert_allclose(band_mean_square(f, transfer), 9.0, rtol=1e-12)
    np.testing.assert_allclose(band_rms_average(f, transfer), 3.0, rtol=1e-12)
    h = 1.0 / (1.0 + 1j * f / 10.0)
    np.testing.assert_allclose(band_rms_average(f, h) ** 2, band_mean_square(f, h), rtol=1e-12)
    # Definition: mean square = energy-style integral of |H|² over the bandwidth.
    np.testing.assert_allclose(
        band_mean_square(f, h), band_energies(f, np.abs(h) ** 2) / (2.0 * band_widths())
    )
    # Exact for |H|² = 1/(1 + (f/10)²): the integral is 10·arctan(f/10).
    lower, upper = band_edges()
    exact = 10.0 * (np.arctan(upper / 10.0) - np.arctan(lower / 10.0)) / (upper - lower)
    np.testing.assert_allclose(band_mean_square(f, h), exact, rtol=1e-5)


def test_energy_sum():
    assert energy_sum(3.0, 4.0) == pytest.approx(5.0)
    np.testing.assert_allclose(energy_sum([3.0, 0.0], [4.0, 2.0], [0.0, 0.0]), [5.0, 2.0])
    np.testing.assert_allclose(
        energy_sum([[1.0], [2.0]], [0.0, 1.0]), [[1, np.sqrt(2)], [2, np.sqrt(5)]]
    )
    np.testing.assert_allclose(energy_sum([-2.0]), [2.0])
    assert energy_sum(3j, 4.0) == pytest.approx(5.0)
    assert np.isfinite(energy_sum(1e300, 1e300))
    with pytest.raises(ValueError, match="at least one"):
        energy_sum()
    with pytest.raises(ValueError, match="broadcast"):
        energy_sum([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"components\[1\]"):
        energy_sum([1.0], [np.nan])


# ------------------------------------------------------------------------------------------
# Argument checks
# ------------------------------------------------------------------------------------------


def test_partly_covered_band_is_refused_and_named():
    f = np.linspace(0.0, 200.0, 2001)
    with pytest.raises(ValueError, match=r"band 200 Hz .*not covered") as info:
        band_energies(f, np.ones_like(f))
    assert "f_max" in str(info.value)
    f = np.linspace(1.0, 300.0, 2991)
    with pytest.raises(ValueError, match=r"band 1 Hz .*0\.891"):
        band_values(f, np.ones_like(f))
    # Fewer bands then work on the same grid.
    assert band_values(f, np.ones_like(f), f_min=1.25).shape == (24,)
    # Too low a sampling rate leaves the top bands uncovered.
    with pytest.raises(ValueError, match="band 250 Hz"):
        band_values_from_signal(np.ones(1000), 500.0)


def test_grid_ending_within_rounding_of_an_edge_is_accepted():
    lower, upper = band_edges()
    f = np.linspace(lower[0] * (1 + 1e-12), upper[-1] * (1 - 1e-12), 10001)
    np.testing.assert_allclose(band_energies(f, np.ones_like(f)), 2.0 * band_widths(), rtol=1e-9)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda f, s: band_energies(f[::-1], s), "f must be strictly increasing"),
        (
            lambda f, s: band_energies(np.r_[f[:5], f[4:]], np.r_[s[:5], s[4:]]),
            "f must be strictly",
        ),
        (lambda f, s: band_energies(f, -s), "spectrum_squared must lie in"),
        (lambda f, s: band_energies(f, s[:-1]), "spectrum_squared must have"),
        (lambda f, s: band_energies(f - 1.0, s), "f must lie in"),
        (lambda f, s: band_energies(np.c_[f, f], s), "f must be a one-dimensional"),
        (lambda f, s: band_energies([1.0], [1.0]), "f must be a one-dimensional"),
        (lambda f, s: band_energies(f, np.r_[np.nan, s[1:]]), "spectrum_squared must be finite"),
        (lambda f, s: band_values(f, np.r_[1j * np.inf, s[1:]]), "spectrum must be finite"),
        (lambda f, s: band_values(f, "abc"), "spectrum must be"),
        (lambda f, s: band_values(f, s, reference_time=0.0), "reference_time must lie in"),
        (lambda f, s: band_values(f, s, reference_time=True), "reference_time must be a real"),
        (lambda f, s: band_values(f, s, f_min=0.0), "f_min must lie in"),
        (lambda f, s: band_mean_square(f, s[:3]), "values must have"),
        (lambda f, s: band_rms_average(f, []), "values must not be empty"),
        (lambda f, s: band_values_from_signal(s, 0.0), "sampling_rate must lie in"),
        (lambda f, s: band_values_from_signal(s, 1000.0, n_fft=10), "n_fft must be an integer"),
        (lambda f, s: band_values_from_signal(s, 1000.0, n_fft=2.5), "n_fft must be an integer"),
        (lambda f, s: band_values_from_signal([1.0], 1000.0), "signal must have at least 2"),
        (lambda f, s: band_values_from_signal(s + 1j, 1000.0), "signal must be"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(call, name):
    f = np.linspace(0.0, 300.0, 301)
    with pytest.raises(ValueError, match=name):
        call(f, np.ones_like(f))
