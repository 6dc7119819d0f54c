"""railvib.uncertainty and ``railvib uncertainty``: samples, statistics, sensitivity, bad specs.

The runs are small (the standard half-space scenario, 4 points per band, a 600 Hz passage, a few
samples) and share one 2-worker cluster through its scheduler address; one run uses its own
1-worker local cluster, so both ways of running are covered. Every expected number is computed
here from railvib.predict / railvib.passage_signal or from the samples file, not copied from a
run. No wall-clock time is asserted (benchmarks/bench_uncertainty.py prints them).
"""

from __future__ import annotations

import csv
import dataclasses
import importlib.util
import io
import json

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")
pytest.importorskip("SALib")

import railvib  # noqa: E402
from railvib.analyses.assess import kb_fmax, load_criteria  # noqa: E402
from railvib.analyses.uncertainty import _samples, _summary, read_spec, uncertainty  # noqa: E402
from railvib.analyses.uncertainty._spec import draw  # noqa: E402
from railvib.analyses.uncertainty._summary import ranking, sensitivity  # noqa: E402
from railvib.shells.cli import main  # noqa: E402

POINTS = 4
RATE = 600.0  # Hz, above twice the top band's upper edge
DISTANCES = [8.0, 20.0]
SPEED_KMH = 120.0
#: Trains by the hour (0-23 h): 120 trains 06-22 h and 20 at night (examples/timetable_site_w.csv).
TIMETABLE = [2, 2, 2, 2, 2, 3, 7, 8, 8, 7, 7, 7, 7, 8, 7, 7, 8, 8, 8, 8, 7, 8, 4, 3]
ASSESSMENT = {"timetable": TIMETABLE, "area": "residential"}
#: The unevenness level dominates (12 dB of range), the scatter hardly varies.
VARY = {
    "unevenness_offset_dB": {"distribution": "uniform", "low": -6.0, "high": 6.0},
    "stiffness_scatter": {"distribution": "uniform", "low": 0.45, "high": 0.55},
}
SAMPLES = 8
SEED = 3


def spec(**changes) -> dict:
    base = {
        "scenario": "standard",
        "speed_kmh": SPEED_KMH,
        "distance": DISTANCES,
        "points_per_band": POINTS,
        "sampling_rate": RATE,
        "assessment": ASSESSMENT,
        "vary": VARY,
    }
    return {k: v for k, v in {**base, **changes}.items() if v is not None}  # None: left out


@pytest.fixture(scope="module")
def cluster():
    """Two local worker processes shared by the tests that name its scheduler."""
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as local:
        yield local


@pytest.fixture(scope="module")
def one_worker():
    """The spec on its own local cluster of 1 worker."""
    return uncertainty(spec(), samples=SAMPLES, seed=SEED, workers=1)


@pytest.fixture(scope="module")
def two_workers(cluster, tmp_path_factory):
    """The same spec and seed through the command line, on the 2-worker cluster."""
    folder = tmp_path_factory.mktemp("cli")
    path = folder / "spec.toml"
    path.write_text(_toml(spec()), encoding="utf-8")
    outputs = ["--samples-output", "samples.csv", "--output", "summary.csv", "--plot", "fan.png"]
    if importlib.util.find_spec("xarray") is not None:
        outputs += ["--netcdf", "u.nc"]
    stdout = io.StringIO()
    import contextlib

    with contextlib.redirect_stdout(stdout), _chdir(folder):
        code = main(
            ["uncertainty", str(path), "--samples", str(SAMPLES), "--seed", str(SEED),
             "--scheduler", cluster.scheduler_address, "--format", "json", "--no-progress",
             *outputs]
        )  # fmt: skip
    assert code == 0
    return {"payload": json.loads(stdout.getvalue()), "folder": folder}


