"""Tests of railvib.io.models: the named parameter sets in models/ and their loader."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from railvib.io.buildings import load_building
from railvib.io.models import (
    KINDS,
    Scenario,
    list_models,
    load_scenario,
    load_soil,
    load_track,
    load_vehicle,
    model_names,
    models_directory,
    using_models,
)
from railvib.physics.building import Building
from railvib.physics.irregularity import IrregularitySpectra
from railvib.physics.pulses import ExcitationPoints
from railvib.physics.soil import HalfSpace, LayeredSoil
from railvib.physics.track import ballast_track
from railvib.physics.vehicle import Vehicle

KMH = 1.0 / 3.6
SOURCE_MODELS = Path(__file__).resolve().parent.parent / "models"

EXPECTED = {
    "tracks": [
        "ballast",
        "ballast_100ei",
        "ballast_10ei",
        "ballast_mat_soft",
        "ballast_mat_stiff",
        "ballast_rigid_pads",
        "ballast_usp_10",
        "ballast_usp_160",
        "ballast_usp_20",
        "ballast_usp_40",
        "ballast_usp_80",
        "floating_slab_12hz",
        "floating_slab_16hz",
        "floating_slab_8hz",
        "slab_track",
    ],
    "soils": ["appendix_a1", "homogeneous_150", "homogeneous_200", "homogeneous_300", "site_w"],
    "vehicles": ["standard_train"],
    "scenarios": ["site_w", "standard"],
    "buildings": ["flats_masonry_4storey", "house_masonry_2storey", "rc_frame_6storey"],
}
LOADERS = {
    "tracks": load_track,
    "soils": load_soil,
    "vehicles": load_vehicle,
    "scenarios": load_scenario,
    "buildings": load_building,
}


@pytest.fixture(autouse=True)
def _source_models(monkeypatch):
    """Every test reads the source tree's models/ unless it points RAILVIB_MODELS elsewhere."""
    monkeypatch.setenv("RAILVIB_MODELS", str(SOURCE_MODELS))


@pytest.fixture
def models_copy(tmp_path, monkeypatch):
    """A private copy of models/ that a test may break, selected through RAILVIB_MODELS."""
    copy = tmp_path / "models"
    shutil.copytree(SOURCE_MODELS, copy, ignore=shutil.ignore_patterns("*.md"))
    monkeypatch.setenv("RAILVIB_MODELS", str(copy))
    return copy


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def _error(load, name: str) -> str:
    with pytest.raises(ValueError) as caught:
        load(name)
    return str(caught.value)


# ----------------------------------------------------------------------------------------------
# Every file loads, and the listing shows them all
# ----------------------------------------------------------------------------------------------


def test_listing_holds_every_set_with_a_description():
    listing = list_models()
    assert list(listing) == [*KINDS, "criteria", "roughness"]
    for kind, names in EXPECTED.items():
        assert list(listing[kind]) == sorted(names)
        for description in listing[kind].values():
            assert description and "\n" not in description


def test_listing_covers_every_folder_of_models():
    """`railvib models` claims to show what models/ holds: every folder but the generated
    tables/, with every TOML file in it (criteria/ and roughness/ were left out)."""
    listing = list_models()
    folders = {path.name for path in models_directory().iterdir() if path.is_dir()}
    assert folders - {"tables", "__pycache__"} <= set(listing)
    for kind in folders - {"tables", "__pycache__"}:
        files = {path.stem for path in (models_directory() / kind).glob("*.toml")}
        assert set(listing[kind]) == files, kind


def test_model_names_are_those_of_the_listing_without_reading_a_file(tmp_path):
    for kind, names in list_models().items():
        assert model_names(kind) == list(names), kind
    with pytest.raises(ValueError, match="kind must be one of"):
        model_names("scenario")
    # names only: a file that is not TOML is named, not read (list_models refuses it)
    shutil.copytree(SOURCE_MODELS, tmp_path / "models", ignore=shutil.ignore_patterns("tables"))
    (tmp_path / "models" / "scenarios" / "broken.toml").write_text("not = [toml")
    with using_models(tmp_path / "models"):
        assert "broken" in model_names("scenarios")
        with pytest.raises(ValueError, match="broken"):
            list_models()


