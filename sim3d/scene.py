"""Scene files: TOML in, a validated :class:`Scene` out, with one-line errors that name the key.

A scene says everything a run needs as plain top-level keys (:data:`KEYS` lists them with
their units and defaults) plus ``[[obstacles]]`` tables. Unknown keys, wrong types and
impossible values are a :class:`~sim3d.errors.SceneError` naming the file and the key.
"""

import dataclasses
import difflib
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import SceneError
from .integrators import INTEGRATORS
from .shapes2d import cross, shape_vertices

__all__ = ["KEYS", "OBSTACLE_SHAPES", "RIGID_SHAPES", "Scene", "did_you_mean", "load_scene", "obstacle_keys",
           "parse_scene", "parse_value", "scene_names"]

#: key: (unit, default as documented, meaning). The scene-file contract; the README mirrors it.
KEYS = {
    "name": ("", "file name", "short name of the scene"),
    "description": ("", '""', "one or two sentences: what the scene shows"),
    "dim": ("", "2", "2 or 3: dimension of the space"),
    "rows": ("", "required", "points per column of M[i, j] (i = 0 .. rows-1), at least 2"),
    "cols": ("", "required", "points per row of M[i, j] (j = 0 .. cols-1), at least 2"),
    "spacing": ("m", "1.0", "grid spacing r between neighbouring points"),
    "mass": ("kg", "1.0", "mass of each point: a number, or a rows x cols array"),
    "km": ("N/m", "1.0", "stiffness of every Hooke spring (8 neighbours)"),
    "kc": ("N m/rad^2", "0.0", "stiffness of every angular (curvature and torsion) spring; 0 = off"),
    "damping": ("kg/s", "0.0", "coefficient c of the damping force -c v on every point; 0 = off"),
    "gravity": ("m/s^2", "[0, -9.81] (3D: [0, -9.81, 0])", "acceleration of gravity g; force m g"),
    "fixed": ("", "[]", "points that never move, as [[i, j], ...]"),
    "absent": ("", "[]", "points that do not exist (non-rectangular surfaces), as [[i, j], ...]"),
    "dt": ("s", "0.01", "time step"),
    "duration": ("s", "10.0", "simulated time (rounded to a whole number of steps)"),
    "integrator": ("", '"semi-implicit-euler"', "time integrator: " + ", ".join(INTEGRATORS)),
    "sample_every": ("s", "0.05", "time between saved samples (rounded to a whole number of steps, at least one)"),
    "origin": ("m", "zeros", "position of M[0, 0]"),
    "row_dir": ("", "[0, -1] (3D: [0, -1, 0])", "unit vector from M[i, j] to M[i+1, j]"),
    "col_dir": ("", "[1, 0] (3D: [1, 0, 0])", "unit vector from M[i, j] to M[i, j+1]"),
    "wind": ("m/s", "zeros (off)", "wind velocity w; 3D only (a 2D surface has no normal to catch it)"),
    "wind_gust": ("", "0.0", "gusts, 0 to 1: w(t) = wind * (1 + wind_gust * sin(2 pi t / wind_period))"),
    "wind_period": ("s", "2.0", "period of the gusts"),
    "wind_drag": ("kg/m^3", "0.6", "k = rho C_d / 2 of the drag k u_n abs(u_n) A n (air, C_d = 1)"),
    "view": ("deg", "[20, -60]", "camera of 3D pictures: [elevation, azimuth]"),
    "obstacles": ("", "none", "[[obstacles]] tables: rigid solids (see below)"),
}

REQUIRED, OPTIONAL = None, "optional"

