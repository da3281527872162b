"""Elasticity (section 3.2): Hooke springs between each point and its 8 neighbours.

For a spring from ``a`` to ``b`` with ``d = x_b - x_a``, length ``l = |d|``, unit direction
``u = d / l`` and rest length ``L0``, the force on ``a`` is ``+km * (l - L0) * u`` and on ``b``
the opposite; the energy is ``km / 2 * (l - L0)^2``. Rest lengths come from the initial
configuration; where springs yield or break, a run's own (``springs.rest`` and
``springs.intact``, :class:`~sim3d.core.springs.SpringState`), which come with the measured
springs, so that the term holds nothing a run changes.

Its derivative along a change ``e = dx_b - dx_a`` of the spring's vector is

    dF_a = km * ((1 - L0 / l) * (e - u (u.e)) + u (u.e)) = km * ((1 - L0 / l) e + (L0 / l) u (u.e)),

the stretch along the spring and the turn of a spring under tension across it.
"""

import numpy as np

from ..grid import as_vector_field, is_vector_field, planes, scatter_add, vector_field
from ..surface import Surface

__all__ = ["Elasticity"]


class Elasticity:
    """All springs of a surface, one stiffness km [N/m]."""

    name = "elasticity"
    compiled_twin = "elasticity"     # the numba backend computes it in sim3d/core/kernels.py
    energy_name = "elastic"
    uses_velocity = False
    uses_springs = True
    feeds_energy = False
    analytic_derivative = True

    def __init__(self, surface: Surface, km: float):
        self.surface = surface
        self.km = float(km)
        #: per spring of each family as built: km, and 0 where the family's shift is not a spring
        self.stiffness = [km * mask for mask in surface.spring_present]

    def workspace(self):
        rests = self.surface.spring_rest_length
        return ([np.empty(rest.size) for rest in rests], [np.empty((self.surface.dim, rest.size)) for rest in rests])

    def add_force(self, F, x, v, t, springs, work):
        F = planes(F)
        for family, rest, intact, length, unit, tension, pull in zip(
            self.surface.families, springs.rest, springs.intact, springs.length, springs.unit, *work,
        ):
            np.subtract(length, rest, out=tension)
            tension *= self.km
            tension *= intact                                  # a broken spring pulls no more
            np.multiply(unit, tension, out=pull)
            scatter_add(F, family.start, pull)
            scatter_add(F, family.end, pull, subtract=True)

    def energy(self, x, v, springs) -> float:
        """Elastic energy [J]."""
        return sum(
            0.5 * float(np.sum(self.km * intact * (length - rest) ** 2))
            for rest, intact, length in zip(springs.rest, springs.intact, springs.length)
        )

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        s = self.surface
        target = out if is_vector_field(out) else vector_field(s.rows, s.cols, s.dim)
        total, dx = planes(target), planes(as_vector_field(dx))
        for family, rest, intact, unit, inverse in zip(
            s.families, springs.rest, springs.intact, springs.unit, springs.inv_length,
        ):
            k = self.km * intact
            e = dx[:, family.end] - dx[:, family.start]
            slack = rest * inverse                             # L0 / l
            change = (k * (1.0 - slack)) * e                   # = dF_a, regrouped:
            change += (k * slack * np.sum(unit * e, axis=0)) * unit
            scatter_add(total, family.start, change)
            scatter_add(total, family.end, change, subtract=True)
        if target is not out:
            out += target

    def add_diagonal(self, stiffness, damping):
        for family, k in zip(self.surface.families, self.stiffness):
            scatter_add(stiffness, family.start, k)
            scatter_add(stiffness, family.end, k)

    def energy_scale(self, size: float) -> float:
        """The energy of every spring stretched by a hundredth of its rest length [J]."""
        return sum(0.5 * float(np.sum(k * (0.01 * rest) ** 2))
                   for k, rest in zip(self.stiffness, self.surface.spring_rest_length))
