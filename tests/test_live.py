"""The live run behind the window (sim3d.apps.live): changes that keep the state, the hand's
pull, pins, the energy ledger and the guard, tested against physics without a window."""

import subprocess
import sys

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.apps.live import LiveRun

from helpers import one_spring_scene, period_along_x, stretch_and_let_go


def paper(**changes) -> LiveRun:
    return LiveRun(sim2d.load_scene("paper-5x5").replace(**changes))


def drag_in_a_circle(live: LiveRun, point=(4, 4), seconds=2.0, radius=1.0, frame=0.02):
    """Hold ``point`` and move the cursor once round a circle, a frame at a time, then let go."""
    dt = live.scene.dt
    centre = live.state.x[point].copy()
    live.grab(point, centre)
    frames = round(seconds / frame)
    for k in range(frames):
        angle = 2 * np.pi * k / frames
        live.move(centre + radius * np.array([np.sin(angle), 1 - np.cos(angle)]))
        live.step(max(1, round(frame / dt)))
    live.release()


def test_a_change_builds_a_new_model_and_keeps_the_state():
    live = paper()
    live.step(100)
    x, v, t = live.state.x.copy(), live.state.v.copy(), live.state.t
    live.change(km=4.0, integrator="velocity-verlet")
    assert live.model.terms[0].name != "" and live.scene.km == 4.0 and live.scene.integrator == "velocity-verlet"
    np.testing.assert_array_equal(live.state.x, x)
    np.testing.assert_array_equal(live.state.v, v)
    assert live.state.t == t
    live.step(10)
    assert live.state.t == pytest.approx(t + 10 * live.scene.dt)


def test_the_energy_a_change_adds_goes_to_the_sliders_line():
    live = paper()
    live.step(200)                                  # the net is stretched now
    elastic, left_over = live.energies()["elastic"], live.residual()
    live.change(km=3.0)
    assert live.ledger.work["sliders"] == pytest.approx(2.0 * elastic, rel=1e-12)    # the same stretch, 3x stiffer
    assert live.residual() == pytest.approx(left_over, abs=1e-14)                     # the change itself is no error


def test_reset_is_a_new_state_of_the_scene_as_opened():
    live = paper()
    live.step(50)
    live.change(km=5.0)
    live.toggle_pin((4, 4))
    live.reset()
    assert live.state.t == 0.0 and live.scene.km == 1.0 and live.scene.fixed == ((0, 0),)
    np.testing.assert_array_equal(live.state.x, live.model.surface.positions)
    assert all(w == 0.0 for w in live.ledger.work.values())


def test_the_hand_pulls_a_point_to_the_cursor():
    live = paper()
    live.step(100)
    target = live.state.x[4, 4] + np.array([0.5, 0.8])
    model = live.model
    live.grab((4, 4), live.state.x[4, 4])
    for k in range(1, 31):                          # the cursor moves there over half a second
        live.move(live.state.x[4, 4] * 0 + live.hand.target + (target - live.hand.target) * k / 30)
        live.step(2)
    live.step(300)                                  # and stays
    lag = np.linalg.norm(live.state.x[4, 4] - target)
    pull = live.hand.stiffness * lag
    assert lag < 0.02 * live.scene.spacing, lag
    # what holds the point away from the cursor is the rest of the net: the hand's force
    # balances the springs' and gravity's on that point (the model's force: the hand is the
    # run's control, not a term of the model)
    assert pull == pytest.approx(np.linalg.norm(live.model.force(live.state.x, live.state.v)[4, 4]), abs=0.05)
    live.release()
    assert live.hand.point is None and not any(t.name == "mouse" for t in live.model.terms)
    assert live.model is model, "the hand took, moved and let go of a point without a new model"


def test_the_hand_is_the_runs_control_and_adds_nothing_when_it_holds_nothing():
    live = paper()
    live.step(20)
    x, v, dynamics = live.state.x, live.state.v, live.integrator.dynamics
    assert [t.name for t in live.model.terms] == ["gravity", "elasticity"]
    assert [t.name for t in dynamics.terms] == ["gravity", "elasticity", "mouse"]
    idle = dynamics.resultant(x, v, np.empty_like(x))
    np.testing.assert_array_equal(idle, live.model.force(x, v))
    live.grab((2, 2), x[2, 2] + [0.1, 0.0])
    assert [t.name for t in live.model.terms] == ["gravity", "elasticity"]
    pulled = dynamics.resultant(x, v, np.empty_like(x)) - live.model.force(x, v)
    assert pulled[2, 2, 0] > 0 and np.count_nonzero(np.any(pulled, axis=-1)) == 1, "the hand pulls its point alone"