def test_every_file_loads():
    kinds = {
        "tracks": object,
        "soils": HalfSpace | LayeredSoil,
        "vehicles": Vehicle,
        "buildings": Building,
    }
    for kind in KINDS:
        files = sorted((SOURCE_MODELS / kind).glob("*.toml"))
        assert [path.stem for path in files] == sorted(EXPECTED[kind])
        for path in files:
            model = LOADERS[kind](path.stem)
            if kind == "scenarios":
                assert isinstance(model, Scenario)
                assert model.source == path
            else:
                assert isinstance(model, kinds[kind])


def test_directory_comes_from_the_environment_or_beside_the_package(monkeypatch, tmp_path):
    assert models_directory() == SOURCE_MODELS
    monkeypatch.delenv("RAILVIB_MODELS")
    assert models_directory() == SOURCE_MODELS  # the source tree: models/ beside railvib/
    monkeypatch.setenv("RAILVIB_MODELS", str(tmp_path / "nowhere"))
    with pytest.raises(FileNotFoundError, match="RAILVIB_MODELS"):
        models_directory()


def test_directory_in_an_fmu_and_in_an_installed_prefix(monkeypatch, tmp_path):
    import railvib.io.models as module

    monkeypatch.delenv("RAILVIB_MODELS")
    resources = tmp_path / "resources"  # an FMU: railvib/ and models/ side by side
    shutil.copytree(SOURCE_MODELS, resources / "models")
    monkeypatch.setattr(module, "__file__", str(resources / "railvib" / "io" / "models.py"))
    assert models_directory() == resources / "models"
    prefix = tmp_path / "prefix"  # an installed wheel: <prefix>/share/railvib/models
    shutil.copytree(SOURCE_MODELS, prefix / "share" / "railvib" / "models")
    monkeypatch.setattr(
        module, "__file__", str(tmp_path / "site-packages" / "railvib" / "io" / "x.py")
    )
    monkeypatch.setattr(module.sys, "prefix", str(prefix))
    assert models_directory() == prefix / "share" / "railvib" / "models"
    shutil.rmtree(prefix)
    with pytest.raises(FileNotFoundError, match="no railvib models directory"):
        models_directory()


# ----------------------------------------------------------------------------------------------
# The values are the paper's (numbers written here from the paper and the reading notes)
# ----------------------------------------------------------------------------------------------


def test_tracks_are_the_factory_with_the_papers_variants():
    assert load_track("ballast") == ballast_track()
    assert load_track("ballast_rigid_pads") == ballast_track(rail_pad_stiffness=math.inf)
    assert math.isinf(load_track("ballast_rigid_pads").couplings[0].stiffness)
    for stiffness in (10, 20, 40, 80, 160):  # MN/m, paper Figs. 4b and 5
        assert load_track(f"ballast_usp_{stiffness}") == ballast_track(
            sleeper_pad_stiffness=stiffness * 1e6
        )
    for factor in (10, 100):  # paper Fig. 7e, f
        track = load_track(f"ballast_{factor}ei")
        assert track == ballast_track(bending_stiffness_factor=factor)
        assert track.levels[0].bending_stiffness == pytest.approx(factor * 2 * 6.4e6)


def test_standard_track_has_the_papers_numbers():
    track = load_track("ballast")
    rail, sleeper = track.levels[0], track.levels[1]
    assert rail.bending_stiffness == pytest.approx(2 * 6.4e6)  # two UIC 60 rails, N m^2
    assert rail.mass == pytest.approx(2 * 60.0)  # kg/m
    assert track.sleeper_spacing == pytest.approx(0.6)  # m
    assert sleeper.mass == pytest.approx(340.0 / 0.6)  # 340 kg every 0.6 m
    assert track.couplings[0].stiffness == pytest.approx(2 * 3e8 / 0.6)  # two pads per sleeper


def test_soils_have_the_papers_numbers():
    for velocity in (150.0, 200.0, 300.0):
        soil = load_soil(f"homogeneous_{velocity:.0f}")
        assert isinstance(soil, HalfSpace)
        assert soil.shear_wave_velocity == velocity
        assert soil.poisson_ratio == pytest.approx(1.0 / 3.0, rel=1e-15)
        assert soil.density == 2000.0
        assert soil.damping == 0.025
    site_w = load_soil("site_w")  # paper section 5.2
    assert isinstance(site_w, LayeredSoil)
    (layer,) = site_w.layers
    assert (layer.thickness, layer.shear_wave_velocity) == (11.0, 270.0)
    assert site_w.halfspace.shear_wave_velocity == 1000.0
    appendix = load_soil("appendix_a1")  # paper Fig. A1
    (layer,) = appendix.layers
    assert (layer.thickness, layer.shear_wave_velocity, layer.damping) == (4.0, 125.0, 0.025)
    assert (appendix.halfspace.shear_wave_velocity, appendix.halfspace.damping) == (350.0, 0.025)


