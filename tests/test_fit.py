"""Tests of the soil fit (issue 21): the forward kernel, the CSV reader, the fit, its outputs.

The synthetic data come from railvib's exact point-load transfer at its default quadrature
(relative accuracy 1e-8, much finer than the fit's kernel at 1e-3), with Gaussian noise in dB.
The fits are small (4 distances × 24 frequencies, bounds around the site, few generations) so
that the suite stays fast; the 120 s fit of the issue and the coverage over seeds are in
benchmarks/bench_fit.py.
"""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

import railvib
from railvib.analyses.fit import ADEQUATE, fit_problem, fit_soil
from railvib.io.models import load_soil
from railvib.io.transfer_data import FTA_MOBILITY_REFERENCE, TransferData, read_transfer_csv
from railvib.physics.soil import (
    DEFAULT_QUADRATURE,
    GridQuadrature,
    HalfSpace,
    Layer,
    LayeredSoil,
    point_load_grid,
    point_load_integrals,
)
from railvib.shells.cli import main

DISTANCES = np.array([3.0, 6.0, 12.0, 24.0])
FREQUENCIES = np.geomspace(3.0, 80.0, 24)
#: Bounds around the test soils (the defaults span 0.5-40 m and 60-3000 m/s; these keep the
#: small fits of the suite fast).
BOUNDS = {
    "thickness": (2.0, 20.0),
    "shear_wave_velocity": (100.0, 1500.0),
    "damping": (0.01, 0.06),
    "poisson_ratio": (0.25, 0.47),
}
ONE_LAYER = LayeredSoil(
    layers=(Layer(thickness=8.0, shear_wave_velocity=200.0),),
    halfspace=HalfSpace(shear_wave_velocity=700.0, density=2300.0),
)
TWO_LAYERS = LayeredSoil(
    layers=(
        Layer(thickness=3.0, shear_wave_velocity=150.0),
        Layer(thickness=6.0, shear_wave_velocity=300.0),
    ),
    halfspace=HalfSpace(shear_wave_velocity=900.0, density=2300.0),
)


def synthetic(soil, noise_dB: float, seed: int, *, frequencies=FREQUENCIES) -> TransferData:
    """Mobility levels of ``soil`` (exact model, default quadrature) with noise in dB."""
    transfer = soil.point_load_transfer(DISTANCES[:, None], frequencies[None, :])
    level = 20.0 * np.log10(np.abs(transfer) * 2.0 * np.pi * frequencies)
    level = level + noise_dB * np.random.default_rng(seed).standard_normal(level.shape)
    distance, frequency = np.meshgrid(DISTANCES, frequencies, indexing="ij")
    return TransferData(
        distance=distance.ravel(),
        frequency=frequency.ravel(),
        level=level.ravel(),
        std=None,
        band=np.zeros(level.size, dtype=bool),
        quantity="mobility",
    )


