"""The building above its foundation: walls as axial members, floors as modal impedances.

Nodes 0 … n: the foundation (0) and the floor supports of storeys 1 … n. Between nodes k − 1
and k stand the walls of storey k: a uniform axial member of height H, cross-section A (the
walls' cross-section per metre of wall line times the wall lines' length), E* = E(1 + iη) and
ρ, whose exact dynamic stiffness is (κ = ω √(ρ/E*), z = κH)

    (E*A/H) [[z cot z, −z/sin z], [−z/sin z, z cot z]]

(a massless spring E*A/H at z → 0; its resonances on a rigid base at f = (2n − 1) c/(4H) for a
free top). At each storey node the floor panels (plan area over panel area of them) act with
their impedance (:meth:`._floors.FloorModes.impedance`), at the foundation its mass and the
soil: with the soil's stiffness K_s and the input motion u_kin (:mod:`._foundation`),

    (K_walls + diag(Z)) u = K_s u_kin e₀,   Z₀ = K_s − ω² m_f,   Z_k = panels · Z_floor,k.

The system is solved per frequency (tridiagonal, n + 1 unknowns, vectorised over frequencies).
"""

from __future__ import annotations

import numpy as np

from ._floors import floor_modes
from ._parts import Building

__all__ = ["node_displacements", "wall_stiffness"]


def wall_stiffness(building: Building, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(diagonal, off-diagonal) of one storey's walls' dynamic stiffness, N/m, each (n_f,)."""
    walls = building.walls
    area = walls.cross_section * building.plan.wall_length
    modulus = walls.youngs_modulus * (1.0 + 1.0j * walls.loss_factor)
    z = np.asarray(omega, dtype=float) * np.sqrt(walls.density / modulus) * walls.storey_height
    spring = modulus * area / walls.storey_height
    small = np.abs(z) < 1e-4
    safe = np.where(small, 1.0, z)
    diagonal = np.where(small, 1.0 - z**2 / 3.0, safe * np.cos(safe) / np.sin(safe))
    off = np.where(small, 1.0 + z**2 / 6.0, safe / np.sin(safe))
    return spring * diagonal, -spring * off


def node_displacements(
    building: Building,
    omega: np.ndarray,
    soil_stiffness: np.ndarray,
    input_motion: np.ndarray,
    foundation_mass: float,
) -> np.ndarray:
    """u_0 … u_n per unit input motion scale (the right-hand side K_s u_kin), (n_f, n + 1).

    Parameters
    ----------
    omega : ndarray
        ω, rad/s, (n_f,), > 0.
    soil_stiffness : ndarray of complex
        K_s(ω), N/m, (n_f,).
    input_motion : ndarray of complex
        u_kin per unit free-field displacement at the reference point, (n_f,).
    foundation_mass : float
        m_f, kg.
    """
    omega = np.asarray(omega, dtype=float)
    n = building.storeys
    diagonal, off = wall_stiffness(building, omega)
    system = np.zeros((omega.size, n + 1, n + 1), dtype=complex)
    nodes = np.arange(n)
    system[:, nodes, nodes] += diagonal[:, None]
    system[:, nodes + 1, nodes + 1] += diagonal[:, None]
    system[:, nodes, nodes + 1] = off[:, None]
    system[:, nodes + 1, nodes] = off[:, None]
    system[:, 0, 0] += soil_stiffness - omega**2 * foundation_mass
    panels = building.plan.area
    for storey, floor in enumerate(building.floors, start=1):
        system[:, storey, storey] += panels / floor.area * floor_modes(floor).impedance(omega)
    load = np.zeros((omega.size, n + 1), dtype=complex)
    load[:, 0] = soil_stiffness * input_motion
    return np.linalg.solve(system, load[..., None])[..., 0]
