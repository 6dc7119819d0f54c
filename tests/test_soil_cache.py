"""Soil: caching of transfer functions, line-load transfer, finite results everywhere."""

from __future__ import annotations

import numpy as np
import pytest

from railvib.physics.soil import (
    DEFAULT_QUADRATURE,
    HalfSpace,
    Layer,
    LayeredSoil,
    Quadrature,
    TransferCache,
    transfer_cache,
)
from railvib.physics.soil._cache import cache_key


def test_point_load_is_computed_once_per_soil_distances_and_frequencies():
    soil = HalfSpace(shear_wave_velocity=210.0)
    r, f = np.array([4.0, 9.0]), np.linspace(2.0, 60.0, 30)
    first = soil.point_load_transfer(r[:, None], f)
    hits = transfer_cache.hits
    again = HalfSpace(shear_wave_velocity=210.0).point_load_transfer(r[:, None], f)  # equal soil
    assert transfer_cache.hits == hits + 1
    assert np.array_equal(first, again)
    HalfSpace(shear_wave_velocity=211.0).point_load_transfer(r[:, None], f)
    assert transfer_cache.hits == hits + 1  # another soil is another key


def test_save_and_load_round_trip(tmp_path):
    soil = LayeredSoil(
        layers=(Layer(thickness=3.0, shear_wave_velocity=150.0),),
        halfspace=HalfSpace(shear_wave_velocity=400.0),
    )
    r, f = np.array([5.0, 12.0]), np.linspace(3.0, 40.0, 12)
    value = soil.point_load_transfer(r[:, None], f)
    path = transfer_cache.save(tmp_path / "soil.npz")
    fresh = TransferCache()
    # the one cache also holds derived quantities and predictions: only the soil's tables
    # (string keys, arrays) are saved; the point-load integrands (a tuple) are not
    soil_tables = [
        k
        for k, (v, _) in transfer_cache._entries.items()
        if isinstance(k, str) and isinstance(v, np.ndarray)
    ]
    assert fresh.load(path) == len(soil_tables) == len(fresh)
    key = cache_key("point_load", soil, DEFAULT_QUADRATURE, r, f)
    assert key in fresh
    transfer_cache.clear()
    transfer_cache.load(path)
    hits = transfer_cache.hits
    assert np.array_equal(soil.point_load_transfer(r[:, None], f), value)
    assert transfer_cache.hits == hits + 1  # loaded, not recomputed
    with pytest.raises(ValueError, match="must end in .npz"):
        transfer_cache.save(tmp_path / "soil.txt")
    with pytest.raises(ValueError, match="existing .npz file"):
        fresh.load(tmp_path / "missing.npz")


def test_cache_bound_and_read_only_results():
    cache = TransferCache(max_bytes=1000)
    cache.get_or_compute("a", lambda: np.zeros(100))  # 800 bytes
    cache.get_or_compute("b", lambda: np.zeros(100))
    assert "a" not in cache and "b" in cache and cache.nbytes <= 1000
    value = cache.get_or_compute("b", lambda: np.ones(3))
    assert cache.hits == 1 and not value.flags.writeable
    with pytest.raises(ValueError, match="max_bytes must lie in"):
        TransferCache(max_bytes=0)


def test_cache_keys_in_use_order_and_discard_frees_their_bytes():
    cache = TransferCache(max_bytes=10_000)
    for key in "abc":
        cache.put(key, np.zeros(100))  # 800 bytes each
    cache.get("a")
    assert cache.keys() == ["b", "c", "a"]  # least recently used first
    assert cache.discard(["a", "c", "missing"]) == 2
    assert cache.keys() == ["b"] and cache.nbytes == 800


def test_cache_key_depends_on_every_input():
    soil = HalfSpace(shear_wave_velocity=200.0)
    r = np.array([1.0, 2.0])
    base = cache_key("k", soil, r)
    assert base == cache_key("k", HalfSpace(shear_wave_velocity=200.0), r.copy())
    assert base != cache_key("k", soil, r + 1e-12)
    assert base != cache_key("k", soil, r.astype(np.float32))
    assert base != cache_key("j", soil, r)


def test_line_load_transfer_is_the_incoherent_sum_of_point_loads():
    soil = HalfSpace(shear_wave_velocity=200.0)
    x = np.array([3.0, 10.0, 30.0])
    f = np.linspace(2.0, 80.0, 25)
    line = soil.line_load_transfer(x[:, None], f, length=100.0, spacing=2.5)
    y = np.arange(-50.0, 50.0 + 1e-9, 2.5)  # 41 points symmetric about the receiver
    expected = np.empty((x.size, f.size))
    for i, distance in enumerate(x):
        radius = np.sqrt(distance**2 + y**2)
        transfer = soil.point_load_transfer(radius[:, None], f)
        expected[i] = np.sqrt(np.sum(np.abs(transfer) ** 2, axis=0) * 2.5)
    assert np.allclose(line, expected, rtol=1e-5, atol=0.0)
    assert line.dtype == float and np.all(np.diff(line, axis=0) < 0.0)  # decays with distance
    with pytest.raises(ValueError, match="spacing must lie in"):
        soil.line_load_transfer(3.0, 10.0, length=10.0, spacing=20.0)
    with pytest.raises(ValueError, match="length must lie in"):
        soil.line_load_transfer(3.0, 10.0, length=0.0, spacing=1.0)
    with pytest.raises(ValueError, match="x must lie in"):
        soil.line_load_transfer(0.0, 10.0, length=10.0, spacing=1.0)


