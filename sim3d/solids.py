"""3D rigid solids for the obstacle protocol of :mod:`sim3d.core.obstacles`, vectorised over points.

Each solid answers ``query(points) -> (distance, closest, normal)`` for ``points`` (n, 3):
signed distance (negative inside), nearest point of its surface, outward unit normal there —
exactly, in closed form (no sampling, no iteration). Where the normal is undefined (the centre
of a sphere, the axis of a capsule) a fixed direction is chosen, so every answer is finite.
Each solid has a Coulomb ``friction`` coefficient, and a cheap ``contains(points)`` test that
:class:`~sim3d.core.constraints.Contacts` runs first, so that the full query is made only for
the few points that are inside. Each solid is also the typed object of its ``[[obstacles]]``
table: its fields are the table's keys (:data:`SOLIDS` lists the tables).

Each is a :class:`~sim3d.core.obstacles.SweptObstacle` too: ``sweep(start, end)`` finds where
each point's straight path over the step first enters it, in closed form (a quadratic for the
round ones, slabs for the box and the cylinder's caps), so that no point passes a thin plate,
a rod or a small ball unseen, however fast: it is stopped where it entered (see
:func:`_placed`). The half-plane needs no sweep: a path that crosses its surface ends inside.
"""

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .core.frontend import ObstacleKind
from .core.keys import FRICTION, REQUIRED, Key
from .core.obstacles import HALF_PLANE, SKIN, HalfPlane, unit

__all__ = ["HALF_SPACE", "SOLIDS", "Box", "Capsule", "Cylinder", "HalfSpace", "Sphere", "kernel_numbers",
           "perpendicular", "rotation"]

#: The solids' keys that have a default, which the typed tables' fields take.
_ANGLES = Key("angles", "vector", "deg", [0.0, 0.0, 0.0], "rotation about x, then y, then z")
_AXIS = Key("axis", "direction", "", [0.0, 1.0, 0.0], "direction of the axis (normalised)")


def _unit(vectors: np.ndarray, fallback) -> np.ndarray:
    """Rows of ``vectors`` normalised; rows of zero length become ``fallback``."""
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.where(length > 0, vectors / np.where(length > 0, length, 1.0), fallback)


