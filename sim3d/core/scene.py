"""Scene files: TOML in, a validated :class:`Scene` out, with one-line errors that name the key.

A scene says everything a run needs as plain top-level keys (:data:`~sim3d.core.keys.SCENE_KEYS`
lists them with their types, units and defaults) plus ``[[obstacles]]`` tables, each read into
the typed object of its shape (:class:`~sim3d.core.frontend.ObstacleKind`). Unknown keys, wrong
types and impossible values are a :class:`~sim3d.core.errors.SceneError` naming the file and
the key. Parsing needs the front end whose scene it is (its dimension, its obstacle shapes),
and the scene keeps it, so that what is built from the scene later needs no other lookup.

Nothing here imports the integrators, forces or models (a test holds the core's modules to
the order of their dependencies): parsing depends on nothing above it.
"""

import dataclasses
import difflib
import math
import stat
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import tomli_w

from .errors import SceneError, shown
from .frontend import FrontEnd
from .keys import DEFAULT_THICKNESS, FRICTION, OPTIONAL, REQUIRED, SCENE_KEYS, Key
from .point_sets import box_points, compact_points, expand_entry, mask_of_picture, mask_of_text, text_of_mask

__all__ = ["MAX_LENGTH", "Reader", "Scene", "did_you_mean", "load_scene", "parse_scene", "parse_value",
           "scene_names", "table_of"]

#: Limits that keep a typo from asking for a run of hours or gigabytes, or from overflowing.
MAX_STEPS, MAX_POINTS, MAX_SAVED_BYTES, MAX_LENGTH = 10**8, 10**6, 4 * 2**30, 1e9
#: The speed no point may start at [m/s] (a typo's 1e200 would overflow the first step).
LIGHT_SPEED = 299_792_458.0
#: Levels of lists that a scene value may have (a rows x cols x dim array has 3); the largest
#: scene file read (a scene of 1000 x 1000 masses written out is about 10 MiB).
MAX_NESTING, MAX_FILE_BYTES = 3, 64 * 2**20


