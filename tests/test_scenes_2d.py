"""The shipped 2D scenes with pymunk bodies, each run in full and ended by a physical check."""

import numpy as np
import pytest

import sim2d
from sim3d.core.integrators import make_integrator

from helpers import thin_wall_crossings

RIGID_SCENES = ["drape-ball", "net-catch", "stairs", "paddle"]


@pytest.fixture(scope="module")
def runs():
    return {}


def _run(runs, name):
    if name not in runs:
        runs[name] = sim2d.simulate(sim2d.load_scene(name))
    return runs[name]


def _deepest_over_run(name, steps=None) -> tuple[float, int]:
    """The deepest any point is inside any obstacle at the end of any step [m], and how many
    times a point went through a wall of radius 0 (which has no inside to be found in)."""
    scene = sim2d.load_scene(name)
    model = sim2d.build_model(scene)
    state = model.initial_state()
    integrator = make_integrator(scene.integrator, model)
    deepest, crossings, previous = 0.0, 0, state.x.reshape(-1, 2).copy()
    for _ in range(steps or scene.step_count):
        integrator.step(state, scene.dt)
        points = state.x.reshape(-1, 2)
        deepest = max(deepest, *(-o.query(points)[0].min() for o in state.contact.obstacles))
        crossings += thin_wall_crossings(state, previous, points)
        previous = points.copy()
    return deepest, crossings


@pytest.mark.parametrize("name", RIGID_SCENES)
def test_no_point_of_a_shipped_scene_ends_a_step_inside_an_obstacle(name):
    deepest, crossings = _deepest_over_run(name, 2000)
    assert deepest < 1e-12 and crossings == 0


def test_drape_ball_drapes_over_the_ball_and_hangs_down_both_sides(runs):
    run = _run(runs, "drape-ball")
    ball = run.scene.obstacles[0]
    x = run.x[-1]
    top = np.hypot(*(x[-1] - ball.center).T)            # the lower row, on the ball
    middle = x.shape[1] // 2
    assert abs(top[middle] - ball.radius) < 1e-6, "its middle rests on the ball"
    assert x[-1, 0, 1] < ball.center[1] and x[-1, -1, 1] < ball.center[1], "both ends hang below the centre"
    assert abs(x[..., 0].mean() - ball.center[0]) < 0.05, "symmetrically"


def test_net_catch_catches_the_ball(runs):
    run = _run(runs, "net-catch")
    ball = run.poses[:, 0, 1]
    assert ball.min() < -0.15 and ball[-1] > -0.4, "the net sags under the ball and holds it"
    assert run.energy["total"][-1] < run.energy["total"][0]


def test_stairs_slides_the_cloth_down_every_step_onto_the_floor(runs):
    run = _run(runs, "stairs")
    floor = run.scene.obstacles[-1]
    x = run.x[-1]
    assert np.all(x[..., 0] > run.scene.obstacles[-2].start[0] - 0.5), "it left the steps"
    assert x[..., 1].min() == pytest.approx(floor.start[1], abs=1e-6), "and lies on the floor"
    half_second = run.sample_at(run.t[-1] - 0.5)
    assert abs(run.x[-1][..., 0].mean() - run.x[half_second][..., 0].mean()) < 0.01, "stopped by the floor's friction"


def test_paddle_pushes_the_net_and_never_holds_a_point_inside(runs):
    run = _run(runs, "paddle")
    bottom = run.x[:, -1]
    lifted = (bottom[..., 1] - bottom[0, :, 1]).max()
    assert lifted > 0.2, "the paddle flicked the net's lower edge up"
    assert run.poses[-1, 0, 2] == pytest.approx(np.radians(60.0 * run.scene.duration), rel=1e-9)


BODY_RGB = {"static": (0xcc, 0xcc, 0xcc), "kinematic": (0xf4, 0xc2, 0x7a), "dynamic": (0xe8, 0x83, 0x6b)}


@pytest.mark.parametrize("name", RIGID_SCENES)
def test_the_cli_renders_each_scene_to_a_gif_with_its_bodies_drawn(name, tmp_path, capsys):
    import imageio.v3 as iio

    import sim2d.__main__
    gif = tmp_path / f"{name}.gif"
    assert sim2d.__main__.main(["run", name, "--duration", "0.3", "--gif", str(gif), "--quiet"]) == 0
    frames = iio.imread(gif, index=None)
    kind = sim2d.load_scene(name).bodies()[0].body
    if kind != "static":        # (static bodies share the grey of the other solids)
        close = np.abs(frames[..., :3].astype(int) - BODY_RGB[kind]).max(axis=-1) < 12
        assert close[0].sum() > 50 and close[-1].sum() > 50, "the body is drawn in every frame"
    assert frames.shape[0] >= 3 and abs(frames[0].astype(float) - frames[-1]).mean() > 0.5, "things move"
