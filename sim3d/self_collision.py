"""Self-collision (a scene's ``self_collision = true``, 3D): the surface's points stay out of
its own triangles, at least ``thickness`` away, and never pass through one.

The surface is cut into triangles (two a grid cell, one where a cell has three points). At
the end of every step, after the obstacles' pass, each point's path from the step's start to
its end is tested against the triangles that may come near it (compiled,
:mod:`sim3d.collision_kernels`, or on the numpy backend their readable twin,
:mod:`sim3d.collision_numpy`: the same numbers, bit for bit). Which those are is found by a spatial hash, once for
many steps: the pairs within a margin are listed with their distances, and a step looks only
at those whose distance, less what their points have moved since, is still within reach
(:class:`PairList`); a later round looks again only at the pairs whose points the last one
moved (:class:`Detections`). A cloth that moves little is searched afresh only every few
dozen steps.

1. Rounds of contact: a point whose path crossed a triangle, or that ends nearer to one than
   the thickness, is pushed with the triangle's corners apart along the triangle's normal
   (to the side the point came from) until the gap is the thickness, weighted by their
   inverse masses, so that momentum is unchanged; their approaching speed is removed
   (perfectly inelastic) and Coulomb friction (``self_friction``) takes up to ``mu`` times
   the normal impulse off their sliding. Gauss-Seidel sweeps over these contacts and the
   pairs a little further apart (:data:`PROXIMITY`), which a push may close, until the gaps
   hold; each round detects again where the last left the points, up to :data:`ROUNDS`.
2. A fail-safe that cannot fail (Provot's rigid impact zones, as in Bridson, Fedkiw and
   Anderson 2002): points still crossing a triangle after the rounds are merged, with the
   triangle's corners, into zones that move as one over the step, at their mean velocity
   (momentum kept, kinetic energy only lost); zones grow until no path crosses. A zone moves
   rigidly from positions that crossed nothing, so the loop ends.

Points that an obstacle that never moves placed this step (the floor under a folded cloth)
and fixed points do not yield: the layer on them does. The start of a step is never crossed,
so no step ends with a point through the surface. Only a scene that asks for it pays for it:
numba is imported when the first compiled SelfCollision is made.
"""

import numpy as np

__all__ = ["ROUNDS", "Detections", "PairList", "SelfCollision", "SelfContactMemory", "triangles_of"]