@dataclass(frozen=True, eq=False)
class Scene:
    """A validated scene. Build one with a front end's ``load_scene`` or ``parse_scene``.

    absent: every point that does not exist, the mask's and the ``absent`` key's (sorted);
    mask: the surface's shape as a mask's text (from ``mask`` or the picture ``mask_image``), or None;
    obstacles: the typed objects of its ``[[obstacles]]`` tables, in order: solids that never
    move (obstacles themselves) and descriptions of the front end's moving bodies;
    front_end: the :class:`~sim3d.core.frontend.FrontEnd` that parsed it.
    """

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
    yield_strain: float
    break_strain: float
    fixed: tuple[tuple[int, int], ...]
    absent: tuple[tuple[int, int], ...]
    mask: str | None
    mask_image: str | None
    dt: float
    duration: float
    integrator: str
    backend: str
    sample_every: float
    origin: tuple[float, ...]
    velocity: tuple[float, ...] | np.ndarray
    row_dir: tuple[float, ...]
    col_dir: tuple[float, ...]
    surface: str
    layers: int | None
    pressure: float
    wind: tuple[float, ...]
    wind_gust: float
    wind_period: float
    wind_drag: float
    self_collision: bool
    thickness: float | None
    self_friction: float
    view: tuple[float, float]
    obstacles: tuple
    front_end: FrontEnd = field(repr=False)
    source: str = "<scene>"

    @property
    def grid_shape(self) -> tuple[int, int]:
        """The shape of ``M``: (rows, cols), but a box's (layers * rows, cols)."""
        return (self.layers * self.rows, self.cols) if self.surface == "box" else (self.rows, self.cols)

    @property
    def step_count(self) -> int:
        """Number of time steps: ``duration / dt``, rounded."""
        return max(1, round(self.duration / self.dt))

    @property
    def layer_thickness(self) -> float:
        """Self-collision's gap between layers [m]: ``thickness``, or its default share of the spacing."""
        return self.thickness if self.thickness is not None else DEFAULT_THICKNESS * self.spacing

    @property
    def sample_stride(self) -> int:
        """Steps between saved samples (at most the whole run)."""
        return max(1, min(round(min(self.sample_every, self.duration) / self.dt), self.step_count))

    def bodies(self) -> list:
        """The obstacle tables that describe moving bodies of the front end's world, in order."""
        return [o for o in self.obstacles if self.front_end.obstacle_kinds[o.shape].body]

    def solids(self) -> list:
        """The obstacles that never move (the half-plane, 3D solids), in order."""
        return [o for o in self.obstacles if not self.front_end.obstacle_kinds[o.shape].body]

    def point_masks(self) -> tuple[np.ndarray, np.ndarray]:
        """(present, fixed): boolean (rows, cols) arrays of the points that exist and are fixed."""
        present = np.ones(self.grid_shape, bool)
        fixed = np.zeros(self.grid_shape, bool)
        present[tuple(np.array(self.absent, int).reshape(-1, 2).T)] = False
        fixed[tuple(np.array(self.fixed, int).reshape(-1, 2).T)] = True
        return present, fixed

    def to_dict(self, *, star: bool = False) -> dict:
        """The scene as plain TOML-able values (what a scene file would say): a picture's mask
        as its text, points as few ``[i, j]`` entries as say them (a whole row ``"0:cols"``, the
        same points when a change resizes the grid; ``"*"`` with ``star``)."""
        data = {key: _plain(getattr(self, key)) for key, spec in SCENE_KEYS.items()
                if self.dim in spec.dims and key not in ("obstacles", "mask_image") and getattr(self, key) is not None}
        data["fixed"] = compact_points(self.fixed, *self.grid_shape, star=star)
        data["absent"] = compact_points(set(self.absent) - _shaped_out(self.mask, self.surface, self.rows, self.cols,
                                                                      self.layers), *self.grid_shape, star=star)
        data["obstacles"] = [table_of(o) for o in self.obstacles]
        return data

    def to_toml(self) -> str:
        """The scene as a TOML document that :func:`parse_scene` reads back to the same scene,
        laid out as a person writes one: a key a line, short arrays on it, an array's rows a line each."""
        data = self.to_dict(star=True)
        obstacles = data.pop("obstacles")
        lines = [f"{key} = {_toml_value(value, multiline=key == 'mask')}" for key, value in data.items()]
        for table in obstacles:
            lines += ["", "[[obstacles]]", *(f"{key} = {_toml_value(value)}" for key, value in table.items())]
        return "\n".join(lines) + "\n"

    def replace(self, **changes) -> "Scene":
        """A copy with some values changed, validated like a scene file (errors say what changed).
        A new ``mask`` or ``mask_image`` gives the grid its size, unless ``rows`` and ``cols`` change too."""
        source = f"{self.source} (changed: {', '.join(changes)})" if changes else self.source
        data = {**self.to_dict(), **changes}
        if "mask" in changes or "mask_image" in changes:
            for key in ("rows", "cols", "mask"):
                if key not in changes:
                    data.pop(key, None)
        folder = Path(self.source).parent if Path(self.source).is_file() else None
        scene = parse_scene(data, source, self.front_end, folder=folder)
        same_shape = scene.mask == self.mask and "mask_image" not in changes
        return dataclasses.replace(scene, source=self.source,
                                   mask_image=self.mask_image if same_shape else scene.mask_image)


def _left_out(points: np.ndarray) -> set:
    """The (i, j) where a boolean (rows, cols) array of points is False."""
    return set(map(tuple, np.argwhere(~points).tolist()))


def _shaped_out(mask: str | None, surface: str, rows: int, cols: int, layers: int | None) -> set:
    """The points of M that the shape leaves out: a mask's '.', a box's inside."""
    if surface == "box":
        return _left_out(box_points(rows, cols, layers))
    return _left_out(mask_of_text(mask)) if mask else set()


def _toml_value(value, multiline: bool = False) -> str:
    """A plain value in TOML: scalars and strings as tomli-w writes them (with ``multiline``, a
    text of several lines as a multi-line string: a mask), a list on one line, a list of lists
    a row a line."""
    if isinstance(value, list):
        if any(isinstance(v, list) for v in value):
            return "[\n" + "".join(f"    {_toml_value(v)},\n" for v in value) + "]"
        return "[" + ", ".join(map(_toml_value, value)) + "]"
    return tomli_w.dumps({"v": value}, multiline_strings=multiline).removeprefix("v = ").rstrip("\n")


