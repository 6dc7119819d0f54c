"""Parameter sweeps on Dask: the Cartesian product of :func:`railvib.predict` cases.

``railvib.sweep(scenario="site_w", speed=[27.8, 44.4], distance=[10, 20, 30],
stiffness_scatter=[0.2, 0.5])`` runs every combination (speed × distance × scatter) as one
prediction at one distance, on ``dask.distributed``: a local cluster of worker *processes* by
default (``workers``, default the CPU count), or an existing cluster (``scheduler``, its
address), so that a sweep that outgrows one machine runs unchanged on many.

Cases are grouped by distance (the point-load tables of the soil are cached per distance set)
and the groups split so that every worker gets at least two tasks. A worker process keeps
railvib's caches (:data:`railvib.physics.soil.transfer_cache`, ``railvib.base.memo``) across its
tasks: the soil's strip-stiffness tables are computed once per worker, later cases cost the warm
price. Each case is computed exactly as ``railvib.predict(scenario=..., speed=..., distance=...,
stiffness_scatter=...)`` with a scalar distance, so the results equal a direct call.

``fmu=PATH`` runs the same cases through an FMU (RailVib.fmu) with fmpy on the workers instead
(:mod:`railvib.analyses.sweep_fmu`): the FMU is extracted once per worker process and every case is
a fresh instance of it, freed after its outputs are read. The FMU's outputs are v_total, v_static,
v_dynamic and F_dynamic; a tool-chain validator compares them with the library's sweep.

A case that fails on a worker (an exception, or a worker process that dies) is reported by
its parameters in :attr:`SweepResult.failures`; the results of the other cases are kept. No
sweep waits for ever: when the scheduler is unreachable, no worker is running, or nothing
finishes or runs, for :func:`railvib.analyses.cluster.stall_timeout` seconds (60 by default),
the cases not completed are reported so, with the cause, and the others kept.
A script that runs a local cluster must guard its top level with
``if __name__ == "__main__":`` (the worker processes are spawned and import it). Requires the
``sweep`` extra (``pip install 'railvib[sweep]'``: dask[distributed] and xarray; xarray only for
NetCDF output).
"""

from __future__ import annotations

import csv
import io
import itertools
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..base.validate import check_int
from ..engine.case import check_distances, check_fmu_argument, check_speed
from ..engine.options import OPTION, SWEEP_AXES
from ..engine.predict import predict
from ..io.models import load_scenario, load_soil, soil_path
from ..physics.passage import BandGrid
from ..physics.soil import HalfSpace, LayeredSoil
from .cluster import check_engine, gather, import_distributed, progress_reporter, worker_count
from .cluster import client as _client
from .worker_memory import check_tasks, prediction_need

#: Band columns of the tidy table: (CSV name, Prediction attribute), as ``predict --format csv``.
COLUMNS = (
    ("v_total_m_per_s", "total"),
    ("v_static_m_per_s", "static"),
    ("v_quasi_static_m_per_s", "quasi_static"),
    ("v_scattered_m_per_s", "scattered"),
    ("v_dynamic_m_per_s", "dynamic"),
)
#: The columns an FMU provides (it has no quasi-static and scattered outputs).
FMU_COLUMNS = ("v_total_m_per_s", "v_static_m_per_s", "v_dynamic_m_per_s")
LOAD_COLUMN = "F_dynamic_N"
CASE_COLUMNS = ("case", "speed_m_per_s", "speed_km_per_h", "distance_m", "stiffness_scatter")


@dataclass(frozen=True, kw_only=True)
class Case:
    """One prediction of a sweep: SI units (speed m/s, distance m, scatter 1)."""

    index: int
    speed: float
    distance: float
    stiffness_scatter: float

    def describe(self, scenario: str) -> str:
        """The case by its parameters, for messages."""
        return (
            f"case {self.index} (scenario {scenario!r}, speed {self.speed * 3.6:g} km/h, "
            f"distance {self.distance:g} m, stiffness scatter {self.stiffness_scatter:g})"
        )


