"""Constraints as forces (paper section 4): fixed points and contact with rigid obstacles.

- Fixed points (4.1): the constraint force at a fixed point is minus the resultant of all
  other forces, so its acceleration is exactly zero and it never moves. Applied by
  multiplying the resultant by :func:`free_inverse_mass`, which is zero there.
- Contact (4.2): a point found inside a solid at the end of a step is brought back to the
  solid's surface and its velocity into the solid, relative to the solid's own surface
  velocity, is removed: the impulse of the force that stops it there within the step.
  Coulomb friction with coefficient ``mu`` then takes up to ``mu`` times that impulse off the
  tangential relative velocity: a point sticks when that is enough, else it slides, slowed.
  The position moves with the velocity the impulse leaves, ``x += (v_t' - v_t) dt``, so a
  sticking point does not creep. Relative velocity is only ever removed, so contact with a
  resting solid never injects kinetic energy.

Obstacles speak the :class:`~sim3d.obstacles.Obstacle` protocol, in any dimension. Four
optional abilities are used when an obstacle has them (2D pymunk shapes have all four):

- ``sweep(start, end)``: where a point's path over the step first enters the solid. A point
  that would cross a thin wall within one step is caught at the wall, not let through.
- ``velocity(points)``: the solid's surface velocity there (a moving paddle pushes the cloth).
- ``skin``: a distance [m] outside the surface where points are left, so that the next test
  finds them unambiguously outside (and a point between two solids is settled in one pass).
- ``rigid_body``: a body that takes the reaction of the contact impulses (two-way coupling).
  The normal impulses on all the points touching it are solved together with its mass
  (:func:`_coupled_normal_impulses`), so a light ball is not flung back by a heavy net: the
  collision is perfectly inelastic, and what the points gain the body loses, exactly.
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


#: Passes of the contact constraint over points that one obstacle pushed into another.
MAX_PASSES = 16
#: Re-solves of the coupled normal impulses as points join or leave the set in contact.
ACTIVE_SET_PASSES = 8


class Contacts:
    """Keeps every free point of a surface outside every obstacle.

    An obstacle with a ``contains(points)`` test is queried only about the points inside it,
    and one with ``bounds()`` (a box around it over the step) only about the points whose
    path over the step meets that box: a solid that the cloth barely touches costs little.
    """

    name = "contact"

    def __init__(self, surface: Surface, obstacles):
        self.obstacles = list(obstacles)
        self.free = ~surface.held.reshape(-1)
        self.mass = surface.mass.reshape(-1)
        self._sweeps = any(hasattr(o, "sweep") for o in self.obstacles)
        self._previous = self._previous_t = None

    def reset(self, x: np.ndarray, t: float = 0.0) -> None:
        """Remember ``x`` as where the points are at time ``t`` (the start of the next step)."""
        if self._sweeps:
            self._previous, self._previous_t = planes(x).T.copy(), t

    def apply(self, x: np.ndarray, v: np.ndarray, dt: float, t: float | None = None) -> None:
        """Bring points inside an obstacle to its surface and stop their motion into it.

        x, v: positions and velocities (vector fields, (rows, cols, dim)), changed in place;
        dt: the step [s]; t: the time at its end [s], which tells whether the positions
        remembered by the last call are this step's start (else they are taken as ``x - v dt``).
        A point pushed out of one obstacle into another (a corner between two solids) is
        handled by further passes over the points moved, up to :data:`MAX_PASSES`: exact where
        the solids meet at right angles (a floor and a wall), while in a narrow wedge each
        pass only shrinks what is left inside (by 0.66 a pass for a 33 degree wedge).
        """
        points, velocities = planes(x).T, planes(v).T      # (n, dim) views: writes go through
        start = self._start(points, velocities, dt, t)
        if start is not None:                               # each path's box, (dim, n), for every obstacle
            self._path_low, self._path_high = np.minimum(start.T, points.T), np.maximum(start.T, points.T)
        candidates = None                                   # first pass: every free point
        for _ in range(MAX_PASSES):
            moved = []
            for obstacle in self.obstacles:
                index, closest, normal = self._touching(obstacle, points, start, candidates)
                if index.size:
                    self._respond(obstacle, index, closest, normal, points, velocities, dt)
                    moved.append(index)
            start = None                                    # later passes: positions only
            if not moved or len(self.obstacles) == 1:
                break
            candidates = np.unique(np.concatenate(moved))
        if self._sweeps:
            self.reset(x, t)

    def starting_inside(self, x: np.ndarray) -> list[tuple[str, int]]:
        """(obstacle name, how many free points) for each obstacle that points start inside."""
        points = planes(x).T
        counts = [(o.name, self._inside(o, points, None).size) for o in self.obstacles]
        return [(name, n) for name, n in counts if n]

    def _start(self, points, velocities, dt, t):
        """Positions (n, dim) at the start of this step, for the swept tests (None if unused)."""
        if not self._sweeps:
            return None
        if self._previous is not None and t is not None and abs(t - dt - self._previous_t) <= 1e-9 * dt:
            return self._previous
        return points - velocities * dt

    def _touching(self, obstacle, points, start, candidates):
        """(indices, surface points, outward normals) of the points that end this step inside
        ``obstacle`` or whose path crossed into it."""
        skin = getattr(obstacle, "skin", 0.0)
        if start is None or not hasattr(obstacle, "sweep"):
            index = self._inside(obstacle, points, candidates)
            if index.size == 0:
                return index, None, None
            _, closest, normal = obstacle.query(points[index])
            return index, closest + skin * normal, normal
        index = self._near(obstacle)
        if index.size == 0:
            return index, None, None
        hit, closest, normal = obstacle.sweep(start[index], points[index])
        rest = index[~hit]
        if rest.size:
            distance, pushed, pushed_normal = obstacle.query(points[rest])
            inside = distance < 0
            rest, pushed, pushed_normal = rest[inside], pushed[inside], pushed_normal[inside]
            closest = np.concatenate([closest, pushed + skin * pushed_normal])
            normal = np.concatenate([normal, pushed_normal])
        return np.concatenate([index[hit], rest]), closest, normal

    def _near(self, obstacle) -> np.ndarray:
        """Indices of the free points whose path's box meets the obstacle's box over the step."""
        low, high = obstacle.bounds()
        meets = self.free.copy()
        for k in range(len(low)):
            meets &= self._path_low[k] <= high[k]
            meets &= self._path_high[k] >= low[k]
        return np.flatnonzero(meets)

    def _inside(self, obstacle, points, candidates) -> np.ndarray:
        """Indices of the free points (or of ``candidates``) strictly inside ``obstacle``."""
        test = obstacle.contains if hasattr(obstacle, "contains") else (lambda p: obstacle.query(p)[0] < 0)
        if candidates is None:
            return np.flatnonzero(test(points) & self.free)
        return candidates[test(points[candidates])]

    def _respond(self, obstacle, index, closest, normal, points, velocities, dt) -> None:
        """Place the points ``index`` on the surface and apply the contact impulses."""
        moving = hasattr(obstacle, "velocity")
        surface_velocity = obstacle.velocity(closest) if moving else 0.0
        relative = velocities[index] - surface_velocity
        body = getattr(obstacle, "rigid_body", None)
        mass = self.mass[index]
        if body is None:
            stopped = -np.minimum(np.einsum("ij,ij->i", relative, normal), 0.0)
        else:
            stopped = _coupled_normal_impulses(body, closest, normal, relative, mass) / mass
        relative, slip = _contact_velocity(relative, normal, stopped, obstacle.friction)
        new = relative + surface_velocity
        if body is not None:   # the reaction: what the points gained, the body loses
            body.apply_impulse(-body.generalized(closest, mass[:, None] * (new - velocities[index])).sum(axis=0))
        velocities[index] = new
        points[index] = closest + slip * dt


def _contact_velocity(v: np.ndarray, n: np.ndarray, stopped: np.ndarray, friction: float):
    """Relative velocities (k, dim) after a normal velocity change ``stopped`` (k,) >= 0 on unit
    normals n (k, dim) and Coulomb friction of at most ``friction * stopped`` on the tangential
    part, and the change of tangential velocity that friction made (the position moves with it)."""
    normal_speed = np.einsum("ij,ij->i", v, n)
    v = v + stopped[:, None] * n
    if friction <= 0:
        return v, 0.0
    tangential = v - (normal_speed + stopped)[:, None] * n
    speed = np.linalg.norm(tangential, axis=1)
    keep = np.clip(1.0 - friction * stopped / np.maximum(speed, 1e-300), 0.0, 1.0)
    change = (keep - 1.0)[:, None] * tangential
    return v + change, change


def _coupled_normal_impulses(body, points, normals, relative, mass) -> np.ndarray:
    """Normal impulses ``lam`` (k,) >= 0 [N s] on points touching a free rigid body, after which
    no point moves into the body: the complementarity problem ``A lam + w >= 0``, ``lam >= 0``,
    ``lam (A lam + w) = 0``, with ``w`` the normal relative speeds and
    ``A = diag(1/m) + G B G^T`` (``G``: each point's direction in the body's coordinates,
    ``B``: the body's inverse mass matrix). Solved on an active set, each solve by the
    Woodbury identity, so the cost is linear in the points: a body has only a few degrees of
    freedom.
    """
    w = np.einsum("ij,ij->i", relative, normals)
    G = body.generalized(points, normals)                   # (k, dof)
    inverse_mass_matrix = np.linalg.inv(body.mass_matrix)
    active = w < 0
    lam = np.zeros_like(w)
    for _ in range(ACTIVE_SET_PASSES):
        lam[:] = 0.0
        if active.any():
            lam[active] = _woodbury_solve(mass[active], G[active], body.mass_matrix, -w[active])
        after = w + lam / mass + G @ (inverse_mass_matrix @ (G.T @ lam))
        scale = np.abs(w).max()
        leave, join = active & (lam < 0), ~active & (after < -1e-12 * scale)
        if not (leave.any() or join.any()):
            break
        active = (active & ~leave) | join
    return np.maximum(lam, 0.0)


def _woodbury_solve(mass, G, mass_matrix, b):
    """``(diag(1/mass) + G M^-1 G^T)^-1 b`` in O(k): with D = diag(mass),
    ``D b - D G (M + G^T D G)^-1 G^T D b``."""
    Db = mass * b
    small = mass_matrix + G.T @ (mass[:, None] * G)
    return Db - mass * (G @ np.linalg.solve(small, G.T @ Db))
