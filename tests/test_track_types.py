"""Track types of issue 32 (under-ballast mat, slab track, floating slab track) against closed
forms, their model files and their refusals, and the excitation a track brings with it."""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

import railvib
from railvib.engine.case import prediction_case
from railvib.io.models import load_scenario, load_track
from railvib.physics.irregularity import IrregularitySpectra
from railvib.physics.pulses import ExcitationPoints
from railvib.physics.track import (
    MIN_TUNED_FREQUENCY,
    Beam,
    Coupling,
    Track,
    TrackExcitation,
    ballast_track,
)
from railvib.physics.track_response import track_force_transfer
from railvib.physics.track_types import floating_slab_track, slab_track, track_excitation

SOURCE_MODELS = Path(__file__).resolve().parent.parent / "models"
#: A rigid base: a support far stiffer than every coupling of the tracks (N/m²).
RIGID_BASE = railvib.WinklerSupport(stiffness=1e16)
SHIPPED = {
    "ballast_mat_soft": 6.0e7,
    "ballast_mat_stiff": 4.5e8,
    "floating_slab_8hz": 7.88e6,
    "floating_slab_12hz": 1.77e7,
    "floating_slab_16hz": 3.15e7,
}


@pytest.fixture(autouse=True)
def _source_models(monkeypatch):
    monkeypatch.setenv("RAILVIB_MODELS", str(SOURCE_MODELS))


# ----------------------------------------------------------------------------------------------
# The floating slab on a rigid base under a fixed force (item 5): a mass-spring isolator
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["floating_slab_8hz", "floating_slab_12hz", "floating_slab_16hz"])
def test_floating_slab_on_a_rigid_base_isolates_like_a_mass_on_a_spring(name):
    """IL = 20 lg |F_base,rigid / F_base,floating| of a fixed rail force, the slab mounted
    rigidly as reference: at least 35 dB per decade between 3 f0 and 10 f0 (a mass on a spring:
    41.8), and at f0 an amplification of 1/(2 zeta) = 1/eta for the mat's loss factor eta."""
    track = load_track(name)
    rigid = floating_slab_track(mat_stiffness=math.inf)
    eta = track.couplings[1].loss_factor
    f0 = track.tuned_frequency
    f = np.geomspace(0.5 * f0, 12.0 * f0, 4001)
    il = 20 * np.log10(
        np.abs(track_force_transfer(rigid, RIGID_BASE, f))
        / np.abs(track_force_transfer(track, RIGID_BASE, f))
    )
    at_3, at_10 = (int(np.argmin(np.abs(f - k * f0))) for k in (3.0, 10.0))
    slope = (il[at_10] - il[at_3]) / math.log10(f[at_10] / f[at_3])
    assert slope >= 35.0
    assert slope == pytest.approx(41.8, abs=2.0)
    peak = int(np.argmin(il))
    assert -il[peak] == pytest.approx(20 * math.log10(1 / eta), abs=0.5)
    assert f[peak] == pytest.approx(f0, rel=0.02)


def test_tuned_frequency_is_the_slab_with_the_rails_on_the_mat():
    """f0 = sqrt(k'/m')/2pi from the file's own numbers (m' = rho b h + 2 m_rail)."""
    for name, stiffness in SHIPPED.items():
        track = load_track(name)
        if name.startswith("floating"):
            mass = 2500.0 * 3.0 * 0.4 + 2 * 60.0
        else:  # rails, sleepers (340 kg / 0.6 m) and the ballast column above the mat
            ballast = 1800.0 * 0.3 * 0.5 * (3.0 + 2.6 * 0.26 / 0.6)
            mass = 2 * 60.0 + 340.0 / 0.6 + ballast
        expected = math.sqrt(stiffness / mass) / (2 * math.pi)
        assert track.tuned_frequency == pytest.approx(expected, rel=1e-12), name
    assert load_track("slab_track").tuned_frequency is None
    assert load_track("ballast").tuned_frequency is None
    usp = load_track("ballast_usp_20")
    assert usp.tuned_frequency == pytest.approx(
        math.sqrt(20e6 / 0.6 / (120.0 + 340.0 / 0.6)) / (2 * math.pi), rel=1e-12
    )
    for name, f0 in (("floating_slab_8hz", 8.0), ("floating_slab_12hz", 12.0)):
        assert load_track(name).tuned_frequency == pytest.approx(f0, abs=0.02)


def test_a_rigid_element_merges_away():
    """An infinitely stiff mat, sleeper pad or rail pad leaves the chain the reference's."""
    reference = ballast_track().reduced()
    for track in (
        ballast_track(mat_stiffness=math.inf),
        ballast_track(sleeper_pad_stiffness=math.inf),
        _with_rigid_rail_seat(ballast_track()),
    ):
        reduced = track.reduced()
        assert np.array_equal(reduced.mass, reference.mass)
        assert np.array_equal(reduced.bending_stiffness, reference.bending_stiffness)
        assert reduced.couplings == reference.couplings
        assert track.tuned_frequency is None


