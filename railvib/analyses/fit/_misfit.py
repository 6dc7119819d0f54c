"""The misfit of a candidate soil: measured levels against railvib's point-load transfer.

The model value of a row is 20 log10 |(iω)^n H_S(r, ω)| (n = 0, 1, 2 for compliance, mobility,
accelerance), H_S from :func:`railvib.soil.point_load_integrals` (one wavenumber integral per
frequency for all distances, at the frequencies the data need only). A one-third-octave band
value is the mean of |(iω)^n H_S|² over the band (``BAND_POINTS`` frequencies at the centres of
equal parts of the band, 10^(±1/20) about its centre), in dB. The residual of a row is
(model + offset − measured) / σ, σ the row's ``std_dB`` or the noise level; χ² is the sum of
the squared residuals. A free level offset (uncalibrated force transducers) is the weighted
mean of measured − model, so it needs no search.

Rows of a measured dispersion curve add √w (c₁ − c_measured)/σ_c per frequency (c₁ the
fundamental Rayleigh mode's phase velocity of the candidate; σ_c the file's std or 3 % of the
measured velocity; w the user's weight); where the candidate has no trapped fundamental mode
the residual is taken as that of a 100 % error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ...io.transfer_data import QUANTITY_ORDER, DispersionData, TransferData
from ...physics.soil import GRID_QUADRATURE, GridQuadrature, point_load_integrals
from ._parameters import SoilSpace

if TYPE_CHECKING:
    from scipy import sparse

BAND_POINTS = 7
#: Relative std of a measured phase velocity where the file gives none.
DISPERSION_STD = 0.03
#: χ² of a refused candidate (velocities not increasing with depth), per unit of violation.
REFUSED = 1e9


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a worker needs to evaluate candidates (picklable)."""

    space: SoilSpace
    data: TransferData
    rows_used: np.ndarray
    distances: np.ndarray
    frequencies: np.ndarray
    averaging: sparse.csr_matrix
    order: int
    measured: np.ndarray
    sigma: np.ndarray
    offset: bool
    dispersion: DispersionData | None
    dispersion_weight: float
    quadrature: GridQuadrature

    @property
    def rows(self) -> int:
        """Transfer-function rows."""
        return self.measured.size

    def model_levels(self, soil) -> np.ndarray:
        """The model's level per row, dB (before the offset)."""
        integrals = point_load_integrals(
            soil, self.frequencies, float(self.distances[-1]), quadrature=self.quadrature
        )
        transfer = integrals.transfer(self.distances)
        power = np.abs(transfer) ** 2 * (2.0 * np.pi * self.frequencies) ** (2 * self.order)
        return 10.0 * np.log10(self.averaging @ power.ravel())

    def evaluate(self, u: np.ndarray) -> tuple[np.ndarray, float]:
        """(residuals, offset in dB) of the candidate at unit-cube coordinates ``u``."""
        soil = self.space.soil(u)
        difference = self.model_levels(soil) - self.measured
        offset = 0.0
        if self.offset:
            weights = 1.0 / self.sigma**2
            offset = -float(np.sum(weights * difference) / np.sum(weights))
        residuals = (difference + offset) / self.sigma
        if self.dispersion is not None:
            residuals = np.concatenate((residuals, self._dispersion_residuals(soil)))
        return residuals, offset

    def score(self, u: np.ndarray) -> tuple[float, float, float]:
        """(χ², offset dB, rms misfit of the transfer rows dB) of the candidate; a refused
        candidate has a large χ²."""
        violation = self.space.violation(u)
        if violation > 0.0:
            return REFUSED * (1.0 + violation), 0.0, math.inf
        return self.score_of(*self.evaluate(u))

    def score_of(self, residuals: np.ndarray, offset: float) -> tuple[float, float, float]:
        """(χ², offset dB, rms misfit dB) of evaluated ``residuals``."""
        transfer = residuals[: self.rows] * self.sigma
        return float(residuals @ residuals), offset, float(np.sqrt(np.mean(transfer**2)))

    def _dispersion_residuals(self, soil) -> np.ndarray:
        data = self.dispersion
        velocity = soil.fundamental_mode_velocity(data.frequency)
        sigma = data.std if data.std is not None else DISPERSION_STD * data.velocity
        error = np.where(np.isfinite(velocity), velocity - data.velocity, data.velocity)
        return np.sqrt(self.dispersion_weight) * error / sigma


def _evaluation_frequencies(data: TransferData) -> tuple[np.ndarray, list[np.ndarray]]:
    """Per row the frequencies its model value needs; and their sorted union."""
    needed = []
    for frequency, band in zip(data.frequency, data.band, strict=True):
        if band:
            low, high = frequency * 10.0**-0.05, frequency * 10.0**0.05
            parts = low + (np.arange(BAND_POINTS) + 0.5) * (high - low) / BAND_POINTS
            needed.append(parts)
        else:
            needed.append(np.array([frequency]))
    return np.unique(np.concatenate(needed)), needed


def build_problem(
    data: TransferData,
    space: SoilSpace,
    *,
    noise_dB: float,
    offset: bool = False,
    dispersion: DispersionData | None = None,
    dispersion_weight: float = 1.0,
    rows: np.ndarray | None = None,
    quadrature: GridQuadrature = GRID_QUADRATURE,
) -> Problem:
    """The problem of fitting ``data`` (only the ``rows`` given, default all) in ``space``."""
    from scipy import sparse  # deferred: an FMU's start imports this module, fits nothing

    rows = np.arange(data.level.size) if rows is None else np.asarray(rows)
    union, needed = _evaluation_frequencies(data)
    needed = [needed[i] for i in rows]
    frequencies = np.unique(np.concatenate(needed))
    distances = np.unique(data.distance[rows])
    position = {f: j for j, f in enumerate(frequencies)}
    row_index, column_index, weights = [], [], []
    for k, (row, parts) in enumerate(zip(rows, needed, strict=True)):
        d = int(np.searchsorted(distances, data.distance[row]))
        for part in parts:
            row_index.append(k)
            column_index.append(d * frequencies.size + position[part])
            weights.append(1.0 / parts.size)
    averaging = sparse.csr_matrix(
        (weights, (row_index, column_index)), shape=(rows.size, distances.size * frequencies.size)
    )
    sigma = data.std[rows] if data.std is not None else np.full(rows.size, float(noise_dB))
    return Problem(
        space=space,
        data=data,
        rows_used=rows,
        distances=distances,
        frequencies=frequencies,
        averaging=averaging,
        order=QUANTITY_ORDER[data.quantity],
        measured=data.level[rows],
        sigma=sigma,
        offset=offset,
        dispersion=dispersion,
        dispersion_weight=float(dispersion_weight),
        quadrature=quadrature,
    )


def steering_rows(data: TransferData, frequencies: int) -> np.ndarray:
    """Rows at about ``frequencies`` of the measured frequencies, spread evenly over them (all
    rows if there are no more): the cheaper problem that steers the global search."""
    unique = np.unique(data.frequency)
    if unique.size <= frequencies:
        return np.arange(data.frequency.size)
    chosen = unique[np.unique(np.round(np.linspace(0, unique.size - 1, frequencies)).astype(int))]
    return np.flatnonzero(np.isin(data.frequency, chosen))


def evaluate_scores(problem: Problem, candidates: list) -> list[tuple[float, float, float]]:
    """:meth:`Problem.score` of each candidate (a worker's task)."""
    return [problem.score(np.asarray(u)) for u in candidates]
