"""Self-collision (a scene's ``self_collision = true``, 3D): the surface's points stay out of
its own triangles, at least ``thickness`` away, and never pass through one.

The surface is cut into triangles (two a grid cell, one where a cell has three points). At
the end of every step, after the obstacles' pass, each point's path from the step's start to
its end is tested against the triangles whose paths come near it (a spatial hash, compiled:
:mod:`sim3d.core.collision_kernels`):

1. Rounds of contact: a point whose path crossed a triangle, or that ends nearer to one than
   the thickness, is pushed with the triangle's corners apart along the triangle's normal
   (to the side the point came from) until the gap is the thickness, weighted by their
   inverse masses, so that momentum is unchanged; their approaching speed is removed
   (perfectly inelastic) and Coulomb friction (``self_friction``) takes up to ``mu`` times
   the normal impulse off their sliding. Each round detects again where the last left the
   points, up to :data:`ROUNDS`.
2. A fail-safe that cannot fail (Provot's rigid impact zones, as in Bridson, Fedkiw and
   Anderson 2002): points still crossing a triangle after the rounds are merged, with the
   triangle's corners, into zones that move as one over the step, at their mean velocity
   (momentum kept, kinetic energy only lost); zones grow until no path crosses. A zone moves
   rigidly from positions that crossed nothing, so the loop ends.

Points that an obstacle that never moves placed this step (the floor under a folded cloth)
and fixed points do not yield: the layer on them does. The start of a step is never crossed,
so no step ends with a point through the surface. Only a scene that asks for it pays for it:
numba is imported when the first SelfCollision is made.
"""

import numpy as np

__all__ = ["DEFAULT_THICKNESS", "ROUNDS", "SelfCollision", "triangles_of"]

#: The thickness of a layer when a scene does not say, as a fraction of the grid spacing:
#: thick enough that the hash's cells stay small, thin enough that neighbours in the grid
#: (0.7 spacings from each other's triangles at rest) are never in contact.
DEFAULT_THICKNESS = 0.25
#: Rounds of detection and response before the fail-safe; Gauss-Seidel sweeps a round.
ROUNDS, SWEEPS = 4, 4
#: A round ends the contact when no gap falls short of its target by more than this share of
#: the thickness (and the targets are this share beyond the thickness).
TOLERANCE = 0.05
#: How much of the thickness a gap may grow by in one step, and where a point that crossed a
#: triangle is put back (the gap, as a share of the thickness). Layers are parted over a few
#: steps, not at once: a point pinched between two layers nearer than twice the thickness
#: cannot be given its gap to both, and pushing it the whole way each time, one way then the
#: other, stretched its springs by centimetres (energy came out of nowhere).
GROWTH, CROSSED_GAP = 0.25, 0.1


def triangles_of(present: np.ndarray) -> np.ndarray:
    """(m, 3) flat point indices of the triangles of a grid whose present points are
    ``present`` (rows, cols): each cell split along its diagonal ``(i, j)-(i+1, j+1)``, or
    the one triangle of a cell with three points."""
    rows, cols = present.shape
    k = np.arange(rows * cols).reshape(rows, cols)
    a, b, c, d = k[:-1, :-1], k[:-1, 1:], k[1:, :-1], k[1:, 1:]        # (i,j) (i,j+1) (i+1,j) (i+1,j+1)
    pa, pb, pc, pd = present[:-1, :-1], present[:-1, 1:], present[1:, :-1], present[1:, 1:]
    found = [np.stack([a, c, d], -1)[pa & pc & pd], np.stack([a, d, b], -1)[pa & pd & pb],
             np.stack([a, c, b], -1)[pa & pc & pb & ~pd], np.stack([c, d, b], -1)[pc & pd & pb & ~pa]]
    return np.concatenate(found).astype(np.int64)


