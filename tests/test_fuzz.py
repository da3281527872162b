"""Property-based tests of the command line's contract, from the scene-key table (hypothesis).

Scenes are made by changing one or a few keys of a small shipped scene to values drawn for
the key's type: valid ones, ones just past each limit, wrong types, nesting, extreme floats,
text with markup and control characters. Whatever the scene, the run ends in one of two
ways: exit 0 with the promised file, or exit 2 (the input's fault) with one line on stderr
and no file. The cases that once failed are kept below as examples, so that they run every
time.
"""

import math

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import sim2d.__main__
import sim3d.__main__
from sim3d.core.keys import SCENE_KEYS

#: A few hundred examples in all, each a short run: the suite stays within its time.
SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

EXTREME = st.sampled_from([0.0, -0.0, 5e-324, 1e-320, 1e-300, 1e-9, 1.0, 1e9, 1e150, 1e300, 1.7e308,
                           -1.0, -1e300, math.inf, -math.inf, math.nan])
NUMBERS = st.one_of(EXTREME, st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**20, 10**20))
TEXT = st.one_of(st.text(max_size=40), st.sampled_from(["$x^$", r"$\frac{$", "a\nb", "\x1b[31m", "", "é" * 30]))


class Nested:
    """A number in ``depth`` levels of lists, written out only as text (a list 900 deep is
    more than Python's own printers can recurse through)."""

    def __init__(self, depth: int):
        self.depth = depth

    def __repr__(self) -> str:
        return f"Nested({self.depth})"


def nested(depth: int) -> Nested:
    return Nested(depth)


ANYTHING = st.recursive(st.one_of(NUMBERS, TEXT, st.booleans()),
                        lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner,
                                                                                    max_size=3),
                        max_leaves=12)


def values_for(key):
    """Values to try for a scene key: of its own type, at and past its limits, and anything."""
    kind = key.type
    if kind in ("number", "nonnegative", "positive"):
        own = NUMBERS
    elif kind == "integer":
        own = st.one_of(st.integers(-3, 40), st.integers(10**6, 10**12), NUMBERS)
    elif kind in ("vector", "velocity", "positive vector", "direction", "unit vector"):
        own = st.lists(NUMBERS, min_size=1, max_size=4)
    elif kind == "points":
        own = st.lists(st.lists(st.integers(-2, 40), min_size=1, max_size=3), max_size=4)
    elif kind == "mass":
        own = st.one_of(NUMBERS, st.lists(st.lists(NUMBERS, max_size=6), max_size=6))
    elif kind == "choice":
        own = st.one_of(st.sampled_from(list(key.choices)), TEXT)
    else:
        own = TEXT
    return st.one_of(own, ANYTHING, st.integers(4, 40).map(nested))


CHANGES = st.dictionaries(st.sampled_from([k for k in SCENE_KEYS if k not in ("obstacles", "dim")]),
                          st.none(), min_size=1, max_size=3).flatmap(
    lambda keys: st.fixed_dictionaries({k: values_for(SCENE_KEYS[k]) for k in keys}))


def toml_value(value) -> str:
    """``value`` as TOML text for ``--set`` (what a user would type), where TOML can say it."""
    if isinstance(value, Nested):
        return "[" * value.depth + "1.0" + "]" * value.depth
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return {math.inf: "inf", -math.inf: "-inf"}.get(value, "nan" if math.isnan(value) else repr(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').encode("unicode_escape").decode("ascii") + '"'
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f'"{k}" = {toml_value(v)}'.replace('"\\', '"') for k, v in value.items()) + "}"


def assert_the_contract(main, tmp_path, capsys, scene: str, changes: dict) -> None:
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    for old in out.iterdir():
        old.unlink()
    dt = changes.get("dt")
    short = isinstance(dt, float) and 0 < dt < math.inf and "duration" not in changes
    duration = min(0.05, 1000 * dt) if short else 0.05       # a tiny dt: a thousand steps, not millions
    args = ["run", scene, "--quiet", "--save", str(out / "run.npz"), "--set", f"duration={duration!r}", "--set",
            "sample_every=0.05"]
    for key, value in changes.items():
        args += ["--set", f"{key}={toml_value(value)}"]
    status = main(args)
    err = capsys.readouterr().err
    if status == 0:
        assert [p.name for p in out.iterdir()] == ["run.npz"], "exit 0 writes what it promised"
    else:
        assert status == 2, (status, err)
        assert err.count("\n") == 1 and err.startswith(("sim2d: error: ", "sim3d: error: ")), err
        assert list(out.iterdir()) == [], "an error writes nothing"


@SETTINGS
@given(changes=CHANGES)
@example(changes={"dt": 1e-320})
@example(changes={"dt": 1e-300, "duration": 1e300})
@example(changes={"sample_every": 1e308})
@example(changes={"gravity": nested(900)})
@example(changes={"mass": nested(900)})
@example(changes={"spacing": 1e300})
@example(changes={"km": 1e300})
@example(changes={"mass": 5e-324})
@example(changes={"name": "$x^$"})
@example(changes={"name": r"$\frac{$"})
@example(changes={"name": "a\nb"})
@example(changes={"fixed": [[0, 99]]})
@example(changes={"gravity": [0.0, -1e300]})
def test_any_2d_scene_runs_or_fails_in_one_line(tmp_path, capsys, changes):
    assert_the_contract(sim2d.__main__.main, tmp_path, capsys, "paper-5x5", changes)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(changes=CHANGES)
@example(changes={"wind": [1e300, 0.0, 0.0]})
@example(changes={"view": [math.nan, 0.0]})
def test_any_3d_scene_runs_or_fails_in_one_line(tmp_path, capsys, changes):
    assert_the_contract(sim3d.__main__.main, tmp_path, capsys, "paper-5x5-3d", changes)


@pytest.mark.parametrize("table", [
    {"shape": "half-plane", "point": [0.0, 0.0], "normal": [0.0, 1e200]},
    {"shape": "half-plane", "point": [0.0, 0.0], "normal": [0.0, 1e-200]},
    {"shape": "circle", "center": [0.0, -2.0], "radius": 1e300},
    {"shape": "poly", "vertices": [[0.0, 0.0], [1e-12, 0.0], [0.0, 1e-12]], "body": "dynamic", "mass": 1.0},
])
def test_obstacles_at_the_edge_of_floating_point_run_or_fail_in_one_line(tmp_path, capsys, table):
    scene = tmp_path / "scene.toml"
    values = ", ".join(f"{k} = {toml_value(v)}" for k, v in table.items())
    scene.write_text(f'rows = 3\ncols = 3\nfixed = [[0, 0]]\nduration = 0.05\ndt = 0.01\nobstacles = [{{ {values} }}]\n')
    assert_the_contract(sim2d.__main__.main, tmp_path, capsys, str(scene), {})
