"""The static solve finds the resting shape: against a mass on a spring and long damped runs."""

import numpy as np
import pytest

import sim2d
import sim2d.__main__
import sim3d
from sim3d.core.model import Model
from sim3d.core.static import find_equilibrium
from sim3d.core.surface import Surface


def test_a_mass_on_a_spring_rests_at_m_g_over_k(dim):
    m, k, g = 0.3, 7.0, 9.81
    down = np.zeros(dim)
    down[1] = -1.0
    x = np.stack([np.zeros(dim), down])[:, None, :]          # a fixed point, and a mass 1 m below
    model = Model(Surface(x, m, np.array([[True], [False]])), km=k, gravity=g * down, backend="numpy")
    rest, residual, _ = find_equilibrium(model, tolerance=1e-12 * m * g)
    np.testing.assert_allclose(rest[1, 0], (1.0 + m * g / k) * down, atol=1e-12)
    assert residual <= 1e-12 * m * g


def test_the_static_shape_is_where_a_long_damped_run_comes_to_rest():
    scene = sim2d.load_scene("hanging-cloth")
    rest = sim2d.solve_static(scene)
    run = sim2d.simulate(scene.replace(duration=30.0, damping=0.2, sample_every=30.0))
    np.testing.assert_allclose(rest.x, run.x[-1], atol=1e-8)
    assert rest.iterations < 40, "from the flat grid, in a few dozen iterations"


def test_a_3d_towel_converges_from_the_flat_start():
    scene = sim3d.load_scene("towel-nail").replace(rows=8, cols=8, spacing=0.06)
    rest = sim3d.solve_static(scene)
    assert rest.residual < 1e-6 * scene.mass * 9.81
    assert rest.x[..., 1].min() < -0.3, "it hangs"


def _turned_to_match(x, target, fixed):
    """``x`` turned or mirrored about the vertical through its first fixed point (an orthogonal
    map of the horizontal coordinates x, z) to match ``target`` best. A surface hung from
    points rests as well in any such image that keeps its fixed points where they are: a towel
    on a nail can turn about it, a curtain's hem can buckle to either side."""
    centre = x[fixed[0]]
    a, b = (x - centre)[..., [0, 2]].reshape(-1, 2), (target - centre)[..., [0, 2]].reshape(-1, 2)
    u, _, vt = np.linalg.svd(a.T @ b)
    turned = x.copy()
    turned[..., [0, 2]] = (a @ (u @ vt)).reshape(x.shape[:2] + (2,)) + centre[[0, 2]]
    assert all(np.allclose(turned[p], x[p], rtol=0, atol=1e-8) for p in fixed), "a symmetry of the scene"
    return turned


@pytest.mark.parametrize("name, damping", [("towel-nail", 0.004), ("curtain", 0.006)])
def test_a_3d_sheet_from_the_flat_start_rests_where_a_long_damped_run_does(name, damping):
    """The two scenes the old Newton solve was slow on (towel-nail) or never finished
    (curtain), against 12 s of damped motion (damping chosen so that it has settled: the
    largest speed left is below 1e-7 m/s), to 1e-6 m once the scene's symmetries are taken out."""
    scene = sim3d.load_scene(name)
    rest = sim3d.solve_static(scene)
    assert rest.residual <= 1e-6 * scene.mass * 9.81
    run = sim3d.simulate(scene.replace(duration=12.0, damping=damping, sample_every=12.0, backend="numba"))
    assert np.abs(run.v[-1]).max() < 1e-7, "the run has come to rest"
    fixed = [tuple(p) for p in scene.fixed]
    np.testing.assert_allclose(_turned_to_match(rest.x, run.x[-1], fixed), run.x[-1], rtol=0, atol=1e-6)


@pytest.mark.parametrize("changes, message", [
    (dict(fixed=[]), "no static equilibrium: nothing is fixed and gravity pulls the whole surface"),
    (dict(absent=[[i, 2] for i in range(5)]), "10 points are tied by no spring path to a fixed point"),
    (dict(km=0.0), "24 points are tied by no spring path to a fixed point"),
])
def test_a_scene_with_no_equilibrium_says_so(changes, message):
    with pytest.raises(sim2d.SimulationError, match=message):
        sim2d.solve_static(sim2d.load_scene("paper-5x5").replace(**changes))


def test_cli_static_saves_a_one_sample_run(tmp_path, capsys):
    npz = tmp_path / "rest.npz"
    assert sim2d.__main__.main(["run", "hanging-cloth", "--static", "--save", str(npz), "--png", str(tmp_path / "r.png")]) == 0
    assert "static equilibrium in" in capsys.readouterr().out
    saved = sim2d.load_trajectory(npz)
    assert saved.x.shape == (1, 20, 20, 2) and not saved.v.any()
    assert sim2d.__main__.main(["run", "floor-drop", "--static"]) == 2
    assert "not obstacles" in capsys.readouterr().err


def test_a_static_solve_on_a_surface_with_holes_and_curvature(dim):
    scene = sim2d.load_scene("paper-5x5").replace(kc=0.1, fixed=[[0, 0], [0, 4]], absent=[[2, 2]])
    if dim == 3:
        scene = sim3d.parse_scene({**scene.to_dict(), "dim": 3, "gravity": [0.0, -0.1, 0.0], "origin": [0.0] * 3,
                                   "velocity": [0.0] * 3,
                                   "row_dir": [0.0, -1.0, 0.0], "col_dir": [1.0, 0.0, 0.0], "wind": [0.0] * 3})
    rest = sim3d.solve_static(scene)
    assert rest.residual < 1e-6 * 0.1


def test_the_paper_net_rests_alike_in_2d_and_3d():
    """A 3D sheet in a plane with gravity in it is the 2D one: the static solve finds the same
    resting shape, though it starts from a flat grid whose stiffness is singular."""
    flat = sim2d.solve_static(sim2d.load_scene("paper-5x5"))
    space = sim3d.solve_static(sim3d.load_scene("paper-5x5-3d"))
    np.testing.assert_allclose(space.x[..., :2], flat.x, rtol=0, atol=1e-9)
    assert not space.x[..., 2].any()
