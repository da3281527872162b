"""The rigid bodies of a 2D scene file as a pymunk space, and the recipe of each run's world.

Each circle, segment, box or poly table of a scene becomes one pymunk body with one shape, as
a pymunk user would build it: a static body; a kinematic body whose velocity and angular
velocity the scene sets (pymunk moves it); or a dynamic body with its mass and the moment of
inertia of its shape, under the scene's gravity. The body's origin is the shape's centre (the
centroid of a polygon), or a kinematic body's ``pivot``; its angle starts at 0.

A model keeps a :class:`WorldRecipe`: a space that is never stepped, copied afresh for every
run, so that two runs of one model start alike and share no moving body.
"""

import math

import numpy as np
import pymunk

from sim3d.core.errors import SceneError
from sim3d.core.scene import Scene

from .rigid import BODY_TYPE_NAMES, PymunkWorld
from .shapes import centroid

__all__ = ["WorldRecipe", "build_space", "build_world"]

_BODY_TYPES = {name: kind for kind, name in BODY_TYPE_NAMES.items()}


def _shape(table, body: pymunk.Body, local: np.ndarray):
    radius = float(table.radius)
    if table.shape == "circle":
        return pymunk.Circle(body, radius, tuple(local[0]))
    if table.shape == "segment":
        return pymunk.Segment(body, tuple(local[0]), tuple(local[1]), radius)
    return pymunk.Poly(body, [tuple(p) for p in local], radius=radius)


def _moment(table, mass: float, local: np.ndarray) -> float:
    radius = float(table.radius)
    if table.shape == "circle":
        return pymunk.moment_for_circle(mass, 0.0, radius, tuple(local[0]))
    if table.shape == "segment":
        return pymunk.moment_for_segment(mass, tuple(local[0]), tuple(local[1]), radius)
    return pymunk.moment_for_poly(mass, [tuple(p) for p in local], (0, 0), radius)


def _add_body(space: pymunk.Space, table, where: str) -> None:
    vertices = table.shape_vertices()
    kind = table.body
    origin = np.array(table.pivot if table.pivot is not None else centroid(vertices), float)
    local = vertices - origin
    if kind == "dynamic":
        moment = _moment(table, table.mass, local)
        if not moment > 0:
            raise SceneError(f"{where}: a dynamic {table.shape} needs a size to turn: its moment of inertia is 0")
        body = pymunk.Body(table.mass, moment)
    else:
        body = pymunk.Body(body_type=_BODY_TYPES[kind])
    body.position = tuple(origin)
    if kind != "static":
        body.velocity = tuple(table.velocity)
        body.angular_velocity = math.radians(table.angular_velocity)
    shape = _shape(table, body, local)
    shape.friction = table.friction
    space.add(body, shape)


def build_space(scene: Scene, space: pymunk.Space | None = None) -> tuple[pymunk.Space, list]:
    """The scene's rigid bodies added to ``space`` (a new one with the scene's gravity if
    None), and their tables, in the order of the shapes added."""
    if space is None:
        space = pymunk.Space()
        space.gravity = tuple(scene.gravity)
    tables = []
    for n, table in enumerate(scene.obstacles):
        if scene.front_end.obstacle_kinds[table.shape].body:
            _add_body(space, table, f"{scene.source}: obstacle {n + 1}")
            tables.append(table)
    return space, tables


class WorldRecipe:
    """Makes each run a :class:`~sim2d.rigid.PymunkWorld` of its own: a copy of a space that
    is never stepped, with its shapes in the world's order (the scene's, then a user's)."""

    def __init__(self, space: pymunk.Space, tables: list, order: list[int]):
        self.space, self.order = space, order
        self.tables = self._world(tables).tables()          # a user's shapes described once

    def _world(self, tables) -> PymunkWorld:
        space = self.space.copy()
        shapes = list(space.shapes)
        return PymunkWorld(space, tables, [shapes[i] for i in self.order])

    def __call__(self) -> PymunkWorld:
        return self._world(self.tables)


def build_world(scene: Scene, space: pymunk.Space | None = None) -> WorldRecipe | None:
    """The recipe of the worlds of the scene's rigid bodies and of the shapes of ``space`` (a
    user's ``pymunk.Space``, which is copied and left as it is), or None if it has neither.

    The scene's shapes come first among each world's obstacles, then the user's.
    """
    if space is None and not scene.bodies():
        return None
    template = space.copy() if space is not None else None
    user_shapes = len(template.shapes) if template is not None else 0
    template, tables = build_space(scene, template)
    count = len(template.shapes)
    order = list(range(user_shapes, count)) + list(range(user_shapes))
    return WorldRecipe(template, tables, order)
