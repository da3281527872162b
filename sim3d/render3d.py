"""3D pictures: the surface as shaded quadrilaterals, solids as translucent meshes.

The 3D front end's drawing module (see :mod:`sim3d.apps.render`). Each cell of the grid is a
quad shaded by how much it faces a fixed light (both sides lit alike, as cloth is); fixed
points are red triangles; a cell with a broken edge is not drawn. The world's ``y`` axis is
drawn up: plot axes (x, z, y), with the z axis reversed so that the picture is not mirrored. The camera is the scene's
``view = [elevation, azimuth]``.
"""

import functools

import numpy as np
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d import proj3d
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from .apps.render import grown_limits, padded, surface_points
from .closed import cells_of
from .core.grid import spring_families
from .core.obstacles import HalfPlane
from .core.trajectory import spring_arrays
from .solids import Box, Capsule, Cylinder, Sphere, perpendicular

__all__ = ["PROJECTION", "Frame", "Live", "body_outlines", "limits", "obstacle_meshes", "still_polygons"]

PROJECTION = "3d"

CLOTH = np.array([0.25, 0.45, 0.80])
SOLID, SOLID_EDGE = (0.55, 0.55, 0.55, 0.35), (0.3, 0.3, 0.3, 0.25)
CLOTH_EDGE = (0.1, 0.15, 0.3, 0.5)
#: The cloth's opacity: a solid under it still shows through.
CLOTH_ALPHA = 0.85
WIND = "#2a7f62"
MAST = "#6b5a45"
LIGHT = np.array([0.4, 0.8, 0.45]) / np.linalg.norm([0.4, 0.8, 0.45])   # from above, in world axes
FIXED = "#d62728"
#: The live window's points and pins: dark greys, apart from its springs' blue-grey-red strain map.
LIVE_POINTS, LIVE_PINS = "#444444", "#111111"


def _plot(points: np.ndarray) -> np.ndarray:
    """World (x, y, z) to plot (x, z, y): y is drawn up."""
    return points[..., [0, 2, 1]]


def limits(trajectory):
    """Axis limits holding every point of every sample and every finite solid, and the part of
    a floor (or wall) right under the surface, if near."""
    obstacles = trajectory.scene.solids()
    points = [surface_points(trajectory)]
    points += [mesh.reshape(-1, 3) for o in obstacles if not isinstance(o, HalfPlane)
               for mesh in obstacle_meshes(o, None)]
    points = np.concatenate(points)
    low, high = points.min(axis=0), points.max(axis=0)
    middle, size = (low + high) / 2, float(np.max(high - low))
    for o in obstacles:
        if isinstance(o, HalfPlane) and abs((middle - o.point) @ o.normal) < size:
            foot = middle - ((middle - o.point) @ o.normal) * o.normal
            low, high = np.minimum(low, foot), np.maximum(high, foot)
    return padded(low, high, trajectory.scene.spacing)


