"""Elasticity (section 3.2): Hooke springs between each point and its 8 neighbours.

For a spring from ``a`` to ``b`` with ``d = x_b - x_a``, length ``l = |d|`` and rest length
``L0``, the force on ``a`` is ``+km * (l - L0) * d / l`` and on ``b`` the opposite; the energy
is ``km / 2 * (l - L0)^2``. Rest lengths come from the initial configuration.
"""

import numpy as np

from ..grid import planes
from ..surface import Surface

__all__ = ["Elasticity"]


class Elasticity:
    """All springs of a surface, one stiffness km [N/m]."""

    name = "elasticity"
    energy_name = "elastic"
    uses_velocity = False
    uses_springs = True

    def __init__(self, surface: Surface, km: float):
        self.surface = surface
        self.km = float(km)
        # per spring of each family: km, and 0 where the family's shift is not a spring
        self.stiffness = [km * mask for mask in surface.spring_present]
        self._tension = [np.empty(rest.size) for rest in surface.spring_rest_length]
        self._pull = [np.empty((surface.dim, rest.size)) for rest in surface.spring_rest_length]

    def add_force(self, F, x, v, t, springs):
        F = planes(F)
        for family, rest, k, length, unit, tension, pull in zip(
            self.surface.families, self.surface.spring_rest_length, self.stiffness,
            springs.length, springs.unit, self._tension, self._pull,
        ):
            np.subtract(length, rest, out=tension)
            tension *= k
            np.multiply(unit, tension, out=pull)
            F[:, family.start] += pull
            F[:, family.end] -= pull

    def energy(self, x, v, springs) -> float:
        """Elastic energy [J]."""
        return sum(
            0.5 * float(np.sum(k * (length - rest) ** 2))
            for rest, k, length in zip(self.surface.spring_rest_length, self.stiffness, springs.length)
        )
