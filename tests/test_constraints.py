"""Constraints (paper section 4): fixed points never move; contact keeps points out of solids."""

import numpy as np
import pytest

from sim3d.core.integrators import INTEGRATORS, make_integrator
from sim3d.core.model import Model
from sim3d.core.obstacles import HalfPlane
from sim3d.core.stability import STABILITY_CONSTANT
from sim3d.core.surface import Surface

from helpers import flat_grid, perturbed


def _run(m, integrator, dt, steps, x=None, v=None):
    state = m.initial_state()
    if x is not None:
        state.x[...] = x
    if v is not None:
        state.v[...] = v
    step = make_integrator(integrator, m)
    for _ in range(steps):
        step.step(state, dt)
        yield state


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_fixed_points_never_move(integrator, dim):
    fixed = np.zeros((6, 6), bool)
    fixed[0, 0] = fixed[0, 5] = fixed[3, 2] = True
    gravity = np.zeros(dim)
    gravity[1] = -9.81
    m = Model(Surface(flat_grid(6, 6, dim, 0.1), 0.01, fixed), km=100.0, kc=0.01, damping=0.01, gravity=gravity, backend="numpy")
    start = m.surface.positions[fixed].copy()
    for state in _run(m, integrator, 1e-4, 500):
        assert np.array_equal(state.x[fixed], start)
        assert not state.v[fixed].any()
    assert np.abs(state.x[~fixed] - m.surface.positions[~fixed]).max() > 1e-3, "the rest did move"


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_momentum_is_conserved_without_gravity_and_fixed_points(integrator, dim):
    mass = np.linspace(0.5, 1.5, 25).reshape(5, 5)
    m = Model(Surface(flat_grid(5, 5, dim), mass), km=20.0, kc=0.5, gravity=0.0, backend="numpy")
    v0 = perturbed(np.zeros((5, 5, dim)), 1.0, seed=4)
    x0 = perturbed(m.surface.positions, 0.1, seed=5)
    p0 = np.einsum("ij,ijk->k", mass, v0)
    for state in _run(m, integrator, 1e-3, 500 if STABILITY_CONSTANT[integrator] == np.inf else 2000, x0, v0):
        pass
    p = np.einsum("ij,ijk->k", mass, state.v)
    np.testing.assert_allclose(p, p0, atol=1e-11 * np.abs(v0).max() * mass.sum())
    assert np.abs(state.v - v0).max() > 0.1, "the springs did act"


def test_half_plane_answers_the_obstacle_protocol(dim):
    normal = np.ones(dim)
    floor = HalfPlane(np.zeros(dim), 2 * normal)   # normalised by the half-plane itself
    points = perturbed(np.zeros((50, dim)), 2.0, seed=1)
    distance, closest, n = floor.query(points)
    unit = normal / np.linalg.norm(normal)
    np.testing.assert_allclose(distance, points @ unit)
    np.testing.assert_allclose(closest @ unit, 0.0, atol=1e-14)
    np.testing.assert_allclose(closest + distance[:, None] * unit, points)
    np.testing.assert_allclose(n, np.broadcast_to(unit, points.shape))


def _dropped_net(dim, height=0.3):
    rows = cols = 8
    x = flat_grid(rows, cols, dim, 0.1)
    if dim == 3:   # lay it flat, horizontal, above a floor y = 0
        x = x[..., [0, 2, 1]]
    x[..., 1] += height - x[..., 1].min()    # lowest point at ``height`` above the floor
    gravity = np.zeros(dim)
    gravity[1] = -9.81
    up = np.zeros(dim)
    up[1] = 1.0
    return Model(Surface(x, 0.02), km=200.0, kc=0.005, damping=0.01, gravity=gravity,
                 obstacles=[HalfPlane(np.zeros(dim), up)], backend="numpy")


def test_no_point_ends_a_step_inside_the_floor(dim):
    m = _dropped_net(dim)
    touched = False
    for state in _run(m, "semi-implicit-euler", 5e-4, 3000):
        assert state.x[..., 1].min() >= 0.0
        touched |= bool((state.x[..., 1] == 0.0).any())
    assert touched, "the net reached the floor"


def test_contact_injects_no_energy(dim):
    """Energy, with what damping took out added back, never rises above where it started."""
    m = _dropped_net(dim)
    c, dt = m.terms[-1].c if m.terms[-1].name == "damping" else 0.0, 5e-4
    start = sum(m.energies(m.surface.positions, np.zeros_like(m.surface.positions)).values())
    dissipated, worst = 0.0, -np.inf
    for state in _run(m, "semi-implicit-euler", dt, 3000):
        dissipated += c * float(np.sum(state.v * state.v)) * dt
        worst = max(worst, sum(m.energies(state.x, state.v).values()) + dissipated - start)
    # the integrator's own energy error is O(dt); the contacts only ever take energy away
    assert worst < 1e-3 * abs(start)


def test_a_point_starting_inside_is_pushed_out_in_the_first_step(dim):
    m = _dropped_net(dim, height=0.0)
    x = m.surface.positions.copy()
    x[7, 3, 1] = -0.05     # one point starts 5 cm inside the floor
    state = next(_run(m, "semi-implicit-euler", 5e-4, 1, x=x))
    assert state.x[..., 1].min() >= 0.0
    assert np.all(np.isfinite(state.v)) and np.abs(state.v).max() < 1.0


def test_a_point_in_a_corner_ends_outside_both_solids(dim):
    """A floor and a wall: pushed out of the floor into the wall, a second pass frees it."""
    up, right = np.zeros(dim), np.zeros(dim)
    up[1], right[0] = 1.0, 1.0
    x = np.stack([np.zeros(dim) - 0.1 * right - 0.05 * up, np.zeros(dim) + 0.5 * right + 0.5 * up])[None]
    floor, wall = HalfPlane(np.zeros(dim), up), HalfPlane(np.zeros(dim), right)
    m = Model(Surface(x), km=1.0, obstacles=[floor, wall], gravity=0.0, backend="numpy")
    state = m.initial_state()
    m.dynamics().constrain(state, 1e-3)
    for solid in (floor, wall):
        assert solid.query(state.x.reshape(-1, dim))[0].min() >= 0.0
    np.testing.assert_allclose(state.x[0, 0], 0.0, atol=1e-15)
