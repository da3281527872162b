"""The one table of scene keys: name, type, unit, default, meaning and the dimensions it is for.

Parsing (:mod:`sim3d.core.scene`), ``describe``, the hints of error messages and docs/scene-files.md's
table of keys all come from :data:`SCENE_KEYS`; a test holds that page to it (``sim2d keys``
prints the table it shows). Obstacle tables have keys of their own, one
small table per shape, which the front end that owns the shape declares with the same
:class:`Key` (see :class:`sim3d.core.frontend.ObstacleKind`).

This module depends on nothing: reading a scene file loads no integrator, force or model.
"""

from dataclasses import dataclass, field

__all__ = ["BACKEND_NAMES", "DEFAULT_THICKNESS", "FRICTION", "INTEGRATOR_NAMES", "OPTIONAL", "REQUIRED",
           "SCENE_KEYS", "SURFACE_KINDS", "Key", "markdown_table", "shown_default"]

#: The time integrators, by the name a scene gives (:mod:`sim3d.core.integrators` has their code).
INTEGRATOR_NAMES = ("explicit-euler", "semi-implicit-euler", "velocity-verlet", "rk4", "implicit-euler", "bdf2")

#: How the forces and updates are computed (:mod:`sim3d.core.compiled` has the compiled ones).
BACKEND_NAMES = ("numba", "numpy")

#: Defaults that are not values: a key that must be given, and one that may be left out.
REQUIRED, OPTIONAL = "required", "optional"


@dataclass(frozen=True)
class Key:
    """One key of a scene file or of an obstacle table.

    type: how its value is read and checked (see :class:`sim3d.core.scene.Reader`):
        "text", "boolean", "integer", "number" (any finite), "nonnegative", "positive", "vector",
        "velocity" (a vector a body's own check bounds), "positive vector", "direction"
        (non-zero, normalised where used), "unit vector",
        "points" ([[i, j], ...], an index an integer or a slice: "a:b", "a:b:s", "*"),
        "mask" (a text of '#' and '.'), "picture" (a picture file's name), "mass" (a number or a
        rows x cols array), "point velocities" (a vector or a rows x cols x dim array), "choice"
        (one of ``choices``), "tables", or a front end's own (e.g. "vertices");
    default: the value, a ``{dim: value}`` table, :data:`REQUIRED` or :data:`OPTIONAL`;
    shown: how the docs show the default, where the value alone would not say it;
    dims: the dimensions whose scenes may set it.
    """

    name: str
    type: str
    unit: str
    default: object
    meaning: str
    dims: tuple[int, ...] = (2, 3)
    shown: str | None = None
    choices: tuple = ()
    minimum: int | None = None
    why: str = field(default="", compare=False)   # why it is not for the other dimension

    def default_for(self, dim: int):
        """The default value in ``dim`` dimensions."""
        return self.default[dim] if isinstance(self.default, dict) else self.default


_DOWN = {2: [0.0, -1.0], 3: [0.0, -1.0, 0.0]}
_RIGHT = {2: [1.0, 0.0], 3: [1.0, 0.0, 0.0]}
_ZEROS = {2: [0.0, 0.0], 3: [0.0, 0.0, 0.0]}
_NO_NORMAL = "needs dim = 3: a 2D surface has no normal for the wind to push on"
_FLAT = "needs dim = 3: a 2D net lies in its own plane, with no layers to fold onto each other"
_SOLID = "needs dim = 3: a tube or a box is a 3D object"
#: The kinds of surface (:mod:`sim3d.closed` makes the tube and the box).
SURFACE_KINDS = ("sheet", "tube", "box")
#: Self-collision's thickness when a scene does not give one, as a fraction of the spacing:
#: thick enough for the spatial hash's cells to stay small, thin enough that a point is never
#: in contact with the triangles next to it (0.7 spacings away at rest).
DEFAULT_THICKNESS = 0.25

