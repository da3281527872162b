"""sim3d: mass-spring simulation of deformable surfaces, after Nedel's paper.

This package owns the dimension-generic core that ``sim2d`` builds on: the surface model
(:mod:`.surface`, :mod:`.grid`), the force terms (:mod:`.forces`), the constraints
(:mod:`.constraints`, :mod:`.obstacles`), the integrators, scene files, the run loop,
rendering and the command line. Nothing in it depends on the dimension; ``sim3d`` itself
runs ``dim = 3`` scenes.

    >>> import sim3d
    >>> run = sim3d.simulate(sim3d.load_scene("paper-5x5-3d").replace(duration=1.0))
    >>> run.x.shape
    (11, 5, 5, 3)
"""

from pathlib import Path

from .errors import BlowUpError, SceneError, SimulationError
from .scene import Scene, parse_scene
from .scene import load_scene as _load_scene
from .simulate import build_model, simulate
from .static import solve_static
from .trajectory import Trajectory, load_trajectory

__all__ = [
    "SCENE_DIR", "BlowUpError", "Scene", "SceneError", "SimulationError", "Trajectory",
    "build_model", "load_scene", "load_trajectory", "parse_scene", "save_gif", "save_png", "simulate",
    "solve_static",
]

#: The scenes that ship with sim3d.
SCENE_DIR = Path(__file__).parent / "scenes"


def load_scene(scene) -> Scene:
    """A shipped 3D scene by name (see ``sim3d list``), or a scene file by path."""
    return _load_scene(scene, SCENE_DIR)


def save_png(trajectory, path, times, **options):
    """Panels of the run at ``times`` [s], side by side (see :func:`sim3d.render.save_png`)."""
    from .render import save_png
    save_png(trajectory, path, times, **options)


def save_gif(trajectory, path, **options):
    """An animated GIF of the run (see :func:`sim3d.render.save_gif`)."""
    from .render import save_gif
    save_gif(trajectory, path, **options)