def test_standard_train_has_the_papers_numbers():
    train = load_vehicle("standard_train")
    assert train.wheelset_mass == 1500.0  # kg
    assert train.axle_load == 100e3  # N
    assert train.bogie_axle_distance == 2.5  # m
    assert train.axle_count == 40
    assert train.bogie_count == 20
    assert train.train_length == pytest.approx(250.0)  # m
    assert train == Vehicle()


def test_scenarios_have_the_papers_cases():
    standard = load_scenario("standard")  # paper section 4
    assert standard.name == "standard"
    assert standard.track == ballast_track()
    assert isinstance(standard.soil, HalfSpace)
    assert standard.soil.shear_wave_velocity == 200.0
    assert standard.vehicle == Vehicle()
    assert standard.irregularities == IrregularitySpectra()  # section 5.1, formula 26
    assert standard.irregularities.support_amplitude == pytest.approx(0.02e-3)
    assert standard.irregularities.sleeper_amplitude == pytest.approx(0.012e-3)
    assert standard.points == ExcitationPoints(spacing=0.6, length=100.0)
    assert standard.speeds == pytest.approx((160 * KMH,))
    assert standard.distances == (3.0, 5.0, 10.0)

    site_w = load_scenario("site_w")  # paper section 5
    assert site_w.track == ballast_track()
    assert site_w.soil == load_soil("site_w")
    assert site_w.speeds == pytest.approx(tuple(v * KMH for v in (63, 80, 100, 125, 160)))
    assert site_w.distances == (3.0, 5.0, 10.0, 20.0, 30.0)


# ----------------------------------------------------------------------------------------------
# Broken copies: the message names the file, the key and the problem
# ----------------------------------------------------------------------------------------------


def test_malformed_toml_names_the_file_and_line(models_copy):
    _edit(models_copy / "soils" / "site_w.toml", "thickness = 11.0", "thickness 11.0")
    message = _error(load_soil, "site_w")
    assert str(Path("soils") / "site_w.toml") in message
    assert "thickness 11.0" in message and "invalid TOML" in message
    assert "line " in message


def test_unknown_key_is_refused_with_a_suggestion(models_copy):
    _edit(models_copy / "soils" / "site_w.toml", "thickness = 11.0", "thicknes = 11.0")
    message = _error(load_soil, "site_w")
    assert "site_w.toml: layers[0].thicknes: unknown key" in message
    assert "did you mean 'thickness'" in message
    _edit(models_copy / "tracks" / "ballast_usp_20.toml", "sleeper_pad_stiffness", "pad")
    assert "ballast_usp_20.toml: pad: unknown key" in _error(load_track, "ballast_usp_20")


def test_negative_velocity_names_the_layer_key(models_copy):
    _edit(models_copy / "soils" / "site_w.toml", "= 270.0", "= -270.0")
    message = _error(load_soil, "site_w")
    assert f"{Path('soils') / 'site_w.toml'}: layers[0].shear_wave_velocity: " in message
    assert "-270" in message
    # the scenario that refers to the soil reports the soil's file
    assert "site_w.toml: layers[0].shear_wave_velocity" in _error(load_scenario, "site_w")


def test_refused_track_parameter_is_attributed_to_its_key(models_copy):
    # ballast_track's own message speaks of "sleeper pad.element_stiffness"; the loader finds
    # the file's key that caused it
    _edit(models_copy / "tracks" / "ballast_usp_20.toml", "= 20e6", "= -20e6")
    message = _error(load_track, "ballast_usp_20")
    assert "ballast_usp_20.toml: sleeper_pad_stiffness: " in message
    assert "-20000000.0" in message


def test_wrong_type_is_refused(models_copy):
    _edit(models_copy / "soils" / "homogeneous_200.toml", "= 200.0", '= "200"')
    message = _error(load_soil, "homogeneous_200")
    assert "homogeneous_200.toml: halfspace.shear_wave_velocity: must be a number" in message
    _edit(models_copy / "vehicles" / "standard_train.toml", "cars = 10", "cars = 10.0")
    message = _error(load_vehicle, "standard_train")
    assert "standard_train.toml: cars: must be an integer, got float 10.0" in message


