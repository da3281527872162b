"""Curvature and torsion (section 3.3): angular springs between opposite neighbours.

At a point ``P`` with opposite neighbours ``A = P - offset`` and ``B = P + offset`` (two
straight pairs and two diagonal pairs, where both exist), the angle ``theta`` at ``P``
between the arms ``A - P`` and ``B - P`` is at rest at 180 degrees. The paper leaves the
force ``f(i, j)`` open; we derive it from the energy ``E = kc / 2 * phi^2`` with the bend
``phi = pi - theta``, so that the forces sum to zero and the exact dynamics conserves energy.

With ``a = (P - A) / |P - A|`` and ``b = (B - P) / |B - P|`` (the unit springs of the grid,
measured once for elasticity), ``cos(phi) = a . b`` and the gradient gives

    F_A = -kc * s / |P - A| * (b - (a.b) a)
    F_B = +kc * s / |B - P| * (a - (a.b) b)
    F_P = -(F_A + F_B),           with s = phi / sin(phi).

Robust where the naive formula is not: ``sin(phi) = |b - (a.b) a|`` is computed from the
vector itself (no cancellation in ``1 - cos^2``), ``phi = atan2(sin, cos)`` is accurate near
``phi = 0``, and ``s -> 1`` there, so a straight arm (the rest state, where the bending plane
is undefined in 3D) gives exactly zero force and no 0/0. A fully folded arm (``phi = pi``)
gives a bounded force (``|F_A| <= kc * pi / |P - A|``), and a squeezed arm's lever
``1 / |P - A|`` is capped by :class:`~sim3d.core.springs.SpringGeometry`. No NaN for any finite input.
"""

import numpy as np

from ..grid import as_vector_field, planes, scatter_add
from ..springs import dot, norm
from ..surface import MIN_LENGTH_FRACTION, Surface, bends

__all__ = ["Curvature"]

_TINY_SINE = 1e-12