@dataclass(frozen=True, kw_only=True)
class SweepResult:
    """The results of :func:`sweep`.

    Attributes
    ----------
    scenario : str
        The scenario's name.
    speeds, distances, scatters : tuple of float
        The swept values (m/s, m, 1), in the order given.
    cases : tuple of Case
        Every case, index = position in the Cartesian product (speed slowest, scatter fastest).
    band_centres : ndarray
        Nominal one-third-octave band centres, Hz.
    values : dict of str to ndarray
        Per column (``v_total_m_per_s``, …, ``F_dynamic_N``) an array of shape
        (n_speeds, n_distances, n_scatters, n_bands); NaN only where a case failed.
    failures : dict of int to str
        Case index → message (naming the case, "failed: ..." with the error, or "not
        completed: ..." with why the run was given up) for every case without a result.
    source : str
        ``"railvib.engine.predict"`` or ``"fmu:<file name>"``.
    """

    scenario: str
    speeds: tuple[float, ...]
    distances: tuple[float, ...]
    scatters: tuple[float, ...]
    cases: tuple[Case, ...]
    band_centres: np.ndarray
    values: dict = field(default_factory=dict)
    failures: dict = field(default_factory=dict)
    source: str = "railvib.engine.predict"

    @property
    def columns(self) -> list[str]:
        """The columns of :meth:`rows`: case parameters, band centre, band values."""
        return [*CASE_COLUMNS, "band_centre_Hz", *self.values]

    def rows(self) -> list[dict]:
        """The tidy table: one row per successful case × band."""
        rows = []
        for case in self.cases:
            if case.index in self.failures:
                continue
            where = self._position(case)
            for j, centre in enumerate(self.band_centres):
                row = {
                    "case": case.index,
                    "speed_m_per_s": case.speed,
                    "speed_km_per_h": case.speed * 3.6,
                    "distance_m": case.distance,
                    "stiffness_scatter": case.stiffness_scatter,
                    "band_centre_Hz": float(centre),
                }
                for name, array in self.values.items():
                    row[name] = float(array[(*where, j)])
                rows.append(row)
        return rows

    def _position(self, case: Case) -> tuple[int, int, int]:
        per_speed = len(self.distances) * len(self.scatters)
        return (
            case.index // per_speed,
            (case.index // len(self.scatters)) % len(self.distances),
            case.index % len(self.scatters),
        )

    def csv(self) -> str:
        """The tidy table as CSV text (header line, ``repr``-exact floats)."""

        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=self.columns, lineterminator="\n")
        writer.writeheader()
        writer.writerows(self.rows())
        return buffer.getvalue()

    def dataset(self):
        """The results as an ``xarray.Dataset`` (dims speed, distance, stiffness_scatter, band;
        failed cases are NaN, the netCDF convention for missing values). Needs xarray."""
        import xarray  # deferred: the sweep extra, only for NetCDF

        dims = ("speed", "distance", "stiffness_scatter", "band_centre")
        variables = {name: (dims, array) for name, array in self.values.items()}
        coordinates = {
            "speed": ("speed", np.array(self.speeds), {"units": "m/s"}),
            "distance": ("distance", np.array(self.distances), {"units": "m"}),
            "stiffness_scatter": ("stiffness_scatter", np.array(self.scatters), {"units": "1"}),
            "band_centre": ("band_centre", np.array(self.band_centres), {"units": "Hz"}),
        }
        attributes = {
            "scenario": self.scenario,
            "source": self.source,
            "failed_cases": ", ".join(str(i) for i in sorted(self.failures)) or "none",
        }
        return xarray.Dataset(variables, coords=coordinates, attrs=attributes)


