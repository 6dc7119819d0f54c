import sys
from pathlib import Path

import pytest

# analytic reference solutions live beside the tests, in tests/reference/
sys.path.insert(0, str(Path(__file__).parent))


def pytest_addoption(parser):
    parser.addoption(
        "--fmu-repeats",
        type=int,
        default=2,
        help="fresh processes of the FMU's two-extraction host case (tests/test_fmu_hosts.py); "
        "20 before an FMU change is called done",
    )
    parser.addoption(
        "--property-cases",
        type=int,
        default=0,
        help="cases of the finite-results property test (tests/test_finite.py) drawn over the "
        "whole public range, refinement up to 4 (default 0: a seeded handful, refinement <= 1)",
    )
    parser.addoption(
        "--property-seed",
        type=int,
        default=29,
        help="seed of the finite-results property test's cases",
    )
    parser.addoption(
        "--contract",
        action="store_true",
        default=False,
        help="the full accuracy contract (tests/test_contract.py): six soils, every band, "
        "against refinement 8 (about an hour in all, 1.3-2.3 GB per soil)",
    )
    parser.addoption(
        "--contract-record",
        default=None,
        help="append the contract's figures (JSON lines) to this file",
    )
    parser.addoption(
        "--dask-repeats",
        type=int,
        default=1,
        help="fresh runs of the README's FMU sweep (tests/test_dask_runs.py); 10 before a change "
        "of the Dask machinery is called done",
    )


@pytest.fixture(scope="session")
def built_fmu(tmp_path_factory) -> Path:
    """RailVib.fmu as ``build_fmu.py`` makes it, built once for the Dask tests (test_sweep.py,
    test_dask_runs.py), outside the source tree."""
    pytest.importorskip("fmpy")
    from fmu_helpers import build_fmu

    return build_fmu(tmp_path_factory.mktemp("dask-fmu") / "RailVib.fmu")