def write_csv(data: TransferData, path: Path, column="mobility_dB_re_1m_per_s_per_N") -> Path:
    lines = [f"distance_m,frequency_Hz,{column}"]
    rows = zip(data.distance.tolist(), data.frequency.tolist(), data.level.tolist(), strict=True)
    lines += [f"{d!r},{f!r},{v!r}" for d, f, v in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def check_recovery(result, truth, noise_dB: float, limits: dict) -> None:
    values = _values(truth)
    for name, limit in limits.items():
        assert abs(result.values[name] / values[name] - 1.0) <= limit, (name, result.values)
    for name, (low, high) in result.intervals.items():
        if name in values:
            assert low <= values[name] <= high, (name, low, high, values[name])
    assert 0.8 <= result.misfit_ratio <= ADEQUATE
    assert result.adequate and "within their noise" in result.verdict()
    assert result.noise_dB == pytest.approx(noise_dB)


def _values(soil) -> dict:
    values = railvib.analyses.fit.soil_values(soil)
    values["damping"] = soil.halfspace.damping
    return values


# ------------------------------------------------------------------------------------------
# The forward kernel
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "soil",
    [
        LayeredSoil(
            layers=(Layer(thickness=11.0, shear_wave_velocity=270.0),),
            halfspace=HalfSpace(shear_wave_velocity=1000.0),
        ),
        TWO_LAYERS,
        LayeredSoil(
            layers=(Layer(thickness=1.0, shear_wave_velocity=120.0, damping=0.005),),
            halfspace=HalfSpace(shear_wave_velocity=400.0, damping=0.08, poisson_ratio=0.45),
        ),
        HalfSpace(shear_wave_velocity=200.0),
    ],
    ids=["site-W", "two-layers", "thin-low-damping", "half-space"],
)
def test_grid_kernel_against_refined_quadrature(soil):
    """point_load_grid within 2e-3 of the exact integral (refined default quadrature: 1e-8), and
    closer still when its own steps are halved (convergence)."""
    r = np.array([3.0, 7.0, 15.0, 30.0])
    f = np.arange(2.0, 100.0, 6.5)
    exact = soil.point_load_transfer(
        r[:, None], f[None, :], quadrature=DEFAULT_QUADRATURE.refined()
    )
    error = np.abs(point_load_grid(soil, r, f) / exact - 1.0)
    assert error.max() < 2e-3
    refined = point_load_grid(soil, r, f, quadrature=GridQuadrature().refined())
    assert np.abs(refined / exact - 1.0).max() < max(error.max() / 3.0, 1e-6)


def test_integrals_serve_any_distances_up_to_r_max():
    integrals = point_load_integrals(TWO_LAYERS, FREQUENCIES, 24.0)
    whole = integrals.transfer(DISTANCES)
    np.testing.assert_array_equal(integrals.transfer(DISTANCES[1:3]), whole[1:3])
    assert integrals.pairs > 0 and np.all(np.isfinite(whole))


