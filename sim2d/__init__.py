"""sim2d: the paper's validation in two dimensions, on the shared core of :mod:`sim3d`.

The forces, constraints, integrators, scene files and rendering are sim3d's, written once
for any dimension; sim2d adds its shipped 2D scenes (and, later, pymunk shapes as
obstacles).

    >>> import sim2d
    >>> run = sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=1.0))
    >>> run.x.shape
    (11, 5, 5, 2)
"""

from pathlib import Path

from sim3d import (BlowUpError, Scene, SceneError, SimulationError, Trajectory, build_model,
                   load_trajectory, parse_scene, save_gif, save_png, simulate, solve_static)
from sim3d.scene import load_scene as _load_scene

__all__ = [
    "SCENE_DIR", "BlowUpError", "Scene", "SceneError", "SimulationError", "Trajectory",
    "build_model", "load_scene", "load_trajectory", "parse_scene", "save_gif", "save_png", "simulate",
    "solve_static",
]

#: The scenes that ship with sim2d.
SCENE_DIR = Path(__file__).parent / "scenes"


def load_scene(scene) -> Scene:
    """A shipped 2D scene by name (see ``sim2d list``), or a scene file by path."""
    return _load_scene(scene, SCENE_DIR)