class Curvature:
    """All angular springs of a surface, one stiffness kc [N m / rad^2]."""

    name = "curvature"
    compiled_twin = "curvature"     # the numba backend computes it in sim3d/core/kernels.py
    energy_name = "curvature"
    uses_velocity = False
    uses_springs = True
    feeds_energy = False
    analytic_derivative = False     # its derivative is taken by differences of its force

    def __init__(self, surface: Surface, kc: float):
        self.surface = surface
        self.kc = float(kc)
        #: per angular spring of each family as built: kc, and 0 where an arm is not a spring
        #: (a run whose springs break has its own, ``springs.angles``)
        self.stiffness = [kc * mask for mask in surface.angle_present]

    def workspace(self):
        dim = self.surface.dim
        return [([np.empty(mask.size) for _ in range(4)], [np.empty((dim, mask.size)) for _ in range(2)])
                for mask in self.surface.angle_present]

    def add_force(self, F, x, v, t, springs, work):
        F = planes(F)
        for f, (family, angles, unit, inv, ((cos, sin, scale, lever), (pull_a, pull_b))) in enumerate(zip(
            self.surface.families, springs.angles, springs.unit, springs.inv_length, work,
        )):
            if family.explicit:
                self._add_explicit(F, planes(x), f, self.kc * angles)
                continue
            if cos.size == 0:
                continue
            a, b = unit[:, family.arm_prev], unit[:, family.arm_next]
            dot(a, b, out=cos, scratch=lever)
            np.multiply(a, cos, out=pull_a)                  # pull_a = b - (a.b) a
            np.subtract(b, pull_a, out=pull_a)
            norm(pull_a, out=sin, scratch=lever)
            np.arctan2(sin, cos, out=scale)                  # phi
            np.maximum(sin, _TINY_SINE, out=sin)
            scale /= sin                                     # s = phi / sin(phi)
            scale *= self.kc
            scale *= angles                                  # none where an arm has broken
            np.multiply(b, cos, out=pull_b)                  # pull_b = a - (a.b) b
            np.subtract(a, pull_b, out=pull_b)
            pull_a *= np.multiply(scale, inv[family.arm_prev], out=lever)   # pull_a = -F_A
            pull_b *= np.multiply(scale, inv[family.arm_next], out=lever)   # pull_b = +F_B
            F[:, family.angle_prev] -= pull_a
            F[:, family.angle_next] += pull_b
            pull_a -= pull_b                                 # F_P = -(F_A + F_B)
            F[:, family.angle_center] += pull_a

    def _arms(self, X: np.ndarray, family) -> tuple[np.ndarray, np.ndarray]:
        """An explicit family's arms into and out of each angle's centre, (dim, n) each."""
        centre = X[:, family.angle_center]
        return centre - X[:, family.angle_prev], X[:, family.angle_next] - centre

    def _add_explicit(self, F: np.ndarray, X: np.ndarray, f: int, k: np.ndarray) -> None:
        """The angles of explicit family ``f``, bent at rest by ``phi0``: ``E = kc / 2 (phi - phi0)^2``,
        the same forces as the grid's with ``s = (phi - phi0) / sin(phi)``."""
        family, phi0 = self.surface.families[f], self.surface.angle_rest_bend[f]
        a, b = self._arms(X, family)
        lengths = [np.maximum(np.linalg.norm(arm, axis=0), 1e-300) for arm in (a, b)]
        levers = [1.0 / np.maximum(length, MIN_LENGTH_FRACTION * rest)
                  for length, rest in zip(lengths, self.surface.angle_arm_rest[f])]
        a, b = a / lengths[0], b / lengths[1]
        cos = np.sum(a * b, axis=0)
        pull_a, pull_b = b - cos * a, a - cos * b
        sin = np.linalg.norm(pull_a, axis=0)
        scale = k * (np.arctan2(sin, cos) - phi0) / np.maximum(sin, _TINY_SINE)
        pull_a *= scale * levers[0]                           # -F_A
        pull_b *= scale * levers[1]                           # +F_B
        scatter_add(F, family.angle_prev, pull_a, subtract=True)
        scatter_add(F, family.angle_next, pull_b)
        scatter_add(F, family.angle_center, pull_a - pull_b)

    def bend(self, springs, x: np.ndarray | None = None) -> list[np.ndarray]:
        """The bend ``phi = pi - theta`` [rad] of every angular spring, one array per family
        (an explicit family's from the positions ``x``, less its bend at rest)."""
        bent = []
        for f, (family, unit) in enumerate(zip(self.surface.families, springs.unit)):
            if family.explicit:
                bent.append(bends(*self._arms(planes(as_vector_field(x)), family)) - self.surface.angle_rest_bend[f])
                continue
            a, b = unit[:, family.arm_prev], unit[:, family.arm_next]
            cos = np.sum(a * b, axis=0)
            sin = np.linalg.norm(b - cos * a, axis=0)
            bent.append(np.arctan2(sin, cos))
        return bent

    def energy(self, x, v, springs) -> float:
        """Curvature energy ``sum kc / 2 * (phi - phi0)^2`` [J] (``phi0 = 0`` but on closed surfaces)."""
        return sum(0.5 * float(np.sum(self.kc * angles * phi**2)) for angles, phi in zip(springs.angles,
                                                                                          self.bend(springs, x)))

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        raise NotImplementedError("curvature's derivative is taken by differences (analytic_derivative is False)")

    def add_diagonal(self, stiffness, damping):
        """``kc / r^2`` at each end of an angular spring and four times that at its centre,
        with ``r`` the rest length of its first arm."""
        s = self.surface
        for family, k, rest, arms in zip(s.families, self.stiffness, s.spring_rest_length, s.angle_arm_rest):
            lever = 1.0 / (rest[family.arm_prev] if arms is None else arms[0]) ** 2
            scatter_add(stiffness, family.angle_prev, k * lever)
            scatter_add(stiffness, family.angle_next, k * lever)
            scatter_add(stiffness, family.angle_center, 4 * k * lever)

    def energy_scale(self, size: float) -> float:
        return 0.0