class SelfCollision:
    """Keeps a 3D surface's points out of its own triangles (see the module's docstring).

    thickness [m]: the gap left between layers; friction: the Coulomb coefficient between them.
    """

    name = "self-collision"

    def __init__(self, surface, thickness: float, friction: float = 0.0):
        if surface.dim != 3:
            raise ValueError("self-collision needs a 3D surface")
        from . import collision_kernels  # numba, only for a scene that asks
        self._kernels = collision_kernels
        self.thickness, self.friction = float(thickness), float(friction)
        self.cols = surface.cols
        self.triangles = triangles_of(surface.present)
        self.points = np.flatnonzero(surface.present.reshape(-1)).astype(np.int64)
        free = (surface.free & surface.present).reshape(-1)
        mass = np.broadcast_to(surface.mass, surface.present.shape).reshape(-1)
        self.inverse_mass = np.where(free, 1.0 / np.where(free, mass, 1.0), 0.0)
        self.mass = mass
        m = len(self.triangles)
        self._low, self._high = np.empty((m, 3)), np.empty((m, 3))

    def _candidates(self, x0, x1, slack=0.0):
        """The pairs (point, triangle) whose boxes over the step come within the thickness, and
        still would after any point has moved ``slack / 2`` more."""
        return self._kernels.candidates(x0, x1, self.triangles, self.points, self.thickness + slack,
                                        self._low, self._high)

    def _detect(self, x0, x1, pairs=None):
        """(pairs, kind, bary, normal, gap, start_gap) of every point and triangle that touch
        over the step (the gaps at its end and its start), among ``pairs`` if given (a superset
        of the candidates: see :meth:`_candidates`)."""
        k = self._kernels
        pairs = self._candidates(x0, x1) if pairs is None else pairs
        kind = np.empty(len(pairs), np.int64)
        bary, normal = np.empty((len(pairs), 3)), np.empty((len(pairs), 3))
        gap, start_gap = np.zeros(len(pairs)), np.zeros(len(pairs))
        k.classify(x0, x1, self.triangles, pairs, self.thickness, self.cols, kind, bary, normal, gap, start_gap)
        touching = kind != k.NONE
        return (pairs[touching], kind[touching], bary[touching], normal[touching], gap[touching],
                start_gap[touching])

    def apply(self, start: np.ndarray, points: np.ndarray, velocities: np.ndarray, dt: float,
              immovable: np.ndarray | None = None) -> None:
        """Resolve the surface's contacts with itself over a step of ``dt`` [s] from ``start``
        to ``points`` (both (n, 3)); ``points`` and ``velocities`` are changed in place.
        immovable: bool (n,), points that must not be moved (placed by a fixed solid)."""
        weight = held = self.inverse_mass
        if immovable is not None and immovable.any():
            held = np.where(immovable, 0.0, weight)
        x0 = np.ascontiguousarray(start)
        x1, v = np.ascontiguousarray(points).copy(), np.ascontiguousarray(velocities).copy()
        touched, h = False, self.thickness
        # the rounds look at one list of candidates, made with room for the points to move by
        # a quarter of the thickness, and made again only if a point moves further
        listed, slack = x1.copy(), 0.5 * h
        candidates = self._candidates(x0, x1, slack)
        for round_ in range(ROUNDS + 1):
            if round_ and np.abs(x1 - listed).max() > 0.5 * slack / np.sqrt(3):
                listed[...] = x1
                candidates = self._candidates(x0, x1, slack)
            pairs, kind, bary, normal, gap, start_gap = self._detect(x0, x1, candidates)
            crossed = kind == self._kernels.CROSSED
            # aimed a tolerance beyond the thickness, so that stopping within it leaves the thickness
            target = np.where(crossed, CROSSED_GAP * h, np.minimum((1 + TOLERANCE) * h, start_gap + GROWTH * h))
            if not crossed.any() and (gap.size == 0 or np.max(target - gap) <= TOLERANCE * h):
                break
            if round_ == ROUNDS:
                break
            touched = True
            self._kernels.respond(x1, v, held, weight, self.triangles, pairs, bary, normal, target,
                                  self.friction, dt, SWEEPS, np.zeros(len(pairs)), np.zeros(len(pairs)))
        if crossed.any():
            self._impact_zones(x0, x1, v, held, pairs[crossed], dt)
        if touched or crossed.any():
            points[...] = x1
            velocities[...] = v

    def _impact_zones(self, x0, x1, v, weight, crossing, dt) -> None:
        """Merge the points of crossing pairs and their triangles' corners into zones that move
        rigidly (in translation, at their mean velocity, or not at all if one of them may not
        move) until no path crosses a triangle."""
        zone = np.arange(len(x0))
        while crossing.size:
            members = np.column_stack([crossing[:, 0], self.triangles[crossing[:, 1]]])
            for row in members:                          # union: each pair's points join one zone
                labels = np.unique(zone[row])
                zone[np.isin(zone, labels)] = labels[0]
            grouped = np.unique(zone[np.unique(members)])
            for label in grouped:
                index = np.flatnonzero(zone == label)
                if np.any(weight[index] == 0.0):
                    mean = np.zeros(3)
                else:
                    mass = self.mass[index]
                    mean = (mass[:, None] * v[index]).sum(axis=0) / mass.sum()
                v[index] = mean
                x1[index] = x0[index] + mean * dt
            pairs, kind, *_ = self._detect(x0, x1)
            crossing = pairs[kind == self._kernels.CROSSED]