def _toml(data: dict) -> str:
    lines, tables = [], []
    for key, value in data.items():
        if isinstance(value, dict):
            tables.append((key, value))
        else:
            lines.append(f"{key} = {json.dumps(value)}")
    for name, table in tables:
        lines.append(f"[{name}]")
        for key, value in table.items():
            if isinstance(value, dict):
                inner = ", ".join(f"{k} = {json.dumps(v)}" for k, v in value.items())
                lines.append(f"{key} = {{ {inner} }}")
            else:
                lines.append(f"{key} = {json.dumps(value)}")
    return "\n".join(lines) + "\n"


class _chdir:
    def __init__(self, folder):
        self.folder = folder

    def __enter__(self):
        import os

        self.before = os.getcwd()
        os.chdir(self.folder)

    def __exit__(self, *exc):
        import os

        os.chdir(self.before)


def rows_of(text: str) -> list[dict]:
    return list(csv.DictReader(io.StringIO(text)))


def scaled_irregularities(offset_db: float):
    base = railvib.load_scenario("standard").irregularities
    return dataclasses.replace(
        base, unevenness_amplitude=base.unevenness_amplitude * 10.0 ** (offset_db / 20.0)
    )


# --------------------------------------------------------------------------- reproducibility
def test_the_same_seed_gives_the_same_numbers_on_1_and_2_workers(one_worker, two_workers):
    payload = two_workers["payload"]
    assert payload["workers"] == 2 and one_worker.workers == 1
    mine = json.loads(json.dumps(one_worker.payload()))  # the floats as JSON writes them
    for key in ("seconds", "workers"):
        mine.pop(key), payload.pop(key)
    assert mine == payload
    written = (two_workers["folder"] / "samples.csv").read_text(encoding="utf-8")
    assert written == one_worker.samples_csv()
    summary = (two_workers["folder"] / "summary.csv").read_text(encoding="utf-8")
    assert summary == one_worker.summary_csv()
    assert (two_workers["folder"] / "fan.png").stat().st_size > 10_000


def test_the_json_has_the_issues_shape(one_worker):
    p = one_worker.payload()
    assert p["samples"] == SAMPLES and p["seed"] == SEED and p["distance_m"] == DISTANCES
    bands = len(p["band_centre_Hz"])
    for key in ("mean", "p5", "p50", "p95"):
        assert np.shape(p["v_total_m_per_s"][key]) == (len(DISTANCES), bands)
    for name in ("v_rms_m_per_s", "kb_fmax", "vdb_max"):
        assert all(len(p[name][k]) == len(DISTANCES) for k in ("p5", "p50", "p95"))
    assert "DIN 4150-2 KB_Fmax (night) > A_u" in p["exceedance"]
    assert {"FTA 2018 VdB_max", "NS 8176 v_w_max", "DIN 4150-2 KB_FTr (day)"} <= set(
        p["exceedance"]
    )
    assert {"SBR-B V_eff,max (evening)", "BS 6472-1 VDV (night) > possible"} <= set(p["exceedance"])
    assert p["not_judged"] == {}  # the timetable gives every period
    assert p["trains"]["SBR-B"] == {"day": 90.0, "evening": 27.0, "night": 23.0}
    assert set(p["exceedance"]) == set(p["exceedance_interval"])
    for key, fractions in p["exceedance"].items():
        for fraction, (low, high) in zip(fractions, p["exceedance_interval"][key], strict=True):
            assert 0.0 <= low <= fraction <= high <= 1.0 or low <= fraction <= high
    assert set(p["sensitivity"]) == set(VARY)
    json.dumps(p, allow_nan=False)  # no NaN or inf anywhere


