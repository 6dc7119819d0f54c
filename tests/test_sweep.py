"""railvib.sweep and ``railvib sweep``: Dask sweeps equal railvib.predict case by case.

Small clusters (one worker process), few cases and 4 points per band keep this fast; no
wall-clock times are asserted.
"""

from __future__ import annotations

import csv
import importlib.util
import io
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

import railvib  # noqa: E402
from railvib.analyses.sweep import COLUMNS, FMU_COLUMNS, LOAD_COLUMN  # noqa: E402
from railvib.io.models import load_scenario, load_soil  # noqa: E402
from railvib.physics.passage import BandGrid  # noqa: E402
from railvib.shells.cli import main  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from fmu_helpers import ROOT  # noqa: E402

SPEEDS = (30.0, 40.0)  # m/s
DISTANCES = (8.0, 15.0)  # m
SCATTERS = (0.3,)
POINTS = 4


@pytest.fixture(scope="module")
def cluster():
    """One local worker process shared by the tests that name its scheduler."""
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as local:
        yield local


@pytest.fixture(scope="module")
def swept(cluster):
    return railvib.sweep(
        scenario="standard",
        speed=SPEEDS,
        distance=DISTANCES,
        stiffness_scatter=SCATTERS,
        points_per_band=POINTS,
        scheduler=cluster.scheduler_address,
    )


def direct(case, points=POINTS):
    return railvib.predict(
        scenario=load_scenario("standard"),
        speed=case.speed,
        distance=case.distance,
        stiffness_scatter=case.stiffness_scatter,
        grid=BandGrid(points_per_band=points),
    )


def assert_case_equal(result, case, prediction, names):
    where = result._position(case)
    expected = {name: getattr(prediction, attribute) for name, attribute in COLUMNS}
    expected[LOAD_COLUMN] = prediction.dynamic_load
    for name in names:
        np.testing.assert_allclose(
            result.values[name][where], expected[name], rtol=1e-9, atol=0.0, err_msg=name
        )


def test_sweep_equals_predict_case_by_case(swept):
    assert not swept.failures
    assert len(swept.cases) == len(SPEEDS) * len(DISTANCES) * len(SCATTERS)
    seen = {(c.speed, c.distance, c.stiffness_scatter) for c in swept.cases}
    assert seen == {(v, x, q) for v in SPEEDS for x in DISTANCES for q in SCATTERS}
    for case in swept.cases:
        names = [name for name, _ in COLUMNS] + [LOAD_COLUMN]
        assert_case_equal(swept, case, direct(case), names)


def test_tidy_rows_one_per_case_and_band(swept):
    rows = list(csv.DictReader(io.StringIO(swept.csv())))
    assert len(rows) == len(swept.cases) * len(swept.band_centres)
    assert list(rows[0]) == swept.columns
    for name in ("speed_m_per_s", "distance_m", "band_centre_Hz", "v_total_m_per_s", "F_dynamic_N"):
        assert name in rows[0]
    first = rows[0]
    case = swept.cases[int(first["case"])]
    assert float(first["speed_km_per_h"]) == pytest.approx(case.speed * 3.6, rel=1e-15)
    # CSV floats are repr-exact
    assert float(first["v_total_m_per_s"]) == swept.values["v_total_m_per_s"][0, 0, 0, 0]


def test_netcdf_dataset_holds_the_same_values(swept):
    xarray = pytest.importorskip("xarray")
    dataset = swept.dataset()
    assert isinstance(dataset, xarray.Dataset)
    assert dict(dataset.sizes) == {
        "speed": len(SPEEDS),
        "distance": len(DISTANCES),
        "stiffness_scatter": len(SCATTERS),
        "band_centre": 25,
    }
    value = dataset["v_total_m_per_s"].sel(speed=SPEEDS[1], distance=DISTANCES[0]).values[0]
    np.testing.assert_array_equal(value, swept.values["v_total_m_per_s"][1, 0, 0])


