"""pymunk shapes as obstacles of the shared contact constraint, in 2D (paper section 4.2).

Every pymunk ``Circle``, ``Segment`` and ``Poly`` is, geometrically, a convex polygon of one,
two or more vertices (a point, a segment, a polygon) grown by its radius. So one vectorised
signed distance serves all three, evaluated from the shape's geometry in its body's frame
(position and angle): many points at once, where pymunk's ``point_query`` answers one point
per call. pymunk stays the oracle, in the tests.

:class:`ShapeObstacle` adapts one shape to the obstacle protocols of :mod:`sim3d.core.obstacles`:
``bounds`` (a box around the shape over the step, to cull) and ``sweep`` (where a path over
the step first enters the shape, in the body's frame, so that a fast point is caught by a thin
wall and a moving paddle sweeps up the points in its way); on a kinematic or dynamic body
(:class:`MovingShapeObstacle`) ``velocity``, the body's surface velocity, and on a dynamic
one (:class:`CoupledShapeObstacle`) ``rigid_body``, which takes the reaction impulses.
:class:`PymunkWorld` holds one run's space, steps it
once a step of the surface, and records the bodies' poses: each run gets a world of its own
(:class:`~sim2d.rigid_scene.WorldRecipe`), so that two runs never share a moving body.
"""

import math

import numpy as np
import pymunk

from sim3d.core.errors import SceneError
from sim3d.core.obstacles import SKIN

from .shapes import CircleBody, PolyBody, SegmentBody, cross, rotation

__all__ = ["BODY_TYPE_NAMES", "CoupledShapeObstacle", "MovingShapeObstacle", "PymunkWorld", "ShapeObstacle",
           "shape_obstacle"]

#: A shape's skin (:data:`~sim3d.core.obstacles.SKIN`, left outside a shape even on a wall of
#: radius 0) is SKIN for shapes a metre across or more, less for smaller ones (down to a
#: thousandth of it, for a millimetre), never so much that it shows.

#: The largest turn [rad] of a body over which a point's motion relative to it is taken as
#: straight: in the body's frame a point's path is an arc, which the straight chord cuts
#: short (over 30 degrees, by 3.4 % of its radius: points beyond a paddle's tip were taken
#: for hits). A step that turns the body further is cut into pieces of at most this turn;
#: over one degree the chord strays 4e-5 of the radius from the arc.
MAX_TURN = math.radians(1.0)

#: The scene files' name of each type of pymunk body.
BODY_TYPE_NAMES = {pymunk.Body.STATIC: "static", pymunk.Body.KINEMATIC: "kinematic", pymunk.Body.DYNAMIC: "dynamic"}


def _perpendicular(a):
    """``a`` turned by +90 degrees, (..., 2)."""
    return np.stack([-a[..., 1], a[..., 0]], axis=-1)


def local_vertices(shape) -> np.ndarray:
    """The vertices (k, 2) of ``shape`` in its body's frame, counterclockwise: k = 1 for a
    circle (its centre), 2 for a segment, 3 or more for a polygon."""
    if isinstance(shape, pymunk.Circle):
        return np.array([tuple(shape.offset)], float)
    if isinstance(shape, pymunk.Segment):
        return np.array([tuple(shape.a), tuple(shape.b)], float)
    if isinstance(shape, pymunk.Poly):
        vertices = np.array([tuple(v) for v in shape.get_vertices()], float)
        area = 0.5 * np.sum(cross(vertices, np.roll(vertices, -1, axis=0)))
        return vertices if area >= 0 else vertices[::-1]
    raise SceneError(f"pymunk shape {type(shape).__name__} is not supported: use Circle, Segment or Poly")


def shape_kind(shape) -> str:
    """"circle", "segment" or "poly" ("shape" for a kind that :func:`local_vertices` refuses)."""
    return {pymunk.Circle: "circle", pymunk.Segment: "segment", pymunk.Poly: "poly"}.get(type(shape), "shape")


