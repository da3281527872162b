"""The compiled contact passes (backend "numba") against the numpy ones they stand for, in 2D
and 3D.

The numba backend makes the contact passes in compiled kernels: against pymunk shapes
(:mod:`sim2d.shape_kernels`) the whole pass at once where no shape is on a free body, one
compiled sweep a pass where one is; against the 3D solids and the half-plane
(:mod:`sim3d.solid_kernels`) the whole pass at once. Both must give what the numpy methods of
the shared contact constraint give, to round-off, step after step: on every shipped scene
with obstacles, on a cloth thrown into a paddle that turns tens of degrees a step (its turn
cut into pieces), on a cloth thrown at every kind of 3D solid, and on a cloth at rest that a
moving box comes to (the points skipped while they were far from every shape must be tested
once it is near).
"""

import copy
from pathlib import Path

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.core.constraints import Contacts
from sim3d.core.integrators import make_integrator
from sim3d.core.simulate import build_model

SCENES_2D = Path(sim2d.__file__).parent / "scenes"


def _run(scene, steps: int, compiled: bool, v0=None) -> np.ndarray:
    """The positions after each step, with the contact passes compiled or in numpy (the forces
    compiled either way), and the last state."""
    model = build_model(scene)
    model.contacts.compiled = compiled
    state = model.initial_state()
    if v0 is not None:
        state.v[...] = v0
    integrator = make_integrator(scene.integrator, model)
    positions = []
    for _ in range(steps):
        integrator.step(state, scene.dt)
        positions.append(state.x.copy())
    return np.array(positions), state


def _agree(scene, steps: int, v0=None, tolerance=1e-9):
    compiled, state = _run(scene, steps, True, v0)
    reference, _ = _run(scene, steps, False, v0)
    scale = max(1.0, float(np.abs(reference).max()))
    assert np.abs(compiled - reference).max() <= tolerance * scale
    return state


@pytest.mark.parametrize("name", ["2d/drape-ball", "2d/net-catch", "2d/paddle", "2d/stairs", "3d/tablecloth",
                                  "3d/sheet-on-sphere", "3d/fold"])
def test_the_compiled_contact_pass_follows_the_numpy_one_on_every_shipped_scene_with_obstacles(name):
    dim, name = name.split("/")
    scene = sim2d.load_scene(SCENES_2D / f"{name}.toml") if dim == "2d" else sim3d.load_scene(name)
    steps = min(400, round(scene.duration / scene.dt))
    state = _agree(scene, steps)
    if dim == "2d":
        compiled = state.contact.compiled
        assert any(compiled)                                  # the shapes are swept compiled
        whole = all(compiled) and not any(state.contact.coupled)
        assert (state.contact.together is not None) == whole  # all at once where no shape is on a free body
    else:
        assert state.contact.together is not None


def _cloth(obstacles, **values):
    base = dict(rows=24, cols=24, spacing=0.05, mass=0.002, km=40.0, kc=0.0, damping=0.002, dt=0.0005,
                duration=1.0, gravity=[0.0, -9.81], origin=[-0.6, 0.0], obstacles=obstacles)
    return sim2d.parse_scene({**base, **values}, "<test>")


def _step_by_step(scene, steps: int, v0=None, before_step=None):
    """Run ``scene`` with the compiled pass, and at each step apply the numpy pass to a copy of
    what the compiled one was given: the largest difference between the two at each step, how
    many points the compiled one moved at each, which obstacles the cloth touched (a run that
    flings a cloth about is chaotic: differences of round-off grow, so two whole runs are not
    compared here, but each step's passes), and the last state."""
    model = build_model(scene)
    contacts = model.contacts
    state = model.initial_state()
    if v0 is not None:
        state.v[...] = v0
    compiled_apply, differences, moved, touched = contacts.apply, [], [], set()

    def both(x, v, dt, t, contact):
        numpy_x, numpy_v, numpy_contact = x.copy(order="K"), v.copy(order="K"), copy.copy(contact)
        numpy_contact.together, numpy_contact.compiled = None, [False] * len(contact.obstacles)
        before = x.copy()
        Contacts.apply(contacts, numpy_x, numpy_v, dt, t, numpy_contact)
        compiled_apply(x, v, dt, t, contact)
        differences.append(max(np.abs(x - numpy_x).max(), dt * np.abs(v - numpy_v).max()))
        moved.append(int(np.any(x != before, axis=-1).sum()))
        points = x.reshape(-1, x.shape[-1])
        touched.update(number for number, obstacle in enumerate(contact.obstacles)
                       if (obstacle.query(points)[0] < 1e-6).any())

    contacts.apply = both
    integrator = make_integrator(scene.integrator, model)
    for step in range(steps):
        if before_step is not None:
            before_step(step, state)
        integrator.step(state, scene.dt)
    return np.array(differences), np.array(moved), touched, state


