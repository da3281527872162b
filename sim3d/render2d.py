"""2D pictures: the surface as its springs and points, obstacles as filled shapes.

Structural springs (rows and columns) are dark, shear springs (diagonals) light, mass points
are dots and fixed points red triangles, like a net pinned to a board.
"""

import functools

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Polygon

from .grid import spring_families
from .obstacles import HalfPlane

__all__ = ["Frame2D", "draw_obstacle_2d"]

STRUCTURAL, SHEAR, POINTS, FIXED = "#1f3b73", "#9bb0d6", "#1f3b73", "#d62728"


class Frame2D:
    """One axes showing a 2D surface; ``show(x)`` draws it at positions x (rows, cols, 2)."""

    def __init__(self, ax, scene, obstacles, limits):
        self.ax = ax
        self.present, self.fixed = scene.point_masks()
        present = self.present.reshape(-1)
        self.springs = [(f, f.inside & present[f.start] & present[f.end])
                        for f in spring_families(scene.rows, scene.cols)]
        for obstacle in obstacles:
            draw_obstacle_2d(obstacle, ax, limits)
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

    def show(self, x: np.ndarray) -> None:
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
    ax.add_patch(Polygon(corners, closed=True, facecolor="#cccccc", edgecolor="#555555", zorder=1))
