"""Contact with pymunk bodies (paper section 4.2): static, kinematic and dynamic, in 2D.

No point ends a step inside a solid, the velocity into it is removed, no energy is injected,
friction obeys Coulomb's law on both sides of tan(angle), fast points do not tunnel through
thin walls, moving bodies push, and dynamic bodies take the reaction (momentum conserved).
"""

import math

import numpy as np
import pymunk
import pytest

import sim2d
from sim2d.shapes import rotation
from sim3d.core.integrators import make_integrator
from sim3d.core.scene import table_of
from sim3d.core.simulate import MAX_STRETCH

from helpers import thin_wall_crossings


def _scene(**values):
    base = dict(rows=2, cols=8, spacing=0.05, mass=0.01, km=300.0, kc=0.0, damping=0.0, dt=0.0005,
                duration=1.0, gravity=[0.0, -9.81])
    return sim2d.parse_scene({**base, **values}, "<test>")


def _steps(scene, steps, space=None, v0=None):
    """Yield (model, state) after each of ``steps`` steps of ``scene``."""
    model = sim2d.build_model(scene, space)
    state = model.initial_state()
    if v0 is not None:
        state.v[...] = v0
    integrator = make_integrator(scene.integrator, model)
    for _ in range(steps):
        integrator.step(state, scene.dt)
        yield model, state


def _deepest(model, state) -> float:
    """The largest depth [m] of a point inside any obstacle (0 if none is inside)."""
    points = state.x.reshape(-1, 2)
    return max(0.0, *(-o.query(points)[0].min() for o in state.contact.obstacles))


def _total_energy(model, state) -> float:
    e = model.energies(state.x, state.v)
    return sum(e.values()) + state.world.energy()


BOX = {"shape": "box", "center": [0.2, -0.25], "size": [1.0, 0.4]}


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet"])
def test_a_cloth_dropped_on_a_box_never_ends_a_step_inside_and_gains_no_energy(integrator):
    scene = _scene(origin=[0.0, 0.1], obstacles=[BOX], integrator=integrator)
    energies, deepest = [], 0.0
    for model, state in _steps(scene, 2000):
        energies.append(_total_energy(model, state))
        deepest = max(deepest, _deepest(model, state))
    start = _total_energy(model, model.initial_state())
    assert deepest < 1e-12
    assert max(energies) <= start + 1e-9 * abs(start), "contact removes energy, never adds it"
    assert energies[-1] < start - 0.01 * abs(start), "the landing was inelastic"
    assert abs(state.x[..., 1].min() - (-0.05)) < 0.01, "it landed on the top face, at y = -0.05"


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet"])
def test_a_cloth_resting_on_a_box_settles_without_jitter(integrator):
    """(With friction: on a frictionless top, the sideways drift the landing leaves never stops.)
    With velocity Verlet, whose positions drift at the half-step velocity, sticking points had
    crept by a dt^2 / 2 a step: 5e-5 m of jitter in the last 0.5 s, and energy rising by 3e-5 J
    after the cloth had settled."""
    scene = _scene(origin=[0.0, 0.1], obstacles=[dict(BOX, friction=0.5)], damping=0.02, duration=4.0,
                   integrator=integrator)
    history = [(state.x.copy(), model.energies(state.x, state.v)["kinetic"], _total_energy(model, state))
               for model, state in _steps(scene, 8000)]
    last = np.array([x for x, _, _ in history[-1000:]])
    lying = last[-1][..., 1] < -0.05 + 1e-6
    assert lying.sum() == scene.cols, "the lower row lies on the top face"
    assert np.ptp(last[:, lying], axis=0).max() < 1e-12, "and does not move at all in the last 0.5 s"
    kinetic = np.array([k for _, k, _ in history])
    assert kinetic[-1] < 1e-6 * kinetic.max() and kinetic[-1] < kinetic[-1001], "the rest of it dies down"
    energy = np.array([e for _, _, e in history])
    lowest = int(np.argmin(energy))
    assert energy[lowest:].max() - energy[lowest] < 1e-6 * abs(energy[0]), "and its energy does not creep up"


