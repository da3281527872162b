"""sim2d: the paper's validation in two dimensions, on the shared core of :mod:`sim3d.core`.

The forces, constraints, integrators, scene files and rendering are the core's, written once
for any dimension; sim2d is a front end (:data:`sim2d.frontend.FRONT_END`): its shipped 2D
scenes, and pymunk shapes as obstacles (:mod:`sim2d.rigid`): static, kinematic and dynamic
bodies, from a scene file's ``[[obstacles]]`` tables or from a ``pymunk.Space`` of your own.

    >>> import sim2d
    >>> run = sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=1.0))
    >>> run.x.shape
    (11, 5, 5, 2)

Your own space: every shape in it is an obstacle, and pymunk moves its bodies (each run moves
a copy of them: your space is left as it was).

    >>> import pymunk
    >>> space = pymunk.Space()
    >>> space.gravity = (0.0, -9.81)
    >>> space.add(pymunk.Segment(space.static_body, (-1.0, -1.2), (2.0, -1.2), 0.0))
    >>> run = sim2d.simulate(sim2d.load_scene("hanging-cloth").replace(fixed=[], duration=0.5), space=space)
    >>> round(float(run.x[-1][..., 1].min()), 6)     # it fell onto the thin wall, not through it
    -1.2
"""

from sim3d.apps.api import compare, plot_energy, save_gif, save_png, show
from sim3d.apps.api import view as _view
from sim3d.core import scene as _scene
from sim3d.core import simulate as _simulate
from sim3d.core import trajectory as _trajectory
from sim3d.core.errors import BlowUpError, SceneError, SimulationError
from sim3d.core.scene import Scene
from sim3d.core.static import solve_static
from sim3d.core.trajectory import Trajectory

from .frontend import FRONT_END
from .rigid_scene import build_world

__all__ = [
    "FRONT_END", "SCENE_DIR", "BlowUpError", "Scene", "SceneError", "SimulationError", "Trajectory",
    "build_model", "build_world", "compare", "load_scene", "load_trajectory", "parse_scene", "plot_energy",
    "save_gif", "save_png", "show", "simulate", "solve_static", "view",
]

#: The scenes that ship with sim2d.
SCENE_DIR = FRONT_END.scene_dir


def load_scene(scene) -> Scene:
    """A shipped 2D scene by name (see ``sim2d list``), or a scene file by path."""
    return _scene.load_scene(scene, FRONT_END)


def parse_scene(data: dict, source: str = "<scene>") -> Scene:
    """A 2D scene from its values, as read from TOML (see :func:`sim3d.core.scene.parse_scene`)."""
    return _scene.parse_scene(data, source, FRONT_END)


def load_trajectory(path) -> Trajectory:
    """A saved run of a 2D scene (see :meth:`Trajectory.save`)."""
    return _trajectory.load_trajectory(path, FRONT_END)


def build_model(scene: Scene, space=None, forces=()):
    """The model of a 2D scene; with ``space`` (a ``pymunk.Space``), its shapes are obstacles
    too, and each run moves a copy of its bodies along with the scene's; ``forces``: functions
    of the surface that make more force terms (one's own: see :mod:`sim3d.core.forces.base`)."""
    return _simulate.build_model(scene, build_world(scene, space) if space is not None else None, forces)


def simulate(scene: Scene, model=None, space=None, timers=None, progress=None) -> Trajectory:
    """Run a 2D scene (see :func:`sim3d.core.simulate.simulate`), with the shapes of ``space``
    as obstacles (or give ``build_model(scene, space)`` as ``model``: not both)."""
    if model is not None and space is not None:
        raise ValueError("give simulate a space or a model built with it (build_model(scene, space)), not both")
    return _simulate.simulate(scene, model or build_model(scene, space), timers, progress)


def view(scene, *, space=None, frames=None, screenshot=None, block=True):
    """Open the live window on a 2D scene (a :class:`Scene`, or a name or path as for
    :func:`load_scene`), with the shapes of ``space`` (a ``pymunk.Space``) as obstacles if
    given; the other options as for :func:`sim3d.apps.api.view`."""
    scene = scene if isinstance(scene, Scene) else load_scene(scene)
    return _view(scene, frames=frames, screenshot=screenshot, block=block,
                 world=build_world(scene, space) if space is not None else None)