class Frame:
    """One 3D axes showing a run's surface and solids; ``show(k)`` draws sample k."""

    def __init__(self, ax, trajectory, limits):
        self.ax, self.trajectory = ax, trajectory
        scene = trajectory.scene
        obstacles = scene.solids()
        present, self.fixed = scene.point_masks()
        self.cells = present[:-1, :-1] & present[1:, :-1] & present[:-1, 1:] & present[1:, 1:]
        self.quads = cells_of(scene)      # (n, 4) corners: a sheet's cells above, a tube's or a box's
        self._families = spring_families(scene.rows, scene.cols)       # to split saved springs by family
        # solids and cloth in one collection, so that matplotlib sorts all their faces by depth
        # together (collections are only sorted as wholes, which paints solids over the cloth)
        self.solid_faces = [_plot(face) for obstacle in obstacles
                            for mesh in _inset(obstacle, obstacle_meshes(obstacle, limits), limits) for face in mesh]
        self.faces = Poly3DCollection([np.zeros((4, 3))], linewidths=0.3)
        ax.add_collection3d(self.faces)
        self.pins = ax.plot([], [], [], "^", color=FIXED, ms=7, zorder=5)[0]
        _fit(ax, limits, zoom=0.85)           # a little smaller than its box: its axes' labels fit
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_zlabel("y [m]")
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):    # few ticks, so that panels side by side stay legible
            axis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize="small")
        ax.view_init(elev=scene.view[0], azim=scene.view[1])
        if any(scene.wind):
            _wind_arrow(ax, scene, limits)
        _mast(ax, trajectory.x[0][self.fixed], limits)

    def show(self, k: int) -> None:
        x = self.trajectory.x[k]
        quads = self.quads if self.trajectory.springs is None else self.quads[self._whole(k)[self.cells]]
        corners = x.reshape(-1, 3)[quads]                                                       # (cells, 4, 3)
        normal = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
        shade = 0.35 + 0.65 * np.abs(normal @ LIGHT)
        solids, cloth = len(self.solid_faces), len(corners)
        self.faces.set_verts(self.solid_faces + list(_plot(corners)))
        colours = np.full((cloth, 4), CLOTH_ALPHA)
        colours[:, :3] = np.clip(shade[:, None] * CLOTH, 0, 1)
        self.faces.set_facecolor([SOLID] * solids + list(colours))
        self.faces.set_edgecolor([SOLID_EDGE] * solids + [CLOTH_EDGE] * cloth)
        pins = _plot(x[self.fixed])
        self.pins.set_data(pins[:, 0], pins[:, 1])
        self.pins.set_3d_properties(pins[:, 2])

    def _whole(self, k: int) -> np.ndarray:
        """bool (rows - 1, cols - 1): the cells of sample k whose four edges have not broken."""
        rows, cols = self.cells.shape[0] + 1, self.cells.shape[1] + 1
        intact = dict(zip((f.offset for f in self._families),
                          spring_arrays(self.trajectory.springs["intact"][k], self._families)))
        along = np.append(intact[(0, 1)], np.ones(1, bool)).reshape(rows, cols)     # (i, j)-(i, j+1)
        down = np.append(intact[(1, 0)], np.ones(cols, bool)).reshape(rows, cols)   # (i, j)-(i+1, j)
        return along[:-1, :-1] & along[1:, :-1] & down[:-1, :-1] & down[:-1, 1:]


class Live:
    """The live window's drawing of a 3D surface (see :mod:`sim3d.apps.viewer`): its springs
    coloured by strain (shear springs thin), points, pins and solids. The mouse rotates the
    view; a point held is dragged in the plane through it that faces the camera."""

    def __init__(self, ax, scene, limits, poses, band_colours):
        """limits: (low, high) to start with (they grow to hold the points); poses: unused (3D
        solids do not move); band_colours: the colour of each band of strain, from most
        compressed to most stretched."""
        self.ax, self.scene, self.limits = ax, scene, limits
        faces = [_plot(face) for face in still_polygons(scene, limits)]
        if faces:
            ax.add_collection3d(Poly3DCollection(faces, facecolors=SOLID, edgecolors=SOLID_EDGE, linewidths=0.3))
        still = set(ax.get_children())
        self.springs = [[ax.plot([], [], [], color=colour, lw=width, zorder=3)[0] for colour in band_colours]
                        for width in (1.6, 0.5)]
        self.points = ax.plot([], [], [], "o", color=LIVE_POINTS, ms=2.5, zorder=5)[0]
        self.pins = ax.plot([], [], [], "^", color=LIVE_PINS, ms=8, zorder=5)[0]
        self.held = ax.plot([], [], [], "o", mfc="none", mec=LIVE_PINS, ms=11, mew=1.5, zorder=6)[0]
        #: what changes from frame to frame (the window redraws only these)
        self.artists = [a for a in ax.get_children() if a not in still]
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_zlabel("y [m]")
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize="small")
        ax.view_init(elev=scene.view[0], azim=scene.view[1])
        self.fit(limits)

    def show(self, springs, free: np.ndarray, pins: np.ndarray, held, poses, hold: np.ndarray | None = None) -> bool:
        """springs: for the structural springs, then the shear springs, one polyline (n, 3) a
        band of strain (springs apart by rows of NaN); free, pins: (n, 3) positions; held: where
        the point the hand holds is (or None); poses: unused; hold: the points (n, 3) the axes'
        limits must hold, or None. Returns whether the limits grew (the whole window is then redrawn)."""
        lines = [line for band in self.springs for line in band] + [self.points, self.pins, self.held]
        polylines = [polyline for bands in springs for polyline in bands] + [
            free, pins, np.reshape(held, (-1, 3)) if held is not None else np.zeros((0, 3))]
        for line, points in zip(lines, polylines):
            points = _plot(points)
            line.set_data_3d(points[:, 0], points[:, 1], points[:, 2])
        grown = grown_limits(self.limits, hold, self.scene.spacing) if hold is not None else None
        if grown is not None:
            self.fit(grown)
        return grown is not None

    def fit(self, limits) -> None:
        """Show the world within ``limits`` (low, high)."""
        self.limits = limits
        _fit(self.ax, limits, zoom=0.9)

    def screen(self, x: np.ndarray) -> np.ndarray:
        """Where the points ``x`` (n, 3) are on the screen, in pixels, as the camera is now."""
        p = _plot(x)
        sx, sy, _ = proj3d.proj_transform(p[:, 0], p[:, 1], p[:, 2], self.ax.get_proj())
        return self.ax.transData.transform(np.column_stack([sx, sy]))

    def cursor(self, event, anchor: np.ndarray) -> np.ndarray:
        """The point under the mouse [m] in the plane through ``anchor`` that faces the camera:
        the point of the anchor's depth that the camera shows under the mouse."""
        projection = self.ax.get_proj()
        depth = self.depth(anchor)
        sx, sy = self.ax.transData.inverted().transform((event.x, event.y))
        return _plot(np.ravel(proj3d.inv_transform(sx, sy, depth, np.linalg.inv(projection))))

    def depth(self, x: np.ndarray) -> float:
        """How far a point [m] is from the camera, as the camera's projection measures it."""
        p = _plot(np.asarray(x, float))
        return float(proj3d.proj_transform(p[0:1], p[1:2], p[2:3], self.ax.get_proj())[2][0])