def test_missing_key_is_named(models_copy):
    _edit(models_copy / "scenarios" / "standard.toml", 'vehicle = "standard_train"', "")
    assert "standard.toml: vehicle: missing required key" in _error(load_scenario, "standard")
    _edit(models_copy / "tracks" / "ballast.toml", 'factory = "ballast_track"', "")
    assert "ballast.toml: factory: missing required key" in _error(load_track, "ballast")
    _edit(models_copy / "soils" / "site_w.toml", "thickness = 11.0", "")
    assert "site_w.toml: layers[0].thickness: missing required key" in _error(load_soil, "site_w")


def test_unknown_reference_lists_the_available_models(models_copy):
    _edit(models_copy / "scenarios" / "standard.toml", 'soil = "homogeneous_200"', 'soil = "clay"')
    message = _error(load_scenario, "standard")
    assert "standard.toml: soil: unknown soil 'clay'" in message
    assert "homogeneous_150, homogeneous_200" in message


def test_unknown_scenario_lists_the_names():
    message = _error(load_scenario, "site_x")
    assert "unknown scenario 'site_x'" in message
    assert "site_w, standard" in message
    assert "unknown scenario '../tracks/ballast'" in _error(load_scenario, "../tracks/ballast")


def test_speeds_must_be_positive(models_copy):
    _edit(models_copy / "scenarios" / "site_w.toml", "speeds = [17.5,", "speeds = [-17.5,")
    message = _error(load_scenario, "site_w")
    assert "site_w.toml: speeds[0]: must lie in (0, inf) m/s, got -17.5" in message


def test_inconsistent_sleeper_distance_is_refused(models_copy):
    _edit(
        models_copy / "scenarios" / "standard.toml",
        "spacing = 0.6  # m, dy",
        "spacing = 0.5  # m, dy",
    )
    message = _error(load_scenario, "standard")
    assert "standard.toml: points.spacing: must equal the track's sleeper distance" in message


# ----------------------------------------------------------------------------------------------
# Inline overrides in a scenario, and the cache
# ----------------------------------------------------------------------------------------------


def test_scenario_overrides_parameters_inline(models_copy):
    scenario = models_copy / "scenarios" / "standard.toml"
    _edit(
        scenario, 'track = "ballast"', 'track = { model = "ballast", sleeper_pad_stiffness = 20e6 }'
    )
    _edit(
        scenario,
        'vehicle = "standard_train"',
        'vehicle = { model = "standard_train", wheelset_mass = 2000 }',
    )
    _edit(
        scenario,
        'soil = "homogeneous_200"',
        'soil = { model = "site_w", halfspace = { shear_wave_velocity = 800.0 } }',
    )
    loaded = load_scenario("standard")
    assert loaded.track == ballast_track(sleeper_pad_stiffness=20e6)
    assert loaded.vehicle == Vehicle(wheelset_mass=2000.0)
    assert loaded.soil.layers == load_soil("site_w").layers
    assert loaded.soil.halfspace.shear_wave_velocity == 800.0
    assert loaded.soil.halfspace.density == 2000.0


def test_bad_override_names_the_scenario_and_key(models_copy):
    scenario = models_copy / "scenarios" / "standard.toml"
    _edit(scenario, 'track = "ballast"', 'track = { model = "ballast", rail_pad_stiffness = -1 }')
    message = _error(load_scenario, "standard")
    assert "standard.toml: track.rail_pad_stiffness: " in message and "-1" in message
    _edit(scenario, 'model = "ballast", rail_pad_stiffness = -1', 'model = "slab"')
    assert "standard.toml: track.model: unknown track 'slab'" in _error(load_scenario, "standard")


def test_scenario_is_memoised_until_a_file_changes(models_copy):
    first = load_scenario("standard")
    assert load_scenario("standard") is first
    _edit(models_copy / "soils" / "homogeneous_200.toml", "= 200.0", "= 250.0")
    second = load_scenario("standard")
    assert second is not first
    assert second.soil.shear_wave_velocity == 250.0


def test_scenario_checks_its_fields():
    standard = load_scenario("standard")
    fields = {name: getattr(standard, name) for name in Scenario.__dataclass_fields__}
    with pytest.raises(ValueError, match="speeds must lie in"):
        Scenario(**{**fields, "speeds": (0.0,)})
    with pytest.raises(ValueError, match="soil must be HalfSpace or LayeredSoil"):
        Scenario(**{**fields, "soil": "clay"})
    assert Scenario(**{**fields, "distances": [1, 2]}).distances == (1.0, 2.0)