_HALF_PLANE = {
    "point": ("vector", "m", REQUIRED, "a point on its boundary (line in 2D, plane in 3D)"),
    "normal": ("direction", "", REQUIRED, "outward normal, pointing out of the solid (normalised)"),
}
_ROUND = {   # a disc in 2D, a ball in 3D
    "center": ("vector", "m", REQUIRED, "centre"),
    "radius": ("positive", "m", REQUIRED, "radius"),
}
#: Obstacle shapes of each dimension: {dim: {shape: {key: (kind, unit, default, meaning)}}}.
OBSTACLE_SHAPES = {
    2: {
        "half-plane": _HALF_PLANE,
        "circle": _ROUND,
        "segment": {
            "start": ("vector", "m", REQUIRED, "one end"),
            "end": ("vector", "m", REQUIRED, "the other end"),
            "radius": ("nonnegative", "m", 0.0, "thickness: the points within radius of the segment (0: a thin wall)"),
        },
        "box": {
            "center": ("vector", "m", REQUIRED, "centre"),
            "size": ("positive vector", "m", REQUIRED, "width and height along the box's own axes"),
            "angle": ("number", "deg", 0.0, "rotation, counterclockwise"),
            "radius": ("nonnegative", "m", 0.0, "rounding of the corners (grows the box by it)"),
        },
        "poly": {
            "vertices": ("vertices", "m", REQUIRED, "3 or more [x, y] corners of a convex polygon, in order"),
            "radius": ("nonnegative", "m", 0.0, "rounding of the corners (grows the polygon by it)"),
        },
    },
    3: {
        "half-plane": _HALF_PLANE,
        "sphere": _ROUND,
        "box": {
            "center": ("vector", "m", REQUIRED, "centre"),
            "size": ("positive vector", "m", REQUIRED, "edge lengths along the box's own axes"),
            "angles": ("vector", "deg", [0.0, 0.0, 0.0], "rotation about x, then y, then z"),
        },
        "cylinder": {
            "center": ("vector", "m", REQUIRED, "centre"),
            "radius": ("positive", "m", REQUIRED, "radius"),
            "height": ("positive", "m", REQUIRED, "length along the axis, centred on center"),
            "axis": ("direction", "", [0.0, 1.0, 0.0], "direction of the axis (normalised)"),
        },
        "capsule": {
            "start": ("vector", "m", REQUIRED, "one end of its axis segment"),
            "end": ("vector", "m", REQUIRED, "the other end"),
            "radius": ("positive", "m", REQUIRED, "radius about the segment"),
        },
    },
}
#: Keys every obstacle may have.
OBSTACLE_COMMON_KEYS = {"friction": ("nonnegative", "", 0.0, "Coulomb friction coefficient (0: none)")}
#: The 2D shapes that are rigid bodies (pymunk shapes, built by :mod:`sim2d.rigid_scene`), and their body's keys.
RIGID_SHAPES = ("circle", "segment", "box", "poly")
BODY_KEYS = {
    "body": ("body", "", "static", "static (never moves), kinematic (moved by the scene at its velocity) "
                                   "or dynamic (moved by pymunk: gravity and the surface's push)"),
    "mass": ("positive", "kg", OPTIONAL, "mass of a dynamic body (required for one, refused for others)"),
    "velocity": ("vector", "m/s", [0.0, 0.0], "velocity of a kinematic body, or a dynamic body's at the start"),
    "angular_velocity": ("number", "deg/s", 0.0, "counterclockwise turning rate, likewise"),
    "pivot": ("vector", "m", OPTIONAL, "the point a kinematic body turns about (default: the shape's centre)"),
}
BODIES = ("static", "kinematic", "dynamic")


def obstacle_keys(dim: int, shape: str) -> dict:
    """Every key an obstacle table of ``shape`` may have in ``dim`` dimensions."""
    keys = {**OBSTACLE_SHAPES[dim][shape], **OBSTACLE_COMMON_KEYS}
    return {**keys, **BODY_KEYS} if dim == 2 and shape in RIGID_SHAPES else keys


