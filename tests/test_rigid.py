"""The pymunk adapter (sim2d/rigid.py): its vectorised geometry against pymunk's own queries."""

import math

import numpy as np
import pymunk
import pytest

from sim2d.rigid import PymunkWorld, ShapeObstacle, shape_obstacle
from sim3d.core.errors import SceneError

POINTS = 5000


def _shapes():
    """One of every kind of shape, on bodies moved and turned away from the origin."""
    space = pymunk.Space()
    body = pymunk.Body(2.0, 3.0)
    body.position, body.angle = (0.3, -0.2), 0.7
    other = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    other.position, other.angle = (-0.4, 0.5), -2.1
    shapes = {
        "circle with offset": pymunk.Circle(body, 0.5, (0.2, 0.1)),
        "segment": pymunk.Segment(space.static_body, (-1.0, -1.0), (1.0, -0.5), 0.0),
        "rounded segment": pymunk.Segment(body, (-1.0, 0.0), (1.0, 0.5), 0.2),
        "triangle": pymunk.Poly(other, [(0, 0), (1, 0), (0.5, 1)]),
        "rounded quadrilateral": pymunk.Poly(body, [(0, 0), (1, 0), (1.2, 0.8), (0, 1)], radius=0.15),
        "box": pymunk.Poly.create_box(other, (1.0, 0.5)),
    }
    space.add(body, other, *shapes.values())
    for shape in shapes.values():
        shape.cache_bb()
    return space, shapes


SPACE, SHAPES = _shapes()     # the space keeps the bodies alive


@pytest.fixture(params=list(SHAPES), ids=str)
def shape(request):
    return SHAPES[request.param]


def test_signed_distance_closest_point_and_normal_match_pymunk_point_query(shape):
    points = np.random.default_rng(1).uniform(-2.5, 2.5, (POINTS, 2))
    distance, closest, normal = ShapeObstacle(shape, "shape").query(points)
    oracle = [shape.point_query(tuple(p)) for p in points]
    np.testing.assert_allclose(distance, [q.distance for q in oracle], rtol=0, atol=1e-9)
    np.testing.assert_allclose(closest, [tuple(q.point) for q in oracle], rtol=0, atol=1e-9)
    np.testing.assert_allclose(normal, [tuple(q.gradient) for q in oracle], rtol=0, atol=1e-9)
    assert (distance < 0).sum() > 100 or shape.radius == 0 and isinstance(shape, pymunk.Segment), "points inside too"


def _dense_entry(shape, start, end, samples=4001):
    """The first fraction of the path where pymunk's point_query says it is inside, or None."""
    for t in np.linspace(0, 1, samples):
        if shape.point_query(tuple(start + t * (end - start))).distance < 0:
            return t
    return None


def test_swept_entry_matches_pymunk_segment_query(shape):
    """Where a path first enters the shape, in the body's frame. pymunk's segment_query is the
    oracle; where it misses an entry through a rounded segment's end cap (it does, for a
    few paths), pymunk's point_query sampled densely along the path decides."""
    obstacle = ShapeObstacle(shape, "shape")
    rng = np.random.default_rng(2)
    start = rng.uniform(-2.5, 2.5, (6000, 2))
    end = start + rng.normal(0.0, 1.0, start.shape)
    outside = obstacle.query(start)[0] > 0
    start, end = start[outside], end[outside]
    position, angle = np.array(tuple(shape.body.position)), shape.body.angle
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    t, normal = obstacle.geometry.first_entry((start - position) @ rotation, (end - position) @ rotation)
    hits = disputed = 0
    for k, (s, e) in enumerate(zip(start, end)):
        oracle = shape.segment_query(tuple(s), tuple(e))
        if oracle is not None and abs(t[k] - oracle.alpha) <= 1e-9:
            np.testing.assert_allclose(normal[k] @ rotation.T, tuple(oracle.normal), atol=1e-9)
            hits += 1
        elif oracle is not None or np.isfinite(t[k]):
            assert shape.radius > 0 and isinstance(shape, pymunk.Segment), "only pymunk's end-cap misses differ"
            assert _dense_entry(shape, s, e) == pytest.approx(t[k], abs=1e-3)
            disputed += 1
    assert disputed <= 0.02 * hits
    assert hits > 100


