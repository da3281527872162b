"""Springs that yield and break (``yield_strain``, ``break_strain``) and the initial
``velocity``, against physics: a bar that recoils, a bar pulled past yield whose permanent set
is what perfect plasticity predicts, a spring that breaks at the first step it is stretched
past the limit and never before, a cloth torn in two whose pieces keep their momentum, and an
energy ledger that still balances.
"""

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.core.errors import SceneError
from sim3d.core.integrators import make_integrator
from sim3d.core.simulate import build_model, simulate

KM, MASS, L0 = 40.0, 0.01, 0.1
OMEGA = np.sqrt(KM / MASS)


def _bar(speed: float, dt: float = 2e-5, **values):
    """Two points L0 apart (a 2 x 2 grid's first column), the first fixed, the second thrown
    away from it at ``speed`` [m/s]: one Hooke spring, no gravity."""
    base = dict(rows=2, cols=2, absent=[[0, 1], [1, 1]], spacing=L0, mass=MASS, km=KM, gravity=[0.0, 0.0],
                fixed=[[0, 0]], velocity=[[[0.0, 0.0], [0.0, 0.0]], [[0.0, -speed], [0.0, 0.0]]], dt=dt,
                duration=0.1)
    return sim2d.parse_scene({**base, **values}, "<bar>")


def _lengths(scene, steps: int):
    """The bar's length, its spring's rest length and whether it is intact after every step."""
    model = build_model(scene)
    state, step = model.initial_state(), make_integrator(scene.integrator, model)
    found = []
    for _ in range(steps):
        step.step(state, scene.dt)
        length = float(np.linalg.norm(state.x[1, 0] - state.x[0, 0]))
        springs = state.springs
        found.append((length, float(springs.rest[1][0]) if springs else L0, bool(springs.intact[1][0]) if springs
                      else True))
    return np.array(found), state


def test_below_the_yield_strain_a_bar_recoils_to_its_rest_length():
    """Thrown to a strain of 0.1 with a yield strain of 0.12: an elastic oscillation of
    amplitude speed / omega about L0, whose rest length never changes."""
    speed = 0.1 * L0 * OMEGA
    found, state = _lengths(_bar(speed, yield_strain=0.12), round(2 * np.pi / OMEGA / 2e-5))
    stretch = found[:, 0] - L0
    assert abs(stretch.max() - speed / OMEGA) < 1e-3 * speed / OMEGA
    assert abs(stretch.min() + speed / OMEGA) < 1e-3 * speed / OMEGA
    assert np.all(found[:, 1] == L0) and state.springs.plastic == 0.0
    assert abs(found[-1, 0] - L0) < 2e-3 * L0                 # a whole period later: back where it began


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet"])
def test_a_bar_pulled_past_yield_keeps_the_set_perfect_plasticity_predicts(integrator):
    """Thrown at a speed that would stretch it elastically to a strain of 0.3, with a yield
    strain of 0.1: it stretches elastically to l1 = (1 + y) L0, then flows, its rest length
    l / (1 + y) and its force ``km y l / (1 + y)``, until it stops at l_max, where
    ``m v^2 / 2 = km (y L0)^2 / 2 + km y / (2 (1 + y)) (l_max^2 - l1^2)``; its rest length is
    then ``l_max / (1 + y)`` (the yield law at the largest length), and so it stays while it
    swings back (its strain goes to -y at most)."""
    y, speed = 0.1, 0.3 * L0 * OMEGA
    l1 = (1 + y) * L0
    l_max = np.sqrt(l1**2 + (0.5 * MASS * speed**2 - 0.5 * KM * (y * L0) ** 2) * 2 * (1 + y) / (KM * y))
    predicted = l_max / (1 + y)
    errors = []
    for dt in (4e-5, 2e-5, 1e-5):
        found, state = _lengths(_bar(speed, dt, yield_strain=y, integrator=integrator), round(0.12 / dt))
        longest = int(np.argmax(found[:, 0]))
        assert found[longest, 1] == pytest.approx(found[longest, 0] / (1 + y), rel=1e-14)   # the law, step by step
        assert np.all(found[longest:, 1] == found[longest, 1])      # swinging back, it does not flow again
        errors.append(abs(found[-1, 1] - predicted) / predicted)
        assert state.springs.plastic > 0
    # measured at dt = 1e-5 s: 2e-8 (semi-implicit Euler, falling 4-fold a halving of dt), 1e-4
    # (velocity Verlet, 2-fold: the flow acts between its half kicks)
    assert errors[-1] < 2e-4
    assert errors[0] / errors[-1] > 3.0                             # converges as dt shrinks (order 1 at least)


