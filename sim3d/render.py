"""Pictures of a run: a PNG of a few moments side by side, and an animated GIF.

2D runs are drawn in the plane (:mod:`sim3d.render2d`), 3D runs in perspective with ``y`` up
and the scene's camera (:mod:`sim3d.render3d`), with the obstacles. Every frame of a run
shares the same axes, so that panels and frames compare. Rendering uses matplotlib's Agg
backend: no display is needed.
"""

import matplotlib

matplotlib.use("Agg")

import imageio.v3 as iio  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .atomic import atomic_path  # noqa: E402
from .obstacles import HalfPlane  # noqa: E402
from .render2d import BodyDrawing, Frame2D  # noqa: E402
from .render3d import Frame3D, obstacle_meshes  # noqa: E402
from .simulate import build_obstacle  # noqa: E402
from .trajectory import Trajectory  # noqa: E402

__all__ = ["save_gif", "save_png"]


def _limits(trajectory: Trajectory, obstacles, bodies, margin=0.08):
    """Axis limits holding every point of every sample, every finite 3D solid and every 2D
    rigid body wherever it goes, with a margin."""
    points = [trajectory.x[:, trajectory.scene.point_masks()[0]].reshape(-1, trajectory.scene.dim)]
    points += [body.moved(body.outline, pose) for n, body in enumerate(bodies) for pose in trajectory.poses[:, n]]
    if trajectory.scene.dim == 3:
        points += [mesh.reshape(-1, 3) for o in obstacles if not isinstance(o, HalfPlane)
                   for mesh in obstacle_meshes(o, None)]
    points = np.concatenate(points)
    low, high = points.min(axis=0), points.max(axis=0)
    if trajectory.scene.dim == 3:   # and the part of a floor (or wall) right under the surface, if near
        middle, size = (low + high) / 2, float(np.max(high - low))
        for o in obstacles:
            if isinstance(o, HalfPlane) and abs((middle - o.point) @ o.normal) < size:
                foot = middle - ((middle - o.point) @ o.normal) * o.normal
                low, high = np.minimum(low, foot), np.maximum(high, foot)
    size = max(float(np.max(high - low)), trajectory.scene.spacing)
    # no axis thinner than a fifth of the largest, so a flat sheet's axis stays readable
    middle, half = (low + high) / 2, np.maximum((high - low) / 2, 0.1 * size) + margin * size
    return middle - half, middle + half


def _frames(trajectory: Trajectory, axes):
    """One frame per axes, drawing the run's surface and obstacles on shared limits."""
    scene = trajectory.scene
    obstacles = [build_obstacle(o) for o in scene.fixed_solids()]
    rigid = scene.rigid_bodies()
    bodies = [BodyDrawing(spec, pose) for spec, pose in zip(rigid, trajectory.poses[0])] if rigid else []
    limits = _limits(trajectory, obstacles, bodies)
    if scene.dim == 3:
        return [Frame3D(ax, scene, obstacles, limits) for ax in axes]
    return [Frame2D(ax, scene, obstacles, limits, bodies) for ax in axes]


def _shown(trajectory: Trajectory, k: int) -> tuple:
    """What a frame shows of sample k: the positions, and the bodies' poses if any."""
    return (trajectory.x[k],) if trajectory.poses is None else (trajectory.x[k], trajectory.poses[k])


def _figure(trajectory: Trajectory, panels: int, size: float, dpi: int):
    projection = "3d" if trajectory.scene.dim == 3 else None
    fig, axes = plt.subplots(1, panels, figsize=(size * panels, size), dpi=dpi, layout="constrained",
                             subplot_kw={"projection": projection}, squeeze=False)
    return fig, list(axes[0])


def save_png(trajectory: Trajectory, path, times, *, size=4.0, dpi=100, title=None, labels=None) -> None:
    """Panels side by side, one per time in ``times`` [s] (nearest sample), each titled with it
    (or with ``labels``); ``title`` (default: the scene's name) above them."""
    fig, axes = _figure(trajectory, len(times), size, dpi)
    try:
        for n, (ax, frame, time) in enumerate(zip(axes, _frames(trajectory, axes), times)):
            k = trajectory.sample_at(time)
            frame.show(*_shown(trajectory, k))
            ax.set_title(labels[n] if labels else f"t = {trajectory.t[k]:g} s")
        fig.suptitle(title or trajectory.scene.name)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)


def save_gif(trajectory: Trajectory, path, *, fps=20.0, speed=1.0, max_frames=300, size=4.0, dpi=80,
             colors=256) -> int:
    """An animated GIF of the run, played ``speed`` times faster than real time; returns how
    many frames it has.

    Frames are samples of the run, at most ``fps`` per second of playback (fewer when the run
    is sampled more coarsely) and at most ``max_frames`` in all; ``colors`` (a power of 2,
    at most 256) makes the file smaller.
    """
    period = trajectory.t[1] - trajectory.t[0] if trajectory.t.size > 1 else 1.0
    every = max(1, round(speed / (fps * period)), int(np.ceil(trajectory.t.size / max_frames)))
    fig, (ax,) = _figure(trajectory, 1, size, dpi)
    try:
        (frame,) = _frames(trajectory, [ax])
        title = ax.set_title("")
        images = []
        for k in range(0, trajectory.t.size, every):
            frame.show(*_shown(trajectory, k))
            title.set_text(f"{trajectory.scene.name}   t = {trajectory.t[k]:.1f} s")
            fig.canvas.draw()
            images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        with atomic_path(path) as tmp:
            iio.imwrite(tmp, np.stack(images), extension=".gif", duration=1000 * every * period / speed, loop=0,
                        bits=int(np.log2(colors)))
        return len(images)
    finally:
        plt.close(fig)
