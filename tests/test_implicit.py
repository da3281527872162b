"""The implicit step: its banded Hessian, its quasi-Newton solver, and the equation it solves.

The Hessian is held to the springs' analytic derivative (where no spring is compressed) and
to the clamp's formula (where one is); the solver to a quadratic's known minimum; a step to
backward Euler's equation, and BDF2's to its own; and a stiff cloth at a frame's dt, which the
Newton and conjugate gradients step this replaced blew up on at its third step, to staying
bounded.
"""

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.core.grid import as_vector_field, vector_field
from sim3d.core.hessian import SpringHessian
from sim3d.core.integrators import make_integrator
from sim3d.core.model import Model
from sim3d.core.nonlinear_solve import minimise
from sim3d.core.simulate import build_model, simulate
from sim3d.core.surface import Surface

from helpers import DIMS, flat_grid, model, perturbed


def _dense(hessian: SpringHessian) -> np.ndarray:
    """The symmetric matrix of LAPACK's upper banded form, in the hessian's own numbering."""
    upper, band = hessian._upper, hessian.band
    n = upper.shape[1]
    A = np.zeros((n, n))
    for offset in range(band + 1):
        columns = np.arange(offset, n)
        A[columns - offset, columns] = A[columns, columns - offset] = upper[band - offset, columns]
    return A


def _apply(hessian: SpringHessian, w: np.ndarray) -> np.ndarray:
    """The dense matrix times the vector field w, as a vector field."""
    ordered = np.empty(w.size)
    ordered[hessian._dof] = np.asarray(w).reshape(-1)
    return (_dense(hessian) @ ordered)[hessian._dof].reshape(w.shape)


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("shape", [(4, 6), (6, 4)])
def test_the_banded_hessian_is_m_plus_dt_c_minus_dt2_df_dx_where_no_spring_is_compressed(dim, shape):
    m = model(*shape, dim=dim, km=50.0, damping=0.3, gravity=[0.0, -9.81, 0.0][:dim],
              fixed=np.eye(*shape, dtype=bool))
    x = as_vector_field(perturbed(m.surface.positions * 1.02, 1e-4))      # every spring stretched
    dt, free = 0.01, m.free_filter
    hessian = SpringHessian(m)
    hessian.factor(x, dt)
    w = as_vector_field(np.random.default_rng(2).standard_normal(x.shape)) * free
    derivative = m.dynamics().derivative(x, as_vector_field(np.zeros_like(x)), 0.0, analytic=True)
    out = vector_field(*x.shape)
    derivative(as_vector_field(dt * w), as_vector_field(w), out)           # dt dF/dx w + dF/dv w
    expected = (m.surface.mass[..., None] * w - dt * out) * free
    assert np.abs(_apply(hessian, w) * free - expected).max() <= 1e-12 * np.abs(expected).max()
    assert hessian.band < x.size // 2, "numbered along the shorter side, the matrix is banded"


@pytest.mark.parametrize("stretch", [0.9, 1.1])
def test_a_spring_adds_km_along_itself_and_across_only_what_stretching_gives(stretch):
    """Two points, one spring along x: ``km (u u^T + max(0, 1 - L0 / l) (I - u u^T))``."""
    surface = Surface(flat_grid(1, 2, 3), 0.5)
    m = Model(surface, km=40.0, gravity=0.0, backend="numpy")
    x = as_vector_field(surface.positions.copy())
    x[0, 1, 0] = stretch                                                    # rest length 1
    dt = 0.1
    hessian = SpringHessian(m)
    hessian.factor(x, dt)
    across = max(0.0, 1.0 - 1.0 / stretch)
    block = dt * dt * 40.0 * np.diag([1.0, across, across])
    expected = np.block([[0.5 * np.eye(3) + block, -block], [-block, 0.5 * np.eye(3) + block]])
    order = hessian._dof                    # (point, coordinate) -> the hessian's row
    assert np.allclose(_dense(hessian)[np.ix_(order, order)], expected, rtol=0, atol=1e-15)


def test_the_solver_finds_a_quadratics_minimum_and_in_one_step_with_the_exact_hessian():
    rng = np.random.default_rng(5)
    root = rng.standard_normal((30, 30))
    Q = root @ root.T + 0.1 * np.eye(30)
    b = rng.standard_normal(30)
    answer = np.linalg.solve(Q, b)

    def gradient(v, out):
        out[...] = Q @ v - b

    def energy(v):
        return 0.5 * v @ Q @ v - b @ v

    for precondition, most in [(lambda r, out: out.__setitem__(slice(None), np.linalg.solve(Q, r)), 1),
                               (lambda r, out: np.divide(r, np.diag(Q), out=out), 400)]:
        v = np.zeros(30)
        iterations, converged = minimise(gradient, energy, precondition, v,
                                         lambda v, g, s: np.linalg.norm(g) <= 1e-10 * np.linalg.norm(b),
                                         max_iterations=most)
        assert converged and iterations <= most
        assert np.abs(v - answer).max() <= 1e-8 * np.abs(answer).max()


@pytest.mark.parametrize("name, load", [("stiff-cloth", sim2d.load_scene), ("drape", sim3d.load_scene)])
def test_a_step_solves_backward_eulers_equation(name, load):
    """After each step, ``M (v1 - v0) = dt F(x1, v1)`` on the free points, to the tolerance
    asked (tightened here) relative to the step's change."""
    scene = load(name).replace(backend="numpy")
    m = build_model(scene)
    integrator = make_integrator("implicit-euler", m)
    integrator.TOLERANCE = 1e-10
    state = m.initial_state()
    mass, free, dt = m.surface.mass[..., None], m.free_filter, 1 / 30
    for _ in range(3):
        v0 = np.array(state.v)
        integrator.step(state, dt)
        F = m.dynamics().resultant(state.x, state.v, vector_field(*state.x.shape), state.t)
        residual = (mass * (state.v - v0) - dt * F) * free
        assert np.linalg.norm(residual) <= 1e-7 * np.linalg.norm(mass * (state.v - v0) * free)