def test_a_fixed_point_is_carried_by_the_hand_and_the_ledger_counts_the_work():
    live = paper()
    live.step(100)
    live.grab((0, 0), live.state.x[0, 0])
    live.move(live.state.x[0, 0] + [1.0, 0.0])
    np.testing.assert_allclose(live.state.x[0, 0], [1.0, 0.0])
    live.step(100)
    live.release()
    live.step(100)
    assert live.ledger.work["mouse"] > 0.1
    assert abs(live.residual()) < 0.01 * live.ledger.work["mouse"]


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "explicit-euler", "velocity-verlet", "rk4"])
def test_the_hands_work_is_the_kinetic_energy_it_gives_to_round_off(integrator):
    """With no other force, all the work of the hand goes into kinetic energy, and the ledger
    counts it as each explicit method applies it (every stage of RK4, the acceleration velocity
    Verlet reuses): the books balance to round-off."""
    live = paper(km=0.0, gravity=[0.0, 0.0], integrator=integrator)
    drag_in_a_circle(live, seconds=1.0)
    live.step(30)
    kinetic = live.energies()["kinetic"]
    assert kinetic > 0.1
    assert live.ledger.work["mouse"] == pytest.approx(kinetic, rel=1e-12)
    assert abs(live.residual()) < 1e-12 * kinetic


def dragged(integrator: str, dt: float) -> LiveRun:
    """The paper's net opened at its own dt, run at ``dt``: a second alone, a turn of the hand,
    a second alone."""
    live = paper(integrator=integrator)
    live.change(dt=dt)
    live.step(round(1.0 / dt))
    drag_in_a_circle(live)
    live.step(round(1.0 / dt))
    return live


def test_semi_implicit_euler_leaves_over_a_fraction_of_the_hands_work():
    for dt in (0.01, 0.005):
        live = dragged("semi-implicit-euler", dt)
        assert live.ledger.work["mouse"] > 1.0                       # the hand did real work
        assert abs(live.residual()) < 0.005 * live.ledger.work["mouse"]


@pytest.mark.parametrize("integrator", ["velocity-verlet", "rk4"])
def test_what_second_order_or_better_methods_leave_over_shrinks_as_dt_squared(integrator):
    """The same hand at a smaller dt: what is left over shrinks at least as dt^2."""
    left_over = [abs(dragged(integrator, dt).residual()) for dt in (0.01, 0.005, 0.0025)]
    assert left_over[0] < 0.01 * 4.0
    assert left_over[0] / left_over[1] > 3.5 and left_over[1] / left_over[2] > 3.5


def test_forward_euler_gains_energy_that_no_work_explains():
    live = paper(integrator="explicit-euler")
    gains = []
    for _ in range(3):
        live.step(200)
        gains.append(live.residual())
    assert 0 < gains[0] < gains[1] < gains[2]


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "implicit-euler", "bdf2"])
def test_damping_work_is_what_the_damping_took(integrator):
    """BDF2's velocity change carries a third of the last step's, forces and all: its books
    carry a third of the last step's kicks."""
    live = paper(damping=0.05, integrator=integrator)
    live.step(1000 if integrator == "semi-implicit-euler" else 300)
    damping = live.ledger.work["damping"]
    assert damping < -0.01
    assert abs(live.residual()) < 0.05 * abs(damping)


def test_contact_work_converges_and_the_left_over_shrinks_with_dt():
    """The paddle (a body the scene moves) pushes the net: the contact pass does work, which
    the ledger counts; velocity Verlet leaves almost nothing over."""
    results = []
    for factor in (1, 2):
        scene = sim2d.load_scene("paddle")
        live = LiveRun(scene.replace(dt=scene.dt / factor, integrator="velocity-verlet", duration=1.0))
        live.step(round(1.2 / live.scene.dt))
        results.append((live.ledger.work["contact"], abs(live.residual())))
    (contact, left), (finer, finer_left) = results
    assert finer > 1.0 and contact == pytest.approx(finer, rel=0.05)
    assert finer_left < 0.01 * finer and finer_left < left


def test_pinning_holds_a_point_where_it_is_and_takes_its_kinetic_energy():
    live = paper()
    live.step(150)
    where, v = live.state.x[4, 4].copy(), live.state.v[4, 4].copy()
    kinetic, left_over = live.energies()["kinetic"], live.residual()
    live.toggle_pin((4, 4))
    assert (4, 4) in live.scene.fixed and live.surface.fixed[4, 4]
    assert live.ledger.work["mouse"] == pytest.approx(-0.5 * float(v @ v), rel=1e-12)
    assert live.energies()["kinetic"] == pytest.approx(kinetic - 0.5 * float(v @ v))
    assert live.residual() == pytest.approx(left_over, abs=1e-14)     # the books still balance
    live.step(100)
    np.testing.assert_array_equal(live.state.x[4, 4], where)
    live.toggle_pin((4, 4))
    live.step(100)
    assert not live.surface.fixed[4, 4] and np.linalg.norm(live.state.x[4, 4] - where) > 0.01