# --------------------------------------------------------------------------- against predict
def test_an_all_fixed_spec_gives_predicts_spectra(cluster):
    fixed = {
        "unevenness_offset_dB": {"distribution": "fixed", "value": 2.0},
        "stiffness_scatter": {"distribution": "fixed", "value": 0.3},
    }
    result = uncertainty(spec(vary=fixed), samples=3, seed=1, scheduler=cluster.scheduler_address)
    expected = railvib.predict(
        scenario="standard",
        irregularities=scaled_irregularities(2.0),
        speed=SPEED_KMH / 3.6,
        stiffness_scatter=0.3,
        distance=DISTANCES,
        grid=railvib.BandGrid(points_per_band=POINTS),
    )
    s = result.summary
    for name, attribute in (("v_total_m_per_s", "total"), ("v_static_m_per_s", "static")):
        for key in ("p5", "p50", "p95", "mean"):
            np.testing.assert_allclose(s[name][key], getattr(expected, attribute), rtol=1e-9)
    for key in ("p5", "p50", "p95"):
        np.testing.assert_allclose(s["v_rms_m_per_s"][key], expected.v_rms, rtol=1e-9)
    assert s["sensitivity"] == {}  # nothing varied


def test_sampled_inputs_are_recomputed_by_predict_from_the_samples_file(one_worker):
    rows = rows_of(one_worker.samples_csv())
    assert len(rows) == SAMPLES * len(DISTANCES)
    for row in (rows[0], rows[-1]):
        offset, scatter = float(row["unevenness_offset_dB"]), float(row["stiffness_scatter"])
        x = float(row["distance_m"])
        arguments = {
            "scenario": "standard",
            "irregularities": scaled_irregularities(offset),
            "speed": SPEED_KMH / 3.6,
            "stiffness_scatter": scatter,
            "grid": railvib.BandGrid(points_per_band=POINTS),
        }
        prediction = railvib.predict(**arguments, distance=x)
        assert float(row["v_rms_m_per_s"]) == pytest.approx(prediction.v_rms, rel=1e-12)
        signal = railvib.passage_signal(
            **arguments, distance=x, seed=int(row["passage_seed"]), sampling_rate=RATE
        )
        kb = kb_fmax(np.asarray(signal.velocity), signal.sampling_rate)
        assert float(row["kb_fmax"]) == pytest.approx(kb, rel=1e-12)


def test_statistics_equal_those_of_the_samples_file(one_worker):
    rows = rows_of(one_worker.samples_csv())
    s = one_worker.summary
    din = load_criteria("din4150_2")
    for j, x in enumerate(DISTANCES):
        mine = [r for r in rows if float(r["distance_m"]) == x]
        column = {k: np.array([float(r[k]) for r in mine]) for k in mine[0] if k != "distance_m"}
        for key, name in (("v_rms_m_per_s", "v_rms_m_per_s"), ("kb_fmax", "kb_fmax")):
            for p in (5, 50, 95):
                assert s[name][f"p{p}"][j] == pytest.approx(np.percentile(column[key], p))
        kb = column["kb_fmax"]
        for period in ("day", "night"):
            guide = din.guide("rail", "residential", period)
            rated = column[f"kb_ftr_{period}"]
            failing = (kb > guide.A_o) | ((kb > guide.A_u) & (rated > guide.A_r))
            key = f"DIN 4150-2 KB_Fmax ({period})"
            assert s["exceedance"][key][j] == pytest.approx(failing.mean())
            assert s["exceedance"][f"{key} > A_u"][j] == pytest.approx((kb > guide.A_u).mean())
            assert s["exceedance"][f"{key} > A_o"][j] == pytest.approx((kb > guide.A_o).mean())
        _, criterion = load_criteria("fta_2018").criterion(2, 140.0)
        fta = (column["vdb_max"] > criterion).mean()
        assert s["exceedance"]["FTA 2018 VdB_max"][j] == pytest.approx(fta)
        limit = load_criteria("ns8176").limit("C")
        ns = (column["v_w_max_m_per_s"] > limit).mean()
        assert s["exceedance"]["NS 8176 v_w_max"][j] == pytest.approx(ns)
        sbr = load_criteria("sbr_b")
        for period in ("day", "evening", "night"):
            g = sbr.limits("dwelling", "new", period)
            rated = column[f"v_per_mm_per_s_{period}"]  # V_eff,max = KB_Fmax mm/s
            failing = (kb > g.A2) | ((kb > g.A1) & (rated > g.A3))
            key = f"SBR-B V_eff,max ({period})"
            assert s["exceedance"][key][j] == pytest.approx(failing.mean())
            assert s["exceedance"][f"{key} > A1"][j] == pytest.approx((kb > g.A1).mean())
        for period, n, top in (("day", 117, 0.4), ("night", 23, 0.2)):
            one = column["vdv_m_per_s1_75"]
            np.testing.assert_allclose(column[f"vdv_{period}"], n**0.25 * one, rtol=1e-12)
            key = f"BS 6472-1 VDV ({period}) > low probability"
            assert s["exceedance"][key][j] == pytest.approx((n**0.25 * one > top).mean())


