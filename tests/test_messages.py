"""Messages that say what they mean (issue 29, "Why 4"): values as the user wrote them, not as
numpy prints its scalars (``np.float64(3.0)``), and help texts without argparse's ``%%``."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import railvib
from railvib.analyses.assess._filters import KBFRunning
from railvib.base.numerics import WavenumberQuadrature
from railvib.base.validate import check_choice, check_int, check_real, shown
from railvib.io.transfer_data import read_transfer_csv
from railvib.physics.bands import band_energies
from railvib.physics.excitation import RoughnessSpectrum, axle_box_loads
from railvib.physics.pulses import ExcitationPoints
from railvib.physics.vehicle import Vehicle

ROOT = Path(__file__).resolve().parent.parent


def test_shown_prints_a_numpy_scalar_as_the_python_value_it_holds():
    assert shown(np.float64(3.0)) == "3.0" == repr(3.0)
    assert shown(np.int64(7)) == "7" and shown(np.str_("x")) == "'x'"
    assert shown(np.zeros((2, 3))) == "array of shape (2, 3)"
    assert shown("x") == "'x'" and shown(2.5) == "2.5"


def _one_distance_file(tmp_path: Path) -> Path:
    path = tmp_path / "one.csv"
    path.write_text("distance_m,frequency_Hz,mobility_m_per_s_per_N\n3,10,1e-8\n3,20,5e-9\n")
    return path


#: (what is refused, the call, a fragment the message must hold): each of these printed a
#: numpy scalar's repr before (np.float64(3.0)).
REFUSALS = [
    ("a transfer file with one distance", lambda p: read_transfer_csv(_one_distance_file(p)),
     "got only 3.0 m"),
    ("a roughness wavelength", lambda p: RoughnessSpectrum(
        wavelength=[0.01, 0.1], level=[0.0, 10.0]).rms(np.array([1.0])), "got 1.0"),
    ("a roughness level", lambda p: RoughnessSpectrum(
        wavelength=[0.01, 0.1], level=np.array([0.0, 99.0])), "got 99.0"),
    ("an axle-box acceleration", lambda p: axle_box_loads(np.array([2e4]), 1500.0),
     "got 20000.0"),
    ("a wheelset mass", lambda p: axle_box_loads(np.array([1.0]), np.float64(-1.0)),
     "got -1.0"),
    ("a frequency grid", lambda p: band_energies(np.array([1.0, 3.0, 2.0]), np.ones(3)),
     "f[1] = 3.0 Hz followed by f[2] = 2.0 Hz"),
    ("a KB filter state", lambda p: setattr(KBFRunning(1024.0), "state",
                                            np.r_[np.zeros(6), -1.0, 0.0]), "got -1.0, 0.0"),
    ("a KB sample", lambda p: KBFRunning(1024.0).step(np.float64("nan")), "got nan"),
    ("a vehicle", lambda p: Vehicle(bogie_distance=np.float64(2.0)), "got 2.0 m"),
    ("excitation points", lambda p: ExcitationPoints(length=np.float64(1.0)), "got 1.0"),
    ("a quadrature", lambda p: WavenumberQuadrature(panel_width=np.float64(9.0)), "got 9.0"),
    ("a complex number", lambda p: check_real("x", np.complex128(1 + 2j)), "got (1+2j)"),
    ("a fractional integer", lambda p: check_int("n", np.float64(1.5), 0, 3), "got 1.5"),
    ("a choice", lambda p: check_choice("kind", np.str_("z"), ("a", "b")), "got 'z'"),
]  # fmt: skip


@pytest.mark.parametrize(("what", "call", "fragment"), REFUSALS, ids=[r[0] for r in REFUSALS])
def test_refusals_name_values_as_python_prints_them(tmp_path, what, call, fragment):
    with pytest.raises(ValueError) as caught:
        call(tmp_path)
    message = str(caught.value)
    assert fragment in message, message
    assert "np." not in message, message


def test_fit_soil_on_a_file_with_one_distance_says_the_distance(tmp_path):
    path = _one_distance_file(tmp_path)
    result = subprocess.run(
        [sys.executable, "-m", "railvib.shells.cli", "fit-soil", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert result.returncode == 2
    assert "got only 3.0 m" in result.stderr and "np." not in result.stderr


def _help_texts():
    from railvib.shells.cli import _parser

    parser = _parser()
    yield "railvib", parser.format_help()
    (commands,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, subparser in commands.choices.items():
        yield f"railvib {name}", subparser.format_help()


def test_no_help_text_of_railvib_shows_argparse_escapes():
    """``railvib fit-soil --help`` printed "90 %%": argparse formats help strings with %, not
    descriptions; every text renders and none shows a doubled %."""
    texts = dict(_help_texts())
    assert len(texts) == 9  # railvib and its 8 subcommands (mitigation the eighth)
    for name, text in texts.items():
        assert "%%" not in text and "%(" not in text, name
    assert "90 % intervals" in texts["railvib fit-soil"]


@pytest.mark.parametrize(
    "script",
    ["build_fmu.py", "examples/coupled_simulation.py", "examples/coupled_system_ssp.py"],
)
def test_no_help_text_of_the_scripts_shows_argparse_escapes(script):
    result = subprocess.run(
        [sys.executable, str(ROOT / script), "--help"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert result.returncode == 0, result.stderr
    assert "%%" not in result.stdout and "usage:" in result.stdout


def test_a_refused_predict_argument_names_a_numpy_value_plainly():
    with pytest.raises(railvib.ArgumentError) as caught:
        railvib.predict(
            scenario="standard", speed=np.float64(30.0), stiffness_scatter=np.float64(2)
        )
    assert str(caught.value) == "stiffness_scatter must lie in [0, 0.95], got 2.0"


BUILD_REFUSALS = [
    (["--run", "--speed-kmh", "500"], "--speed-kmh must lie in [3.6, 360] km/h, got 500.0"),
    (["--run", "--distance", "-5"], "--distance must lie in [1, 200] m, got -5.0"),
    (["--run", "--scenario", "sitew"], "--scenario must be one of the bundled scenarios"),
    (["--run", "--realisations", "100001"], "--realisations must be an integer in [0, 100000]"),
    (["--speed-kmh", "100"], "--speed-kmh is an option of --run"),
    (["--run", "--seed", "1", "--seed", "2"], "argument --seed: given twice (1, then 2)"),
]


@pytest.mark.parametrize(("options", "message"), BUILD_REFUSALS)
def test_build_fmu_checks_its_options_before_it_builds(tmp_path, options, message):
    """``build_fmu.py --run --speed-kmh 500`` rebuilt the FMU first, then named 138.888 m/s."""
    destination = tmp_path / "RailVib.fmu"
    result = subprocess.run(
        [sys.executable, str(ROOT / "build_fmu.py"), "--dest", str(destination), *options],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert result.returncode == 2, result.stdout + result.stderr
    assert f"build_fmu.py: error: {message}" in result.stderr
    assert "138.8" not in result.stderr and not destination.exists() and result.stdout == ""