@dataclass(frozen=True, eq=False)
class Scene:
    """A validated scene. Build one with :func:`load_scene` or :func:`parse_scene`."""

    name: str
    description: str
    dim: int
    rows: int
    cols: int
    spacing: float
    mass: float | np.ndarray
    km: float
    kc: float
    damping: float
    gravity: tuple[float, ...]
    fixed: tuple[tuple[int, int], ...]
    absent: tuple[tuple[int, int], ...]
    dt: float
    duration: float
    integrator: str
    sample_every: float
    origin: tuple[float, ...]
    row_dir: tuple[float, ...]
    col_dir: tuple[float, ...]
    wind: tuple[float, ...]
    wind_gust: float
    wind_period: float
    wind_drag: float
    view: tuple[float, float]
    obstacles: tuple[dict, ...]
    source: str = "<scene>"

    @property
    def step_count(self) -> int:
        """Number of time steps: ``duration / dt``, rounded."""
        return max(1, round(self.duration / self.dt))

    @property
    def sample_stride(self) -> int:
        """Steps between saved samples."""
        return max(1, round(self.sample_every / self.dt))

    def rigid_bodies(self) -> list[dict]:
        """The obstacle tables that are rigid bodies (2D pymunk shapes), in order."""
        return [o for o in self.obstacles if self.dim == 2 and o["shape"] in RIGID_SHAPES]

    def fixed_solids(self) -> list[dict]:
        """The obstacle tables of solids that never move (the half-plane, 3D solids), in order."""
        return [o for o in self.obstacles if not (self.dim == 2 and o["shape"] in RIGID_SHAPES)]

    def point_masks(self) -> tuple[np.ndarray, np.ndarray]:
        """(present, fixed): boolean (rows, cols) arrays of the points that exist and are fixed."""
        present = np.ones((self.rows, self.cols), bool)
        fixed = np.zeros((self.rows, self.cols), bool)
        present[tuple(np.array(self.absent, int).reshape(-1, 2).T)] = False
        fixed[tuple(np.array(self.fixed, int).reshape(-1, 2).T)] = True
        return present, fixed

    def to_dict(self) -> dict:
        """The scene as plain TOML-able values (what a scene file would say)."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "source"}
        data["mass"] = self.mass.tolist() if isinstance(self.mass, np.ndarray) else self.mass
        for key in ("gravity", "origin", "row_dir", "col_dir", "wind", "view"):
            data[key] = list(data[key])
        for key in ("fixed", "absent"):
            data[key] = [list(p) for p in data[key]]
        data["obstacles"] = [dict(o) for o in self.obstacles]
        return data

    def to_toml(self) -> str:
        """The scene as a TOML document that :func:`parse_scene` reads back to the same scene."""
        data = self.to_dict()
        obstacles = data.pop("obstacles")
        lines = [f"{key} = {_toml_value(value)}" for key, value in data.items()]
        for obstacle in obstacles:
            lines += ["", "[[obstacles]]"] + [f"{k} = {_toml_value(v)}" for k, v in obstacle.items()]
        return "\n".join(lines) + "\n"

    def replace(self, **changes) -> "Scene":
        """A copy with some values changed, validated like a scene file (errors say what changed)."""
        source = f"{self.source} (changed: {', '.join(changes)})" if changes else self.source
        scene = parse_scene({**self.to_dict(), **changes}, source)
        return dataclasses.replace(scene, source=self.source)


def _toml_value(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("nan" if math.isnan(value) else
                                                         ("inf" if value > 0 else "-inf"))
    return str(value)


def parse_value(text: str):
    """A ``--set`` value: any TOML value (``2``, ``[0, -1]``, ``"rk4"``), else a bare string."""
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        return text


class _Reader:
    """Reads and checks one key at a time, naming the source and key in every error."""

    def __init__(self, data: dict, source: str, where: str = ""):
        self.data, self.source, self.where = data, source, where

    def fail(self, key: str, problem: str):
        raise SceneError(f"{self.source}: {self.where}'{key}' {problem}")

    def get(self, key, default):
        return self.data.get(key, default)

    def text(self, key, default) -> str:
        value = self.get(key, default)
        if not isinstance(value, str):
            self.fail(key, f"must be a string, got {value!r}")
        return value

    def integer(self, key, default, minimum) -> int:
        value = self.get(key, default)
        if value is None:
            self.fail(key, "is required")
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"must be an integer, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(key, f"must be at least {minimum}, got {value}")
        return value

    def number(self, key, default, *, positive=False) -> float:
        return self._check_number(key, self.get(key, default), positive=positive)

    def _check_number(self, key, value, *, positive, what="") -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"{what}must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            self.fail(key, f"{what}must be finite, got {value}")
        if positive and value <= 0:
            self.fail(key, f"{what}must be positive, got {value:g}")
        if positive is False and value < 0:
            self.fail(key, f"{what}must not be negative, got {value:g}")
        return value

    def vector(self, key, default, dim) -> tuple[float, ...]:
        value = self.get(key, default)
        if not isinstance(value, list) or len(value) != dim:
            self.fail(key, f"must be a list of {dim} numbers (dim = {dim}), got {value!r}")
        for v in value:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                self.fail(key, f"must be a list of {dim} numbers, got {value!r}")
            if not math.isfinite(v):
                self.fail(key, f"must be finite, got {value!r}")
        return tuple(float(v) for v in value)

    def typed(self, key, kind, default, dim):
        """A value of one of the kinds used in :data:`OBSTACLE_SHAPES`, as plain TOML-able data."""
        if kind in ("positive", "nonnegative"):
            value = self.number(key, default, positive=kind == "positive")
            if value > MAX_LENGTH:
                self.fail(key, f"must be at most {MAX_LENGTH:g}, got {value:g}")
            return value
        if kind == "number":
            return self._check_number(key, self.get(key, default), positive=None)
        if kind == "body":
            value = self.text(key, default)
            if value not in BODIES:
                self.fail(key, f"must be one of {', '.join(BODIES)}, got {value!r}")
            return value
        if kind == "vertices":
            return self.vertices(key)
        value = list(self.vector(key, default, 3 if key == "angles" else dim))
        if kind != "direction" and key != "velocity" and max(map(abs, value)) > MAX_LENGTH:
            self.fail(key, f"must be at most {MAX_LENGTH:g} in size, got {value}")
        if kind == "direction" and math.hypot(*value) < 1e-9:
            self.fail(key, f"must not be zero (its length must be at least 1e-9), got {value}")
        if kind == "positive vector" and min(value) <= 0:
            self.fail(key, f"must be positive, got {value}")
        return value

    def vertices(self, key) -> list[list[float]]:
        """The corners of a convex polygon with an area, in either order."""
        value = self.get(key, None)
        if not isinstance(value, list) or any(not isinstance(p, list) or len(p) != 2 for p in value):
            self.fail(key, f"must be a list of [x, y] points, got {value!r}")
        if len(value) < 3:
            self.fail(key, f"must have at least 3 points (a polygon), got {len(value)}")
        points = np.array([self._point(key, p) for p in value])
        size = float(np.max(np.ptp(points, axis=0)))
        if size < MIN_SIZE:
            self.fail(key, f"spans less than {MIN_SIZE:g} m: it has no area")
        tolerance = 1e-12 * size * size
        if np.all(np.abs(cross(points - points[0], points - points[np.argmax(np.abs(points - points[0]).sum(1))]))
                  <= tolerance):
            self.fail(key, f"has no area: the points {value} are on one line")
        edges = np.roll(points, -1, axis=0) - points
        following = np.roll(edges, -1, axis=0)
        turns = cross(edges, following)                          # at each corner, in order
        winding = np.sum(np.arctan2(turns, np.einsum("ij,ij->i", edges, following))) / (2 * np.pi)
        area = 0.5 * float(np.sum(cross(points, np.roll(points, -1, axis=0))))
        if abs(abs(winding) - 1) > 1e-6 or np.any(turns * np.sign(area) < -tolerance) or abs(area) <= tolerance:
            self.fail(key, f"must be a convex polygon with its points in order round it, got {value}")
        return points.tolist()

    def _point(self, key, p) -> tuple[float, float]:
        if any(isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c) for c in p):
            self.fail(key, f"must be a list of [x, y] points of finite numbers, got {p!r}")
        if max(abs(p[0]), abs(p[1])) > MAX_LENGTH:
            self.fail(key, f"must have coordinates of at most {MAX_LENGTH:g}, got {p!r}")
        return float(p[0]), float(p[1])

    def unit_vector(self, key, default, dim) -> tuple[float, ...]:
        value = self.vector(key, default, dim)
        if abs(math.hypot(*value) - 1.0) > 1e-9:
            self.fail(key, f"must be a unit vector, got {list(value)} (length {math.hypot(*value):g})")
        return value

    def points(self, key, rows, cols) -> tuple[tuple[int, int], ...]:
        value = self.get(key, [])
        if not isinstance(value, list):
            self.fail(key, f"must be a list of [i, j] pairs, got {value!r}")
        points = []
        for p in value:
            if (not isinstance(p, list) or len(p) != 2
                    or any(isinstance(k, bool) or not isinstance(k, int) for k in p)):
                self.fail(key, f"must be a list of [i, j] integer pairs, got {p!r}")
            i, j = p
            if not (0 <= i < rows and 0 <= j < cols):
                self.fail(key, f"point {p} is outside the {rows} x {cols} grid "
                               f"(i in 0..{rows - 1}, j in 0..{cols - 1})")
            points.append((i, j))
        return tuple(points)

    def mass(self, rows, cols) -> float | np.ndarray:
        value = self.get("mass", 1.0)
        if not isinstance(value, list):
            return self.number("mass", 1.0, positive=True)
        if len(value) != rows or any(not isinstance(r, list) or len(r) != cols for r in value):
            self.fail("mass", f"must be a number or a {rows} x {cols} array of numbers")
        return np.array([[self._check_number("mass", m, positive=True, what=f"[{i}][{j}] ")
                          for j, m in enumerate(row)] for i, row in enumerate(value)])


def parse_scene(data: dict, source: str = "<scene>") -> Scene:
    """Validate a scene's values (as read from TOML) into a :class:`Scene`."""
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene must be a table of keys")
    for key in data:
        if key not in KEYS:
            raise SceneError(f"{source}: unknown key '{key}'{did_you_mean(key, KEYS)}")
    r = _Reader(data, source)
    dim = r.integer("dim", 2, None)
    if dim not in (2, 3):
        r.fail("dim", f"must be 2 or 3, got {dim}")
    rows, cols = r.integer("rows", None, 2), r.integer("cols", None, 2)
    down, right = [0.0] * dim, [0.0] * dim
    down[1], right[0] = -1.0, 1.0
    gravity_default = [0.0] * dim
    gravity_default[1] = -9.81
    scene = dict(
        name=r.text("name", Path(source).stem), description=r.text("description", ""),
        dim=dim, rows=rows, cols=cols,
        spacing=r.number("spacing", 1.0, positive=True), mass=r.mass(rows, cols),
        km=r.number("km", 1.0), kc=r.number("kc", 0.0), damping=r.number("damping", 0.0),
        gravity=r.vector("gravity", gravity_default, dim),
        fixed=r.points("fixed", rows, cols), absent=r.points("absent", rows, cols),
        dt=r.number("dt", 0.01, positive=True), duration=r.number("duration", 10.0, positive=True),
        integrator=r.text("integrator", "semi-implicit-euler"),
        sample_every=r.number("sample_every", 0.05, positive=True),
        origin=r.vector("origin", [0.0] * dim, dim),
        row_dir=r.unit_vector("row_dir", down, dim), col_dir=r.unit_vector("col_dir", right, dim),
        wind=r.vector("wind", [0.0] * dim, dim), wind_gust=r.number("wind_gust", 0.0),
        wind_period=r.number("wind_period", 2.0, positive=True), wind_drag=r.number("wind_drag", 0.6),
        view=r.vector("view", [20.0, -60.0], 2),
        obstacles=_obstacles(r, dim), source=source,
    )
    if dim == 2 and any(scene["wind"]):
        r.fail("wind", "needs dim = 3: a 2D surface has no normal for the wind to push on")
    if any(scene["wind"]) and scene["absent"]:
        r.fail("wind", "is not supported with absent points yet (the patches around a hole are not computed)")
    if scene["wind_gust"] > 1:
        r.fail("wind_gust", f"must be at most 1 (a relative amplitude; above 1 the wind reverses), got {scene['wind_gust']:g}")
    if scene["integrator"] not in INTEGRATORS:
        r.fail("integrator", f"must be one of {', '.join(INTEGRATORS)}, got {scene['integrator']!r}")
    if scene["dt"] > scene["duration"]:
        r.fail("dt", f"must not be longer than the duration, {scene['duration']:g} s, got {scene['dt']:g}")
    _check_size(r, scene)
    if abs(np.dot(scene["row_dir"], scene["col_dir"])) > 1 - 1e-9:
        r.fail("col_dir", f"must not be parallel to row_dir {list(scene['row_dir'])}")
    both = set(scene["fixed"]) & set(scene["absent"])
    if both:
        r.fail("absent", f"point {list(min(both))} is also fixed: a point cannot be both")
    if len(set(scene["absent"])) == rows * cols:
        r.fail("absent", "leaves no point of the surface")
    return Scene(**scene)


