"""Pictures of a run: a PNG of a few moments side by side, and an animated GIF.

Drawing depends on the trajectory alone, never on the simulation: each front end's drawing
module (``scene.front_end.drawing()``: :mod:`sim2d.render2d`, :mod:`sim3d.render3d`) says how
one frame shows one sample, and this module lays frames out and writes files. Every frame of
a run shares the same axes, so that panels and frames compare. Figures are drawn on their own
Agg canvas, without pyplot: no display is needed, and the user's matplotlib backend is left
as it was.

A drawing module has ``PROJECTION`` (None or "3d"), ``limits(trajectory) -> (low, high)`` and
``Frame(ax, trajectory, limits)`` whose ``show(k)`` draws sample ``k``.
"""

import io

import imageio.v3 as iio
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..core.atomic import atomic_path, signals_held
from ..core.errors import one_line
from ..core.trajectory import Trajectory

__all__ = ["Animation", "Picture", "compare", "default_times", "energy_figure", "grown_limits", "padded",
           "save_energy_png", "save_gif", "save_png", "show", "surface_points", "time_decimals"]

#: How each energy of a run is drawn over time: its label and colour.
ENERGY_LINES = {"kinetic": ("kinetic", "#d62728"), "gravitational": ("gravitational", "#2ca02c"),
                "elastic": ("elastic (springs)", "#1f77b4"), "curvature": ("curvature (angular springs)", "#9467bd"),
                "gas": ("gas (inside a box)", "#17becf"),
                "bodies": ("rigid bodies", "#ff7f0e"), "total": ("total", "#000000"),
                "plastic": ("taken by plastic flow", "#c49c94"), "fracture": ("taken by broken springs", "#f7b6d2")}


def surface_points(trajectory: Trajectory) -> np.ndarray:
    """Every present point of every sample, (n, dim)."""
    present = trajectory.scene.point_masks()[0]
    return trajectory.x[:, present].reshape(-1, trajectory.scene.dim)


def padded(low: np.ndarray, high: np.ndarray, spacing: float, margin: float = 0.08):
    """Axis limits around the box (low, high), with a margin; no axis thinner than a fifth of
    the largest, so that a flat sheet's axis stays readable."""
    size = max(float(np.max(high - low)), spacing)
    middle, half = (low + high) / 2, np.maximum((high - low) / 2, 0.1 * size) + margin * size
    return middle - half, middle + half


def grown_limits(limits, points: np.ndarray, spacing: float):
    """Limits (low, high) grown to hold ``points`` (n, dim) with room to spare (a quarter of
    their size more), or None if they hold them already."""
    low, high = limits
    points = points[np.isfinite(points).all(axis=1)]
    if not len(points) or (np.all(points.min(axis=0) >= low) and np.all(points.max(axis=0) <= high)):
        return None
    return padded(np.minimum(points.min(axis=0), low), np.maximum(points.max(axis=0), high), spacing, margin=0.25)


def _drawing(trajectory: Trajectory):
    return trajectory.scene.front_end.drawing()


def _pace(trajectory: Trajectory, fps: float, speed: float, max_frames: int) -> tuple[float, int]:
    """(time between samples [s], samples a frame) of an animation played ``speed`` times real
    time: at most ``fps`` frames a second of playback and ``max_frames`` in all."""
    period = trajectory.t[1] - trajectory.t[0] if trajectory.t.size > 1 else 1.0
    every = max(1, round(speed / (fps * period)), int(np.ceil(trajectory.t.size / max_frames)))
    return period, every


def _frame(ax, trajectory: Trajectory):
    """A frame of the run's own drawing on ``ax``, with the limits that hold all of the run."""
    drawing = _drawing(trajectory)
    return drawing.Frame(ax, trajectory, drawing.limits(trajectory))


def _figure(drawing, panels: int, size: float, dpi: int):
    fig = Figure(figsize=(size * panels, size), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, panels, subplot_kw={"projection": drawing.PROJECTION}, squeeze=False)
    return fig, list(axes[0])


def time_decimals(interval: float) -> int:
    """Decimals that show times ``interval`` [s] apart without two alike: the fewest that resolve
    the interval, and one more where it is not a whole number of them (1.5 s, 1/30 s)."""
    fewest = max(0, int(np.ceil(-np.log10(interval) - 1e-9)))
    exact = abs(interval * 10**fewest - round(interval * 10**fewest)) <= 1e-6
    return fewest if exact else fewest + 1


def default_times(trajectory: Trajectory) -> list[float]:
    """The start, the middle and the end of the run [s]."""
    end = float(trajectory.t[-1])
    return [0.0, end / 2, end]


def save_png(trajectory: Trajectory, path, times=None, *, size=4.0, dpi=100, title=None, labels=None) -> None:
    """Panels side by side, one per time in ``times`` [s] (nearest sample; default: start,
    middle and end), each titled with it (or with ``labels``); ``title`` (default: the
    scene's name) above them."""
    times = default_times(trajectory) if times is None else times
    drawing = _drawing(trajectory)
    fig, axes = _figure(drawing, len(times), size, dpi)
    limits = drawing.limits(trajectory)
    for n, (ax, time) in enumerate(zip(axes, times)):
        k = trajectory.sample_at(time)
        drawing.Frame(ax, trajectory, limits).show(k)
        ax.set_title(labels[n] if labels else f"t = {trajectory.t[k]:g} s", parse_math=False)
    fig.suptitle(one_line(title or trajectory.scene.name), parse_math=False)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")


