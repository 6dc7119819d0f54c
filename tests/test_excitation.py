"""Excitation inputs (issue 15): roughness spectra, measured axle-box accelerations, CSV errors."""

import json
import re

import numpy as np
import pytest

import railvib
from railvib.engine.excitation import resolve_excitation
from railvib.io.measured import load_roughness, read_axle_box_csv, read_roughness_csv
from railvib.physics.bands import band_centres, nominal_centres
from railvib.physics.excitation import RoughnessSpectrum, unevenness_bands
from railvib.physics.irregularity import IrregularitySpectra
from railvib.physics.passage import BandGrid
from railvib.physics.soil import HalfSpace
from railvib.shells import cli

SPEED = 160 / 3.6
CENTRES = band_centres()
NOMINAL = nominal_centres()

#: ISO 3095:2013, 6.2.5, Figure 2: reference-track rail roughness limit, dB re 1 µm, per
#: nominal one-third-octave wavelength band (m); typed from the cited table, not from
#: models/roughness/iso3095.toml.
ISO3095_LIMIT = {
    0.4: 17.1, 0.315: 15.0, 0.25: 13.0, 0.2: 11.0, 0.16: 9.0, 0.125: 7.0, 0.1: 4.9, 0.08: 2.9,
    0.063: 0.9, 0.05: -1.1, 0.04: -3.2, 0.0315: -5.0, 0.025: -5.6, 0.02: -6.2, 0.016: -6.8,
    0.0125: -7.4, 0.01: -8.0, 0.008: -8.6, 0.0063: -9.2, 0.005: -9.8, 0.004: -10.4,
    0.00315: -11.0,
}  # fmt: skip


@pytest.fixture(scope="module")
def case():
    """A fast case: the standard track on a Winkler fit of the 200 m/s soil, 8 points/band."""
    return dict(
        speed=SPEED,
        distance=[5.0, 20.0],
        track=railvib.ballast_track(),
        soil=HalfSpace(shear_wave_velocity=200.0),
        support="winkler",
        grid=BandGrid(points_per_band=8),
    )


@pytest.fixture(scope="module")
def paper(case):
    return railvib.predict(**case)


# --------------------------------------------------------------------------- roughness levels
def test_iso3095_file_holds_the_cited_table():
    spectrum = load_roughness("iso3095")
    assert (
        dict(zip(spectrum.wavelength.tolist(), spectrum.level.tolist(), strict=True))
        == ISO3095_LIMIT
    )
    assert "ISO 3095:2013" in spectrum.source


@pytest.mark.parametrize("wavelength", [0.4, 0.315, 0.2, 0.1, 0.05, 0.01, 0.00315])
def test_iso3095_band_unevenness_is_the_table_level(wavelength):
    """A band whose wavelength v_T/f is a table wavelength gets r = 1 µm · 10^(L/20)."""
    spectrum = load_roughness("iso3095")
    f = CENTRES[-1:]
    speed = f[0] * wavelength  # the band sees exactly this wavelength
    s = unevenness_bands(spectrum, f, speed, paper=np.zeros(1))
    assert s[0] == pytest.approx(1e-6 * 10 ** (ISO3095_LIMIT[wavelength] / 20), rel=1e-12)


def test_level_is_linear_in_log_wavelength_between_table_points():
    spectrum = load_roughness("iso3095")
    between = np.sqrt(0.4 * 0.315)  # half-way in lg λ
    expected_db = 0.5 * (17.1 + 15.0)
    assert spectrum.rms(between) == pytest.approx(1e-6 * 10 ** (expected_db / 20), rel=1e-12)


def test_long_wavelengths_keep_formula_26_short_ones_are_refused():
    spectrum = load_roughness("iso3095")
    bands = IrregularitySpectra().bands(CENTRES, SPEED)
    s = unevenness_bands(spectrum, CENTRES, SPEED, bands.unevenness)
    longer = SPEED / CENTRES > 0.4
    np.testing.assert_array_equal(s[longer], bands.unevenness[longer])
    assert np.all(s[~longer] != bands.unevenness[~longer])
    short = RoughnessSpectrum(wavelength=[1.0, 0.5], level=[20.0, 14.0], name="short.csv")
    with pytest.raises(ValueError, match=r"short\.csv reaches down to 0\.5 m only.*251\.2 Hz band"):
        unevenness_bands(short, CENTRES, SPEED, bands.unevenness)


