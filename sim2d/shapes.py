"""The 2D rigid bodies' tables (circle, segment, box, poly) and their geometry, without pymunk.

A table describes a convex polygon of one, two or more vertices — a circle's centre, a
segment's ends, a box's or poly's corners — grown by a radius, on a body that is static,
kinematic or dynamic. Each is read into a typed object (:class:`CircleBody`,
:class:`SegmentBody`, :class:`BoxBody`, :class:`PolyBody`) whose fields are the table's keys;
the solver builds pymunk bodies from them (:mod:`sim2d.rigid_scene`), pictures draw their
outline (:mod:`sim2d.render2d`). :data:`BODIES` lists the tables; every check of a table's
values is here, before pymunk sees them, since Chipmunk aborts the whole process on some.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np

from sim3d.core.errors import shown
from sim3d.core.frontend import ObstacleKind
from sim3d.core.keys import FRICTION, OPTIONAL, REQUIRED, Key
from sim3d.core.scene import MAX_LENGTH

__all__ = ["BODIES", "BODY_KINDS", "BoxBody", "CircleBody", "PolyBody", "SegmentBody", "centroid", "cross",
           "outline", "read_vertices", "rotation"]

#: How a body moves: never, as the scene says, or as pymunk moves it.
BODY_KINDS = ("static", "kinematic", "dynamic")
#: Limits that keep a rigid body's numbers where pymunk's and the contact solve's arithmetic
#: hold: sizes [m], speeds [m/s or deg/s], masses [kg].
MIN_SIZE, MAX_SPEED, MIN_BODY_MASS, MAX_BODY_MASS = 1e-9, 1e6, 1e-9, 1e9


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The z component of the cross products of 2D vectors a and b, (..., 2) -> (...)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def rotation(angle: float) -> np.ndarray:
    """The 2 x 2 matrix turning vectors counterclockwise by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def centroid(vertices: np.ndarray) -> np.ndarray:
    """The centre of mass (2,) of a polygon's area, or the middle of a point or segment."""
    if len(vertices) < 3:
        return vertices.mean(axis=0)
    following = np.roll(vertices, -1, axis=0)
    twice_areas = cross(vertices, following)
    return ((vertices + following) * twice_areas[:, None]).sum(axis=0) / (3 * twice_areas.sum())


