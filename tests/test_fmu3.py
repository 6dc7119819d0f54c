"""Tests of RailVib-fmi3.fmu (``build_fmu.py --fmi 3``): its interface against the FMI 2.0 FMU's,
and the behaviour that differs from it (FMI 3.0 arrays, calls a host should not make).

The model side is shared with the FMI 2.0 FMU (``fmu_src/railvib_fmu_model.py``) and tested
through it in ``tests/test_fmu.py``; the host patterns of both versions, in fresh processes,
are ``tests/test_fmu_hosts.py``. Here the FMU is built once and driven in this process through
fmpy's ``FMU3Slave`` (it loads its own railvib privately, beside the FMI 2.0 FMU that
``test_fmu.py`` may have loaded: a test of the two in one process too).
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip(
    "pythonfmu3", reason="the FMI 3 tests need pythonfmu3 (pip install -e '.[fmu]')"
)
fmpy = pytest.importorskip("fmpy", reason="the FMU tests need fmpy (pip install -e '.[fmu]')")

from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402
from fmu_helpers import (  # noqa: E402
    BAD_INPUTS,
    DEFAULTS,
    FMI_DISCARD,
    FMI_ERROR,
    FMI_OK,
    N_BANDS,
    Slave3,
    assert_outputs_equal,
    outputs,
    reference,
)

import railvib  # noqa: E402
from railvib.physics.bands import band_centres  # noqa: E402

ARRAYS = ("f_centre", "v_total", "v_dynamic", "v_static", "F_dynamic")


@pytest.fixture(scope="module")
def fmus(built_fmu, built_fmu3) -> dict[int, Path]:
    return {2: built_fmu, 3: built_fmu3}  # the session's builds (tests/conftest.py)


@pytest.fixture(scope="module")
def descriptions(fmus) -> dict:
    return {version: read_model_description(str(path)) for version, path in fmus.items()}


@pytest.fixture(scope="module")
def unzipdir(fmus, tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("unzip3")
    return Path(fmpy.extract(str(fmus[3]), unzipdir=str(folder)))


@pytest.fixture
def slave(unzipdir, descriptions):
    with Slave3(unzipdir, descriptions[3]) as instance:
        yield instance


def test_model_description_is_valid_fmi3_with_arrays(fmus, descriptions):
    assert validate_fmu(str(fmus[3])) == []
    md = descriptions[3]
    assert md.fmiVersion == "3.0" and md.modelName == "RailVib"
    assert md.coSimulation.modelIdentifier == "RailVib"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    variables = {v.name: v for v in md.modelVariables}
    # only types whose FMI 3 calls pythonfmu3 implements
    assert {v.type for v in md.modelVariables} == {"Float64", "Int32", "UInt64", "String"}
    bands = variables["n_bands"]
    assert (bands.causality, bands.variability, int(bands.start)) == (
        "structuralParameter",
        "fixed",
        N_BANDS,
    )
    assert variables["time"].causality == "independent"
    for name in (*ARRAYS, "axle_box_acceleration"):
        (dimension,) = variables[name].dimensions
        assert dimension.variable is bands, name
    np.testing.assert_allclose(
        [float(v) for v in variables["f_centre"].start.split()], band_centres(), rtol=1e-15
    )
    names = zipfile.ZipFile(fmus[3]).namelist()
    for required in (
        "binaries/x86_64-linux/RailVib.so",
        "resources/railvib_fmu3.py",
        "resources/railvib_fmu3_slave.py",
        "resources/railvib_fmu_model.py",
        "resources/railvib/__init__.py",
        "resources/models/scenarios/standard.toml",
    ):
        assert required in names, required


def test_every_fmi2_variable_has_its_fmi3_counterpart(descriptions):
    """Same names (an FMI 2 element v_total[3] is element 3 of the FMI 3 array), causality,
    variability, units, ranges, start values and descriptions: one declaration."""
    two = {v.name: v for v in descriptions[2].modelVariables}
    three = {v.name: v for v in descriptions[3].modelVariables}
    kinds = {"Real": "Float64", "Integer": "Int32", "String": "String"}
    assert {name.partition("[")[0] for name in two} == set(three) - {"n_bands", "time"}
    for name, variable in two.items():
        base, _, index = name.partition("[")
        counterpart = three[base]
        assert kinds[variable.type] == counterpart.type, name
        assert (variable.causality, variable.variability) == (
            counterpart.causality,
            counterpart.variability,
        ), name
        for attribute in ("unit", "min", "max"):
            assert getattr(variable, attribute) == getattr(counterpart, attribute), (
                name,
                attribute,
            )
        if variable.type == "Real" and variable.start is not None:
            starts = str(counterpart.start).split()
            start = starts[int(index[:-1]) - 1] if index else starts[0]
            assert float(variable.start) == pytest.approx(float(start), rel=1e-15), name
        elif variable.start is not None:
            assert str(variable.start) == str(counterpart.start), name
        if not index:
            assert variable.description == counterpart.description, name
        else:  # FMI 2: band/element 3; FMI 3: band/element i
            assert counterpart.description.startswith(variable.description[:20]), name
    assert {u.name for u in descriptions[2].unitDefinitions} == {
        u.name for u in descriptions[3].unitDefinitions
    }


def test_array_outputs_equal_predict_right_after_initialisation(slave):
    slave.initialise()
    assert_outputs_equal(outputs(slave), reference(), rtol=1e-12)
    for name in ARRAYS:
        assert len(slave.get(name)) == N_BANDS
    assert slave.errors() == []


@pytest.mark.parametrize(("name", "value", "fragments"), BAD_INPUTS)
def test_bad_start_value_is_refused_with_an_error_message(slave, name, value, fragments):
    slave.initialise(**{name: value})
    errors = slave.errors()
    assert errors and all(fragment in errors[0] for fragment in fragments), errors
    assert [s for s, _, t in slave.messages if t == errors[0]] == [FMI_ERROR]
    assert "fmi3DoStep returns fmi3Discard" in errors[0] or name == "scenario"
    assert slave.get(name) == DEFAULTS[name]  # refused: the parameter keeps its value
    assert all(np.all(outputs(slave)[k] == 0.0) for k in ("v_total", "F_dynamic", "v_rms"))
    assert slave.step() == FMI_DISCARD
    slave.set(**{name: DEFAULTS[name]})  # a valid value clears the refusal
    assert slave.step() == FMI_OK
    assert_outputs_equal(outputs(slave), reference(), rtol=1e-12)


def test_axle_box_acceleration_array_equals_predict(slave):
    acceleration = np.linspace(0.5, 3.0, N_BANDS)  # m/s², band by band
    slave.set(axle_box_acceleration=acceleration)
    assert slave.get("axle_box_acceleration") == list(acceleration)
    slave.initialise()
    assert slave.step() == FMI_OK
    prediction = railvib.predict(
        scenario=railvib.load_scenario("standard"),
        speed=DEFAULTS["train_speed"],
        stiffness_scatter=0.5,
        distance=10.0,
        axle_box_acceleration=acceleration,
    )
    np.testing.assert_allclose(slave.get("v_total"), np.ravel(prediction.total), rtol=1e-12)
    np.testing.assert_allclose(slave.get("F_dynamic"), 1500.0 * acceleration, rtol=1e-12)


def test_soil_parameter_equals_predict_with_that_soil(slave):
    """The soil parameter (issue 21) is on the shared model side: the FMI 3.0 FMU has it too."""
    slave.initialise(soil="site_w")
    assert slave.step() == FMI_OK and slave.errors() == []
    prediction = railvib.predict(
        scenario=railvib.load_scenario("standard"),
        soil=railvib.load_soil("site_w"),
        speed=DEFAULTS["train_speed"],
        stiffness_scatter=0.5,
        distance=10.0,
    )
    np.testing.assert_allclose(slave.get("v_total"), np.ravel(prediction.total), rtol=1e-12)
    slave.set(soil="no_such_soil")
    assert any("soil = 'no_such_soil' refused" in message for message in slave.errors())


def test_track_parameter_equals_predict_on_that_track(slave):
    """The track parameter (issue 32) is on the shared model side: the FMI 3.0 FMU has it too."""
    slave.initialise(track="ballast_mat_soft")
    assert slave.step() == FMI_OK and slave.errors() == []
    prediction = railvib.predict(
        scenario=railvib.load_scenario("standard"),
        track=railvib.load_track("ballast_mat_soft"),
        speed=DEFAULTS["train_speed"],
        stiffness_scatter=0.5,
        distance=10.0,
    )
    np.testing.assert_allclose(slave.get("v_total"), np.ravel(prediction.total), rtol=1e-12)
    slave.set(track="no_such_track")
    assert any("track = 'no_such_track' refused" in message for message in slave.errors())


def test_a_bad_element_refuses_the_whole_array(slave):
    values = [1.0] * N_BANDS
    values[6] = math.nan
    slave.set(axle_box_acceleration=values)
    (message,) = slave.errors()
    assert "axle_box_acceleration[7] must lie in [0, 10000] m/s2, got nan" in message
    assert slave.get("axle_box_acceleration") == [0.0] * N_BANDS
    slave.initialise()
    assert slave.step() == FMI_DISCARD


def test_simulate_fmu_records_arrays_and_raises_on_a_refusal(unzipdir):
    result = simulate_fmu(
        str(unzipdir), stop_time=0.2, output_interval=0.1, output=["v_total", "v_rms"]
    )
    assert result["v_total"].shape == (3, N_BANDS) and result["time"][-1] == pytest.approx(0.2)
    np.testing.assert_allclose(result["v_total"][-1], reference()["v_total"], rtol=1e-12)
    with pytest.raises(Exception, match="fmi3DoStep failed with status 2"):  # fmi3Discard
        simulate_fmu(str(unzipdir), start_values={"distance": 500.0}, stop_time=0.2)


def test_cross_check_submission_for_fmi3_is_valid_and_reproduced(tmp_path):
    """``build_fmu.py --fmi 3 --cross-check DIR``: the FMI 3.0 folder, scalar columns only,
    checked by fmpy's ``validate_test_fmu`` and ``validate_result`` (the command calls them
    directly: fmpy's repository validator skips FMI 3.0 folders)."""
    import csv
    import subprocess
    import sys

    from fmu_helpers import BUILD_SCRIPT, ROOT

    # --no-tables: the FMU of --dest (not what is checked here) is built lean, without the
    # 50 MB of tables to compress; the submission's FMU is built without them anyway
    command = [sys.executable, str(BUILD_SCRIPT), "--fmi", "3", "--dest", str(tmp_path / "x.fmu")]
    command.append("--no-tables")
    run = subprocess.run(
        [*command, "--cross-check", str(tmp_path / "cc")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    (model,) = (tmp_path / "cc").glob("fmus/*/*/*/railvib/*/RailVib")
    assert model.relative_to(tmp_path / "cc").parts[:4] == ("fmus", "3.0", "cs", "x86_64-linux")
    assert {p.name for p in model.iterdir()} == {
        "RailVib.fmu",
        "RailVib_ref.csv",
        "RailVib_ref.opt",
        "ReadMe.md",
    }
    assert read_model_description(str(model / "RailVib.fmu")).fmiVersion == "3.0"
    with open(model / "RailVib_ref.csv") as stream:
        header = next(csv.reader(stream))
        row = next(csv.reader(stream))
    assert header == ["time", "v_ground", "a_ground", "v_rms", "KB_Fmax", "VdB_max"]
    assert float(row[header.index("v_rms")]) == pytest.approx(reference()["v_rms"], rel=1e-11)
    # the command checked the folder (validate_test_fmu) and the copied FMU's result against the
    # reference (validate_result, RelTol) itself: exit 0 and its statement say it passed
    assert "the FMU reproduces its reference" in run.stdout


def test_a_build_for_another_numpy_is_refused_and_says_why(fmus, tmp_path):
    """The refusal raises in the slave's constructor: pythonfmu3 passes its text to the host
    (as fmi3Fatal of the failed fmi3InstantiateCoSimulation, which returns NULL) and the
    process goes on."""
    import json

    from fmu_helpers import fmu_messages

    other = tmp_path / "RailVibOldNumpy-fmi3.fmu"
    with zipfile.ZipFile(fmus[3]) as source, zipfile.ZipFile(other, "w") as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "resources/railvib_build.json":
                info = json.loads(data)
                info.update(build_id="01dnumpy0000003f", numpy="1.26.4")
                data = json.dumps(info).encode()
            target.writestr(item, data)
    folder = Path(fmpy.extract(str(other), unzipdir=str(tmp_path / "unzip")))
    with pytest.raises(Exception, match="Failed to instantiate"):
        Slave3(folder, read_model_description(str(folder)), "old-numpy3")
    messages = [text for _, _, text in fmu_messages("old-numpy3")]
    assert any("numpy 1.26.4" in m and np.__version__ in m for m in messages), messages
