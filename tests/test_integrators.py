"""Each integrator's order is measured, not assumed; the implicit ones are stable on stiff springs."""

import numpy as np
import pytest

import sim2d
from sim3d.core.integrators import INTEGRATORS, make_integrator
from sim3d.core.model import Dynamics, Model
from sim3d.core.surface import Surface

EXPECTED_ORDER = {"explicit-euler": 1, "semi-implicit-euler": 1, "velocity-verlet": 2, "rk4": 4, "implicit-euler": 1,
                  "bdf2": 2}


@pytest.fixture(scope="module")
def smooth():
    """The paper scene for 2 s: smooth (no contact), nonlinear, with a reference by RK4."""
    scene = sim2d.load_scene("paper-5x5").replace(duration=2.0, sample_every=0.5)
    return scene, sim2d.simulate(scene.replace(integrator="rk4", dt=0.0005))


@pytest.mark.parametrize("name", INTEGRATORS)
def test_measured_order_of_each_integrator(name, smooth):
    scene, reference = smooth
    errors = [np.abs(sim2d.simulate(scene.replace(integrator=name, dt=dt)).x - reference.x).max()
              for dt in (0.1, 0.05, 0.025)]
    slopes = np.log2(np.array(errors[:-1]) / errors[1:])
    np.testing.assert_allclose(slopes, EXPECTED_ORDER[name], atol=0.15)


@pytest.mark.parametrize("name", ["semi-implicit-euler", "velocity-verlet", "rk4"])
def test_orders_hold_with_velocity_dependent_forces(name):
    """Damping (and wind, below) depend on v: velocity Verlet keeps second order by a corrector."""
    scene = sim2d.load_scene("paper-5x5").replace(duration=2.0, sample_every=0.5, damping=2.0)
    reference = sim2d.simulate(scene.replace(integrator="rk4", dt=0.0005))
    errors = [np.abs(sim2d.simulate(scene.replace(integrator=name, dt=dt)).x - reference.x).max()
              for dt in (0.1, 0.05, 0.025)]
    np.testing.assert_allclose(np.log2(np.array(errors[:-1]) / errors[1:]), EXPECTED_ORDER[name], atol=0.15)


def test_velocity_verlet_is_second_order_in_a_gusting_wind():
    import sim3d
    scene = sim3d.load_scene("flag").replace(rows=5, cols=7, fixed=[[i, 0] for i in range(5)], duration=0.2,
                                             sample_every=0.05, damping=0.0)
    reference = sim3d.simulate(scene.replace(integrator="rk4", dt=0.05 / 1024))
    errors = [np.abs(sim3d.simulate(scene.replace(integrator="velocity-verlet", dt=dt)).x - reference.x).max()
              for dt in (0.05 / 64, 0.05 / 128, 0.05 / 256)]
    np.testing.assert_allclose(np.log2(np.array(errors[:-1]) / errors[1:]), 2.0, atol=0.2)


def test_velocity_verlet_evaluates_forces_once_a_step_without_velocity_dependent_forces(monkeypatch):
    scene = sim2d.load_scene("paper-5x5").replace(duration=1.0, integrator="velocity-verlet")
    model = sim2d.build_model(scene)
    calls = []
    original = Dynamics.acceleration
    monkeypatch.setattr(Dynamics, "acceleration", lambda *a, **k: calls.append(1) or original(*a, **k))
    sim2d.simulate(scene, model)
    assert len(calls) == scene.step_count + 1


def test_the_rk4_reference_is_far_more_accurate_than_the_errors_it_measures(smooth):
    scene, reference = smooth
    finer = sim2d.simulate(scene.replace(integrator="rk4", dt=0.00025))
    smallest_error = np.abs(sim2d.simulate(scene.replace(integrator="rk4", dt=0.025)).x - reference.x).max()
    assert np.abs(finer.x - reference.x).max() < 1e-3 * smallest_error


STIFF = dict(km=1e5, dt=1 / 30, duration=2.0, sample_every=1 / 30)


