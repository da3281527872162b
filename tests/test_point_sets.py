"""Surfaces of any shape in M[i, j]: fixed and absent points written with slices, a mask of text,
a picture. Each way of writing a shape gives the same surface, and the same run, as the points
written out one by one; bad ones get one line and exit 2."""

import imageio.v3 as iio
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sim2d
import sim2d.__main__
import sim3d
from sim3d.apps.describe import describe
from sim3d.core.point_sets import compact_points, expand_entry, mask_of_text, text_of_mask

#: The issue's example: an L-shaped 20 x 20 net, its lower right 10 x 10 block cut away.
L_PAIRS = [[i, j] for i in range(10, 20) for j in range(10, 20)]
L_TEXT = "\n".join(["#" * 20] * 10 + ["#" * 10 + "." * 10] * 10)


def test_a_whole_row_is_one_entry():
    scene = sim2d.parse_scene({"rows": 4, "cols": 6, "fixed": [[0, "*"]]})
    assert scene.fixed == tuple((0, j) for j in range(6))


def test_slices_select_as_python_slices_do():
    scene = sim2d.parse_scene({"rows": 7, "cols": 9, "fixed": [["1:6:2", "::4"], [6, "3:"]]})
    expected = {(i, j) for i in range(7)[1:6:2] for j in range(9)[::4]} | {(6, j) for j in range(9)[3:]}
    assert set(scene.fixed) == expected


@pytest.mark.parametrize("shape", ["pairs", "slices", "mask", "picture"])
def test_every_way_of_writing_the_l_shaped_net_gives_the_same_surface_and_the_same_run(shape, tmp_path):
    base = {"rows": 20, "cols": 20, "spacing": 0.05, "km": 400.0, "mass": 0.01, "dt": 0.002, "duration": 0.2,
            "fixed": [[0, "*"]], "backend": "numpy"}
    if shape == "pairs":
        data = {**base, "absent": L_PAIRS}
    elif shape == "slices":
        data = {**base, "absent": [["10:20", "10:"]]}
    elif shape == "mask":
        data = {k: v for k, v in base.items() if k not in ("rows", "cols")} | {"mask": L_TEXT}
    else:
        picture = np.full((20, 20), 255, np.uint8)
        picture[mask_of_text(L_TEXT)] = 0
        iio.imwrite(tmp_path / "l.png", picture)
        (tmp_path / "l.toml").write_text("mask_image = 'l.png'\nfixed = [[0, '*']]\nspacing = 0.05\nkm = 400.0\n"
                                         "mass = 0.01\ndt = 0.002\nduration = 0.2\nbackend = 'numpy'\n")
        data = None
    scene = sim2d.load_scene(tmp_path / "l.toml") if data is None else sim2d.parse_scene(data)
    reference = sim2d.parse_scene({**base, "absent": L_PAIRS})
    present, fixed = scene.point_masks()
    assert (present == reference.point_masks()[0]).all() and (fixed == reference.point_masks()[1]).all()
    assert present.sum() == 300
    assert np.array_equal(sim2d.simulate(scene).x, sim2d.simulate(reference).x)