def test_a_failing_case_is_named_and_the_others_are_kept(cluster, tmp_path, capsys):
    bad_speed = SPEEDS[1]

    def break_one_speed(speed=bad_speed):
        import sys

        import railvib.analyses.sweep  # noqa: F401

        module = sys.modules["railvib.analyses.sweep"]
        original = module._evaluate

        def evaluate(v, x, q, settings):
            if v == speed:
                raise RuntimeError("injected failure")
            return original(v, x, q, settings)

        evaluate.original = original
        module._evaluate = evaluate

    def restore():
        import sys

        module = sys.modules["railvib.analyses.sweep"]
        module._evaluate = getattr(module._evaluate, "original", module._evaluate)

    with distributed.Client(cluster.scheduler_address) as client:
        client.run(break_one_speed)
        try:
            result = railvib.sweep(
                scenario="standard",
                speed=SPEEDS,
                distance=DISTANCES[:1],
                points_per_band=POINTS,
                scheduler=cluster.scheduler_address,
            )
            output = tmp_path / "sweep.csv"
            code = main(
                ["sweep", "--scenario", "standard", "--speed", *map(str, SPEEDS),
                 "--distance", str(DISTANCES[0]), "--points-per-band", str(POINTS),
                 "--scheduler", cluster.scheduler_address, "--output", str(output),
                 "--no-progress"]
            )  # fmt: skip
        finally:
            client.run(restore)
    failed = [c for c in result.cases if c.speed == bad_speed]
    assert set(result.failures) == {c.index for c in failed}
    message = result.failures[failed[0].index]
    assert f"speed {bad_speed * 3.6:g} km/h" in message and "injected failure" in message
    kept = [c for c in result.cases if c.speed != bad_speed]
    for case in kept:
        assert_case_equal(result, case, direct(case), [LOAD_COLUMN, "v_total_m_per_s"])
    assert np.all(np.isnan(result.values["v_total_m_per_s"][1]))
    assert code == 1
    error = capsys.readouterr().err
    assert "injected failure" in error and f"{bad_speed * 3.6:g} km/h" in error
    rows = list(csv.DictReader(output.open()))
    assert {float(r["speed_m_per_s"]) for r in rows} == {SPEEDS[0]}
    assert len(rows) == 25 * len(kept)


