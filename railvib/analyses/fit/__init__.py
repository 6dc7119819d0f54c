"""Site identification: fit a layered soil to measured transfer functions (paper §5.2).

:func:`fit_soil` finds the soil (1–3 layers over a half-space) whose exact point-load transfer
functions best match measured hammer-impact transfer functions, in dB, with 90 % intervals from
the χ² region and the accepted ensemble of models.

Method
------
1. Global search: scipy's differential evolution (seeded, ``restarts`` runs from seeds
   spawned from ``seed``) on a steering problem, the rows at about 30 of the measured
   frequencies with a coarser quadrature (a cheaper model that only steers).
2. Polish: scipy's least_squares (trust-region, bounded) on all the data from the best of the
   restarts' results, with the exact model.
3. Uncertainty: the models whose χ² lies within χ²_min + Δχ²_0.90(k) (k free parameters,
   the level offset counted) among every model evaluated on all the data: the polish steps,
   line searches along each parameter's extreme direction of the linearised χ² ellipsoid and
   random models inside it. Each parameter's interval is the range of the accepted models
   (the projection of the joint 90 % region, so for one parameter it is conservative).
4. Adequacy: the rms misfit in units of the noise, sqrt(χ²/N); above 1.2 the model class
   (layers, fixed ν, damping) does not explain the data within its noise.

Why scipy's differential evolution: it is in scipy (already a dependency), global, robust on the
few (4–12) bounded parameters of a layered soil, seeded by a numpy Generator and bit-for-bit
reproducible, and it takes a ``workers`` map, so its candidates spread over Dask with railvib
sweep's machinery (a local cluster of worker processes, or a scheduler); with deferred updating
a generation is one batch, so the result does not depend on the number of workers.

Cost (benchmarks/bench_fit.py): one exact evaluation of site W at 5 distances × 197 frequencies
is about 72,000 (ξ, ω) pairs of the layered stiffness, some 40 ms of CPU on this machine.
"""

from ._fit import ADEQUATE, FitResult, fit_problem, fit_soil
from ._parameters import DEFAULT_BOUNDS, soil_values
from ._search import delta_chi2

__all__ = [
    "ADEQUATE",
    "DEFAULT_BOUNDS",
    "FitResult",
    "delta_chi2",
    "fit_problem",
    "fit_soil",
    "soil_values",
]
