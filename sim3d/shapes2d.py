"""The geometry of a 2D rigid shape table (circle, segment, box, poly), without pymunk.

A table describes a convex polygon of one, two or more vertices — a circle's centre, a
segment's ends, a box's or poly's corners — grown by a radius. The solver builds pymunk
shapes from these vertices (:mod:`sim2d.rigid_scene`); pictures draw their outline.
"""

import math

import numpy as np

__all__ = ["centroid", "cross", "outline", "rotation", "shape_vertices"]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The z component of the cross products of 2D vectors a and b, (..., 2) -> (...)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def rotation(angle: float) -> np.ndarray:
    """The 2 x 2 matrix turning vectors counterclockwise by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def shape_vertices(spec: dict) -> np.ndarray:
    """The core vertices (k, 2) [m] of a rigid shape table where it starts, before its radius
    grows it: the centre of a circle, the ends of a segment, the corners of a box or poly."""
    shape = spec["shape"]
    if shape == "circle":
        return np.array([spec["center"]], float)
    if shape == "segment":
        return np.array([spec["start"], spec["end"]], float)
    if shape == "box":
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * np.array(spec["size"]) / 2
        return corners @ rotation(math.radians(spec["angle"])).T + spec["center"]
    return np.array(spec["vertices"], float)


def centroid(vertices: np.ndarray) -> np.ndarray:
    """The centre of mass (2,) of a polygon's area, or the middle of a point or segment."""
    if len(vertices) < 3:
        return vertices.mean(axis=0)
    following = np.roll(vertices, -1, axis=0)
    twice_areas = cross(vertices, following)
    return ((vertices + following) * twice_areas[:, None]).sum(axis=0) / (3 * twice_areas.sum())


def outline(vertices: np.ndarray, radius: float, arc_points: int = 48) -> np.ndarray:
    """The boundary (m, 2) of the vertices' convex polygon grown by ``radius``, counterclockwise:
    the convex hull of a circle about every vertex (the vertices themselves if radius is 0)."""
    if radius > 0:
        angles = np.linspace(0, 2 * np.pi, arc_points, endpoint=False)
        circle = radius * np.column_stack([np.cos(angles), np.sin(angles)])
        vertices = (vertices[:, None, :] + circle[None]).reshape(-1, 2)
    return _convex_hull(vertices)


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain; a point or a segment comes back as itself."""
    points = np.unique(points, axis=0)
    if len(points) < 3:
        return points

    def half(sequence):
        chain = []
        for p in sequence:
            while len(chain) >= 2 and _turn(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        return chain[:-1]

    return np.array(half(points) + half(points[::-1]))


def _turn(a, b, c) -> float:
    """Twice the signed area of the triangle a, b, c: positive when it turns left."""
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
