"""Constraints as forces (paper section 4): fixed points and contact with rigid obstacles.

- Fixed points (4.1): the constraint force at a fixed point is minus the resultant of all
  other forces, so its acceleration is exactly zero and it never moves. Applied by
  multiplying the resultant by :func:`inverse_mass`, which is zero there.
- Contact (4.2): a point found inside a solid at the end of a step is brought back to the
  solid's surface and its velocity into the solid, relative to the solid's own surface
  velocity, is removed: the impulse of the force that stops it there within the step.
  Coulomb friction with coefficient ``mu`` then takes up to ``mu`` times that impulse off the
  tangential relative velocity: a point sticks when that is enough, else it slides, slowed.
  The position moves with the velocity the impulse leaves, ``x += (v_t' - v_t) dt``, so a
  sticking point does not creep. Relative velocity is only ever removed, so contact with a
  resting solid never injects kinetic energy.

Obstacles speak the protocols of :mod:`sim3d.core.obstacles`, in any dimension. What the
optional ones add:

- :class:`~sim3d.core.obstacles.SweptObstacle`: where a point's path over the step first
  enters the solid, so that a point that would cross a thin wall within one step is caught at
  the wall, not let through; and a skin outside the surface where points are left, so that the
  next test finds them unambiguously outside (and a point between two solids is settled in one
  pass);
- :class:`~sim3d.core.obstacles.MovingObstacle`: the solid's surface velocity (a moving paddle
  pushes the cloth); moving solids go first in later passes, so that the fixed ones have the
  last word;
- :class:`~sim3d.core.obstacles.CoupledObstacle`: a body that takes the reaction of the contact
  impulses (two-way coupling). The normal impulses on all the points touching it are solved
  together with its mass (:func:`_coupled_normal_impulses`), so a light ball is not flung back
  by a heavy net: the collision is perfectly inelastic, and what the points gain the body
  loses, exactly.

The constraint itself holds nothing that changes: what a run remembers from one step to the
next (where the points were, for the swept tests) is its :class:`ContactState`, kept in the
run's :class:`~sim3d.core.model.State` with the run's own moving bodies.
"""

from dataclasses import dataclass, field

import numpy as np

from .grid import planes
from .obstacles import CompiledObstacle, CompiledSweptObstacle, CoupledObstacle, MovingObstacle, SweptObstacle
from .surface import Surface

__all__ = ["ContactState", "Contacts", "inverse_mass"]


def inverse_mass(surface: Surface) -> np.ndarray:
    """``1 / m`` at free points and 0 at fixed (and absent) points, shape (rows, cols): the
    fixed points' constraint force, as a factor of the resultant."""
    inverse = np.zeros_like(surface.mass)
    inverse[surface.free] = 1.0 / surface.mass[surface.free]
    return inverse


#: Passes of the contact constraint over points that one obstacle pushed into another.
MAX_PASSES = 16
#: Rounds of self-collision and the obstacles putting back what it pushed into them.
SELF_PASSES = 3
#: Re-solves of the coupled normal impulses as points join or leave the set in contact.
ACTIVE_SET_PASSES = 8
#: Passes moving a free body out of the points a fixed solid placed (see Contacts._hold_up).
HOLD_PASSES = 4