def _incline(angle_deg, friction, shape="segment"):
    """A chain of points lying on a plank tilted by angle, and the direction down the slope.

    The chain is the lower row of a 2-row grid whose upper row is absent: every point touches
    the plank, so what is tested is Coulomb's law, not the bouncing of an elastic strip (which
    can slip in its transient even where a rigid block would stick)."""
    a = math.radians(angle_deg)
    down_slope = [math.cos(a), -math.sin(a)]
    up = [math.sin(a), math.cos(a)]
    if shape == "segment":
        plank = {"shape": "segment", "start": [-1.0 * down_slope[0], -1.0 * down_slope[1]],
                 "end": [3.0 * down_slope[0], 3.0 * down_slope[1]], "friction": friction}
    else:
        plank = {"shape": "box", "center": [1.0 * down_slope[0] - 0.05 * up[0], 1.0 * down_slope[1] - 0.05 * up[1]],
                 "size": [4.0, 0.1], "angle": -angle_deg, "friction": friction}
    # row 0 on top, row 1 on the plank: row_dir points down the normal
    origin = [0.05 * up[0], 0.05 * up[1]]
    return _scene(origin=origin, row_dir=[-up[0], -up[1]], col_dir=down_slope, km=3000.0, dt=0.0002,
                  absent=[[0, j] for j in range(8)], obstacles=[plank], duration=0.5), np.array(down_slope)


@pytest.mark.parametrize("shape", ["segment", "box"])
@pytest.mark.parametrize("angle, friction", [(20.0, 0.30), (20.0, 0.45)])
def test_a_chain_on_an_incline_sticks_below_tan_angle_and_slides_at_g_sin_minus_mu_cos_above(angle, friction, shape):
    scene, down_slope = _incline(angle, friction, shape)
    present = scene.point_masks()[0]
    start = None
    for _, state in _steps(scene, 2500):
        start = state.x[present].copy() if start is None else start
    travelled = (state.x[present] - start) @ down_slope
    speed = state.v[present] @ down_slope
    if friction > math.tan(math.radians(angle)):           # tan(20 deg) = 0.364
        assert np.abs(travelled).max() < 1e-12 and np.abs(speed).max() < 1e-12, "it sticks"
    else:
        a = math.radians(angle)
        expected = 9.81 * (math.sin(a) - friction * math.cos(a)) * 2500 * scene.dt
        np.testing.assert_allclose(speed, expected, rtol=1e-9, err_msg="it slides at g (sin - mu cos)")


def test_a_fast_cloth_does_not_tunnel_through_a_thin_segment():
    """At 40 m/s and dt = 0.005 s a point moves 0.2 m a step, four grid spacings: a segment of
    radius 0 has no inside, so only the swept test along each point's motion can stop it."""
    wall = {"shape": "segment", "start": [-1.0, 0.0], "end": [2.0, 0.0]}
    scene = _scene(origin=[0.0, 0.5], obstacles=[wall], gravity=[0.0, 0.0], dt=0.005, duration=0.2, km=20.0)
    crossed, landed = 0, 0
    for model, state in _steps(scene, 40, v0=np.array([0.0, -40.0])):
        crossed += int((state.x[..., 1] < 0).sum())
        on_wall = state.x[..., 1] < 1e-6
        landed = max(landed, int(on_wall.sum()))
        assert np.all(state.v[..., 1][on_wall] >= -1e-9), "no velocity into the wall"
    assert crossed == 0
    assert landed >= scene.cols, "the whole lower row was stopped on the wall"


def test_a_fast_point_is_caught_by_a_thin_vertical_wall():
    wall = {"shape": "segment", "start": [0.3, -1.0], "end": [0.3, 1.0]}
    scene = _scene(rows=2, cols=2, origin=[0.0, 0.05], obstacles=[wall], gravity=[0.0, 0.0], dt=0.01,
                   duration=0.1)
    for _, state in _steps(scene, 10, v0=np.array([100.0, 0.0])):
        assert state.x[..., 0].max() <= 0.3 + 1e-9


def test_a_point_starting_inside_a_solid_is_pushed_out_in_the_first_step_without_blowing_up():
    """Half the strip starts inside a ball. The first step puts those points on its surface,
    which stretches springs (energy the run did not start with, as the CLI warns). From then
    on, contact adds none: the total energy rises above what it was after that first step
    only by the integrator's own error, which halves with dt (semi-implicit Euler is first
    order), while no point is ever inside."""
    ball = {"shape": "circle", "center": [0.175, 0.0], "radius": 0.1}
    excess = []
    for dt in (5e-4, 2.5e-4, 1.25e-4):
        scene = _scene(origin=[0.0, 0.05], obstacles=[ball], duration=0.2, dt=dt)
        steps = _steps(scene, round(0.2 / dt))
        model, state = next(steps)
        assert _deepest(model, state) < 1e-12
        after_push = highest = _total_energy(model, state)
        for model, state in steps:
            assert _deepest(model, state) < 1e-12
            highest = max(highest, _total_energy(model, state))
        excess.append((highest - after_push) / after_push)
        assert np.isfinite(state.x).all() and model.max_stretch(state.x) < MAX_STRETCH   # the guard's bound
    assert excess[1] < 0.6 * excess[0] and excess[2] < 0.6 * excess[1], excess