def test_a_picture_s_dark_pixels_are_points_in_grey_rgb_and_rgba(tmp_path):
    want = mask_of_text(L_TEXT)
    grey = np.where(want, 30, 220).astype(np.uint8)
    rgb = np.stack([grey, grey // 2, grey], axis=-1)
    rgba = np.zeros((20, 20, 4), np.uint8)            # black everywhere, transparent where no point
    rgba[..., 3] = np.where(want, 255, 0)
    grey16 = grey.astype(np.uint16) * 257
    for name, pixels in (("grey.png", grey), ("rgb.png", rgb), ("rgba.png", rgba), ("grey16.png", grey16)):
        iio.imwrite(tmp_path / name, pixels)
        scene = sim2d.load_scene(_scene_file(tmp_path, f"mask_image = '{name}'"))
        assert (scene.point_masks()[0] == want).all(), name


def _scene_file(tmp_path, text: str):
    path = tmp_path / "scene.toml"
    path.write_text(text + "\n")
    return path


def test_a_masked_scene_writes_its_mask_and_reads_back_to_the_same_scene(tmp_path):
    scene = sim3d.parse_scene({"dim": 3, "mask": L_TEXT, "fixed": [[0, "0:5"]], "absent": [[0, 5]]})
    text = scene.to_toml()
    assert 'mask = """' in text and "fixed = [\n    [0, \"0:5\"],\n]" in text
    again = sim3d.load_scene(_scene_file(tmp_path, text))
    assert again.mask == scene.mask and again.absent == scene.absent and again.fixed == scene.fixed
    assert (0, 5) in again.absent and again.to_dict()["absent"] == [[0, 5]]    # the mask's own are not repeated


def test_a_scene_from_a_picture_keeps_the_picture_s_shape_when_changed(tmp_path):
    picture = np.where(mask_of_text(L_TEXT), 0, 255).astype(np.uint8)
    iio.imwrite(tmp_path / "l.png", picture)
    scene = sim2d.load_scene(_scene_file(tmp_path, "mask_image = 'l.png'"))
    changed = scene.replace(km=3.0)
    assert changed.mask == scene.mask and changed.mask_image == "l.png" and changed.km == 3.0
    other = changed.replace(mask="##\n##\n")
    assert (other.rows, other.cols, other.absent, other.mask_image) == (2, 2, (), None)


@given(st.sets(st.tuples(st.integers(0, 6), st.integers(0, 8)), max_size=40))
@settings(max_examples=200, deadline=None)
def test_compact_entries_name_exactly_the_points(points):
    entries = compact_points(points, 7, 9)
    named = {p for entry in entries for p in expand_entry(entry, 7, 9)}
    assert named == points
    assert len(entries) <= len(points)


def test_compact_entries_are_what_a_person_would_write():
    block = {(i, j) for i in range(2, 5) for j in range(3, 9)}
    assert compact_points(block | {(0, j) for j in range(9)}, 7, 9) == [[0, "*"], ["2:5", "3:9"]]


def test_a_mask_s_text_round_trips():
    mask = np.random.default_rng(3).random((5, 7)) < 0.6
    assert (mask_of_text(text_of_mask(mask)) == mask).all()
    assert (mask_of_text("\n   #.#\n   ###\n\n") == [[True, False, True], [True, True, True]]).all()


#: Bad shapes: each a whole scene file, its one-line error.
BAD = {
    "mask = '''\n###\n##\n'''":                 "'mask' line 2 has 2 characters and line 1 has 3: every line must be as long",
    "mask = '''\n#a#\n###\n'''":                "'mask' line 1, column 2: 'a' is neither '#' (a point) nor '.' (no point)",
    "mask = '''\n###\n\n###\n'''":              "'mask' line 2 is empty",
    "mask = '###'":                               "'mask' must have at least 2 lines",
    "mask = '''\n...\n...\n'''":                "'mask' leaves no point of the surface",
    "mask = '''\n###\n###\n'''\nrows = 3":      "'rows' is 3 but the mask has 2 lines",
    "mask = '''\n#.#\n###\n'''\nfixed = [[0, 1]]": "'fixed' point [0, 1] is not a point of the surface: the mask has '.' there",
    "mask = '''\n###\n###\n'''\nmask_image = 'a.png'": "'mask_image' and 'mask' both give the surface's shape",
    "mask_image = 'missing.png'":                 "'mask_image' cannot read picture",
    "mask_image = 'scene.toml'":                  "'mask_image' cannot read picture",
    "rows = 3\ncols = 3\nfixed = [[0, '0:4']]":  "'fixed' entry [0, \"0:4\"]: slice \"0:4\" goes past the grid's 3 columns",
    "rows = 3\ncols = 3\nabsent = [['*', '*']]": "'absent' leaves no point of the surface",
    "rows = 3\ncols = 3\nfixed = [[0, '*']]\nabsent = [['0:2', 1]]": "'absent' point [0, 1] is also fixed",
}


@pytest.mark.parametrize("text", BAD, ids=list(BAD))
def test_a_bad_shape_gives_one_line_naming_the_key_and_exit_2(text, tmp_path, capsys):
    path = _scene_file(tmp_path, text)
    status = sim2d.__main__.main(["run", str(path), "--save", str(tmp_path / "out.npz")])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and BAD[text] in err, err
    assert not (tmp_path / "out.npz").exists()


def test_describe_says_how_many_points_the_shape_leaves():
    scene = sim2d.parse_scene({"mask": L_TEXT})
    assert "20 x 20 points in 2D (100 absent: the shape of its mask)" in describe(scene)
    assert "(221 absent: the shape of the picture ring-on-sphere.png)" in describe(sim3d.load_scene("ring-on-sphere"))


def test_a_change_that_resizes_the_grid_keeps_the_points_named():
    """Written back for a change, a whole row is "0:cols", not "*": the same points on the new grid."""
    scene = sim2d.parse_scene({"rows": 3, "cols": 3, "fixed": [[0, 0], [0, 1], [0, 2]]})
    assert scene.replace(cols=5).fixed == ((0, 0), (0, 1), (0, 2))
    assert 'fixed = [\n    [0, "*"],\n]' in scene.to_toml()          # a file is read at its own size


def test_a_picture_of_one_row_and_a_mask_that_is_no_text_are_said_in_one_line(tmp_path):
    iio.imwrite(tmp_path / "one.png", np.zeros((1, 5), np.uint8))
    with pytest.raises(sim2d.SceneError, match=r"'mask_image' picture '.*one.png' is 5 x 1 pixels: a surface needs"):
        sim2d.load_scene(_scene_file(tmp_path, "mask_image = 'one.png'"))
    with pytest.raises(sim2d.SceneError) as error:
        sim2d.parse_scene({"mask": 3})
    assert str(error.value) == "<scene>: 'mask' must be a string, got 3"


def test_a_mask_too_large_is_refused_before_it_is_read():
    with pytest.raises(sim2d.SceneError, match="'mask' has 9003000 characters: more than the 1e"):
        sim2d.parse_scene({"mask": ("#" * 3000 + "\n") * 3000})
    with pytest.raises(sim2d.SceneError, match=r"'mask' is 1100 x 1000 points: more than 1e\+06"):
        sim2d.parse_scene({"mask": ("#" * 1000 + "\n") * 1100})
