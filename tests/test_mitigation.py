"""railvib.insertion_loss and ``railvib mitigation`` (issue 32): the whole chain per track, an
element of infinite stiffness gives no insertion loss, the results' bookkeeping against the two
predictions and passages, the command line's outputs and refusals; the load-spread measurement
against its limits."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import railvib
from railvib.analyses.assess import kb_fmax, vdb_max
from railvib.analyses.load_spread import load_spread_effect
from railvib.analyses.mitigation import insertion_loss
from railvib.physics.track import Beam, Coupling, Track, ballast_track
from railvib.shells.cli import main

SOURCE_MODELS = Path(__file__).resolve().parent.parent / "models"
SPEED = 40.0  # m/s
#: One receiver on the standard scenario (the homogeneous soil): seconds per track.
CASE = {"scenario": "standard", "speed": SPEED, "distance": 10.0}


@pytest.fixture(autouse=True)
def _source_models(monkeypatch):
    monkeypatch.setenv("RAILVIB_MODELS", str(SOURCE_MODELS))


def _with_rigid_rail_seat(track: Track) -> Track:
    seat = Beam(name="rail seat", bending_stiffness=0.0, mass=0.0)
    return Track(
        levels=(track.levels[0], seat, *track.levels[1:]),
        couplings=(Coupling(name="rigid rail pad", stiffness=math.inf), *track.couplings),
        width=track.width,
        sleeper_spacing=track.sleeper_spacing,
        name="ballast track, a rigid rail pad added",
    )


@pytest.mark.parametrize(
    "added",
    [
        ballast_track(mat_stiffness=math.inf),  # a rigid under-ballast mat: one level more
        ballast_track(sleeper_pad_stiffness=math.inf),  # a rigid sleeper pad
        _with_rigid_rail_seat(ballast_track()),  # a rigid rail pad on a massless seat
    ],
    ids=["mat", "sleeper pad", "rail pad"],
)
def test_an_element_of_infinite_stiffness_gives_no_insertion_loss(added):
    result = insertion_loss(ballast_track(), added, **CASE)
    for values in (result.total, result.dynamic, result.static):
        assert np.max(np.abs(values)) <= 1e-9
    assert np.max(np.abs(result.kb_fmax_change)) <= 1e-9
    assert np.max(np.abs(result.vdb_max_change)) <= 1e-9
    assert np.all(result.max_amplification <= 1e-9)
    assert result.tuned_frequency is None


def test_the_insertion_loss_is_the_two_predictions_and_passages():
    """IL per band from two independent predict calls; KB_Fmax and VdB_max from two passages
    of the same seed, each track's own excitation points (the slab's 0.65 m)."""
    result = insertion_loss("ballast", "floating_slab_12hz", **{**CASE, "distance": [10.0, 30.0]})
    common = {"scenario": "standard", "speed": SPEED, "distance": [10.0, 30.0]}
    ref = railvib.predict(track=railvib.load_track("ballast"), **common)
    fst = railvib.predict(track=railvib.load_track("floating_slab_12hz"), **common)
    floor = 1e-12 * np.max(ref.total, axis=-1, keepdims=True)  # 240 dB below the reference
    for part in ("total", "dynamic", "static"):
        v_ref, v_fst = (np.maximum(getattr(p, part), floor) for p in (ref, fst))
        expected = 20 * np.log10(v_ref / v_fst)
        np.testing.assert_allclose(getattr(result, part), expected, rtol=0, atol=1e-9)
    assert np.all(np.isfinite(result.static)) and np.max(result.static) > 100.0
    for i, x in enumerate((10.0, 30.0)):
        signals = [
            railvib.passage_signal(scenario="standard", speed=SPEED, distance=x, track=name)
            for name in (railvib.load_track("ballast"), railvib.load_track("floating_slab_12hz"))
        ]
        rate = signals[0].sampling_rate
        assert result.kb_fmax_reference[i] == kb_fmax(signals[0].velocity, rate)
        assert result.kb_fmax[i] == kb_fmax(signals[1].velocity, rate)
        assert result.vdb_max[i] == vdb_max(signals[1].velocity, rate)
        assert signals[1].settings["track"] == result.measure
    assert result.tuned_frequency == railvib.load_track("floating_slab_12hz").tuned_frequency
    lowest = np.min(result.total, axis=-1)
    np.testing.assert_array_equal(result.max_amplification, np.maximum(0.0, -lowest))
    np.testing.assert_array_equal(
        result.amplification_band, result.nominal_centres[np.argmin(result.total, axis=-1)]
    )
    assert result.settings["support_spacing"] == {"reference": 0.6, "measure": 0.65}
    np.testing.assert_allclose(
        result.kb_fmax_change, 20 * np.log10(result.kb_fmax_reference / result.kb_fmax)
    )
    assert result.floor is None and result.lpa_max_change is None


def test_a_second_call_is_served_from_the_cache():
    first = insertion_loss("ballast", "ballast_mat_soft", **CASE)
    misses = railvib.cache_info()["misses"]
    again = insertion_loss("ballast", "ballast_mat_soft", **CASE)
    assert again is first
    assert railvib.cache_info()["misses"] == misses


def test_with_a_building_the_floor_and_the_room():
    building = "house_masonry_2storey"
    result = insertion_loss("ballast", "ballast_mat_soft", **CASE, building=building)
    ref, mat = (
        railvib.predict(track=railvib.load_track(name), building=building, **CASE)
        for name in ("ballast", "ballast_mat_soft")
    )
    np.testing.assert_allclose(result.floor[0], 20 * np.log10(ref.floor / mat.floor), atol=1e-9)
    signal = railvib.passage_signal(track=railvib.load_track("ballast_mat_soft"),
                                    building=building, **CASE)  # fmt: skip
    assert result.lpa_max[0] == np.max(signal.room_level_A)
    assert result.kb_fmax_floor[0] == kb_fmax(signal.floor_velocity, signal.sampling_rate)
    assert result.lpa_max_change[0] == result.lpa_max_reference[0] - result.lpa_max[0]
    assert result.settings["building"] == building


@pytest.mark.parametrize(
    "arguments, fragment",
    [
        ({"mitigated": "no_such_track"}, "unknown track 'no_such_track'; available in"),
        ({"mitigated": 3.0}, "track must be a Track, a name in models/tracks"),
        ({"speed": 500.0}, "speed must lie in [1,"),
        ({"distance": -3.0}, "distance must lie in (0, 200] m"),
        ({"stiffness_scatter": 0.99}, "stiffness_scatter must lie in [0, 0.95]"),
    ],
)
def test_bad_arguments_are_refused(arguments, fragment):
    values = {"reference": "ballast", "mitigated": "ballast_mat_soft", **CASE, **arguments}
    with pytest.raises(ValueError) as caught:
        insertion_loss(values.pop("reference"), values.pop("mitigated"), **values)
    assert fragment in str(caught.value)


# ----------------------------------------------------------------------------------------------
# railvib mitigation
# ----------------------------------------------------------------------------------------------

ARGUMENTS = ["mitigation", "--scenario", "standard", "--speed", "40", "--distance", "10"]


def test_the_command_line_writes_table_json_csv_and_plot(tmp_path, capsys):
    tracks = ["--track", "ballast_mat_soft", "--track", "ballast_usp_20"]
    assert main([*ARGUMENTS, *tracks, "--no-progress"]) == 0
    table = capsys.readouterr().out
    assert "measure ballast_mat_soft: ballast track, under-ballast mat 60 MN/m^2" in table
    assert "tuned frequency f0 = 29.1 Hz" in table and "tuned frequency f0 = 35.1 Hz" in table
    assert "IL_total" in table and "KB_Fmax" in table
    result = insertion_loss("ballast", "ballast_usp_20", **CASE)
    out = tmp_path / "il.json"
    plot = tmp_path / "il.png"
    command = [*ARGUMENTS, *tracks, "--format", "json", "--output", str(out), "--plot", str(plot)]
    assert main([*command, "--no-progress"]) == 0
    payload = json.loads(out.read_text())
    usp = payload["measures"][1]
    assert usp["measure"] == "ballast_usp_20"
    assert usp["tuned_frequency_Hz"] == result.tuned_frequency
    at = usp["distances"][0]
    assert at["KB_Fmax"] == result.kb_fmax[0]
    assert [band["IL_total_dB"] for band in at["bands"]] == list(result.total[0])
    assert plot.stat().st_size > 10_000
    csv_out = tmp_path / "il.csv"
    assert main([*ARGUMENTS, *tracks, "--format", "csv", "--output", str(csv_out)]) == 0
    lines = csv_out.read_text().splitlines()
    assert lines[0].startswith("measure,distance_m,band_centre_Hz,IL_total_dB,IL_dynamic_dB")
    assert len(lines) == 1 + 2 * 25


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--track", "floating_slab_10hz"], "unknown track 'floating_slab_10hz'; available in"),
        (["--track", "slab_track", "--reference", "nope"], "unknown track 'nope'"),
        (["--track", "slab_track", "--scatter", "0.99"], "--scatter must lie in [0, 0.95]"),
        (["--track", "slab_track", "--distance", "-1"], "distance must lie in (0, 200] m"),
        (["--track", "/no/such/track.toml"], "track file '/no/such/track.toml' does not exist"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, extra, fragment):
    out = tmp_path / "il.json"
    plot = tmp_path / "il.png"
    command = [*ARGUMENTS, *extra, "--format", "json", "--output", str(out), "--plot", str(plot)]
    assert main(command) == 2
    assert fragment in capsys.readouterr().err
    assert not out.exists() and not plot.exists()
    assert list(tmp_path.iterdir()) == []


def test_a_bad_track_file_exits_2_naming_file_key_value_and_range(tmp_path, capsys):
    path = tmp_path / "my_slab.toml"
    text = (SOURCE_MODELS / "tracks" / "floating_slab_12hz.toml").read_text()
    path.write_text(text.replace("mat_loss_factor = 0.2", "mat_loss_factor = -0.1"))
    assert main([*ARGUMENTS, "--track", str(path)]) == 2
    assert "my_slab.toml: mat_loss_factor: must lie in [0, 2), got -0.1" in capsys.readouterr().err


# ----------------------------------------------------------------------------------------------
# The load spread (item 2): the distributed load against the resultant
# ----------------------------------------------------------------------------------------------


def test_a_track_that_does_not_spread_its_load_changes_nothing():
    """A weightless, nearly flexible beam passes every wavenumber of the load to the soil
    (H_T(ω, ξ) = 1 to 1e-9): the distributed load is the point load."""
    soil = railvib.HalfSpace(shear_wave_velocity=200.0)
    limp = railvib.single_beam_track(bending_stiffness=1e-3, mass=0.0)
    effect = load_spread_effect(limp, soil, [10.0, 30.0], [8.0, 31.5, 125.0], half_length=128.0)
    assert np.max(np.abs(effect)) < 1e-6


def test_the_load_spread_is_converged_in_its_fft():
    soil = railvib.HalfSpace(shear_wave_velocity=200.0)
    slab = railvib.load_track("slab_track")
    f = [31.5, 63.0, 200.0]
    coarse = load_spread_effect(slab, soil, [10.0], f, half_length=128.0, step=0.25)
    fine = load_spread_effect(slab, soil, [10.0], f, half_length=256.0, step=0.125)
    np.testing.assert_allclose(coarse, fine, atol=0.02)
    assert np.max(np.abs(coarse)) > 0.1  # the slab does spread its load