def _moving_into(obstacle, state) -> float:
    """The largest speed [m/s] at which a point touching ``obstacle`` (left at its skin by the
    contact) moves into it, relative to its surface there (0 if none does). A point up to half
    a skin further out may not have been touched this step: it can approach at up to
    ``skin / (2 dt)``, a few 1e-7 m/s here."""
    distance, closest, normal = obstacle.query(state.x.reshape(-1, 2))
    on = distance < 1.5 * obstacle.skin
    relative = state.v.reshape(-1, 2)[on] - obstacle.velocity(closest[on])
    return max(0.0, *(-np.einsum("ij,ij->i", relative, normal[on]))) if on.any() else 0.0


def _pushed_by_the_only_body(scene, steps):
    """Run ``scene``, checking after every step that no point is inside its one moving body or
    moving into it; returns the body's obstacle, the last state and how many point-steps touched."""
    touched = 0
    for model, state in _steps(scene, steps):
        (obstacle,) = state.world.obstacles
        assert _deepest(model, state) < 1e-12
        assert _moving_into(obstacle, state) < 1e-6
        touched += int((obstacle.query(state.x.reshape(-1, 2))[0] < 1e-6).sum())
    return obstacle, state, touched


def test_a_sweeping_kinematic_bar_pushes_the_cloth_ahead_of_it():
    """The bar moves at 1 m/s: the points it meets leave at least as fast (the contact uses the
    body's velocity, not only its position), and none is ever inside it."""
    bar = {"shape": "box", "center": [-0.2, 0.0], "size": [0.1, 0.6], "body": "kinematic", "velocity": [1.0, 0.0]}
    scene = _scene(origin=[0.0, 0.05], obstacles=[bar], gravity=[0.0, 0.0], km=100.0, duration=0.6)
    obstacle, state, touched = _pushed_by_the_only_body(scene, 1200)
    assert obstacle.body.position.x == pytest.approx(-0.2 + 0.6, abs=1e-9)
    assert touched > 100
    assert state.x[..., 0].min() > obstacle.body.position.x + 0.05 - 1e-6, "all of the cloth is ahead of it"


def test_a_rotating_paddle_gives_touched_points_its_surface_velocity():
    paddle = {"shape": "box", "center": [0.25, 0.0], "size": [0.5, 0.04], "body": "kinematic", "pivot": [0.0, 0.0],
              "angular_velocity": 90.0}
    scene = _scene(rows=2, cols=2, spacing=0.05, origin=[0.3, 0.1], obstacles=[paddle], gravity=[0.0, 0.0],
                   km=10.0, duration=0.3)
    _, _, touched = _pushed_by_the_only_body(scene, 600)
    assert touched > 10


def _net_catch(**changes):
    return sim2d.load_scene("net-catch").replace(**changes)


def test_a_dropped_ball_sags_the_net_and_is_caught():
    run = sim2d.simulate(_net_catch())
    ball = run.poses[:, 0, :2]
    radius = run.scene.obstacles[0].radius
    net_line = run.x[0][..., 1].max()
    after = run.t >= 1.0
    assert ball[:, 1].min() < net_line - 0.1, "the net sagged under the ball"
    assert ball[after, 1].max() < net_line + radius, "it never bounced out"
    lowest_net = run.x[:, ..., 1].min()
    assert ball[:, 1].min() - radius > lowest_net - 1e-6, "it stayed on top of the net"
    corners = run.x[0][0, [0, -1], 0]
    assert np.all((ball[:, 0] > corners[0]) & (ball[:, 0] < corners[1])), "between the held corners"
    assert (run.energy["total"][1:] <= run.energy["total"][0] + 1e-9).all(), "the catch injects no energy"