#: Limits that keep a typo from asking for a run of hours or gigabytes, or from overflowing.
MAX_STEPS, MAX_POINTS, MAX_SAVED_BYTES, MAX_LENGTH = 10**8, 10**6, 4 * 2**30, 1e9
#: ... and that keep a rigid body's numbers where pymunk's and the contact solve's arithmetic
#: hold: sizes [m], speeds [m/s or deg/s], masses [kg].
MIN_SIZE, MAX_SPEED, MIN_BODY_MASS, MAX_BODY_MASS = 1e-9, 1e6, 1e-9, 1e9


def _check_size(r: _Reader, scene: dict) -> None:
    steps = round(scene["duration"] / scene["dt"])
    if steps > MAX_STEPS:
        r.fail("dt", f"gives {steps:.3g} steps for the duration {scene['duration']:g} s: more than {MAX_STEPS:.0e}")
    points = scene["rows"] * scene["cols"]
    if points > MAX_POINTS:
        r.fail("rows", f"x cols = {points} points: more than {MAX_POINTS:.0e}")
    samples = steps // max(1, round(scene["sample_every"] / scene["dt"])) + 2
    saved = samples * points * scene["dim"] * 2 * 8
    if saved > MAX_SAVED_BYTES:
        r.fail("sample_every", f"keeps {samples} samples ({saved / 2**30:.1f} GiB of positions and velocities): "
                               "sample less often")