def _plain(value):
    """Tuples and arrays as (nested) lists, numpy numbers as Python ones: what TOML can say."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def table_of(obstacle) -> dict:
    """The ``[[obstacles]]`` table of a typed obstacle object: its shape and its init fields,
    those of its own class (its geometry) before those it inherits (how a body moves)."""
    own = vars(type(obstacle)).get("__annotations__", {})
    fields = sorted((f for f in dataclasses.fields(obstacle) if f.init), key=lambda f: f.name not in own)
    table = {"shape": obstacle.shape}
    for f in fields:
        value = getattr(obstacle, f.name)
        if value is not None:
            table[f.name] = _plain(value)
    return table


def parse_value(text: str):
    """A ``--set`` value: any TOML value (``2``, ``[0, -1]``, ``"rk4"``), else a bare string."""
    try:
        return _toml(f"value = {text}", "--set")["value"]
    except tomllib.TOMLDecodeError:
        return text


def _toml(text: str, source: str) -> dict:
    """TOML, with nesting too deep for the parser said in one line (it recurses)."""
    try:
        return tomllib.loads(text)
    except RecursionError:
        raise SceneError(f"{source}: arrays nested too deeply (at most {MAX_NESTING} levels are meaningful)") from None


def _nesting(value, limit: int) -> int:
    """How deep lists and tables nest in ``value`` (counted without recursion, up to ``limit + 1``)."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, depth = stack.pop()
        deepest = max(deepest, depth)
        if deepest > limit:
            break
        children = item.values() if isinstance(item, dict) else item if isinstance(item, (list, tuple)) else ()
        stack.extend((child, depth + 1) for child in children)
    return deepest