@dataclass(eq=False)
class ContactState:
    """The obstacles one run meets (the model's solids and the run's own moving bodies), with
    the abilities of each, and where the points were at the end of the last step.

    previous: (n, dim) positions at time ``previous_t`` [s], or None (no obstacle sweeps);
    compiled: which obstacles are swept in one compiled call (the numba backend's);
    together: the compiled passes against all of them, where they can all be taken so (they
    are of one kind, none is on a free body, and their front end's kernels take them), else None;
    self_contact: the run's self-collision memory (a
    :class:`~sim3d.self_collision.SelfContactMemory`), or None.
    """

    obstacles: list
    swept: list[bool]
    moving: list[bool]
    coupled: list[bool]
    settling_order: list[int]
    compiled: list[bool] = field(default_factory=list)
    together: object = None
    previous: np.ndarray | None = None
    previous_t: float = 0.0
    paths: bool = False
    self_contact: object = None

    def __post_init__(self):
        if not self.compiled:
            self.compiled = [False] * len(self.obstacles)

    @classmethod
    def start(cls, obstacles, x: np.ndarray, t: float = 0.0, paths: bool = False,
              compiled: bool = False) -> "ContactState":
        """The contact state of a run that starts at ``x`` at time ``t`` among ``obstacles``;
        ``paths``: whether the points' paths are needed even where no obstacle sweeps;
        ``compiled``: whether to sweep in one compiled call the obstacles that can."""
        obstacles = list(obstacles)
        moving = [isinstance(o, MovingObstacle) for o in obstacles]
        # later passes end with the solids that do not move: squeezed between a body and a
        # fixed wall, a point is left on the wall's side
        order = sorted(range(len(obstacles)), key=lambda number: not moving[number])
        state = cls(obstacles, [isinstance(o, SweptObstacle) for o in obstacles], moving,
                    [isinstance(o, CoupledObstacle) for o in obstacles], order,
                    [compiled and isinstance(o, CompiledSweptObstacle) for o in obstacles], paths=paths)
        kinds = {o.compiled_passes for o in obstacles if isinstance(o, CompiledObstacle)}
        if (compiled and obstacles and all(isinstance(o, CompiledObstacle) for o in obstacles)
                and not any(state.coupled) and len(kinds) == 1):
            state.together = kinds.pop()(obstacles, order)
        state.remember(x, t)
        return state

    def remember(self, x: np.ndarray, t: float) -> None:
        """Remember ``x`` as where the points are at time ``t`` (the start of the next step)."""
        if self.paths or any(self.swept):
            self.previous, self.previous_t = planes(x).copy().T, t