def _with_rigid_rail_seat(track: Track) -> Track:
    """``track`` with a massless rail seat rigidly under the rail (an added rigid rail pad)."""
    seat = Beam(name="rail seat", bending_stiffness=0.0, mass=0.0)
    rigid = Coupling(name="rigid rail pad", stiffness=math.inf)
    return Track(
        levels=(track.levels[0], seat, *track.levels[1:]),
        couplings=(rigid, *track.couplings),
        width=track.width,
        sleeper_spacing=track.sleeper_spacing,
        name="ballast track with a rigid rail pad added",
    )


def test_slab_track_levels_are_the_plates():
    track = slab_track()
    reduced = track.reduced()
    assert reduced.level_count == 2  # rail; slab + base (bonded)
    slab_ei = 34e9 * 2.8 * 0.24**3 / 12
    base_ei = 5e9 * 3.8 * 0.3**3 / 12
    assert reduced.bending_stiffness[1] == pytest.approx(slab_ei + base_ei, rel=1e-12)
    assert reduced.mass[1] == pytest.approx(2500 * 2.8 * 0.24 + 2300 * 3.8 * 0.3, rel=1e-12)
    assert (track.width, track.sleeper_spacing) == (3.8, 0.65)
    # two fastenings of 40 MN/m every 0.65 m
    assert reduced.couplings[0].stiffness == pytest.approx(2 * 40e6 / 0.65, rel=1e-12)
    assert slab_track(base_thickness=0.0).width == 2.8


# ----------------------------------------------------------------------------------------------
# Refusals (item 7): the factories and the files
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, fragment",
    [
        (lambda: ballast_track(mat_stiffness=-1e7), "mat_stiffness must lie in (0, inf] N/m^2"),
        (lambda: ballast_track(mat_stiffness=1e7, mat_loss_factor=2.0), "mat_loss_factor must"),
        (lambda: floating_slab_track(mat_stiffness=1e5), "mat_stiffness must lie in ["),
        (lambda: slab_track(fastener_stiffness=-1.0), "fastener_stiffness must lie in (0, inf]"),
        (lambda: slab_track(slab_thickness=0.0), "slab_thickness must lie in (0, inf) m"),
        (lambda: ballast_track(sleeper_pad_stiffness=1e4), "sleeper_pad_stiffness must lie in ["),
        (
            lambda: TrackExcitation(stiffness_scatter=0.97),
            "stiffness_scatter must lie in [0, 0.95]",
        ),
    ],
)
def test_bad_track_parameters_are_refused(call, fragment):
    with pytest.raises(ValueError, match=None) as caught:
        call()
    assert fragment in str(caught.value)


def test_a_tuned_frequency_below_2_hz_names_the_lowest_stiffness():
    mass = 2500.0 * 3.0 * 0.4 + 120.0
    lowest = mass * (2 * math.pi * MIN_TUNED_FREQUENCY) ** 2
    with pytest.raises(railvib.ArgumentError) as caught:
        floating_slab_track(mat_stiffness=0.5 * lowest)
    error = caught.value
    assert error.argument == "mat_stiffness"
    assert error.allowed == f"[{lowest:.4g}, inf]"
    assert "tuned frequency" in str(error) and "2 Hz" in str(error)
    floating_slab_track(mat_stiffness=1.001 * lowest)  # just above: accepted


@pytest.fixture
def tracks_copy(tmp_path, monkeypatch):
    copy = tmp_path / "models"
    shutil.copytree(SOURCE_MODELS, copy, ignore=shutil.ignore_patterns("*.md", "*.npz"))
    monkeypatch.setenv("RAILVIB_MODELS", str(copy))
    return copy / "tracks"


def _edited(folder: Path, name: str, old: str, new: str) -> Path:
    path = folder / f"{name}.toml"
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "name, old, new, fragments",
    [
        ("floating_slab_12hz", "slab_width = 3.0", "slab_wdth = 3.0",
         ["floating_slab_12hz.toml: slab_wdth: unknown key; did you mean 'slab_width'?"]),
        ("floating_slab_12hz", "mat_stiffness = 1.77e7", "mat_stiffness = -1.77e7",
         ["floating_slab_12hz.toml: mat_stiffness: must lie in (0, inf] N/m^2, got -17700000.0"]),
        ("slab_track", "fastener_stiffness = 40e6", "fastener_stiffness = -40e6",
         ["slab_track.toml: fastener_stiffness: must lie in (0, inf] N/m, got -40000000.0"]),
        ("ballast_mat_soft", "mat_loss_factor = 0.15", "mat_loss_factor = 2.5",
         ["ballast_mat_soft.toml: mat_loss_factor: must lie in [0, 2), got 2.5"]),
        ("floating_slab_8hz", "mat_stiffness = 7.88e6", "mat_stiffness = 3e5",
         ["floating_slab_8hz.toml: mat_stiffness: must lie in [4.927e+05, inf]", "got 300000.0",
          "f0 = 1.56 Hz"]),
        ("ballast_mat_soft", "mat_loss_factor = 0.15", "mat_loss_factor = 0.15\n[excitation]\n"
         "stiffness_scatter = 1.5", ["ballast_mat_soft.toml: excitation.stiffness_scatter: must "
                                     "lie in [0, 0.95], got 1.5"]),
        ("ballast_mat_soft", "mat_loss_factor = 0.15", "mat_loss_factor = 0.15\n[excitation]\n"
         "spacing = 0.6", ["ballast_mat_soft.toml: excitation.spacing: unknown key"]),
    ],
)  # fmt: skip
def test_bad_track_files_are_refused_naming_file_key_value_and_range(
    tracks_copy, name, old, new, fragments
):
    path = _edited(tracks_copy, name, old, new)
    for load in (lambda: load_track(name), lambda: load_track(path)):
        with pytest.raises(ValueError) as caught:
            load()
        for fragment in fragments:
            assert fragment in str(caught.value)


