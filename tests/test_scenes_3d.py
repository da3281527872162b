"""The paper's 3D scenes run with their shipped values and end in a physical check."""

import imageio.v3 as iio
import numpy as np
import pytest

import sim3d


@pytest.fixture(scope="module")
def runs():
    """Each shipped 3D scene, run once for the whole module."""
    cache = {}

    def run(name):
        if name not in cache:
            cache[name] = sim3d.simulate(sim3d.load_scene(name))
        return cache[name]
    return run


def _no_point_inside_any_obstacle(run):
    for obstacle in run.scene.obstacles:         # a 3D scene's obstacles are the solids themselves
        for x in run.x:
            assert obstacle.query(x.reshape(-1, 3))[0].min() > -1e-9, obstacle.shape


def test_towel_hangs_from_its_nail(runs):
    run = runs("towel-nail")
    nail = run.x[0, 0, 0]
    assert np.array_equal(run.x[:, 0, 0], np.broadcast_to(nail, (run.t.size, 3)))
    diagonal = np.linalg.norm(run.x[0, -1, -1] - nail)
    final = run.x[-1]
    assert 0.8 * diagonal < nail[1] - final[..., 1].min() < 1.1 * diagonal, "it hangs corner down, by its diagonal"
    assert sim3d.build_model(run.scene).max_stretch(final) < 1.3, "a towel, not a rubber sheet"
    assert np.abs(final[..., [0, 2]] - nail[[0, 2]]).max() < 0.3 * diagonal, "under the nail"


def test_curtain_swings_down_to_hang_from_its_rail(runs):
    run = runs("curtain")
    assert np.array_equal(run.x[:, 0], np.broadcast_to(run.x[0, 0], run.x[:, 0].shape))
    start_offset = np.abs(run.x[0, -1, :, 2]).mean()
    assert start_offset > 0.5
    assert np.abs(run.x[-1, -1, :, 2]).mean() < 0.2 * start_offset, "the hem came back under the rail"


def test_the_wind_blows_the_flag_out_of_its_plane_and_makes_it_flap(runs):
    run = runs("flag")
    calm = sim3d.simulate(run.scene.replace(wind=[0.0, 0.0, 0.0]))
    assert not calm.x[..., 2].any(), "without wind nothing pushes it out of its plane"
    later = run.t > 1.0
    free_edge = run.x[later][:, :, -1]               # the column farthest from the mast
    assert free_edge[..., 2].mean() > 0.15, "pushed across by the wind"
    assert free_edge[..., 2].std() > 0.05, "and the gusts make it flap"
    assert sim3d.build_model(run.scene).max_stretch(run.x[-1]) < 1.3, "a flag, not a rubber sheet"


def test_tablecloth_rests_on_the_table_and_drapes_over_its_edge(runs):
    run = runs("tablecloth")
    _no_point_inside_any_obstacle(run)
    table = run.scene.obstacles[0]
    top = table.center[1] + table.height / 2
    final = run.x[-1]
    centre = final[11:13, 11:13].reshape(-1, 3).mean(axis=0)
    assert centre[1] == pytest.approx(top, abs=0.01), "its middle lies on the table top"
    assert np.hypot(centre[0], centre[2]) < 0.05, "friction kept it from sliding off"
    corners = final[[0, 0, -1, -1], [0, -1, 0, -1]]
    assert np.all(corners[:, 1] < top - 0.2), "its corners hang over the edge"


def test_sheet_drapes_over_the_sphere(runs):
    run = runs("sheet-on-sphere")
    _no_point_inside_any_obstacle(run)
    sphere = run.scene.obstacles[0]
    final = run.x[-1]
    middle = final[11:13, 11:13].reshape(-1, 3).mean(axis=0)
    assert middle[1] == pytest.approx(sphere.center[1] + sphere.radius, abs=0.02)
    assert final[[0, -1], :, 1].mean() < sphere.center[1], "its edges hang below the equator"


def test_a_3d_run_renders_a_shaded_gif_and_png(runs, tmp_path):
    run = runs("tablecloth")
    sim3d.save_gif(run, tmp_path / "t.gif", max_frames=3, dpi=40)
    sim3d.save_png(run, tmp_path / "t.png", [0.0, 1.0, 2.5], dpi=40)
    frames = iio.imread(tmp_path / "t.gif", index=None)
    assert frames.shape[0] == 3 and frames.std() > 10
    picture = iio.imread(tmp_path / "t.png")
    assert picture.shape[1] > 2.5 * picture.shape[0]
    blue = (picture[..., 2] > picture[..., 0] + 60)
    assert blue.mean() > 0.02, "the shaded cloth is on the picture"


def test_describe_shows_wind_and_obstacles(capsys):
    import sim3d.__main__
    assert sim3d.__main__.main(["describe", "flag"]) == 0
    assert "wind         w = [5, 0, 2.5] m/s" in capsys.readouterr().out
    assert sim3d.__main__.main(["describe", "tablecloth"]) == 0
    out = capsys.readouterr().out
    assert "cylinder (friction 0.6), half-plane (friction 0.5)" in out and "wind         off" in out


def test_3d_pictures_have_axes_in_metres_a_mast_and_a_wind_arrow():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from sim3d import render3d
    run = sim3d.simulate(sim3d.load_scene("flag").replace(duration=0.05))
    figure = Figure()
    FigureCanvasAgg(figure)
    ax = figure.add_subplot(projection="3d")
    render3d.Frame(ax, run, render3d.limits(run)).show(0)
    assert ax.get_xlabel() == "x [m]" and ax.get_zlabel() == "y [m]"
    assert any(line.get_color() == render3d.MAST for line in ax.get_lines()), "the mast"
    assert any("wind" in text.get_text() for text in ax.texts), "the wind arrow's label"
    assert len(ax.get_xticks()) <= 6, "few ticks, so that panels side by side stay legible"