@pytest.mark.parametrize(
    "soil",
    [
        HalfSpace(shear_wave_velocity=80.0, poisson_ratio=0.0, damping=0.0),
        HalfSpace(shear_wave_velocity=500.0, poisson_ratio=0.49, damping=0.3),
        LayeredSoil(
            layers=(
                Layer(thickness=0.5, shear_wave_velocity=100.0, damping=0.001),
                Layer(thickness=300.0, shear_wave_velocity=60.0, poisson_ratio=0.48),
            ),
            halfspace=HalfSpace(shear_wave_velocity=2000.0, poisson_ratio=0.1),
        ),
    ],
    ids=["undamped-nu0", "nearly-incompressible", "thin-thick-soft-under-stiff"],
)
def test_no_nan_or_inf_anywhere(soil):
    xi = np.concatenate(([0.0], np.geomspace(1e-6, 1e6, 60)))[:, None]
    f = np.array([0.0, 0.1, 5.0, 300.0])[None, :]
    grid_xi, grid_f = np.broadcast_arrays(xi, f)
    keep = ~((grid_xi == 0.0) & (grid_f == 0.0))
    assert np.all(np.isfinite(soil.surface_compliance(grid_xi[keep], grid_f[keep])))
    assert np.all(np.isfinite(soil.strip_compliance(grid_xi[keep], grid_f[keep], 2.5)))
    transfer = soil.point_load_transfer(np.array([0.01, 3.0, 80.0])[:, None], [0.5, 50.0, 250.0])
    assert np.all(np.isfinite(transfer)) and np.all(transfer != 0.0)


def test_quadrature_settings_are_validated():
    with pytest.raises(ValueError, match="points_per_width must lie in"):
        Quadrature(points_per_width=0.0)
    with pytest.raises(ValueError, match="gauss_points must be an integer in \\[1, 16\\]"):
        Quadrature(gauss_points=0)
    with pytest.raises(ValueError, match="factor must lie in"):
        Quadrature().refined(-1.0)
    finer = Quadrature().refined(2.0)
    assert finer.points_per_period == 2.0 * Quadrature().points_per_period
    assert finer.truncation == 2.0 * Quadrature().truncation


def test_results_are_writable_copies():
    soil = HalfSpace(shear_wave_velocity=230.0)
    first = soil.strip_compliance(np.array([0.5, 1.0]), 10.0, 2.5)
    first[:] = 0.0
    assert np.all(soil.strip_compliance(np.array([0.5, 1.0]), 10.0, 2.5) != 0.0)
    transfer = soil.point_load_transfer(np.array([3.0, 4.0]), 10.0)
    transfer[:] = 0.0
    assert np.all(soil.point_load_transfer(np.array([3.0, 4.0]), 10.0) != 0.0)


def test_the_tables_hold_the_tracks_compliance_on_the_soil(tmp_path):
    """K_T on a continuous soil (the costliest part of a first prediction) is cached under a
    stable string key, so a table file holds it and another process takes it from there."""
    import railvib
    from railvib.physics.soil._store import load_tables, save_tables
    from railvib.physics.track_response import _track_compliance

    soil = HalfSpace(shear_wave_velocity=180.0)
    track = railvib.ballast_track()
    f = np.geomspace(2.0, 200.0, 20)
    transfer_cache.clear()
    value = _track_compliance(track, soil, f)
    assert any(
        k.startswith("track_compliance-") for k in transfer_cache._entries if isinstance(k, str)
    )
    path = save_tables(tmp_path / "tables.npz")
    transfer_cache.clear()
    assert load_tables(path) > 0
    misses = transfer_cache.misses
    assert np.array_equal(_track_compliance(track, soil, f), value)
    assert transfer_cache.misses == misses  # from the file, not computed


def test_another_distance_takes_the_saved_integrands(tmp_path, monkeypatch):
    """The point-load integral's distance-independent part is saved with the tables: another
    receiver distance on the same grid (r_max up to 64 m) needs only the Bessel products, and
    gives what computing everything would."""
    import railvib.physics.soil._hankel as hankel
    from railvib.physics.soil._store import load_tables, save_tables

    soil = LayeredSoil(
        layers=(Layer(thickness=4.0, shear_wave_velocity=160.0),),
        halfspace=HalfSpace(shear_wave_velocity=450.0),
    )
    f = np.geomspace(1.0, 120.0, 40)
    soil.point_load_transfer(np.array([[5.0], [40.0]]), f)
    path = save_tables(tmp_path / "tables.npz")
    transfer_cache.clear()
    expected = soil.point_load_transfer(np.array([[12.0], [40.0]]), f)  # computed afresh
    transfer_cache.clear()
    load_tables(path)

    def refuse(*arguments):
        raise AssertionError("the integrands were computed again")

    monkeypatch.setattr(hankel, "remainder_integrands", refuse)
    np.testing.assert_array_equal(soil.point_load_transfer(np.array([[12.0], [40.0]]), f), expected)


def test_the_tables_hold_the_fitted_winkler_support(tmp_path, monkeypatch):
    """The Winkler fit (every prediction on a soil needs it, whatever its speed) is saved with
    the tables: another process takes it from there without one strip evaluation, and gets
    the value the fit computes."""
    import railvib.physics.soil._soils as soils
    from railvib.physics.soil._store import load_tables, save_tables

    soil = LayeredSoil(
        layers=(Layer(thickness=6.0, shear_wave_velocity=180.0),),
        halfspace=HalfSpace(shear_wave_velocity=500.0),
    )
    transfer_cache.clear()
    fitted = soil.winkler_fit(2.8, 0.9)
    path = save_tables(tmp_path / "tables.npz")
    transfer_cache.clear()
    load_tables(path)

    def refuse(*arguments):
        raise AssertionError("the strip was evaluated again")

    monkeypatch.setattr(soils._SoilMethods, "_strip_compliance", refuse)
    assert soil.winkler_fit(2.8, 0.9) == fitted