class Contacts:
    """Keeps every free point of a surface outside every obstacle.

    Each obstacle is asked first which points it ``contains``, and a swept one only about the
    points whose path over the step meets its ``bounds``: a solid that the cloth barely
    touches costs little. With self-collision (:mod:`sim3d.self_collision`), the surface
    is then kept out of itself, last.
    """

    name = "contact"

    def __init__(self, surface: Surface, solids, self_collision=None, compiled: bool = False):
        """solids: the obstacles that never move; moving ones come with each run's world;
        self_collision: a :class:`~sim3d.self_collision.SelfCollision`, or None;
        compiled: whether obstacles that can are swept in one compiled call (the numba backend)."""
        self.solids = list(solids)
        self.compiled = compiled
        self.self_collision = self_collision
        self.free = surface.free.reshape(-1)
        self.free_points = np.flatnonzero(self.free)
        self.mass = surface.mass.reshape(-1)

    def start(self, x: np.ndarray, world=None) -> ContactState:
        """A run's contact state at its start, with the obstacles of its ``world`` (or None)."""
        contact = ContactState.start(self.solids + (list(world.obstacles) if world is not None else []), x,
                                     paths=self.self_collision is not None, compiled=self.compiled)
        if self.self_collision is not None:
            contact.self_contact = self.self_collision.start()
        return contact

    def apply(self, x: np.ndarray, v: np.ndarray, dt: float, t: float, contact: ContactState) -> bool:
        """Bring points inside an obstacle to its surface and stop their motion into it; returns
        whether the pass touched a point (an obstacle placed it, or self-collision moved it).

        x, v: positions and velocities (vector fields, (rows, cols, dim)), changed in place;
        dt: the step [s]; t: the time at its end [s], which tells whether the positions
        remembered in ``contact`` are this step's start (else they are taken as ``x - v dt``).
        In the first pass each point goes to the obstacle its motion met first. A point pushed
        out of one obstacle into (or, past a thin wall, through) another is handled by further
        passes over the points moved, up to :data:`MAX_PASSES`, each looking along the path
        from the step's start to where the last pass left the point: exact where solids meet
        at right angles (a floor and a wall), while in a narrow wedge each pass only shrinks
        what is left inside (by 0.66 a pass for a 33 degree wedge).
        """
        points, velocities = planes(x).T, planes(v).T      # (n, dim) views: writes go through
        start = self._start(points, velocities, dt, t, contact)
        placed_by = np.full(points.shape[0], -1)           # which obstacle last put each point
        if contact.together is not None and start is not None:
            contact.together(start, points, velocities, dt, self.free_points, MAX_PASSES, placed_by)
        else:
            moved = self._first_pass(points, velocities, start, dt, placed_by, contact)
            for _ in range(MAX_PASSES - 1):
                if moved.size == 0 or len(contact.obstacles) == 1:
                    break
                moved = self._settle(points, velocities, start, dt, placed_by, contact, moved)
        if any(contact.coupled):
            self._hold_up(points, velocities, placed_by, contact)
        touched = bool(placed_by.max(initial=-1) >= 0)
        if self.self_collision is not None:
            touched |= self._apart(points, velocities, start, dt, placed_by, contact)
        contact.remember(x, t)
        return touched

    def _settle(self, points, velocities, start, dt, placed_by, contact, moved) -> np.ndarray:
        """One more pass over the points ``moved``, each obstacle in the settling order looking
        along their paths as the last pass left them; returns the points it moved."""
        touched = []
        for number in contact.settling_order:
            others = moved[placed_by[moved] != number]     # what it put, it need not look at again
            index, closest, normal, _ = self._touching(contact, number, points, start, others, settled=True)
            if index.size:
                self._respond(contact, number, index, closest, normal, points, velocities, start, dt)
                placed_by[index] = number
                touched.append(index)
        return np.unique(np.concatenate(touched)) if touched else np.empty(0, int)

    def _apart(self, points, velocities, start, dt, placed_by, contact) -> bool:
        """Self-collision, after the obstacles. What a solid that never moves put in place stays
        there, and the layer on it yields; where self-collision pushed a point into a solid,
        the solid puts it back and self-collision runs again, that point now held. Returns
        whether it changed a point's position or velocity."""
        # placed_by is -1 where no obstacle placed a point: the last entry, False
        still = np.array([not m for m in contact.moving] + [False])
        touched = False
        for _ in range(SELF_PASSES):
            before, speeds = points.copy(), velocities.copy()
            self.self_collision.apply(start, points, velocities, dt, contact.self_contact, immovable=still[placed_by])
            moved = np.flatnonzero(np.any(points != before, axis=1))
            touched = touched or moved.size > 0 or not np.array_equal(velocities, speeds)
            if moved.size == 0 or not contact.obstacles or self._settle(
                    points, velocities, start, dt, placed_by, contact, moved).size == 0:
                break
        return touched

    def _hold_up(self, points, velocities, placed_by, contact) -> None:
        """Free bodies are held up by the points a solid that never moves put in place: a
        heavy body on a cloth on the floor rests on the cloth, not sinking through it to the
        floor. Such points do not yield (the solid has the last word), so each body is moved
        out of them, with the least motion for its mass, and its velocity into them is
        removed (perfectly inelastic: the floor takes the impulse, through the cloth). They
        count as moving with the solid that holds them, which never moves: a point sliding
        under the body does not kick it. A body of several shapes is moved shape by shape."""
        still = [number for number, moving in enumerate(contact.moving) if not moving]
        held = np.flatnonzero(np.isin(placed_by, still))
        if held.size == 0:
            return
        for number, obstacle in enumerate(contact.obstacles):
            if not contact.coupled[number]:
                continue
            body = obstacle.rigid_body
            for _ in range(HOLD_PASSES):        # a body that turns out of some points may turn into others
                distance, _, normal = obstacle.query(points[held])
                on = distance < 0.5 * obstacle.skin
                if not on.any():
                    break
                index, normal, gap = held[on], normal[on], distance[on] - obstacle.skin
                G = body.generalized(points[index], normal)
                # the points move as the solid that holds them, which never moves
                approach = -np.einsum("ij,ij->i", obstacle.velocity(points[index]), normal)
                body.apply_impulse(-G.T @ _clear_of(body, G, approach))
                body.displace(-np.linalg.solve(body.mass_matrix, G.T @ _clear_of(body, G, gap)))
                for other, coupled in zip(contact.obstacles, contact.coupled):
                    if coupled:
                        other.refresh()

    def _first_pass(self, points, velocities, start, dt, placed_by, contact) -> np.ndarray:
        """Every obstacle looks at every point's own motion over the step, and each point goes
        to the obstacle it met first along it; returns the points met (for the next passes,
        which look again at them, their paths now ending where this pass put them)."""
        found = [None] * len(contact.obstacles)
        together = {}                                      # the compiled ones, by how they sweep together
        for number, obstacle in enumerate(contact.obstacles):
            if start is not None and contact.compiled[number]:
                together.setdefault(obstacle.sweep_together, []).append(number)
        for sweep, numbers in together.items():
            for number, what in zip(numbers, sweep([contact.obstacles[k] for k in numbers], start, points,
                                                   self.free_points)):
                found[number] = what
        rest = [number for number, what in enumerate(found) if what is None]
        paths = None if start is None or not any(contact.swept[k] for k in rest) else (
            np.minimum(start.T, points.T), np.maximum(start.T, points.T))
        for number in rest:
            found[number] = self._touching(contact, number, points, start, None, paths=paths)
        met = [index for index, *_ in found if index.size]
        if not met:
            return np.empty(0, int)
        index = np.concatenate([f[0] for f in found])
        when = np.concatenate([f[3] for f in found])
        first = np.zeros(index.size, bool)
        order = np.lexsort((when, index))                   # by point, then by when it met the obstacle
        first[order[np.r_[True, index[order][1:] != index[order][:-1]]]] = True
        offset = 0
        for number, (mine, closest, normal, _) in enumerate(found):
            keep = first[offset:offset + mine.size]
            offset += mine.size
            if keep.any():
                self._respond(contact, number, mine[keep], closest[keep], normal[keep], points, velocities, start,
                              dt)
                placed_by[mine[keep]] = number
        return np.unique(index)

    def starting_inside(self, x: np.ndarray, obstacles) -> list[tuple[str, int]]:
        """(obstacle name, how many free points) for each of ``obstacles`` that points start inside."""
        points = planes(x).T
        counts = [(o.name, self._inside(o, points, None).size) for o in obstacles]
        return [(name, n) for name, n in counts if n]

    def _start(self, points, velocities, dt, t, contact):
        """Positions (n, dim) at the start of this step, for the swept tests (None if unused)."""
        if contact.previous is None:
            return None
        if abs(t - dt - contact.previous_t) <= 1e-9 * dt:
            return contact.previous
        return points - velocities * dt

    def _touching(self, contact, number, points, start, candidates, settled=False, paths=None):
        """(indices, surface points, outward normals, path fractions) of the points that end
        this step inside obstacle ``number`` (fraction 1) or whose path from ``start`` entered
        it (the fraction of the path where). ``candidates``: the points to look at (None: all).
        ``settled``: the starts are positions a pass already settled (see ``sweep``);
        ``paths``: the box (low, high), each (dim, n), of every point's path, if made already."""
        obstacle = contact.obstacles[number]
        if start is None or not contact.swept[number]:
            index = self._inside(obstacle, points, candidates)
            if index.size == 0:
                return index, None, None, np.empty(0)
            _, closest, normal = obstacle.query(points[index])
            return index, closest, normal, np.ones(index.size)
        if contact.compiled[number]:
            return obstacle.sweep_together([obstacle], start, points,
                                           self.free_points if candidates is None else candidates, settled)[0]
        skin = obstacle.skin
        index = self._near(obstacle, start, points, candidates, paths)
        if index.size == 0:
            return index, None, None, np.empty(0)
        hit, closest, normal, when = obstacle.sweep(start[index], points[index], settled=settled)
        rest = index[~hit]
        if rest.size:
            distance, pushed, pushed_normal = obstacle.query(points[rest])
            inside = distance < 0
            rest, pushed, pushed_normal = rest[inside], pushed[inside], pushed_normal[inside]
            closest = np.concatenate([closest, pushed + skin * pushed_normal])
            normal = np.concatenate([normal, pushed_normal])
            when = np.concatenate([when, np.ones(rest.size)])
        return np.concatenate([index[hit], rest]), closest, normal, when

    def _near(self, obstacle, start, points, candidates, paths) -> np.ndarray:
        """Indices of the free points (or of ``candidates``) whose path's box meets the
        obstacle's box over the step."""
        low, high = obstacle.bounds()
        if candidates is None:
            meets, (path_low, path_high) = self.free.copy(), paths
        else:
            meets = np.ones(candidates.size, bool)
            path_low = np.minimum(start[candidates], points[candidates]).T
            path_high = np.maximum(start[candidates], points[candidates]).T
        for k in range(len(low)):
            meets &= path_low[k] <= high[k]
            meets &= path_high[k] >= low[k]
        return np.flatnonzero(meets) if candidates is None else candidates[meets]

    def _inside(self, obstacle, points, candidates) -> np.ndarray:
        """Indices of the free points (or of ``candidates``) strictly inside ``obstacle``."""
        if candidates is None:
            return np.flatnonzero(obstacle.contains(points) & self.free)
        return candidates[obstacle.contains(points[candidates])]

    def _respond(self, contact, number, index, closest, normal, points, velocities, start, dt) -> None:
        """Place the points ``index`` on the surface and apply the contact impulses.

        A point that friction stops ends the step where it began it relative to the solid,
        along its surface (if ``start``, the positions at the step's start, is known): where
        a point fixed to a moving body at the start is at the end (``carry``), or its start
        on a solid that does not move. The position moving with the velocity friction took
        (``x += slip dt``) does that only where the step drifted the point at its end velocity
        (semi-implicit Euler), not at the half-step one (velocity Verlet), whose sticking
        points crept by ``a dt^2 / 2`` a step."""
        obstacle = contact.obstacles[number]
        surface_velocity = obstacle.velocity(closest) if contact.moving[number] else 0.0
        relative = velocities[index] - surface_velocity
        if not contact.coupled[number]:
            stopped = -np.minimum(np.einsum("ij,ij->i", relative, normal), 0.0)
            relative, slip, stuck = _contact_velocity(relative, normal, stopped, obstacle.friction)
            velocities[index] = relative + surface_velocity
        else:
            change, slip, stuck = _coupled_velocity_change(obstacle.rigid_body, closest, normal, relative,
                                                           self.mass[index], obstacle.friction)
            velocities[index] += change
        points[index] = closest + slip * dt
        if stuck is not None and start is not None and stuck.any():
            at, across = index[stuck], normal[stuck]
            drift = points[at] - (obstacle.carry(start[at]) if contact.moving[number] else start[at])
            points[at] -= drift - np.einsum("ij,ij->i", drift, across)[:, None] * across


