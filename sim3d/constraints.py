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

from .surface import Surface

__all__ = ["Contacts", "free_inverse_mass"]


def free_inverse_mass(surface: Surface) -> np.ndarray:
    """``1 / m`` at free points and 0 at fixed (and absent) points, shape (rows, cols)."""
    inverse = np.zeros_like(surface.mass)
    free = ~surface.held
    inverse[free] = 1.0 / surface.mass[free]
    return inverse


class Contacts:
    """Keeps every free point of a surface outside every obstacle."""

    name = "contact"

    def __init__(self, surface: Surface, obstacles):
        self.obstacles = list(obstacles)
        self.free = ~surface.held.reshape(-1)

    def apply(self, x: np.ndarray, v: np.ndarray, dt: float) -> int:
        """Project points inside an obstacle onto its surface and stop their inward motion.

        x, v: positions and velocities, (rows, cols, dim), changed in place; dt: the step [s].
        Returns how many point contacts were resolved.
        """
        dim = x.shape[-1]
        points, velocities = x.reshape(-1, dim), v.reshape(-1, dim)
        touched = 0
        for obstacle in self.obstacles:
            distance, closest, normal = obstacle.query(points)
            inside = np.flatnonzero((distance < 0) & self.free)
            if inside.size == 0:
                continue
            touched += inside.size
            points[inside] = closest[inside]
            n, v = normal[inside], velocities[inside]
            normal_speed = np.einsum("ij,ij->i", v, n)
            stopped = -np.minimum(normal_speed, 0.0)          # inward speed removed, >= 0
            v += stopped[:, None] * n
            if obstacle.friction > 0:
                v_n = np.maximum(normal_speed, 0.0)[:, None] * n
                tangential = v - v_n
                speed = np.linalg.norm(tangential, axis=1)
                keep = np.clip(1.0 - obstacle.friction * stopped / np.maximum(speed, 1e-300), 0.0, 1.0)
                v = v_n + keep[:, None] * tangential
                points[inside] += ((keep - 1.0)[:, None] * tangential) * dt
            velocities[inside] = v
        if touched and not np.shares_memory(points, x):
            x[...] = points.reshape(x.shape)
            v[...] = velocities.reshape(v.shape)
        return touched