@pytest.mark.parametrize(
    "arguments, message",
    [
        ({"r": [0.0, 3.0], "f": [5.0]}, "r must lie in (0, inf) m"),
        ({"r": [3.0], "f": [5.0, 4.0]}, "strictly ascending"),
        ({"r": [3.0], "f": [5.0], "quadrature": 3}, "quadrature must be a GridQuadrature"),
    ],
)
def test_grid_kernel_refuses_bad_arguments(arguments, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        point_load_grid(ONE_LAYER, **arguments)


# ------------------------------------------------------------------------------------------
# Synthetic recovery
# ------------------------------------------------------------------------------------------


def test_recovery_two_dB_one_layer_all_parameters_free():
    """The default model class (h, v_S1, D_1, ν_1, v_S2, D_2 free) from 2 dB noise."""
    data = synthetic(ONE_LAYER, 2.0, seed=12)
    result = fit_soil(data, layers=1, seed=5, noise_dB=2.0, densities=(2000.0, 2300.0),
                      bounds=BOUNDS, restarts=1, generations=20)  # fmt: skip
    limits = {"layers[0].thickness": 0.10, "layers[0].shear_wave_velocity": 0.05}
    check_recovery(result, ONE_LAYER, 2.0, {**limits, "halfspace.shear_wave_velocity": 0.15})
    assert result.soil.halfspace.density == 2300.0


def test_recovery_one_dB_two_layers():
    data = synthetic(TWO_LAYERS, 1.0, seed=13)
    result = fit_soil(data, layers=2, seed=6, poisson_ratio=1 / 3, shared_damping=True,
                      densities=(2000.0, 2000.0, 2300.0), bounds=BOUNDS, restarts=1,
                      generations=20)  # fmt: skip
    limits = {"layers[0].thickness": 0.05, "layers[0].shear_wave_velocity": 0.05}
    limits |= {"layers[1].shear_wave_velocity": 0.10, "halfspace.shear_wave_velocity": 0.15}
    check_recovery(result, TWO_LAYERS, 1.0, limits)


def test_same_seed_same_fit_on_one_and_two_workers():
    """Bit for bit the same search, polish and region on 1 and 2 workers. What is compared does
    not depend on the data's size: 6 of the frequencies (every 4th) and the fewest generations
    keep the in-process fit cheap; the 2-worker run is mostly the cluster's start."""
    data = synthetic(ONE_LAYER, 1.0, seed=21, frequencies=FREQUENCIES[::4])
    options = dict(layers=1, seed=9, poisson_ratio=1 / 3, shared_damping=True, bounds=BOUNDS,
                   densities=(2000.0, 2300.0), restarts=2, generations=5)  # fmt: skip
    one = fit_soil(data, workers=1, **options)
    two = fit_soil(data, workers=2, **options)
    assert one.soil == two.soil
    assert one.intervals == two.intervals
    assert [m for _, m in one.ensemble] == [m for _, m in two.ensemble]
    assert one.evaluations == two.evaluations


# ------------------------------------------------------------------------------------------
# The command line: one fit, every output
# ------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cli_fit(tmp_path_factory):
    """``railvib fit-soil`` on 1 dB data of the one-layer soil (half-space 2300 kg/m³), run once
    here: (exit code, stdout, stderr, written paths), whichever test of the module runs first."""
    folder = tmp_path_factory.mktemp("fit")
    data = synthetic(ONE_LAYER, 1.0, seed=11)
    csv = write_csv(data, folder / "hammer.csv")
    paths = {name: folder / name for name in ("site.toml", "models.json", "fit.png")}
    arguments = ["fit-soil", str(csv), "--layers", "1", "--density", "2000,2300", "--poisson",
                 "0.3333333333333333", "--shared-damping", "--seed", "4", "--restarts", "1",
                 "--generations", "20", "--format", "json", "--output", str(paths["site.toml"]),
                 "--ensemble", str(paths["models.json"]), "--plot", str(paths["fit.png"]),
                 "--no-progress", "--bounds"]  # fmt: skip
    arguments += [f"{kind}={low}:{high}" for kind, (low, high) in BOUNDS.items()]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(arguments)
    return code, out.getvalue(), err.getvalue(), paths


def test_cli_json_has_the_issue_shape_and_recovers_the_soil(cli_fit):
    code, out, err, paths = cli_fit
    assert code == 0
    document = json.loads(out)
    assert set(document) == {"soil", "misfit_dB", "misfit_dB_by_distance", "noise_dB",
                             "evaluations", "seconds", "method"}  # fmt: skip
    (layer,) = document["soil"]["layers"]
    assert set(layer) == {"thickness", "shear_wave_velocity", "damping", "poisson_ratio"}
    assert set(document["soil"]["halfspace"]) == {"shear_wave_velocity", "damping"}
    assert set(document["misfit_dB_by_distance"]) == {"3", "6", "12", "24"}
    truth = {"thickness": 8.0, "shear_wave_velocity": 200.0, "damping": 0.025}
    for key, value in truth.items():
        entry = layer[key]
        assert set(entry) == {"value", "interval"}
        assert abs(entry["value"] / value - 1.0) < 0.05
        assert entry["interval"][0] <= value <= entry["interval"][1]
    halfspace = document["soil"]["halfspace"]["shear_wave_velocity"]
    assert abs(halfspace["value"] / 700.0 - 1.0) < 0.10
    assert halfspace["interval"][0] <= 700.0 <= halfspace["interval"][1]
    assert layer["poisson_ratio"]["interval"] == [1 / 3, 1 / 3]  # fixed
    assert document["misfit_dB"] <= ADEQUATE * document["noise_dB"]
    assert "within their noise" in err
    for path in paths.values():
        assert path.is_file()


def test_site_toml_round_trips_through_load_soil_and_predict(cli_fit, capsys):
    *_, paths = cli_fit
    soil = load_soil(paths["site.toml"])
    assert soil == load_soil(str(paths["site.toml"]))
    assert soil.halfspace.density == 2300.0
    ensemble = json.loads(paths["models.json"].read_text())["models"]
    best = ensemble[0]["soil"]
    assert best["layers"][0]["thickness"] == soil.layers[0].thickness  # exact floats
    assert all(model["misfit_dB"] >= ensemble[0]["misfit_dB"] for model in ensemble)
    grid = railvib.BandGrid(points_per_band=2)  # coarse: the soil's tables are new
    prediction = railvib.predict(scenario="standard", soil=soil, speed=30.0, distance=10.0,
                                 grid=grid)  # fmt: skip
    assert main(["predict", "--soil", str(paths["site.toml"]), "--speed", "30", "--distance",
                 "10", "--format", "json", "--points-per-band", "2"]) == 0  # fmt: skip
    bands = json.loads(capsys.readouterr().out)["bands"]
    np.testing.assert_allclose([b["v_total_m_per_s"] for b in bands], prediction.total, rtol=1e-12)
    other = railvib.predict(scenario="standard", speed=30.0, distance=10.0, grid=grid)
    assert not np.allclose(prediction.total, other.total, rtol=0.05)  # the soil was used


def test_sweep_with_the_fitted_soil_equals_predict(cli_fit):
    pytest.importorskip("distributed")
    *_, paths = cli_fit
    result = railvib.sweep(scenario="standard", speed=30.0, distance=10.0, points_per_band=2,
                           stiffness_scatter=0.5, soil=paths["site.toml"], workers=1)  # fmt: skip
    prediction = railvib.predict(scenario="standard", soil=load_soil(paths["site.toml"]),
                                 speed=30.0, distance=10.0, stiffness_scatter=0.5,
                                 grid=railvib.BandGrid(points_per_band=2))  # fmt: skip
    np.testing.assert_allclose(result.values["v_total_m_per_s"][0, 0, 0], prediction.total,
                               rtol=1e-12)  # fmt: skip


def test_wrong_fixed_poisson_ratio_is_flagged(tmp_path, capsys):
    """ν = 0.45 in the data, fixed at 0.25 in the fit: the misfit is well above the noise, and
    the command line says so in words."""
    truth = LayeredSoil(
        layers=(Layer(thickness=8.0, shear_wave_velocity=200.0, poisson_ratio=0.45),),
        halfspace=HalfSpace(shear_wave_velocity=700.0),
    )
    csv = write_csv(synthetic(truth, 1.0, seed=31), tmp_path / "hammer.csv")
    arguments = ["fit-soil", str(csv), "--poisson", "0.25", "--shared-damping", "--seed", "2",
                 "--restarts", "1", "--generations", "20", "--no-progress", "--bounds"]  # fmt: skip
    arguments += [f"{kind}={low}:{high}" for kind, (low, high) in BOUNDS.items()]
    assert main(arguments) == 0
    table = capsys.readouterr().out
    assert "does not explain the data" in table
    ratio = float(table.split(" x noise")[0].rsplit("= ", 1)[1])
    assert ratio > ADEQUATE


# ------------------------------------------------------------------------------------------
# Bad input: file, line and column named, exit code 2, nothing written
# ------------------------------------------------------------------------------------------

GOOD = "distance_m,frequency_Hz,mobility_m_per_s_per_N\n3,10,1e-8\n5,10,5e-9\n"


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("distance_m,mobility_m_per_s_per_N\n3,1e-8\n5,1e-8\n",
         "line 1: missing column 'frequency_Hz'"),
        ("distance_m,frequency_Hz\n3,10\n5,10\n", "line 1: needs exactly one value column"),
        ("distance_m,frequency_Hz,mobility_mm_per_s_per_N\n3,10,1\n",
         "line 1, column 3: unknown column"),
        (GOOD + "7,10,-1e-9\n", "line 4, column 3 (mobility_m_per_s_per_N): must lie in (0, inf)"),
        (GOOD + "7,10,0\n", "line 4, column 3 (mobility_m_per_s_per_N): must lie in (0, inf)"),
        (GOOD + "7,nan,1e-9\n", "line 4, column 2 (frequency_Hz): 'nan' is not a finite number"),
        (GOOD + "inf,10,1e-9\n", "line 4, column 1 (distance_m): 'inf' is not a finite number"),
        (GOOD + "7,10\n", "line 4, column 3: expected 3 columns"),
        (GOOD + "3,10,1e-9\n", "line 4, column 2 (frequency_Hz): distance 3.0 m and frequency"),
        ("distance_m,frequency_Hz,compliance_m_per_N\n3,10,1e-8\n3,20,1e-9\n",
         "rows at two distances"),
        ("distance_m,frequency_Hz,transfer_mobility_dB_re_1uin_s_lbf\n3,10,x\n5,10,1\n",
         "line 2, column 3 (transfer_mobility_dB_re_1uin_s_lbf): 'x' is not a finite number"),
        ("distance_m,frequency_Hz,mobility_m_per_s_per_N,std_dB\n3,10,1e-8,0\n5,10,1e-8,1\n",
         "line 2, column 4 (std_dB): must lie in (0, inf) dB"),
        ("distance_m,frequency_Hz,mobility_m_per_s_per_N,band\n3,10,1e-8,octave\n5,10,1e-8,narrow\n",
         "line 2, column 4 (band): must be narrow or third-octave"),
    ],
)  # fmt: skip
def test_bad_transfer_csv_is_refused_by_file_line_and_column(tmp_path, capsys, text, fragment):
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError) as error:
        read_transfer_csv(path)
    assert str(error.value).startswith(str(path))
    assert fragment in str(error.value)
    output = tmp_path / "site.toml"
    assert main(["fit-soil", str(path), "--output", str(output), "--no-progress"]) == 2
    assert fragment in capsys.readouterr().err
    assert not output.exists()