@pytest.mark.parametrize("name, load", [("stiff-cloth", sim2d.load_scene), ("drape", sim3d.load_scene)])
def test_a_bdf2_step_solves_its_equation_from_the_last_two_states(name, load):
    """After the first step (backward Euler's), ``M (v1 - v^) = h F(x1, v1)`` and
    ``x1 = x^ + h v1`` with ``h = 2 dt / 3``, ``x^ = (4 x0 - x-1) / 3``, ``v^ = (4 v0 - v-1) / 3``."""
    scene = load(name).replace(backend="numpy")
    m = build_model(scene)
    integrator = make_integrator("bdf2", m)
    integrator.TOLERANCE = 1e-10
    state = m.initial_state()
    mass, free, dt, h = m.surface.mass[..., None], m.free_filter, 1 / 30, 2 / 90
    history = [(np.array(state.x), np.array(state.v))]
    for _ in range(4):
        integrator.step(state, dt)
        history.append((np.array(state.x), np.array(state.v)))
    for (x_before, v_before), (x0, v0), (x1, v1) in zip(history, history[1:], history[2:]):
        x_hat, v_hat = (4 * x0 - x_before) / 3, (4 * v0 - v_before) / 3
        np.testing.assert_allclose(x1, x_hat + h * v1, rtol=0, atol=1e-14)
        F = m.dynamics().resultant(as_vector_field(x1), as_vector_field(v1), vector_field(*x1.shape), 0.0)
        residual = (mass * (v1 - v_hat) - h * F) * free
        assert np.linalg.norm(residual) <= 1e-7 * np.linalg.norm(mass * (v1 - v_hat) * free)


def test_bdf2_restarts_with_backward_euler_when_the_state_or_dt_changes():
    """Its history is two states a dt apart: a state changed from outside (a reset, a dragged
    point), or another dt, makes the next step backward Euler's, bit for bit."""
    scene = sim3d.load_scene("drape").replace(backend="numpy", rows=8, cols=8, fixed=[[0, 0], [0, 7]])
    m = build_model(scene)
    bdf2, euler = make_integrator("bdf2", m), make_integrator("implicit-euler", m)

    def both_from(state, dt):
        other = m.initial_state()
        other.x[...], other.v[...], other.t = state.x, state.v, state.t
        bdf2.step(state, dt)
        euler.step(other, dt)
        return np.array_equal(state.x, other.x) and np.array_equal(state.v, other.v)

    state = m.initial_state()
    assert both_from(state, 0.01), "the first step"
    assert not both_from(state, 0.01), "the second uses the history"
    state.x[3, 3, 1] += 1e-3
    assert both_from(state, 0.01), "after the state was moved"
    assert not both_from(state, 0.01)
    state.v[4, 4, 0] += 1e-3
    assert both_from(state, 0.01), "after a velocity was changed"
    assert not both_from(state, 0.01)
    assert both_from(state, 0.005), "at another dt"
    fresh = m.initial_state()
    fresh.x[...], fresh.v[...], fresh.t = state.x, state.v, state.t
    assert both_from(fresh, 0.005), "on another state (a reset)"


def test_bdf2_lands_on_a_floor_without_bouncing():
    """Contact stops a point dead (a perfectly inelastic catch); BDF2's history must not replay
    a third of that correction each step after it (it did: the sheet bounced back at 1.5 m/s)."""
    scene = sim3d.parse_scene(dict(
        name="landing", dim=3, rows=2, cols=2, spacing=0.1, mass=0.01, km=50.0, gravity=[0.0, -9.81, 0.0],
        origin=[0.0, 0.05, 0.0], row_dir=[0.0, 0.0, 1.0], col_dir=[1.0, 0.0, 0.0], integrator="bdf2", dt=0.002,
        duration=0.3, obstacles=[{"shape": "half-plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0]}]))
    m = build_model(scene)
    state, step = m.initial_state(), make_integrator("bdf2", m)
    state.v[..., 1] = -3.0
    landed, energies = False, []
    for _ in range(150):
        step.step(state, scene.dt)
        landed = landed or state.x[..., 1].min() <= 1e-6
        if landed:
            assert state.v[..., 1].max() <= 1e-9 and state.x[..., 1].max() <= 1e-6
            energies.append(sum(m.energies_of(state).values()))
    assert landed and np.all(np.diff(energies) <= 1e-12)


@pytest.mark.parametrize("integrator", ["implicit-euler", "bdf2"])
def test_a_stiff_cloth_in_frame_rate_steps_stays_bounded(integrator):
    """stiff-drape cut to 12 x 12 (km = 60000 on 1 g points: an explicit dt below 0.1 ms) at
    dt = 1/60: the step it replaced blew up at its third step; the largest stretch stays under
    1.1 and the energy never rises above its start (implicit Euler's only falls)."""
    scene = sim3d.load_scene("stiff-drape").replace(rows=12, cols=12, fixed=[[0, 0], [0, 11]], duration=0.25,
                                                    integrator=integrator)
    run = simulate(scene)
    m = build_model(scene)
    assert max(m.max_stretch(x) for x in run.x) <= 1.1
    if integrator == "implicit-euler":
        assert np.all(np.diff(run.energy["total"]) <= 1e-9 * np.abs(run.energy["total"]).max())
    else:                                   # BDF2 need not lose energy every step; it never gains
        assert run.energy["total"].max() <= run.energy["total"][0]
    assert run.x[-1][..., 1].min() < -0.1, "it has fallen and hangs"