def test_verdicts_without_their_trains_are_named_not_judged():
    """DIN 4150-2's counts only: SBR-B's and BS 6472-1's period verdicts are left out and named;
    without any counts DIN's and FTA's too; the count-free keys stay; a night without trains
    has no failing sample."""
    kb = np.array([[0.05, 0.3, 0.8]])  # <= A_u; between A_u and A_o; by night above A_o = 0.6
    numbers = {"kb_fmax": kb, "vdb_max": kb * 100, "v_w_max_m_per_s": kb * 1e-3}
    only_din = read_spec(spec(assessment={"passages_day": 10, "passages_night": 0}))
    limits = _summary.guides(only_din.assessment)
    numbers.update({"kb_ftr_day": np.full_like(kb, 0.2), "kb_ftr_night": np.zeros_like(kb)})
    failing, not_judged = _summary.flags(numbers, limits)
    np.testing.assert_array_equal(failing["DIN 4150-2 KB_Fmax (day)"], [[False, True, True]])
    assert not failing["DIN 4150-2 KB_Fmax (night)"].any()  # no trains at night
    np.testing.assert_array_equal(failing["DIN 4150-2 KB_Fmax (night) > A_o"], [[0, 0, 1]])
    assert "SBR-B V_eff,max (day)" not in failing and "SBR-B V_eff,max (day) > A1" in failing
    assert "timetable" in not_judged["SBR-B V_eff,max (evening)"]
    assert "timetable" in not_judged["BS 6472-1 VDV (night)"]
    none = _summary.guides(read_spec(spec(assessment={})).assessment)
    failing, not_judged = _summary.flags(numbers, none)
    for key in ("DIN 4150-2 KB_Fmax (day)", "DIN 4150-2 KB_FTr (night)", "FTA 2018 VdB_max"):
        assert key in not_judged and key not in failing
    assert "passages_night or timetable" in not_judged["DIN 4150-2 KB_FTr (night)"]
    assert "DIN 4150-2 KB_Fmax (day) > A_u" in failing and "NS 8176 v_w_max" in failing