def test_cli_on_a_local_cluster_writes_csv_netcdf_and_plot(tmp_path):
    pytest.importorskip("matplotlib")
    output, netcdf, plot = tmp_path / "s.csv", tmp_path / "s.nc", tmp_path / "s.png"
    has_xarray = importlib.util.find_spec("xarray") is not None
    code = main(
        ["sweep", "--scenario", "standard", "--speed-kmh", "108", "144", "--distance", "8",
         "--scatter", "0.3", "--points-per-band", str(POINTS), "--workers", "1",
         "--output", str(output), "--plot", str(plot), "--plot-band", "10", "--no-progress",
         *(["--netcdf", str(netcdf)] if has_xarray else [])]
    )  # fmt: skip
    assert code == 0
    rows = list(csv.DictReader(output.open()))
    assert len(rows) == 2 * 25
    for row in (rows[0], rows[25 + 10]):  # the CSV's values are the predictions of its cases
        speed = float(row["speed_m_per_s"])
        prediction = railvib.predict(
            scenario=load_scenario("standard"),
            speed=speed,
            distance=8.0,
            stiffness_scatter=0.3,
            grid=BandGrid(points_per_band=POINTS),
        )
        band = list(prediction.nominal_centres).index(float(row["band_centre_Hz"]))
        assert float(row["v_total_m_per_s"]) == pytest.approx(prediction.total[band], rel=1e-9)
    if has_xarray:
        import xarray

        with xarray.open_dataset(netcdf, engine="scipy") as dataset:
            assert dataset["v_total_m_per_s"].shape == (2, 1, 1, 25)
    assert plot.stat().st_size > 1000
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.parametrize(
    ("arguments", "fragment"),
    [
        (["--speed-kmh", "5000"], "--speed-kmh must lie in [3.6, 612) km/h"),  # case layer
        (["--scatter", "1.2"], "--scatter must lie in [0, 0.95]"),
        (["--distance", "-3"], "distance"),
        (["--workers", "0"], "workers"),
        (["--points-per-band", "0"], "--points-per-band"),
        (["--scenario", "no_such_scenario"], "no_such_scenario"),
        (["--fmu", "missing.fmu"], "fmu must name an existing .fmu file"),
        (["--plot", "out.txt"], "--plot must end in one of"),
        (["--output", "no/such/folder/s.csv"], "folder does not exist"),
        (["--plot", "p.png", "--plot-band", "11"], "--plot-band must be a nominal band centre"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(arguments, fragment, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    if "--plot-band" in arguments:  # checked after the run: make the run cheap and local
        module = sys.modules["railvib.analyses.sweep"]
        monkeypatch.setattr(module, "_client", _NoCluster)
        monkeypatch.setattr(module, "_run", _fake_run)
    code = main(["sweep", "--speed-kmh", "100", "--distance", "10", *arguments, "--no-progress"])
    assert code == 2
    error = capsys.readouterr().err
    assert fragment in error
    assert not list(tmp_path.iterdir())  # nothing written


def test_both_workers_and_scheduler_are_refused(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["sweep", "--workers", "1", "--scheduler", "tcp://127.0.0.1:1"])
    assert exit_info.value.code == 2
    with pytest.raises(ValueError, match="not both"):
        railvib.sweep(speed=30.0, distance=8.0, workers=1, scheduler="tcp://127.0.0.1:1")


def test_plot_without_matplotlib_is_one_line_and_exit_2(capsys, monkeypatch, tmp_path):
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name)
    )
    code = main(["sweep", "--speed-kmh", "100", "--plot", str(tmp_path / "p.png")])
    assert code == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and "needs matplotlib (for --plot)" in error[0]
    assert "pip install 'railvib[plot]'" in error[0]


def test_fmu_sweep_equals_the_library(built_fmu, tmp_path, monkeypatch):
    """The same cases through RailVib.fmu (fmpy, one extraction per worker) give the same
    numbers as railvib.predict."""
    fmu = built_fmu
    # a temporary folder of this test's own (the worker processes inherit TMPDIR): another
    # process's FMU sweep on this machine makes railvib-fmu-* folders in the shared one
    private = tmp_path / "tmp"
    private.mkdir()
    monkeypatch.setenv("TMPDIR", str(private))
    monkeypatch.setattr(tempfile, "tempdir", None)
    assert Path(tempfile.gettempdir()) == private
    folders = set(private.glob("railvib-fmu-*"))
    result = railvib.sweep(
        scenario="standard", speed=SPEEDS, distance=DISTANCES[:1], workers=1, fmu=fmu
    )
    assert not result.failures
    assert result.source == "fmu:RailVib.fmu"
    assert set(result.values) == {*FMU_COLUMNS, LOAD_COLUMN}
    for case in result.cases:
        assert_case_equal(result, case, direct(case, points=16), [*FMU_COLUMNS, LOAD_COLUMN])
    # the worker's one extraction folder is removed when the worker closes
    assert set(private.glob("railvib-fmu-*")) <= folders
    # soil= sets the FMU's String parameter soil (issue 21), a soil file by its absolute path
    # (a name goes through unchanged: tests/test_fmu.py sets one)
    site = tmp_path / "site.toml"
    site.write_text((ROOT / "models" / "soils" / "site_w.toml").read_text(), encoding="utf-8")
    sited = railvib.sweep(scenario="standard", speed=SPEEDS[:1], distance=DISTANCES[:1],
                          workers=1, fmu=fmu, soil=site)  # fmt: skip
    assert not sited.failures, sited.failures
    (case,) = sited.cases
    wanted = railvib.predict(scenario=load_scenario("standard"), soil=load_soil("site_w"),
                             speed=case.speed, distance=case.distance,
                             stiffness_scatter=case.stiffness_scatter)  # fmt: skip
    assert_case_equal(sited, case, wanted, [*FMU_COLUMNS, LOAD_COLUMN])
    with pytest.raises(ValueError, match="an FMU sweep takes the soil as a name"):
        railvib.sweep(scenario="standard", speed=SPEEDS[:1], distance=DISTANCES[:1], fmu=fmu,
                      soil=load_soil("site_w"))  # fmt: skip


# --------------------------------------------------------------------------- helpers
class _NoCluster:
    def __init__(self, *args):
        pass

    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return None


def _fake_run(distributed_module, client, plan, report):
    """Every case 'computed' as ones (for argument checks that come after the run)."""
    ones = np.ones(len(plan.band_centres))
    names = [n for n, _ in COLUMNS] + [LOAD_COLUMN]
    return {case.index: ({n: ones for n in names}, None) for case in plan.cases}


def test_local_workers_keep_glibcs_adaptive_allocator(monkeypatch):
    """Dask would start them with MALLOC_TRIM_THRESHOLD_=65536 (a fixed mmap threshold, 1.7x
    slower cold predictions); railvib's local cluster leaves it unset, and keeps a user's."""
    import os

    from railvib.analyses.sweep import _client

    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    with _client(distributed, 1, None) as client:
        seen = client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
    assert list(seen.values()) == [None]
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "1048576")
    with _client(distributed, 1, None) as client:
        seen = client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
    assert list(seen.values()) == ["1048576"]