class _Geometry:
    """A convex polygon of k vertices grown by ``radius``, in its own (body) frame.

    Edges run from ``start[j]`` to ``end[j]``; a polygon's ``normals`` point out of it.
    """

    def __init__(self, vertices: np.ndarray, radius: float):
        self.vertices, self.radius = vertices, radius
        k = len(vertices)
        self.solid_core = k >= 3                 # a point or a segment has no inside of its own
        if k >= 3:
            self.start, self.end = vertices, np.roll(vertices, -1, axis=0)
        else:
            self.start, self.end = vertices[:1], vertices[-1:]
        edge = self.end - self.start
        self.edge_length2 = np.einsum("ij,ij->i", edge, edge)
        length = np.sqrt(self.edge_length2)
        self.normals = -_perpendicular(edge) / np.maximum(length, 1e-300)[:, None]   # outward for ccw
        self.center = vertices.mean(axis=0)
        self.extent = float(np.max(np.linalg.norm(vertices - self.center, axis=1))) + radius

    def query(self, q: np.ndarray):
        """Signed distance (n,), closest surface point (n, 2) and outward normal (n, 2) of
        points q (n, 2), in this frame."""
        n = len(q)
        w = q[:, None, :] - self.start[None]                          # (n, k, 2)
        edge = self.end - self.start
        u = np.clip(np.einsum("nkd,kd->nk", w, edge) / np.maximum(self.edge_length2, 1e-300), 0.0, 1.0)
        nearest = self.start[None] + u[..., None] * edge[None]
        offset = q[:, None, :] - nearest
        distance2 = np.einsum("nkd,nkd->nk", offset, offset)
        j = np.argmin(distance2, axis=1)
        rows = np.arange(n)
        distance = np.sqrt(distance2[rows, j])
        closest = nearest[rows, j]
        fallback = self.normals[j] if self.solid_core or np.any(self.edge_length2) else np.array([0.0, 1.0])
        normal = np.where(distance[:, None] > 0, offset[rows, j] / np.maximum(distance, 1e-300)[:, None], fallback)
        if self.solid_core:
            plane = np.einsum("nkd,kd->nk", w, self.normals)
            inside = np.all(plane < 0, axis=1)
            if inside.any():
                deepest = np.argmax(plane[inside], axis=1)
                depth = plane[inside][np.arange(deepest.size), deepest]
                distance[inside] = depth
                normal[inside] = self.normals[deepest]
                closest[inside] = q[inside] - depth[:, None] * self.normals[deepest]
        return distance - self.radius, closest + self.radius * normal, normal

    def first_entry(self, s: np.ndarray, e: np.ndarray, skin: float = 0.0, settled: bool = False,
                    ends: bool = True):
        """Where the paths s -> e (m, 2) first enter the grown polygon from outside: the path
        fraction t (m,) (inf: no entry) and the outward normal there (m, 2).

        A straight part of the boundary is met by a path that moves towards it and ends less
        than ``skin`` above it (a point resting there is left at ``skin``), from a start at
        most ``skin / 2`` behind it (on a wall of radius 0, a point that starts exactly on it,
        to round-off, has no side, and its motion decides); if ``settled``, by a path from at
        least ``skin / 2`` in front of it to behind it. A path that does not end the step
        (``ends`` false: a piece of a body's turn) meets it only by crossing the line."""
        d = e - s
        best = np.full(len(s), np.inf)
        normal = np.zeros_like(s)
        for a, b, n in self._walls():
            before, after = (s - a) @ n, (e - a) @ n            # heights above the wall's line
            if settled:     # a start already put at the skin: only a crossing of the line itself counts
                crossing = (before >= 0.5 * skin) & (after < 0)
            else:
                crossing = (before >= -0.5 * skin) & (after < (skin if ends else 0.0)) & (after < before)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.clip(np.maximum(before, 0.0) / (before - after), 0.0, 1.0)
            f = b - a
            u = ((s + t[:, None] * d - a) @ f) / (f @ f)
            entering = crossing & (u >= 0) & (u <= 1) & (t < best)
            best[entering], normal[entering] = t[entering], n
        if self.radius > 0:
            for c in self.vertices:
                offset = s - c
                a2, b2 = np.einsum("ij,ij->i", d, d), np.einsum("ij,ij->i", d, offset)
                c2 = np.einsum("ij,ij->i", offset, offset) - self.radius ** 2
                discriminant = b2 * b2 - a2 * c2
                with np.errstate(divide="ignore", invalid="ignore"):
                    t = (-b2 - np.sqrt(np.maximum(discriminant, 0.0))) / a2
                entering = (c2 >= 0) & (discriminant >= 0) & (a2 > 0) & (t >= 0) & (t <= 1) & (t < best)
                best[entering] = t[entering]
                normal[entering] = (offset[entering] + t[entering, None] * d[entering]) / self.radius
        return best, normal

    def _walls(self):
        """The straight parts of the boundary: (start, end, outward normal) of each edge moved
        out by the radius (both sides of a segment)."""
        for a, b, n, length2 in zip(self.start, self.end, self.normals, self.edge_length2):
            if length2 == 0:
                continue
            yield a + self.radius * n, b + self.radius * n, n
            if not self.solid_core:
                yield a - self.radius * n, b - self.radius * n, -n


