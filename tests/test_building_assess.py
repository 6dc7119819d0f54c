"""assess in a building: every verdict judged on the floor's signal, the free field beside it,
FTA's ground-borne noise criterion on the room's L_pA,max."""

from __future__ import annotations

import json

import numpy as np
import pytest

import railvib
from railvib.analyses.assess import kb_fmax
from railvib.analyses.assess._passages import passage_assessment
from railvib.shells.cli import main

ARGUMENTS = {"scenario": "site_w", "speed": 160 / 3.6, "distance": 30.0, "seeds": range(3)}
HOUSE = {"building": "house_masonry_2storey", "storey": 2}


@pytest.fixture(scope="module")
def free_and_floor():
    free = passage_assessment(**ARGUMENTS, passages_day=120, passages_night=20)
    floor = passage_assessment(**ARGUMENTS, **HOUSE, passages_day=120, passages_night=20)
    return free, floor


def test_the_floor_is_judged_and_the_free_field_reported_beside_it(free_and_floor):
    free, floor = free_and_floor
    assert free.judged_on == "free field" and "free_field" not in free.statistics
    assert floor.judged_on == "floor of storey 2 of house_masonry_2storey"
    beside = floor.statistics["free_field"]
    assert beside["KB_Fmax"] == free.statistics["KB_Fmax"]
    assert beside["VdB_max"] == free.statistics["VdB_max"]
    # the judged KB_Fmax is the floor signal's, computed here from passage_signal
    worst = int(np.argmax(floor.kb_fmax))
    signal = railvib.passage_signal(
        scenario="site_w", speed=160 / 3.6, distance=30.0, seed=worst, **HOUSE
    )
    assert floor.statistics["KB_Fmax"] == pytest.approx(
        kb_fmax(signal.floor_velocity, signal.sampling_rate), rel=1e-12
    )
    assert floor.statistics["LpA_max"] == pytest.approx(
        max(
            np.max(
                railvib.passage_signal(
                    scenario="site_w", speed=160 / 3.6, distance=30.0, seed=s, **HOUSE
                ).room_level_A
            )
            for s in range(3)
        ),
        rel=1e-12,
    )


def test_the_ground_borne_noise_row(free_and_floor):
    free, floor = free_and_floor
    assert not [v for v in free.verdicts if v.quantity == "L_pA,max"]
    (row,) = [v for v in floor.verdicts if v.quantity == "L_pA,max"]
    assert row.standard == "FTA 2018" and row.unit == "dB(A)"
    assert row.guide == "35 dB(A) (category 2, frequent events)"  # 140 trains a day
    assert row.verdict == ("impact" if row.value > 35.0 else "no impact")


def test_the_noise_criteria_by_category_and_traffic():
    from railvib.analyses.assess import load_criteria

    fta = load_criteria("fta_2018")
    assert fta.noise_criterion(2, 100) == ("frequent", 35.0)
    assert fta.noise_criterion(2, 50) == ("occasional", 38.0)
    assert fta.noise_criterion(3, 10) == ("infrequent", 48.0)
    assert fta.noise_criterion(1, 100) == ("frequent", None)
    category1 = passage_assessment(
        **ARGUMENTS, **HOUSE, passages_day=10, passages_night=0, fta_category=1
    )
    (row,) = [v for v in category1.verdicts if v.quantity == "L_pA,max"]
    assert row.verdict == "not judged" and "no ground-borne noise criterion" in row.note
    without = passage_assessment(**ARGUMENTS, **HOUSE)
    (row,) = [v for v in without.verdicts if v.quantity == "L_pA,max"]
    assert row.verdict == "not judged" and "--passages-day" in row.note


def test_the_command_line_judges_on_the_floor(tmp_path, capsys):
    out = tmp_path / "a.json"
    code = main(
        [
            "assess",
            "--scenario",
            "site_w",
            "--speed-kmh",
            "160",
            "--distance",
            "30",
            "--seeds",
            "2",
            "--passages-day",
            "120",
            "--passages-night",
            "20",
            "--building",
            "house_masonry_2storey",
            "--storey",
            "2",
            "--format",
            "json",
            "--output",
            str(out),
        ]
    )
    assert code == 0
    payload = json.loads(out.read_text())
    assert payload["judged_on"] == "floor of storey 2 of house_masonry_2storey"
    assert payload["free_field"]["KB_Fmax"] > 0 and payload["LpA_max"] > 0
    assert [row for row in payload["verdicts"] if row["quantity"] == "L_pA,max"]
    assert (
        main(
            [
                "assess",
                "--scenario",
                "site_w",
                "--speed-kmh",
                "160",
                "--seeds",
                "2",
                "--building",
                "house_masonry_2storey",
                "--storey",
                "3",
            ]
        )
        == 2
    )
    assert "--storey must be an integer in [1, 2]" in capsys.readouterr().err


def test_an_uncertainty_spec_with_a_building(tmp_path):
    """The building's inputs are sampled into every storey's floor and the foundation, the
    verdicts are the floor's, and an input that does not apply is refused naming it."""
    from railvib.analyses.uncertainty._spec import draw, read_spec

    spec = {
        "scenario": "site_w",
        "speed_kmh": 160.0,
        "distance": [30.0],
        "building": "house_masonry_2storey",
        "storey": 2,
        "vary": {
            "floor_damping_ratio": {"distribution": "uniform", "low": 0.02, "high": 0.06},
            "floor_thickness": {"distribution": "uniform", "low": 0.085, "high": 0.11},
            "foundation_width": {"distribution": "uniform", "low": 0.4, "high": 0.7},
        },
    }
    checked = read_spec(spec)
    assert checked.judged_on == "floor of storey 2 of house_masonry_2storey"
    _, rows = draw(checked, 4, seed=1)
    arguments = checked.arguments(rows[0])
    building = arguments["building"]
    assert arguments["storey"] == 2
    assert all(f.damping_ratio == rows[0]["floor_damping_ratio"] for f in building.floors)
    assert all(f.thickness == rows[0]["floor_thickness"] for f in building.floors)
    assert building.foundation.footing_width == rows[0]["foundation_width"]
    bad = {**spec, "vary": {"floor_natural_frequency": {"distribution": "fixed", "value": 20}}}
    with pytest.raises(ValueError, match="floor_natural_frequency: applies to measured floors"):
        read_spec(bad)
    free_field = {key: value for key, value in spec.items() if key not in ("building", "storey")}
    with pytest.raises(ValueError, match="floor_damping_ratio: needs a building"):
        read_spec(free_field)
    with pytest.raises(ValueError, match="storey"):
        read_spec({**spec, "storey": 3})
    from railvib.analyses.uncertainty._samples import BUILDING_FIELD, evaluate

    values = evaluate(
        arguments, 5, {"distances": [30.0], "sampling_rate": 1024.0, "trains": _no_trains()}
    )
    floor = railvib.passage_signal(**arguments, distance=30.0, seed=5)
    assert values["kb_fmax"][0] == pytest.approx(kb_fmax(floor.floor_velocity, 1024.0), rel=1e-12)
    assert values[BUILDING_FIELD][0] == pytest.approx(np.max(floor.room_level_A), rel=1e-12)


def _no_trains() -> dict:
    from railvib.analyses.uncertainty._spec import ASSESSMENT_DEFAULTS
    from railvib.analyses.uncertainty._summary import trains

    return trains(dict(ASSESSMENT_DEFAULTS))