SOLIDS = [
    {"shape": "sphere", "center": [-0.35, 0.35, -0.1], "radius": 0.12, "friction": 0.3},
    {"shape": "capsule", "start": [0.05, 0.4, -0.4], "end": [0.15, 0.3, 0.4], "radius": 0.02},
    {"shape": "box", "center": [0.35, 0.3, 0.0], "size": [0.2, 0.01, 0.5], "angles": [10.0, 25.0, -15.0],
     "friction": 0.6},
    {"shape": "cylinder", "center": [-0.3, 0.2, 0.3], "radius": 0.15, "height": 0.05, "axis": [0.2, 1.0, 0.1],
     "friction": 1.0},
    {"shape": "half-plane", "point": [0.0, 0.0, 0.0], "normal": [0.05, 1.0, 0.0], "friction": 0.5},
]


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet"])
def test_the_compiled_pass_follows_the_numpy_one_against_every_3d_solid(integrator):
    """A cloth thrown down onto a ball, a thin rod, a thin tilted plate, a tilted table top and
    a sloping floor, with friction: each step's compiled passes give what the numpy ones give."""
    scene = sim3d.parse_scene({
        "dim": 3, "rows": 20, "cols": 20, "spacing": 0.05, "mass": 0.001, "km": 30.0, "kc": 1e-5, "damping": 0.001,
        "gravity": [0.0, -9.81, 0.0], "origin": [-0.5, 0.55, -0.5], "row_dir": [0.0, 0.0, 1.0],
        "col_dir": [1.0, 0.0, 0.0], "dt": 0.0005, "duration": 1.0, "integrator": integrator,
        "obstacles": SOLIDS}, "<test>")
    differences, moved, touched, state = _step_by_step(scene, 700, v0=np.array([0.0, -3.0, 0.0]))
    assert state.contact.together is not None
    assert touched == set(range(len(SOLIDS)))            # the cloth met every one of them
    assert differences.max() <= 1e-12


@pytest.mark.parametrize("degrees_a_step", [0.5, 30.0])
def test_the_compiled_pass_follows_the_numpy_one_against_a_paddle_turning_fast(degrees_a_step):
    """At 30 degrees a step the turn is cut into 30 pieces, each swept on its own."""
    paddle = {"shape": "box", "center": [0.0, -0.8], "size": [0.9, 0.04], "body": "kinematic",
              "pivot": [0.0, -0.8], "angular_velocity": degrees_a_step / 0.0005, "friction": 0.4}
    floor = {"shape": "segment", "start": [-2.0, -1.4], "end": [2.0, -1.4], "friction": 0.3}
    differences, moved, touched, state = _step_by_step(_cloth([paddle, floor]), 300, v0=np.array([0.0, -3.0]))
    assert state.contact.together is not None
    assert moved.sum() > 1000                            # the paddle and the floor did meet the cloth
    assert differences.max() <= 1e-12


def test_the_compiled_pass_tests_again_the_points_a_moving_box_comes_near():
    """A cloth hangs still, far from a box that then sweeps through it: the points skipped while
    far from every shape are caught by the box as the numpy pass catches them."""
    box = {"shape": "poly", "vertices": [[-1.6, -0.45], [-1.2, -0.45], [-1.4, -0.1]], "radius": 0.02,
           "body": "kinematic", "velocity": [2.0, 0.0], "friction": 0.3}
    cloth = _cloth([box], origin=[-0.4, 0.0], rows=12, cols=20, spacing=0.04, fixed=[[0, j] for j in range(20)],
                   damping=0.02)
    differences, moved, touched, state = _step_by_step(cloth, 1200)
    passes = state.contact.together
    skipped = np.all(passes._clearance > [0.0, passes._growth], axis=1)
    assert moved[:200].max() == 0 and moved.max() > 20   # the box came to the cloth, and pushed it
    assert skipped.any()                                 # while the cloth was far from it, it was not tested
    assert differences.max() <= 1e-12
    compiled, _ = _run(cloth, 1200, True)
    reference, _ = _run(cloth, 1200, False)
    assert np.abs(compiled - reference).max() <= 1e-9