# --------------------------------------------------------------------------- sensitivity
def test_a_confidence_the_bootstrap_cannot_give_is_none_not_zero():
    """8 samples: SALib's bootstrap of the third input's S1 meets a resample without variance
    (its half-width NaN, with a RuntimeWarning); it is reported as None, without the warning,
    and the other inputs keep their finite half-widths."""
    import json
    import warnings

    rng = np.random.default_rng(0)
    x = rng.uniform(size=(8, 3))
    y = x[:, 0] + 0.1 * rng.normal(size=8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        indices = sensitivity(("a", "b", "c"), x, {"y": y[:, None]}, seed=1)
    assert indices["c"]["y"]["S1_conf"] == [None]
    assert all(0.0 < indices[n]["y"]["S1_conf"][0] < np.inf for n in "ab")
    assert np.isfinite(indices["c"]["y"]["S1"][0])
    json.dumps(indices, allow_nan=False)


def test_sensitivity_ranks_the_dominant_input_first(one_worker):
    """12 dB of unevenness level against +-0.05 of scatter: the level decides v_rms."""
    indices = one_worker.summary["sensitivity"]
    for j in range(len(DISTANCES)):
        assert ranking(indices, "v_rms_m_per_s", j)[0] == "unevenness_offset_dB"


def test_rbd_fast_finds_the_input_a_known_model_depends_on():
    from scipy.stats import qmc

    x = qmc.LatinHypercube(3, rng=np.random.default_rng(5)).random(64)
    y = np.column_stack([np.sin(2.0 * x[:, 2]) + 0.05 * x[:, 0], np.full(64, 2.0)])
    indices = sensitivity(("a", "b", "c"), x, {"y": y}, seed=1)
    assert ranking(indices, "y", 0)[0] == "c"
    assert indices["c"]["y"]["S1"][0] > 0.8 > 0.2 > indices["b"]["y"]["S1"][0]
    assert all(indices[n]["y"]["S1"][1] == 0.0 for n in "abc")  # a constant output


# --------------------------------------------------------------------------- soil ensemble
def test_a_soil_ensemble_is_the_soils_distribution(cluster, tmp_path):
    soils = [
        {"halfspace": {"shear_wave_velocity": 200.0}},
        {"halfspace": {"shear_wave_velocity": 260.0, "damping": 0.03}},
    ]
    path = tmp_path / "models.json"
    models = [{"soil": soil, "misfit_dB": 1.0 + i} for i, soil in enumerate(soils)]
    path.write_text(json.dumps({"models": models}), encoding="utf-8")
    one = {"stiffness_scatter": {"distribution": "fixed", "value": 0.5}}
    result = uncertainty(
        spec(vary=one, distance=[8.0]), samples=2, seed=2, soil_ensemble=path,
        scheduler=cluster.scheduler_address,
    )  # fmt: skip
    rows = rows_of(result.samples_csv())
    assert sorted(int(r["soil_model"]) for r in rows) == [0, 1]  # one per stratum
    for row in rows:
        model = soils[int(row["soil_model"])]["halfspace"]
        expected = railvib.predict(
            scenario="standard",
            soil=railvib.HalfSpace(**model),
            speed=SPEED_KMH / 3.6,
            distance=8.0,
            grid=railvib.BandGrid(points_per_band=POINTS),
        )
        assert float(row["v_rms_m_per_s"]) == pytest.approx(expected.v_rms, rel=1e-12)


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ({"model": []}, '"models"'),
        ({"models": [{"soil": {"layers": []}}]}, "needs a halfspace"),
        ({"models": [{"soil": {"halfspace": {"vs": 200.0}}}]}, "models[0].soil.halfspace"),
        (
            {"models": [{"soil": {"halfspace": {"shear_wave_velocity": -1.0}}}]},
            "shear_wave_velocity",
        ),
    ],
)
def test_a_bad_soil_ensemble_is_refused(content, fragment):
    one = {"stiffness_scatter": {"distribution": "uniform", "low": 0.2, "high": 0.5}}
    with pytest.raises(ValueError, match=None) as caught:
        read_spec(spec(vary=one), soil_ensemble=content)
    assert fragment in str(caught.value)


def test_soil_inputs_and_an_ensemble_are_not_both_taken():
    vary = {"halfspace_damping": {"distribution": "uniform", "low": 0.02, "high": 0.04}}
    ensemble = {"models": [{"soil": {"halfspace": {"shear_wave_velocity": 200.0}}}]}
    with pytest.raises(ValueError, match="halfspace_damping: the soil is drawn from"):
        read_spec(spec(vary=vary), soil_ensemble=ensemble)


# --------------------------------------------------------------------------- bad specs
def _uniform(low, high):
    return {"distribution": "uniform", "low": low, "high": high}


