"""The soil's transfer functions at the excitation points of a track (paper §3.5.2)."""

from __future__ import annotations

import numpy as np

from ...base.memo import memoize
from ...base.numerics import Quadrature


@memoize
def point_transfer_table(
    soil: object, x: np.ndarray, f: np.ndarray, points, quadrature: Quadrature | None = None
) -> np.ndarray:
    """H_S(sqrt(x² + y_j²), ω) for every distance, point and frequency, m/N; (n_x, n_j, n_f).

    Parameters
    ----------
    soil : HalfSpace or LayeredSoil
        Anything with ``point_load_transfer(r, f)``.
    x : ndarray
        Receiver distances from the track, m, shape (n_x,).
    f : ndarray
        Frequencies, Hz, shape (n_f,).
    points : railvib.ExcitationPoints
        The excitation points y_j along the track.
    quadrature : Quadrature, optional
        Numerical settings of a railvib soil (default
        :data:`railvib.physics.soil.DEFAULT_QUADRATURE`); another soil object is called as
        ``point_load_transfer(r, f)``.

    Evaluated once per distinct radius (the points are symmetric about the receiver).
    """
    y = points.positions
    radius = np.sqrt(x[:, None] ** 2 + y[None, :] ** 2)
    unique, inverse = np.unique(np.round(radius, 9), return_inverse=True)
    kernel = getattr(soil, "_point_load_transfer", None)  # a railvib soil's unchecked kernel
    if kernel is None:
        table = soil.point_load_transfer(unique[:, None], f[None, :])
    else:
        table = kernel(unique[:, None], f[None, :], quadrature)
    return table[inverse.reshape(radius.shape)]
