"""The numerical settings in one place (railvib.base.numerics) and the public refinement."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import railvib
from railvib.base.numerics import NUMERICS, Numerics, Quadrature, numerics
from railvib.engine.case import prediction_case
from railvib.engine.options import OPTION
from railvib.engine.predict import predict_case

CASE = dict(scenario="standard", speed=30.0, distance=10.0, support="winkler")


def test_refinement_one_is_the_default_settings_and_every_setting_scales():
    assert numerics(1.0) is NUMERICS and numerics() is NUMERICS
    fine = numerics(2.0)
    # nothing is left at refinement 1: every quadrature and grid is refined together
    for item in dataclasses.fields(Numerics):
        assert getattr(fine, item.name) != getattr(NUMERICS, item.name), item.name
    assert fine.soil == Quadrature().refined(2.0)
    assert fine.points_per_band == 2 * NUMERICS.points_per_band
    assert fine.track.panel_width == NUMERICS.track.panel_width / 2.0
    assert fine.moving_load_panels == tuple(2 * p for p in NUMERICS.moving_load_panels)
    # the smallest public refinement keeps every count usable
    coarse = numerics(0.25)
    assert coarse.points_per_band == 4 and coarse.track_points_per_band == 4
    assert min(coarse.moving_load_panels) >= 1 and coarse.filter_nodes >= 4


def test_the_refinement_is_declared_once_and_refused_outside_its_range():
    option = OPTION["refinement"]
    assert (option.default, option.low, option.high, option.scope) == (1.0, 0.25, 4.0, "both")
    for call in (railvib.predict, railvib.passage_signal):
        for value in (0.2, 8.0):
            with pytest.raises(railvib.ArgumentError) as caught:
                call(refinement=value, **CASE)
            assert caught.value.argument == "refinement"
            assert str(caught.value) == f"refinement must lie in [0.25, 4], got {value!r}"
        with pytest.raises(railvib.ArgumentError, match="refinement must be a real number"):
            call(refinement=float("nan"), **CASE)


def test_the_refinement_is_part_of_the_case_and_scales_the_default_grid():
    coarse = prediction_case(CASE)
    fine = prediction_case({**CASE, "refinement": 2.0})
    assert coarse != fine and hash(coarse) != hash(fine)
    assert (coarse.grid.points_per_band, fine.grid.points_per_band) == (16, 32)
    given = prediction_case({**CASE, "refinement": 2.0, "grid": railvib.BandGrid()})
    assert given.grid.points_per_band == 16  # an explicit grid is kept
    assert given.numerics.soil == Quadrature().refined(2.0)


def test_a_refined_prediction_converges_to_the_default_and_is_cached_apart():
    """Refinement changes the numbers (every setting reaches the kernels) by less than the
    default's documented accuracy, on the default band grid."""
    railvib.clear_caches()
    grid = railvib.BandGrid()
    default = railvib.predict(grid=grid, **CASE)
    refined = railvib.predict(grid=grid, refinement=2.0, **CASE)
    assert railvib.predict(grid=grid, **CASE) is default  # each case its own cache entry
    assert refined.settings["refinement"] == 2.0 and default.settings["refinement"] == 1.0
    for part in ("static", "dynamic", "quasi_static", "scattered"):
        a, b = getattr(default, part), getattr(refined, part)
        assert np.array_equal(a == 0.0, b == 0.0)  # the evanescent bands are 0 in both
        live = b > 0.0
        difference = np.max(np.abs(a[live] / b[live] - 1.0))
        assert 0.0 < difference < 1e-4, (part, difference)


def test_the_reference_refinement_is_reached_through_the_case_only():
    case = dataclasses.replace(prediction_case(CASE), refinement=8.0)
    assert case.numerics.soil == Quadrature().refined(8.0)
    assert case.numerics.track.tail_nodes == 8 * NUMERICS.track.tail_nodes
    with pytest.raises(railvib.ArgumentError):
        prediction_case({**CASE, "refinement": 8.0})
    assert callable(predict_case)


def test_a_prediction_imports_no_filter_fit_draw_or_spline_package(tmp_path):
    """An FMU's first step needs numpy, scipy.special and (for some soils) scipy.sparse:
    scipy.signal (with the scipy.stats it imports), optimize, interpolate, integrate, linalg
    and fft, multiprocessing and asyncio are imported only where railvib filters, fits, draws,
    splines, solves a footing, makes a signal or runs processes or a cluster (together about a
    third of a fresh process's import time)."""
    import subprocess
    import sys

    script = (
        "import sys, railvib\n"
        "railvib.predict(scenario='standard', speed=30.0, distance=10.0, support='winkler',"
        " grid=railvib.BandGrid(points_per_band=2))\n"
        "heavy = ('scipy.signal', 'scipy.stats', 'scipy.optimize', 'scipy.interpolate',"
        " 'scipy.integrate', 'scipy.linalg', 'scipy.fft', 'multiprocessing', 'asyncio')\n"
        "print([name for name in heavy if name in sys.modules])\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path, check=True
    )
    assert run.stdout.strip() == "[]", run.stdout
