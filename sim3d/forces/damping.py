"""Linear damping ``F = -c * v``: not in the paper, which mentions none; off by default."""

import numpy as np

from ..grid import vector_field
from ..surface import Surface

__all__ = ["Damping"]


class Damping:
    """Viscous drag of every point against a still medium; c: coefficient [kg/s]."""

    name = "damping"
    energy_name = None  # it dissipates: no stored energy
    uses_velocity = True
    uses_springs = False

    def __init__(self, surface: Surface, c: float):
        self.c = float(c)
        self._drag = vector_field(surface.rows, surface.cols, surface.dim)

    def add_force(self, F, x, v, t, springs):
        F -= np.multiply(v, self.c, out=self._drag)

    def energy(self, x, v, springs) -> float:
        return 0.0