def test_no_net_point_is_ever_inside_the_dynamic_ball():
    for model, state in _steps(_net_catch(duration=1.0), 2000):
        assert _deepest(model, state) < 1e-12


@pytest.mark.parametrize("gravity", [[0.0, 0.0], [0.0, -9.81]])
def test_net_and_ball_conserve_momentum_along_free_directions_when_nothing_is_fixed(gravity):
    """Every contact impulse on the net goes back, opposite, to the ball: along a direction that
    gravity does not act in, the total momentum stays what it was (to round-off)."""
    scene = _net_catch(fixed=[], damping=0.0, gravity=gravity, duration=1.0)
    ball = dict(table_of(scene.obstacles[0]), velocity=[1.5, -3.0])
    scene = scene.replace(obstacles=[ball])
    momentum = []
    for model, state in _steps(scene, 2000):
        body = state.world.obstacles[0].body
        net = np.einsum("ij,ijk->k", model.surface.mass, state.v)
        momentum.append(net + body.mass * np.array(tuple(body.velocity)))
    momentum = np.array(momentum)
    free = [0, 1] if not any(gravity) else [0]
    p0 = scene.obstacles[0].mass * np.array(ball["velocity"])
    np.testing.assert_allclose(momentum[:, free], np.broadcast_to(p0[free], (len(momentum), len(free))),
                               rtol=0, atol=1e-12 * np.abs(p0).max())
    assert np.abs(state.v).max() > 0.1, "the ball did hit the net"


def test_a_users_own_space_is_used_and_its_shapes_are_drawn(tmp_path):
    space = pymunk.Space()
    space.gravity = (0.0, -9.81)
    ramp = pymunk.Segment(space.static_body, (-0.5, -0.3), (1.0, -0.6), 0.02)
    ramp.friction = 0.2
    space.add(ramp)
    run = sim2d.simulate(_scene(origin=[0.0, 0.0], duration=0.5), space=space)
    assert [o.shape for o in run.scene.obstacles] == ["segment"]
    assert run.scene.obstacles[0].friction == 0.2
    assert run.x[-1][..., 1].max() < -0.2, "it fell onto the ramp"
    sim2d.save_png(run, tmp_path / "run.png", [0.0, 0.5])
    run.save(tmp_path / "run.npz")
    again = sim2d.load_trajectory(tmp_path / "run.npz")
    np.testing.assert_array_equal(again.poses, run.poses)


@pytest.mark.parametrize("body_mass", [10.0, 0.01, 0.001])
@pytest.mark.parametrize("friction", [1.0, 100.0])
def test_friction_with_a_light_dynamic_body_takes_energy_out_and_never_puts_it_in(body_mass, friction):
    """A cloth slides hard onto a free box, lighter than the cloth or much heavier. Friction
    impulses are solved with the box's mass and scaled as one to the Coulomb limit: the total
    energy of cloth and box only falls, and their momentum is kept (no gravity here)."""
    box = {"shape": "box", "center": [0.0, 0.0], "size": [1.0, 0.2], "body": "dynamic", "mass": body_mass,
           "friction": friction}
    scene = _scene(rows=2, cols=10, km=50.0, gravity=[0.0, 0.0], origin=[-0.2, 0.151], obstacles=[box])
    energies, momenta = [], []
    for model, state in _steps(scene, 100, v0=np.array([2.0, -2.0])):
        body = state.world.obstacles[0].body
        energies.append(_total_energy(model, state))
        momenta.append(np.einsum("ij,ijk->k", model.surface.mass, state.v) + body.mass * np.array(tuple(body.velocity)))
    start = 0.5 * model.surface.mass.sum() * 8.0
    assert max(energies) <= start * (1 + 1e-9) and energies[-1] < (1 - 1e-4) * start
    p0 = model.surface.mass.sum() * np.array([2.0, -2.0])
    np.testing.assert_allclose(momenta, np.broadcast_to(p0, (len(momenta), 2)), rtol=0, atol=1e-12)


def _run_counting_crossings(scene):
    previous, crossings = None, 0
    for model, state in _steps(scene, scene.step_count):
        points = state.x.reshape(-1, 2).copy()
        if previous is not None:
            crossings += thin_wall_crossings(state, previous, points)
        previous = points
    return model, state, crossings


