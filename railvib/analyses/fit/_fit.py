"""The fit: problem, search, χ² region and result (see :mod:`railvib.analyses.fit`)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from ...base.finite import check_fields, check_finite
from ...base.progress import progress_function
from ...base.validate import check_int, check_positive, check_range
from ...io.transfer_data import DispersionData, TransferData
from ...physics.soil import GRID_QUADRATURE, GridQuadrature, LayeredSoil
from ..cluster import client, import_distributed
from ._misfit import Problem, build_problem, steering_rows
from ._parameters import DEFAULT_BOUNDS, LAYERS_RANGE, soil_space
from ._search import GENERATIONS, Evaluator, delta_chi2, global_search, polish, region

#: rms misfit in units of the noise above which the model class is flagged as inadequate.
ADEQUATE = 1.2
STEERING_FREQUENCIES = 30
#: The steering problem's quadrature: coarser steps and ε ≥ 0.01 (its cost does not grow below
#: D = 1.5 %; errors up to a few dB there, about 0.01 dB above): it only steers the search.
STEERING_QUADRATURE = GridQuadrature(
    min_relative_step=0.01,
    points_per_period=2.5,
    truncation=4.0,
    layer_cutoff=10.0,
    group_ratio=2.0,
)
METHOD = (
    "differential evolution (scipy, {restarts} restarts, seed {seed}) on {steer} frequencies, "
    "least-squares polish on all data; 90 % intervals: models with chi2 <= chi2_min + "
    "{delta:.2f} (Delta chi2 at 90 % for {free} free parameters) among {models} models "
    "evaluated on all data"
)


@dataclass(frozen=True, kw_only=True)
class FitResult:
    """The fitted soil and its uncertainty.

    Attributes
    ----------
    soil : LayeredSoil
        The best model.
    values : dict of str to float
        The free parameters of the best model (TOML-style names, SI units).
    intervals : dict of str to tuple of float
        90 % interval of every free parameter (and ``level_offset_dB`` if fitted).
    ensemble : tuple of (LayeredSoil, float)
        The accepted models and their rms misfits, dB.
    misfit_dB : float
        rms of measured − model over all rows, dB.
    misfit_dB_by_distance : dict of float to float
        The same per distance, m → dB.
    noise_dB : float
        rms of the rows' σ, dB.
    misfit_ratio : float
        sqrt(χ²/N): the misfit in units of the noise.
    level_offset_dB : float
        The fitted level offset (0 unless fitted).
    data : TransferData
        The measured data.
    model_level : ndarray
        The best model's level per row of ``data`` (offset included), dB.
    evaluations, seconds, method :
        Forward evaluations, wall time, method in words.
    """

    soil: LayeredSoil
    values: dict
    intervals: dict
    ensemble: tuple
    misfit_dB: float
    misfit_dB_by_distance: dict
    noise_dB: float
    misfit_ratio: float
    level_offset_dB: float
    data: TransferData
    model_level: np.ndarray
    evaluations: int
    seconds: float
    method: str

    @property
    def adequate(self) -> bool:
        """Whether the misfit is within ``ADEQUATE`` times the noise."""
        return self.misfit_ratio <= ADEQUATE

    def verdict(self) -> str:
        """The model-adequacy check in words."""
        if self.adequate:
            return (
                f"misfit {self.misfit_dB:.2f} dB = {self.misfit_ratio:.2f} x noise: the model "
                "explains the data within their noise"
            )
        return (
            f"misfit {self.misfit_dB:.2f} dB = {self.misfit_ratio:.2f} x noise (above "
            f"{ADEQUATE} x): the model class does not explain the data; try another number of "
            "layers, a free Poisson's ratio or other fixed values"
        )


def _distributed(workers, scheduler):
    """A context manager of a Dask client (railvib sweep's machinery), or of None (in this
    process)."""
    if scheduler is None and (workers is None or workers <= 1):
        return _nothing()
    return client(import_distributed("railvib fit-soil"), workers, scheduler)


def fit_problem(
    data: TransferData | str,
    *,
    layers: int = 1,
    noise_dB: float = 1.0,
    densities: tuple[float, ...] | None = None,
    poisson_ratio: float | None = None,
    halfspace_poisson: float = 1.0 / 3.0,
    shared_damping: bool = False,
    increasing: bool = False,
    bounds: dict | None = None,
    level_offset: bool = False,
    dispersion: DispersionData | str | None = None,
    dispersion_weight: float = 1.0,
    quadrature: GridQuadrature | None = None,
) -> Problem:
    """The misfit problem of :func:`fit_soil` (same arguments) on all the data: its
    ``score(u)`` gives (χ², offset, rms misfit) of a unit-cube point, ``space.coordinates(soil)``
    the point of a soil."""
    data, dispersion = _data(data, dispersion)
    layers = check_int("layers", layers, *LAYERS_RANGE)
    if poisson_ratio is not None:
        poisson_ratio = check_range("poisson_ratio", poisson_ratio, 0.0, 0.5, high_open=True)
    space = soil_space(
        layers=layers,
        densities=_densities(densities, layers),
        poisson_ratio=poisson_ratio,
        halfspace_poisson=check_range(
            "halfspace_poisson", halfspace_poisson, 0.0, 0.5, high_open=True
        ),
        shared_damping=bool(shared_damping),
        increasing=bool(increasing),
        bounds=_bounds(bounds),
    )
    return build_problem(
        data,
        space,
        noise_dB=check_positive("noise_dB", noise_dB, unit="dB"),
        offset=bool(level_offset),
        dispersion=dispersion,
        dispersion_weight=check_positive("dispersion_weight", dispersion_weight),
        quadrature=GRID_QUADRATURE if quadrature is None else quadrature,
    )


def fit_soil(
    data: TransferData | str,
    *,
    layers: int = 1,
    seed: int = 1,
    workers: int | None = None,
    scheduler: str | None = None,
    restarts: int = 3,
    generations: int = GENERATIONS,
    progress=False,
    **options,
) -> FitResult:
    """Fit a layered soil to measured transfer functions (paper §5.2).

    Parameters
    ----------
    data : TransferData or path
        The measured transfer functions (a CSV file: :mod:`railvib.io.transfer_data`).
    layers : int
        Layers over the half-space, 1–3.
    seed : int
        Seed of the search (the same seed gives the same fit, on any number of workers).
    workers : int, optional
        Dask worker processes of a local cluster (default 1: in this process).
    scheduler : str, optional
        Address of an existing Dask scheduler (instead of ``workers``).
    restarts : int
        Differential-evolution runs from seeds spawned from ``seed``, 1–20.
    generations : int
        Generations of each run at most, 5–1000.
    progress : bool or callable
        True: a progress bar on stderr; a callable gets (fraction, message).
    **options
        noise_dB (1.0: σ of rows without std_dB, dB), densities (one per medium from the top,
        the half-space last, kg/m³; default 2000 each), poisson_ratio (fix the top layer's ν;
        default free), halfspace_poisson (ν of the deeper media, default 1/3),
        shared_damping, increasing (velocities increase with depth), bounds (``{kind: (low,
        high)}`` for thickness, shear_wave_velocity, damping, poisson_ratio), level_offset
        (fit a level offset), dispersion (DispersionData or CSV path), dispersion_weight.

    Returns
    -------
    FitResult
        The best soil, 90 % intervals, the accepted ensemble, misfits.
    """
    started = time.perf_counter()
    seed = check_int("seed", seed, 0, 2**31 - 1)
    restarts = check_int("restarts", restarts, 1, 20)
    generations = check_int("generations", generations, 5, 1000)
    if workers is not None:
        workers = check_int("workers", workers, 1, 1024)
    full = fit_problem(data, layers=layers, **options)
    data = full.data
    steer_rows = steering_rows(data, STEERING_FREQUENCIES)
    steer = replace(
        build_problem(
            data, full.space, rows=steer_rows, noise_dB=1.0, quadrature=STEERING_QUADRATURE
        ),
        sigma=full.sigma[steer_rows],
        offset=full.offset,
        dispersion=full.dispersion,
        dispersion_weight=full.dispersion_weight,
    )
    report = progress_function(progress)
    free = len(full.space.parameters) + int(full.offset)
    with _distributed(workers, scheduler) as client:
        count = len(client.scheduler_info().get("workers", {})) if client is not None else 1
        evaluator = Evaluator(client, count)
        starts = global_search(
            steer,
            evaluator,
            seed=seed,
            restarts=restarts,
            generations=generations,
            report=lambda fraction: report(0.85 * fraction, "global search"),
        )
        report(0.85, "polish on all data")
        best, jacobian, points, scores = polish(full, evaluator, starts)
        report(0.92, "chi2 region")
        region_points, region_scores = region(full, evaluator, best, jacobian, seed=seed, free=free)
    points, scores = np.array(points + region_points), scores + region_scores
    result = _result(full, points, scores, free)
    report(1.0, "done")
    method = METHOD.format(
        restarts=restarts,
        seed=seed,
        free=free,
        models=len(points),
        steer=np.unique(data.frequency[steer_rows]).size,
        delta=delta_chi2(free),
    )
    fitted = FitResult(
        **result, evaluations=evaluator.count, method=method, seconds=time.perf_counter() - started
    )
    # no NaN or inf reaches a user (the measured data were checked when read)
    what = f"the fit of {layers} layer(s) to {data.source or 'the given transfer functions'}"
    check_finite(
        "FitResult.model_level",
        fitted.model_level,
        case=what,
        axes=(("frequency", data.frequency, "Hz"),),
    )
    check_fields("FitResult", replace(fitted, data=None, model_level=None), case=what)
    return fitted


class _nothing:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return None


def _data(data, dispersion):
    from ...io.transfer_data import read_dispersion_csv, read_transfer_csv

    if not isinstance(data, TransferData):
        data = read_transfer_csv(data)
    if dispersion is not None and not isinstance(dispersion, DispersionData):
        dispersion = read_dispersion_csv(dispersion)
    return data, dispersion


def _densities(densities, layers):
    if densities is None:
        return (2000.0,) * (layers + 1)
    densities = tuple(densities)
    if len(densities) != layers + 1:
        raise ValueError(
            f"densities needs {layers + 1} values (one per layer and the half-space, top "
            f"first), got {len(densities)}"
        )
    return tuple(
        check_positive(f"densities[{i}]", d, unit="kg/m^3") for i, d in enumerate(densities)
    )


def _bounds(bounds):
    checked = {}
    for kind, pair in (bounds or {}).items():
        if kind not in DEFAULT_BOUNDS:
            raise ValueError(
                f"bounds: unknown parameter kind {kind!r}; allowed: {', '.join(DEFAULT_BOUNDS)}"
            )
        low, high = (float(v) for v in pair)
        if not (0.0 < low < high and math.isfinite(high)):
            raise ValueError(f"bounds[{kind!r}] must be 0 < low < high, got {pair!r}")
        checked[kind] = (low, high)
    return checked


def _result(full, points, scores, free) -> dict:
    space, data = full.space, full.data
    chi2 = np.array([s[0] for s in scores])
    best = int(np.argmin(chi2))
    accepted = np.flatnonzero(chi2 <= chi2[best] + delta_chi2(free))
    values = [space.values(points[i]) for i in accepted]
    intervals = {
        name: (min(v[name] for v in values), max(v[name] for v in values)) for name in space.names
    }
    if full.offset:
        offsets = [scores[i][1] for i in accepted]
        intervals["level_offset_dB"] = (min(offsets), max(offsets))
    residuals, offset = full.evaluate(points[best])
    difference = residuals[: full.rows] * full.sigma
    by_distance = {
        float(d): float(np.sqrt(np.mean(difference[data.distance == d] ** 2)))
        for d in np.unique(data.distance)
    }
    order = accepted[np.argsort(chi2[accepted], kind="stable")]
    return {
        "soil": space.soil(points[best]),
        "values": space.values(points[best]),
        "intervals": intervals,
        "ensemble": tuple((space.soil(points[i]), scores[i][2]) for i in order),
        "misfit_dB": float(np.sqrt(np.mean(difference**2))),
        "misfit_dB_by_distance": by_distance,
        "noise_dB": float(np.sqrt(np.mean(full.sigma**2))),
        "misfit_ratio": float(np.sqrt(np.mean(residuals[: full.rows] ** 2))),
        "level_offset_dB": offset,
        "data": data,
        "model_level": data.level + difference,
    }