def did_you_mean(key: str, known) -> str:
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.7)
    return f" (did you mean '{close[0]}'?)" if close else f" (known keys: {', '.join(known)})"


def _obstacles(r: _Reader, dim: int) -> tuple[dict, ...]:
    tables = r.get("obstacles", [])
    if not isinstance(tables, list) or any(not isinstance(t, dict) for t in tables):
        r.fail("obstacles", "must be [[obstacles]] tables")
    obstacles = []
    for n, table in enumerate(tables):
        o = _Reader(table, r.source, f"obstacle {n + 1}: ")
        if "shape" not in table:
            o.fail("shape", "is required")
        shape = o.text("shape", None)
        shapes = OBSTACLE_SHAPES[dim]
        if shape not in shapes:
            other = [d for d in OBSTACLE_SHAPES if shape in OBSTACLE_SHAPES[d]]
            if other:
                o.fail("shape", f"{shape!r} is a {other[0]}D obstacle, not a {dim}D one ({dim}D shapes: {', '.join(shapes)})")
            o.fail("shape", f"must be one of {', '.join(shapes)}, got {shape!r}")
        keys = obstacle_keys(dim, shape)
        for key in table:
            if key != "shape" and key not in keys:
                o.fail(key, f"is not a key of a {dim}D {shape}{did_you_mean(key, keys)}")
        spec = {"shape": shape}
        for key, (kind, _, default, _) in keys.items():
            if default is REQUIRED and key not in table:
                o.fail(key, "is required")
            if default is OPTIONAL and key not in table:
                continue
            spec[key] = o.typed(key, kind, default, dim)
        if "body" in spec:
            _check_body(o, spec)
        if shape == "segment" and spec["radius"] == 0 and spec["start"] == spec["end"]:
            o.fail("end", "is the same point as 'start' and the radius is 0: the segment has no length and no area")
        obstacles.append(spec)
    return tuple(obstacles)


