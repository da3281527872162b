"""A run shows itself in a notebook: an inline animation, an energy plot, runs compared side by side."""

import numpy as np
import pytest

import sim2d
import sim3d


@pytest.fixture(scope="module")
def runs():
    scene = sim2d.load_scene("paper-5x5").replace(duration=3.0)
    return sim2d.simulate(scene), sim2d.simulate(scene.replace(integrator="explicit-euler"))


def test_a_run_shows_itself_as_an_inline_animation(runs):
    animation = sim2d.show(runs[0], max_frames=8)
    assert 1 < animation.frames <= 8
    html = animation._repr_html_()
    assert "<script" in html and html.count("data:image/png;base64") == animation.frames
    assert "data:image/png;base64" in runs[0]._repr_html_(), "Jupyter's rich display of a run"


def test_two_runs_play_side_by_side_at_the_same_times(runs):
    one, two = sim2d.show(runs[0], max_frames=6), sim2d.compare(runs, labels=["semi-implicit", "forward"], max_frames=6)
    assert two.frames == one.frames
    assert len(two.html) > 1.3 * len(one.html), "each frame holds two panels"
    with pytest.raises(ValueError, match="at least one run"):
        sim2d.compare([])


def test_a_3d_run_shows_itself_too():
    run = sim3d.simulate(sim3d.load_scene("paper-5x5-3d").replace(duration=1.0))
    assert sim3d.show(run, max_frames=4).frames == 4


def test_the_energy_plot_has_each_kind_the_run_has_and_the_total(runs):
    picture = sim2d.plot_energy(runs[1])
    assert picture._repr_png_().startswith(b"\x89PNG"), "a notebook shows it inline"
    figure = picture.figure
    lines = {line.get_label(): line for line in figure.axes[0].get_lines()}
    assert set(lines) == {"kinetic", "gravitational", "elastic (springs)", "total"}
    np.testing.assert_array_equal(lines["total"].get_ydata(), runs[1].energy["total"])
