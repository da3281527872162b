"""Scene files: defaults, round trips, and a clear error naming the key for every bad value."""

from pathlib import Path

import numpy as np
import pytest

import sim2d
import sim2d.__main__
import sim3d
import sim3d.__main__
from sim3d.core.errors import SceneError
from sim3d.core.keys import FRICTION, SCENE_KEYS, markdown_table
from sim3d.core.scene import parse_value

from helpers import run_scene_file


def test_defaults_of_a_minimal_scene():
    scene = sim2d.parse_scene({"rows": 3, "cols": 4}, "minimal.toml")
    assert (scene.name, scene.dim, scene.spacing, scene.km, scene.kc, scene.damping) == ("minimal", 2, 1.0, 1.0, 0.0, 0.0)
    assert scene.gravity == (0.0, -9.81) and scene.row_dir == (0.0, -1.0) and scene.col_dir == (1.0, 0.0)
    assert scene.integrator == "semi-implicit-euler" and scene.fixed == () and scene.obstacles == ()
    three = sim3d.parse_scene({"rows": 3, "cols": 4, "dim": 3}, "minimal.toml")
    assert three.gravity == (0.0, -9.81, 0.0) and three.origin == (0.0, 0.0, 0.0)


def test_to_toml_reads_back_to_the_same_scene(tmp_path):
    scene = sim2d.load_scene("floor-drop").replace(mass=np.full((10, 10), 0.05).tolist(), absent=[[9, 9]])
    path = tmp_path / "copy.toml"
    path.write_text(scene.to_toml())
    again = sim2d.load_scene(path)
    assert again.to_dict() == scene.to_dict()


def test_replace_validates_like_a_file_and_says_what_changed():
    scene = sim2d.load_scene("paper-5x5")
    assert scene.replace(km=2).km == 2.0
    with pytest.raises(SceneError, match=r"paper-5x5.toml \(changed: km\): 'km' must not be negative"):
        scene.replace(km=-1)


def test_a_surface_with_every_point_absent_is_refused():
    every = [[i, j] for i in range(3) for j in range(3)]
    with pytest.raises(SceneError, match="'absent' leaves no point of the surface"):
        sim2d.parse_scene({"rows": 3, "cols": 3, "absent": every})


def test_a_directory_is_not_a_scene(tmp_path):
    with pytest.raises(SceneError, match="is a directory, not a scene file"):
        sim2d.load_scene(tmp_path)


def test_set_values_are_toml_or_bare_strings():
    assert parse_value("2") == 2 and parse_value("[0, -1]") == [0, -1]
    assert parse_value("rk4") == "rk4" and parse_value('"semi-implicit-euler"') == "semi-implicit-euler"


def test_every_shipped_scene_loads_and_says_what_it_is():
    for package in (sim2d, sim3d):
        for path in package.SCENE_DIR.glob("*.toml"):
            scene = package.load_scene(path.stem)
            assert scene.name == path.stem and scene.description


def test_a_per_point_mass_array():
    mass = [[1.0, 2.0], [3.0, 4.0]]
    assert np.array_equal(sim2d.parse_scene({"rows": 2, "cols": 2, "mass": mass}).mass, mass)


