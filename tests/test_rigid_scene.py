"""2D rigid bodies in scene files (sim2d/rigid_scene.py): how tables become pymunk bodies, and
how bad tables are refused — one line, exit 2, nothing written — before pymunk sees them
(Chipmunk aborts the whole process on some bad values, a negative friction among them)."""

import math

import numpy as np
import pymunk
import pytest

import sim2d
import sim2d.__main__
from sim2d.rigid_scene import build_space

from helpers import run_scene_file

BASE = "rows = 3\ncols = 3\nduration = 0.1\n\n[[obstacles]]\n"

BAD = {
    "shape = 'circle'\ncenter = [0, -2]\nradius = 0": "obstacle 1: 'radius' must be positive",
    "shape = 'circle'\ncenter = [0, -2]\nradius = -1": "obstacle 1: 'radius' must be positive",
    "shape = 'segment'\nstart = [0, -2]\nend = [0, -2]": "obstacle 1: 'end' is the same point as 'start'",
    "shape = 'segment'\nstart = [0, -2]\nend = [1, -2]\nradius = -0.1": "obstacle 1: 'radius' must not be negative",
    "shape = 'box'\ncenter = [0, -2]\nsize = [1, 0]": "obstacle 1: 'size' must be positive",
    "shape = 'poly'\nvertices = [[0, -2], [1, -2]]": "obstacle 1: 'vertices' must have at least 3 points",
    "shape = 'poly'\nvertices = [[0, -2], [1, -2], [2, -2]]": "obstacle 1: 'vertices' has no area",
    "shape = 'poly'\nvertices = [[0, -2], [2, -2], [1, -1.5], [2, -1], [0, -1]]": "obstacle 1: 'vertices' must be a convex polygon",
    "shape = 'poly'\nvertices = [[0, -2], [1, -2], [0, -1]]\nradius = -0.1": "obstacle 1: 'radius' must not be negative",
    "shape = 'poly'\nvertices = [[0, 0], [1, 1], [1, 0], [0, 1]]": "obstacle 1: 'vertices' must be a convex polygon with its points in order",
    "shape = 'poly'\nvertices = [[0, 1], [0.59, -0.81], [-0.95, 0.31], [0.95, 0.31], [-0.59, -0.81]]": "obstacle 1: 'vertices' must be a convex polygon",
    "shape = 'poly'\nvertices = [[0, 0], [1, 0], [0, 1], [0, 0], [1, 0], [0, 1]]": "obstacle 1: 'vertices' must be a convex polygon",
    "shape = 'box'\ncenter = [0, -2]\nsize = [1e-300, 1e-300]": "obstacle 1: 'size' must be at least 1e-09 m",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nbody = 'dynamic'\nmass = 1e-18": "obstacle 1: 'mass' must be between 1e-09 and 1e+09 kg",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nbody = 'dynamic'\nmass = 1\nangular_velocity = 1e300": "obstacle 1: 'angular_velocity' must be at most 1e+06",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nbody = 'kinematic'\nvelocity = [1e7, 0]": "obstacle 1: 'velocity' must be at most 1e+06",
    "shape = 'segment'\nstart = [0, -2]\nend = [1e7, -2]\nbody = 'kinematic'\nangular_velocity = 90": "obstacle 1: 'angular_velocity' turns its farthest point at",
    "shape = 'circle'\ncenter = [1e150, -2]\nradius = 1": "obstacle 1: 'center' must be at most 1e+09",
    "shape = 'poly'\nvertices = [[0, -2], [1e308, -2], [0, 1e308]]": "obstacle 1: 'vertices' must have coordinates of at most 1e+09",
    "shape = 'poly'\nvertices = [[0, -2], [1, -2], [0, 'x']]": "obstacle 1: 'vertices' must be a list of [x, y] points",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nfriction = -0.3": "obstacle 1: 'friction' must not be negative",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nbody = 'dynamic'": "obstacle 1: 'mass' is required for a dynamic body",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nbody = 'dynamic'\nmass = 0": "obstacle 1: 'mass' must be positive",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nmass = 1": "obstacle 1: 'mass' is only for a dynamic body",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nbody = 'floating'": "obstacle 1: 'body' must be one of static",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nvelocity = [1, 0]": "obstacle 1: 'velocity' needs body = \"kinematic\"",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nbody = 'dynamic'\nmass = 1\npivot = [0, 0]": "obstacle 1: 'pivot' is only for a kinematic body",
    "shape = 'circle'\ncenter = [0, -2]\nradius = 1\nangular_velocity = nan\nbody = 'kinematic'": "obstacle 1: 'angular_velocity' must be finite",
    "shape = 'sphere'\ncenter = [0, -2]\nradius = 1": "obstacle 1: 'shape' 'sphere' is a 3D obstacle, not a 2D one",
    "shape = 'box'\ncenter = [0, -2]\nsize = [1, 1]\nangles = [0, 0, 10]": "obstacle 1: 'angles' is not a key of a 2D box (did you mean 'angle'?)",
}


