"""What a front end (``sim2d``, ``sim3d``) hands the dimension-free core, explicitly.

The core knows no dimension and no front end: a front end passes a :class:`FrontEnd` to the
functions that need one (parsing a scene, building a model, drawing), and a parsed
:class:`~sim3d.core.scene.Scene` carries the front end that parsed it, so that
``sim3d.simulate(sim2d.load_scene("drape-ball"))`` builds the scene's rigid bodies without
any global registry being filled on import.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .keys import Key

__all__ = ["FrontEnd", "ObstacleKind"]


@dataclass(frozen=True)
class ObstacleKind:
    """One shape of ``[[obstacles]]`` table.

    keys: its keys (``friction`` is added to every shape);
    make: builds the typed table object from the checked values (keyword arguments);
    body: True if it describes a body of the front end's world of moving bodies (a rigid
        body of sim2d's), False if the object is itself a solid that never moves (an obstacle);
    check: extra checks of the whole table, ``check(reader, values)``, raising through
        ``reader.fail`` (for example a dynamic body without a mass).
    """

    shape: str
    keys: tuple[Key, ...]
    make: Callable[..., Any]
    body: bool = False
    check: Callable[[Any, dict], None] | None = None


@dataclass(frozen=True, eq=False)
class FrontEnd:
    """A front end: its name (the command), its dimension and shipped scenes, and what it adds.

    obstacle_kinds: its shapes of obstacle, by name;
    other_shapes: the other front end's shapes, to tell a user who gave one;
    value_types: readers of key types of its own, ``{type: read(reader, key, value)}``;
    forces: the force terms it adds to a scene's model, ``forces(scene, surface) -> [terms]``;
    world: a recipe for the moving bodies of a scene, ``world(scene) -> recipe or None``,
        the recipe being called once per run for a world of its own (see
        :class:`~sim3d.core.obstacles.RigidWorld`);
    drawing: the module that draws its runs (imported only when a picture is drawn; see
        :mod:`sim3d.core.render`).
    """

    name: str
    dim: int
    scene_dir: Path
    obstacle_kinds: dict[str, ObstacleKind]
    drawing: str
    other_shapes: tuple[str, ...] = ()
    value_types: dict[str, Callable] = field(default_factory=dict)
    forces: Callable = lambda scene, surface: []
    world: Callable = lambda scene: None

    def other(self) -> str:
        """The command for scenes of the other dimension."""
        return "sim3d" if self.dim == 2 else "sim2d"
