"""Soil: homogeneous and layered half-spaces by wavenumber integrals (paper Appendix A)."""

from ._cache import TransferCache, transfer_cache
from ._settings import DEFAULT_QUADRATURE, Quadrature
from ._soils import HalfSpace, Layer, LayeredSoil

__all__ = [
    "DEFAULT_QUADRATURE",
    "HalfSpace",
    "Layer",
    "LayeredSoil",
    "Quadrature",
    "TransferCache",
    "transfer_cache",
]