BAD = {
    # what the file says                          what the error must say
    "rows = five":                                "malformed TOML",
    "colour = 'red'":                             "unknown key 'colour' (known keys: name,",
    "mas = 2.0":                                  "unknown key 'mas' (did you mean 'mass'?)",
    "dim = 1":                                    "'dim' must be 2 or 3, got 1",
    "dt = 20.0":                                  "'dt' must not be longer than the duration, 10 s",
    "dt = 1e-300":                                "'dt' gives 1e+301 steps",
    "rows = 2000\ncols = 2000":                    "'rows' x cols = 4000000 points",
    "sample_every = 1e-6\ndt = 1e-6\nrows = 500\ncols = 500": "'sample_every' keeps",
    "absent = [[0, 1], [0, 2], [0, 3], [0, 4], [1, 0], [1, 1], [1, 2], [1, 3], [1, 4], [2, 0], [2, 1], [2, 2], [2, 3], [2, 4], [3, 0], [3, 1], [3, 2], [3, 3], [3, 4], [4, 0], [4, 1], [4, 2], [4, 3], [4, 4]]\nfixed = []\nrows = 5\ncols = 5\nabsent_all = 1": "unknown key 'absent_all'",
    "rows = 'five'":                              "'rows' must be an integer",
    "km = 'stiff'":                               "'km' must be a number",
    "mass = nan":                                 "'mass' must be finite",
    "mass = inf":                                 "'mass' must be finite",
    "mass = -1.0":                                "'mass' must be positive",
    "mass = 0":                                   "'mass' must be positive",
    "mass = [[1, 1], [1]]":                       "'mass' must be a number or a 5 x 5 array",
    "spacing = -0.5":                             "'spacing' must be positive",
    "dt = 0":                                     "'dt' must be positive",
    "dt = -0.01":                                 "'dt' must be positive",
    "duration = -3":                              "'duration' must be positive",
    "duration = inf":                             "'duration' must be finite",
    "rows = 1":                                   "'rows' must be at least 2",
    "cols = 0":                                   "'cols' must be at least 2",
    "fixed = [[0, 0], [5, 2]]":                   "'fixed' point [5, 2] is outside the 5 x 5 grid",
    "fixed = [[0, -1]]":                          "'fixed' point [0, -1] is outside the 5 x 5 grid",
    "fixed = [[0, 0.5]]":                         "'fixed' must be a list of [i, j] pairs of integers or slices",
    "fixed = [[0, '1:9']]":                       "'fixed' entry [0, \"1:9\"]: slice \"1:9\" goes past the grid's 5 columns",
    "fixed = [['*', '3:2']]":                     "'fixed' entry [\"*\", \"3:2\"]: slice \"3:2\" selects no column",
    "absent = [['::0', 1]]":                      "'absent' entry [\"::0\", 1]: slice \"::0\" must have a positive step",
    "absent = [[7, '*']]":                        "'absent' entry [7, \"*\"]: row 7 is outside the 5 x 5 grid",
    "fixed = [['top', 0]]":                       "'fixed' entry [\"top\", 0]: \"top\" is not an index",
    "dim = 4":                                    "'dim' must be 2 or 3",
    "dim = 3":                                    "'gravity' must be a list of 3 numbers",
    "gravity = [0, 'down']":                      "'gravity' must be a list of 2 numbers",
    "row_dir = [0, -2]":                          "'row_dir' must be a unit vector",
    "col_dir = [0, -1]":                          "'col_dir' must not be parallel to row_dir",
    "integrator = 'leapfrog'":                    "'integrator' must be one of",
    "absent = [[0, 0]]":                          "'absent' point [0, 0] is also fixed",
    "[[obstacles]]\npoint = [0, 0]":              "obstacle 1: 'shape' is required",
    "[[obstacles]]\nshape = 'blob'":              "obstacle 1: 'shape' must be one of",
    "[[obstacles]]\nshape = 'half-plane'\npoint = [0, 0]\nnormal = [0, 0]": "obstacle 1: 'normal' must not be zero",
    "[[obstacles]]\nshape = 'half-plane'\npoint = [0, 0]\nnormal = [0, 1]\nsize = 2": "obstacle 1: 'size' is not a key",
}

BASE = 'rows = 5\ncols = 5\nfixed = [[0, 0]]\ngravity = [0.0, -0.1]\n'


def _scene_file(tmp_path, text):
    lines = text.splitlines()
    overrides = {line.split("=")[0].strip() for line in lines if "=" in line and not text.startswith("[[")}
    base = "".join(line + "\n" for line in BASE.splitlines() if line.split("=")[0].strip() not in overrides)
    path = tmp_path / "bad.toml"
    path.write_text(base + text + "\n")
    return path


@pytest.mark.parametrize("text", BAD, ids=list(BAD))
def test_bad_scene_gives_one_line_naming_file_and_key_exit_2_and_no_output(text, tmp_path, capsys):
    path = _scene_file(tmp_path, text)
    out = tmp_path / "out"
    out.mkdir()
    status = sim2d.__main__.main(["run", str(path), "--save", str(out / "a.npz"),
                                  "--gif", str(out / "a.gif"), "--png", str(out / "a.png")])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("sim2d: error: ")
    assert str(path) in err and BAD[text] in err
    assert list(out.iterdir()) == []


BASE_3D = 'dim = 3\nrows = 5\ncols = 5\ngravity = [0.0, -9.81, 0.0]\n'

