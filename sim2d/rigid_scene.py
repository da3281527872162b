"""The rigid bodies of a 2D scene file as a pymunk space.

Each circle, segment, box or poly table of a scene becomes one pymunk body with one shape, as
a pymunk user would build it: a static body; a kinematic body whose velocity and angular
velocity the scene sets (pymunk moves it); or a dynamic body with its mass and the moment of
inertia of its shape, under the scene's gravity. The body's origin is the shape's centre (the
centroid of a polygon), or a kinematic body's ``pivot``; its angle starts at 0.
"""

import math

import numpy as np
import pymunk

from sim3d.errors import SceneError
from sim3d.scene import RIGID_SHAPES, Scene
from sim3d.shapes2d import centroid, shape_vertices

from .rigid import BODY_KINDS, PymunkWorld

__all__ = ["build_space", "build_world"]

_BODY_TYPES = {name: kind for kind, name in BODY_KINDS.items()}


def _shape(spec: dict, body: pymunk.Body, local: np.ndarray):
    radius = float(spec.get("radius", 0.0))
    if spec["shape"] == "circle":
        return pymunk.Circle(body, radius, tuple(local[0]))
    if spec["shape"] == "segment":
        return pymunk.Segment(body, tuple(local[0]), tuple(local[1]), radius)
    return pymunk.Poly(body, [tuple(p) for p in local], radius=radius)


def _moment(spec: dict, mass: float, local: np.ndarray) -> float:
    radius = float(spec.get("radius", 0.0))
    if spec["shape"] == "circle":
        return pymunk.moment_for_circle(mass, 0.0, radius, tuple(local[0]))
    if spec["shape"] == "segment":
        return pymunk.moment_for_segment(mass, tuple(local[0]), tuple(local[1]), radius)
    return pymunk.moment_for_poly(mass, [tuple(p) for p in local], (0, 0), radius)


def _add_body(space: pymunk.Space, spec: dict, where: str) -> None:
    vertices = shape_vertices(spec)
    kind = spec["body"]
    origin = np.array(spec.get("pivot", centroid(vertices)), float)
    local = vertices - origin
    if kind == "dynamic":
        mass = spec["mass"]
        moment = _moment(spec, mass, local)
        if not moment > 0:
            raise SceneError(f"{where}: a dynamic {spec['shape']} needs a size to turn: its moment of inertia is 0")
        body = pymunk.Body(mass, moment)
    else:
        body = pymunk.Body(body_type=_BODY_TYPES[kind])
    body.position = tuple(origin)
    if kind != "static":
        body.velocity = tuple(spec["velocity"])
        body.angular_velocity = math.radians(spec["angular_velocity"])
    shape = _shape(spec, body, local)
    shape.friction = spec["friction"]
    space.add(body, shape)


def build_space(scene: Scene, space: pymunk.Space | None = None) -> tuple[pymunk.Space, list[dict]]:
    """The scene's rigid bodies added to ``space`` (a new one with the scene's gravity if
    None), and their tables, in the order of the shapes added."""
    if space is None:
        space = pymunk.Space()
        space.gravity = tuple(scene.gravity)
    specs = []
    for n, spec in enumerate(scene.obstacles):
        if spec["shape"] in RIGID_SHAPES:
            _add_body(space, spec, f"{scene.source}: obstacle {n + 1}")
            specs.append(spec)
    return space, specs


def build_world(scene: Scene, space: pymunk.Space | None = None) -> PymunkWorld:
    """A :class:`PymunkWorld` of the scene's rigid bodies, and of the shapes already in ``space``.

    The scene's shapes come first among the world's obstacles, then the user's.
    """
    user_shapes = list(space.shapes) if space is not None else []
    space, specs = build_space(scene, space)
    ordered = [s for s in space.shapes if s not in user_shapes] + user_shapes
    return PymunkWorld(space, specs, shapes=ordered)
