"""2D pictures: the surface as its springs and points, obstacles as filled shapes.

Structural springs (rows and columns) are dark, shear springs (diagonals) light, mass points
are dots and fixed points red triangles, like a net pinned to a board. Rigid bodies are drawn
from their scene tables and moved to each sample's pose: static ones grey, kinematic ones
amber, dynamic ones coral, a circle with a spoke so that its turning shows.
"""

import functools

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Polygon

from .grid import spring_families
from .obstacles import HalfPlane
from .shapes2d import outline, rotation, shape_vertices

__all__ = ["BodyDrawing", "Frame2D", "draw_obstacle_2d"]

STRUCTURAL, SHEAR, POINTS, FIXED = "#1f3b73", "#9bb0d6", "#1f3b73", "#d62728"
SOLID, EDGE = "#cccccc", "#555555"
BODY_COLORS = {"static": SOLID, "kinematic": "#f4c27a", "dynamic": "#e8836b"}


class Frame2D:
    """One axes showing a 2D surface; ``show(x, poses)`` draws it at positions x (rows, cols, 2)
    and its rigid bodies at ``poses`` (bodies, 3)."""

    def __init__(self, ax, scene, obstacles, limits, bodies=()):
        """obstacles: solids that never move; bodies: :class:`BodyDrawing` of the rigid bodies."""
        self.ax = ax
        self.present, self.fixed = scene.point_masks()
        present = self.present.reshape(-1)
        self.springs = [(f, f.inside & present[f.start] & present[f.end])
                        for f in spring_families(scene.rows, scene.cols)]
        for obstacle in obstacles:
            draw_obstacle_2d(obstacle, ax, limits)
        self.bodies = [body.draw(ax) for body in bodies]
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

    def show(self, x: np.ndarray, poses: np.ndarray | None = None) -> None:
        for body, pose in zip(self.bodies, poses if poses is not None else []):
            body(pose)
        flat = x.reshape(-1, 2)
        for lines, diagonal in ((self.structural, False), (self.shear, True)):
            lines.set_segments(np.concatenate([np.stack([flat[f.start][mask], flat[f.end][mask]], axis=1)
                                               for f, mask in self.springs if f.is_diagonal == diagonal]))
        free = x[self.present & ~self.fixed]
        self.points.set_data(free[:, 0], free[:, 1])
        self.pins.set_data(x[self.fixed][:, 0], x[self.fixed][:, 1])


@functools.singledispatch
def draw_obstacle_2d(obstacle, ax, limits) -> None:
    """Draw a 2D obstacle on ``ax`` within ``limits``; register a function per obstacle type."""
    raise TypeError(f"no 2D drawing for obstacle {type(obstacle).__name__}")


@draw_obstacle_2d.register
def _(obstacle: HalfPlane, ax, limits):
    low, high = limits
    reach = 10 * float(np.max(high - low))
    n, p = obstacle.normal, obstacle.point
    tangent = np.array([-n[1], n[0]])
    corners = [p + reach * tangent, p - reach * tangent, p - reach * (tangent + n), p + reach * (tangent - n)]
    ax.add_patch(Polygon(corners, closed=True, facecolor=SOLID, edgecolor=EDGE, zorder=1))


class BodyDrawing:
    """A rigid shape table's outline, to be drawn moved from its first pose ``start`` to later ones."""

    def __init__(self, spec: dict, start: np.ndarray):
        self.spec, self.start = spec, np.asarray(start, float)
        vertices = shape_vertices(spec)
        self.outline = outline(vertices, spec.get("radius", 0.0))
        self.spoke = vertices[0] + [[0.0, 0.0], [spec["radius"], 0.0]] if spec["shape"] == "circle" else None

    def moved(self, points: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """``points`` (m, 2) carried by the body from its first pose to ``pose`` (x, y, angle)."""
        return (points - self.start[:2]) @ rotation(pose[2] - self.start[2]).T + pose[:2]

    def draw(self, ax):
        """Add it to ``ax``; returns the function that moves it to a pose."""
        color = BODY_COLORS[self.spec.get("body", "static")]
        patch = ax.add_patch(Polygon(self.outline, closed=True, facecolor=color, edgecolor=EDGE,
                                     linewidth=2.0 if len(self.outline) < 3 else 1.0, zorder=1))
        spoke = ax.plot(*self.spoke.T, color=EDGE, lw=1.0, zorder=1)[0] if self.spoke is not None else None

        def show(pose):
            patch.set_xy(self.moved(self.outline, pose))
            if spoke is not None:
                spoke.set_data(*self.moved(self.spoke, pose).T)
        return show
