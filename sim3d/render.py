"""Pictures of a run: a PNG of a few moments side by side, and an animated GIF.

The surface is drawn as its springs — structural springs (rows and columns) dark, shear
springs (diagonals) light — with its mass points, fixed points marked in red, and the
obstacles. Every frame of a run shares the same axes, so that panels and frames compare.
2D runs are drawn in the plane; 3D runs in perspective with ``y`` up, as in the scenes.
Rendering uses matplotlib's Agg backend: no display is needed.
"""

import functools

import matplotlib

matplotlib.use("Agg")

import imageio.v3 as iio  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from .atomic import atomic_path  # noqa: E402
from .grid import spring_families  # noqa: E402
from .obstacles import HalfPlane  # noqa: E402
from .simulate import build_obstacle  # noqa: E402
from .trajectory import Trajectory  # noqa: E402

__all__ = ["draw_obstacle", "save_gif", "save_png"]

STRUCTURAL, SHEAR, POINTS, FIXED = "#1f3b73", "#9bb0d6", "#1f3b73", "#d62728"


class _Frame:
    """One axes showing the surface at one sample; ``show(k)`` moves it to sample ``k``."""

    def __init__(self, ax, trajectory: Trajectory, limits):
        scene = trajectory.scene
        self.trajectory, self.ax, self.dim = trajectory, ax, scene.dim
        self.present, self.fixed = scene.point_masks()
        present = self.present.reshape(-1)
        self.springs = [(f, f.inside & present[f.start] & present[f.end])
                        for f in spring_families(scene.rows, scene.cols)]
        for obstacle in scene.obstacles:
            draw_obstacle(build_obstacle(obstacle), ax, limits)
        self.shear = self._lines(SHEAR, 0.8)
        self.structural = self._lines(STRUCTURAL, 1.4)
        self.points = ax.plot(*self._project(np.zeros((0, scene.dim))), "o", color=POINTS, ms=3.5, zorder=3)[0]
        self.pins = ax.plot(*self._project(np.zeros((0, scene.dim))), "^", color=FIXED, ms=8, zorder=4)[0]
        _set_limits(ax, limits, self.dim)

    def _lines(self, color, width):
        if self.dim == 2:
            lines = LineCollection([], colors=color, linewidths=width, zorder=2)
            self.ax.add_collection(lines)
        else:
            from mpl_toolkits.mplot3d.art3d import Line3DCollection
            lines = Line3DCollection([np.zeros((2, 3))], colors=color, linewidths=width)
            self.ax.add_collection3d(lines)
        return lines

    def _project(self, points):
        """Plot coordinates: (x, y) in 2D; (x, z, y) in 3D, so that y is drawn up."""
        return (points[:, 0], points[:, 1]) if self.dim == 2 else (points[:, 0], points[:, 2], points[:, 1])

    def show(self, k: int) -> None:
        x = self.trajectory.x[k].reshape(-1, self.dim)
        if self.dim == 3:
            x = x[:, [0, 2, 1]]
        for lines, diagonal in ((self.structural, False), (self.shear, True)):
            segments = [np.stack([x[f.start][mask], x[f.end][mask]], axis=1)
                        for f, mask in self.springs if f.is_diagonal == diagonal]
            lines.set_segments(np.concatenate(segments))
        points = self.trajectory.x[k]
        _set_points(self.points, points[self.present & ~self.fixed], self._project, self.dim)
        _set_points(self.pins, points[self.fixed], self._project, self.dim)


def _set_points(artist, points, project, dim):
    coords = project(points)
    artist.set_data(coords[0], coords[1])
    if dim == 3:
        artist.set_3d_properties(coords[2])


def _limits(trajectory: Trajectory, margin=0.08):
    """Axis limits holding every point of every sample, with a margin."""
    x = trajectory.x[:, trajectory.scene.point_masks()[0]]
    low, high = x.min(axis=(0, 1)), x.max(axis=(0, 1))
    pad = margin * max(float(np.max(high - low)), trajectory.scene.spacing)
    return low - pad, high + pad


def _set_limits(ax, limits, dim):
    low, high = limits
    if dim == 2:
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[2], high[2])
        ax.set_zlim(low[1], high[1])
        ax.set_box_aspect((high[0] - low[0], high[2] - low[2], high[1] - low[1]))
        ax.set_xlabel("x")
        ax.set_ylabel("z")
        ax.set_zlabel("y")


@functools.singledispatch
def draw_obstacle(obstacle, ax, limits) -> None:
    """Draw an obstacle on ``ax`` within ``limits``; register a function per obstacle type."""
    raise TypeError(f"no drawing for obstacle {type(obstacle).__name__}")


@draw_obstacle.register
def _(obstacle: HalfPlane, ax, limits):
    low, high = limits
    reach = 10 * float(np.max(high - low))
    n = obstacle.normal
    if n.size == 2:
        tangent = np.array([-n[1], n[0]])
        p = obstacle.point
        corners = [p + reach * tangent, p - reach * tangent, p - reach * (tangent + n), p + reach * (tangent - n)]
        ax.add_patch(Polygon(corners, closed=True, facecolor="#cccccc", edgecolor="#555555", zorder=1))
    # in 3D the half-plane is left undrawn: 3D solids and their drawing come with sim3d's scenes


def _figure(trajectory: Trajectory, panels: int, size: float, dpi: int):
    projection = "3d" if trajectory.scene.dim == 3 else None
    fig, axes = plt.subplots(1, panels, figsize=(size * panels, size), dpi=dpi, layout="constrained",
                             subplot_kw={"projection": projection}, squeeze=False)
    return fig, list(axes[0])


def save_png(trajectory: Trajectory, path, times, *, size=4.0, dpi=100, title=None) -> None:
    """Panels side by side, one per time in ``times`` [s] (nearest sample), each titled with it;
    ``title`` (default: the scene's name) above them."""
    fig, axes = _figure(trajectory, len(times), size, dpi)
    limits = _limits(trajectory)
    try:
        for ax, time in zip(axes, times):
            k = trajectory.sample_at(time)
            _Frame(ax, trajectory, limits).show(k)
            ax.set_title(f"t = {trajectory.t[k]:g} s")
        fig.suptitle(title or trajectory.scene.name)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)


def save_gif(trajectory: Trajectory, path, *, fps=20.0, speed=1.0, max_frames=300, size=4.0, dpi=80,
             colors=256) -> None:
    """An animated GIF of the run, played ``speed`` times faster than real time.

    Frames are samples of the run, at most ``fps`` per second of playback (fewer when the run
    is sampled more coarsely) and at most ``max_frames`` in all; ``colors`` (a power of 2,
    at most 256) makes the file smaller.
    """
    period = trajectory.t[1] - trajectory.t[0] if trajectory.t.size > 1 else 1.0
    every = max(1, round(speed / (fps * period)), int(np.ceil(trajectory.t.size / max_frames)))
    fig, (ax,) = _figure(trajectory, 1, size, dpi)
    try:
        frame = _Frame(ax, trajectory, _limits(trajectory))
        title = ax.set_title("")
        images = []
        for k in range(0, trajectory.t.size, every):
            frame.show(k)
            title.set_text(f"{trajectory.scene.name}   t = {trajectory.t[k]:.1f} s")
            fig.canvas.draw()
            images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        with atomic_path(path) as tmp:
            iio.imwrite(tmp, np.stack(images), extension=".gif", duration=1000 * every * period / speed, loop=0,
                        bits=int(np.log2(colors)))
    finally:
        plt.close(fig)