def test_a_still_shape_moved_by_hand_has_every_point_tested_again():
    """A cloth hangs still, far from a static ball (its points skipped, a paddle turning
    elsewhere), until the ball is put into it by hand: the compiled pass must find the points
    now inside as the numpy pass does (a still shape's clearances do not count its moves)."""
    ball = {"shape": "circle", "center": [0.0, -1.5], "radius": 0.15}
    paddle = {"shape": "box", "center": [1.5, -1.5], "size": [0.3, 0.04], "body": "kinematic",
              "pivot": [1.5, -1.5], "angular_velocity": 200.0}
    cloth = _cloth([ball, paddle], origin=[-0.4, 0.0], rows=12, cols=20, spacing=0.04,
                   fixed=[[0, j] for j in range(20)], damping=0.02)

    def hand(step, state):
        if step == 300:
            ball = state.contact.obstacles[0]
            ball.body.position = (0.0, -0.2)           # into the cloth
            ball.settle()

    differences, moved, touched, state = _step_by_step(cloth, 400, before_step=hand)
    assert moved[:300].max() == 0 and moved[300:].max() > 10   # nothing touched until the ball came
    assert differences.max() <= 1e-12


def _sheet_3d(**values):
    base = {"dim": 3, "rows": 6, "cols": 6, "spacing": 0.05, "mass": 0.001, "km": 30.0, "kc": 0.0, "damping": 0.01,
            "gravity": [0.0, 0.0, 0.0], "origin": [0.0, 0.5, 0.0], "row_dir": [0.0, 0.0, 1.0],
            "col_dir": [1.0, 0.0, 0.0], "dt": 0.0005, "duration": 1.0,
            "obstacles": [{"shape": "sphere", "center": [0.1, 0.0, 0.1], "radius": 0.1},
                          {"shape": "half-plane", "point": [0, -1, 0], "normal": [0, 1, 0]}]}
    return sim3d.parse_scene({**base, **values}, "<test>")


class _OnePush:
    """Stands for self-collision: the first time it is applied, it pushes one point down, by
    most of its height above the floor (a layer above pressing on it)."""

    def __init__(self, point: int, by: float):
        self.point, self.by, self.done = point, by, False

    def start(self):
        return None                             # no memory: it acts once, on no pairs

    def apply(self, start, points, velocities, dt, memory, immovable=None):
        if not self.done:
            points[self.point, 1] -= self.by
            self.done = True


@pytest.mark.parametrize("compiled", [False, True])
def test_a_point_that_self_collision_moved_is_tested_from_where_it_was_put(compiled):
    """Self-collision moves points after the obstacles' passes: the next step's path starts
    there, and the floor must catch it (a point's clearance counts from where it was tested,
    not along the paths since)."""
    scene = _sheet_3d(origin=[0.0, 0.005, 0.0], obstacles=[{"shape": "half-plane", "point": [0, 0, 0],
                                                            "normal": [0, 1, 0]}], self_collision=True)
    model = build_model(scene)
    model.contacts.compiled = compiled
    model.contacts.self_collision = _OnePush(point=5, by=0.0049)
    state = model.initial_state()
    assert (state.contact.together is not None) == compiled
    lowest = np.inf
    for step in range(1, 5):                    # every point moves down 0.5 mm a step
        state.x[..., 1] -= 0.0005
        state.v[...] = [0.0, -0.0005 / scene.dt, 0.0]
        model.contacts.apply(state.x, state.v, scene.dt, step * scene.dt, state.contact)
        lowest = min(lowest, float(state.x[..., 1].min()))
    assert lowest >= 0.0


@pytest.mark.parametrize("compiled", [False, True])
def test_a_point_pinned_dragged_into_a_ball_and_let_go_is_put_out_of_it(compiled):
    """The live window pins a point, the hand drags it into a ball, and it is let go: the model
    is made again around the same state, and the point is taken out of the ball."""
    def steps(model, count):
        model.contacts.compiled = compiled
        integrator = make_integrator(scene.integrator, model)
        for _ in range(count):
            integrator.step(state, scene.dt)

    scene = _sheet_3d()
    first = build_model(scene)
    first.contacts.compiled = compiled
    state = first.initial_state()
    assert (state.contact.together is not None) == compiled
    steps(first, 5)                                             # free, 0.4 m above the ball
    state.x[2, 2] = [0.1, 0.0, 0.15]                            # pinned, and dragged into it
    steps(build_model(_sheet_3d(fixed=[[2, 2]])), 2)
    steps(build_model(scene), 1)                                # let go
    assert np.linalg.norm(state.x[2, 2] - [0.1, 0.0, 0.1]) >= 0.1 * (1 - 1e-9)