# --------------------------------------------------------------------------- "paper" unchanged
def test_paper_reproduces_todays_results_exactly(case, paper):
    """unevenness="paper" takes the unchanged code path: bit-identical results."""
    assert (
        resolve_excitation({"unevenness": "paper", "axle_box_acceleration": None}, n_bands=25)
        is None
    )
    explicit = railvib.predict(unevenness="paper", **case)
    for name in ("total", "static", "dynamic", "quasi_static", "scattered", "dynamic_load"):
        np.testing.assert_array_equal(getattr(explicit, name), getattr(paper, name))
    assert explicit.settings == paper.settings
    assert "excitation" not in paper.settings


def test_a_spectrum_equal_to_formula_26_gives_the_paper_results(case, paper):
    """The roughness route, fed formula 26 itself as levels, reproduces the paper route."""
    wavelength = np.geomspace(50.0, 0.05, 200)
    level = 20 * np.log10(0.01e-3 * wavelength / 1.2 / 1e-6)  # s_W1 (λ/λ_1), dB re 1 µm
    spectrum = RoughnessSpectrum(wavelength=wavelength, level=level, name="formula 26")
    p = railvib.predict(unevenness=spectrum, **case)
    np.testing.assert_allclose(p.dynamic, paper.dynamic, rtol=1e-9)
    np.testing.assert_array_equal(p.static, paper.static)
    assert p.settings["unevenness"] == "formula 26"


def test_iso3095_changes_only_the_unevenness_bands_it_covers(case, paper):
    p = railvib.predict(unevenness="iso3095", **case)
    covered = SPEED / CENTRES <= 0.4
    np.testing.assert_array_equal(p.dynamic[:, ~covered], paper.dynamic[:, ~covered])
    np.testing.assert_array_equal(p.dynamic_load[~covered], paper.dynamic_load[~covered])
    # the limit lies 6.5 dB above formula 26 at 0.1-0.4 m, so the unevenness part grows ~2.1x
    ratio = p.dynamic_load_components["unevenness"] / paper.dynamic_load_components["unevenness"]
    assert np.all((ratio[covered] > 1.9) & (ratio[covered] < 2.3))


# --------------------------------------------------------------------------- axle-box route
@pytest.mark.parametrize("mass", [1500.0, 2200.0])
def test_constant_band_acceleration_gives_m_w_times_a(case, mass):
    """§5.1 / formula 1: a rigid wheelset's contact force is its inertia force m_W a."""
    a = np.full(25, 0.7)
    p = railvib.predict(axle_box_acceleration=a, wheelset_mass=mass, **case)
    np.testing.assert_allclose(p.dynamic_load, mass * 0.7, rtol=1e-12)
    assert list(p.dynamic_load_components) == ["axle_box"]
    assert p.settings["excitation"] == "axle_box_acceleration"


def test_axle_box_loads_reach_the_soil_like_the_irregularity_loads(case, paper):
    """Feeding the paper route's own wheel acceleration F_b/m_W back in gives its loads, and its
    ground vibration up to the in-band shape of |H_V|² (taken flat on the axle-box route): the
    train's line spectrum |X|² weights the two shapes differently inside a band (up to ~25 %
    here), but on average over the bands the normalisation is the same (geometric mean 1)."""
    a = paper.dynamic_load / 1500.0
    p = railvib.predict(axle_box_acceleration=a, **case)
    np.testing.assert_allclose(p.dynamic_load, paper.dynamic_load, rtol=1e-12)
    ratio = p.dynamic / paper.dynamic
    assert np.all(np.abs(np.log(ratio)) < np.log(1.3))
    np.testing.assert_allclose(np.exp(np.mean(np.log(ratio), axis=-1)), 1.0, atol=0.02)
    np.testing.assert_array_equal(p.static, paper.static)


