"""2D pictures: the surface as its springs and points, obstacles as filled shapes.

The 2D front end's drawing module (see :mod:`sim3d.apps.render`). Structural springs (rows
and columns) are dark, shear springs (diagonals) light, mass points are dots and fixed points
red triangles, like a net pinned to a board; a spring that broke is not drawn. Rigid bodies
are drawn from their scene tables and moved to each sample's pose: static ones grey,
kinematic ones amber, dynamic ones coral, a circle with a spoke so that its turning shows.
"""

import functools

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Polygon

from sim3d.apps.render import grown_limits, padded, surface_points
from sim3d.core.grid import spring_families
from sim3d.core.obstacles import HalfPlane
from sim3d.core.trajectory import spring_arrays

from .shapes import rotation

__all__ = ["PROJECTION", "BodyDrawing", "Frame", "body_outlines", "draw_obstacle", "limits", "still_polygons"]

PROJECTION = None

STRUCTURAL, SHEAR, POINTS, FIXED = "#1f3b73", "#9bb0d6", "#1f3b73", "#d62728"
#: The live window's points and pins: dark greys, apart from its springs' blue-grey-red strain map.
LIVE_POINTS, LIVE_PINS = "#444444", "#111111"
SOLID, EDGE = "#cccccc", "#555555"
BODY_COLORS = {"static": SOLID, "kinematic": "#f4c27a", "dynamic": "#e8836b"}


def _bodies(trajectory) -> list:
    """A :class:`BodyDrawing` of each rigid body of the run, from its first pose."""
    return [BodyDrawing(table, pose) for table, pose in zip(trajectory.scene.bodies(), trajectory.poses[0])] \
        if trajectory.poses is not None else []


def limits(trajectory):
    """Axis limits holding every point of every sample and every rigid body wherever it goes."""
    points = [surface_points(trajectory)]
    points += [body.moved(body.outline, pose) for n, body in enumerate(_bodies(trajectory))
               for pose in trajectory.poses[:, n]]
    points = np.concatenate(points)
    return padded(points.min(axis=0), points.max(axis=0), trajectory.scene.spacing)


class Frame:
    """One axes showing a run's 2D surface, its solids and its rigid bodies; ``show(k)`` draws
    sample k (the surface at its positions, the bodies at their poses)."""

    def __init__(self, ax, trajectory, limits):
        self.ax, self.trajectory = ax, trajectory
        scene = trajectory.scene
        self.present, self.fixed = scene.point_masks()
        present = self.present.reshape(-1)
        self.springs = [(f, f.inside & present[f.start] & present[f.end])
                        for f in spring_families(scene.rows, scene.cols)]
        for obstacle in scene.solids():
            draw_obstacle(obstacle, ax, limits)
        self.bodies = [body.draw(ax) for body in _bodies(trajectory)]
        self.shear = ax.add_collection(LineCollection([], colors=SHEAR, linewidths=0.8, zorder=2))
        self.structural = ax.add_collection(LineCollection([], colors=STRUCTURAL, linewidths=1.4, zorder=2))
        self.points = ax.plot([], [], "o", color=POINTS, ms=3.5, zorder=3)[0]
        self.pins = ax.plot([], [], "^", color=FIXED, ms=8, zorder=4)[0]
        low, high = limits
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")

    def show(self, k: int) -> None:
        x, poses = self.trajectory.x[k], self.trajectory.poses
        for body, pose in zip(self.bodies, poses[k] if poses is not None else []):
            body(pose)
        flat = x.reshape(-1, 2)
        springs = self.springs
        if self.trajectory.springs is not None:           # broken springs are gone
            intact = spring_arrays(self.trajectory.springs["intact"][k], [f for f, _ in springs])
            springs = [(f, mask & alive) for (f, mask), alive in zip(springs, intact)]
        for lines, diagonal in ((self.structural, False), (self.shear, True)):
            lines.set_segments(np.concatenate([np.stack([flat[f.start][mask], flat[f.end][mask]], axis=1)
                                               for f, mask in springs if f.is_diagonal == diagonal]))
        free = x[self.present & ~self.fixed]
        self.points.set_data(free[:, 0], free[:, 1])
        self.pins.set_data(x[self.fixed][:, 0], x[self.fixed][:, 1])


@functools.singledispatch
def draw_obstacle(obstacle, ax, limits) -> None:
    """Draw a 2D solid on ``ax`` within ``limits``; register a function per obstacle type."""
    raise TypeError(f"no 2D drawing for obstacle {type(obstacle).__name__}")


@draw_obstacle.register
def _(obstacle: HalfPlane, ax, limits):
    ax.add_patch(Polygon(_half_plane(obstacle, limits), closed=True, facecolor=SOLID, edgecolor=EDGE, zorder=1))


def _half_plane(obstacle: HalfPlane, limits) -> np.ndarray:
    """A half-plane as a quadrilateral (4, 2) reaching far beyond ``limits``."""
    low, high = limits
    reach = 10 * float(np.max(high - low))
    n, p = obstacle.normal, obstacle.point
    tangent = np.array([-n[1], n[0]])
    return np.array([p + reach * tangent, p - reach * tangent, p - reach * (tangent + n), p + reach * (tangent - n)])


def still_polygons(scene, limits) -> list[np.ndarray]:
    """The scene's still solids as convex polygons (k, 2) [m], for a drawing of its own (the
    OpenGL window's): its half-planes (a 2D scene's other solids are rigid bodies)."""
    return [_half_plane(o, limits) for o in scene.solids() if isinstance(o, HalfPlane)]


