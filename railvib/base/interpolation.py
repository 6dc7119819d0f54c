"""Interpolation on a geometric grid by local Lagrange polynomials in the logarithm (numpy and
a scipy.sparse matrix: no scipy.interpolate, whose import a process's start can do without)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from scipy import sparse

__all__ = ["geometric_lagrange"]


def geometric_lagrange(grid: np.ndarray, x: np.ndarray, points: int = 4) -> sparse.csr_matrix:
    """Sparse (len(x), len(grid)) matrix of Lagrange interpolation of ``points`` nodes in ln x on
    the geometric ``grid`` (ascending, uniform in ln x): the weights from each point's stencil
    position (x outside the grid is clipped to its ends). Interpolation error for a function
    smooth in ln x: about the ``points``-th derivative times (ln of the grid's ratio)^points.
    Used for the soil's remainder between nodes (:mod:`railvib.physics.soil._spectral`) and
    the track's K_T between frequencies (:mod:`railvib.engine.sources`)."""
    from scipy import sparse  # deferred: not every process's first prediction interpolates

    step = np.log(grid[1] / grid[0])
    position = np.log(np.clip(x, grid[0], grid[-1]) / grid[0]) / step
    start = np.clip(np.floor(position).astype(int) - (points // 2 - 1), 0, grid.size - points)
    u = position - start
    if points == 4:
        weights = np.stack(
            (
                -(u - 1.0) * (u - 2.0) * (u - 3.0) / 6.0,
                u * (u - 2.0) * (u - 3.0) / 2.0,
                -u * (u - 1.0) * (u - 3.0) / 2.0,
                u * (u - 1.0) * (u - 2.0) / 6.0,
            ),
            axis=1,
        )
    else:
        weights = np.ones((x.size, points))
        for k in range(points):
            for m in range(points):
                if m != k:
                    weights[:, k] *= (u - m) / (k - m)
    columns = start[:, None] + np.arange(points)[None, :]
    rows = np.repeat(np.arange(x.size), points)
    return sparse.csr_matrix((weights.ravel(), (rows, columns.ravel())), shape=(x.size, grid.size))
