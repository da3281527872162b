"""The gas inside a closed surface (the paper's section 7, "objetos tri-dimensionais compostos por faces").

A box (:mod:`sim3d.closed`) holds a gas at a pressure ``p0`` [Pa] over the outside's at
the start, in a volume ``V0``; the gas is isothermal and ``P V`` is constant, so the pressure
is ``P = p0 V0 / V`` whatever the box's volume ``V`` becomes (Boyle's law). Ours, where the
paper is silent: nothing pushes from outside, so this is a gas in a vacuum. With air at ``pa``
outside, the push would be ``(pa + p0) V0 / V - pa``, and a box would resist squeezing about
``(pa + p0) / p0`` times more (300 times, at 300 Pa in air). The gas's energy, the work it can
do as it expands, is ``E = -p0 V0 ln(V / V0)``. The force on the points is minus its gradient,
``P dV/dx``: on each point, ``P`` times the area vector of its patch, ``P A n``, with
``A n = dV/dx`` the outward normal weighted by the area the point stands for.

The volume is the divergence theorem's sum over the surface's quadrilaterals, each split into
four triangles about its centroid (no diagonal is preferred, so a box keeps its symmetries):
``V = sum m . S / 6`` with ``m`` a quadrilateral's centroid and ``S = sum x_k x x_k+1``.
"""

import numpy as np

from .core.grid import planes, scatter_add

__all__ = ["Pressure", "enclosed_volume"]

#: The smallest volume the gas is given, as a fraction of its first: a box turned inside out
#: or crushed flat pushes with a large but finite pressure.
MIN_VOLUME_FRACTION = 1e-3


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products of (3, n) vectors (numpy's cross moves axes about: four times slower here)."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _quadrilaterals(x: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Each quadrilateral's corners c (4, 3, n), centroid m and ``S = sum x_k x x_k+1`` (3, n)
    at positions x (a vector field), and the volume they enclose [m^3]."""
    flat = planes(x)
    c = np.stack([flat[:, cells[:, k]] for k in range(4)])
    m = c.mean(axis=0)
    s = sum(_cross(c[k], c[(k + 1) % 4]) for k in range(4))
    return c, m, s, float(np.sum(m * s)) / 6.0


def enclosed_volume(x: np.ndarray, cells: np.ndarray) -> float:
    """The volume [m^3] the quadrilaterals ``cells`` (n, 4) enclose at positions ``x``
    (positive when their corners turn counter-clockwise seen from outside)."""
    return _quadrilaterals(x, cells)[3]


class Pressure:
    """The gas inside the closed surface of ``cells`` (n, 4), at ``p0`` [Pa] over the outside's at the start."""

    name = "pressure"
    compiled_twin = "gas"     # the numba backend computes it in sim3d/core/kernels.py
    energy_name = "gas"
    uses_velocity = False
    uses_springs = False
    feeds_energy = False
    analytic_derivative = False     # its derivative is taken by differences of its force

    def __init__(self, surface, cells: np.ndarray, p0: float):
        self.surface, self.cells, self.p0 = surface, np.asarray(cells, dtype=np.int64), float(p0)
        self._corners = self.cells.T.reshape(-1)          # corner 0 of every cell, then corner 1, ...
        self.v0 = enclosed_volume(surface.positions, self.cells)
        if self.v0 <= 0:
            raise ValueError(f"the closed surface encloses no volume ({self.v0:g} m^3): its faces turn inward")
        #: the least volume [m^3] the gas is given (its push stops growing below it)
        self.least_volume = MIN_VOLUME_FRACTION * self.v0

    def volume(self, x) -> float:
        return enclosed_volume(x, self.cells)

    def _energy_of(self, volume: float) -> float:
        """``-p0 V0 ln(V / V0)``, continued below the smallest volume as a straight line of
        slope ``-P_max`` (so that the capped force is still minus its gradient)."""
        least = MIN_VOLUME_FRACTION * self.v0
        if volume >= least:
            return -self.p0 * self.v0 * float(np.log(volume / self.v0))
        return -self.p0 * self.v0 * float(np.log(least / self.v0)) - self.p0 * self.v0 / least * (volume - least)

    def workspace(self):
        return None

    def add_force(self, F, x, v, t, springs, work):
        c, m, s, volume = _quadrilaterals(x, self.cells)
        pressure = self.p0 * self.v0 / max(volume, MIN_VOLUME_FRACTION * self.v0)   # capped below the least volume
        # dV/dx_k: the two triangles at corner k, and the centroid's share of every triangle
        grad = np.concatenate([_cross(m, c[k - 1]) + _cross(c[(k + 1) % 4], m) + s / 4.0
                               for k in range(4)], axis=1)
        scatter_add(planes(F), self._corners, grad * (pressure / 6.0))

    def energy(self, x, v, springs) -> float:
        """The gas's energy ``-p0 V0 ln(V / V0)`` [J]: what it would give as it expands."""
        return self._energy_of(self.volume(x))

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        raise NotImplementedError("the gas's derivative is taken by differences (analytic_derivative is False)")

    def add_diagonal(self, stiffness, damping):
        """The gas stiffens the box against squeezing, but a point alone moves no volume to
        speak of: nothing to add to the springs' diagonal."""

    def energy_scale(self, size: float) -> float:
        """The work the gas does as it doubles its volume [J]."""
        return self.p0 * self.v0 * np.log(2.0)
