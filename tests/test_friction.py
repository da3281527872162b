"""Coulomb friction on an incline: a surface stays put when tan(angle) < mu and slides otherwise."""

import numpy as np
import pytest

from sim3d.core.integrators import make_integrator
from sim3d.core.model import Model
from sim3d.core.obstacles import HalfPlane
from sim3d.core.surface import Surface

G, DT, T = 9.81, 1e-3, 1.0


def _on_incline(dim, angle, mu):
    """Two points joined by a spring, resting on a half-plane inclined by ``angle``."""
    down_slope, normal = np.zeros(dim), np.zeros(dim)
    down_slope[:2] = [np.cos(angle), -np.sin(angle)]
    normal[:2] = [np.sin(angle), np.cos(angle)]
    x = np.stack([np.zeros(dim), 0.1 * down_slope])[None]
    gravity = np.zeros(dim)
    gravity[1] = -G
    model = Model(Surface(x, 0.01), km=50.0, gravity=gravity,
                  obstacles=[HalfPlane(np.zeros(dim), normal, friction=mu)], backend="numpy")
    return model, down_slope


def _slide(model, down_slope):
    state, step = model.initial_state(), make_integrator("semi-implicit-euler", model)
    start = state.x.copy()
    for _ in range(round(T / DT)):
        step.step(state, DT)
    return float(np.mean((state.x - start) @ down_slope)), state


@pytest.mark.parametrize("mu", [0.3, 0.6])
def test_a_surface_sticks_when_tan_angle_is_below_mu(mu, dim):
    angle = np.arctan(mu) - 0.05
    distance, state = _slide(*_on_incline(dim, angle, mu))
    assert abs(distance) < 1e-12
    assert np.abs(state.v).max() < 1e-12


@pytest.mark.parametrize("mu", [0.0, 0.3, 0.6])
def test_a_surface_slides_when_tan_angle_is_above_mu_as_coulomb_says(mu, dim):
    angle = np.arctan(mu) + 0.1
    distance, state = _slide(*_on_incline(dim, angle, mu))
    expected = 0.5 * G * (np.sin(angle) - mu * np.cos(angle)) * T**2
    assert distance == pytest.approx(expected, rel=5e-3)     # the step's O(dt) error
    normal_offset = state.x.reshape(-1, dim)[:, :2] @ [np.sin(angle), np.cos(angle)]
    assert np.all(normal_offset >= -1e-12), "and it stays on the surface, not in it"