# --------------------------------------------------------------------------- the sweep
def sweep(
    *,
    speed: Sequence[float] | float,
    distance: Sequence[float] | float,
    stiffness_scatter: Sequence[float] | float = 0.5,
    scenario: str = "standard",
    method: str = "expectation",
    realisations: int = 100,
    seed: int = 1,
    points_per_band: int = 16,
    workers: int | None = None,
    scheduler: str | None = None,
    fmu: str | os.PathLike | None = None,
    progress: bool | Callable[[int, int], None] = False,
    soil: object = None,
) -> SweepResult:
    """Run the Cartesian product of predictions (speed × distance × scatter) on Dask.

    Parameters
    ----------
    speed : float or sequence of float
        Train speeds, m/s, each in [1, 0.85 v_S,min of the scenario's soil).
    distance : float or sequence of float
        Receiver distances from the track, m, > 0.
    stiffness_scatter : float or sequence of float
        Support stiffness scatter q, 1, in [0, 0.95].
    scenario : str
        Name of a scenario in ``models/scenarios``.
    method, realisations, seed : optional
        As :func:`railvib.predict` (expectation by default).
    points_per_band : int
        Frequency points per band, in [1, 4096] (16 as predict; an FMU always uses 16).
    workers : int, optional
        Worker processes of the local cluster, >= 1 (default the CPU count).
    scheduler : str, optional
        Address of an existing Dask scheduler (then ``workers`` must not be given).
    fmu : path, optional
        Run the cases through this FMU (fmpy on the workers) instead of railvib.predict.
    progress : bool or callable
        True: a progress bar on stderr; a callable gets (cases done, cases in all).
    soil : str, path, HalfSpace or LayeredSoil, optional
        The soil instead of the scenario's: a name in ``models/soils``, the path of a soil file
        (e.g. from ``railvib fit-soil``) or a soil object (not with ``fmu``, whose String
        parameter ``soil`` takes the name, or the file's absolute path).

    Returns
    -------
    SweepResult

    Raises
    ------
    ValueError
        For a bad argument (naming it and its allowed range), a missing ``dask.distributed``,
        or a scheduler that cannot be reached.
    """
    plan = _plan(
        scenario=scenario,
        speed=speed,
        distance=distance,
        stiffness_scatter=stiffness_scatter,
        method=method,
        realisations=realisations,
        seed=seed,
        points_per_band=points_per_band,
        fmu=fmu,
        soil=soil,
    )
    workers, scheduler = check_engine(workers, scheduler)
    report = progress_reporter(progress, "sweep", "cases")
    distributed = import_distributed("railvib sweep")
    with _client(distributed, workers, scheduler) as client:
        outcomes = _run(distributed, client, plan, report)
    return _collect(plan, outcomes)


@dataclass(frozen=True, kw_only=True)
class _Plan:
    scenario: str
    speeds: tuple[float, ...]
    distances: tuple[float, ...]
    scatters: tuple[float, ...]
    cases: tuple[Case, ...]
    settings: dict
    fmu: Path | None
    band_centres: np.ndarray


def _axis_value(name: str, value: float, soil) -> float:
    """One value of the sweep's axis ``name`` (an option of :data:`SWEEP_AXES`), checked by the
    case layer as predict checks it."""
    if name == "speed":
        return check_speed(value, soil)
    if name == "distance":
        return float(check_distances(value))
    return OPTION[name].check(value)


