"""3D rigid solids for the obstacle protocol of :mod:`sim3d.core.obstacles`, vectorised over points.

Each solid answers ``query(points) -> (distance, closest, normal)`` for ``points`` (n, 3):
signed distance (negative inside), nearest point of its surface, outward unit normal there —
exactly, in closed form (no sampling, no iteration). Where the normal is undefined (the centre
of a sphere, the axis of a capsule) a fixed direction is chosen, so every answer is finite.
Each solid has a Coulomb ``friction`` coefficient, and a cheap ``contains(points)`` test that
:class:`~sim3d.core.constraints.Contacts` runs first, so that the full query is made only for
the few points that are inside. Each solid is also the typed object of its ``[[obstacles]]``
table: its fields are the table's keys (:data:`SOLIDS` lists the tables).
"""

from dataclasses import dataclass, field

import numpy as np

from .core.frontend import ObstacleKind
from .core.keys import REQUIRED, Key
from .core.obstacles import unit

__all__ = ["SOLIDS", "Box", "Capsule", "Cylinder", "Sphere", "perpendicular", "rotation"]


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


@dataclass(frozen=True, eq=False)
class Sphere:
    """A ball: center [m] (3,), radius [m]."""

    center: np.ndarray
    radius: float
    friction: float = 0.0
    name: str = field(default="sphere", init=False)
    shape = "sphere"

    def __post_init__(self):
        _array(self, "center")

    def contains(self, points):
        offset = points - self.center
        return np.einsum("ij,ij->i", offset, offset) < self.radius**2

    def query(self, points):
        return _around_points(points, np.broadcast_to(self.center, points.shape), self.radius)


@dataclass(frozen=True, eq=False)
class Capsule:
    """All points within ``radius`` [m] of the segment from ``start`` to ``end`` [m] (3,)."""

    start: np.ndarray
    end: np.ndarray
    radius: float
    friction: float = 0.0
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


_UP = np.array([0.0, 1.0, 0.0])


def _around_points(points, centres, radius, fallback=_UP):
    """Query of the union of balls of ``radius`` about each point's nearest ``centres`` point;
    a point exactly at its centre is pushed out along ``fallback``."""
    offset = points - centres
    normal = _unit(offset, fallback)
    distance = np.linalg.norm(offset, axis=-1) - radius
    return distance, centres + radius * normal, normal


@dataclass(frozen=True, eq=False)
class Box:
    """An oriented box: center [m] (3,), size [m] (3,) (full edge lengths along its own axes),
    angles [deg] (3,) rotating it about x, then y, then z (degrees, as in its table)."""

    center: np.ndarray
    size: np.ndarray
    angles: np.ndarray = (0.0, 0.0, 0.0)
    friction: float = 0.0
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


@dataclass(frozen=True, eq=False)
class Cylinder:
    """A solid round cylinder (a table top): center [m] (3,), axis (3,) (normalised), radius
    and height [m] (the height along the axis, centred on ``center``)."""

    center: np.ndarray
    radius: float
    height: float
    axis: np.ndarray = (0.0, 1.0, 0.0)
    friction: float = 0.0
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


_CENTRE = Key("center", "vector", "m", REQUIRED, "centre")
#: The 3D solids' ``[[obstacles]]`` tables (the half-plane's is shared with 2D).
SOLIDS = (
    ObstacleKind("sphere", (_CENTRE, Key("radius", "positive", "m", REQUIRED, "radius")), Sphere),
    ObstacleKind("box", (
        _CENTRE,
        Key("size", "positive vector", "m", REQUIRED, "edge lengths along the box's own axes"),
        Key("angles", "vector", "deg", [0.0, 0.0, 0.0], "rotation about x, then y, then z"),
    ), Box),
    ObstacleKind("cylinder", (
        _CENTRE,
        Key("radius", "positive", "m", REQUIRED, "radius"),
        Key("height", "positive", "m", REQUIRED, "length along the axis, centred on center"),
        Key("axis", "direction", "", [0.0, 1.0, 0.0], "direction of the axis (normalised)"),
    ), Cylinder),
    ObstacleKind("capsule", (
        Key("start", "vector", "m", REQUIRED, "one end of its axis segment"),
        Key("end", "vector", "m", REQUIRED, "the other end"),
        Key("radius", "positive", "m", REQUIRED, "radius about the segment"),
    ), Capsule),
)