def outline(vertices: np.ndarray, radius: float, arc_points: int = 48) -> np.ndarray:
    """The boundary (m, 2) of the vertices' convex polygon grown by ``radius``, counterclockwise:
    the convex hull of a circle about every vertex (the vertices themselves if radius is 0)."""
    if radius > 0:
        angles = np.linspace(0, 2 * np.pi, arc_points, endpoint=False)
        circle = radius * np.column_stack([np.cos(angles), np.sin(angles)])
        vertices = (vertices[:, None, :] + circle[None]).reshape(-1, 2)
    return _convex_hull(vertices)


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain; a point or a segment comes back as itself."""
    points = np.unique(points, axis=0)
    if len(points) < 3:
        return points

    def half(sequence):
        chain = []
        for p in sequence:
            while len(chain) >= 2 and _turn(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        return chain[:-1]

    return np.array(half(points) + half(points[::-1]))


def _turn(a, b, c) -> float:
    """Twice the signed area of the triangle a, b, c: positive when it turns left."""
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


#: What every body table may say besides its shape; the typed tables' fields default to these.
_BODY_KEYS = (
    Key("body", "choice", "", "static", "`static` (never moves), `kinematic` (moved by the scene at its "
        "velocity, whatever the cloth does) or `dynamic` (moved by pymunk: gravity, and the cloth's push)",
        choices=BODY_KINDS),
    Key("mass", "positive", "kg", OPTIONAL, "the mass of a dynamic body: required for one, refused for the "
        "others; its moment of inertia is its shape's"),
    Key("velocity", "velocity", "m/s", [0.0, 0.0], "a kinematic body's velocity, or a dynamic body's at the start"),
    Key("angular_velocity", "number", "deg/s", 0.0, "its counterclockwise turning rate, likewise"),
    Key("pivot", "vector", "m", OPTIONAL, "the point a kinematic body turns about (a dynamic one turns about its "
        "centre of mass)"),
)
_BODY, _, _VELOCITY, _ANGULAR_VELOCITY, _ = _BODY_KEYS
_ROUNDING = Key("radius", "nonnegative", "m", 0.0, "rounding of the corners (grows the shape by it)")
_THIN = Key("radius", "nonnegative", "m", 0.0, "thickness: the points within radius of the segment (0: a thin wall)")
_ANGLE = Key("angle", "number", "deg", 0.0, "rotation, counterclockwise")


@dataclass(frozen=True, kw_only=True)
class _Body:
    """What every body table says besides its shape: its friction and how it moves.

    body: "static", "kinematic" or "dynamic"; mass [kg] (dynamic bodies only); velocity [m/s]
    and angular_velocity [deg/s, counterclockwise]: a kinematic body's, or a dynamic body's at
    the start; pivot [m]: the point a kinematic body turns about (default: its centre).
    """

    friction: float = FRICTION.default
    body: str = _BODY.default
    mass: float | None = None
    velocity: tuple[float, float] = tuple(_VELOCITY.default)
    angular_velocity: float = _ANGULAR_VELOCITY.default
    pivot: tuple[float, float] | None = None

    def shape_vertices(self) -> np.ndarray:
        """The core vertices (k, 2) [m] where the body starts, before its radius grows them."""
        raise NotImplementedError

    def outline(self) -> np.ndarray:
        """Its boundary (m, 2) where it starts, counterclockwise."""
        return outline(self.shape_vertices(), self.radius)


@dataclass(frozen=True, kw_only=True)
class CircleBody(_Body):
    """A disc: center [m], radius [m] (a pymunk Circle)."""

    center: tuple[float, float]
    radius: float
    shape = "circle"

    def shape_vertices(self):
        return np.array([self.center], float)


@dataclass(frozen=True, kw_only=True)
class SegmentBody(_Body):
    """The points within radius [m] of the segment start-end [m] (a pymunk Segment)."""

    start: tuple[float, float]
    end: tuple[float, float]
    radius: float = _THIN.default
    shape = "segment"

    def shape_vertices(self):
        return np.array([self.start, self.end], float)


@dataclass(frozen=True, kw_only=True)
class BoxBody(_Body):
    """A rectangle: center [m], size [m] (width, height), angle [deg], rounded by radius."""

    center: tuple[float, float]
    size: tuple[float, float]
    angle: float = _ANGLE.default
    radius: float = _ROUNDING.default
    shape = "box"

    def shape_vertices(self):
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * np.array(self.size) / 2
        return corners @ rotation(math.radians(self.angle)).T + self.center


@dataclass(frozen=True, kw_only=True)
class PolyBody(_Body):
    """A convex polygon: vertices [m], 3 or more, in order round it, rounded by radius."""

    vertices: tuple[tuple[float, float], ...]
    radius: float = _ROUNDING.default
    shape = "poly"

    def shape_vertices(self):
        return np.array(self.vertices, float)


def read_vertices(reader, key: Key, value) -> tuple[tuple[float, float], ...]:
    """The corners of a convex polygon with an area, in either order (the "vertices" key type)."""
    name = key.name
    if not isinstance(value, list) or any(not isinstance(p, list) or len(p) != 2 for p in value):
        reader.fail(name, f"must be a list of [x, y] points, got {shown(value)}")
    if len(value) < 3:
        reader.fail(name, f"must have at least 3 points (a polygon), got {len(value)}")
    for p in value:
        if any(isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c) for c in p):
            reader.fail(name, f"must be a list of [x, y] points of finite numbers, got {shown(p)}")
        if max(abs(p[0]), abs(p[1])) > MAX_LENGTH:
            reader.fail(name, f"must have coordinates of at most {MAX_LENGTH:g}, got {shown(p)}")
    points = np.array(value, float)
    size = float(np.max(np.ptp(points, axis=0)))
    if size < MIN_SIZE:
        reader.fail(name, f"spans less than {MIN_SIZE:g} m: it has no area")
    tolerance = 1e-12 * size * size
    if np.all(np.abs(cross(points - points[0], points - points[np.argmax(np.abs(points - points[0]).sum(1))]))
              <= tolerance):
        reader.fail(name, f"has no area: the points {value} are on one line")
    edges = np.roll(points, -1, axis=0) - points
    following = np.roll(edges, -1, axis=0)
    turns = cross(edges, following)                          # at each corner, in order
    winding = np.sum(np.arctan2(turns, np.einsum("ij,ij->i", edges, following))) / (2 * np.pi)
    area = 0.5 * float(np.sum(cross(points, np.roll(points, -1, axis=0))))
    if abs(abs(winding) - 1) > 1e-6 or np.any(turns * np.sign(area) < -tolerance) or abs(area) <= tolerance:
        reader.fail(name, f"must be a convex polygon with its points in order round it, got {value}")
    return tuple(tuple(p) for p in points.tolist())


def _check_body(reader, values: dict, make) -> None:
    """The keys of a body table that depend on its kind (static, kinematic, dynamic) and size."""
    body, shape = values["body"], make.shape
    if body == "dynamic" and "mass" not in values:
        reader.fail("mass", "is required for a dynamic body (pymunk moves it by its mass)")
    if body != "dynamic" and "mass" in values:
        reader.fail("mass", f"is only for a dynamic body; this one is {body}")
    if "pivot" in values and body != "kinematic":
        reader.fail("pivot", f"is only for a kinematic body (a dynamic one turns about its centre of mass); "
                             f"this one is {body}")
    for key in ("velocity", "angular_velocity"):
        if body == "static" and np.any(values[key]):
            reader.fail(key, "needs body = \"kinematic\" or \"dynamic\": a static body does not move")
        if np.max(np.abs(values[key])) > MAX_SPEED:
            reader.fail(key, f"must be at most {MAX_SPEED:g} in size (m/s, deg/s), got {_plain(values[key])}")
    if "mass" in values and not MIN_BODY_MASS <= values["mass"] <= MAX_BODY_MASS:
        reader.fail("mass", f"must be between {MIN_BODY_MASS:g} and {MAX_BODY_MASS:g} kg, got {values['mass']:g}")
    sizes = {"circle": ("radius", [values.get("radius")]), "box": ("size", values.get("size"))}.get(shape)
    if sizes and min(sizes[1]) < MIN_SIZE:
        reader.fail(sizes[0], f"must be at least {MIN_SIZE:g} m: a smaller {shape} has no area")
    if shape == "segment" and values["radius"] == 0 and values["start"] == values["end"]:
        reader.fail("end", "is the same point as 'start' and the radius is 0: the segment has no length and no area")
    if body != "static":        # the fastest point of the body, turning about its pivot or centre
        vertices = make(**values).shape_vertices()
        centre = np.array(values.get("pivot", vertices.mean(axis=0)))
        reach = float(np.max(np.linalg.norm(vertices - centre, axis=1))) + values.get("radius", 0.0)
        tip = math.hypot(*values["velocity"]) + math.radians(abs(values["angular_velocity"])) * reach
        if tip > MAX_SPEED:
            reader.fail("angular_velocity", f"turns its farthest point at {tip:.3g} m/s: more than {MAX_SPEED:g} m/s")


def describe_motion(table) -> str:
    """How a body moves, in a few words ("" for a static one)."""
    if table.body == "dynamic":
        return f"dynamic, {table.mass:g} kg"
    if table.body == "kinematic":
        motion = [f"v = [{', '.join(f'{v:g}' for v in table.velocity)}] m/s"] if any(table.velocity) else []
        motion += [f"{table.angular_velocity:g} deg/s"] if table.angular_velocity else []
        return "kinematic" + (f", {', '.join(motion)}" if motion else "")
    return ""


def _plain(value):
    return list(value) if isinstance(value, tuple) else value


def _kind(make, keys) -> ObstacleKind:
    return ObstacleKind(make.shape, keys + _BODY_KEYS, make, body=True, check=functools.partial(_check_body, make=make),
                        describe=describe_motion)


#: The 2D rigid bodies' ``[[obstacles]]`` tables (the half-plane's is shared with 3D).
BODIES = (
    _kind(CircleBody, (Key("center", "vector", "m", REQUIRED, "centre"),
                       Key("radius", "positive", "m", REQUIRED, "radius"))),
    _kind(SegmentBody, (Key("start", "vector", "m", REQUIRED, "one end"),
                        Key("end", "vector", "m", REQUIRED, "the other end"),
                        _THIN)),
    _kind(BoxBody, (Key("center", "vector", "m", REQUIRED, "centre"),
                    Key("size", "positive vector", "m", REQUIRED, "width and height along the box's own axes"),
                    _ANGLE, _ROUNDING)),
    _kind(PolyBody, (Key("vertices", "vertices", "m", REQUIRED, "3 or more [x, y] corners of a convex polygon, "
                                                                "in order"),
                     _ROUNDING)),
)