def still_polygons(scene, limits) -> list[np.ndarray]:
    """The scene's solids as convex polygons (k, 3) [m], drawn a hair inside them, for a
    drawing of its own (the OpenGL window's)."""
    return [face for obstacle in scene.solids()
            for mesh in _inset(obstacle, obstacle_meshes(obstacle, limits), limits) for face in mesh]


def body_outlines(scene, start_poses):
    """3D solids do not move: no bodies to draw from pose to pose (see :mod:`sim2d.render2d`)."""
    return lambda poses: []


def _fit(ax, limits, zoom: float) -> None:
    """Axis limits and box of a 3D axes for world limits (low, high): y drawn up."""
    low, high = limits
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(high[2], low[2])          # reversed: (x, z, y) would otherwise be a mirror image
    ax.set_zlim(low[1], high[1])
    ax.set_box_aspect((high[0] - low[0], high[2] - low[2], high[1] - low[1]), zoom=zoom)


def _wind_arrow(ax, scene, limits) -> None:
    """An arrow along the mean wind, in a top corner of the picture, labelled with its speed."""
    low, high = limits
    wind = np.asarray(scene.wind, float)
    speed = float(np.linalg.norm(wind))
    length = 0.25 * float(np.max(high - low))
    start = np.array([(low[0] + high[0]) / 2, high[1], (low[2] + high[2]) / 2]) - 0.5 * length * wind / speed
    start[1] -= 0.05 * (high[1] - low[1])
    tip = _plot(start + length * wind / speed)
    base = _plot(start)
    ax.quiver(*base, *(tip - base), color=WIND, linewidth=2, arrow_length_ratio=0.3)
    ax.text(*base, f"wind {speed:.3g} m/s", color=WIND, fontsize="small")


def _mast(ax, fixed: np.ndarray, limits) -> None:
    """A pole through the fixed points where they stand on a line (a flag's mast, a curtain's
    rail), down to the bottom of the picture where it stands upright."""
    if len(fixed) < 3:
        return
    centre = fixed.mean(axis=0)
    _, values, axes = np.linalg.svd(fixed - centre)
    if values[1] > 1e-6 * values[0]:
        return                                           # not on one line
    along = (fixed - centre) @ axes[0]
    ends = [centre + along.min() * axes[0], centre + along.max() * axes[0]]
    if abs(axes[0][1]) > 0.99:                           # upright: down to the ground of the picture
        low = min(ends, key=lambda p: p[1]).copy()
        low[1] = limits[0][1]
        ends = [low, max(ends, key=lambda p: p[1])]
    line = _plot(np.array(ends))
    ax.plot(line[:, 0], line[:, 1], line[:, 2], color=MAST, linewidth=3, zorder=4)


def _inset(obstacle, meshes, limits) -> list[np.ndarray]:
    """Meshes drawn a hair inside the solid, so that cloth lying on its surface is drawn in
    front of it rather than flickering through (the physics uses the exact solid)."""
    low, high = limits
    hair = 0.01 * float(np.max(high - low))
    if isinstance(obstacle, HalfPlane):
        return [mesh - hair * obstacle.normal for mesh in meshes]
    centre = np.concatenate([mesh.reshape(-1, 3) for mesh in meshes]).mean(axis=0)
    return [centre + (mesh - centre) * (1 - 2 * hair / max(float(np.ptp(mesh.reshape(-1, 3), axis=0).max()), hair))
            for mesh in meshes]