def test_missing_file_and_bad_options_exit_2_before_any_work(tmp_path, capsys):
    csv = tmp_path / "hammer.csv"
    csv.write_text(GOOD, encoding="utf-8")
    assert main(["fit-soil", str(tmp_path / "none.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["fit-soil", str(csv), "--output", str(tmp_path / "no" / "site.toml")]) == 2
    assert "folder does not exist" in capsys.readouterr().err
    for option, fragment in (
        (["--layers", "4"], "--layers must be an integer in [1, 3], got 4"),
        (["--density", "2000"], "densities needs 2 values"),
        (["--bounds", "thickness=5:1"], "bounds['thickness'] must be 0 < low < high"),
        (["--noise-dB", "0"], "--noise-dB must lie in (0, inf) dB"),
    ):
        assert main(["fit-soil", str(csv), "--no-progress", *option]) == 2
        assert fragment in capsys.readouterr().err


def test_levels_and_linear_magnitudes_read_alike(tmp_path):
    """FTA's dB re 1 µin/s per lbf and a linear mobility give the same SI level."""
    linear = tmp_path / "linear.csv"
    linear.write_text(GOOD, encoding="utf-8")
    levels = [float(20.0 * np.log10(v / FTA_MOBILITY_REFERENCE)) for v in (1e-8, 5e-9)]
    fta = tmp_path / "fta.csv"
    fta.write_text("distance_m,frequency_Hz,transfer_mobility_dB_re_1uin_s_lbf\n"
                   f"3,10,{levels[0]!r}\n5,10,{levels[1]!r}\n")  # fmt: skip
    np.testing.assert_allclose(read_transfer_csv(fta).level, read_transfer_csv(linear).level)
    assert FTA_MOBILITY_REFERENCE == pytest.approx(25.4e-9 / 4.4482216152605)


def test_band_values_average_the_model_over_the_band():
    """A third-octave row is 10 log10 of the mean |H|² over its band, not |H| at its centre."""
    data = synthetic(ONE_LAYER, 0.0, seed=0, frequencies=np.array([10.0, 12.5]))
    problem = fit_problem(data, layers=1, densities=(2000.0, 2300.0))
    bands = fit_problem(
        TransferData(**{**data.__dict__, "band": np.ones(data.level.size, dtype=bool)}),
        layers=1, densities=(2000.0, 2300.0),
    )  # fmt: skip
    u = problem.space.coordinates(ONE_LAYER)
    narrow, _ = problem.evaluate(u)
    banded, _ = bands.evaluate(u)
    assert np.abs(narrow).max() < 0.02  # the exact model at the centre: the fit's kernel, 1e-3
    edges = 10.0 ** np.array([-0.05, 0.05])
    f = np.linspace(10.0 * edges[0], 10.0 * edges[1], 401)
    exact = ONE_LAYER.point_load_transfer(3.0, f) * 2j * np.pi * f
    mean_level = 10.0 * np.log10(np.mean(np.abs(exact) ** 2))
    assert abs(banded[0] + data.level[0] - mean_level) < 0.05


# ------------------------------------------------------------------------------------------
# Options of the misfit: level offset, dispersion, increasing velocities; --soil wiring
# ------------------------------------------------------------------------------------------


def test_level_offset_is_the_weighted_mean_difference():
    """Data 6 dB above the model (an uncalibrated force transducer): the free offset is 6 dB
    and the true soil's residuals vanish with it (up to the kernel's 1e-3)."""
    data = synthetic(ONE_LAYER, 0.0, seed=0)
    shifted = TransferData(**{**data.__dict__, "level": data.level + 6.0})
    problem = fit_problem(shifted, layers=1, densities=(2000.0, 2300.0), level_offset=True)
    residuals, offset = problem.evaluate(problem.space.coordinates(ONE_LAYER))
    assert offset == pytest.approx(6.0, abs=0.01)
    assert np.abs(residuals).max() < 0.02


def test_dispersion_rows_join_the_misfit(tmp_path):
    from railvib.io.transfer_data import read_dispersion_csv

    f = np.array([8.0, 12.0, 20.0, 40.0])
    velocity = ONE_LAYER.fundamental_mode_velocity(f)
    path = tmp_path / "dispersion.csv"
    rows = "".join(f"{a!r},{b!r}\n" for a, b in zip(f.tolist(), velocity.tolist(), strict=True))
    path.write_text("frequency_Hz,phase_velocity_m_per_s\n" + rows, encoding="utf-8")
    data = synthetic(ONE_LAYER, 0.0, seed=0)
    problem = fit_problem(data, layers=1, densities=(2000.0, 2300.0), dispersion=path,
                          dispersion_weight=4.0)  # fmt: skip
    residuals, _ = problem.evaluate(problem.space.coordinates(ONE_LAYER))
    assert residuals.size == data.level.size + f.size
    assert np.abs(residuals[-f.size :]).max() < 1e-6  # the true soil's own mode
    slower = LayeredSoil(layers=(Layer(thickness=8.0, shear_wave_velocity=190.0),),
                         halfspace=ONE_LAYER.halfspace)  # fmt: skip
    residuals, _ = problem.evaluate(problem.space.coordinates(slower))
    expected = 2.0 * (slower.fundamental_mode_velocity(f) - velocity) / (0.03 * velocity)
    np.testing.assert_allclose(residuals[-f.size :], expected, rtol=1e-9)
    bad = tmp_path / "bad.csv"
    bad.write_text("frequency_Hz,phase_velocity_m_per_s\n8,-100\n12,200\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"line 2, column 2 \(phase_velocity_m_per_s\)"):
        read_dispersion_csv(bad)


def test_increasing_velocities_refuse_a_softer_halfspace():
    data = synthetic(ONE_LAYER, 0.0, seed=0)
    problem = fit_problem(data, layers=1, densities=(2000.0, 2300.0), increasing=True)
    inverted = LayeredSoil(
        layers=(Layer(thickness=8.0, shear_wave_velocity=700.0),),
        halfspace=HalfSpace(shear_wave_velocity=200.0, density=2300.0),
    )
    assert problem.score(problem.space.coordinates(inverted))[0] >= 1e9
    assert problem.score(problem.space.coordinates(ONE_LAYER))[0] < 1.0


@pytest.mark.parametrize("command", [["predict"], ["assess"], ["sweep", "--speed", "30"]])
def test_soil_option_refuses_a_missing_file_before_any_work(command, tmp_path, capsys):
    missing = tmp_path / "none.toml"
    assert main([*command, "--soil", str(missing)]) == 2
    assert f"soil file {str(missing)!r} does not exist" in capsys.readouterr().err