@pytest.mark.parametrize("name", ["implicit-euler", "bdf2"])
def test_implicit_steps_stay_stable_on_stiff_springs_with_large_steps(name):
    run = sim2d.simulate(sim2d.load_scene("hanging-cloth").replace(integrator=name, **STIFF))
    model = sim2d.build_model(run.scene)
    assert np.isfinite(run.x).all() and model.max_stretch(run.x[-1]) < 1.01
    assert run.energy["total"][-1] <= run.energy["total"][0]


@pytest.mark.parametrize("name", ["explicit-euler", "semi-implicit-euler", "velocity-verlet", "rk4"])
def test_explicit_methods_blow_up_there_and_are_stopped(name):
    with pytest.raises(sim2d.BlowUpError, match="blew up at step"):
        sim2d.simulate(sim2d.load_scene("hanging-cloth").replace(integrator=name, **STIFF))


@pytest.mark.parametrize("omega_dt", [0.1, 0.5, 2.0])
def test_implicit_euler_damps_an_oscillation_by_one_over_sqrt_1_plus_omega_dt_squared(omega_dt):
    """A free mass on a spring (no gravity), stretched and released: amplitude per step."""
    k, m = 4.0, 1.0
    dt = omega_dt / np.sqrt(k / m)
    x = np.array([[[0.0, 0.0], [0.0, -1.0]]]).reshape(2, 1, 2)
    model = Model(Surface(x, m, np.array([[True], [False]])), km=k, gravity=0.0, backend="numpy")
    state, step = model.initial_state(), make_integrator("implicit-euler", model)
    state.x[1, 0, 1] = -1.01                       # stretched by 0.01, released at rest
    energy = []
    for _ in range(6):
        step.step(state, dt)
        energy.append(0.5 * m * state.v[1, 0, 1] ** 2 + 0.5 * k * (state.x[1, 0, 1] + 1.0) ** 2)
    per_step = (energy[-1] / energy[0]) ** (1 / 10)     # amplitude factor = sqrt(energy factor)
    assert per_step == pytest.approx(1 / np.sqrt(1 + omega_dt**2), rel=1e-3)


def _free_oscillation(name, omega_dt, steps, tolerance=None):
    """The energy after each step of a free mass on a spring (no gravity), stretched by 0.01 and
    released at rest."""
    k, m = 4.0, 1.0
    dt = omega_dt / np.sqrt(k / m)
    x = np.array([[[0.0, 0.0], [0.0, -1.0]]]).reshape(2, 1, 2)
    model = Model(Surface(x, m, np.array([[True], [False]])), km=k, gravity=0.0, backend="numpy")
    state, step = model.initial_state(), make_integrator(name, model)
    if tolerance:
        step.TOLERANCE = tolerance
    state.x[1, 0, 1] = -1.01
    energy = []
    for _ in range(steps):
        step.step(state, dt)
        energy.append(0.5 * m * state.v[1, 0, 1] ** 2 + 0.5 * k * (state.x[1, 0, 1] + 1.0) ** 2)
    return np.array(energy)


@pytest.mark.parametrize("omega_dt", [0.3, 1.0, 3.0])
def test_bdf2_damps_an_oscillation_by_its_characteristic_root(omega_dt):
    """x' = v, v' = -w^2 x is y' = -i w y for y = w x + i v, so that BDF2's amplitude falls by
    the larger root of (1 + 2/3 i w dt) r^2 - 4/3 r + 1/3 a step (once the other, parasitic one,
    has died): 1/25 of backward Euler's loss at w dt = 0.3, a half at 3."""
    energy = _free_oscillation("bdf2", omega_dt, 40, tolerance=1e-12)
    per_step = (energy[-1] / energy[19]) ** (1 / 40)        # amplitude factor = sqrt(energy factor)
    root = max(abs(np.roots([1 + 2j / 3 * omega_dt, -4 / 3, 1 / 3])))
    assert 1 - per_step == pytest.approx(1 - root, rel=1e-3)
    euler = _free_oscillation("implicit-euler", omega_dt, 11, tolerance=1e-12)
    euler_per_step = (euler[-1] / euler[0]) ** (1 / 20)
    assert 1 - per_step < {0.3: 0.04, 1.0: 0.23, 3.0: 0.55}[omega_dt] * (1 - euler_per_step)