def test_a_strip_dropped_into_a_v_of_two_thin_walls_stays_in_it():
    """A point sliding down one wall past the apex is pushed onto the other, not through it."""
    walls = [{"shape": "segment", "start": [-1.0, 0.5], "end": [0.0, 0.0]},
             {"shape": "segment", "start": [0.0, 0.0], "end": [1.0, 0.5]}]
    scene = _scene(cols=12, kc=0.003, damping=0.002, origin=[-0.275, 1.0], duration=1.5, obstacles=walls)
    _, state, crossings = _run_counting_crossings(scene)
    assert crossings == 0
    assert np.all(state.x[..., 1] >= 0.5 * np.abs(state.x[..., 0]) - 1e-9), "all of it above the V"


def test_a_ball_pressing_a_cloth_onto_a_thin_floor_does_not_push_it_through():
    """Squeezed between a falling dynamic ball and a fixed wall of radius 0, a point is left on
    the wall's side (the fixed solids have the last word), and the ball is held up."""
    floor = {"shape": "segment", "start": [-2.0, 0.0], "end": [2.0, 0.0], "friction": 0.3}
    ball = {"shape": "circle", "center": [0.0, 0.6], "radius": 0.15, "body": "dynamic", "mass": 1.0, "friction": 0.3}
    scene = _scene(cols=21, km=400.0, kc=0.001, damping=0.01, origin=[-0.5, 0.06], obstacles=[floor, ball],
                   duration=1.5)
    model, state, crossings = _run_counting_crossings(scene)
    assert crossings == 0 and state.x[..., 1].min() > 0
    assert state.world.obstacles[1].body.position.y > 0.15, "the ball rests on the cloth, above the floor"


@pytest.mark.parametrize("joint", [0.1, 0.3, 0.35])
def test_a_cloth_lying_across_the_joint_of_two_thin_floor_segments_stays_on_them(joint):
    floor = [{"shape": "segment", "start": [joint - 1.0, 0.0], "end": [joint, 0.0], "friction": 1.0},
             {"shape": "segment", "start": [joint, 0.0], "end": [joint + 1.0, 0.0], "friction": 1.0}]
    scene = _scene(cols=5, damping=0.01, origin=[joint - 0.1, 0.05], duration=0.5, obstacles=floor)
    _, state, crossings = _run_counting_crossings(scene)
    assert crossings == 0 and state.x[..., 1].min() >= 0


@pytest.mark.parametrize("half_length", [1.0, 1e4, 1e8])
def test_a_cloth_rests_at_the_same_height_on_a_thin_floor_however_long(half_length):
    """The skin a point is left at does not grow with the shape: 1e-9 m for a floor of a metre
    or of a hundred thousand kilometres."""
    floor = {"shape": "segment", "start": [-half_length, 0.0], "end": [half_length, 0.0], "friction": 0.5}
    scene = _scene(cols=4, origin=[0.0, 0.1], damping=0.05, duration=0.5, obstacles=[floor])
    for model, state in _steps(scene, 1000):
        pass
    assert state.world.obstacles[0].skin == 1e-9
    assert state.x[..., 1].min() == pytest.approx(1e-9, abs=1e-12)


def test_a_heavy_ball_falling_past_the_net_is_not_taken_for_a_blow_up():
    """The guard's energy scale counts the dynamic bodies' weight: pymunk's own first-order
    energy error on a 1e6 kg ball dwarfs the net's energy but is no divergence."""
    ball = {"shape": "circle", "center": [1.0, 0.8], "radius": 0.15, "body": "dynamic", "mass": 1e6}
    run = sim2d.simulate(_net_catch(obstacles=[ball], duration=0.2))
    assert run.poses[-1, 0, 1] == pytest.approx(0.8 - 0.5 * 9.81 * 0.2**2, abs=0.01)


def _body(mass, moment, velocity, spin):
    from sim2d.rigid import _RigidBody2D

    body = pymunk.Body(mass, moment)
    body.velocity, body.angular_velocity = tuple(velocity), spin
    return _RigidBody2D(body)


def _kinetic(body, mass, v) -> float:
    b = body.body
    return 0.5 * float(mass @ np.einsum("ij,ij->i", v, v)) + 0.5 * b.mass * b.velocity.dot(b.velocity) \
        + 0.5 * b.moment * b.angular_velocity ** 2


def _surface_velocity(body, points):
    b = body.body
    return np.array(tuple(b.velocity)) + b.angular_velocity * np.column_stack([-points[:, 1], points[:, 0]])


