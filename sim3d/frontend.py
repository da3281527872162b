"""The 3D front end: what ``sim3d`` adds to the dimension-free core (:mod:`sim3d.core`).

Its obstacles are the half-plane and the analytic solids of :mod:`sim3d.solids`, which never
move; its surfaces are sheets and the closed tube and box (:mod:`sim3d.closed`); its added
forces are the wind (:mod:`sim3d.wind`), built when a scene's ``wind`` is not zero, and the gas
inside a box (:mod:`sim3d.pressure`); its surfaces may collide with themselves
(:mod:`sim3d.self_collision`); it has no world of moving bodies; its pictures are drawn by
:mod:`sim3d.render3d`.
"""

from pathlib import Path

from .closed import cells_of, surface_of
from .core.frontend import FrontEnd
from .pressure import Pressure
from .solids import HALF_SPACE, SOLIDS
from .wind import Wind

__all__ = ["FRONT_END"]


def _forces(scene, surface) -> list:
    """The wind, where the scene has one; the gas inside a box, where it has a pressure."""
    forces = []
    if any(scene.wind) and scene.wind_drag > 0:
        forces.append(Wind(scene.wind, surface.present, gust=scene.wind_gust, period=scene.wind_period,
                           drag=scene.wind_drag))
    if scene.pressure:
        forces.append(Pressure(surface, cells_of(scene), scene.pressure))
    return forces


def _self_contact(scene, surface):
    """Self-collision, where the scene asks for it."""
    if not scene.self_collision:
        return None
    from .self_collision import SelfCollision  # numba is imported only when asked for
    return SelfCollision(surface, scene.layer_thickness, scene.self_friction, scene.backend)


def _describe_forces(scene) -> list[tuple[str, str]]:
    from .apps.describe import scene_value  # what describe says, only when it is asked
    text = f"{scene_value(scene, 'wind', 'w')}, drag {scene_value(scene, 'wind_drag', 'k')}"
    if scene.wind_gust:
        text += f", gusts of {scene.wind_gust:g} x every {scene.wind_period:g} s"
    return [("wind", text)]


def _check(reader, values: dict) -> None:
    """The wind's keys, which must agree with each other and with the grid."""
    if any(values["wind"]) and values["absent"]:
        reader.fail("wind", "is not supported with absent points yet (the patches around a hole are not computed)")
    if values["wind_gust"] > 1:
        reader.fail("wind_gust", f"must be at most 1 (a relative amplitude; above 1 the wind reverses), "
                                 f"got {values['wind_gust']:g}")


def _drawing():
    from . import render3d  # matplotlib loads only when a picture is drawn
    return render3d


#: sim3d: 3D scenes, solids that never move, the wind.
FRONT_END = FrontEnd(
    name="sim3d", dim=3, scene_dir=Path(__file__).parent / "scenes",
    obstacle_kinds={kind.shape: kind for kind in (HALF_SPACE, *SOLIDS)},
    drawing=_drawing, home=__name__,
    forces=_forces, describe_forces=_describe_forces, check=_check, surface=surface_of, self_contact=_self_contact,
)