def test_a_changed_km_changes_the_period_as_sqrt_m_over_k():
    """One free point on one spring: its period is 2 pi sqrt(m / km), before and after km changes."""
    live = LiveRun(one_spring_scene())
    assert live.surface.spring_count == 1
    stretch_and_let_go(live)
    assert period_along_x(live) == pytest.approx(2 * np.pi * np.sqrt(1.0 / 1.0), rel=2e-3)
    live.change(km=4.0)
    assert period_along_x(live) == pytest.approx(2 * np.pi * np.sqrt(1.0 / 4.0), rel=2e-3)


def test_a_blow_up_stops_the_run_with_the_guards_message():
    live = paper()
    live.change(dt=1.0, km=50.0)                    # far above the stable limit
    assert "stable limit" in live.warning()
    taken = live.step(5000)
    assert live.blow_up is not None and "blew up" in live.blow_up and taken < 5000
    assert live.step(10) == 0                       # stopped, until reset
    live.reset()
    assert live.blow_up is None and live.step(10) == 10


def test_the_warning_names_the_stable_limit_and_forward_eulers_gain():
    live = paper()
    assert live.warning() is None
    live.change(integrator="explicit-euler")
    assert "gains energy at every dt" in live.warning()
    live.change(integrator="implicit-euler", dt=5.0)
    assert live.warning() is None


def test_the_hands_spring_stays_stable_at_every_integrators_dt():
    for name in ("semi-implicit-euler", "velocity-verlet", "rk4", "implicit-euler"):
        live = paper(integrator=name, km=20.0)
        live.step(50)
        drag_in_a_circle(live, seconds=1.0)
        assert live.blow_up is None, name
        assert np.isfinite(live.state.x).all()


def test_the_fused_pass_books_each_force_as_the_stages_heard_would():
    """The paper's step on the numba backend is one compiled pass, which books the step itself
    (the compiled damping's work, the wind's and the hand's forces): its ledger is the numpy
    backend's, whose books hear the stage, to round-off."""
    lines = []
    for backend in ("numba", "numpy"):
        live = LiveRun(sim3d.load_scene("flag").replace(backend=backend, damping=0.05))
        assert live.books.hears() == (backend == "numpy")
        live.step(100)
        live.grab((7, 15), live.state.x[7, 15] + [0.0, 0.1, 0.1])
        live.step(100)
        live.release()
        live.step(50)
        lines.append(live.ledger.work)
    fused, heard = lines
    for name in ("damping", "wind", "mouse"):
        assert abs(fused[name]) > 1e-4 and fused[name] == pytest.approx(heard[name], rel=1e-9), name


def test_two_terms_of_one_name_both_go_on_its_line():
    """A damping of one's own beside the scene's (both called "damping"): the line has the work of
    both, on the fused pass and heard stage by stage alike."""
    from sim3d.core.forces import Damping
    lines = []
    for backend in ("numba", "numpy"):
        live = LiveRun(sim2d.load_scene("paper-5x5").replace(damping=0.05, backend=backend),
                       forces=[lambda surface: Damping(surface, 0.03)])
        live.step(1000)
        assert abs(live.residual()) < 0.05 * abs(live.ledger.work["damping"])
        lines.append(live.ledger.work["damping"])
    assert lines[0] < -0.01 and lines[0] == pytest.approx(lines[1], rel=1e-9)


def test_3d_scenes_run_live_with_their_solids_and_wind():
    live = LiveRun(sim3d.load_scene("flag"))
    live.step(400)
    assert live.ledger.work["wind"] != 0.0 and live.ledger.work["damping"] < 0.0
    assert abs(live.residual()) < 0.05 * abs(live.ledger.work["wind"])


def test_prepare_compiles_every_kernel_the_window_steps_with_before_it_opens(tmp_path):
    """The window never freezes while numba compiles: the fused step, the separate resultant
    (a point held) and the contact passes are ready before it opens (in a process of its own:
    compiled there, or loaded from numba's cache)."""
    code = ("import sim2d\nfrom sim3d.apps.live import prepare\nfrom sim3d.core import kernels\n"
            "from sim2d import shape_kernels\n"
            "prepare(sim2d.load_scene('drape-ball'))\n"
            "print(*(len(k.signatures) > 0 for k in (kernels.forces_then_step, kernels.surface_forces, "
            "shape_kernels.first_pass_serial)))")
    result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["True", "True", "True"]