class Reader:
    """Reads and checks one key at a time, naming the source and key in every error.

    where: what the key belongs to ("obstacle 2: "); bounded: sizes are capped at
    :data:`MAX_LENGTH` (obstacle tables); rows, cols: the grid, for keys of points and masses;
    folder: where the files a scene names are (its own folder; the working one for a table of values).
    """

    def __init__(self, data: dict, source: str, front_end: FrontEnd, dim: int, where: str = "", *,
                 bounded: bool = False, rows: int = 0, cols: int = 0, folder: Path | None = None):
        self.data, self.source, self.front_end, self.dim, self.where = data, source, front_end, dim, where
        self.bounded, self.rows, self.cols = bounded, rows, cols
        self.folder = Path.cwd() if folder is None else Path(folder)

    def fail(self, key: str, problem: str):
        raise SceneError(f"{self.source}: {self.where}'{key}' {problem}")

    def read(self, key: Key):
        """The checked value of ``key`` (its default if absent; :data:`OPTIONAL` if absent and optional)."""
        default = key.default_for(self.dim)
        if key.name not in self.data:
            if default is REQUIRED:
                self.fail(key.name, "is required")
            if default is OPTIONAL or default is None:
                return default
        value = self.data.get(key.name, default)
        custom = self.front_end.value_types.get(key.type)
        if custom is not None:
            return custom(self, key, value)
        return getattr(self, "_" + key.type.replace(" ", "_"))(key, value)

    def _text(self, key: Key, value) -> str:
        if not isinstance(value, str):
            self.fail(key.name, f"must be a string, got {shown(value)}")
        return value

    def _boolean(self, key: Key, value) -> bool:
        if not isinstance(value, bool):
            self.fail(key.name, f"must be true or false, got {shown(value)}")
        return value

    def _integer(self, key: Key, value) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key.name, f"must be an integer, got {shown(value)}")
        if key.minimum is not None and value < key.minimum:
            self.fail(key.name, f"must be at least {key.minimum}, got {value}")
        return value

    def _choice(self, key: Key, value):
        if isinstance(key.choices[0], int):
            if self._integer(key, value) not in key.choices:
                self.fail(key.name, f"must be {' or '.join(map(str, key.choices))}, got {value}")
        elif self._text(key, value) not in key.choices:
            self.fail(key.name, f"must be one of {', '.join(key.choices)}, got {shown(value)}")
        return value

    def check_number(self, name: str, value, *, sign: str | None, what: str = "") -> float:
        """``value`` as a finite float; ``sign``: "positive", "nonnegative" or None (any)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(name, f"{what}must be a number, got {shown(value)}")
        value = float(value)
        if not math.isfinite(value):
            self.fail(name, f"{what}must be finite, got {value}")
        if sign == "positive" and value <= 0:
            self.fail(name, f"{what}must be positive, got {value:g}")
        if sign == "nonnegative" and value < 0:
            self.fail(name, f"{what}must not be negative, got {value:g}")
        if self.bounded and sign is not None and value > MAX_LENGTH:
            self.fail(name, f"{what}must be at most {MAX_LENGTH:g}, got {value:g}")
        return value

    def _number(self, key: Key, value) -> float:
        return self.check_number(key.name, value, sign=None)

    def _positive(self, key: Key, value) -> float:
        return self.check_number(key.name, value, sign="positive")

    def _nonnegative(self, key: Key, value) -> float:
        return self.check_number(key.name, value, sign="nonnegative")

    def _vector(self, key: Key, value, *, bounded=True) -> tuple[float, ...]:
        default = key.default_for(self.dim)
        n = len(default) if isinstance(default, list) else self.dim
        if not isinstance(value, list) or len(value) != n:
            self.fail(key.name, f"must be a list of {n} numbers (dim = {self.dim}), got {shown(value)}")
        for v in value:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                self.fail(key.name, f"must be a list of {n} numbers, got {shown(value)}")
            if not math.isfinite(v):
                self.fail(key.name, f"must be finite, got {shown(value)}")
        if bounded and self.bounded and max(map(abs, value)) > MAX_LENGTH:
            self.fail(key.name, f"must be at most {MAX_LENGTH:g} in size, got {value}")
        return tuple(float(v) for v in value)

    def _velocity(self, key: Key, value) -> tuple[float, ...]:
        return self._vector(key, value, bounded=False)       # bounded by the body's own check

    def _positive_vector(self, key: Key, value) -> tuple[float, ...]:
        vector = self._vector(key, value)
        if min(vector) <= 0:
            self.fail(key.name, f"must be positive, got {list(vector)}")
        return vector

    def _direction(self, key: Key, value) -> tuple[float, ...]:
        vector = self._vector(key, value, bounded=False)
        if math.hypot(*vector) < 1e-9:
            self.fail(key.name, f"must not be zero (its length must be at least 1e-9), got {list(vector)}")
        return vector

    def _unit_vector(self, key: Key, value) -> tuple[float, ...]:
        vector = self._vector(key, value)
        if abs(math.hypot(*vector) - 1.0) > 1e-9:
            self.fail(key.name, f"must be a unit vector, got {list(vector)} (length {math.hypot(*vector):g})")
        return vector

    def _points(self, key: Key, value) -> tuple[tuple[int, int], ...]:
        if not isinstance(value, list):
            self.fail(key.name, f"must be a list of [i, j] pairs, got {shown(value)}")
        points = set()
        for entry in value:
            try:
                points.update(expand_entry(entry, self.rows, self.cols))
            except ValueError as error:
                self.fail(key.name, str(error))
        return tuple(sorted(points))

    def _mask(self, key: Key, value) -> str:
        text = self._text(key, value)
        try:
            return text_of_mask(mask_of_text(text, MAX_POINTS))
        except ValueError as error:
            self.fail(key.name, str(error))

    def _picture(self, key: Key, value) -> str:
        path = Path(self._text(key, value))
        path = path if path.is_absolute() else self.folder / path
        try:
            return text_of_mask(mask_of_picture(path, MAX_POINTS))
        except ValueError as error:
            self.fail(key.name, str(error))

    def _mass(self, key: Key, value) -> float | np.ndarray:
        rows, cols = self.rows, self.cols
        if not isinstance(value, list):
            return self.check_number(key.name, value, sign="positive")
        if len(value) != rows or any(not isinstance(r, list) or len(r) != cols for r in value):
            self.fail(key.name, f"must be a number or a {rows} x {cols} array of numbers")
        return np.array([[self.check_number(key.name, m, sign="positive", what=f"[{i}][{j}] ")
                          for j, m in enumerate(row)] for i, row in enumerate(value)])


    def _point_velocities(self, key: Key, value) -> tuple[float, ...] | np.ndarray:
        rows, cols, dim = self.rows, self.cols, self.dim
        if not isinstance(value, list) or not value or not isinstance(value[0], list):
            velocities = self._vector(key, value, bounded=False)
        else:
            if (len(value) != rows or any(not isinstance(r, list) or len(r) != cols for r in value)
                    or any(not isinstance(p, list) or len(p) != dim for r in value for p in r)):
                self.fail(key.name, f"must be a list of {dim} numbers or a {rows} x {cols} x {dim} array of numbers")
            velocities = np.array([[[self.check_number(key.name, c, sign=None, what=f"[{i}][{j}] ") for c in p]
                                    for j, p in enumerate(row)] for i, row in enumerate(value)])
        flat = np.reshape(velocities, (-1, dim))
        largest = float(np.max(np.abs(flat)))               # scaled: a norm of 1e200 would overflow
        fastest = largest * float(np.max(np.linalg.norm(flat / largest, axis=1))) if largest else 0.0
        if fastest >= LIGHT_SPEED:
            self.fail(key.name, f"gives a point {fastest:.3g} m/s: a surface moves slower than light, "
                                f"{LIGHT_SPEED:.4g} m/s")
        return velocities


def parse_scene(data: dict, source: str, front_end: FrontEnd, folder: Path | None = None) -> Scene:
    """Validate a scene's values (as read from TOML) into a :class:`Scene` of ``front_end``;
    ``folder``: where a ``mask_image`` is looked for (default: the scene file's, else the working one)."""
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene must be a table of keys")
    for key, value in data.items():
        if key not in SCENE_KEYS:
            raise SceneError(f"{source}: unknown key {shown(key)}{did_you_mean(str(key), SCENE_KEYS)}")
        limit = MAX_NESTING + (2 if key == "obstacles" else 0)      # a list of tables of values
        if _nesting(value, limit) > limit:
            raise SceneError(f"{source}: '{key}' is nested more than {limit} levels deep")
    if folder is None and Path(source).is_file():
        folder = Path(source).parent
    dim = Reader(data, source, front_end, 2).read(SCENE_KEYS["dim"])
    r = Reader(data, source, front_end, dim, folder=folder)
    scene = {"mask": _shape(r)}
    mask = mask_of_text(scene["mask"]) if scene["mask"] else None
    rows, cols = _grid_size(r, mask)
    scene.update(surface=r.read(SCENE_KEYS["surface"]), layers=r.read(SCENE_KEYS["layers"]))
    layers = scene["layers"] if scene["layers"] is not OPTIONAL else None
    points = rows * cols * (layers if scene["surface"] == "box" and layers else 1)
    if points > MAX_POINTS:                   # before any array of them is made
        r.fail("rows", f"x cols{' x layers' if scene['surface'] == 'box' else ''} = {points} points: "
                       f"more than {MAX_POINTS:.0e}")
    r.rows, r.cols = (layers * rows if scene["surface"] == "box" and layers else rows), cols   # M's shape
    for name, key in SCENE_KEYS.items():
        if name in ("obstacles", "mask", "mask_image", "rows", "cols", "surface", "layers"):
            continue
        scene[name] = r.read(key)
        if dim not in key.dims and name in data and _plain(scene[name]) != key.default_for(dim):
            r.fail(name, key.why)
    if dim != front_end.dim:
        r.fail("dim", f"is {dim}: this is a {dim}D scene, run it with {front_end.command_for(dim)}")
    scene.update(rows=rows, cols=cols, mask_image=data.get("mask_image"), layers=layers)
    for name in ("surface", "layers"):
        if dim not in SCENE_KEYS[name].dims and name in data and data[name] != SCENE_KEYS[name].default_for(dim):
            r.fail(name, SCENE_KEYS[name].why)
    scene["name"] = scene["name"] if scene["name"] is not None else Path(source).stem
    scene["obstacles"] = _obstacles(r, data.get("obstacles", []))
    _check(r, scene, mask)
    return Scene(**scene, front_end=front_end, source=source)


def _shape(r: Reader) -> str | None:
    """The text of the surface's mask, from ``mask`` or ``mask_image`` (not both), or None."""
    given = [name for name in ("mask", "mask_image") if name in r.data]
    if len(given) == 2:
        r.fail("mask_image", "and 'mask' both give the surface's shape: keep one")
    return r.read(SCENE_KEYS[given[0]]) if given else None


def _grid_size(r: Reader, mask: np.ndarray | None) -> tuple[int, int]:
    """rows and cols: as given, or from the mask (which they must then agree with)."""
    if mask is None:
        return r.read(SCENE_KEYS["rows"]), r.read(SCENE_KEYS["cols"])
    source = "mask" if "mask" in r.data else "mask_image"
    drawn = ("lines", "characters a line") if source == "mask" else ("rows of pixels", "columns of pixels")
    size = []
    for name, n, what in zip(("rows", "cols"), mask.shape, drawn):
        if name in r.data and r.read(SCENE_KEYS[name]) != n:
            r.fail(name, f"is {r.data[name]} but the {source} has {n} {what}: leave {name} out, the {source} gives it")
        size.append(n)
    return size[0], size[1]


def _check(r: Reader, scene: dict, mask: np.ndarray | None) -> None:
    """What no single key can say: keys that must agree (and the front end's own checks), and
    the size of the run; the mask's points join the absent ones (and a box's inside)."""
    _check_closed(r, scene, mask)
    outside = _left_out(mask) if mask is not None else set()
    fixed_outside = sorted(set(scene["fixed"]) & outside)
    if fixed_outside:
        r.fail("fixed", f"point {list(fixed_outside[0])} is not a point of the surface: the mask has "
                        f"'.' there")
    both = set(scene["fixed"]) & set(scene["absent"])
    if both:
        r.fail("absent", f"point {list(min(both))} is also fixed: a point cannot be both")
    scene["absent"] = tuple(sorted(set(scene["absent"]) | outside))
    if len(scene["absent"]) == scene["rows"] * scene["cols"] and scene["surface"] == "sheet":
        shaped = mask is not None and not mask.any()
        r.fail(("mask" if "mask" in r.data else "mask_image") if shaped else "absent", "leaves no point of the surface")
    r.front_end.check(r, scene)
    for name in ("yield_strain", "break_strain"):
        if scene[name] and not scene["km"]:
            r.fail(name, "needs Hooke springs to act on: km is 0")
    if scene["dt"] > scene["duration"]:
        r.fail("dt", f"must not be longer than the duration, {scene['duration']:g} s, got {scene['dt']:g}")
    _check_size(r, scene)
    if abs(np.dot(scene["row_dir"], scene["col_dir"])) > 1 - 1e-9:
        r.fail("col_dir", f"must not be parallel to row_dir {list(scene['row_dir'])}")
    if scene["thickness"] is OPTIONAL:
        scene["thickness"] = None
    if not scene["self_collision"]:
        for name in ("thickness", "self_friction"):
            if scene[name]:
                r.fail(name, "needs self_collision = true")


def _check_closed(r: Reader, scene: dict, mask: np.ndarray | None) -> None:
    """A tube's and a box's keys; a box's inside joins the absent points."""
    kind = scene["surface"]
    if scene["layers"] is not None and kind != "box":
        r.fail("layers", f"needs surface = \"box\" (this surface is a {kind})")
    if scene["pressure"] and kind != "box":
        r.fail("pressure", f"needs a closed surface, surface = \"box\": a {kind} holds no gas"
                           + (" (a tube is open at its ends)" if kind == "tube" else ""))
    if kind == "sheet":
        return
    if kind == "box" and scene["layers"] is None:
        r.fail("layers", "is required for a box: its points along row_dir x col_dir, at least 2")
    if abs(np.dot(scene["row_dir"], scene["col_dir"])) > 1e-9:
        r.fail("col_dir", f"must be perpendicular to row_dir for a {kind} (its faces are square), "
                          f"got {list(scene['col_dir'])} with row_dir {list(scene['row_dir'])}")
    if kind == "tube" and scene["cols"] < 3:
        r.fail("cols", f"must be at least 3 for a tube (the points round it), got {scene['cols']}")
    shaped = "mask" if "mask" in r.data else "mask_image"
    given = shaped if mask is not None else "absent" if scene["absent"] else None
    if given is not None:
        r.fail(given, f"cannot cut a {kind}: its points are all there (a sheet's can be left out)")
    for name, unsupported in (("yield_strain", "springs that yield"), ("break_strain", "springs that break"),
                              ("self_collision", "self-collision"), ("wind", "the wind")):
        if scene[name] and (name != "wind" or any(scene[name])):
            r.fail(name, f"is not supported on a {kind} yet: {unsupported} need a sheet's grid of springs")
    if kind == "box":
        inside = _shaped_out(None, "box", scene["rows"], scene["cols"], scene["layers"])
        held = sorted(set(scene["fixed"]) & inside)
        if held:
            r.fail("fixed", f"point {list(held[0])} is inside the box, not on its surface "
                            f"(M[c * rows + a, b] is node (a, b, c) of its lattice)")
        scene["absent"] = tuple(sorted(inside))


def _check_size(r: Reader, scene: dict) -> None:
    ratio = scene["duration"] / scene["dt"]                  # inf for a subnormal dt
    if not ratio <= MAX_STEPS:
        r.fail("dt", f"gives {ratio:.3g} steps for the duration {scene['duration']:g} s: more than {MAX_STEPS:.0e}")
    steps = round(ratio)
    points = scene["rows"] * scene["cols"] * (scene["layers"] if scene["surface"] == "box" else 1)
    samples = steps // max(1, round(min(scene["sample_every"], scene["duration"]) / scene["dt"])) + 2
    saved = samples * points * scene["dim"] * 2 * 8
    if saved > MAX_SAVED_BYTES:
        r.fail("sample_every", f"keeps {samples} samples ({saved / 2**30:.1f} GiB of positions and velocities): "
                               "sample less often")


def did_you_mean(key: str, known) -> str:
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.7)
    return f" (did you mean '{close[0]}'?)" if close else f" (known keys: {', '.join(known)})"


