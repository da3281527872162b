"""The 3D solver, on a scene that lies in a plane with gravity in it, reproduces the 2D solver."""

import numpy as np
import pytest

import sim2d
import sim3d


def _in_3d(scene):
    """The same scene in the z = 0 plane of 3D space."""
    data = scene.to_dict()
    for key in ("gravity", "origin", "row_dir", "col_dir"):
        data[key] = list(data[key]) + [0.0]
    velocity = np.asarray(data["velocity"], float)          # a vector, or one a point
    data["velocity"] = np.concatenate([velocity, np.zeros(velocity.shape[:-1] + (1,))], axis=-1).tolist()
    for obstacle in data["obstacles"]:
        obstacle["point"], obstacle["normal"] = obstacle["point"] + [0.0], obstacle["normal"] + [0.0]
    data["dim"] = 3
    return sim3d.parse_scene(data, scene.source)


def _compare(scene2d, scene3d):
    flat, space = sim2d.simulate(scene2d), sim3d.simulate(scene3d)
    scale = np.abs(flat.x).max()
    np.testing.assert_allclose(space.x[..., :2], flat.x, rtol=0, atol=1e-12 * scale)
    assert not space.x[..., 2].any() and not space.v[..., 2].any()
    np.testing.assert_allclose(space.energy["total"], flat.energy["total"], rtol=1e-12)
    return flat


def test_the_paper_scene_in_3d_is_the_2d_run():
    flat = _compare(sim2d.load_scene("paper-5x5"), sim3d.load_scene("paper-5x5-3d"))
    assert np.abs(flat.x[-1] - flat.x[0]).max() > 1.0, "and the net did move"


@pytest.mark.parametrize("name", ["hanging-cloth", "floor-drop"])
def test_curvature_damping_and_contact_agree_in_2d_and_3d(name):
    scene = sim2d.load_scene(name).replace(duration=0.4)
    assert scene.kc > 0 and scene.damping > 0
    _compare(scene, _in_3d(scene))


def test_springs_that_yield_and_break_agree_in_2d_and_3d():
    """The yield-strip, and the same strip torn from its top row, run in the z = 0 plane of 3D
    space: the same run to round-off, rest lengths and broken springs with it."""
    strip = sim2d.load_scene("yield-strip").replace(duration=0.5)
    for scene in (strip, strip.replace(break_strain=0.15)):
        flat = _compare(scene, _in_3d(scene))
        space = sim3d.simulate(_in_3d(scene))
        np.testing.assert_allclose(space.springs["rest"], flat.springs["rest"], rtol=1e-12)
        np.testing.assert_array_equal(space.springs["intact"], flat.springs["intact"])
        assert flat.energy["plastic"][-1] > 0
    assert not flat.springs["intact"][-1][flat.springs["intact"][0]].all()      # the second one tore


def _hanging_cloth(dim, col_dir, kc=0.0):
    data = dict(rows=8, cols=8, spacing=0.05, mass=0.01, km=50.0, kc=kc, damping=0.05, dim=dim,
                fixed=[[0, 0], [0, 7]], dt=1e-3, duration=10.0, sample_every=10.0,
                gravity=[0.0, -9.81, 0.0][:dim], row_dir=[0.0, -1.0, 0.0][:dim], col_dir=col_dir)
    return (sim3d if dim == 3 else sim2d).parse_scene(data, "hanging cloth")


def test_the_same_hanging_cloth_reaches_the_same_equilibrium_in_2d_and_3d():
    """In 3D the cloth hangs in the y-z plane, a rotated copy of the 2D one's x-y plane."""
    flat = sim2d.simulate(_hanging_cloth(2, [1.0, 0.0]))
    space = sim3d.simulate(_hanging_cloth(3, [0.0, 0.0, 1.0]))
    np.testing.assert_allclose(space.x[-1][..., [2, 1]], flat.x[-1], atol=1e-9)
    assert np.abs(space.x[-1][..., 0]).max() < 1e-12
    # and it is an equilibrium: the net force on every free point is nil
    model = sim3d.build_model(space.scene)
    free = ~model.surface.held
    residual = np.linalg.norm(model.force(space.x[-1]), axis=-1)[free].max()
    assert residual < 1e-8 * 0.01 * 9.81
    assert flat.x[-1][..., 1].min() < -0.4, "it sags well below its top row"


def _flat_sheet(kc, gravity=(0.0, 0.0, 0.0), fixed=()):
    return sim3d.parse_scene(dict(rows=7, cols=7, spacing=0.1, mass=0.01, km=20.0, kc=kc, dim=3, gravity=list(gravity),
                            fixed=[list(p) for p in fixed], dt=1e-3, duration=3.0, sample_every=0.01))


EPSILON = 1e-4


def _perturbed_run(scene):
    model = sim3d.build_model(scene)
    x = model.surface.positions.copy()
    x[3, 3, 2] += EPSILON         # the centre point, a hair out of the plane
    model.surface.positions[...] = x
    return model, sim3d.simulate(scene, model)


def test_without_curvature_springs_a_sheet_does_not_resist_folding():
    """kc = 0: out of its plane, a sheet at rest feels only third-order spring forces
    (~ km eps^3 / r^2), so a small out-of-plane offset is neither pushed back nor grows: it stays."""
    forces = []
    for eps in (EPSILON, EPSILON / 2):
        model = sim3d.build_model(_flat_sheet(kc=0.0))
        x = model.surface.positions.copy()
        x[3, 3, 2] += eps
        forces.append(abs(model.force(x)[3, 3, 2]))
    assert forces[0] < 1e-4 * 20.0 * EPSILON
    assert forces[0] / forces[1] == pytest.approx(8.0, rel=1e-3), "third order in the offset"
    _, run = _perturbed_run(_flat_sheet(kc=0.0))
    # the cubic force moves it back by 1.9% of the offset in 3 s (kc = 1e-3 does it in 0.1 s)
    assert np.all(np.abs(run.x[:, 3, 3, 2] - EPSILON) < 0.05 * EPSILON)


def test_with_curvature_springs_the_perturbation_oscillates_and_stays_bounded():
    """kc > 0: the angular springs push the point back linearly: it oscillates through the
    plane, and the undamped oscillation stays within its starting amplitude."""
    model, run = _perturbed_run(_flat_sheet(kc=1e-3))
    assert model.force(run.x[0])[3, 3, 2] < -0.5 * 1e-3 * EPSILON / 0.01
    z = run.x[:, 3, 3, 2]
    assert z.min() < -0.3 * EPSILON, "it goes through the plane and back"
    assert np.abs(run.x[..., 2]).max() <= 1.01 * EPSILON
    assert np.abs(run.x[..., :2] - run.x[0, ..., :2]).max() < 1e-6, "in-plane motion stays tiny"


@pytest.mark.parametrize("kc, buckles", [(0.0, True), (1e-3, True), (1e-2, False), (5e-2, False)])
def test_a_falling_hanging_sheet_buckles_out_of_plane_unless_it_resists_bending(kc, buckles):
    """A sheet hung by its top row and released falls, stretches and bounces; as it bounces
    it is squeezed sideways, and a squeezed sheet buckles. From a 1e-4 m offset, with bending
    stiffness below the load scale m g r (here ~0.01 N m) the sheet wrinkles out of its plane
    by centimetres; at or above it, the offset stays below its start."""
    _, run = _perturbed_run(_flat_sheet(kc=kc, gravity=(0.0, -9.81, 0.0), fixed=[(0, j) for j in range(7)]))
    largest = np.abs(run.x[..., 2]).max()
    if buckles:
        assert largest > 100 * EPSILON
    else:
        assert largest <= EPSILON
