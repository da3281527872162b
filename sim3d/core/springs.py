"""Lengths and directions of every spring, measured once per force evaluation.

Elasticity needs each spring's length and direction; curvature needs the same for the two
arms of each angular spring, which are springs too. :class:`SpringGeometry` measures them
once into preallocated buffers (no temporaries on the time-step path) and both force terms
read them. Arrays are per family, in the flat layout of :mod:`sim3d.core.grid`.

A run whose springs yield or break has springs of its own (:class:`SpringState`, its
``State.springs``): the geometry is measured with them, so that the force terms read the rest
lengths and the intact springs of the run they are evaluated for, as arguments, and the model
stays as it was built.
"""

from dataclasses import dataclass

import numpy as np

from .grid import planes
from .surface import Surface

__all__ = ["SpringGeometry", "SpringState", "dot", "norm"]

_TINY_LENGTH = 1e-300  # below any real length: only a spring of length exactly 0 has no direction


@dataclass(eq=False)
class SpringState:
    """A run's springs where they yield or break (:mod:`sim3d.core.inelastic`): ``rest`` [m],
    ``intact`` (bool) and ``angles`` (bool, the angular springs whose two arms are intact),
    one array a spring family, laid out as :attr:`Surface.spring_rest_length` and
    :attr:`Surface.angle_present`; ``plastic`` and ``fracture``: the energy taken so far by
    plastic flow and by broken springs [J]; ``broken``: how many springs have broken;
    ``version`` counts the changes."""

    rest: list[np.ndarray]
    intact: list[np.ndarray]
    angles: list[np.ndarray]
    plastic: float = 0.0
    fracture: float = 0.0
    broken: int = 0
    version: int = 0

    @classmethod
    def of(cls, surface: Surface) -> "SpringState":
        """The springs as the surface has them: every spring at its first rest length, intact."""
        return cls([rest.copy() for rest in surface.spring_rest_length], [m.copy() for m in surface.spring_present],
                   [m.copy() for m in surface.angle_present])

    def copy(self) -> "SpringState":
        return SpringState([r.copy() for r in self.rest], [m.copy() for m in self.intact],
                           [m.copy() for m in self.angles], self.plastic, self.fracture, self.broken, self.version)


class SpringGeometry:
    """Per-family buffers, shaped ``(n,)`` or ``(dim, n)`` with ``n`` the family's size.

    length: spring length [m]
    unit: unit direction start -> end (zero for a spring of exactly zero length)
    inv_length: 1 / max(length, min_length) [1/m]: the lever of each arm of an angular
        spring, capped when the spring is squeezed to (almost) nothing
    rest, intact, angles: the springs measured with (:class:`SpringState`'s arrays: the run's,
        or the surface's where its springs never change)
    """

    def __init__(self, surface: Surface):
        self.surface = surface
        self.length, self.inv_length, self.unit = [], [], []
        for rest in surface.spring_rest_length:
            self.length.append(np.empty(rest.size))
            self.inv_length.append(np.empty(rest.size))
            self.unit.append(np.empty((surface.dim, rest.size)))
        self.rest, self.intact, self.angles = surface.spring_rest_length, surface.spring_present, surface.angle_present

    def measure(self, x: np.ndarray, springs: SpringState | None = None) -> "SpringGeometry":
        """Fill the buffers for positions ``x`` (a vector_field, (rows, cols, dim)), with a
        run's ``springs`` (default: the surface's as built); returns self."""
        s = self.surface
        if springs is None:
            self.rest, self.intact, self.angles = s.spring_rest_length, s.spring_present, s.angle_present
        else:
            self.rest, self.intact, self.angles = springs.rest, springs.intact, springs.angles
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
