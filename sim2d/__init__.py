"""sim2d: the paper's validation in two dimensions, on the shared core of :mod:`sim3d`.

The forces, constraints, integrators, scene files and rendering are sim3d's, written once
for any dimension; sim2d adds its shipped 2D scenes and pymunk shapes as obstacles
(:mod:`sim2d.rigid`): static, kinematic and dynamic bodies, from a scene file's
``[[obstacles]]`` tables or from a ``pymunk.Space`` of your own.

    >>> import sim2d
    >>> run = sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=1.0))
    >>> run.x.shape
    (11, 5, 5, 2)

Your own space: every shape in it is an obstacle, and pymunk moves its bodies.

    >>> import pymunk
    >>> space = pymunk.Space()
    >>> space.gravity = (0.0, -9.81)
    >>> space.add(pymunk.Segment(space.static_body, (-1.0, -1.2), (2.0, -1.2), 0.0))
    >>> run = sim2d.simulate(sim2d.load_scene("hanging-cloth").replace(fixed=[], duration=0.5), space=space)
    >>> round(float(run.x[-1][..., 1].min()), 6)     # it fell onto the thin wall, not through it
    -1.2
"""

from pathlib import Path

from sim3d import (BlowUpError, Scene, SceneError, SimulationError, Trajectory, load_trajectory, parse_scene,
                   save_gif, save_png, solve_static)
from sim3d import simulate as _simulate
from sim3d.scene import load_scene as _load_scene
from sim3d.simulate import WORLD_BUILDERS
from sim3d.simulate import build_model as _build_model

from .rigid_scene import build_world

__all__ = [
    "SCENE_DIR", "BlowUpError", "Scene", "SceneError", "SimulationError", "Trajectory",
    "build_model", "build_world", "load_scene", "load_trajectory", "parse_scene", "save_gif", "save_png",
    "simulate", "solve_static",
]

#: The scenes that ship with sim2d.
SCENE_DIR = Path(__file__).parent / "scenes"

WORLD_BUILDERS[2] = build_world


def load_scene(scene) -> Scene:
    """A shipped 2D scene by name (see ``sim2d list``), or a scene file by path."""
    return _load_scene(scene, SCENE_DIR)


def build_model(scene: Scene, space=None):
    """The model of a 2D scene; its rigid bodies are added to ``space`` (a ``pymunk.Space``,
    whose own shapes are obstacles too), or to a new space with the scene's gravity."""
    return _build_model(scene, build_world(scene, space) if space is not None else None)


def simulate(scene: Scene, model=None, space=None) -> Trajectory:
    """Run a 2D scene (see :func:`sim3d.simulate`), with the shapes of ``space`` as obstacles."""
    return _simulate(scene, model or build_model(scene, space))