BAD_SPECS = [
    ({"speed": 30.0}, "speed: unknown key"),
    ({"scenario": "nowhere"}, "scenario: "),
    ({"vary": {"rain": _uniform(0, 1)}}, "[vary] rain: unknown input"),
    ({"vary": {"layer1_thickness": _uniform(9, 13)}}, "has 0 layer(s)"),
    ({"scenario": "site_w", "vary": {"layer2_thickness": _uniform(1, 2)}}, "has 1 layer(s)"),
    ({"vary": {"stiffness_scatter": {"distribution": "beta", "a": 1}}}, "one of fixed, uniform"),
    ({"vary": {"stiffness_scatter": _uniform(0.6, 0.2)}}, "low must be below high"),
    ({"vary": {"stiffness_scatter": {"distribution": "normal", "mean": 0.3}}}, "takes mean, std"),
    (
        {"vary": {"speed_kmh": {"distribution": "lognormal", "median": 100, "cov": -1}}},
        "[vary] speed_kmh.cov: must be > 0",
    ),
    ({"vary": {"stiffness_scatter": {"distribution": "fixed", "value": "x"}}}, "finite number"),
    ({"vary": {"speed_kmh": _uniform(100, 120)}}, "speed_kmh: given both"),
    ({"vary": {"axle_box_offset_dB": _uniform(-3, 3)}}, "needs axle_box_acceleration"),
    ({"assessment": {"area": "moon"}}, "[assessment] area: area must be one of"),
    ({"assessment": {"passages_night": 5000}}, "[assessment] passages_night: must lie in"),
    ({"assessment": {"trains": 3}}, "[assessment] trains: unknown key"),
    ({"assessment": {"timetable": [1] * 23}}, "[assessment] timetable: trains must hold 24"),
    ({"assessment": {"timetable": "no.csv"}}, "[assessment] timetable: timetable file"),
    (
        {"assessment": {"timetable": [1] * 24, "passages_day": 3}},
        "[assessment] timetable: give either timetable or passages_day",
    ),
    ({"assessment": {"sbr_situation": "old"}}, "[assessment] sbr_situation: sbr_situation must"),
    ({"assessment": {"bs6472_building": "barn"}}, "[assessment] bs6472_building: bs6472_building"),
    ({"distance": [10.0, -1.0]}, "distance: must be > 0 m"),
    ({"sampling": "grid"}, "sampling: must be 'lhs' or 'sobol'"),
    ({"points_per_band": 0}, "points_per_band: must be an integer"),
    ({"unevenness": "nothing"}, "unevenness: unevenness must be one of"),
]


@pytest.mark.parametrize(("changes", "fragment"), BAD_SPECS)
def test_a_bad_spec_is_refused_with_its_key(changes, fragment):
    data = spec(**changes)
    with pytest.raises(ValueError) as caught:
        read_spec(data)
    assert fragment in str(caught.value)


@pytest.mark.parametrize(
    ("changes", "fragment"),
    [
        (  # some samples below the FMU's 1 m/s
            {
                "speed_kmh": None,
                "vary": {"speed_kmh": {"distribution": "normal", "mean": 8.0, "std": 4.0}},
            },
            "speed_kmh must lie in [3.6,",
        ),
        (
            {
                "scenario": "site_w",
                "vary": {"layer1_thickness": {"distribution": "normal", "mean": 1.0, "std": 3.0}},
            },  # fmt: skip
            "layer1_thickness: thickness must lie in (0, inf) m",
        ),
        (
            {"vary": {"stiffness_scatter": {"distribution": "normal", "mean": 0.5, "std": 0.3}}},
            "stiffness_scatter must lie in [0, 0.95]",
        ),
        (  # a sample that makes the train supersonic on the sampled soil
            {"vary": {"halfspace_shear_wave_velocity": _uniform(20.0, 300.0)}},
            "railvib models subsonic trains",
        ),
    ],
)
def test_a_sample_outside_the_case_layers_ranges_is_refused_before_any_work(
    changes, fragment, monkeypatch
):
    def no_cluster(*args, **kwargs):
        raise AssertionError("a cluster was started")

    monkeypatch.setattr(_samples, "run", no_cluster)
    with pytest.raises(ValueError) as caught:
        uncertainty(spec(**changes), samples=64, seed=1, workers=1)
    message = str(caught.value)
    assert "sample " in message and "outside the case layer's ranges" in message
    assert fragment in message


