"""sim3d: mass-spring simulation of deformable surfaces in 3D, after Nedel's paper.

The package holds the dimension-free core that both front ends build on (:mod:`sim3d.core`:
the surface, the force terms, the constraints, the integrators, scene files, the run loop,
rendering and the command line) and, beside it, the 3D front end: its solids
(:mod:`sim3d.solids`), its wind (:mod:`sim3d.wind`) and its pictures (:mod:`sim3d.render3d`),
handed to the core in :data:`sim3d.frontend.FRONT_END`. ``sim2d`` is the other front end.

    >>> import sim3d
    >>> run = sim3d.simulate(sim3d.load_scene("paper-5x5-3d").replace(duration=1.0))
    >>> run.x.shape
    (11, 5, 5, 3)

Drawing loads matplotlib and imageio only when a picture is made.
"""

from .core import scene as _scene
from .core import trajectory as _trajectory
from .core.errors import BlowUpError, SceneError, SimulationError
from .core.scene import Scene
from .core.simulate import build_model, simulate
from .core.static import solve_static
from .core.trajectory import Trajectory
from .frontend import FRONT_END

__all__ = [
    "FRONT_END", "SCENE_DIR", "BlowUpError", "Scene", "SceneError", "SimulationError", "Trajectory",
    "build_model", "compare", "load_scene", "load_trajectory", "parse_scene", "plot_energy", "save_gif", "save_png",
    "show", "simulate", "solve_static", "view",
]

#: The scenes that ship with sim3d.
SCENE_DIR = FRONT_END.scene_dir


def load_scene(scene) -> Scene:
    """A shipped 3D scene by name (see ``sim3d list``), or a scene file by path."""
    return _scene.load_scene(scene, FRONT_END)


def parse_scene(data: dict, source: str = "<scene>") -> Scene:
    """A 3D scene from its values, as read from TOML (see :func:`sim3d.core.scene.parse_scene`)."""
    return _scene.parse_scene(data, source, FRONT_END)


def load_trajectory(path) -> Trajectory:
    """A saved run of a 3D scene (see :meth:`Trajectory.save`)."""
    return _trajectory.load_trajectory(path, FRONT_END)


def save_png(trajectory, path, times=None, **options):
    """Panels of the run at ``times`` [s], side by side (see :func:`sim3d.apps.render.save_png`)."""
    from .apps import render  # matplotlib loads only when a picture is drawn
    render.save_png(trajectory, path, times, **options)


def save_gif(trajectory, path, **options):
    """An animated GIF of the run (see :func:`sim3d.apps.render.save_gif`)."""
    from .apps import render  # matplotlib loads only when a picture is drawn
    return render.save_gif(trajectory, path, **options)


def show(trajectory, **options):
    """The run as an inline animation in a notebook (see :func:`sim3d.apps.render.show`)."""
    from .apps import render  # matplotlib loads only when a picture is drawn
    return render.show(trajectory, **options)


def compare(trajectories, **options):
    """Several runs side by side in one animation (see :func:`sim3d.apps.render.compare`)."""
    from .apps import render  # matplotlib loads only when a picture is drawn
    return render.compare(trajectories, **options)


def plot_energy(trajectory, **options):
    """A picture of the run's energies over time, which a notebook shows inline; its
    ``figure`` is the matplotlib figure (see :func:`sim3d.apps.render.energy_figure`)."""
    from .apps import render  # matplotlib loads only when a picture is drawn
    return render.Picture(render.energy_figure(trajectory, **options))


def view(scene, *, frames=None, screenshot=None, block=True, world=None):
    """Open the live window on a scene (a :class:`Scene`, or a name or path as for
    :func:`load_scene`): play, pause, drag points, change km, kc, damping, gravity, dt and the
    integrator as it runs (see :mod:`sim3d.apps.viewer`). Returns the
    :class:`~sim3d.apps.viewer.Viewer` once the window is closed (at once with ``block=False``,
    as in a notebook with an interactive backend); ``frames``: close after that many;
    ``screenshot``: a PNG of the window as last drawn; ``world``: the recipe of the scene's
    moving bodies, if not the scene's own (``sim2d.view`` passes the bodies of a user's own space)."""
    from .apps.live import LiveRun
    from .apps.viewer import open_window  # matplotlib's window loads only here
    scene = scene if isinstance(scene, Scene) else _scene.load_scene(scene, FRONT_END)
    return open_window(LiveRun(scene, world), frames=frames, screenshot=screenshot, block=block)