def save_energy_png(trajectory: Trajectory, path, *, size=6.0, dpi=100) -> None:
    """The run's energies over time [J], each kind the run has and their total, in one plot."""
    fig = energy_figure(trajectory, size=size, dpi=dpi)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")


def energy_figure(trajectory: Trajectory, *, size=6.0, dpi=100) -> Figure:
    """A figure of the run's energies over time [J] (a notebook shows it inline)."""
    fig = Figure(figsize=(1.4 * size, 0.6 * size), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    own = {kind: (kind, None) for kind in trajectory.energy if kind not in ENERGY_LINES}    # a term of one's own
    for kind, (label, colour) in {**ENERGY_LINES, **own}.items():
        values = trajectory.energy.get(kind)
        if values is not None and (kind == "total" or np.any(values)):
            ax.plot(trajectory.t, values, color=colour, lw=2.0 if kind == "total" else 1.2, label=label)
    if "plastic" in trajectory.energy:             # what the springs took, back on the total: it balances
        taken = trajectory.energy["plastic"] + trajectory.energy["fracture"]
        ax.plot(trajectory.t, trajectory.energy["total"] + taken, color="#000000", lw=1.2, ls="--",
                label="total + taken by the springs")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_title(f"{one_line(trajectory.scene.name)}: energy ({trajectory.scene.integrator})", parse_math=False)
    fig.legend(loc="outside right upper", fontsize="small")
    ax.grid(alpha=0.3)
    return fig


def save_gif(trajectory: Trajectory, path, *, fps=20.0, speed=1.0, max_frames=300, size=4.0, dpi=80,
             colors=256, progress=None) -> int:
    """An animated GIF of the run, played ``speed`` times faster than real time; returns how
    many frames it has.

    Frames are samples of the run, at most ``fps`` per second of playback (fewer when the run
    is sampled more coarsely) and at most ``max_frames`` in all; ``colors`` (a power of 2,
    at most 256) makes the file smaller; ``progress`` is told of each frame drawn (a progress
    bar's ``update``).
    """
    period, every = _pace(trajectory, fps, speed, max_frames)
    drawing = _drawing(trajectory)
    fig, (ax,) = _figure(drawing, 1, size, dpi)
    frame = _frame(ax, trajectory)
    title = ax.set_title("", parse_math=False)    # a scene's name is plain text, "$" and all
    images = []
    decimals = time_decimals(every * period)
    for k in range(0, trajectory.t.size, every):
        frame.show(k)
        title.set_text(f"{one_line(trajectory.scene.name)}   t = {trajectory.t[k]:.{decimals}f} s")
        fig.canvas.draw()
        images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        if progress is not None:
            progress(1)
    with signals_held():                         # Pillow, interrupted, fails with an error of its own
        gif = iio.imwrite("<bytes>", np.stack(images), extension=".gif", duration=1000 * every * period / speed,
                          loop=0, bits=int(np.log2(colors)))
    with atomic_path(path) as tmp:               # encoded in memory first: a full disk fails cleanly here
        tmp.write_bytes(gif)
    return len(images)


class Picture:
    """A figure for a notebook: Jupyter shows it inline (a PNG), whatever matplotlib's backend."""

    def __init__(self, figure: Figure):
        self.figure = figure

    def _repr_png_(self) -> bytes:
        buffer = io.BytesIO()
        self.figure.savefig(buffer, format="png")
        return buffer.getvalue()


class Animation:
    """An animation for a notebook: Jupyter shows it inline (HTML and JavaScript, from
    matplotlib's ``to_jshtml``); ``html`` is the page itself."""

    def __init__(self, html: str, frames: int):
        self.html, self.frames = html, frames

    def _repr_html_(self) -> str:
        return self.html


def show(trajectory: Trajectory, *, fps=15.0, speed=1.0, max_frames=80, size=4.0, dpi=72) -> Animation:
    """The run as an inline animation for a notebook, played ``speed`` times real time."""
    return compare([trajectory], fps=fps, speed=speed, max_frames=max_frames, size=size, dpi=dpi)


def compare(trajectories, *, labels=None, fps=15.0, speed=1.0, max_frames=80, size=4.0, dpi=72) -> Animation:
    """Several runs side by side in one animation, frame by frame at the same times (say, one
    scene with two integrators); ``labels`` titles each (default: its integrator)."""
    from matplotlib.animation import FuncAnimation  # only for notebooks
    trajectories = list(trajectories)
    if not trajectories:
        raise ValueError("compare needs at least one run")
    first = trajectories[0]
    period, every = _pace(first, fps, speed, max_frames)
    times = first.t[::every]
    drawing = _drawing(first)
    fig, axes = _figure(drawing, len(trajectories), size, dpi)
    frames = [_frame(ax, run) for ax, run in zip(axes, trajectories)]
    names = labels or [run.scene.integrator for run in trajectories]
    decimals = time_decimals(every * period)

    def draw(n):
        for ax, frame, run, name in zip(axes, frames, trajectories, names):
            frame.show(run.sample_at(times[n]))
            ax.set_title(f"{name}   t = {times[n]:.{decimals}f} s", parse_math=False)

    animation = FuncAnimation(fig, draw, frames=len(times), interval=1000 * every * period / speed)
    return Animation(animation.to_jshtml(default_mode="loop"), len(times))