def test_axle_box_route_is_linear_and_band_local(case):
    a = np.zeros(25)
    a[NOMINAL == 31.5] = 1.0
    one = railvib.predict(axle_box_acceleration=a, **case)
    two = railvib.predict(axle_box_acceleration=2 * a, **case)
    band = NOMINAL == 31.5
    assert np.all(one.dynamic[:, ~band] == 0.0) and np.all(one.dynamic[:, band] > 0.0)
    np.testing.assert_allclose(two.dynamic, 2 * one.dynamic, rtol=1e-12)


def test_passage_signal_takes_the_axle_box_loads():
    """The time signal's dynamic part has predict's axle-box dynamic bands (1 % from 1.6 Hz)."""
    kwargs = dict(scenario="standard", speed=SPEED, distance=10.0, support="winkler")
    a = np.full(25, 0.5)
    expected = railvib.predict(axle_box_acceleration=a, **kwargs)
    s = railvib.passage_signal(axle_box_acceleration=a, seed=2, **kwargs)
    bands = railvib.physics.bands.band_values_from_signal(
        s.dynamic, s.sampling_rate, n_fft=8 * s.time.size
    )
    keep = NOMINAL >= 1.6
    np.testing.assert_allclose(bands[keep], expected.dynamic[keep], rtol=0.01)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(unevenness="nope"), r"unevenness must be one of 'paper', 'iso3095'.*'nope'"),
        (dict(unevenness=3), r"unevenness must be one of"),
        (dict(axle_box_acceleration=np.ones(24)), r"25 band values.*shape \(24,\)"),
        (dict(axle_box_acceleration=-np.ones(25)), r"axle_box_acceleration must lie in \[0"),
        (dict(axle_box_acceleration=np.full(25, 2e4)), r"\[0, 10000\] m/s²"),
        (dict(axle_box_acceleration=np.ones(25), unevenness="iso3095"), r"not both"),
    ],
)
def test_bad_excitation_arguments_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        railvib.predict(speed=SPEED, scenario="standard", **kwargs)


def _write(tmp_path, text, name="rough.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_roughness_csv_with_header_and_comments(tmp_path):
    path = _write(tmp_path, "wavelength_m,level_dB\n# measured\n0.2, 10\n\n0.1,4.5\n0.05,-1\n")
    spectrum = read_roughness_csv(path)
    np.testing.assert_array_equal(spectrum.wavelength, [0.2, 0.1, 0.05])
    np.testing.assert_array_equal(spectrum.level, [10.0, 4.5, -1.0])
    p = railvib.predict(
        speed=SPEED, scenario="standard", support="winkler", unevenness=str(path),
        grid=BandGrid(points_per_band=4),
    )  # fmt: skip
    assert p.settings["unevenness"] == "rough.csv"


@pytest.mark.parametrize(
    "text, where",
    [
        ("0.2,10\n0.1,abc\n", ", line 2, column 2: 'abc' is not a finite number"),
        ("0.2,10\n0.1,4,7\n", ", line 2, column 3: expected 2 columns, got 3"),
        ("0.2,10\n0.1\n", ", line 2, column 1: expected 2 columns, got 1"),
        ("lambda,L\n0.2,10\n-0.1,4\n", ", line 3, column 1: wavelength must lie in (0, inf) m"),
        ("0.2,10\n0.1,99\n", ", line 2, column 2: level must lie in [-60, 80] dB"),
        ("0.2,10\n0.2,9\n", ", line 2, column 1: wavelength 0.2 m was already given on line 1"),
        ("0.2,nan\n0.1,4\n", ", line 1, column 2: 'nan' is not a finite number"),
        ("# only one\n0.2,10\n", ": needs at least 2 rows"),
    ],
)
def test_roughness_csv_errors_name_file_line_and_column(tmp_path, text, where):
    path = _write(tmp_path, text)
    with pytest.raises(ValueError, match=re.escape(f"{path}{where}")):
        read_roughness_csv(path)


def test_missing_roughness_file_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"roughness file '.*absent\.csv' does not exist"):
        railvib.predict(speed=SPEED, scenario="standard", unevenness=str(tmp_path / "absent.csv"))