def test_a_swept_point_is_put_just_outside_on_the_side_it_came_from(shape):
    obstacle = ShapeObstacle(shape, "shape")
    rng = np.random.default_rng(3)
    start = rng.uniform(-2.5, 2.5, (3000, 2))
    start = start[obstacle.query(start)[0] > 0]
    end = start + rng.normal(0.0, 1.5, start.shape)
    hit, placed, normal, _ = obstacle.sweep(start, end)
    distance = obstacle.query(placed)[0]
    assert hit.sum() > 100
    # at least the skin out; on the line touching the entry, so no further out than a tangent
    # of the path's length reaches from a round part (or, past a sharp corner, than that length)
    length = np.linalg.norm(end[hit] - start[hit], axis=1)
    reach = length**2 / (2 * shape.radius) if shape.radius > 0 else length
    assert distance.min() >= 0.999 * obstacle.skin
    assert np.all(distance <= obstacle.skin * 1.001 + reach)
    if not isinstance(shape, pymunk.Circle):
        assert (distance <= obstacle.skin * 1.001).mean() > 0.3, "on a straight part: right at the skin"
    # on the entry's side: the placed point and the start are on the same side of the tangent line
    assert np.all(np.einsum("ij,ij->i", start[hit] - placed, normal) > -1e-12)


def test_contains_agrees_with_the_signed_distance(shape):
    obstacle = ShapeObstacle(shape, "shape")
    points = np.random.default_rng(4).uniform(-2.5, 2.5, (POINTS, 2))
    np.testing.assert_array_equal(obstacle.contains(points), obstacle.query(points)[0] < 0)


def test_a_point_moving_with_a_rotating_body_is_not_caught():
    """The sweep is taken in the body's frame: a point that turns with the paddle stays put."""
    space = pymunk.Space()
    paddle = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    paddle.angular_velocity = 2.0
    space.add(paddle, pymunk.Poly.create_box(paddle, (1.0, 0.1)))
    world = PymunkWorld(space)
    (obstacle,) = world.obstacles
    near = np.array([[0.3, 0.052], [-0.4, -0.052]])      # just outside, above and below
    world.advance(0.01)
    c, s = math.cos(0.02), math.sin(0.02)
    carried = near @ np.array([[c, s], [-s, c]])
    hit, _, _, _ = obstacle.sweep(near, carried)
    assert not hit.any()
    hit, placed, normal, _ = obstacle.sweep(near, near)   # left behind: the paddle turned into both
    assert hit.all()
    assert np.all(obstacle.query(placed)[0] > 0) and normal[0, 1] > 0.99 and normal[1, 1] < -0.99


def test_body_velocity_at_points_matches_pymunk():
    body = pymunk.Body(1.0, 1.0)
    body.position, body.velocity, body.angular_velocity = (0.5, 0.2), (1.0, -2.0), 3.0
    shape = pymunk.Circle(body, 0.3)
    space = pymunk.Space()
    space.add(body, shape)
    points = np.random.default_rng(5).uniform(-1, 1, (20, 2))
    expected = [tuple(body.velocity_at_world_point(tuple(p))) for p in points]
    np.testing.assert_allclose(shape_obstacle(shape, "ball").velocity(points), expected, atol=1e-12)


@pytest.mark.parametrize("make, problem", [
    (lambda b: pymunk.Circle(b, 0.0), "no size"),
    (lambda b: pymunk.Segment(b, (1, 1), (1, 1), 0.0), "no size"),
    (lambda b: pymunk.Circle(b, -0.2), "radius must not be negative"),
    (lambda b: pymunk.Poly(b, [(0, 0), (1, 0), (0, 1)], radius=-0.1), "radius must not be negative"),
])
def test_a_shape_that_cannot_be_touched_is_refused(make, problem):
    """(A negative friction never gets here: Chipmunk aborts the process on it, so scene files
    are checked before pymunk sees them; see test_rigid_scene.py.)"""
    with pytest.raises(SceneError, match=problem):
        ShapeObstacle(make(pymunk.Body(body_type=pymunk.Body.STATIC)), "shape 1")


def test_the_bounding_box_holds_the_shape_at_the_start_and_the_end_of_a_turning_step():
    """The contact pass looks only at the paths that meet this box: it must hold every point
    of the shape, wherever the body was over the step."""
    space = pymunk.Space()
    paddle = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    paddle.position, paddle.angular_velocity = (0.2, 0.1), 3.0
    shape = pymunk.Poly(paddle, [(0, -0.05), (1.0, -0.05), (1.0, 0.05), (0, 0.05)], radius=0.02)
    space.add(paddle, shape)
    world = PymunkWorld(space)
    (obstacle,) = world.obstacles
    points = np.random.default_rng(6).uniform(-1.5, 1.5, (20000, 2))
    before = obstacle.query(points)[0] <= 0
    world.advance(0.2)                       # 0.6 rad
    after = obstacle.query(points)[0] <= 0
    low, high = obstacle.bounds()
    inside_box = np.all((points >= low) & (points <= high), axis=1)
    assert before.sum() > 100 and after.sum() > 100 and (before != after).sum() > 50
    assert inside_box[before | after].all()
    np.testing.assert_array_equal(obstacle.contains(points), obstacle.query(points)[0] < 0)
