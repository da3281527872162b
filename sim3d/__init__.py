"""sim3d: mass-spring simulation of deformable surfaces in 3D, after Nedel's paper.

The package holds the dimension-free simulator that both front ends build on
(:mod:`sim3d.core`: the surface, the force terms, the constraints, the integrators, scene files,
the run loop), the applications built on it (:mod:`sim3d.apps`: the command line, the live
window, pictures, the bench) and, beside them, the 3D front end: its solids
(:mod:`sim3d.solids`), its wind (:mod:`sim3d.wind`) and its pictures (:mod:`sim3d.render3d`),
handed to the core in :data:`sim3d.frontend.FRONT_END`. ``sim2d`` is the other front end: it
imports the core and the applications, and this module loads the 3D front end only when one
of its functions (or ``FRONT_END``, ``SCENE_DIR``) is used.

    >>> import sim3d
    >>> run = sim3d.simulate(sim3d.load_scene("paper-5x5-3d").replace(duration=1.0))
    >>> run.x.shape
    (11, 5, 5, 3)

Drawing loads matplotlib and imageio only when a picture is made.
"""

from .apps.api import compare, plot_energy, save_gif, save_png, show
from .apps.api import view as _view
from .core import scene as _scene
from .core import trajectory as _trajectory
from .core.errors import BlowUpError, SceneError, SimulationError
from .core.scene import Scene
from .core.simulate import build_model, simulate
from .core.static import solve_static
from .core.trajectory import Trajectory

__all__ = [
    "FRONT_END", "SCENE_DIR", "BlowUpError", "Scene", "SceneError", "SimulationError", "Trajectory",
    "build_model", "compare", "load_scene", "load_trajectory", "parse_scene", "plot_energy", "save_gif", "save_png",
    "show", "simulate", "solve_static", "view",
]


def __getattr__(name: str):
    """``FRONT_END`` and ``SCENE_DIR`` (the scenes that ship with sim3d), loaded when first asked for."""
    if name in ("FRONT_END", "SCENE_DIR"):
        from .frontend import FRONT_END
        return FRONT_END if name == "FRONT_END" else FRONT_END.scene_dir
    raise AttributeError(f"module 'sim3d' has no attribute {name!r}")


def _front_end():
    from .frontend import FRONT_END
    return FRONT_END


def load_scene(scene) -> Scene:
    """A shipped 3D scene by name (see ``sim3d list``), or a scene file by path."""
    return _scene.load_scene(scene, _front_end())


def parse_scene(data: dict, source: str = "<scene>") -> Scene:
    """A 3D scene from its values, as read from TOML (see :func:`sim3d.core.scene.parse_scene`)."""
    return _scene.parse_scene(data, source, _front_end())


def load_trajectory(path) -> Trajectory:
    """A saved run of a 3D scene (see :meth:`Trajectory.save`)."""
    return _trajectory.load_trajectory(path, _front_end())


def view(scene, *, frames=None, screenshot=None, block=True, world=None):
    """Open the live window on a scene (a :class:`Scene`, or a name or path as for
    :func:`load_scene`); the options as for :func:`sim3d.apps.api.view`."""
    scene = scene if isinstance(scene, Scene) else load_scene(scene)
    return _view(scene, frames=frames, screenshot=screenshot, block=block, world=world)
