"""Band grid and exact band integrals of the train spectrum; the bogie approximation."""

import numpy as np
import pytest

import railvib
from railvib.physics.bands import band_edges
from railvib.physics.passage import BandGrid, train_band_integrals

SPEED = 160 / 3.6


def test_grid_contains_every_band_edge():
    grid = BandGrid(points_per_band=8)
    lower, upper = band_edges()
    f = grid.frequencies
    assert f.size == 25 * 8 + 1
    for edge in np.concatenate((lower, upper)):
        assert np.min(np.abs(f - edge)) < 1e-12 * edge
    assert np.all(np.diff(f) > 0)


def test_band_means_of_a_linear_function_are_exact():
    grid = BandGrid(points_per_band=3)
    lower, upper = grid.edges
    means = grid.band_means(2.0 * grid.frequencies + 1.0)
    np.testing.assert_allclose(means, (upper + lower) + 1.0, rtol=1e-12)


def test_train_band_integrals_equal_brute_force_quadrature():
    vehicle = railvib.Vehicle()
    grid = BandGrid(points_per_band=4, f_min=4.0, f_max=31.5)
    g = 1.0 / (1.0 + (grid.frequencies / 10.0) ** 2)
    exact = train_band_integrals(grid, g, vehicle, SPEED)
    lower, upper = grid.edges
    for b in range(grid.centres.size):
        ff = np.linspace(lower[b], upper[b], 400_001)
        integrand = np.interp(ff, grid.frequencies, g) * vehicle.axle_sequence(ff, SPEED) ** 2
        assert exact[b] == pytest.approx(np.trapezoid(integrand, ff), rel=1e-6)


def test_standard_train_axle_layout():
    vehicle = railvib.Vehicle()
    assert vehicle.axle_count == 40
    assert vehicle.bogie_count == 20
    assert vehicle.train_length == 250.0
    assert np.ptp(vehicle.axle_offsets) == pytest.approx(250.0 - 2 * 2.5)
    assert vehicle.axle_sequence(np.array(0.0), SPEED) == pytest.approx(40.0)
    np.testing.assert_allclose(vehicle.bogie_sequence(np.array([0.0]), SPEED), 2.0)
    # first bogie minimum at f = v / (2 * 2l_B)
    assert vehicle.bogie_sequence(np.array(SPEED / 5.0), SPEED) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("speed_kmh", [63, 100, 160])
def test_bogies_add_in_energy_in_the_band_average(speed_kmh):
    """Band-averaged, |X|² ≈ n_B X_A² (bogies add in energy), not n_B² X_A² (coherently).

    The standard train is periodic (25 m cars), so single bands hold only a few car-harmonic
    lines and scatter around the energy sum by up to a factor of about 2.5; on average over
    the bands of 4–63 Hz the energy sum holds, the coherent sum is wrong by about n_B.
    """
    speed = speed_kmh / 3.6
    vehicle = railvib.Vehicle()
    grid = BandGrid(points_per_band=32, f_min=4.0, f_max=63.0)
    exact = train_band_integrals(grid, np.ones_like(grid.frequencies), vehicle, speed)
    exact /= grid.widths
    bogie = grid.band_means(vehicle.bogie_sequence(grid.frequencies, speed) ** 2)
    n_b = vehicle.bogie_count
    log_ratio = np.log(exact / (n_b * bogie))
    assert abs(np.mean(log_ratio)) < 0.25
    assert np.all(np.abs(log_ratio) < np.log(8.0))
    assert np.all(exact < 0.4 * n_b**2 * bogie)


def test_sequence_weights_reject_bad_grids():
    with pytest.raises(ValueError, match="strictly increasing"):
        railvib.Vehicle().sequence_cell_weights(np.array([1.0, 1.0, 2.0]), SPEED)
    with pytest.raises(ValueError, match="speed"):
        railvib.Vehicle().sequence_cell_weights(np.array([1.0, 2.0]), 0.0)
