"""One mass on a spring hung from a fixed point: the analytic case, in 2D and 3D."""

import numpy as np
import pytest

from sim3d.core.integrators import make_integrator
from sim3d.core.model import Model
from sim3d.core.surface import Surface

M, K, G, L0 = 0.5, 8.0, 9.81, 1.0
OMEGA = np.sqrt(K / M)


def _hanging_mass(dim, damping=0.0, along=None):
    """A fixed point and a mass M at rest length L0 below it (a 2 x 1 surface), released at rest."""
    down = np.zeros(dim)
    down[1] = -1.0
    if along is not None:      # gravity and the spring along another direction
        down = np.asarray(along, float) / np.linalg.norm(along)
    x = np.stack([np.zeros(dim), L0 * down])[:, None, :]
    fixed = np.array([[True], [False]])
    return Model(Surface(x, M, fixed), km=K, damping=damping, gravity=G * down, backend="numpy"), down


def _run(m, integrator, dt, steps):
    state, step = m.initial_state(), make_integrator(integrator, m)
    xs, vs = [], []
    for _ in range(steps):
        step.step(state, dt)
        xs.append(state.x[1, 0].copy())
        vs.append(state.v[1, 0].copy())
    return np.array(xs), np.array(vs)


def _period(signal, dt):
    """Mean time between upward zero crossings, linearly interpolated."""
    k = np.flatnonzero((signal[:-1] < 0) & (signal[1:] >= 0))
    crossings = (k + signal[k] / (signal[k] - signal[k + 1])) * dt
    return np.mean(np.diff(crossings))


@pytest.mark.parametrize("steps_per_period", [50, 200])
def test_period_is_2_pi_sqrt_m_over_k(steps_per_period, dim):
    period = 2 * np.pi / OMEGA
    dt = period / steps_per_period
    m, down = _hanging_mass(dim)
    _, v = _run(m, "semi-implicit-euler", dt, 20 * steps_per_period)
    measured = _period(v @ down, dt)
    # symplectic Euler's frequency error is (omega dt)^2 / 24 to leading order; allow twice it
    tolerance = 2 * (OMEGA * dt) ** 2 / 24
    assert abs(measured / period - 1) < tolerance
    assert abs(measured / period - 1) > tolerance / 8, "the error should be the method's, not zero"


def test_period_error_shrinks_as_dt_squared(dim):
    period = 2 * np.pi / OMEGA
    errors = []
    for n in (40, 80, 160):
        m, down = _hanging_mass(dim)
        _, v = _run(m, "semi-implicit-euler", period / n, 20 * n)
        errors.append(abs(_period(v @ down, period / n) - period))
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    np.testing.assert_allclose(orders, 2.0, atol=0.15)


def test_oscillation_is_centred_on_the_equilibrium_stretch(dim):
    """Released at rest length, the mass swings between L0 and L0 + 2 m g / k."""
    period = 2 * np.pi / OMEGA
    dt = period / 400
    m, down = _hanging_mass(dim)
    x, _ = _run(m, "semi-implicit-euler", dt, 4000)
    stretch = x @ down - L0
    assert stretch.max() == pytest.approx(2 * M * G / K, rel=2e-3)
    assert 0.5 * (stretch.max() + stretch.min()) == pytest.approx(M * G / K, rel=2e-3)


@pytest.mark.parametrize("along", [None, [1.0, -2.0, 0.5]])
def test_damped_mass_comes_to_rest_at_m_g_over_k(along, dim):
    if along is not None:
        along = along[:dim]
    m, down = _hanging_mass(dim, damping=2.0, along=along)
    x, v = _run(m, "semi-implicit-euler", 0.01, 3000)
    # the equilibrium is a fixed point of the scheme: no dt error, only the decay left
    assert np.linalg.norm(x[-1] - (L0 + M * G / K) * down) < 1e-9
    assert np.linalg.norm(v[-1]) < 1e-8
