"""Precomputed soil tables (models/tables/<scenario>.npz): same results, never stale or fatal."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import railvib
from railvib.analyses.table_builder import write_scenario_tables
from railvib.base.memo import CACHE
from railvib.io.models import load_scenario, using_models
from railvib.io.scenario_tables import table_file
from railvib.physics.soil._store import CODE_VERSION, load_tables, save_tables

ROOT = Path(__file__).resolve().parent.parent
ARGUMENTS = {"speed": 160 / 3.6, "stiffness_scatter": 0.5, "distance": 10.0}


@pytest.fixture()
def models(tmp_path):
    """A copy of models/ without precomputed tables."""
    target = tmp_path / "models"
    shutil.copytree(ROOT / "models", target, ignore=shutil.ignore_patterns("tables"))
    railvib.clear_caches()
    yield target
    railvib.clear_caches()


def _write(models: Path) -> tuple[Path, bool]:
    with using_models(models):
        return write_scenario_tables(
            "standard", speed=ARGUMENTS["speed"], distances=[10.0], sampling_rate=1024.0
        )


def _predict(models: Path):
    with using_models(models):
        return railvib.predict(scenario=load_scenario("standard"), **ARGUMENTS)


def test_results_with_tables_equal_those_computed_bit_for_bit(models):
    computed = _predict(models)  # no table file yet: everything computed
    path, written = _write(models)
    assert written and path == models / "tables" / "standard.npz"
    railvib.clear_caches()
    loaded = _predict(models)  # load_scenario adds the file's tables
    for name in ("total", "quasi_static", "scattered", "dynamic", "dynamic_load"):
        assert np.array_equal(getattr(loaded, name), getattr(computed, name)), name
    # and the tables did spare the soil's work: no strip table was computed again
    railvib.clear_caches()
    with using_models(models):
        load_scenario("standard")
    tables = {key for key in CACHE._entries if isinstance(key, str)}
    assert any(key.startswith("strip_table-") for key in tables)
    _predict(models)
    assert {key for key in CACHE._entries if isinstance(key, str) and "strip_table" in key} == {
        key for key in tables if "strip_table" in key
    }


def test_a_scenario_read_without_tables_gets_them_at_the_next_load(models, monkeypatch):
    """load_scenario(tables=False) (the FMU's start) reads the models only; the next call
    with tables adds the file's tables, to the same scenario object, and only once."""
    _write(models)
    railvib.clear_caches()

    def tables_held() -> set[str]:
        return {key for key in CACHE._entries if isinstance(key, str)}

    with using_models(models):
        scenario = load_scenario("standard", tables=False)
        assert tables_held() == set()
        assert load_scenario("standard") is scenario
        held = tables_held()
        assert any(key.startswith("strip_table-") for key in held)
        reads = []
        monkeypatch.setattr(CACHE, "load", lambda *a, **k: reads.append(a) or 0)
        assert load_scenario("standard") is scenario
        assert load_scenario("standard", tables=False) is scenario
    assert reads == [] and tables_held() == held


def test_tables_are_rewritten_only_when_stale(models):
    path, written = _write(models)
    assert written
    first = path.read_bytes()
    assert _write(models) == (path, False)  # up to date: kept
    # the same tables give the same bytes (no time stamps): builds are reproducible
    railvib.clear_caches()
    with using_models(models):
        load_scenario("standard")
    save_tables(path.with_name("again.npz"))
    assert path.with_name("again.npz").read_bytes() == first
    # a changed scenario file makes them stale
    scenario = models / "scenarios" / "standard.toml"
    scenario.write_text(scenario.read_text().replace("3.0, 5.0, 10.0", "3.0, 5.0, 12.0"))
    assert _write(models)[1]
    stamp = json.loads(path.with_suffix(".json").read_text())
    assert stamp["code_version"] == CODE_VERSION


def test_a_file_of_other_soil_code_is_not_loaded(models, tmp_path):
    path, _ = _write(models)
    railvib.clear_caches()
    other = tmp_path / "other.npz"
    with np.load(path) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["version"] = np.array("0000000000000000")
    np.savez(other, **arrays)
    assert load_tables(other) == 0
    assert load_tables(path) > 0


def test_a_damaged_table_file_is_ignored_with_a_warning(models, caplog):
    path = table_file(models / "scenarios" / "standard.toml")
    path.parent.mkdir()
    path.write_bytes(b"not a zip file")
    with caplog.at_level("WARNING", logger="railvib"):
        prediction = _predict(models)
    assert np.all(np.isfinite(prediction.total))
    assert any("ignored the precomputed tables" in r.getMessage() for r in caplog.records)
    with pytest.raises(ValueError, match="not a table file"):
        load_tables(path)
