"""The search: differential evolution (with restarts) steered by a cheap problem, a local
polish on all the data, and the χ² region around the best model.

Why scipy's differential evolution: it is in scipy (already a dependency), global, robust on
the few (4–12) bounded parameters of a layered soil, seeded by a numpy Generator, and takes a
``workers`` map for its population, so candidates spread over Dask exactly as sweep cases do.
With ``updating="deferred"`` the population of a generation is evaluated as one batch, so the
result does not depend on how the batch is split: every candidate's χ² is the same bit for bit
on any worker (the forward kernel sums without BLAS), and the map returns them in order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..cluster import results
from ._misfit import Problem, evaluate_scores

#: A task of the fit in words, one and many (for the message of a run not completed).
BATCHES = ("batch of candidates", "batches of candidates")
EVALUATIONS = ("model evaluation", "model evaluations")
#: Candidates per generation per free parameter (scipy's ``popsize``).
POPULATION = 6
#: Generations of one restart at most.
GENERATIONS = 40
#: Relative step of the finite-difference Jacobian in the unit cube.
JACOBIAN_STEP = 0.01
#: Random models drawn in the linearised χ² ellipsoid for the ensemble.
ENSEMBLE_DRAWS = 48
#: Line-search factors along each parameter's extreme direction of the ellipsoid.
LINE_FACTORS = (0.7, 1.0, 1.5, 2.5)


class Evaluator:
    """Evaluates batches of candidates: in this process, or spread over a Dask client (within
    the bound of :func:`railvib.analyses.cluster.gather`: a batch that fails or is not
    completed raises :class:`railvib.analyses.cluster.ClusterError`)."""

    def __init__(self, client=None, workers: int = 1) -> None:
        self.client = client
        self.workers = max(1, workers)
        self.count = 0

    def scores(self, problem: Problem, candidates: list) -> list[tuple[float, float, float]]:
        """(χ², offset dB, rms misfit dB) of every candidate, in order."""
        candidates = [np.asarray(u, dtype=float) for u in candidates]
        self.count += len(candidates)
        if self.client is None or len(candidates) < 2:
            return evaluate_scores(problem, candidates)
        size = math.ceil(len(candidates) / (2 * self.workers))
        chunks = [candidates[i : i + size] for i in range(0, len(candidates), size)]
        futures = self.client.map(evaluate_scores, [problem] * len(chunks), chunks, pure=False)
        return [value for chunk in results(self.client, futures, BATCHES) for value in chunk]

    def chi2(self, problem: Problem, candidates: list) -> list[float]:
        """χ² of every candidate, in order."""
        return [score[0] for score in self.scores(problem, candidates)]

    def de_map(self, problem: Problem):
        """A ``workers`` map for scipy's differential evolution on ``problem``."""

        def mapper(function, iterable):
            return self.chi2(problem, list(iterable))

        return mapper


@dataclass(frozen=True)
class Search:
    """The outcome of the search: best unit-cube point, its χ², every fully evaluated model
    (points, χ²) and the Jacobian at the best point."""

    best: np.ndarray
    chi2: float
    points: np.ndarray
    values: np.ndarray
    jacobian: np.ndarray


def _unused(u):
    raise AssertionError("differential evolution evaluates through its workers map")


def global_search(
    steer: Problem,
    evaluator: Evaluator,
    *,
    seed: int,
    restarts: int,
    generations: int = GENERATIONS,
    report,
) -> list[np.ndarray]:
    """The best point of each differential-evolution restart on the steering problem."""
    sequences = np.random.SeedSequence(seed).spawn(restarts)
    best = []
    dimension = len(steer.space.parameters)
    for number, sequence in enumerate(sequences):

        def callback(intermediate, number=number):
            report((number + min(1.0, callback.generation / generations)) / restarts)
            callback.generation += 1

        callback.generation = 1
        from scipy import optimize  # deferred: an FMU's start imports this module, fits nothing

        result = optimize.differential_evolution(
            _unused,  # every call goes through the workers map below
            bounds=[(0.0, 1.0)] * dimension,
            popsize=POPULATION,
            maxiter=generations,
            tol=0.01,
            mutation=(0.5, 1.0),
            recombination=0.7,
            init="latinhypercube",
            rng=np.random.default_rng(sequence),
            workers=evaluator.de_map(steer),
            updating="deferred",
            polish=False,
            callback=callback,
        )
        best.append(np.asarray(result.x))
    return best