SCENE_KEYS = {key.name: key for key in (
    Key("name", "text", "", None, "short name of the scene", shown="file name"),
    Key("description", "text", "", "", "one or two sentences: what the scene shows"),
    Key("dim", "choice", "", 2, "2 or 3: dimension of the space", choices=(2, 3)),
    Key("rows", "integer", "", REQUIRED, "points per column of `M[i, j]` (`i = 0 … rows−1`), at least 2", minimum=2,
        shown="required (or from `mask`)"),
    Key("cols", "integer", "", REQUIRED, "points per row of `M[i, j]` (`j = 0 … cols−1`), at least 2", minimum=2,
        shown="required (or from `mask`)"),
    Key("spacing", "positive", "m", 1.0, "grid spacing `r` between neighbouring points"),
    Key("mass", "mass", "kg", 1.0, "mass of each point: a number, or a `rows × cols` array"),
    Key("km", "nonnegative", "N/m", 1.0, "stiffness of every Hooke spring (8 neighbours)"),
    Key("kc", "nonnegative", "N·m/rad²", 0.0,
        "stiffness of every angular (curvature and torsion) spring; 0 = off"),
    Key("damping", "nonnegative", "kg/s", 0.0, "coefficient `c` of the damping force `−c·v` on every point; 0 = off"),
    Key("gravity", "vector", "m/s²", {2: [0.0, -9.81], 3: [0.0, -9.81, 0.0]},
        "acceleration of gravity `g`; the force is `m·g`"),
    Key("yield_strain", "nonnegative", "", 0.0,
        "perfect plasticity: a Hooke spring strained past it, `abs(l − L0) / L0`, takes a permanent set (its `L0` "
        "follows, in tension and in compression); 0 = off"),
    Key("break_strain", "nonnegative", "", 0.0,
        "fracture: a Hooke spring stretched past it, `(l − L0) / L0` from its first rest length, breaks for good, "
        "with the angular springs on it; 0 = off"),
    Key("fixed", "points", "", [], "points that never move, as `[[i, j], …]`; an index may be a slice `\"a:b\"`, "
        "`\"a:b:s\"` or `\"*\"` (all): `[[0, \"*\"]]` is the top row"),
    Key("absent", "points", "", [], "points that do not exist (non-rectangular surfaces), as `fixed` writes them"),
    Key("mask", "mask", "", OPTIONAL, "the surface's shape: a multi-line string, a line a row, `#` a point and "
        "`.` none; gives `rows` and `cols`", shown="none"),
    Key("mask_image", "picture", "", OPTIONAL, "the surface's shape as a picture file (relative to the scene), "
        "a pixel a point, dark pixels are points; gives `rows` and `cols`", shown="none"),
    Key("dt", "positive", "s", 0.01, "time step"),
    Key("duration", "positive", "s", 10.0, "simulated time (rounded to a whole number of steps)"),
    Key("integrator", "choice", "", "semi-implicit-euler",
        "`semi-implicit-euler` (the paper's), " + ", ".join(f"`{n}`" for n in INTEGRATOR_NAMES
                                                          if n != "semi-implicit-euler"),
        choices=INTEGRATOR_NAMES),
    Key("backend", "choice", "", "numba",
        "`numba` (compiled, parallel) or `numpy` (the readable reference): the same run to 1e-12",
        choices=BACKEND_NAMES),
    Key("sample_every", "positive", "s", 0.05,
        "time between saved samples (rounded to a whole number of steps, at least one)"),
    Key("origin", "vector", "m", _ZEROS, "position of `M[0, 0]`", shown="zeros"),
    Key("velocity", "point velocities", "m/s", _ZEROS,
        "initial velocity of every free point: a vector, or a `rows × cols × dim` array", shown="zeros"),
    Key("row_dir", "unit vector", "", _DOWN, "unit vector from `M[i, j]` to `M[i+1, j]`: row 0 on top"),
    Key("col_dir", "unit vector", "", _RIGHT,
        "unit vector from `M[i, j]` to `M[i, j+1]`; not parallel to `row_dir`"),
    Key("surface", "choice", "", "sheet",
        "`sheet` (the paper's), `tube` (the columns wrap round: `M[i, cols−1]` beside `M[i, 0]`, on circles of "
        "circumference `cols·spacing` about `row_dir`) or `box` (closed: six faces stitched at their edges, "
        "`rows × cols × layers` points along them, `origin` a corner, held in `M` as `layers·rows × cols`)",
        dims=(3,), choices=SURFACE_KINDS, why=_SOLID),
    Key("layers", "integer", "", OPTIONAL, "a box's points along `row_dir × col_dir`, at least 2",
        dims=(3,), minimum=2, shown="none (a box needs it)", why=_SOLID),
    Key("pressure", "nonnegative", "Pa", 0.0,
        "pressure of the gas inside a box at the start, over the outside's, isothermal (`P·V` constant, nothing "
        "pushing from outside), pushing each point's patch out with `P·A·n`; 0 = off", dims=(3,), why=_SOLID),
    Key("wind", "vector", "m/s", _ZEROS, "wind velocity `w` (a 2D surface has no normal to catch it)",
        dims=(3,), shown="zeros (off)", why=_NO_NORMAL),
    Key("wind_gust", "nonnegative", "", 0.0, "gusts, 0 to 1: `w(t) = wind·(1 + wind_gust·sin(2πt/wind_period))`",
        dims=(3,), why=_NO_NORMAL),
    Key("wind_period", "positive", "s", 2.0, "period of the gusts", dims=(3,), why=_NO_NORMAL),
    Key("wind_drag", "nonnegative", "kg/m³", 0.6, "`k = ρ·C_d/2` of the drag `k·u_n·abs(u_n)·A·n` (air, `C_d = 1`)",
        dims=(3,), why=_NO_NORMAL),
    Key("self_collision", "boolean", "", False,
        "keep the surface out of itself: no point passes through its triangles, layers stay `thickness` apart",
        dims=(3,), why=_FLAT),
    Key("thickness", "positive", "m", OPTIONAL, "the gap self-collision leaves between layers",
        dims=(3,), shown=f"`spacing`/{round(1 / DEFAULT_THICKNESS)}", why=_FLAT),
    Key("self_friction", "nonnegative", "", 0.0, "Coulomb friction between layers in self-collision",
        dims=(3,), why=_FLAT),
    Key("view", "vector", "deg", [20.0, -60.0], "camera of 3D pictures: `[elevation, azimuth]` (y is drawn up)",
        dims=(3,), why="needs dim = 3: it is the camera of 3D pictures"),
    Key("obstacles", "tables", "", [], "`[[obstacles]]` tables, one per rigid solid (below)", shown="none"),
)}


#: The key every obstacle table may have.
FRICTION = Key("friction", "nonnegative", "", 0.0, "Coulomb friction coefficient (0: none)")


def _value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    return repr(value)


def shown_default(key: Key) -> str:
    """The default as the docs show it (Markdown)."""
    if key.shown is not None or key.default in (REQUIRED, OPTIONAL):
        return key.shown or key.default
    if isinstance(key.default, dict):
        values = [f"`{_value(key.default[d])}`" for d in key.dims]
        return values[0] + "".join(f" ({d}D: {v})" for d, v in zip(key.dims[1:], values[1:]))
    return f"`{_value(key.default)}`"


def markdown_table(keys=SCENE_KEYS) -> str:
    """docs/scene-files.md's table of scene keys."""
    lines = ["| key | unit | default | dim | meaning |", "|---|---|---|---|---|"]
    for key in keys.values():
        dims = ", ".join(map(str, key.dims))
        lines.append(f"| `{key.name}` | {key.unit} | {shown_default(key)} | {dims} | {key.meaning} |")
    return "\n".join(lines)
