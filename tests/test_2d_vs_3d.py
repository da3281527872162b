"""The 3D solver, on a scene that lies in a plane with gravity in it, reproduces the 2D solver."""

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.scene import parse_scene


def _in_3d(scene):
    """The same scene in the z = 0 plane of 3D space."""
    data = scene.to_dict()
    for key in ("gravity", "origin", "row_dir", "col_dir", "wind"):
        data[key] = list(data[key]) + [0.0]
    for obstacle in data["obstacles"]:
        obstacle["point"], obstacle["normal"] = obstacle["point"] + [0.0], obstacle["normal"] + [0.0]
    data["dim"] = 3
    return parse_scene(data, scene.source)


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