def test_friction_with_a_dynamic_body_is_limited_point_by_point():
    """Two points slide on a free box, one pressed into it hard, one barely touching: the first
    is stopped (its own limit allows it), the second slowed only as far as its own small
    limit; one factor for all would have left the first sliding too."""
    from sim3d.core.constraints import _coupled_normal_impulses, _coupled_velocity_change

    body = _body(5.0, 1.0, (0.0, 0.0), 0.0)
    points, normals = np.array([[-0.1, 0.0], [0.1, 0.0]]), np.array([[0.0, 1.0], [0.0, 1.0]])
    mass = np.array([0.01, 0.01])
    relative = np.array([[1.0, -5.0], [1.0, -1e-3]])         # both sliding at 1 m/s, approaching unlike
    lam = _coupled_normal_impulses(_body(5.0, 1.0, (0.0, 0.0), 0.0), points, normals, relative, mass)
    change, slip, stuck = _coupled_velocity_change(body, points, normals, relative, mass, friction=0.5)
    after = relative + change - _surface_velocity(body, points)
    assert abs(after[0, 0]) < 1e-9, "the point pressed hard sticks"
    assert abs(mass[1] * slip[1, 0]) == pytest.approx(0.5 * lam[1], rel=1e-9), "at its own limit"
    assert after[1, 0] > 0.9, "the point barely touching slides on"
    assert stuck.tolist() == [True, False]


@pytest.mark.parametrize("seed", range(40))
def test_friction_with_a_dynamic_body_stays_within_each_limit_and_never_adds_energy(seed):
    """Random points on random free bodies, light and heavy, with random velocities: every
    friction impulse is within its own point's Coulomb limit, and kinetic energy only falls."""
    from sim3d.core.constraints import _coupled_normal_impulses, _coupled_velocity_change

    rng = np.random.default_rng(seed)
    k = int(rng.integers(1, 12))
    body_mass, velocity, spin = 10.0 ** rng.uniform(-3, 2), rng.standard_normal(2), float(rng.standard_normal())
    make = lambda: _body(body_mass, body_mass * 0.05, velocity, spin)  # noqa: E731
    points = rng.uniform(-0.3, 0.3, (k, 2))
    angle = rng.uniform(0, 2 * np.pi, k)
    normals = np.column_stack([np.cos(angle), np.sin(angle)])
    mass = 10.0 ** rng.uniform(-3, 0, k)
    v = rng.standard_normal((k, 2)) * 2
    friction = float(rng.choice([0.1, 1.0, 10.0]))
    body = make()
    relative = v - _surface_velocity(body, points)
    lam = _coupled_normal_impulses(make(), points, normals, relative, mass)
    before = _kinetic(body, mass, v)
    change, slip, _ = _coupled_velocity_change(body, points, normals, relative, mass, friction)
    assert np.all(np.linalg.norm(mass[:, None] * slip, axis=1) <= friction * lam * (1 + 1e-9) + 1e-15)
    assert _kinetic(body, mass, v + change) <= before * (1 + 1e-12)


@pytest.mark.parametrize("body_mass", [20.0, 200.0])
def test_a_heavy_box_on_a_cloth_on_a_thin_floor_rests_on_the_cloth(body_mass):
    """The floor holds a heavy free box up through the cloth: the points the floor placed do
    not yield, so the box rests on them, above the floor, with no point inside it at the end
    of any step, and no energy gained once it rests. (Before, the box pushed them into the
    floor, the floor put them back inside the box, and the box sank 1 mm into the floor.)"""
    floor = {"shape": "segment", "start": [-2.0, 0.0], "end": [2.0, 0.0], "friction": 0.3}
    box = {"shape": "box", "center": [0.0, 0.3], "size": [0.4, 0.1], "body": "dynamic", "mass": body_mass,
           "friction": 0.3}
    scene = _scene(cols=21, km=400.0, kc=0.001, damping=0.01, origin=[-0.5, 0.07], obstacles=[floor, box],
                   duration=0.6)
    lowest, deepest, energies = np.inf, 0.0, []
    for model, state in _steps(scene, scene.step_count):
        body = state.world.obstacles[1].body
        lowest = min(lowest, *(body.local_to_world(v).y for v in state.world.obstacles[1].shape.get_vertices()))
        deepest = max(deepest, _deepest(model, state))
        energies.append(_total_energy(model, state))
    assert lowest > 0.0 and deepest == 0.0 and state.x[..., 1].min() > 0.0
    assert lowest < 1e-6, "the cloth under it is crushed: the floor holds the box, through it"
    # pymunk's own first-order step gains energy while the box falls; once it rests on the
    # cloth, what the cloth and the box hold only falls (the cloth's vibration aside)
    quarter = len(energies) // 4
    assert np.mean(energies[3 * quarter:]) < np.mean(energies[quarter:2 * quarter])