def _values(name: str, value: object) -> tuple[float, ...]:
    array = np.atleast_1d(np.asarray(value, dtype=float)) if value is not None else np.zeros(0)
    if array.ndim != 1 or array.size == 0:
        raise ValueError(f"{name} must be a number or a non-empty list of numbers, got {value!r}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return tuple(float(v) for v in array)


def _soil(soil: object, fmu: object) -> tuple[object, str]:
    """The sweep's soil (None: the scenario's) and the FMU's ``soil`` parameter for it."""
    if soil is None:
        return None, ""
    if isinstance(soil, HalfSpace | LayeredSoil):
        if fmu is not None:
            raise ValueError(
                "an FMU sweep takes the soil as a name in models/soils or the path of a soil "
                f"file (the FMU's String parameter soil), got a {type(soil).__name__} object"
            )
        return soil, ""
    if not isinstance(soil, str | os.PathLike) or not str(soil):
        raise ValueError(f"soil must be a soil name, a soil file's path or a soil, got {soil!r}")
    path = soil_path(soil)
    named = isinstance(soil, str) and path.stem == soil and path.parent.name == "soils"
    return load_soil(soil), str(soil) if named else str(path.resolve())


def _plan(*, scenario, speed, distance, stiffness_scatter, method, realisations, seed,
          points_per_band, fmu, soil=None) -> _Plan:  # fmt: skip

    if not isinstance(scenario, str):
        raise ValueError(f"scenario must be the name of a scenario, got {scenario!r}")
    loaded = load_scenario(scenario)
    soil, soil_parameter = _soil(soil, fmu)
    if soil is not None:
        loaded = replace(loaded, soil=soil)
    given = {"speed": speed, "distance": distance, "stiffness_scatter": stiffness_scatter}
    speeds, distances, scatters = (
        tuple(_axis_value(name, value, loaded.soil) for value in _values(name, given[name]))
        for name in SWEEP_AXES
    )
    OPTION["method"].check(method)
    realisations = OPTION["realisations"].check(realisations)
    seed = check_fmu_argument("seed", seed)  # the FMU's range: a sweep may run through it
    points_per_band = check_int("points_per_band", points_per_band, 1, 4096)
    path = None
    if fmu is not None:
        path = Path(fmu)
        if path.suffix.lower() != ".fmu" or not path.is_file():
            raise ValueError(f"fmu must name an existing .fmu file, got {str(path)!r}")
        if points_per_band != 16:
            raise ValueError(f"an FMU sweep uses 16 points per band, got {points_per_band}")
    product = itertools.product(speeds, distances, scatters)
    cases = tuple(
        Case(index=i, speed=v, distance=x, stiffness_scatter=q)
        for i, (v, x, q) in enumerate(product)
    )
    settings = {
        "scenario": scenario,
        "method": method,
        "realisations": realisations,
        "seed": seed,
        "points_per_band": points_per_band,
        "soil": soil,
        "soil_parameter": soil_parameter,
    }
    return _Plan(
        scenario=scenario,
        speeds=speeds,
        distances=distances,
        scatters=scatters,
        cases=cases,
        settings=settings,
        fmu=path,
        band_centres=BandGrid(points_per_band=points_per_band).nominal,
    )


def _groups(cases: Sequence[Case], workers: int) -> list[list[Case]]:
    """Cases grouped by distance (shared point-load tables), split so that there are at least
    two tasks per worker."""
    by_distance: dict[float, list[Case]] = {}
    for case in cases:
        by_distance.setdefault(case.distance, []).append(case)
    pieces = max(1, math.ceil(2 * workers / len(by_distance)))
    groups = []
    for members in by_distance.values():
        size = max(1, math.ceil(len(members) / pieces))
        groups.extend(members[i : i + size] for i in range(0, len(members), size))
    return groups


def _run(distributed, client, plan: _Plan, report) -> dict[int, tuple[dict | None, str | None]]:
    """Submit the groups, collect (values, message) per case index as they complete (message
    None, ``"failed: ..."`` or ``"not completed: ..."``; :func:`railvib.analyses.cluster.gather`
    bounds the wait)."""
    workers = worker_count(client)
    groups = _groups(plan.cases, workers)
    if plan.fmu is None:
        function, arguments = run_cases, plan.settings
    else:
        from . import sweep_fmu  # deferred: it imports dask's distributed (the sweep extra)

        try:
            function, arguments = sweep_fmu.prepare(client, plan.fmu, plan.settings)
        except Exception as error:  # a worker's setup: the FMU could not be loaded there
            message = (
                f"failed: the FMU could not be loaded on a worker: {type(error).__name__}: {error}"
            )
            return {case.index: (None, message) for case in plan.cases}
    check_tasks(  # a case its worker's memory_limit cannot hold: refused before any runs
        client,
        {c.distance: c for c in plan.cases}.values(),  # the memory of a case: its distance
        lambda c: prediction_need(
            case_arguments(c.speed, c.distance, c.stiffness_scatter, plan.settings)
        ),
        lambda c: c.describe(plan.scenario),
        always=True,  # one estimate per distance: the case layer's 4 GB refusal comes first
    )
    futures = []
    for group in groups:
        payload = [(c.index, c.speed, c.distance, c.stiffness_scatter) for c in group]
        futures.append(client.submit(function, payload, arguments, pure=False))
    outcomes: dict[int, tuple[dict | None, str | None]] = {}

    def each(number: int, outcome: tuple) -> None:
        results, error = outcome
        if results is None:  # the task failed as a whole (its worker died, ...)
            results = [(c.index, None, error) for c in groups[number]]
        for index, values, message in results:
            outcomes[index] = (values, None if message is None else f"failed: {message}")
        report(len(outcomes), len(plan.cases))

    report(0, len(plan.cases))
    _, cause = gather(client, futures, each=each)
    for case in plan.cases:
        outcomes.setdefault(case.index, (None, f"not completed: {cause}"))
    return outcomes


def _collect(plan: _Plan, outcomes: dict) -> SweepResult:
    names = (*FMU_COLUMNS, LOAD_COLUMN) if plan.fmu else (*(n for n, _ in COLUMNS), LOAD_COLUMN)
    shape = (len(plan.speeds), len(plan.distances), len(plan.scatters), len(plan.band_centres))
    values = {name: np.full(shape, np.nan) for name in names}
    failures = {}
    result = SweepResult(
        scenario=plan.scenario,
        speeds=plan.speeds,
        distances=plan.distances,
        scatters=plan.scatters,
        cases=plan.cases,
        band_centres=np.asarray(plan.band_centres, dtype=float),
        values=values,
        failures=failures,
        source=f"fmu:{plan.fmu.name}" if plan.fmu else "railvib.engine.predict",
    )
    for case in plan.cases:
        case_values, message = outcomes.get(case.index, (None, "failed: no result was returned"))
        if message is None:
            bad = [n for n in names if not np.all(np.isfinite(case_values[n]))]
            if bad:
                message = f"failed: non-finite {', '.join(bad)}"
        if message is not None:
            failures[case.index] = f"{case.describe(plan.scenario)} {message}"
            continue
        where = result._position(case)
        for name in names:
            values[name][where] = case_values[name]
    for array in values.values():
        array.setflags(write=False)
    return result


# --------------------------------------------------------------------------- on the workers
def run_cases(cases: list[tuple], settings: dict) -> list[tuple[int, dict | None, str | None]]:
    """Worker task: each case (index, speed, distance, scatter) through railvib.predict.

    Returns (index, {column: band values}, None) or (index, None, message) per case; an
    exception of one case does not stop the others.
    """
    results = []
    for index, speed, distance, scatter in cases:
        try:
            results.append((index, _evaluate(speed, distance, scatter, settings), None))
        except Exception as error:
            results.append((index, None, f"{type(error).__name__}: {error}"))
    return results


def case_arguments(speed: float, distance: float, scatter: float, settings: dict) -> dict:
    """railvib.predict's arguments of one case (a scalar distance)."""
    return {
        "scenario": load_scenario(settings["scenario"]),
        "soil": settings.get("soil"),
        "speed": speed,
        "stiffness_scatter": scatter,
        "distance": distance,
        "method": settings["method"],
        "realisations": settings["realisations"],
        "seed": settings["seed"],
        "grid": BandGrid(points_per_band=settings["points_per_band"]),
    }


def _evaluate(speed: float, distance: float, scatter: float, settings: dict) -> dict:
    """One case: railvib.predict with a scalar distance; the band columns as arrays."""

    prediction = predict(**case_arguments(speed, distance, scatter, settings))
    values = {name: np.asarray(getattr(prediction, attribute)) for name, attribute in COLUMNS}
    values[LOAD_COLUMN] = np.asarray(prediction.dynamic_load)
    return values