#: Rounds of detection and response before the fail-safe; Gauss-Seidel sweeps a round, at
#: most (they stop when every gap is within the tolerance of its target).
ROUNDS, SWEEPS = 4, 64
#: Pairs nearer than this share of the thickness beyond it take part in the response, though
#: not yet in contact: a point pushed onto another layer then meets it in the same sweeps,
#: not in another round of detection.
PROXIMITY = 0.15
#: Room to spare in the list of pairs near each other, as a share of the thickness: the list
#: holds until points have moved about a sixth of it (steps on end, for a cloth at rest; see
#: :class:`PairList`).
LIST_ROOM = 1.0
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

    thickness [m]: the gap left between layers; friction: the Coulomb coefficient between them;
    backend: "numba" (the compiled kernels) or "numpy" (their twin).
    """

    name = "self-collision"

    def __init__(self, surface, thickness: float, friction: float = 0.0, backend: str = "numba"):
        if surface.dim != 3:
            raise ValueError("self-collision needs a 3D surface")
        self._kernels = _kernels(backend)  # numba, only for a scene that asks
        self.thickness, self.friction = float(thickness), float(friction)
        rows, cols = np.divmod(np.arange(surface.rows * surface.cols), surface.cols)
        self.place = np.column_stack([rows, cols]).astype(np.int64)       # each point's row and column
        self.triangles = triangles_of(surface.present)
        self.points = np.flatnonzero(surface.present.reshape(-1)).astype(np.int64)
        free = (surface.free & surface.present).reshape(-1)
        mass = np.broadcast_to(surface.mass, surface.present.shape).reshape(-1)
        self.inverse_mass = np.where(free, 1.0 / np.where(free, mass, 1.0), 0.0)
        self.mass = mass
        self._within = (1 + PROXIMITY) * self.thickness

    def start(self) -> "SelfContactMemory":
        """A run's memory of its contacts with itself, empty."""
        return SelfContactMemory(len(self.place), len(self.triangles))

    def _candidates(self, x0, x1, memory, room=0.0):
        """The pairs (point, triangle) whose boxes over the step come within the detection
        distance (:data:`PROXIMITY` beyond the thickness), and still would after any point has
        moved ``room / 2`` more."""
        return self._kernels.candidates(x0, x1, self.triangles, self.points, self._within + room,
                                        memory.low, memory.high)

    def _pairs_for(self, x0, x1, memory):
        """(pairs, their listed distances, how far each point has moved since) over the step
        from x0 to x1 (see :class:`PairList`), from the list the run keeps while it holds; a
        new one is made where the step ends when it no longer does."""
        listed = memory.listed
        if listed is None or not listed.holds(x0, x1, self._within, memory.moved):
            listed = memory.listed = self._listing(x1, memory)
            if not listed.holds(x0, x1, self._within, memory.moved):
                # a step that moved points too far apart to share a list with the next
                return self._unlisted(x0, x1, memory)
        return listed.pairs, listed.distance, memory.moved

    def _unlisted(self, x0, x1, memory):
        """The candidates of the step from x0 to x1 as :meth:`_pairs_for` gives them, all to be
        looked at."""
        pairs = self._candidates(x0, x1, memory)
        return pairs, np.zeros(len(pairs)), np.zeros(len(x0))

    def _listing(self, at: np.ndarray, memory) -> "PairList":
        """The pairs nearer than the detection distance and :data:`LIST_ROOM` thicknesses
        beyond it, with points at ``at``."""
        margin = self._within + LIST_ROOM * self.thickness
        pairs = self._candidates(at, at, memory, LIST_ROOM * self.thickness)
        distance = self._kernels.pair_distances(at, self.triangles, pairs)
        near = distance <= margin
        return PairList(pairs[near], distance[near], at, margin, self._kernels.movement)

    def _detect(self, x0, x1, memory, listed=None):
        """(pairs, kind, bary, normal, gap, start_gap) of every point and triangle that touch
        over the step (the gaps at its end and its start), among ``listed`` (pairs, distances,
        moves: see :meth:`_pairs_for`) if given, else among the candidates. The arrays are
        valid until the next call."""
        pairs, distance, moved = self._unlisted(x0, x1, memory) if listed is None else listed
        found = memory.found
        changed = found.changed(pairs, x0, x1)
        self._kernels.classify(x0, x1, self.triangles, pairs, distance, moved, self._within,
                               (1 + TOLERANCE) * self.thickness, self.place, changed, *found.each)
        count = self._kernels.compact(pairs, *found.each, *found.touching)
        return tuple(a[:count] for a in found.touching)

    def apply(self, start: np.ndarray, points: np.ndarray, velocities: np.ndarray, dt: float,
              memory: "SelfContactMemory", immovable: np.ndarray | None = None) -> None:
        """Resolve the surface's contacts with itself over a step of ``dt`` [s] from ``start``
        to ``points`` (both (n, 3)); ``points`` and ``velocities`` are changed in place.
        memory: the run's (:meth:`start`); immovable: bool (n,), points that must not be moved
        (placed by a fixed solid)."""
        weight = held = self.inverse_mass
        if immovable is not None and immovable.any():
            held = np.where(immovable, 0.0, weight)
        x0 = np.ascontiguousarray(start)
        x1, v = np.ascontiguousarray(points).copy(), np.ascontiguousarray(velocities).copy()
        touched, h = False, self.thickness
        for round_ in range(ROUNDS + 1):
            pairs, kind, bary, normal, gap, start_gap = self._detect(x0, x1, memory, self._pairs_for(x0, x1, memory))
            crossed = kind == self._kernels.CROSSED
            # aimed a tolerance beyond the thickness, so that stopping within it leaves the thickness
            target = np.where(crossed, CROSSED_GAP * h, np.minimum((1 + TOLERANCE) * h, start_gap + GROWTH * h))
            if not crossed.any() and (gap.size == 0 or np.max(target - gap) <= TOLERANCE * h):
                break
            if round_ == ROUNDS:
                break
            touched = True
            self._kernels.respond(x1, v, held, weight, self.triangles, pairs, bary, normal, target, h,
                                  self.friction, dt, SWEEPS, TOLERANCE * h, np.zeros(len(pairs)),
                                  np.zeros(len(pairs)))
        if crossed.any():
            self._impact_zones(x0, x1, v, held, pairs[crossed], dt, memory)
        if touched or crossed.any():
            points[...] = x1
            velocities[...] = v

    def _impact_zones(self, x0, x1, v, weight, crossing, dt, memory) -> None:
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
            pairs, kind, *_ = self._detect(x0, x1, memory)
            crossing = pairs[kind == self._kernels.CROSSED]