def _contact_velocity(v: np.ndarray, n: np.ndarray, stopped: np.ndarray, friction: float):
    """Relative velocities (k, dim) after a normal velocity change ``stopped`` (k,) >= 0 on unit
    normals n (k, dim) and Coulomb friction of at most ``friction * stopped`` on the tangential
    part, the change of tangential velocity that friction made (the position moves with it),
    and which points it stopped (k,) (None without friction)."""
    normal_speed = np.einsum("ij,ij->i", v, n)
    v = v + stopped[:, None] * n
    if friction <= 0:
        return v, 0.0, None
    tangential = v - (normal_speed + stopped)[:, None] * n
    speed = np.linalg.norm(tangential, axis=1)
    keep = np.clip(1.0 - friction * stopped / np.maximum(speed, 1e-300), 0.0, 1.0)
    change = (keep - 1.0)[:, None] * tangential
    return v + change, change, (keep == 0.0) & (stopped > 0.0)


def _coupled_velocity_change(body, points, normals, relative, mass, friction):
    """The velocity changes (k, dim) of points touching a free rigid body, the part of them
    friction made (for the positions) and which points it stopped (k,) (None without
    friction), after the body has taken the opposite impulses.

    First the normal impulses (:func:`_coupled_normal_impulses`). Then friction: the impulses
    along each point's sliding, solved with the body's mass the same way, each at most
    ``friction`` times its point's normal impulse (:func:`_coupled_friction_impulses`): the
    impulses that take the most kinetic energy out within those limits, so they only ever
    take it out (clipping impulses each computed as if the body were immovable would not
    guarantee that: a light body could be flung by their sum).
    """
    lam = _coupled_normal_impulses(body, points, normals, relative, mass)
    impulse = lam[:, None] * normals
    reaction = -body.generalized(points, impulse).sum(axis=0)
    body.apply_impulse(reaction)
    slip, stuck = np.zeros_like(impulse), None
    if friction > 0 and lam.any():
        stuck = lam > 0                                 # touching, and not sliding (so far)
        turned = np.linalg.solve(body.mass_matrix, reaction)      # the body's change of velocity
        surface_change = np.column_stack([body.generalized(points, np.broadcast_to(axis, points.shape)) @ turned
                                          for axis in np.eye(points.shape[1])])
        after = relative + impulse / mass[:, None] - surface_change
        sliding = after - np.einsum("ij,ij->i", after, normals)[:, None] * normals
        speed = np.linalg.norm(sliding, axis=1)
        moving = speed > 1e-12 * max(float(speed.max()), 1e-300)
        if moving.any():
            direction = sliding[moving] / speed[moving, None]
            G = body.generalized(points[moving], direction)
            limit = friction * lam[moving]
            along = _coupled_friction_impulses(mass[moving], G, body.mass_matrix, speed[moving], limit)
            stuck[moving] &= np.abs(along) < limit * (1 - 1e-9)        # within its limit: its sliding stopped
            tangential = along[:, None] * direction
            body.apply_impulse(-body.generalized(points[moving], tangential).sum(axis=0))
            slip[moving] = tangential / mass[moving, None]
            impulse[moving] += tangential
    return impulse / mass[:, None], slip, stuck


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
    return _complementarity(w, lambda active: _woodbury_solve(mass[active], G[active], body.mass_matrix, -w[active]),
                            lambda lam: w + lam / mass + G @ (inverse_mass_matrix @ (G.T @ lam)))


