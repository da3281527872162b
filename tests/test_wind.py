"""Wind drag depends on the relative velocity and the surface normal, as its formula says."""

import numpy as np

from sim3d.core.model import Model
from sim3d.core.surface import Surface
from sim3d.wind import Wind, area_vectors, patch_weights

from helpers import flat_grid, perturbed

K = 0.6


def _sheet(wind, rows=5, cols=7, spacing=0.2, gust=0.0):
    x = flat_grid(rows, cols, 3, spacing)                  # in the x-y plane, normal along z
    present = np.ones((rows, cols), bool)
    return Model(Surface(x), forces=[Wind(wind, present, gust=gust, period=2.0, drag=K)], km=0.0, gravity=0.0, backend="numpy"), x


def test_patches_tile_the_surface():
    x = perturbed(flat_grid(6, 4, 3, 0.5), 0.0)
    np.testing.assert_allclose(np.linalg.norm(area_vectors(x, patch_weights(np.ones((6, 4), bool))), axis=-1).sum(),
                               5 * 3 * 0.25)


def test_a_sheet_facing_the_wind_feels_k_area_w_squared():
    model, x = _sheet([0.0, 0.0, 3.0])
    F = model.force(x)
    np.testing.assert_allclose(F.sum(axis=(0, 1)), [0, 0, K * 9.0 * 4 * 6 * 0.04], rtol=1e-12)
    assert np.all(F[..., 2] > 0) and not F[..., :2].any()


def test_a_sheet_edge_on_to_the_wind_feels_nothing():
    model, x = _sheet([3.0, -1.0, 0.0])
    assert np.abs(model.force(x)).max() < 1e-15


def test_the_force_goes_as_the_normal_component_squared():
    angle = 0.4
    model, x = _sheet([0.0, 3.0 * np.sin(angle), 3.0 * np.cos(angle)])
    np.testing.assert_allclose(model.force(x).sum(axis=(0, 1))[2], K * (3.0 * np.cos(angle)) ** 2 * 0.96, rtol=1e-12)


def test_a_sheet_moving_with_the_wind_feels_nothing_and_against_it_twice_the_speed():
    model, x = _sheet([0.0, 0.0, 3.0])
    with_wind = np.broadcast_to([0.0, 0.0, 3.0], x.shape)
    assert np.abs(model.force(x, with_wind)).max() == 0.0
    np.testing.assert_allclose(model.force(x, -with_wind), 4 * model.force(x), rtol=1e-12)


def test_gusts_modulate_the_wind_speed():
    wind = Wind([1.0, 0.0, 0.0], np.ones((2, 2), bool), gust=0.5, period=2.0)
    np.testing.assert_allclose([wind.velocity_at(t)[0] for t in (0.0, 0.5, 1.5)], [1.0, 1.5, 0.5])