def _turned_once(turn_degrees, paddle=True):
    """A field of still points (no gravity, springs of no account) about the tip of a paddle
    that turns by ``turn_degrees`` in one step, counterclockwise about its end at the origin:
    (the paddle's obstacle or None, positions before, after)."""
    dt = 0.0005
    blade = {"shape": "box", "center": [0.275, 0.0], "size": [0.55, 0.06], "body": "kinematic", "pivot": [0.0, 0.0],
             "angular_velocity": turn_degrees / dt, "friction": 0.0}
    scene = _scene(rows=60, cols=60, spacing=0.005, km=1e-6, dt=dt, duration=dt, gravity=[0.0, 0.0],
                   origin=[0.42, 0.3], obstacles=[blade] if paddle else [])
    (model, state), = _steps(scene, 1)
    before = model.surface.positions.reshape(-1, 2)
    return (state.contact.obstacles[0] if paddle else None), before, state.x.reshape(-1, 2).copy()


@pytest.mark.parametrize("turn", [30.0, 60.0, 90.0])
def test_a_body_turning_tens_of_degrees_a_step_sweeps_what_it_meets_and_nothing_beyond_its_tip(turn):
    """In the paddle's frame a still point moves on an arc; taken as the straight chord over a
    30 degree turn, points up to 3.4 % beyond the tip were hit and left on the blade's line,
    past the tip. The turn is cut into pieces of a degree: a point beyond the tip is not
    touched, every point the blade's face sweeps is left ahead of it, none inside."""
    paddle, before, after = _turned_once(turn)
    _, _, untouched = _turned_once(turn, paddle=False)
    moved = np.any(after != untouched, axis=1)
    radius, angle = np.linalg.norm(before, axis=1), np.degrees(np.arctan2(before[:, 1], before[:, 0]))
    tip = math.hypot(0.55, 0.03)
    assert not np.any(moved & (radius > tip * (1 + 1e-6))), "nothing beyond the tip's reach is touched"
    assert not np.any(paddle.query(after)[0] < 0), "no point inside"
    face_start = np.degrees(np.arcsin(0.03 / radius))                # the leading face, at the start
    swept = (radius < tip - 1e-3) & (angle > face_start) & (angle < turn)
    assert swept.sum() > 100 and np.all(moved[swept])
    ahead = (after @ rotation(math.radians(turn)))[:, 1]            # across the blade, in its frame
    assert np.all(ahead[swept] >= 0.03), "left on the blade's leading face, not behind it"


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet"])
@pytest.mark.parametrize("body", ["kinematic", "dynamic"])
def test_a_cloth_resting_on_a_moving_box_settles_on_it(integrator, body):
    """A cloth resting on a box that carries it sideways at a steady 0.2 m/s (a kinematic box,
    or a heavy free one on a frictionless floor): once it has settled, the points lying on the
    box keep their place on it, with either integrator (velocity Verlet's sticking points had
    crept by a dt^2 / 2 a step, relative to the box)."""
    floor = {"shape": "segment", "start": [-50.0, -0.45], "end": [50.0, -0.45], "friction": 0.0}
    box = dict(BOX, friction=0.5, body=body, velocity=[0.2, 0.0])
    if body == "dynamic":
        box["mass"] = 1e4
    scene = _scene(origin=[0.0, 0.1], obstacles=[box] + ([floor] if body == "dynamic" else []), damping=0.02,
                   duration=3.0, integrator=integrator, gravity=[0.0, -9.81])
    history = []
    for model, state in _steps(scene, 6000):
        b = state.world.obstacles[0].body
        history.append([tuple(b.world_to_local(tuple(p))) for p in state.x[-1]])   # the lower row, on the box
    last = np.array(history[-1000:])
    assert np.allclose(last[-1][:, 1], 0.2, atol=1e-6), "the lower row lies on the box's top (0.2 m above its centre)"
    assert np.ptp(last, axis=0).max() < 1e-9, "and keeps its place on it in the last 0.5 s"
