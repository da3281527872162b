"""Outputs are written atomically: a failure part-way leaves neither a file nor a temporary."""

from pathlib import Path

import imageio.v3 as iio
import matplotlib
import numpy as np
import pytest

import sim2d
import sim3d.apps.render
from sim3d.core.atomic import atomic_path


def test_a_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "out.npz"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"half a file")
            raise RuntimeError("interrupted")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_keeps_the_previous_good_file(tmp_path):
    target = tmp_path / "out.png"
    target.write_bytes(b"good")
    with pytest.raises(KeyboardInterrupt):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"bad")
            raise KeyboardInterrupt
    assert target.read_bytes() == b"good" and list(tmp_path.iterdir()) == [target]


@pytest.mark.parametrize("interrupted", ["encoding", "writing"])
def test_an_interrupted_gif_leaves_no_file(tmp_path, monkeypatch, interrupted):
    """Ctrl-C while the GIF is encoded (in memory) or while its bytes go to disk."""
    run = sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=1.0))

    def fail(*args, **kwargs):
        raise KeyboardInterrupt

    def write_half_then_fail(self, data):
        with open(self, "wb") as f:
            f.write(data[: len(data) // 2])
        raise KeyboardInterrupt

    if interrupted == "encoding":
        monkeypatch.setattr(sim3d.apps.render.iio, "imwrite", fail)
    else:
        monkeypatch.setattr(Path, "write_bytes", write_half_then_fail)
    with pytest.raises(KeyboardInterrupt):
        sim2d.save_gif(run, tmp_path / "run.gif")
    assert list(tmp_path.iterdir()) == []


def test_a_written_file_has_normal_permissions(tmp_path):
    run = sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=1.0))
    run.save(tmp_path / "run.npz")
    assert (tmp_path / "run.npz").stat().st_mode & 0o044 == 0o044   # readable by others
    assert np.load(tmp_path / "run.npz")["x"].shape == (11, 5, 5, 2)


def test_pictures_leave_the_users_matplotlib_backend_as_it_was_and_default_to_start_middle_end(tmp_path):
    before = matplotlib.get_backend()
    matplotlib.use("svg")                  # a user's own choice, say a notebook's
    try:
        run = sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=1.0))
        sim2d.save_png(run, tmp_path / "run.png")
        assert matplotlib.get_backend() == "svg"
    finally:
        matplotlib.use(before)
    picture = iio.imread(tmp_path / "run.png")
    assert picture.shape[1] > 2.5 * picture.shape[0], "three panels: start, middle and end"
