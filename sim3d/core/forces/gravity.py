"""Gravity (section 3.1): ``F = m * g`` on every point."""

import numpy as np

from ..grid import vector_field

__all__ = ["Gravity"]


class Gravity:
    """Weight of every point.

    mass: [kg], shape (rows, cols); g: acceleration of gravity [m/s^2], shape (dim,)
    """

    name = "gravity"
    compiled_twin = "gravity"     # the numba backend computes it in sim3d/core/kernels.py
    energy_name = "gravitational"
    uses_velocity = False
    uses_springs = False
    feeds_energy = False
    analytic_derivative = True

    def __init__(self, mass: np.ndarray, g):
        rows, cols = mass.shape
        self.g = np.asarray(g, dtype=float)
        self.weight = vector_field(rows, cols, self.g.size)
        self.weight[...] = mass[..., None] * self.g

    def workspace(self):
        return None

    def add_force(self, F, x, v, t, springs, work):
        F += self.weight

    def energy(self, x, v, springs) -> float:
        """Potential energy ``-sum(m * g . x)`` [J] (zero at the origin)."""
        return -float(np.sum(self.weight * x))

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        """A constant force: its derivative is zero."""

    def add_diagonal(self, stiffness, damping):
        """A constant force stiffens nothing."""

    def energy_scale(self, size: float) -> float:
        """The work of gravity over the surface's size [J]."""
        return float(np.linalg.norm(self.weight, axis=-1).sum()) * size
