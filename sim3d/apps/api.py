"""The functions both front ends give their users for pictures and the live window, the same
for a 2D and a 3D run (a run and a scene carry the front end that draws them). matplotlib and
imageio load only when one is called."""

from ..core.scene import Scene

__all__ = ["compare", "plot_energy", "save_gif", "save_png", "show", "view"]


def save_png(trajectory, path, times=None, **options):
    """Panels of the run at ``times`` [s], side by side (see :func:`sim3d.apps.render.save_png`)."""
    from . import render
    render.save_png(trajectory, path, times, **options)


def save_gif(trajectory, path, **options):
    """An animated GIF of the run (see :func:`sim3d.apps.render.save_gif`)."""
    from . import render
    return render.save_gif(trajectory, path, **options)


def show(trajectory, **options):
    """The run as an inline animation in a notebook (see :func:`sim3d.apps.render.show`)."""
    from . import render
    return render.show(trajectory, **options)


def compare(trajectories, **options):
    """Several runs side by side in one animation (see :func:`sim3d.apps.render.compare`)."""
    from . import render
    return render.compare(trajectories, **options)


def plot_energy(trajectory, **options):
    """A picture of the run's energies over time, which a notebook shows inline; its
    ``figure`` is the matplotlib figure (see :func:`sim3d.apps.render.energy_figure`)."""
    from . import render
    return render.Picture(render.energy_figure(trajectory, **options))


def view(scene: Scene, *, frames=None, screenshot=None, block=True, world=None, window=None, scale=None,
         size=None):
    """Open the live window on ``scene``: play, pause, drag points, change km, kc, damping,
    gravity, dt and the integrator as it runs (see :mod:`sim3d.apps.gl_window`). Returns the
    window once it is closed (at once with ``block=False``: the window is left to the running
    Qt event loop); its ``summary()`` says what it reached. ``frames``: close after that many;
    ``screenshot``: a PNG of the window as last drawn; ``world``: the recipe of the scene's
    moving bodies, if not the scene's own (``sim2d.view`` passes the bodies of a user's own
    space); ``window``: "qt" (the default where installed) or "matplotlib" (no Qt or OpenGL
    needed; also in a notebook with an interactive matplotlib backend); ``scale``, ``size``:
    the Qt window's text size and (width, height) in pixels."""
    from .display import has_qt
    from .live import LiveRun
    if (window or ("qt" if has_qt() else "matplotlib")) == "qt":
        from .gl_window import open_window
        return open_window(LiveRun(scene, world), frames=frames, screenshot=screenshot, block=block, scale=scale,
                           size=size)
    from .viewer import open_window  # matplotlib's window loads only here
    return open_window(LiveRun(scene, world), frames=frames, screenshot=screenshot, block=block)