def _jacobian(
    problem: Problem, evaluator: Evaluator, u: np.ndarray, residuals: np.ndarray, record
) -> np.ndarray:
    """Forward-difference Jacobian of the residuals in the unit cube (steps into the cube)."""
    steps = np.where(u + JACOBIAN_STEP <= 1.0, JACOBIAN_STEP, -JACOBIAN_STEP)
    shifted = [u + steps[i] * np.eye(u.size)[i] for i in range(u.size)]
    rows = [
        record(point, value)
        for point, value in zip(shifted, evaluations(problem, evaluator, shifted), strict=True)
    ]
    return np.stack([(row - residuals) / steps[i] for i, row in enumerate(rows)], axis=1)


def evaluations(problem: Problem, evaluator: Evaluator, points: list) -> list:
    """(residuals, offset) of every point, in order."""
    evaluator.count += len(points)
    if evaluator.client is None:
        return [problem.evaluate(p) for p in points]
    futures = evaluator.client.map(_evaluate, [problem] * len(points), points, pure=False)
    return results(evaluator.client, futures, EVALUATIONS)


def _evaluate(problem: Problem, u: np.ndarray) -> tuple:
    return problem.evaluate(u)


def polish(problem: Problem, evaluator: Evaluator, starts: list[np.ndarray]) -> tuple:
    """Gauss–Newton (scipy least_squares, trust region in the cube) on all the data from the
    best of ``starts``. Returns (best point, Jacobian there, every evaluated point, their
    scores)."""
    points, scores = list(starts), evaluator.scores(problem, starts)
    start = starts[int(np.argmin([score[0] for score in scores]))]
    known: dict[bytes, np.ndarray] = {}

    def record(u, evaluated):
        known[np.asarray(u).tobytes()] = evaluated[0]
        points.append(np.array(u))
        scores.append(problem.score_of(*evaluated))
        return evaluated[0]

    def residuals(u):
        key = np.asarray(u).tobytes()
        if key not in known:
            record(u, evaluations(problem, evaluator, [np.asarray(u)])[0])
        return known[key]

    def jacobian(u):
        return _jacobian(problem, evaluator, np.asarray(u), residuals(u), record)

    from scipy import optimize  # deferred: an FMU's start imports this module, fits nothing

    result = optimize.least_squares(
        residuals,
        start,
        jac=jacobian,
        bounds=(0.0, 1.0),
        method="trf",
        max_nfev=12,
        x_scale=0.1,
        xtol=1e-4,
        ftol=1e-6,
    )
    best = np.asarray(result.x)
    chi2 = residuals(best) @ residuals(best)
    if problem.space.violation(best) > 0.0 or chi2 > min(
        score[0] for score in scores[: len(starts)]
    ):
        best = start
    return best, jacobian(best), points, scores


def delta_chi2(parameters: int, level: float = 0.90) -> float:
    """Δχ² of the joint ``level`` region of ``parameters`` free parameters."""
    from scipy import stats  # deferred: an FMU's start imports this module, fits nothing

    return float(stats.chi2.ppf(level, parameters))


def region(
    problem: Problem,
    evaluator: Evaluator,
    best: np.ndarray,
    jacobian: np.ndarray,
    *,
    seed: int,
    free: int,
) -> tuple[list, list]:
    """Models about the best one, for the χ² region: along each parameter's extreme direction
    of the linearised Δχ² ellipsoid (4 factors each way) and ``ENSEMBLE_DRAWS`` random points
    inside 1.3 times that ellipsoid. Returns (points, their scores)."""
    delta = delta_chi2(free)
    normal = jacobian.T @ jacobian
    covariance = np.linalg.pinv(normal + 1e-9 * np.trace(normal) * np.eye(best.size))
    spread = np.sqrt(np.maximum(np.diag(covariance), 1e-12))
    points = []
    for i in range(best.size):
        direction = covariance[:, i] / spread[i] * math.sqrt(delta)
        for sign in (1.0, -1.0):
            points.extend(np.clip(best + sign * f * direction, 0.0, 1.0) for f in LINE_FACTORS)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 21]))
    factor = np.linalg.cholesky(covariance + 1e-12 * np.eye(best.size))
    for _ in range(ENSEMBLE_DRAWS):
        z = rng.standard_normal(best.size)
        radius = 1.3 * math.sqrt(delta) * rng.random() ** (1.0 / best.size)
        points.append(np.clip(best + factor @ (z / np.linalg.norm(z) * radius), 0.0, 1.0))
    return points, evaluator.scores(problem, points)