def _complementarity(b, solve, after) -> np.ndarray:
    """``lam`` (k,) >= 0 with ``after(lam) = b + A lam >= 0`` and ``lam after(lam) = 0`` for a
    positive semi-definite A, on an active set: the rows with a negative rate are solved as
    equalities (``solve(active)``: lam on them), rows leave when their lam turns negative and
    join when their rate does, up to :data:`ACTIVE_SET_PASSES`."""
    active = b < 0
    lam = np.zeros_like(b)
    for _ in range(ACTIVE_SET_PASSES):
        lam[:] = 0.0
        if active.any():
            lam[active] = solve(active)
        leave, join = active & (lam < 0), ~active & (after(lam) < -1e-12 * np.abs(b).max())
        if not (leave.any() or join.any()):
            break
        active = (active & ~leave) | join
    return np.maximum(lam, 0.0)


def _coupled_friction_impulses(mass, G, mass_matrix, speed, limit) -> np.ndarray:
    """Friction impulses ``t`` (k,) [N s] along the sliding directions of points on a free rigid
    body, each within its own limit ``|t| <= limit`` (k,): those that take the most kinetic
    energy out, the minimum of the energy change ``f(t) = speed . t + t A t / 2`` over that
    box (``A`` as in :func:`_coupled_normal_impulses`, ``speed`` (k,) the sliding speeds).

    An active set: the points whose impulse would pass its limit are held at it, the others
    solved exactly (:func:`_woodbury_solve`), until none passes its limit and none held would
    rather come off it. A point's sliding is stopped if its limit allows, whatever the limits
    of the others. Should the passes run out, the better of the last pass clipped to the
    limits and the exact solution scaled down as one to them is taken: the latter has
    ``f <= 0`` (a convex f, 0 at both ends of the scaling), so kinetic energy is never added.
    """
    inverse_mass_matrix = np.linalg.inv(mass_matrix)

    def change(t):                                      # f(t) and its gradient A t + speed
        gradient = speed + t / mass + G @ (inverse_mass_matrix @ (G.T @ t))
        return float(speed @ t + 0.5 * t @ (gradient - speed)), gradient

    exact = _woodbury_solve(mass, G, mass_matrix, -speed)
    held = np.zeros(speed.size, bool)                   # at +-limit, the sign it passed the limit with
    t = exact
    for _ in range(ACTIVE_SET_PASSES):
        free = ~held
        t = np.where(held, np.sign(t) * limit, t)
        if free.any():
            pulled = G[free] @ (inverse_mass_matrix @ (G[held].T @ t[held]))     # the held ones' share
            t[free] = _woodbury_solve(mass[free], G[free], mass_matrix, -speed[free] - pulled)
        _, gradient = change(t)
        passing = free & (np.abs(t) > limit)
        leaving = held & (gradient * np.sign(t) > 0)    # would lower f by coming off its limit
        if not (passing.any() or leaving.any()):
            return t
        held = (held | passing) & ~leaving
    clipped = np.clip(t, -limit, limit)
    scale = min(1.0, float(np.min(limit / np.maximum(np.abs(exact), 1e-300))))
    return min((clipped, scale * exact), key=lambda candidate: change(candidate)[0])