def test_a_bad_spec_file_exits_2_and_writes_nothing(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('scenario = "standard"\nspeed_kmh = 100\n[vary]\nlayer1_damping = 3\n')
    with _chdir(tmp_path):
        code = main(["uncertainty", "bad.toml", "--output", "s.csv", "--samples-output", "x.csv"])
    assert code == 2
    assert "bad.toml: [vary] layer1_damping: " in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_sobol_needs_a_power_of_2_and_draws_seeded_points():
    checked = read_spec(spec(sampling="sobol"))
    first, _ = draw(checked, 8, seed=4)
    again, _ = draw(checked, 8, seed=4)
    assert np.array_equal(first, again) and first.shape == (8, 2)
    assert np.all((first[:, 1] >= 0.45) & (first[:, 1] <= 0.55))
    with pytest.raises(ValueError, match="power of 2"):
        draw(checked, 6, seed=4)


# --------------------------------------------------------------------------- failures
def test_a_failing_sample_is_named_with_its_inputs_and_the_others_kept():
    from railvib.analyses.uncertainty import _collect

    checked = read_spec(spec())
    _, rows = draw(checked, 2, seed=1)
    good = checked.arguments(rows[1])
    bad = {**good, "stiffness_scatter": 2.0}  # refused by predict on the worker
    settings = {"distances": DISTANCES, "sampling_rate": RATE,
                "trains": _summary.trains(checked.assessment)}  # fmt: skip
    results = _samples.run_samples([(0, bad, 1), (1, good, 1)], settings)
    assert results[0][1] is None and "stiffness_scatter" in results[0][2]
    assert results[1][2] is None
    values, failures = _collect(checked, 2, rows, {i: (v, m) for i, v, m in results})
    assert list(failures) == [0]
    assert "sample 0 (unevenness_offset_dB = " in failures[0]
    assert np.all(np.isfinite(values["kb_fmax"][1])) and np.all(np.isnan(values["kb_fmax"][0]))


# --------------------------------------------------------------------------- excitation inputs
def test_the_level_offsets_scale_the_excitation_as_stated():
    """+6 dB: a roughness spectrum's levels + 6 dB, the paper's s_W1 and measured axle-box
    accelerations times 10^(6/20)."""
    from railvib.engine.excitation import roughness_spectrum

    offset = {"unevenness_offset_dB": {"distribution": "fixed", "value": 6.0}}
    checked = read_spec(spec(vary=offset, unevenness="iso3095"))
    shifted = checked.arguments({"unevenness_offset_dB": 6.0})["unevenness"]
    np.testing.assert_allclose(shifted.level, roughness_spectrum("iso3095").level + 6.0)
    paper = read_spec(spec(vary=offset)).arguments({"unevenness_offset_dB": 6.0})
    assert paper["irregularities"] == scaled_irregularities(6.0)
    bands = [0.1 * (i + 1) for i in range(25)]
    box = {"axle_box_offset_dB": {"distribution": "uniform", "low": -3.0, "high": 3.0}}
    measured = read_spec(spec(vary=box, axle_box_acceleration=bands))
    arguments = measured.arguments({"axle_box_offset_dB": 6.0})
    np.testing.assert_allclose(arguments["axle_box_acceleration"], np.array(bands) * 10**0.3)
    assert "unevenness" not in arguments and "irregularities" not in arguments