class _RigidBody2D:
    """A dynamic pymunk body as seen by the coupled contact solve: three degrees of freedom
    (velocity, angular velocity) about its centre of gravity."""

    def __init__(self, body: pymunk.Body):
        self.body = body

    @property
    def mass_matrix(self) -> np.ndarray:
        b = self.body
        return np.diag([b.mass, b.mass, b.moment])

    def generalized(self, points: np.ndarray, vectors: np.ndarray) -> np.ndarray:
        """Impulses ``vectors`` (k, 2) at ``points`` (k, 2) as (k, 3): linear, angular about the
        centre of gravity."""
        cog = np.array(tuple(self.body.local_to_world(self.body.center_of_gravity)))
        return np.column_stack([vectors, cross(points - cog, vectors)])

    def apply_impulse(self, impulse: np.ndarray) -> None:
        b = self.body
        b.velocity = (b.velocity[0] + impulse[0] / b.mass, b.velocity[1] + impulse[1] / b.mass)
        b.angular_velocity += impulse[2] / b.moment

    def displace(self, motion: np.ndarray) -> None:
        """Move the centre of gravity by motion[:2] and turn the body about it by motion[2]."""
        b = self.body
        cog = np.array(tuple(b.local_to_world(b.center_of_gravity))) + motion[:2]
        b.angle += float(motion[2])
        b.position = tuple(cog - rotation(b.angle) @ np.array(tuple(b.center_of_gravity)))