class SelfContactMemory:
    """What one run's self-collision keeps from step to step: the pairs listed near each other
    (a :class:`PairList`, or None), what the last detection found (:class:`Detections`), how far
    each point has moved since the list was made [m], and the triangles' boxes (scratch)."""

    def __init__(self, points: int, triangles: int):
        self.listed, self.found = None, Detections(points)
        self.moved = np.zeros(points)
        self.low, self.high = np.empty((triangles, 3)), np.empty((triangles, 3))


class Detections:
    """What the last detection found for each pair of its list, kept for the next: over the
    same list and from the same start, only the pairs with a point that has moved since are
    looked at again (the floor putting back what self-collision pushed into it moves a few).
    The arrays are kept too: new arrays of this size cost more to touch for the first time
    than the detection that fills them."""

    def __init__(self, points: int):
        self.pairs, self.start, self.end = None, np.empty((points, 3)), np.empty((points, 3))
        self._everywhere = np.ones(points, bool)
        self._grow(64)

    def _grow(self, size: int) -> None:
        def arrays():
            return [np.empty(size, np.int64), np.empty((size, 3)), np.empty((size, 3)), np.empty(size),
                    np.empty(size)]
        self._each, self._touching = arrays(), [np.empty((size, 2), np.int64)] + arrays()

    def changed(self, pairs: np.ndarray, x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        """The points (n,) to look at again, to detect over ``pairs`` from x0 to x1; the
        arrays are made ready for them."""
        again = pairs is self.pairs and np.array_equal(x0, self.start)
        changed = np.any(x1 != self.end, axis=1) if again else self._everywhere
        if len(pairs) > len(self._each[0]):            # a new list (the same one has its size)
            self._grow(2 * len(pairs))
        self.pairs, self.start[...], self.end[...] = pairs, x0, x1
        size = len(pairs)
        self.each = [a[:size] for a in self._each]
        self.touching = [a[:size] for a in self._touching]
        return changed


class PairList:
    """The pairs (point, triangle) whose distance was at most ``margin`` [m] with the points at
    ``at`` (n, 3), with those distances: what may touch over a step whose points have moved
    little since.

    Moving a point by e changes its distance to a triangle by e at most, moving the corners by
    e as much again; so if no point, at the step's start or at its end, is further than e
    from where it was (``at``, up to one shift of them all), a pair that was D apart ends at
    least D - 2 e apart, and can have crossed only if that is within how far they moved, 4 e
    at most. The pairs that may touch are those listed within a reach; the list holds while
    that reach stays within ``margin`` (every pair not listed was further). Each pair is
    judged by how far its own point and corners moved (see
    :func:`~sim3d.collision_kernels.classify`). ``movement``: the kernel that measures the moves."""

    def __init__(self, pairs: np.ndarray, distance: np.ndarray, at: np.ndarray, margin: float, movement):
        self.pairs, self.distance, self.at, self.margin = pairs, distance, at.copy(), margin
        self._movement = movement

    def holds(self, x0: np.ndarray, x1: np.ndarray, within: float, moved: np.ndarray) -> bool:
        """Whether the list holds for the step from x0 to x1, for pairs that come nearer than
        ``within`` [m] or cross; how far each point has moved since goes into ``moved`` (n,)."""
        e = self._movement(x0, x1, self.at, moved)
        return (max(within, 4.0 * e) + 2.0 * e) * (1 + 1e-9) <= self.margin


def _kernels(backend: str):
    """The kernels of ``backend``: compiled (numba is imported on the first call) or numpy."""
    if backend == "numpy":
        from . import collision_numpy
        return collision_numpy
    from . import collision_kernels
    return collision_kernels