def _obstacles(r: Reader, tables) -> tuple:
    """Each ``[[obstacles]]`` table as the typed object of its shape."""
    if not isinstance(tables, list) or any(not isinstance(t, dict) for t in tables):
        r.fail("obstacles", "must be [[obstacles]] tables")
    dim, kinds = r.dim, r.front_end.obstacle_kinds
    obstacles = []
    for n, table in enumerate(tables):
        o = Reader(table, r.source, r.front_end, dim, f"obstacle {n + 1}: ", bounded=True)
        if "shape" not in table:
            o.fail("shape", "is required")
        shape = table["shape"]
        if not isinstance(shape, str):
            o.fail("shape", f"must be a string, got {shown(shape)}")
        if shape not in kinds:
            for other in r.front_end.others():
                if shape in other.obstacle_kinds:
                    o.fail("shape", f"{shown(shape)} is a {other.dim}D obstacle, not a {dim}D one "
                                    f"({dim}D shapes: {', '.join(kinds)})")
            o.fail("shape", f"must be one of {', '.join(kinds)}, got {shown(shape)}")
        kind = kinds[shape]
        keys = {key.name: key for key in (*kind.keys, FRICTION)}
        for key in table:
            if key != "shape" and key not in keys:
                o.fail(key, f"is not a key of a {dim}D {shape}{did_you_mean(key, keys)}")
        values = {name: o.read(key) for name, key in keys.items()}
        values = {name: value for name, value in values.items() if value is not OPTIONAL}
        if kind.check is not None:
            kind.check(o, values)
        obstacles.append(kind.make(**values))
    return tuple(obstacles)


