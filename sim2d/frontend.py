"""The 2D front end: what ``sim2d`` adds to the dimension-free core (:mod:`sim3d.core`).

Its obstacles are the half-plane and pymunk bodies (:mod:`sim2d.shapes` reads their tables,
:mod:`sim2d.rigid_scene` builds them, :mod:`sim2d.rigid` adapts them to the contact code);
each run gets a world of moving bodies of its own; its pictures are drawn by
:mod:`sim2d.render2d`. It adds no force.
"""

from pathlib import Path

from sim3d.core.frontend import FrontEnd
from sim3d.core.obstacles import HALF_PLANE

from .rigid_scene import build_world
from .shapes import BODIES, read_vertices

__all__ = ["FRONT_END"]

_KINDS = {kind.shape: kind for kind in (HALF_PLANE, *BODIES)}

def _drawing():
    from . import render2d  # matplotlib loads only when a picture is drawn
    return render2d


#: sim2d: 2D scenes, the paper's validation, pymunk bodies as obstacles.
FRONT_END = FrontEnd(
    name="sim2d", dim=2, scene_dir=Path(__file__).parent / "scenes",
    obstacle_kinds=_KINDS,
    drawing=_drawing, home=__name__,
    value_types={"vertices": read_vertices},
    world=build_world,
)