def _check_body(o: _Reader, spec: dict) -> None:
    """The keys of a rigid body that depend on its kind."""
    body = spec["body"]
    if body == "dynamic" and "mass" not in spec:
        o.fail("mass", "is required for a dynamic body (pymunk moves it by its mass)")
    if body != "dynamic" and "mass" in spec:
        o.fail("mass", f"is only for a dynamic body; this one is {body}")
    if "pivot" in spec and body != "kinematic":
        o.fail("pivot", f"is only for a kinematic body (a dynamic one turns about its centre of mass); this one is {body}")
    for key in ("velocity", "angular_velocity"):
        if body == "static" and np.any(spec[key]):
            o.fail(key, "needs body = \"kinematic\" or \"dynamic\": a static body does not move")
        if np.max(np.abs(spec[key])) > MAX_SPEED:
            o.fail(key, f"must be at most {MAX_SPEED:g} in size (m/s, deg/s), got {spec[key]}")
    if "mass" in spec and not MIN_BODY_MASS <= spec["mass"] <= MAX_BODY_MASS:
        o.fail("mass", f"must be between {MIN_BODY_MASS:g} and {MAX_BODY_MASS:g} kg, got {spec['mass']:g}")
    sizes = {"circle": ("radius", [spec.get("radius")]), "box": ("size", spec.get("size"))}.get(spec["shape"])
    if sizes and min(sizes[1]) < MIN_SIZE:
        o.fail(sizes[0], f"must be at least {MIN_SIZE:g} m: a smaller {spec['shape']} has no area")
    if body != "static":        # the fastest point of the body, turning about its pivot or centre
        vertices = shape_vertices(spec)
        centre = np.array(spec.get("pivot", vertices.mean(axis=0)))
        reach = float(np.max(np.linalg.norm(vertices - centre, axis=1))) + spec.get("radius", 0.0)
        tip = math.hypot(*spec["velocity"]) + math.radians(abs(spec["angular_velocity"])) * reach
        if tip > MAX_SPEED:
            o.fail("angular_velocity", f"turns its farthest point at {tip:.3g} m/s: more than {MAX_SPEED:g} m/s")


def scene_names(scene_dir: Path) -> list[str]:
    """Names of the scenes shipped in ``scene_dir``, sorted."""
    return sorted(p.stem for p in Path(scene_dir).glob("*.toml"))


def load_scene(scene: str | Path, scene_dir: Path | None = None) -> Scene:
    """A scene from a file path, or by name from ``scene_dir`` (the shipped scenes)."""
    path = Path(scene)
    if path.is_dir():
        raise SceneError(f"{path}: is a directory, not a scene file")
    if not path.is_file() and scene_dir is not None and path.suffix != ".toml":
        shipped = Path(scene_dir) / f"{scene}.toml"
        if not shipped.is_file():
            names = ", ".join(scene_names(scene_dir)) or "none"
            raise SceneError(f"{scene}: no such scene file or shipped scene (shipped: {names})")
        path = shipped
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise SceneError(f"{path}: cannot read scene file: {e.strerror}") from None
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a text (UTF-8) file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"{path}: malformed TOML: {e}") from None
    return parse_scene(data, str(path))
