"""What a front end (``sim2d``, ``sim3d``) hands the dimension-free core, explicitly.

The core knows no dimension and no front end: a front end passes a :class:`FrontEnd` to the
functions that need one (parsing a scene, building a model, drawing), and a parsed
:class:`~sim3d.core.scene.Scene` carries the front end that parsed it, so that
``sim3d.simulate(sim2d.load_scene("drape-ball"))`` builds the scene's rigid bodies without
any global registry being filled on import.

Only to tell a user who gave one front end a scene or a shape of another which command to use
does the core look the others up: the installed packages name their front ends as entry
points of the group :data:`ENTRY_POINTS` (``pyproject.toml``), loaded when such a message is
written (:func:`front_ends`).
"""

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from .keys import Key

__all__ = ["ENTRY_POINTS", "FrontEnd", "ObstacleKind", "front_ends", "no_check", "no_forces", "no_forces_described",
           "no_self_contact", "no_world"]

#: The entry-point group in which installed packages name their front ends.
ENTRY_POINTS = "deformable_surfaces.front_ends"


def no_forces(scene, surface) -> list:
    """A front end that adds no force."""
    return []


def no_forces_described(scene) -> list:
    """A front end that adds no force says nothing of them."""
    return []


def no_check(reader, values) -> None:
    """A front end whose scenes need no checks beyond their keys'."""


def no_world(scene):
    """A front end with no world of moving bodies."""
    return None


def no_self_contact(scene, surface):
    """A front end whose surfaces do not collide with themselves."""
    return None


@dataclass(frozen=True)
class ObstacleKind:
    """One shape of ``[[obstacles]]`` table.

    keys: its keys (``friction`` is added to every shape);
    make: builds the typed table object from the checked values (keyword arguments);
    body: True if it describes a body of the front end's world of moving bodies (a rigid
        body of sim2d's), False if the object is itself a solid that never moves (an obstacle);
    check: extra checks of the whole table, ``check(reader, values)``, raising through
        ``reader.fail`` (for example a dynamic body without a mass);
    describe: a few words on what the table says beyond its shape (how a body moves), for
        ``describe``, or None.
    """

    shape: str
    keys: tuple[Key, ...]
    make: Callable[..., Any]
    body: bool = False
    check: Callable[[Any, dict], None] | None = None
    describe: Callable[[Any], str] | None = None


@dataclass(frozen=True, eq=False)
class FrontEnd:
    """A front end: its name (the command), its dimension and shipped scenes, and what it adds.

    obstacle_kinds: its shapes of obstacle, by name;
    value_types: readers of key types of its own, ``{type: read(reader, key, value)}``;
    forces: the force terms it adds to a scene's model, ``forces(scene, surface) -> [terms]``,
        and ``describe_forces(scene) -> [(name, text)]`` what ``describe`` says of each (off
        where the model has no term of that name);
    check: checks of a whole scene of its own, ``check(reader, values)`` (for example that the
        wind's keys agree);
    world: a recipe for the moving bodies of a scene, ``world(scene) -> recipe or None``,
        the recipe being called once per run for a world of its own (see
        :class:`~sim3d.core.obstacles.RigidWorld`);
    surface: the initial positions and listed springs of its surfaces that are not a sheet,
        ``surface(scene) -> (positions, families or None)`` (the 3D tube and box,
        :mod:`sim3d.closed`), or None: its surfaces are all the grid's sheets;
    self_contact: the surface's contact with itself, ``self_contact(scene, surface) -> object
        or None`` (:class:`~sim3d.core.constraints.Contacts` takes it: 3D self-collision,
        :mod:`sim3d.self_collision`);
    drawing: ``drawing() -> module``, the front end's drawing module, which it imports only
        when a picture is drawn (see :mod:`sim3d.apps.render`);
    home: the module whose ``FRONT_END`` it is: a scene or a run pickles its front end as a
        reference to it (so that runs can go to other processes).
    """

    name: str
    dim: int
    scene_dir: Path
    obstacle_kinds: dict[str, ObstacleKind]
    drawing: Callable
    home: str
    value_types: dict[str, Callable] = field(default_factory=dict)
    forces: Callable = no_forces
    describe_forces: Callable = no_forces_described
    check: Callable = no_check
    world: Callable = no_world
    surface: Callable | None = None
    self_contact: Callable = no_self_contact

    def __reduce__(self):
        return _front_end_of, (self.home,)

    def others(self) -> list["FrontEnd"]:
        """The other installed front ends (see :func:`front_ends`)."""
        return [front_end for front_end in front_ends() if front_end.name != self.name]

    def command_for(self, dim: int) -> str:
        """The command (a front end's name) for scenes of dimension ``dim``."""
        names = [front_end.name for front_end in self.others() if front_end.dim == dim]
        return names[0] if names else f"a {dim}D front end"


def front_ends() -> list[FrontEnd]:
    """Every installed front end, as the packages name them (:data:`ENTRY_POINTS`)."""
    return [point.load() for point in sorted(entry_points(group=ENTRY_POINTS), key=lambda point: point.name)]


def _front_end_of(home: str) -> FrontEnd:
    """The front end defined in module ``home`` (what unpickling a scene calls)."""
    return importlib.import_module(home).FRONT_END
