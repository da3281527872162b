"""Lengths and directions of every spring, measured once per force evaluation.

Elasticity needs each spring's length and direction; curvature needs the same for the two
arms of each angular spring, which are springs too. :class:`SpringGeometry` measures them
once into preallocated buffers (no temporaries on the time-step path) and both force terms
read them. Arrays are per family, in the flat layout of :mod:`sim3d.core.grid`.
"""

import numpy as np

from .grid import planes
from .surface import Surface

__all__ = ["SpringGeometry", "dot", "norm"]

_TINY_LENGTH = 1e-300  # below any real length: only a spring of length exactly 0 has no direction


class SpringGeometry:
    """Per-family buffers, shaped ``(n,)`` or ``(dim, n)`` with ``n`` the family's size.

    length: spring length [m]
    unit: unit direction start -> end (zero for a spring of exactly zero length)
    inv_length: 1 / max(length, min_length) [1/m]: the lever of each arm of an angular
        spring, capped when the spring is squeezed to (almost) nothing
    """

    def __init__(self, surface: Surface):
        self.surface = surface
        self.length, self.inv_length, self.unit = [], [], []
        for rest in surface.spring_rest_length:
            self.length.append(np.empty(rest.size))
            self.inv_length.append(np.empty(rest.size))
            self.unit.append(np.empty((surface.dim, rest.size)))

    def measure(self, x: np.ndarray) -> "SpringGeometry":
        """Fill the buffers for positions ``x`` (a vector_field, (rows, cols, dim)); returns self."""
        flat = planes(x)
        for family, min_length, length, inv, unit in zip(
            self.surface.families, self.surface.spring_min_length, self.length, self.inv_length, self.unit
        ):
            np.subtract(flat[:, family.end], flat[:, family.start], out=unit)
            norm(unit, out=length, scratch=inv)
            np.maximum(length, _TINY_LENGTH, out=inv)
            np.divide(unit, inv, out=unit)
            np.maximum(length, min_length, out=inv)
            np.reciprocal(inv, out=inv)
        return self


def dot(a: np.ndarray, b: np.ndarray, out: np.ndarray, scratch: np.ndarray) -> np.ndarray:
    """Dot products of ``(dim, n)`` vectors into ``out`` (n,), without temporaries."""
    np.multiply(a[0], b[0], out=out)
    for ak, bk in zip(a[1:], b[1:]):
        out += np.multiply(ak, bk, out=scratch)
    return out


def norm(vectors: np.ndarray, out: np.ndarray, scratch: np.ndarray) -> np.ndarray:
    """Euclidean norms of ``(dim, n)`` vectors into ``out`` (n,), without temporaries."""
    return np.sqrt(dot(vectors, vectors, out, scratch), out=out)
