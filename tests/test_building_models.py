"""The building model files and their loader: every key checked, refusals that name file, key,
value and range; the shipped buildings as their files describe them."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

import railvib
from railvib.io.buildings import load_building
from railvib.physics.building import floor_modes

SOURCE = Path(__file__).resolve().parent.parent / "models" / "buildings"


@pytest.fixture
def house(tmp_path) -> Path:
    path = tmp_path / "house.toml"
    shutil.copy(SOURCE / "house_masonry_2storey.toml", path)
    return path


def _edit(path: Path, old: str, new: str) -> Path:
    text = path.read_text(encoding="utf-8")
    assert old in text, old
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def _refusal(path: Path) -> str:
    with pytest.raises(ValueError) as caught:
        load_building(path)
    return str(caught.value)


def test_the_shipped_buildings_are_what_their_files_say():
    house = load_building("house_masonry_2storey")
    assert house.storeys == 2 and house.foundation.kind == "strip"
    flats = load_building("flats_masonry_4storey")
    assert flats.storeys == 4 and flats.floors[3].thickness == 0.18  # the roof override
    assert flats.floors[0].thickness == 0.20 and flats.floors[3].added_mass == 150.0
    frame = load_building("rc_frame_6storey")
    assert frame.storeys == 6 and frame.foundation.kind == "raft"
    assert frame.floors[0].support == "clamped"
    # the house's timber floor: the simply supported plate's closed form, about 18 Hz
    floor = house.floors[0]
    mu = floor.density * floor.thickness + floor.added_mass
    f11 = (
        math.pi
        / 2
        * (1 / floor.span_x**2 + 1 / floor.span_y**2)
        * math.sqrt(floor.bending_stiffness / mu)
    )
    assert floor_modes(floor).omega[0] == pytest.approx(2 * math.pi * f11, rel=1e-12)
    assert 15.0 < f11 < 25.0


def test_listed_with_the_other_models():
    assert set(railvib.list_models()["buildings"]) == {
        "house_masonry_2storey",
        "flats_masonry_4storey",
        "rc_frame_6storey",
    }


def test_an_unknown_name_lists_the_known_ones():
    message = str(pytest.raises(ValueError, load_building, "castle").value)
    assert "unknown building 'castle'" in message and "house_masonry_2storey" in message


def test_an_unknown_key_is_refused_with_a_suggestion(house):
    _edit(house, "span_x = 4.0", "spam_x = 4.0")
    message = _refusal(house)
    assert "floor.spam_x: unknown key" in message and "did you mean 'span_x'?" in message


@pytest.mark.parametrize(
    "old, new, expected",
    [
        (
            "footing_width = 0.5",
            "footing_width = -0.5",
            "foundation.footing_width: must lie in (0, 5] m, got -0.5",
        ),
        ("length = 10.0", "length = 0.0", "plan.length: must lie in (0, 100] m, got 0.0"),
        (
            "damping_ratio = 0.04",
            "damping_ratio = 1.0",
            "floor.damping_ratio: must lie in [0, 1), got 1.0",
        ),
        (
            "youngs_modulus = 5.0e9",
            "youngs_modulus = -5.0e9",
            "walls.youngs_modulus: must lie in (0, inf) Pa",
        ),
        ("thickness = 0.0955", "thickness = 0.0", "floor.thickness: must lie in (0, 2] m, got 0.0"),
        (
            'kind = "strip"',
            'kind = "piles"',
            "foundation.kind: must be 'strip' or 'raft', got 'piles'",
        ),
        ("storeys = 2", "storeys = 0", "storeys: must be an integer in [1, 30], got 0"),
    ],
)
def test_a_bad_value_is_refused_naming_file_key_value_and_range(house, old, new, expected):
    _edit(house, old, new)
    message = _refusal(house)
    assert message.startswith(str(house)) or message.startswith(house.name)
    assert expected in message


def test_a_storey_beyond_the_building_is_refused(house):
    house.write_text(
        house.read_text(encoding="utf-8") + "\n[[storey]]\nnumber = 3\nthickness = 0.1\n",
        encoding="utf-8",
    )
    assert "storey[0].number: must be an integer in [1, 2]" in _refusal(house)


def test_a_measured_floor_replaces_the_plate(house):
    house.write_text(
        house.read_text(encoding="utf-8")
        + "\n[[storey]]\nnumber = 2\nnatural_frequency = 21.0\nmodal_mass = 400.0\n",
        encoding="utf-8",
    )
    building = load_building(house)
    assert building.floors[1].measured and not building.floors[0].measured
    assert floor_modes(building.floors[1]).omega[0] == pytest.approx(2 * math.pi * 21.0)


def test_a_floor_needs_its_plate_or_its_mode(house):
    _edit(house, "youngs_modulus = 11.0e9", "")
    assert "floor: a floor needs youngs_modulus (a plate) or natural_frequency" in _refusal(house)


def test_the_storey_of_a_case_is_checked_against_the_building():
    with pytest.raises(ValueError, match=r"storey must be an integer in \[1, 2\].*has 2 storeys"):
        railvib.predict(scenario="site_w", speed=40.0, building="house_masonry_2storey", storey=3)
    with pytest.raises(ValueError, match="storey"):
        railvib.predict(scenario="site_w", speed=40.0, storey=2)  # no building: storey 1 only