def perpendicular(axis: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector ``axis``."""
    other = np.eye(3)[np.argmin(np.abs(axis))]
    p = np.cross(axis, other)
    return p / np.linalg.norm(p)


def rotation(angles) -> np.ndarray:
    """The rotation by ``angles = [ax, ay, az]`` [rad] about x, then y, then z (fixed axes)."""
    ax, ay, az = angles
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _array(self, *names):
    for name in names:
        object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=float))


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def _placed(start, end, t, normal, hit):
    """The sweep's answer for paths (m, 3) that enter a convex solid at fraction ``t`` of the
    path, where its outward normal is ``normal``: (hit, placed, normal, t) of the paths that
    ``hit`` it. A point is put at its end position brought back, along that normal, onto the
    plane that touches the solid at the entry, and :data:`SKIN` beyond: one that crossed a thin
    plate lands on the face it met, one that slides along a face keeps its tangential motion."""
    start, end, t, normal = start[hit], end[hit], t[hit], normal[hit]
    entry = start + t[:, None] * (end - start)
    depth = _dot(end - entry, normal)             # <= 0: how far past the touching plane
    return hit, end - (depth - SKIN)[:, None] * normal, normal, t


def _roots(f, d, radius):
    """For lines ``f + t d`` (offsets from a centre or an axis, (m, k)), the interval of t in
    which ``|f + t d| < radius``: (enter, leave), or (inf, -inf) where there is none. A line
    that starts on the circle or outside it and does not move in (``f . d >= 0``) never gets
    inside for t > 0: it has none, though it may touch."""
    a, b, c = _dot(d, d), _dot(f, d), _dot(f, f) - radius**2
    disc = b * b - a * c
    ok = (disc > 0) & (a > 0) & ~((c >= 0) & (b >= 0))
    root = np.sqrt(np.where(ok, disc, 0.0))
    safe = np.where(ok, a, 1.0)
    return np.where(ok, (-b - root) / safe, np.inf), np.where(ok, (-b + root) / safe, -np.inf)


def _slab(start, step, half):
    """For coordinates ``start + t step`` (m,), the interval of t inside ``(-half, half)``:
    (enter, leave); all t for a path parallel to the slab and inside it, none if outside or on
    its boundary."""
    moving = step != 0
    safe = np.where(moving, step, 1.0)
    t1, t2 = (-half - start) / safe, (half - start) / safe
    inside = np.abs(start) < half
    enter = np.where(moving, np.minimum(t1, t2), np.where(inside, -np.inf, np.inf))
    leave = np.where(moving, np.maximum(t1, t2), np.where(inside, np.inf, -np.inf))
    return enter, leave


def _entering(t, start_outside):
    """Which paths enter at fraction t: within the step, from a start outside."""
    return start_outside & (t >= 0.0) & (t <= 1.0)


def _compiled_passes(obstacles, order):
    """The contact passes of one run against 3D solids, compiled (:mod:`sim3d.solid_kernels`)."""
    from . import solid_kernels  # numba is imported only by the compiled backend
    return solid_kernels.compiled_passes(obstacles, order, kernel_numbers)


def kernel_numbers(solid) -> tuple[str, list]:
    """A solid's kind and its own numbers, as the kernels read them: a half-plane's point and
    normal; a sphere's centre and radius; a capsule's ends, radius and fallback normal; a box's
    centre, half size and axes (row by row); a cylinder's centre, axis, radius, half height and
    fallback radial direction."""
    if isinstance(solid, HalfPlane):
        return "half-plane", [*solid.point, *solid.normal]
    if isinstance(solid, Sphere):
        return "sphere", [*solid.center, solid.radius]
    if isinstance(solid, Capsule):
        axis = solid.end - solid.start
        fallback = perpendicular(axis / np.linalg.norm(axis)) if axis.any() else _UP
        return "capsule", [*solid.start, *solid.end, solid.radius, *fallback]
    if isinstance(solid, Box):
        return "box", [*solid.center, *(solid.size / 2), *solid.axes.reshape(-1)]
    return "cylinder", [*solid.center, *solid.axis, solid.radius, solid.height / 2, *perpendicular(solid.axis)]


class _Swept:
    """What every 3D solid's sweep shares: the skin it leaves, and the compiled passes."""

    skin = SKIN
    compiled_passes = staticmethod(_compiled_passes)


class HalfSpace(HalfPlane):
    """The half-plane of a 3D scene (:class:`~sim3d.core.obstacles.HalfPlane`), which the
    compiled passes take with the solids."""

    compiled_passes = staticmethod(_compiled_passes)


#: The half-plane's table in a 3D scene: the shared one, made a :class:`HalfSpace`.
HALF_SPACE = dataclasses.replace(HALF_PLANE, make=HalfSpace)


@dataclass(frozen=True, eq=False)
class Sphere(_Swept):
    """A ball: center [m] (3,), radius [m]."""

    center: np.ndarray
    radius: float
    friction: float = FRICTION.default
    name: str = field(default="sphere", init=False)
    shape = "sphere"

    def __post_init__(self):
        _array(self, "center")

    def contains(self, points):
        offset = points - self.center
        return np.einsum("ij,ij->i", offset, offset) < self.radius**2

    def query(self, points):
        return _around_points(points, np.broadcast_to(self.center, points.shape), self.radius)

    def bounds(self):
        """Its bounding box (low, high) [m]; it never moves."""
        return self.center - self.radius, self.center + self.radius

    def sweep(self, start, end, settled=False):
        """Where each path (m, 3) first enters the ball (see :func:`_placed`); ``settled``
        makes no difference to a solid that has thickness."""
        f = start - self.center
        t, _ = _roots(f, end - start, self.radius)
        hit = _entering(t, _dot(f, f) >= self.radius**2)
        t = np.where(hit, t, 0.0)
        normal = (start + t[:, None] * (end - start) - self.center) / self.radius
        return _placed(start, end, t, normal, hit)


@dataclass(frozen=True, eq=False)
class Capsule(_Swept):
    """All points within ``radius`` [m] of the segment from ``start`` to ``end`` [m] (3,)."""

    start: np.ndarray
    end: np.ndarray
    radius: float
    friction: float = FRICTION.default
    name: str = field(default="capsule", init=False)
    shape = "capsule"

    def __post_init__(self):
        _array(self, "start", "end")

    def _nearest_on_axis(self, points):
        axis = self.end - self.start
        length2 = float(axis @ axis)
        s = np.clip((points - self.start) @ axis / length2, 0.0, 1.0) if length2 > 0 else np.zeros(len(points))
        return self.start + s[:, None] * axis

    def contains(self, points):
        offset = points - self._nearest_on_axis(points)
        return np.einsum("ij,ij->i", offset, offset) < self.radius**2

    def query(self, points):
        axis = self.end - self.start
        fallback = perpendicular(axis / np.linalg.norm(axis)) if axis.any() else np.array([0.0, 1.0, 0.0])
        return _around_points(points, self._nearest_on_axis(points), self.radius, fallback)

    def bounds(self):
        """Its bounding box (low, high) [m]."""
        return np.minimum(self.start, self.end) - self.radius, np.maximum(self.start, self.end) + self.radius

    def sweep(self, start, end, settled=False):
        """Where each path first enters: the first of the side (a cylinder about the axis,
        between the ends) and the two end balls."""
        d = end - start
        axis = self.end - self.start
        length = float(np.linalg.norm(axis))
        times = [_roots(start - centre, d, self.radius)[0] for centre in (self.start, self.end)]
        if length > 0:
            u = axis / length
            f = start - self.start
            t, _ = _roots(f - np.outer(f @ u, u), d - np.outer(d @ u, u), self.radius)
            along = (f + np.where(np.isfinite(t), t, 0.0)[:, None] * d) @ u
            times.append(np.where((along >= 0) & (along <= length), t, np.inf))
        t = np.min(times, axis=0)
        offset = start - self._nearest_on_axis(start)
        hit = _entering(t, _dot(offset, offset) >= self.radius**2)
        t = np.where(hit, t, 0.0)
        entry = start + t[:, None] * d
        normal = _unit(entry - self._nearest_on_axis(entry), _UP)
        return _placed(start, end, t, normal, hit)


_UP = np.array([0.0, 1.0, 0.0])


def _around_points(points, centres, radius, fallback=_UP):
    """Query of the union of balls of ``radius`` about each point's nearest ``centres`` point;
    a point exactly at its centre is pushed out along ``fallback``."""
    offset = points - centres
    normal = _unit(offset, fallback)
    distance = np.linalg.norm(offset, axis=-1) - radius
    return distance, centres + radius * normal, normal


@dataclass(frozen=True, eq=False)
class Box(_Swept):
    """An oriented box: center [m] (3,), size [m] (3,) (full edge lengths along its own axes),
    angles [deg] (3,) rotating it about x, then y, then z (degrees, as in its table)."""

    center: np.ndarray
    size: np.ndarray
    angles: np.ndarray = tuple(_ANGLES.default)
    friction: float = FRICTION.default
    name: str = field(default="box", init=False)
    shape = "box"

    def __post_init__(self):
        _array(self, "center", "size", "angles")
        object.__setattr__(self, "axes", rotation(np.radians(self.angles)))   # columns: the box's axes

    def contains(self, points):
        return np.all(np.abs((points - self.center) @ self.axes) < self.size / 2, axis=1)

    def query(self, points):
        local = (points - self.center) @ self.axes
        half = self.size / 2
        excess = np.abs(local) - half
        outside = (excess > 0).any(axis=1)
        # outside: the nearest point is the clamped one
        clamped = np.clip(local, -half, half)
        out_offset = local - clamped
        out_distance = np.linalg.norm(out_offset, axis=1)
        # inside: the nearest face is the one of least penetration
        face = np.argmax(excess, axis=1)
        rows = np.arange(len(points))
        side = np.where(local[rows, face] < 0, -1.0, 1.0)
        in_closest = local.copy()
        in_closest[rows, face] = side * half[face]
        in_normal = np.zeros_like(local)
        in_normal[rows, face] = side
        distance = np.where(outside, out_distance, excess[rows, face])
        closest = np.where(outside[:, None], clamped, in_closest)
        normal = np.where(outside[:, None], out_offset / np.where(outside, out_distance, 1.0)[:, None], in_normal)
        return distance, self.center + closest @ self.axes.T, normal @ self.axes.T

    def bounds(self):
        """Its bounding box (low, high) [m]."""
        reach = np.abs(self.axes) @ (self.size / 2)
        return self.center - reach, self.center + reach

    def sweep(self, start, end, settled=False):
        """Slabs: a path is inside the box while it is inside all three at once; it enters at
        the last of their entries, through the face of that slab."""
        local = (start - self.center) @ self.axes
        step = (end - start) @ self.axes
        half = self.size / 2
        enter, leave = zip(*(_slab(local[:, k], step[:, k], half[k]) for k in range(3)))
        enter, leave = np.stack(enter, axis=1), np.stack(leave, axis=1)
        face = np.argmax(enter, axis=1)
        rows = np.arange(len(start))
        t = enter[rows, face]
        outside = np.any(np.abs(local) >= half, axis=1)
        hit = _entering(t, outside) & (t < leave.min(axis=1))
        normal = np.zeros_like(local)
        normal[rows, face] = -np.sign(step[rows, face])     # the face met is the one it moves against
        return _placed(start, end, np.where(hit, t, 0.0), normal @ self.axes.T, hit)


@dataclass(frozen=True, eq=False)
class Cylinder(_Swept):
    """A solid round cylinder (a table top): center [m] (3,), axis (3,) (normalised), radius
    and height [m] (the height along the axis, centred on ``center``)."""

    center: np.ndarray
    radius: float
    height: float
    axis: np.ndarray = tuple(_AXIS.default)
    friction: float = FRICTION.default
    name: str = field(default="cylinder", init=False)
    shape = "cylinder"

    def __post_init__(self):
        _array(self, "center")
        object.__setattr__(self, "axis", unit(self.axis))

    def contains(self, points):
        offset = points - self.center
        z = offset @ self.axis
        return (np.abs(z) < self.height / 2) & (np.einsum("ij,ij->i", offset, offset) - z * z < self.radius**2)

    def query(self, points):
        offset = points - self.center
        z = offset @ self.axis
        radial = offset - z[:, None] * self.axis
        r = np.linalg.norm(radial, axis=1)
        e_r = _unit(radial, perpendicular(self.axis))
        half = self.height / 2
        # in the (r, z) half-plane the cylinder is the rectangle [0, R] x [-h, h]
        dr, dz = r - self.radius, np.abs(z) - half
        outside = (dr > 0) | (dz > 0)
        rc, zc = np.minimum(r, self.radius), np.clip(z, -half, half)
        out_r, out_z = r - rc, z - zc
        out_distance = np.hypot(out_r, out_z)
        side = dr > dz                                   # inside: nearer the side than a cap
        sign_z = np.where(z < 0, -1.0, 1.0)
        in_distance = np.where(side, dr, dz)
        in_r = np.where(side, self.radius, r)
        in_z = np.where(side, z, sign_z * half)
        distance = np.where(outside, out_distance, in_distance)
        closest_r, closest_z = np.where(outside, rc, in_r), np.where(outside, zc, in_z)
        safe = np.where(outside, out_distance, 1.0)
        n_r = np.where(outside, out_r / safe, np.where(side, 1.0, 0.0))
        n_z = np.where(outside, out_z / safe, np.where(side, 0.0, sign_z))
        closest = self.center + closest_r[:, None] * e_r + closest_z[:, None] * self.axis
        normal = n_r[:, None] * e_r + n_z[:, None] * self.axis
        return distance, closest, normal

    def bounds(self):
        """Its bounding box (low, high) [m]."""
        reach = np.abs(self.axis) * self.height / 2 + self.radius * np.sqrt(np.maximum(0.0, 1 - self.axis**2))
        return self.center - reach, self.center + reach

    def sweep(self, start, end, settled=False):
        """Inside is inside the slab of the caps and the infinite cylinder at once: a path
        enters at the later of their entries, through a cap or the side."""
        f, d = start - self.center, end - start
        z, dz = f @ self.axis, d @ self.axis
        cap_enter, cap_leave = _slab(z, dz, self.height / 2)
        f_r, d_r = f - np.outer(z, self.axis), d - np.outer(dz, self.axis)
        side_enter, side_leave = _roots(f_r, d_r, self.radius)
        parallel = _dot(d_r, d_r) == 0                     # moving along the axis: inside or not, all along
        within = _dot(f_r, f_r) < self.radius**2
        side_enter = np.where(parallel, np.where(within, -np.inf, np.inf), side_enter)
        side_leave = np.where(parallel, np.where(within, np.inf, -np.inf), side_leave)
        through_cap = cap_enter >= side_enter
        t = np.where(through_cap, cap_enter, side_enter)
        outside = (np.abs(z) >= self.height / 2) | ~within
        hit = _entering(t, outside) & (t < np.minimum(cap_leave, side_leave))
        t = np.where(hit, t, 0.0)
        radial = _unit(f_r + t[:, None] * d_r, perpendicular(self.axis))
        normal = np.where(through_cap[:, None], -np.sign(dz)[:, None] * self.axis, radial)
        return _placed(start, end, t, normal, hit)


_CENTRE = Key("center", "vector", "m", REQUIRED, "centre")
#: The 3D solids' ``[[obstacles]]`` tables (the half-plane's is shared with 2D).
SOLIDS = (
    ObstacleKind("sphere", (_CENTRE, Key("radius", "positive", "m", REQUIRED, "radius")), Sphere),
    ObstacleKind("box", (
        _CENTRE,
        Key("size", "positive vector", "m", REQUIRED, "edge lengths along the box's own axes"),
        _ANGLES,
    ), Box),
    ObstacleKind("cylinder", (
        _CENTRE,
        Key("radius", "positive", "m", REQUIRED, "radius"),
        Key("height", "positive", "m", REQUIRED, "length along the axis, centred on center"),
        _AXIS,
    ), Cylinder),
    ObstacleKind("capsule", (
        Key("start", "vector", "m", REQUIRED, "one end of its axis segment"),
        Key("end", "vector", "m", REQUIRED, "the other end"),
        Key("radius", "positive", "m", REQUIRED, "radius about the segment"),
    ), Capsule),
)
