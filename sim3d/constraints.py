"""Constraints as forces (paper section 4): fixed points and contact with rigid obstacles.

- Fixed points (4.1): the constraint force at a fixed point is minus the resultant of all
  other forces, so its acceleration is exactly zero and it never moves. Applied by
  multiplying the resultant by :func:`free_inverse_mass`, which is zero there.
- Contact (4.2): a point found inside a solid at the end of a step is brought back to the
  solid's surface and its velocity into the solid, ``-v_n``, is removed: the impulse of the
  force that stops it there within the step. Coulomb friction with coefficient ``mu`` then
  takes up to ``mu * v_n`` off the tangential velocity (a friction impulse at most ``mu`` times
  the normal one): a point sticks when that is enough, else it slides, slowed. The position
  moves with the velocity the impulse leaves, ``x += (v_t' - v_t) dt``, so a sticking point does
  not creep. Velocity is only ever removed, so contact never injects kinetic energy.

Any obstacle that speaks the :class:`~sim3d.obstacles.Obstacle` protocol works here,
in any dimension.
"""

import numpy as np

from .grid import planes
from .surface import Surface

__all__ = ["Contacts", "free_inverse_mass"]


def free_inverse_mass(surface: Surface) -> np.ndarray:
    """``1 / m`` at free points and 0 at fixed (and absent) points, shape (rows, cols)."""
    inverse = np.zeros_like(surface.mass)
    free = ~surface.held
    inverse[free] = 1.0 / surface.mass[free]
    return inverse


class Contacts:
    """Keeps every free point of a surface outside every obstacle.

    An obstacle with a ``contains(points)`` test is queried only about the points inside it:
    a solid that the cloth barely touches costs little.
    """

    name = "contact"

    def __init__(self, surface: Surface, obstacles):
        self.obstacles = list(obstacles)
        self.free = ~surface.held.reshape(-1)

    def apply(self, x: np.ndarray, v: np.ndarray, dt: float) -> None:
        """Project points inside an obstacle onto its surface and stop their inward motion.

        x, v: positions and velocities (vector fields, (rows, cols, dim)), changed in place;
        dt: the step [s]. A point pushed out of one obstacle into another (a corner between two
        solids) is handled by further passes over the points moved, up to :data:`MAX_PASSES`:
        exact where the solids meet at right angles (a floor and a wall), while in a narrow
        wedge each pass only shrinks what is left inside (by 0.66 a pass for a 33 degree wedge).
        """
        points, velocities = planes(x).T, planes(v).T      # (n, dim) views: writes go through
        candidates = None                                   # first pass: every free point
        for _ in range(MAX_PASSES):
            moved = []
            for obstacle in self.obstacles:
                index = self._inside(obstacle, points, candidates)
                if index.size == 0:
                    continue
                distance, closest, normal = obstacle.query(points[index])
                points[index] = closest
                velocities[index], shift = _contact_velocity(velocities[index], normal, obstacle.friction)
                points[index] += shift * dt
                moved.append(index)
            if not moved or len(self.obstacles) == 1:
                break
            candidates = np.unique(np.concatenate(moved))

    def starting_inside(self, x: np.ndarray) -> list[tuple[str, int]]:
        """(obstacle name, how many free points) for each obstacle that points start inside."""
        points = planes(x).T
        counts = [(o.name, self._inside(o, points, None).size) for o in self.obstacles]
        return [(name, n) for name, n in counts if n]


    def _inside(self, obstacle, points, candidates) -> np.ndarray:
        """Indices of the free points (or of ``candidates``) strictly inside ``obstacle``."""
        test = obstacle.contains if hasattr(obstacle, "contains") else (lambda p: obstacle.query(p)[0] < 0)
        if candidates is None:
            return np.flatnonzero(test(points) & self.free)
        return candidates[test(points[candidates])]


#: Passes of the contact constraint over points that one obstacle pushed into another.
MAX_PASSES = 16


def _contact_velocity(v: np.ndarray, n: np.ndarray, friction: float):
    """Velocities (k, dim) after the contact impulse on unit normals n (k, dim), and the change
    of tangential velocity that friction made (for the position, which moves with it)."""
    normal_speed = np.einsum("ij,ij->i", v, n)
    stopped = -np.minimum(normal_speed, 0.0)              # inward speed removed, >= 0
    v = v + stopped[:, None] * n
    if friction <= 0:
        return v, 0.0
    v_n = np.maximum(normal_speed, 0.0)[:, None] * n
    tangential = v - v_n
    speed = np.linalg.norm(tangential, axis=1)
    keep = np.clip(1.0 - friction * stopped / np.maximum(speed, 1e-300), 0.0, 1.0)
    change = (keep - 1.0)[:, None] * tangential
    return v + change, change
