"""The 3D front end: what ``sim3d`` adds to the dimension-free core (:mod:`sim3d.core`).

Its obstacles are the half-plane and the analytic solids of :mod:`sim3d.solids`, which never
move; its added force is the wind (:mod:`sim3d.wind`), built when a scene's ``wind`` is not
zero; it has no world of moving bodies; its pictures are drawn by :mod:`sim3d.render3d`.
"""

from pathlib import Path

from .core.frontend import FrontEnd
from .core.obstacles import HALF_PLANE
from .solids import SOLIDS
from .wind import Wind

__all__ = ["FRONT_END"]


def _forces(scene, surface) -> list:
    """The wind, where the scene has one."""
    if any(scene.wind) and scene.wind_drag > 0:
        return [Wind(scene.wind, surface.present, gust=scene.wind_gust, period=scene.wind_period,
                     drag=scene.wind_drag)]
    return []


#: sim3d: 3D scenes, solids that never move, the wind.
FRONT_END = FrontEnd(
    name="sim3d", dim=3, scene_dir=Path(__file__).parent / "scenes",
    obstacle_kinds={kind.shape: kind for kind in (HALF_PLANE, *SOLIDS)},
    drawing="sim3d.render3d",
    other_shapes=("circle", "segment", "poly"),
    forces=_forces,
)
