"""The curvature force is robust: finite at and near 180 degrees, folded, and with zero arms."""

import numpy as np
import pytest

from sim3d.core.model import Model
from sim3d.core.surface import MIN_LENGTH_FRACTION, Surface

KC = 2.0


def _triple(dim, bend, arm_a=1.0, arm_b=1.0):
    """Three points in a row (a 1 x 3 surface) with rest arms 1, then bent by ``bend`` at the middle."""
    rest = np.zeros((1, 3, dim))
    rest[0, :, 0] = [0.0, 1.0, 2.0]
    m = Model(Surface(rest), kc=KC, km=0.0, gravity=0.0, backend="numpy")
    x = np.zeros((1, 3, dim))
    x[0, 0, 0] = 1.0 - arm_a
    x[0, 1, 0] = 1.0
    x[0, 2, :2] = [1.0 + arm_b * np.cos(bend), arm_b * np.sin(bend)]
    return m, x


def test_straight_arms_feel_no_force(dim):
    m, x = _triple(dim, 0.0)
    F = m.force(x)
    assert np.all(np.isfinite(F))
    assert np.abs(F).max() == 0.0


@pytest.mark.parametrize("bend", [1e-9, 1e-7, 1e-4, 0.1, 1.0, 2.5])
def test_force_on_an_arm_end_is_kc_bend_over_arm_length(bend, dim):
    """|F_B| = kc * phi / |B - P| in closed form, down to a hair below 180 degrees."""
    m, x = _triple(dim, bend, arm_b=0.5)
    F = m.force(x)
    assert np.all(np.isfinite(F))
    np.testing.assert_allclose(np.linalg.norm(F[0, 2]), KC * bend / 0.5, rtol=1e-6)
    np.testing.assert_allclose(F.sum(axis=(0, 1)), 0.0, atol=1e-12)


def test_energy_at_a_hair_below_180_degrees():
    m, x = _triple(3, 1e-8)
    assert m.energies(x, np.zeros_like(x))["curvature"] == pytest.approx(0.5 * KC * 1e-16, rel=1e-6)


@pytest.mark.parametrize("arm", [0.0, 1e-300, 1e-12])
def test_a_zero_length_arm_gives_a_finite_force(arm, dim):
    m, x = _triple(dim, 0.8, arm_a=arm)
    F = m.force(x)
    assert np.all(np.isfinite(F))
    # the lever of a squeezed arm is capped: |F| <= kc * pi / (MIN_LENGTH_FRACTION * rest)
    assert np.abs(F).max() <= 2 * KC * np.pi / MIN_LENGTH_FRACTION


@pytest.mark.parametrize("bend", [np.pi, np.pi - 1e-9, np.pi - 1e-4])
def test_a_fully_folded_arm_gives_a_finite_bounded_force(bend, dim):
    m, x = _triple(dim, bend)
    F = m.force(x)
    assert np.all(np.isfinite(F))
    assert np.linalg.norm(F[0, 2]) <= KC * np.pi * (1 + 1e-12)


def test_a_collapsed_surface_gives_finite_forces(dim):
    """Every point at the same place: every spring and arm has zero length."""
    rest = np.zeros((3, 3, dim))
    rest[..., 0], rest[..., 1] = np.mgrid[0:3, 0:3]
    m = Model(Surface(rest), km=1.0, kc=1.0, gravity=0.0, backend="numpy")
    F = m.force(np.zeros_like(rest))
    assert np.all(np.isfinite(F))
