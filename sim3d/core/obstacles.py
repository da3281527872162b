"""Rigid obstacles, through small protocols shared by 2D and 3D (paper section 4.2).

Every obstacle answers, for many points at once, where they are with respect to it
(:class:`Obstacle`):

    query(points) -> (distance, closest, normal)

with ``points`` shaped ``(n, dim)``; ``distance`` (n,) is signed, negative inside;
``closest`` (n, dim) is the nearest point of the obstacle's surface; ``normal`` (n, dim) is
the outward unit normal there. This is what a 2D physics engine's point query returns for
one point, so that the half-plane here, sim2d's rigid shapes (:mod:`sim2d.rigid`) and 3D analytic
solids (:mod:`sim3d.solids`) plug into the same constraint code. An obstacle also has a
Coulomb ``friction`` coefficient (0: frictionless) and a cheap ``contains(points) -> bool (n,)``
(strictly inside), so that the contact constraint queries only the points inside.

Abilities some obstacles add, each a protocol of its own, which the contact constraint
(:mod:`sim3d.core.constraints`) uses where an obstacle has it:

- :class:`SweptObstacle`: ``bounds()`` and ``sweep(...)``: where a point's path over the step
  first enters it, so that a point is caught at a thin wall, not let through; ``skin``, a
  distance outside the surface where points are left;
- :class:`CompiledObstacle`: ``compiled_passes(...)``, all the contact passes against
  obstacles of its kind in one compiled call a step, and :class:`CompiledSweptObstacle`:
  ``sweep_together(...)``, one pass's swept test of several of them (the numba backend's);
- :class:`MovingObstacle`: ``velocity(points)``, its surface velocity (a paddle pushes);
- :class:`CoupledObstacle`: ``rigid_body``, a free body that takes the reaction of the
  contact impulses (two-way coupling).

A :class:`RigidWorld` holds the obstacles that move during a run (in 2D, sim2d's space); a
model keeps a recipe for one and each run gets a world of its own.
"""

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from .frontend import ObstacleKind
from .keys import FRICTION, REQUIRED, Key

__all__ = ["HALF_PLANE", "SKIN", "CompiledObstacle", "CompiledSweptObstacle", "CoupledObstacle", "HalfPlane",
           "MovingObstacle", "Obstacle", "RigidBody", "RigidWorld", "SweptObstacle", "unit"]

#: A point the contact puts on a solid is left this far outside it [m], on the side it came
#: from, so that the next step's test starts unambiguously outside whatever the round-off (a
#: 2D shape smaller than a metre leaves less, :mod:`sim2d.rigid`).
SKIN = 1e-9


