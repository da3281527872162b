"""Rigid obstacles, through one small protocol shared by 2D and 3D (paper section 4.2).

An obstacle answers, for many points at once, where they are with respect to it:

    query(points) -> (distance, closest, normal)

with ``points`` shaped ``(n, dim)``; ``distance`` (n,) is signed, negative inside;
``closest`` (n, dim) is the nearest point of the obstacle's surface; ``normal`` (n, dim) is
the outward unit normal there. This is what pymunk's ``Shape.point_query`` returns for one
point, so that 2D shapes (a half-plane, and pymunk shapes through :mod:`sim2d.rigid`) and 3D
analytic solids (:mod:`sim3d.solids`) plug into the same constraint code. An obstacle also
has a Coulomb ``friction`` coefficient (0: frictionless) and may have a cheap
``contains(points) -> bool (n,)`` (strictly inside): the contact constraint then queries only
the points inside. What moving, sweepable and coupled obstacles add is listed in
:mod:`sim3d.constraints`.
"""

from dataclasses import dataclass
from typing import Protocol

import numpy as np

__all__ = ["HalfPlane", "Obstacle", "RigidWorld"]


class Obstacle(Protocol):
    name: str
    friction: float

    def query(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class HalfPlane:
    """The solid ``(p - point) . normal <= 0``: a floor line in 2D, a floor plane in 3D.

    point: a point on its surface [m], shape (dim,); normal: outward normal, shape (dim,)
    (normalised here).
    """

    point: np.ndarray
    normal: np.ndarray
    friction: float = 0.0
    name: str = "half-plane"

    def __post_init__(self):
        normal = np.asarray(self.normal, dtype=float)
        object.__setattr__(self, "point", np.asarray(self.point, dtype=float))
        object.__setattr__(self, "normal", normal / np.linalg.norm(normal))

    def contains(self, points):
        return (points - self.point) @ self.normal < 0

    def query(self, points):
        distance = (points - self.point) @ self.normal
        closest = points - distance[:, None] * self.normal
        normal = np.broadcast_to(self.normal, points.shape)
        return distance, closest, normal


class RigidWorld(Protocol):
    """Rigid bodies that move during a run, each shape an obstacle (in 2D: a pymunk space).

    ``advance(dt)`` moves them over one step (called at the end of each step, before contact);
    ``reset()`` puts them back where they started; ``poses()`` is (n_obstacles, 3): each
    obstacle's body position and angle [m, m, rad] now; ``specs()``: the ``[[obstacles]]``
    tables that describe them at the start, so that a saved run can be drawn again;
    ``energy()``: the kinetic and gravitational energy of its free (dynamic) bodies [J], and
    ``energy_scale(size)`` a size of it [J] (their weight times ``size`` [m], plus their
    kinetic energy at the start);
    ``driven``: whether the scene moves some of them (kinematic bodies), feeding energy in.
    """

    obstacles: list
    driven: bool

    def energy(self) -> float: ...

    def energy_scale(self, size: float) -> float: ...

    def advance(self, dt: float) -> None: ...

    def reset(self) -> None: ...

    def poses(self) -> np.ndarray: ...

    def specs(self) -> list[dict]: ...