def test_axle_box_csv(tmp_path):
    rows = "\n".join(f"{f:g},{0.1 * (i + 1):g}" for i, f in enumerate(NOMINAL))
    a = read_axle_box_csv(_write(tmp_path, "f_Hz,a_m_per_s2\n" + rows, "a.csv"), NOMINAL)
    np.testing.assert_allclose(a, 0.1 * np.arange(1, 26))
    bad = rows.replace("\n40,", "\n41.5,")
    with pytest.raises(ValueError, match=r"a\.csv, line 17, column 1: band centre must be 40 Hz"):
        read_axle_box_csv(_write(tmp_path, bad, "a.csv"), NOMINAL)
    with pytest.raises(ValueError, match=r"a\.csv, line 3, column 2: acceleration must lie in"):
        read_axle_box_csv(_write(tmp_path, "1,0.1\n1.25,0.1\n1.6,-2\n", "a.csv"), NOMINAL)
    with pytest.raises(ValueError, match=r"a\.csv: needs 25 rows.*got 2"):
        read_axle_box_csv(_write(tmp_path, "1,0.1\n1.25,0.1\n", "a.csv"), NOMINAL)


# --------------------------------------------------------------------------- CLI
FAST = ["predict", "--support", "winkler", "--points-per-band", "4", "--distance", "10"]


def test_cli_unevenness_and_axle_box_options(tmp_path, capsys):
    assert cli.main([*FAST, "--unevenness", "iso3095", "--format", "json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["settings"]["unevenness"] == "iso3095"
    values = ["0.6"] * 25
    assert cli.main([*FAST, "--axle-box-acceleration", *values, "--format", "json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    loads = [row["F_dynamic_N"] for row in payload["bands"]]
    np.testing.assert_allclose(loads, 1500.0 * 0.6, rtol=1e-12)
    rows = "\n".join(f"{f:g},0.6" for f in NOMINAL)
    path = _write(tmp_path, rows, "axle.csv")
    assert cli.main([*FAST, "--axle-box-acceleration", str(path)]) == 0
    assert "dynamic loads from: axle_box_acceleration" in capsys.readouterr().out


@pytest.mark.parametrize(
    "options, message",
    [
        (["--unevenness", "nope"], "unevenness must be one of"),
        (["--axle-box-acceleration", "1", "2"], "needs 25 band values"),
        (["--axle-box-acceleration", *["1"] * 24, "x"], "not a number: 'x'"),
    ],
)
def test_cli_refuses_bad_excitation_with_exit_2(options, message, capsys):
    assert cli.main([*FAST, *options]) == 2
    assert message in capsys.readouterr().err


def test_cli_names_the_bad_csv_cell(tmp_path, capsys):
    path = _write(tmp_path, "0.2,10\n0.1,x\n")
    out = tmp_path / "out.json"
    assert cli.main([*FAST, "--unevenness", str(path), "--output", str(out)]) == 2
    assert f"{path}, line 2, column 2" in capsys.readouterr().err
    assert not out.exists()


def test_passage_signal_with_paper_is_unchanged():
    kwargs = dict(scenario="standard", speed=SPEED, distance=10.0, support="winkler", seed=4)
    default = railvib.passage_signal(**kwargs)
    explicit = railvib.passage_signal(unevenness="paper", **kwargs)
    np.testing.assert_array_equal(explicit.velocity, default.velocity)


def test_malformed_roughness_file_is_named(tmp_path, monkeypatch):
    folder = tmp_path / "roughness"
    folder.mkdir()
    (folder / "bad.toml").write_text('wavelength = [0.2, 0.1]\nlevel = "loud"\n')
    (folder / "odd.toml").write_text("wavelength = [0.2, 0.1]\nlevel = [1, 2]\ncolour = 3\n")
    monkeypatch.setenv("RAILVIB_MODELS", str(tmp_path))
    with pytest.raises(ValueError, match=r"bad\.toml: level: must be an array of numbers"):
        load_roughness("bad")
    with pytest.raises(ValueError, match=r"odd\.toml: unknown key 'colour'"):
        load_roughness("odd")
    with pytest.raises(ValueError, match=r"unknown roughness spectrum 'iso3095'.*bad, odd"):
        load_roughness("iso3095")
