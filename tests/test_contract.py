"""The accuracy contract (issue 30): the default numerical settings against the converged
reference, refinement 8 of every quadrature (railvib.base.numerics), within 1e-4 relative
(0.001 dB) in every band of every part, for each soil family (tests/contract_cases.py).

The full run (six soils, every band, 3/10/30 m, refinement 8: about an hour and 2–3 GB per
soil) runs with ``--contract``; ``--contract-record FILE`` appends its figures to FILE
(benchmarks/results-numerics-*.txt). The default suite runs a reduced form: two soils, the
bands up to 40 Hz at 10 m, against refinement 4. Each run also checks that the reference
has converged: half its refinement is within a tenth of the tolerance of it.
"""

from __future__ import annotations

import json

import contract_cases as contract

TOLERANCE = 1e-4


def pytest_generate_tests(metafunc):
    if "soil" in metafunc.fixturenames:
        full = metafunc.config.getoption("--contract")
        names = list(contract.SOILS) if full else ["halfspace-stiff", "layer-stiff"]
        metafunc.parametrize("soil", names)


def _runs(soil: str, form: dict, environment: dict | None = None) -> dict:
    """The three fresh processes of ``soil``'s check (refinement 1, the reference, half the
    reference): ``{refinement: (bands, figures)}``."""
    refinements = (1.0, form["reference"], form["reference"] / 2.0)
    return {
        refinement: contract.fresh(soil, refinement, form, environment=environment)
        for refinement in refinements
    }


def background_jobs(items, config, tmp_path_factory, environment) -> dict:
    """The reduced form's fresh processes, run in the session's background (tests/conftest.py)
    while other modules' tests run (each its own process: cold caches, its own peak memory).
    The full form's run in the test, one after the other, so that the recorded seconds and
    peaks (2-3 GB each) are those of a process alone."""
    if config.getoption("--contract"):
        return {}
    soils = [item.callspec.params["soil"] for item in items if hasattr(item, "callspec")]
    return {
        f"contract-{soil}": (lambda soil=soil: _runs(soil, contract.REDUCED, environment))
        for soil in soils
    }


def test_the_default_bands_are_within_1e_4_of_the_converged_reference(soil, request, background):
    full = request.config.getoption("--contract")
    form = contract.FULL if full else contract.REDUCED
    if full:
        runs = _runs(soil, form)
    else:
        runs = background.result(f"contract-{soil}", lambda: _runs(soil, form))
    values, default = runs[1.0]
    reference, converged = runs[form["reference"]]
    half, _ = runs[form["reference"] / 2.0]
    errors = contract.errors(values, reference)
    convergence = contract.errors(half, reference)
    record = request.config.getoption("--contract-record")
    if record:
        line = {
            "soil": soil,
            "form": "full" if full else "reduced",
            "reference_refinement": form["reference"],
            "errors": errors,
            "half_reference_errors": convergence,
            "default_seconds": default["seconds"],
            "reference_seconds": converged["seconds"],
            "reference_peak_GB": converged["peak_bytes"] / 1e9,
        }
        with open(record, "a", encoding="utf-8") as stream:
            stream.write(json.dumps(line) + "\n")
    for part, error in errors.items():
        assert error <= TOLERANCE, (soil, part, error)
    # the reference is converged: half its refinement is within a tenth of the tolerance
    for part, error in convergence.items():
        assert error <= 0.1 * TOLERANCE, (soil, "reference", part, error)
