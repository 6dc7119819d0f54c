"""Counting the (ξ, ω) pairs at which a layered soil's H_zz is evaluated (for tests that show
an interpolation saves evaluations)."""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from railvib.physics.soil import _soils


@contextmanager
def counted_pairs():
    """Within the block, count the pairs of every layered-soil H_zz evaluation; yields a list
    whose only element is the running count."""
    count = [0]
    original = _soils.layered_compliance

    def counting(xi, omega, layers, halfspace):
        count[0] += np.broadcast(xi, omega).size
        return original(xi, omega, layers, halfspace)

    _soils.layered_compliance = counting
    try:
        yield count
    finally:
        _soils.layered_compliance = original