class ShapeObstacle:
    """One pymunk shape as an obstacle: signed distance, sweep, surface velocity, coupling.

    ``friction`` is the shape's own ``friction`` (pymunk's attribute), used between it and the
    surface. The pose is read from the body at the end of each step (:meth:`end_step`).
    """

    def __init__(self, shape, name: str):
        self.shape, self.body, self.name = shape, shape.body, name
        if shape.radius < 0:
            raise SceneError(f"{name}: the radius must not be negative, got {shape.radius:g}")
        if shape.friction < 0:
            raise SceneError(f"{name}: the friction must not be negative, got {shape.friction:g}")
        self.geometry = _Geometry(local_vertices(shape), float(shape.radius))
        if len(self.geometry.vertices) == 1 and shape.radius == 0 or (
                len(self.geometry.vertices) == 2 and shape.radius == 0 and not self.geometry.edge_length2.any()):
            raise SceneError(f"{name}: a shape of no size (radius 0 and no length) cannot be touched")
        self.friction = float(shape.friction)
        self.kind = BODY_TYPE_NAMES[self.body.body_type]
        self.skin = SKIN * min(max(self.geometry.extent, 1e-3), 1.0)
        self._kernel_record, self._record_fresh = None, False
        self.settle()

    def _pose(self):
        return np.array(tuple(self.body.position), float), rotation(self.body.angle)

    def _motion(self):
        """(centre of gravity (2,), angle): what pymunk moves on straight lines over a step."""
        b = self.body
        return np.array(tuple(b.local_to_world(b.center_of_gravity)), float), float(b.angle)

    def settle(self) -> None:
        """Take the body's pose now as both the start and the end of a step (at rest)."""
        self._start_box = None
        self.end_step()
        self.begin_step()
        self.end_step()

    def begin_step(self) -> None:
        """Remember the pose at the start of a step (for the swept test)."""
        self._start_pose, self._start_box, self._start_motion = self._end_pose, self._box, self._end_motion

    def end_step(self) -> None:
        """Read the pose at the end of a step, after pymunk moved the body."""
        self._end_pose, self._end_motion = self._pose(), self._motion()
        self._record_fresh = False
        self._box = self._box_at(*self._end_pose)
        if self._start_box is None:
            self._bounds = self._box
            return
        boxes = [self._start_box, self._box]
        turn = abs(self._end_motion[1] - self._start_motion[1])
        if turn > 0:         # the box of every piece's pose, grown by how far an arc strays from its chord
            pieces = self._pieces()
            reach = np.max(np.linalg.norm(self.geometry.vertices - np.array(tuple(self.body.center_of_gravity)),
                                          axis=1)) + self.geometry.radius
            stray = reach * (1.0 - math.cos(0.5 * turn / pieces))
            boxes = [(low - stray, high + stray) for low, high in
                     boxes + [self._box_at(*self._pose_at(k / pieces)) for k in range(1, pieces)]]
        self._bounds = (np.min([low for low, _ in boxes], axis=0), np.max([high for _, high in boxes], axis=0))

    def _box_at(self, position, rotation):
        """(low, high): the shape's bounding box at a pose, a skin beyond it."""
        corners = self.geometry.vertices @ rotation.T + position
        reach = self.geometry.radius + self.skin
        return corners.min(axis=0) - reach, corners.max(axis=0) + reach

    def _pieces(self) -> int:
        """Into how many pieces of at most :data:`MAX_TURN` this step's turn is cut."""
        return max(1, math.ceil(abs(self._end_motion[1] - self._start_motion[1]) / MAX_TURN - 1e-9))

    def _pose_at(self, fraction: float):
        """(position, rotation) of the body at ``fraction`` of the step, as pymunk moves it:
        its centre of gravity on a straight line, its angle at a steady rate."""
        (c0, a0), (c1, a1) = self._start_motion, self._end_motion
        turned = rotation(a0 + fraction * (a1 - a0))
        return c0 + fraction * (c1 - c0) - turned @ np.array(tuple(self.body.center_of_gravity)), turned

    def bounds(self):
        """(low, high) (2,): the shape's bounding box, over its poses at the start and the end of
        the step."""
        return self._bounds

    @staticmethod
    def sweep_together(obstacles, start: np.ndarray, end: np.ndarray, candidates: np.ndarray,
                       settled: bool = False) -> list:
        """The whole swept test of the contact constraint against each of ``obstacles`` (shapes),
        for the paths from ``start`` to ``end`` (n, 2) of the points ``candidates``, compiled and
        reading each point once (:func:`sim2d.shape_kernels.sweep`): a list of what each found."""
        from . import shape_kernels  # numba is imported only by the compiled backend
        return shape_kernels.sweep(start, end, candidates, [o._record() for o in obstacles], settled)

    @staticmethod
    def compiled_passes(obstacles, order):
        """The contact constraint's passes against ``obstacles`` (shapes, none on a free body)
        in the settling ``order``, compiled, for one run (a
        :class:`sim3d.core.compiled_contact.CompiledPasses` of :mod:`sim2d.shape_kernels`' kernels)."""
        from . import shape_kernels
        return shape_kernels.compiled_passes(obstacles, order)

    def _record(self):
        """This step's record of the shape for the compiled kernels (a :class:`sim2d.shape_kernels.ShapeRecord`);
        a static body's is made again only if someone moved it (a static body's pose is read each
        step with the others', and writing the record costs more than comparing)."""
        if not self._record_fresh and self.kind == "static" and self._kernel_record is not None:
            self._record_fresh = self._recorded_pose == (tuple(self.body.position), self.body.angle)
        if not self._record_fresh:
            self._recorded_pose = (tuple(self.body.position), self.body.angle)
            if self._kernel_record is None:
                from .shape_kernels import ShapeRecord
                self._kernel_record = ShapeRecord(self.geometry, self.skin, self.friction)
            pieces = self._pieces()
            poses = [self._start_pose] + [self._pose_at(k / pieces) for k in range(1, pieces)] + [self._end_pose]
            b = self.body
            motion = None if self.kind == "static" else (
                b.velocity, b.angular_velocity, b.local_to_world(b.center_of_gravity))
            self._kernel_record.update(poses, *self._bounds, motion)
            self._record_fresh = True
        return self._kernel_record

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Strictly inside (n,), querying only the points in its bounding box."""
        low, high = self._box
        near = np.all((points > low) & (points < high), axis=1)
        inside = np.zeros(len(points), bool)
        if near.any():
            inside[near] = self.query(points[near])[0] < 0
        return inside

    def query(self, points: np.ndarray):
        """Signed distance (n,), closest surface point (n, 2), outward normal (n, 2), now."""
        position, rotation = self._end_pose
        distance, closest, normal = self.geometry.query((points - position) @ rotation)
        return distance, closest @ rotation.T + position, normal @ rotation.T

    def sweep(self, start: np.ndarray, end: np.ndarray, settled: bool = False):
        """For paths from ``start`` (at the start of the step) to ``end`` (m, 2): which enter the
        shape during the step (m,); for those, where to put the point (h, 2), the outward
        normal at the entry (h, 2) and the fraction of the path where it entered (h,).

        The motion relative to the body is taken as straight in the body's frame. The point
        goes to its end position brought back, along that normal, onto the line that touches
        the shape at the entry: a point that crossed a thin wall lands on it, and one sliding
        along the shape keeps its tangential motion. On a convex shape that line is outside
        it; the point is left :data:`SKIN` further out. A start within half a skin of a wall
        of radius 0 is on neither side: its motion into the wall decides, unless ``settled``
        (a later pass, whose start another pass may have put there), when it is not caught."""
        (p0, r0), (p1, r1) = self._start_pose, self._end_pose
        s, e = (start - p0) @ r0, (end - p1) @ r1
        t, normal, entry = self._first_entry(start, end, s, e, settled)
        hit = np.isfinite(t)
        if hit.any():
            hit[hit] = self.geometry.query(s[hit])[0] >= 0    # a path that starts inside is pushed out
        e, t, normal, entry = e[hit], t[hit], normal[hit], entry[hit]
        depth = np.einsum("ij,ij->i", e - entry, normal)           # <= 0: how far past the tangent line
        placed = e - (depth - self.skin)[:, None] * normal
        return hit, placed @ r1.T + p1, normal @ r1.T, t

    def _first_entry(self, start, end, s, e, settled):
        """(path fraction (m,), outward normal (m, 2), entry point in the body's frame (m, 2))
        where the paths from ``start`` to ``end`` (the world's) first enter the shape, s and e
        being their ends in the body's frame; inf where they do not. Over each piece of the
        body's turn (:data:`MAX_TURN`) the path in the body's frame is taken as straight."""
        pieces = self._pieces()
        if pieces == 1:
            t, normal = self.geometry.first_entry(s, e, self.skin, settled)
            return t, normal, s + np.where(np.isfinite(t), t, 0.0)[:, None] * (e - s)
        when, normal, entry = np.full(len(s), np.inf), np.zeros_like(s), np.zeros_like(s)
        before = s
        for k in range(pieces):
            if k + 1 == pieces:
                after = e
            else:
                position, turned = self._pose_at((k + 1) / pieces)
                after = (start + (k + 1) / pieces * (end - start) - position) @ turned
            open_ = np.flatnonzero(~np.isfinite(when))
            t, n = self.geometry.first_entry(before[open_], after[open_], self.skin, settled, ends=k + 1 == pieces)
            met = np.isfinite(t)
            index, t = open_[met], t[met]
            when[index], normal[index] = (k + t) / pieces, n[met]
            entry[index] = before[index] + t[:, None] * (after[index] - before[index])
            before = after
        return when, normal, entry


class MovingShapeObstacle(ShapeObstacle):
    """A shape on a kinematic or dynamic body: it moves, and pushes the points in its way."""

    def velocity(self, points: np.ndarray) -> np.ndarray:
        """The body's velocity at ``points`` (k, 2) [m/s]: ``v + w x (p - centre of gravity)``."""
        b = self.body
        cog = np.array(tuple(b.local_to_world(b.center_of_gravity)))
        return np.array(tuple(b.velocity)) + b.angular_velocity * _perpendicular(points - cog)

    def carry(self, points: np.ndarray) -> np.ndarray:
        """Where points (k, 2) fixed to the body at the start of the step are at its end."""
        (p0, r0), (p1, r1) = self._start_pose, self._end_pose
        return (points - p0) @ r0 @ r1.T + p1


class CoupledShapeObstacle(MovingShapeObstacle):
    """A shape on a dynamic body, which takes the reaction of the contact impulses."""

    def __init__(self, shape, name: str):
        super().__init__(shape, name)
        self.rigid_body = _RigidBody2D(self.body)

    def refresh(self) -> None:
        """Read the body's pose again, as the end of this step's (the contact moved the body)."""
        self.end_step()


def shape_obstacle(shape, name: str) -> ShapeObstacle:
    """The obstacle of a pymunk shape, with the abilities its body's type gives it."""
    cls = {pymunk.Body.STATIC: ShapeObstacle, pymunk.Body.KINEMATIC: MovingShapeObstacle}.get(
        shape.body.body_type, CoupledShapeObstacle)
    return cls(shape, name)


class PymunkWorld:
    """A ``pymunk.Space`` whose shapes are the obstacles of a 2D surface, for one run.

    ``advance(dt)`` steps the space (only if a body in it moves), so pymunk moves kinematic
    and dynamic bodies, with its own gravity and its own collisions between them; the
    surface's contact then pushes back on dynamic bodies through impulses.
    ``tables``: the ``[[obstacles]]`` tables of the first shapes, which came from a scene file;
    the others (a user's) are described from their geometry. ``shapes``: the order of the
    obstacles (default: ``space.shapes``).
    """

    def __init__(self, space: pymunk.Space, tables=None, shapes=None):
        self.space = space
        shapes = list(space.shapes if shapes is None else shapes)
        self._tables = list(tables or [])
        counts = {}
        self.obstacles = []
        for shape in shapes:
            kind = shape_kind(shape)
            counts[kind] = counts.get(kind, 0) + 1
            self.obstacles.append(shape_obstacle(shape, f"{kind} {counts[kind]}"))
        bodies = {id(o.body): o.body for o in self.obstacles if o.kind != "static"}
        self._moving = list(bodies.values())
        self._dynamic = [b for b in self._moving if b.body_type == pymunk.Body.DYNAMIC]
        self.driven = any(b.body_type == pymunk.Body.KINEMATIC for b in self._moving)
        self._initial = [(b, tuple(b.velocity), b.angular_velocity) for b in self._dynamic]
        self._tables += [describe_shape(o) for o in self.obstacles[len(self._tables):]]

    def advance(self, dt: float) -> None:
        if not self._moving:           # nothing moves: every pose stays what settle() made it
            return
        for obstacle in self.obstacles:
            obstacle.begin_step()
        self.space.step(dt)
        for obstacle in self.obstacles:
            obstacle.end_step()

    def energy(self) -> float:
        if not self._dynamic:               # (asked after every step of the live window's run)
            return 0.0
        gx, gy = self.space.gravity
        total = 0.0
        for b in self._dynamic:
            cx, cy = b.local_to_world(b.center_of_gravity)
            total += 0.5 * b.mass * b.velocity.dot(b.velocity) + 0.5 * b.moment * b.angular_velocity ** 2
            total -= b.mass * (gx * cx + gy * cy)
        return total

    def energy_scale(self, size: float) -> float:
        g = float(np.linalg.norm(tuple(self.space.gravity)))
        return sum(b.mass * g * size + 0.5 * b.mass * float(np.dot(v, v)) + 0.5 * b.moment * w * w
                   for b, v, w in self._initial)

    def poses(self) -> np.ndarray:
        return np.array([(*o.body.position, o.body.angle) for o in self.obstacles], float).reshape(-1, 3)

    def tables(self) -> list:
        return list(self._tables)


def describe_shape(obstacle: ShapeObstacle):
    """The ``[[obstacles]]`` table of a shape where it is now, moving as it is now (for a
    user's space, described before the run)."""
    position, rotation = obstacle._end_pose
    world = obstacle.geometry.vertices @ rotation.T + position
    body = obstacle.body
    moves = {"friction": obstacle.friction, "body": obstacle.kind, "radius": obstacle.geometry.radius}
    if obstacle.kind != "static":
        moves.update(velocity=tuple(body.velocity), angular_velocity=math.degrees(body.angular_velocity))
    if obstacle.kind == "kinematic":
        moves["pivot"] = tuple(body.position)
    if obstacle.kind == "dynamic":
        moves["mass"] = float(body.mass)
    points = [tuple(p) for p in world.tolist()]
    if isinstance(obstacle.shape, pymunk.Circle):
        return CircleBody(center=points[0], **moves)
    if isinstance(obstacle.shape, pymunk.Segment):
        return SegmentBody(start=points[0], end=points[1], **moves)
    return PolyBody(vertices=tuple(points), **moves)