def _tiles(a, b, c, d, n=8) -> np.ndarray:
    """The quadrilateral a-b-c-d as n x n small quads. matplotlib sorts whole polygons by
    depth, so a big face would be painted over (or under) the cloth all at once."""
    u = np.linspace(0, 1, n + 1)[:, None, None]
    v = np.linspace(0, 1, n + 1)[None, :, None]
    return _quads((1 - u) * ((1 - v) * a + v * b) + u * ((1 - v) * d + v * c))


def _quads(grid: np.ndarray) -> np.ndarray:
    """The quads of a (n, m, 3) grid of points, as (cells, 4, 3)."""
    return np.stack([grid[:-1, :-1], grid[:-1, 1:], grid[1:, 1:], grid[1:, :-1]], axis=2).reshape(-1, 4, 3)


def _revolution(center, axis, radius_of, heights, n=24) -> np.ndarray:
    """Quads of a surface of revolution about ``axis``: radius_of(h) at each height h."""
    e1 = perpendicular(axis)
    e2 = np.cross(axis, e1)
    angle = np.linspace(0, 2 * np.pi, n + 1)
    ring = np.cos(angle)[None, :, None] * e1 + np.sin(angle)[None, :, None] * e2
    h = np.asarray(heights)[:, None, None]
    return _quads(center + h * axis + radius_of(h) * ring)


@functools.singledispatch
def obstacle_meshes(obstacle, limits) -> list[np.ndarray]:
    """Polygons (k, corners, 3) in world coordinates that draw an obstacle; register one per type."""
    raise TypeError(f"no 3D drawing for obstacle {type(obstacle).__name__}")


@obstacle_meshes.register
def _(obstacle: Sphere, limits):
    h = obstacle.radius * np.cos(np.linspace(np.pi, 0, 13))
    return [_revolution(obstacle.center, np.array([0.0, 1.0, 0.0]),
                        lambda z: np.sqrt(np.maximum(obstacle.radius**2 - z**2, 0)), h)]


@obstacle_meshes.register
def _(obstacle: Capsule, limits):
    axis = obstacle.end - obstacle.start
    length = float(np.linalg.norm(axis))
    unit = axis / length if length > 0 else np.array([0.0, 1.0, 0.0])
    r, quarter = obstacle.radius, np.linspace(0, np.pi / 2, 7)
    heights = np.unique(np.concatenate([-r * np.cos(quarter), length + r * np.sin(quarter)]))

    def radius_of(z):
        beyond = np.maximum(np.maximum(-z, z - length), 0.0)       # into a hemispherical end
        return np.sqrt(np.maximum(r**2 - beyond**2, 0.0))

    return [_revolution(obstacle.start, unit, radius_of, heights)]


@obstacle_meshes.register
def _(obstacle: Cylinder, limits):
    half, axis = obstacle.height / 2, obstacle.axis
    side = _revolution(obstacle.center, axis, lambda z: obstacle.radius + 0 * z, [-half, half], n=48)
    e1 = perpendicular(axis)
    e2 = np.cross(axis, e1)
    angle = np.linspace(0, 2 * np.pi, 49)[None, :, None]
    radius = np.linspace(0, obstacle.radius, 7)[:, None, None]
    disc = radius * (np.cos(angle) * e1 + np.sin(angle) * e2)       # small pieces: see _tiles
    caps = [_quads(obstacle.center + s * half * axis + disc) for s in (-1, 1)]
    return [side] + caps


@obstacle_meshes.register
def _(obstacle: Box, limits):
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    corners = obstacle.center + (signs * obstacle.size / 2) @ obstacle.axes.T
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    return [_tiles(*corners[face]) for face in faces]


@obstacle_meshes.register
def _(obstacle: HalfPlane, limits):
    """A square of the boundary plane, as wide as the picture, centred below its middle;
    nothing if the plane is out of the picture."""
    low, high = limits
    middle = (low + high) / 2
    n = obstacle.normal
    height = (middle - obstacle.point) @ n
    if abs(height) > 0.5 * np.linalg.norm(high - low):
        return []
    centre = middle - height * n
    e1 = perpendicular(n)
    e2 = np.cross(n, e1)
    reach = 0.5 * float(np.max(high - low))
    square = [centre + reach * (a * e1 + b * e2) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return [_tiles(*square)]
