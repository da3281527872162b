"""Every force is minus the gradient of its energy; internal forces are balanced and objective."""

import numpy as np
import pytest

from helpers import model, numerical_gradient, perturbed, potential


def _rotation(dim, angle=0.7):
    c, s = np.cos(angle), np.sin(angle)
    if dim == 2:
        return np.array([[c, -s], [s, c]])
    axis = np.array([1.0, 2.0, 2.0]) / 3.0          # a rotation about a skew axis
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def _cross(a, b):
    if a.shape[-1] == 2:
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return np.cross(a, b)


TERMS = {
    "gravity": dict(gravity=[0.3, -1.0, 0.2]),
    "elasticity": dict(km=2.0),
    "curvature": dict(kc=0.5),
    "all": dict(km=2.0, kc=0.5, gravity=[0.3, -1.0, 0.2]),
}


@pytest.mark.parametrize("term", TERMS)
def test_force_is_minus_gradient_of_energy(term, dim):
    coefficients = dict(TERMS[term])
    if "gravity" in coefficients:
        coefficients["gravity"] = coefficients["gravity"][:dim]
    m = model(4, 5, dim, mass=np.linspace(0.5, 2.0, 20).reshape(4, 5), **coefficients)
    x = perturbed(m.surface.positions, 0.25, seed=dim)
    F = m.force(x)
    gradient = numerical_gradient(lambda y: potential(m, y), x)
    np.testing.assert_allclose(F, -gradient, atol=1e-7 * max(1.0, np.abs(F).max()))


def test_force_is_minus_gradient_with_absent_points(dim):
    present = np.ones((4, 5), bool)
    present[1, 2] = present[3, 0] = False
    m = model(4, 5, dim, present=present, km=1.5, kc=0.3)
    x = perturbed(m.surface.positions, 0.2, seed=3)
    F = m.force(x)
    np.testing.assert_allclose(F, -numerical_gradient(lambda y: potential(m, y), x), atol=1e-7)
    assert np.all(F[~present] == 0), "an absent point feels no force"


def test_internal_forces_sum_to_zero_and_exert_no_torque(dim):
    m = model(5, 6, dim, km=3.0, kc=0.7)
    x = perturbed(m.surface.positions, 0.3, seed=5)
    F = m.force(x)
    scale = np.abs(F).max()
    np.testing.assert_allclose(F.sum(axis=(0, 1)), 0.0, atol=1e-12 * scale)
    torque = _cross(x.reshape(-1, dim), F.reshape(-1, dim)).sum(axis=0)
    np.testing.assert_allclose(torque, 0.0, atol=1e-11 * scale * np.abs(x).max())


def test_internal_forces_vanish_under_rigid_translation_and_rotation(dim):
    m = model(5, 6, dim, km=3.0, kc=0.7)
    rest = m.surface.positions
    moved = rest @ _rotation(dim).T + np.arange(1, dim + 1) * 2.5
    np.testing.assert_allclose(m.force(rest), 0.0, atol=1e-13)
    np.testing.assert_allclose(m.force(moved), 0.0, atol=1e-13)


def test_internal_forces_rotate_with_the_surface(dim):
    m = model(4, 4, dim, km=3.0, kc=0.7)
    x = perturbed(m.surface.positions, 0.3, seed=9)
    R = _rotation(dim)
    np.testing.assert_allclose(m.force(x @ R.T + 1.0), m.force(x) @ R.T, atol=1e-12)


def test_damping_is_minus_c_v(dim):
    m = model(3, 3, dim, damping=0.4)
    v = perturbed(np.zeros((3, 3, dim)), 1.0, seed=2)
    np.testing.assert_allclose(m.force(m.surface.positions, v), -0.4 * v, rtol=1e-15)


def test_spring_force_matches_hooke_closed_form(dim):
    """The diagonal spring at (0, 0) stretched by 0.5: force km * 0.5 along it."""
    m = model(2, 2, dim, km=4.0)
    x = m.surface.positions.copy()
    direction = (x[1, 1] - x[0, 0]) / np.sqrt(2)
    x[1, 1] += 0.5 * direction        # of the springs at (0, 0), only the diagonal changes
    np.testing.assert_allclose(m.force(x)[0, 0], 4.0 * 0.5 * direction, atol=1e-14)
