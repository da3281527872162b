"""Linear damping ``F = -c * v``: not in the paper, which mentions none; off by default."""

import numpy as np

from ..grid import vector_field
from ..surface import Surface

__all__ = ["Damping"]


class Damping:
    """Viscous drag of every point against a still medium; c: coefficient [kg/s]."""

    name = "damping"
    compiled_twin = "damping"     # the numba backend computes it in sim3d/core/kernels.py
    energy_name = None  # it dissipates: no stored energy
    uses_velocity = True
    uses_springs = False
    feeds_energy = False
    analytic_derivative = True

    def __init__(self, surface: Surface, c: float):
        self.surface = surface
        self.c = float(c)

    def workspace(self):
        s = self.surface
        return vector_field(s.rows, s.cols, s.dim)

    def add_force(self, F, x, v, t, springs, drag):
        F -= np.multiply(v, self.c, out=drag)

    def energy(self, x, v, springs) -> float:
        return 0.0

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        out -= self.c * dv

    def add_diagonal(self, stiffness, damping):
        damping += self.c

    def energy_scale(self, size: float) -> float:
        return 0.0