def _clear_of(body, G, b) -> np.ndarray:
    """Impulses ``lam`` (k,) >= 0 on a free rigid body from points that do not yield, after
    which none of the rates (or gaps) ``b`` (k,) is negative: ``b + K lam >= 0``,
    ``lam (b + K lam) = 0``, with ``K = G B G^T`` (``G`` (k, dof): each point's direction in
    the body's coordinates, ``B`` its inverse mass matrix), by :func:`_complementarity`. K has
    the rank of the body's freedom at most, so each solve is by least squares (least norm);
    with more points than that the active set is a heuristic, and what it leaves is taken up
    by the next of :data:`HOLD_PASSES`. (Projected Gauss-Seidel, stopped when the rates held,
    spread the impulses unevenly enough to tip a box by a corner into the floor.)"""
    K = G @ np.linalg.solve(body.mass_matrix, G.T)
    return _complementarity(b, lambda active: np.linalg.lstsq(K[np.ix_(active, active)], -b[active], rcond=None)[0],
                            lambda lam: b + K @ lam)


def _woodbury_solve(mass, G, mass_matrix, b):
    """``(diag(1/mass) + G M^-1 G^T)^-1 b`` in O(k): with D = diag(mass),
    ``D b - D G (M + G^T D G)^-1 G^T D b``."""
    Db = mass * b
    small = mass_matrix + G.T @ (mass[:, None] * G)
    return Db - mass * (G @ np.linalg.lstsq(small, G.T @ Db, rcond=None)[0])
