"""Band energies of a whole train passage (paper formulas 22, 23).

Every source is computed for one axle as a smooth spectral quantity on a band-aligned frequency
grid; the train multiplies it by the axle-sequence spectrum |X(f)|², whose narrow lines are
integrated exactly against the linear interpolant of the smooth part
(:meth:`railvib.physics.vehicle.Vehicle.sequence_cell_weights`). The band-aligned grid itself,
:class:`~railvib.physics.bands.BandGrid`, lives with the band definitions in
:mod:`railvib.physics.bands`.
"""

from __future__ import annotations

import numpy as np

from ..base.memo import memoize
from .bands import BandGrid
from .vehicle import Vehicle

__all__ = ["BandGrid", "train_band_integrals"]


def train_band_integrals(
    grid: BandGrid, values: np.ndarray, vehicle: Vehicle, speed: float
) -> np.ndarray:
    """∫_band g(f) |X(f)|² df for every band, g linear between the grid nodes (last axis).

    Parameters
    ----------
    grid : BandGrid
        The grid of ``values``.
    values : ndarray
        g at the grid nodes, any unit; the last axis runs along ``grid.frequencies``.
    vehicle : Vehicle
        The train (its axle positions).
    speed : float
        Train speed v_T, m/s.

    Returns
    -------
    ndarray
        Band integrals, unit of g times Hz, shape ``values.shape[:-1] + (n_bands,)``.
    """
    left, right = _sequence_weights(vehicle, grid.frequencies, speed)
    cells = values[..., :-1] * left + values[..., 1:] * right
    return grid.band_sums(cells)


@memoize()
def _sequence_weights(vehicle: Vehicle, f: np.ndarray, speed: float):
    return vehicle.sequence_cell_weights(f, speed)