def scene_names(scene_dir: Path) -> list[str]:
    """Names of the scenes shipped in ``scene_dir``, sorted."""
    return sorted(p.stem for p in Path(scene_dir).glob("*.toml"))


def load_scene(scene: str | Path, front_end: FrontEnd) -> Scene:
    """A scene of ``front_end`` from a file path, or by name from its shipped scenes."""
    path = Path(scene)
    if path.is_dir():
        raise SceneError(f"{path}: is a directory, not a scene file")
    if not path.is_file() and path.suffix != ".toml":
        shipped = Path(front_end.scene_dir) / f"{scene}.toml"
        if not shipped.is_file():
            for other in front_end.others():
                if (Path(other.scene_dir) / f"{scene}.toml").is_file():
                    raise SceneError(f"{scene}: is a shipped {other.dim}D scene: run it with {other.name}")
            names = ", ".join(scene_names(front_end.scene_dir)) or "none"
            raise SceneError(f"{scene}: no such scene file or shipped scene (shipped: {names})")
        path = shipped
    text = _read_text(path)
    try:
        data = _toml(text, str(path))
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"{path}: malformed TOML: {e}") from None
    return parse_scene(data, str(path), front_end)


def _read_text(path: Path) -> str:
    """A scene file's text: a regular file (not a pipe or a device, which may never end) of
    at most :data:`MAX_FILE_BYTES`, in UTF-8."""
    try:
        if not stat.S_ISREG(path.stat().st_mode):
            raise SceneError(f"{path}: not a regular file (a pipe, a device or a socket): give a scene file")
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise SceneError(f"{path}: cannot read scene file: {e.strerror}") from None
    if len(data) > MAX_FILE_BYTES:
        raise SceneError(f"{path}: larger than {MAX_FILE_BYTES // 2**20} MiB: not a scene file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a text (UTF-8) file") from None