def test_a_spring_breaks_at_the_first_step_its_strain_passes_the_limit_and_never_before():
    """Thrown fast, the bar's strain grows step by step: the spring is intact at every step's
    end up to the first whose strain passes ``break_strain``, broken from then on, and the
    freed point flies on at the speed it had."""
    limit = 0.2
    found, state = _lengths(_bar(2.0, 1e-4, break_strain=limit), 200)
    strain = (found[:, 0] - L0) / L0
    first = int(np.argmax(strain > limit))
    assert strain[first] > limit and np.all(strain[:first] <= limit)
    assert np.all(found[:first, 2]) and not np.any(found[first:, 2])
    assert state.springs.broken == 1
    speeds = np.diff(found[first:, 0]) / 1e-4
    assert np.ptp(speeds) < 1e-9                                    # no force once it has broken
    assert state.springs.fracture == pytest.approx(0.5 * KM * (found[first, 0] - L0) ** 2, rel=1e-12)


def _torn_cloth(backend="numba", dim=2, **values):
    """A 6 x 8 cloth with nothing fixed and no gravity, its left half thrown left and its right
    half right at 3 m/s: its middle tears, and the two halves fly apart."""
    rows, cols = 6, 8
    velocity = np.zeros((rows, cols, dim))
    velocity[:, : cols // 2, 0], velocity[:, cols // 2:, 0] = -3.0, 3.0
    velocity[:, :, 1] = np.linspace(-0.3, 0.3, rows)[:, None]      # and sheared a little
    base = dict(dim=dim, rows=rows, cols=cols, spacing=0.05, mass=0.002, km=50.0, kc=2e-4, gravity=[0.0] * dim,
                velocity=velocity.tolist(), break_strain=0.15, dt=1e-4, duration=0.05, backend=backend,
                sample_every=0.005)
    front = sim2d if dim == 2 else sim3d
    return front.parse_scene({**base, **values}, "<torn>")


@pytest.mark.parametrize("dim", [2, 3])
def test_a_cloth_torn_in_two_keeps_its_momentum_and_its_pieces_fly_apart(dim):
    scene = _torn_cloth(dim=dim)
    model = build_model(scene)
    state, step = model.initial_state(), make_integrator(scene.integrator, model)
    mass = model.surface.mass[..., None]
    momentum = (mass * state.v).sum(axis=(0, 1))
    for _ in range(scene.step_count):
        step.step(state, scene.dt)
        assert np.abs((mass * state.v).sum(axis=(0, 1)) - momentum).max() < 1e-14
    springs = state.springs
    assert springs.broken > 0
    middle = [k for k, family in enumerate(model.surface.families) if family.offset[1] != 0]
    cols = scene.cols
    for k in middle:          # every spring across the middle broke, no spring within a half did
        family = model.surface.families[k]
        start = np.arange(springs.intact[k].size) % cols
        end = start + family.offset[1]
        across = model.surface.spring_present[k] & ((start < cols // 2) != (end < cols // 2))
        assert not springs.intact[k][across].any()
    left, right = state.x[:, : cols // 2, 0], state.x[:, cols // 2:, 0]
    assert right.min() - left.max() > 0.1                         # apart, and flying apart


def test_the_torn_cloth_runs_the_same_on_both_backends():
    numba, numpy_ = simulate(_torn_cloth("numba", dim=3)), simulate(_torn_cloth("numpy", dim=3))
    assert np.abs(numba.x - numpy_.x).max() < 1e-12
    assert np.array_equal(numba.springs["intact"], numpy_.springs["intact"])


@pytest.mark.parametrize("integrator", ["velocity-verlet", "rk4"])
def test_the_ledger_balances_with_plastic_flow_and_fracture(integrator):
    """Nothing does work on the torn, yielding cloth from outside: the energy stored, plus what
    plastic flow and the broken springs took, stays the kinetic energy it was thrown with, to
    the integrator's own error (measured: 1e-4 of what the two took with velocity Verlet,
    1e-8 with RK4; the test allows 1e-3)."""
    run = simulate(_torn_cloth(dim=3, yield_strain=0.05, integrator=integrator))
    e = run.energy
    taken = e["plastic"] + e["fracture"]
    balance = e["total"] + taken
    assert taken[-1] > 0.03 * e["total"][0] and e["plastic"][-1] > 0 and e["fracture"][-1] > 0
    assert np.abs(balance - balance[0]).max() < 1e-3 * taken[-1]


def test_runs_of_one_model_share_no_springs():
    """Two runs of one model stepped in turn give what each gives alone."""
    scene = _torn_cloth(dim=2)
    model = build_model(scene)
    alone, step = model.initial_state(), make_integrator(scene.integrator, model)
    for _ in range(200):
        step.step(alone, scene.dt)
    a, b = model.initial_state(), model.initial_state()
    b.v *= 0.5                                   # b is thrown slower: it tears later, or not at all
    step_a, step_b = make_integrator(scene.integrator, model), make_integrator(scene.integrator, model)
    for _ in range(200):
        step_a.step(a, scene.dt)
        step_b.step(b, scene.dt)
    assert np.array_equal(a.x, alone.x)
    assert a.springs.broken == alone.springs.broken and b.springs.broken != a.springs.broken


@pytest.mark.parametrize("values, message", [
    ({"yield_strain": -0.1}, "'yield_strain' must not be negative, got -0.1"),
    ({"break_strain": -1}, "'break_strain' must not be negative, got -1"),
    ({"break_strain": 0.2, "km": 0.0}, "'break_strain' needs Hooke springs to act on: km is 0"),
    ({"velocity": [[0.0, 1.0]]}, "'velocity' must be a list of 2 numbers or a 3 x 4 x 2 array of numbers"),
    ({"velocity": [1.0, 2.0, 3.0]}, "'velocity' must be a list of 2 numbers (dim = 2), got [1.0, 2.0, 3.0]"),
    ({"velocity": [0.0, -1e200]},
     "'velocity' gives a point 1e+200 m/s: a surface moves slower than light, 2.998e+08 m/s"),
    ({"velocity": [[[0.0, 0.0]] * 4, [[0.0, 0.0]] * 4, [[3e8, 0.0]] + [[0.0, 0.0]] * 3]},
     "'velocity' gives a point 3e+08 m/s: a surface moves slower than light, 2.998e+08 m/s"),
])
def test_bad_values_are_named_in_one_line(values, message):
    with pytest.raises(SceneError) as error:
        sim2d.parse_scene({"rows": 3, "cols": 4, **values}, "bad.toml")
    assert str(error.value) == f"bad.toml: {message}"


def test_the_live_window_s_ledger_has_lines_for_plastic_flow_and_fracture():
    """The live run's ledger counts what the springs took as work lost, so that what it cannot
    explain stays the integrator's own error; the window draws only the springs still there."""
    from sim3d.apps.live import LiveRun
    live = LiveRun(_torn_cloth(dim=3, yield_strain=0.05, integrator="velocity-verlet"))
    live.step(500)
    springs, work = live.state.springs, live.ledger.work
    assert {"plastic flow", "fracture"} <= set(live.works_shown())
    assert work["plastic flow"] == -springs.plastic < 0 and work["fracture"] == -springs.fracture < 0
    assert abs(live.residual()) < 1e-3 * (springs.plastic + springs.fracture)
    present = live.springs_present()
    assert sum(int(p.sum()) for p in present) == live.surface.spring_count - springs.broken



def test_the_live_window_shows_strains_from_the_rest_lengths_the_springs_yielded_to():
    """The yield-strip thrown out past yield: the window's strains are from each spring's rest
    length now (at most the yield strain), not its first; a slider's new model keeps them."""
    from sim3d.apps.live import LiveRun
    live = LiveRun(sim2d.load_scene(sim2d.SCENE_DIR / "yield-strip.toml"))
    live.step(300)
    springs, first = live.state.springs, live.surface.spring_rest_length
    live.change(km=220.0)                          # a slider: a new model, the same springs
    assert live.state.springs is springs
    live.step(1)
    strains, present = live.strains(), live.springs_present()
    lengths = live._geometry.measure(live.state.x).length
    for strain, p, length, rest, start in zip(strains, present, lengths, springs.rest, first):
        np.testing.assert_array_equal(strain[p], length[p] / rest[p] - 1.0)
        assert np.all(np.abs(strain[p]) <= 0.1 + 0.01)
    assert max(float(np.max(np.abs(length[p] / start[p] - 1.0))) for p, length, start in zip(present, lengths, first)) > 0.2


def test_a_saved_run_keeps_its_springs_and_its_pictures_draw_the_broken_ones_gone(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sim2d.render2d import Frame, limits
    from sim3d.core.trajectory import load_trajectory
    run = simulate(_torn_cloth(dim=2, backend="numpy"))
    run.save(tmp_path / "torn.npz")
    again = load_trajectory(tmp_path / "torn.npz", sim2d.FRONT_END)
    for name in ("rest", "intact"):
        np.testing.assert_array_equal(again.springs[name], run.springs[name])
    for kind in ("plastic", "fracture"):
        np.testing.assert_array_equal(again.energy[kind], run.energy[kind])
    fig, ax = plt.subplots()
    frame = Frame(ax, again, limits(again))
    drawn = []
    for k in (0, len(again.t) - 1):
        frame.show(k)
        drawn.append(len(frame.structural.get_segments()) + len(frame.shear.get_segments()))
    plt.close(fig)
    intact = again.springs["intact"]
    assert drawn == [int(intact[0].sum()), int(intact[-1].sum())] and drawn[1] < drawn[0]


def test_describe_says_what_the_springs_do_past_their_elastic_range():
    from sim3d.apps.describe import describe
    text = describe(sim3d.load_scene("tear"))
    assert "yield at a strain of 0.25 and keep the set" in text and "break past a strain of 0.5" in text
    assert "thrown" in describe(sim2d.load_scene(sim2d.SCENE_DIR / "yield-strip.toml"))
    plain = describe(sim2d.load_scene("paper-5x5"))
    assert "yield" not in plain and "thrown" not in plain


def test_a_piece_torn_off_flies_on_without_the_guard_calling_it_a_blow_up():
    """The guard's stretch leaves broken springs out: a point freed at 20 m/s goes 120 m in 6 s,
    1,200 times the spring's first length, and the run goes on."""
    run = simulate(_bar(20.0, 1e-3, break_strain=0.2, duration=6.0, sample_every=1.0))
    assert np.linalg.norm(run.x[-1, 1, 0] - run.x[-1, 0, 0]) > 1000 * L0
    assert not run.springs["intact"][-1].any()


def test_what_the_springs_took_is_drawn_and_counted_where_it_should_be():
    from sim3d.apps.render import energy_figure
    from sim3d.core.errors import SimulationError
    from sim3d.core.simulate import memory_needed
    from sim3d.core.static import solve_static
    scene = _torn_cloth(dim=2, yield_strain=0.05)
    labels = [t.get_text() for t in energy_figure(simulate(scene)).legends[0].get_texts()]
    assert {"taken by plastic flow", "taken by broken springs", "total + taken by the springs"} <= set(labels)
    plain = scene.replace(yield_strain=0.0, break_strain=0.0)
    assert memory_needed(scene)[0] - memory_needed(plain)[0] >= (scene.step_count // scene.sample_stride + 2) * 4 * 48 * 9
    with pytest.raises(SimulationError, match="--static finds an elastic rest"):
        solve_static(scene.replace(velocity=[0.0, 0.0], fixed=[[0, 0]]))