def body_outlines(scene, start_poses):
    """The scene's rigid bodies for a drawing of its own: a function of their poses now that
    gives each body's outline there (m, 2), convex, its spoke (a circle's, else None) and its
    colour; ``start_poses`` their first poses (or None: no bodies)."""
    bodies = [BodyDrawing(table, pose) for table, pose in zip(scene.bodies(), start_poses)] \
        if start_poses is not None else []

    def now(poses):
        return [(body.moved(body.outline, pose), body.moved(body.spoke, pose) if body.spoke is not None else None,
                 BODY_COLORS[body.table.body]) for body, pose in zip(bodies, poses if poses is not None else [])]
    return now


class BodyDrawing:
    """A rigid body table's outline, to be drawn moved from its first pose ``start`` to later ones."""

    def __init__(self, table, start: np.ndarray):
        self.table, self.start = table, np.asarray(start, float)
        vertices = table.shape_vertices()
        self.outline = table.outline()
        self.spoke = vertices[0] + [[0.0, 0.0], [table.radius, 0.0]] if table.shape == "circle" else None

    def moved(self, points: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """``points`` (m, 2) carried by the body from its first pose to ``pose`` (x, y, angle)."""
        return (points - self.start[:2]) @ rotation(pose[2] - self.start[2]).T + pose[:2]

    def draw(self, ax):
        """Add it to ``ax``; returns the function that moves it to a pose."""
        color = BODY_COLORS[self.table.body]
        patch = ax.add_patch(Polygon(self.outline, closed=True, facecolor=color, edgecolor=EDGE,
                                     linewidth=2.0 if len(self.outline) < 3 else 1.0, zorder=1))
        spoke = ax.plot(*self.spoke.T, color=EDGE, lw=1.0, zorder=1)[0] if self.spoke is not None else None

        def show(pose):
            patch.set_xy(self.moved(self.outline, pose))
            if spoke is not None:
                spoke.set_data(*self.moved(self.spoke, pose).T)
        return show


class Live:
    """The live window's drawing of a 2D surface (see :mod:`sim3d.apps.viewer`): springs
    coloured by strain, points, pins, solids, and rigid bodies where they are now."""

    def __init__(self, ax, scene, limits, poses, band_colours):
        """limits: (low, high) to start with (they grow to hold the points); poses: the bodies'
        now (or None); band_colours: the colour of each band of strain, from most compressed to
        most stretched."""
        self.ax, self.scene, self.limits = ax, scene, limits
        for obstacle in scene.solids():
            draw_obstacle(obstacle, ax, self.limits)
        still = set(ax.get_children())
        self.bodies = [BodyDrawing(table, pose).draw(ax) for table, pose in zip(scene.bodies(), poses)] \
            if poses is not None else []
        # one line a band of strain, its springs split by gaps: a line draws far faster than a
        # collection of segments
        self.springs = [[ax.plot([], [], color=colour, lw=width, zorder=2, solid_capstyle="round")[0]
                         for colour in band_colours] for width in (2.0, 0.8)]
        self.points = ax.plot([], [], "o", color=LIVE_POINTS, ms=3.5, zorder=3)[0]
        self.pins = ax.plot([], [], "^", color=LIVE_PINS, ms=9, zorder=4)[0]
        self.held = ax.plot([], [], "o", mfc="none", mec=LIVE_PINS, ms=12, mew=1.5, zorder=5)[0]
        #: what changes from frame to frame (the window redraws only these)
        self.artists = [a for a in ax.get_children() if a not in still]
        self.fit(limits)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")

    def show(self, springs, free: np.ndarray, pins: np.ndarray, held, poses, hold: np.ndarray | None = None) -> bool:
        """springs: for the structural springs, then the shear springs, one polyline (n, 2) a
        band of strain (springs apart by rows of NaN); free, pins: (n, 2) positions; held: where
        the point the hand holds is (or None); poses: the bodies' now; hold: the points (n, 2) the
        axes' limits must hold, or None (while the mouse drags a point: a pixel must keep its
        meaning). Returns whether the limits grew (the whole window is then redrawn)."""
        for lines, bands in zip(self.springs, springs):
            for line, polyline in zip(lines, bands):
                line.set_data(polyline[:, 0], polyline[:, 1])
        self.points.set_data(free[:, 0], free[:, 1])
        self.pins.set_data(pins[:, 0], pins[:, 1])
        self.held.set_data(*([[held[0]], [held[1]]] if held is not None else [[], []]))
        for body, pose in zip(self.bodies, poses if poses is not None else []):
            body(pose)
        grown = grown_limits(self.limits, hold, self.scene.spacing) if hold is not None else None
        if grown is not None:
            self.fit(grown)
        return grown is not None

    def screen(self, x: np.ndarray) -> np.ndarray:
        """Where the points ``x`` (n, 2) are on the screen, in pixels."""
        return self.ax.transData.transform(x)

    def cursor(self, event, anchor: np.ndarray) -> np.ndarray:
        """The point of the surface's plane under the mouse [m]."""
        return self.ax.transData.inverted().transform((event.x, event.y))

    def fit(self, limits) -> None:
        """Show the world within ``limits`` (low, high)."""
        self.limits = limits
        low, high = limits
        self.ax.set_xlim(low[0], high[0])
        self.ax.set_ylim(low[1], high[1])