@pytest.mark.parametrize("text", BAD, ids=list(BAD))
def test_a_bad_rigid_body_gives_one_line_exit_2_and_no_output(text, tmp_path, capsys):
    status, path, out = run_scene_file(sim2d.__main__.main, BASE + text, tmp_path)
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and err.startswith("sim2d: error: "), err
    assert str(path) in err and BAD[text] in err, err
    assert list(out.iterdir()) == []


def test_a_dynamic_rod_of_radius_0_is_accepted(tmp_path, capsys):
    """A thin rod has no area but has a moment of inertia: a dynamic body may be one."""
    rod = "shape = 'segment'\nstart = [0, -2]\nend = [1, -2]\nbody = 'dynamic'\nmass = 1\nradius = 0"
    status, _, _ = run_scene_file(sim2d.__main__.main, BASE + rod, tmp_path)
    assert status == 0, capsys.readouterr().err


def _scene(obstacle: dict):
    return sim2d.parse_scene({"rows": 2, "cols": 2, "obstacles": [obstacle]}, "<test>")


def test_a_dynamic_body_gets_its_mass_moment_centre_and_velocity():
    scene = _scene({"shape": "box", "center": [1.0, 2.0], "size": [0.4, 0.2], "angle": 30.0, "body": "dynamic",
                    "mass": 3.0, "velocity": [1.0, -2.0], "angular_velocity": 45.0})
    space, tables = build_space(scene)
    (shape,) = space.shapes
    body = shape.body
    assert body.mass == 3.0 and body.moment == pytest.approx(3.0 * (0.4 ** 2 + 0.2 ** 2) / 12)
    assert tuple(body.position) == pytest.approx((1.0, 2.0)) and tuple(body.velocity) == (1.0, -2.0)
    assert body.angular_velocity == pytest.approx(math.radians(45.0))
    assert tuple(space.gravity) == (0.0, -9.81) and tables == list(scene.obstacles)
    # the corners are where the table says
    corners = sorted(tuple(np.round(body.local_to_world(v), 12)) for v in shape.get_vertices())
    a = math.radians(30)
    expected = sorted(tuple(np.round(np.array([1.0, 2.0]) + [sx * 0.2 * math.cos(a) - sy * 0.1 * math.sin(a),
                                                             sx * 0.2 * math.sin(a) + sy * 0.1 * math.cos(a)], 12))
                      for sx in (-1, 1) for sy in (-1, 1))
    np.testing.assert_allclose(corners, expected, atol=1e-12)


def test_a_kinematic_body_turns_about_its_pivot():
    scene = _scene({"shape": "segment", "start": [0.0, 0.0], "end": [1.0, 0.0], "body": "kinematic",
                    "pivot": [0.0, 0.0], "angular_velocity": 90.0})
    space, _ = build_space(scene)
    for _ in range(100):
        space.step(0.01)               # one second: a quarter turn
    (shape,) = space.shapes
    np.testing.assert_allclose(tuple(shape.body.local_to_world(shape.b)), (0.0, 1.0), atol=1e-9)


def test_a_poly_is_built_in_either_order_with_its_corners_in_place():
    for vertices in ([[0, 0], [2, 0], [2, 1], [0, 1]], [[0, 1], [2, 1], [2, 0], [0, 0]]):
        space, _ = build_space(_scene({"shape": "poly", "vertices": vertices}))
        (shape,) = space.shapes
        world = sorted(tuple(np.round(shape.body.local_to_world(v), 12)) for v in shape.get_vertices())
        assert world == sorted(tuple(map(float, v)) for v in vertices)


def test_a_saved_run_keeps_the_bodies_poses_and_draws_them_again(tmp_path):
    run = sim2d.simulate(sim2d.load_scene("net-catch").replace(duration=0.5))
    run.save(tmp_path / "run.npz")
    again = sim2d.load_trajectory(tmp_path / "run.npz")
    np.testing.assert_array_equal(again.poses, run.poses)
    assert again.scene.obstacles == run.scene.obstacles
    assert again.poses[-1, 0, 1] < again.poses[0, 0, 1] - 0.5, "the ball fell"
    sim2d.save_png(again, tmp_path / "again.png", [0.0, 0.5])
    assert (tmp_path / "again.png").stat().st_size > 10_000


def test_a_user_space_with_dynamic_bodies_is_reset_for_every_run_and_left_as_it_was():
    space = pymunk.Space()
    space.gravity = (0.0, -9.81)
    ball = pymunk.Body(1.0, pymunk.moment_for_circle(1.0, 0, 0.1))
    ball.position = (5.0, 0.0)
    space.add(ball, pymunk.Circle(ball, 0.1))
    scene = sim2d.load_scene("hanging-cloth").replace(duration=0.5)
    model = sim2d.build_model(scene, space)
    first, second = sim2d.simulate(scene, model), sim2d.simulate(scene, model)
    np.testing.assert_array_equal(first.poses, second.poses)
    assert first.poses[-1, 0, 1] == pytest.approx(-0.5 * 9.81 * 0.5 ** 2, rel=0.01)
    assert tuple(ball.position) == (5.0, 0.0), "each run moved a copy of the user's ball"