BAD_3D = {
    "[[obstacles]]\nshape = 'sphere'\ncenter = [0, 0, 0]\nradius = 0":           "obstacle 1: 'radius' must be positive",
    "[[obstacles]]\nshape = 'sphere'\ncenter = [0, 0, 0]\nradius = -1":          "obstacle 1: 'radius' must be positive",
    "[[obstacles]]\nshape = 'sphere'\ncenter = [0, 0]\nradius = 1":              "obstacle 1: 'center' must be a list of 3 numbers",
    "[[obstacles]]\nshape = 'sphere'\nradius = 1":                                "obstacle 1: 'center' is required",
    "[[obstacles]]\nshape = 'box'\ncenter = [0, 0, 0]\nsize = [1, 0, 1]":       "obstacle 1: 'size' must be positive",
    "[[obstacles]]\nshape = 'cylinder'\ncenter = [0, 0, 0]\nradius = 1\nheight = -0.1": "obstacle 1: 'height' must be positive",
    "[[obstacles]]\nshape = 'cylinder'\ncenter = [0, 0, 0]\nradius = 1\nheight = 1\naxis = [0, 0, 0]": "obstacle 1: 'axis' must not be zero",
    "[[obstacles]]\nshape = 'capsule'\nstart = [0, 0, 0]\nend = [1, 0, 0]\nradius = nan": "obstacle 1: 'radius' must be finite",
    "[[obstacles]]\nshape = 'half-plane'\npoint = [0, 0, 0]\nnormal = [0, 0, 0]": "obstacle 1: 'normal' must not be zero",
    "[[obstacles]]\nshape = 'sphere'\ncenter = [0, 0, 0]\nradius = 1\nfriction = -0.2": "obstacle 1: 'friction' must not be negative",
    "wind = [1.0, nan, 0.0]":                   "'wind' must be finite",
    "wind = [1.0, inf, 0.0]":                   "'wind' must be finite",
    "wind_period = 0":                          "'wind_period' must be positive",
    "row_dir = [0.0, -1.0, 0.1]":               "'row_dir' must be a unit vector",
    "col_dir = [0.0, 1.0, 0.0]":                "'col_dir' must not be parallel to row_dir",
    "view = [20]":                              "'view' must be a list of 2 numbers",
    "wind_gust = 1.5":                          "'wind_gust' must be at most 1",
    "wind = [1.0, 0.0, 0.0]\nabsent = [[2, 2]]": "'wind' is not supported with absent points",
    "[[obstacles]]\nshape = 'half-plane'\npoint = [0, 0, 0]\nnormal = [0, 1e-200, 0]": "obstacle 1: 'normal' must not be zero",
    "[[obstacles]]\nshape = 'sphere'\ncenter = [0, 0, 0]\nradius = 1e308": "obstacle 1: 'radius' must be at most 1e+09",
}


@pytest.mark.parametrize("text", BAD_3D, ids=list(BAD_3D))
def test_bad_3d_scene_gives_one_line_exit_2_and_no_output(text, tmp_path, capsys):
    status, path, out = run_scene_file(sim3d.__main__.main, BASE_3D + text, tmp_path)
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and err.startswith("sim3d: error: ")
    assert str(path) in err and BAD_3D[text] in err
    assert list(out.iterdir()) == []


def test_wind_in_a_2d_scene_is_refused():
    with pytest.raises(SceneError, match="'wind' needs dim = 3"):
        sim2d.parse_scene({"rows": 3, "cols": 3, "wind": [1.0, 0.0]})


def test_a_3d_solid_in_a_2d_scene_is_refused():
    with pytest.raises(SceneError, match="'sphere' is a 3D obstacle, not a 2D one"):
        sim2d.parse_scene({"rows": 3, "cols": 3, "obstacles": [{"shape": "sphere", "center": [0, 0], "radius": 1}]})


KEYS_PAGE = Path(__file__).parents[1] / "docs" / "scene-files.md"


def test_the_docs_document_every_scene_key():
    readme = KEYS_PAGE.read_text()
    for key in SCENE_KEYS:
        assert f"| `{key}` |" in readme, key
    for front_end in (sim2d.FRONT_END, sim3d.FRONT_END):
        for shape, kind in front_end.obstacle_kinds.items():
            assert f"| `{shape}` |" in readme, shape
            for key in (*kind.keys, FRICTION):
                assert f"`{key.name}`" in readme, (shape, key.name)


def test_the_docs_table_of_scene_keys_is_the_codes():
    """docs/scene-files.md's table is what `sim2d keys` prints; the two must not drift apart."""
    assert markdown_table() in KEYS_PAGE.read_text(), "paste the output of `sim2d keys` into docs/scene-files.md"


def test_each_front_end_finds_the_others_installed_and_names_their_shapes():
    """So that a 3D solid in a 2D scene (and the other way round) is named as such."""
    assert sim2d.FRONT_END.others() == [sim3d.FRONT_END] and sim3d.FRONT_END.others() == [sim2d.FRONT_END]
    with pytest.raises(sim2d.SceneError, match="'sphere' is a 3D obstacle, not a 2D one"):
        sim2d.parse_scene({"rows": 3, "cols": 3, "obstacles": [{"shape": "sphere", "center": [0, 0, 0], "radius": 1}]})
    with pytest.raises(sim3d.SceneError, match="'circle' is a 2D obstacle, not a 3D one"):
        sim3d.parse_scene({"rows": 3, "cols": 3, "dim": 3, "obstacles": [{"shape": "circle", "radius": 1}]})