@runtime_checkable
class Obstacle(Protocol):
    """A solid the surface's points stay out of."""

    name: str
    friction: float

    def contains(self, points: np.ndarray) -> np.ndarray: ...

    def query(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


@runtime_checkable
class SweptObstacle(Obstacle, Protocol):
    """An obstacle that a path over the step can be tested against, for thin walls and fast points.

    bounds(): (low, high) (dim,), a box around it over the step, to cull the points;
    sweep(start, end, settled): for paths (m, dim), which enter it during the step (m,) and,
    for those, where to put the point, the outward normal at the entry and the fraction of
    the path where it entered; skin: how far outside the surface a placed point is left [m].
    """

    skin: float

    def bounds(self) -> tuple[np.ndarray, np.ndarray]: ...

    def sweep(self, start: np.ndarray, end: np.ndarray, settled: bool = False): ...


@runtime_checkable
class CompiledObstacle(Obstacle, Protocol):
    """An obstacle the numba backend makes its contact passes against in compiled kernels of
    its front end: ``compiled_passes(obstacles, order)``, for obstacles of one kind none of
    which is on a free body, makes a run's ``passes(start, points, velocities, dt, free_points,
    passes, placed_by)`` (a :class:`~sim3d.core.compiled_contact.CompiledPasses`), or None if
    it cannot: all the contact constraint's passes in one compiled call, as ``Contacts.apply``
    makes them, in the settling ``order``."""

    @staticmethod
    def compiled_passes(obstacles, order): ...


@runtime_checkable
class CompiledSweptObstacle(SweptObstacle, Protocol):
    """A swept obstacle that the numba backend tests compiled, several of a kind at once:
    ``sweep_together(obstacles, start, end, candidates, settled)`` does for each of
    ``obstacles`` what the contact constraint's numpy methods do with ``bounds``, ``sweep``
    and ``query`` (cull the paths of the points ``candidates``, find where they enter, place
    them, find the points that end inside), to round-off, and returns a list of what each
    found (where a free body among them keeps the passes in Python)."""

    @staticmethod
    def sweep_together(obstacles, start: np.ndarray, end: np.ndarray, candidates: np.ndarray,
                       settled: bool = False) -> list: ...


@runtime_checkable
class MovingObstacle(Obstacle, Protocol):
    """An obstacle that moves: its surface velocity at points (k, dim) [m/s], and where points
    (k, dim) fixed to it at the start of a step are at its end (``carry``)."""

    def velocity(self, points: np.ndarray) -> np.ndarray: ...

    def carry(self, points: np.ndarray) -> np.ndarray: ...


class RigidBody(Protocol):
    """A free rigid body as the coupled contact solve sees it, in its generalised coordinates."""

    mass_matrix: np.ndarray

    def generalized(self, points: np.ndarray, vectors: np.ndarray) -> np.ndarray: ...

    def apply_impulse(self, impulse: np.ndarray) -> None: ...

    def displace(self, motion: np.ndarray) -> None:
        """Move the body by ``motion`` in its generalised coordinates (2D: a translation of its
        centre of gravity and a turn about it)."""


@runtime_checkable
class CoupledObstacle(MovingObstacle, Protocol):
    """A moving obstacle on a free body, which takes the reaction of the contact impulses;
    ``refresh()`` reads the body's pose again, after the contact moved the body."""

    rigid_body: RigidBody

    def refresh(self) -> None: ...


class RigidWorld(Protocol):
    """Rigid bodies that move during one run, each shape an obstacle (in 2D: sim2d's space).

    ``advance(dt)`` moves them over one step (called at the end of each step, before contact);
    ``poses()`` is (n_obstacles, k): each obstacle's pose now, as its front end defines it
    (2D: x, y and angle of its body); ``tables()``: the ``[[obstacles]]`` tables that describe
    them at the start, so that a saved run can be drawn again; ``energy()``: the kinetic and
    gravitational energy of its free bodies [J], and ``energy_scale(size)`` a size of it [J];
    ``driven``: whether the scene moves some of them, feeding energy in.
    """

    obstacles: list
    driven: bool

    def energy(self) -> float: ...

    def energy_scale(self, size: float) -> float: ...

    def advance(self, dt: float) -> None: ...

    def poses(self) -> np.ndarray: ...

    def tables(self) -> list: ...


def unit(vector) -> np.ndarray:
    """``vector`` (d,) scaled to unit length, as a float array: first by its largest component,
    so that no square overflows (``[0, 1e200]`` is ``[0, 1]``) or underflows."""
    vector = np.asarray(vector, dtype=float)
    vector = vector / np.abs(vector).max()
    return vector / np.linalg.norm(vector)


@dataclass(frozen=True, eq=False)
class HalfPlane:
    """The solid ``(p - point) . normal <= 0``: a floor line in 2D, a floor plane in 3D.

    point: a point on its surface [m], shape (dim,); normal: outward normal, shape (dim,)
    (normalised here).
    """

    point: np.ndarray
    normal: np.ndarray
    friction: float = FRICTION.default
    name: str = field(default="half-plane", init=False)
    shape = "half-plane"

    def __post_init__(self):
        object.__setattr__(self, "point", np.asarray(self.point, dtype=float))
        object.__setattr__(self, "normal", unit(self.normal))

    def contains(self, points):
        return (points - self.point) @ self.normal < 0

    def query(self, points):
        distance = (points - self.point) @ self.normal
        closest = points - distance[:, None] * self.normal
        normal = np.broadcast_to(self.normal, points.shape)
        return distance, closest, normal


#: The half-plane's table: in both front ends, 2D and 3D alike.
HALF_PLANE = ObstacleKind("half-plane", (
    Key("point", "vector", "m", REQUIRED, "a point on its boundary (line in 2D, plane in 3D)"),
    Key("normal", "direction", "", REQUIRED, "outward normal, pointing out of the solid (normalised)"),
), HalfPlane)