def test_an_unknown_track_lists_the_known_ones():
    with pytest.raises(ValueError) as caught:
        load_track("floating_slab_10hz")
    message = str(caught.value)
    assert "unknown track 'floating_slab_10hz'" in message
    for name in ("ballast_mat_soft", "floating_slab_12hz", "slab_track"):
        assert name in message
    with pytest.raises(ValueError, match="track file '/no/such/track.toml' does not exist"):
        load_track("/no/such/track.toml")


# ----------------------------------------------------------------------------------------------
# What a track brings with it (item 2)
# ----------------------------------------------------------------------------------------------


def test_the_points_and_irregularities_follow_the_slab_tracks_spacing():
    slab = load_track("slab_track")
    case = prediction_case({"scenario": "site_w", "speed": 40.0, "track": slab})
    assert case.points.spacing == case.irregularities.sleeper_spacing == 0.65
    assert case.points.length == 100.0  # the scenario's section
    site = load_scenario("site_w").irregularities
    assert case.irregularities.support_amplitude == site.support_amplitude
    # the support passage at v_T / d = 40 / 0.65 = 61.5 Hz: the 63 Hz band (56.2-70.8 Hz)
    bands = case.irregularities.bands([50.0, 63.0, 80.0], 40.0)
    assert list(bands.sleeper > 0) == [False, True, False]
    points = ExcitationPoints(spacing=0.6)
    explicit = prediction_case(
        {"scenario": "site_w", "speed": 40.0, "track": slab, "points": points}
    )
    assert explicit.points is points  # given explicitly: kept as given
    ballast = prediction_case({"scenario": "site_w", "speed": 40.0})
    assert ballast.points == load_scenario("site_w").points  # the reference: unchanged
    assert ballast.irregularities == site


def test_a_tracks_own_excitation_replaces_the_scenarios_and_its_q_the_default():
    excitation = TrackExcitation(
        support_amplitude=0.01e-3, sleeper_amplitude=0.003e-3, stiffness_scatter=0.2
    )
    track = dataclasses.replace(ballast_track(mat_stiffness=9e7), excitation=excitation)
    irregularities, points = track_excitation(track, IrregularitySpectra(), ExcitationPoints())
    assert irregularities.support_amplitude == 0.01e-3
    assert irregularities.sleeper_amplitude == 0.003e-3
    assert irregularities.unevenness_amplitude == IrregularitySpectra().unevenness_amplitude
    case = prediction_case({"scenario": "standard", "speed": 40.0, "track": track})
    assert case.stiffness_scatter == 0.2
    assert case.irregularities.sleeper_amplitude == 0.003e-3
    given = prediction_case(
        {"scenario": "standard", "speed": 40.0, "track": track, "stiffness_scatter": 0.5}
    )
    assert given.stiffness_scatter == 0.5
    plain = prediction_case({"scenario": "standard", "speed": 40.0})
    assert plain.stiffness_scatter == 0.5  # a track without its own q: the paper's 50 %


def test_a_track_file_carries_its_excitation(tracks_copy):
    path = _edited(
        tracks_copy,
        "slab_track",
        "base_density = 2300.0  # kg/m^3",
        "base_density = 2300.0  # kg/m^3\n\n[excitation]\nsupport_amplitude = 0.005e-3  # m\n"
        "stiffness_scatter = 0.3  # 1\n",
    )
    track = load_track(path)
    assert track.excitation == TrackExcitation(support_amplitude=0.005e-3, stiffness_scatter=0.3)
    prediction = railvib.predict(
        scenario="standard", speed=40.0, track=track, distance=10.0,
        grid=railvib.BandGrid(points_per_band=2),
    )  # fmt: skip
    assert prediction.settings["stiffness_scatter"] == 0.3


def test_a_scenario_on_a_slab_track_takes_its_spacing(tracks_copy):
    scenarios = tracks_copy.parent / "scenarios"
    path = scenarios / "standard.toml"
    text = path.read_text(encoding="utf-8").replace('track = "ballast"', 'track = "slab_track"')
    lines = [
        line for line in text.splitlines() if not line.startswith(("sleeper_spacing", "spacing"))
    ]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    scenario = load_scenario("standard")
    assert scenario.points.spacing == scenario.irregularities.sleeper_spacing == 0.65
    path.write_text(text, encoding="utf-8")  # the file's 0.6 m contradicts the track: refused
    with pytest.raises(ValueError, match="must equal the track's sleeper distance"):
        load_scenario("standard")
