"""The modeller (sim3d.apps.modeller, ``sim2d model``): a design of M[i, j] drawn with the mouse and
saved as a scene. Driven headless through matplotlib's event API, then in real windows under a
virtual X server, clicked through the X server as a person would (tests/xinput.py)."""

import json
import subprocess
import sys
import time

import numpy as np
import pytest
from matplotlib.backend_bases import KeyEvent, MouseEvent
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import sim2d
import sim3d
from sim3d.apps.modeller import Design, Modeller, net_material
from sim3d.core.simulate import build_model

from helpers import no_display_env, sim2d_command

#: The lower right block a test paints away, leaving an L.
BLOCK = [(i, j) for i in range(3, 6) for j in range(4, 8)]


def open_modeller(design, path, **options):
    figure = Figure(figsize=(8, 6), dpi=100)
    FigureCanvasAgg(figure)
    modeller = Modeller(design, figure, path, **options)
    figure.canvas.draw()
    return modeller


def mouse(modeller, kind, point, key=None):
    canvas = modeller.figure.canvas
    canvas.callbacks.process(kind, MouseEvent(kind, canvas, *modeller.screen(point), button=1, key=key))


def click(modeller, point, key=None):
    mouse(modeller, "button_press_event", point, key)
    mouse(modeller, "button_release_event", point, key)


def paint(modeller, points):
    """Press on the first point, drag over the others, let go on the last."""
    mouse(modeller, "button_press_event", points[0])
    for point in points[1:]:
        mouse(modeller, "motion_notify_event", point)
    mouse(modeller, "button_release_event", points[-1])


def key(modeller, name):
    canvas = modeller.figure.canvas
    canvas.callbacks.process("key_press_event", KeyEvent("key_press_event", canvas, name, 0, 0))


def new_design(rows=6, cols=8):
    return Design.empty_grid(sim2d.FRONT_END, rows, cols, "l-shape")


def test_a_click_removes_a_point_and_another_brings_it_back(tmp_path):
    modeller = open_modeller(new_design(), tmp_path / "out.toml")
    click(modeller, (2, 3))
    assert not modeller.design.present[2, 3] and modeller.design.present.sum() == 47
    click(modeller, (2, 3))
    assert modeller.design.present.all()


def test_dragging_paints_what_the_first_click_did_and_shift_click_fixes_and_frees(tmp_path):
    modeller = open_modeller(new_design(), tmp_path / "out.toml")
    paint(modeller, BLOCK)
    expected = np.ones((6, 8), bool)
    expected[3:, 4:] = False
    assert (modeller.design.present == expected).all()
    click(modeller, (0, 0), key="shift")
    click(modeller, (0, 7), key="shift")
    click(modeller, (5, 7), key="shift")        # an absent point fixed is a point again
    assert {tuple(p) for p in np.argwhere(modeller.design.fixed)} == {(0, 0), (0, 7), (5, 7)}
    assert modeller.design.present[5, 7]
    click(modeller, (5, 7), key="shift")
    click(modeller, (5, 7))                      # removed again
    assert not modeller.design.present[5, 7] and not modeller.design.fixed[5, 7]


def test_a_fast_drag_paints_every_cell_on_its_way(tmp_path):
    """The toolkit reports a fast drag as a few far-apart positions: the cells between are painted too."""
    modeller = open_modeller(new_design(), tmp_path / "out.toml")
    paint(modeller, [(1, 0), (1, 7), (5, 7)])
    assert not modeller.design.present[1, :].any() and not modeller.design.present[1:, 7].any()
    assert modeller.design.present.sum() == 48 - 8 - 4


def test_a_click_between_points_or_off_the_grid_changes_nothing(tmp_path):
    modeller = open_modeller(new_design(), tmp_path / "out.toml")
    canvas = modeller.figure.canvas
    between = modeller.ax.transData.transform((2.5, -1.5))
    outside = modeller.ax.transData.transform((9.0, 0.0))
    for xy in (between, outside):
        canvas.callbacks.process("button_press_event", MouseEvent("button_press_event", canvas, *xy, button=1))
    assert modeller.design.present.all() and not modeller.changed


def test_the_window_shows_the_springs_that_will_exist_and_counts_them(tmp_path):
    modeller = open_modeller(new_design(), tmp_path / "out.toml")
    paint(modeller, BLOCK)
    structural, shear = len(modeller.structural.get_segments()), len(modeller.shear.get_segments())
    model = build_model(modeller.design.scene())
    kinds = model.surface.spring_count_by_kind()
    assert (structural, shear) == (kinds["structural"], kinds["shear"]) == (58, 47)
    text = modeller.status.get_text()
    assert "36 points (0 fixed), 105 springs" in text and f"{model.surface.angle_count} angular springs" in text


def test_saving_writes_the_shape_as_a_mask_and_the_fixed_points_as_slices(tmp_path):
    out = tmp_path / "l-shape.toml"
    modeller = open_modeller(new_design(), out)
    paint(modeller, BLOCK)
    for j in range(8):
        click(modeller, (0, j), key="shift")
    key(modeller, "s")
    assert modeller.message.get_text() == f"saved {out}"
    text = out.read_text()
    assert 'mask = """\n########\n########\n########\n####....\n####....\n####....\n"""' in text
    assert 'fixed = [\n    [0, "*"],\n]' in text
    scene = sim2d.load_scene(out)
    assert (scene.point_masks()[0] == modeller.design.present).all()
    assert (scene.point_masks()[1] == modeller.design.fixed).all()
    assert modeller.summary() == f"{out}: saved, 6 x 8 grid, 36 points, 8 fixed"


def test_a_design_from_a_scene_keeps_its_material_time_and_obstacles(tmp_path):
    base = sim2d.load_scene("drape-ball")
    modeller = open_modeller(Design(base, name="mine"), tmp_path / "mine.toml")
    click(modeller, (base.rows // 2, base.cols // 2))
    modeller.save()
    scene = sim2d.load_scene(tmp_path / "mine.toml")
    assert scene.name == "mine" and len(scene.absent) == len(base.absent) + 1
    for name in ("km", "kc", "damping", "mass", "spacing", "dt", "duration", "integrator", "origin", "gravity"):
        assert np.array_equal(getattr(scene, name), getattr(base, name)), name
    assert [o.shape for o in scene.obstacles] == [o.shape for o in base.obstacles]


@pytest.mark.parametrize("dim", [2, 3])
def test_every_spring_of_a_design_is_at_rest_at_the_start(dim, tmp_path):
    """With gravity off, a drawn surface of springs and angular springs has no force on any point."""
    values = {"rows": 7, "cols": 9, "km": 50.0, "kc": 0.3, "gravity": [0.0] * dim}
    design = Design(sim2d.parse_scene(values) if dim == 2 else sim3d.parse_scene({"dim": 3, **values}))
    rng = np.random.default_rng(dim)
    for point in map(tuple, rng.integers(0, (7, 9), size=(20, 2))):
        design.set_present(point, False)
    model = build_model(design.scene())
    state = model.initial_state()
    assert model.surface.spring_count > 50 and model.surface.angle_count > 30
    assert np.abs(model.force(state.x, state.v)).max() < 1e-12


def test_a_design_with_no_point_left_is_said_and_not_saved(tmp_path):
    out = tmp_path / "out.toml"
    modeller = open_modeller(new_design(2, 2), out)
    paint(modeller, [(0, 0), (0, 1), (1, 1), (1, 0)])
    key(modeller, "s")
    assert modeller.message.get_text().startswith("not saved:") and "leaves no point" in modeller.message.get_text()
    assert not out.exists() and modeller.summary() == f"{out}: not saved"


def test_v_runs_the_design_as_drawn_and_f_fills_it_again(tmp_path):
    opened = []
    modeller = open_modeller(new_design(), tmp_path / "out.toml", run_live=opened.append)
    paint(modeller, BLOCK)
    key(modeller, "v")
    assert len(opened) == 1 and len(opened[0].absent) == 12 and not (tmp_path / "out.toml").exists()
    key(modeller, "f")
    assert modeller.design.present.all()
    assert set(modeller.buttons) == {"save", "run live", "fill"}


def test_the_modeller_refuses_a_box_in_one_line(tmp_path):
    result = subprocess.run([sys.executable, "-P", "-m", "sim3d", "model", "p.toml", "--from", "pillow"],
                            capture_output=True, text=True, env=no_display_env(), cwd=tmp_path, timeout=120)
    assert result.returncode == 2 and result.stderr.strip() == (
        "sim3d: error: model: pillow is a box: the modeller draws a sheet's shape (a tube's and a box's points "
        "are all there)")


@pytest.mark.parametrize("args, problem", [
    (["out.txt", "--rows", "3", "--cols", "3"], "the file name must end in .toml"),
    (["new.toml"], "no such scene file yet: give --rows R --cols C"),
    (["out.toml", "--rows", "3"], "--rows and --cols go together"),
    (["out.toml", "--rows", "1", "--cols", "5"], "at least 2 rows and 2 columns"),
    (["out.toml", "--rows", "200", "--cols", "200"], "the modeller draws at most 10000"),
    (["out.toml", "--rows", "3", "--cols", "3", "--from", "paper-5x5"], "not both"),
    (["no/such/dir/out.toml", "--rows", "3", "--cols", "3"], "does not exist"),
    (["out.toml", "--from", "no-such-scene"], "no such scene file or shipped scene"),
    (["out.toml", "--rows", "3", "--cols", "3", "--screenshot", "shot.jpg"], "must end in .png"),
    (["out.toml", "--rows", "3", "--cols", "3"], "no display to open a window on"),
])
def test_model_refuses_what_it_cannot_do_in_one_line(args, problem, tmp_path):
    result = sim2d_command("model", *args, env=no_display_env(), cwd=tmp_path)
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1, result.stderr
    assert problem in result.stderr and result.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_model_is_in_the_help():
    result = sim2d_command("model", "--help")
    assert result.returncode == 0 and "--rows" in result.stdout and "--from" in result.stdout


# -- real windows ----------------------------------------------------------------------------------

#: A script that opens the modeller's window, tells where each point is on the screen (as a
#: person sees it) and runs it until it is closed.
WINDOW = """
import json, sys
import matplotlib.pyplot as plt
import sim2d
from sim3d.apps.modeller import Design, open_modeller
out, where = sys.argv[1], sys.argv[2]
modeller = open_modeller(Design.empty_grid(sim2d.FRONT_END, 6, 8, "l-shape"), out, block=False)
plt.pause(0.5)
widget, height = modeller.figure.canvas.get_tk_widget(), modeller.figure.bbox.height
def on_screen(point):
    x, y = modeller.screen(point)
    return [widget.winfo_rootx() + x, widget.winfo_rooty() + height - y]
with open(where + ".partial", "w") as f:
    json.dump({f"{i},{j}": on_screen((i, j)) for i in range(6) for j in range(8)}, f)
import os; os.replace(where + ".partial", where)
plt.show(block=True)
print(modeller.summary())
"""


def _wait_for(path, process, seconds=60):
    deadline = time.monotonic() + seconds
    while not path.exists():
        if process.poll() is not None:
            pytest.fail(f"the window's process ended: {process.communicate()}")
        if time.monotonic() > deadline:
            process.kill()
            pytest.fail(f"no {path.name} after {seconds} s")
        time.sleep(0.1)


def test_a_real_window_is_drawn_in_with_the_mouse_and_saves_and_runs_what_was_drawn(xvfb, tmp_path):
    from xinput import XInput, screen_of
    out, where = tmp_path / "l-shape.toml", tmp_path / "where.json"
    env = {**no_display_env(), "DISPLAY": xvfb, "MPLBACKEND": "TkAgg"}
    process = subprocess.Popen([sys.executable, "-P", "-c", WINDOW, str(out), str(where)], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(where, process)
        at = {tuple(map(int, k.split(","))): v for k, v in json.loads(where.read_text()).items()}
        user = XInput(xvfb)
        user.move(*at[BLOCK[0]])               # paint the block away: press, drag over it, let go
        user.button(True)
        for point in BLOCK[1:]:
            user.move(*at[point])
            time.sleep(0.2)                    # a person's pace: the toolkit merges motions that wait
        user.button(False)
        user.click(*at[(0, 0)], shift=True)
        user.click(*at[(0, 7)], shift=True)
        user.press("s")
        _wait_for(out, process)
        time.sleep(0.3)
        drawn = np.asarray(screen_of(xvfb))[..., :3].astype(int)
        user.press("v")                        # the design in the live window, over the modeller
        time.sleep(3.0)
        live = np.asarray(screen_of(xvfb))[..., :3].astype(int)
        user.move(400, 300)
        user.press("q")                        # matplotlib's own key closes the live window...
        time.sleep(0.5)
        user.move(*at[(1, 1)])
        user.press("q")                        # ... and the modeller's closes the modeller
        stdout, stderr = process.communicate(timeout=30)
        user.close()
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0 and "Traceback" not in stderr, stderr
    assert stdout.strip() == f"{out}: saved, 6 x 8 grid, 36 points, 2 fixed", out.read_text()
    scene = sim2d.load_scene(out)
    expected = np.ones((6, 8), bool)
    expected[3:, 4:] = False
    assert (scene.point_masks()[0] == expected).all() and scene.fixed == ((0, 0), (0, 7))
    # on the screen: a red pin at each fixed corner, a blue point where points are, none where not
    def colour_near(picture, point, rgb, tolerance=40):
        x, y = (round(c) for c in at[point])
        patch = picture[y - 4:y + 5, x - 4:x + 5]
        return np.all(np.abs(patch - rgb) < tolerance, axis=2).sum()
    red, blue = (0xd6, 0x27, 0x28), (0x1f, 0x3b, 0x73)
    assert colour_near(drawn, (0, 0), red) > 10 and colour_near(drawn, (0, 7), red) > 10
    assert colour_near(drawn, (1, 1), blue) > 10 and colour_near(drawn, (4, 5), blue) == 0
    # the live window: the ledger's gravity bar (green) was not on the modeller's screen
    green = np.all(np.abs(live - (0x2c, 0xa0, 0x2c)) < 30, axis=2).sum()
    assert green > 20 and np.all(np.abs(drawn - (0x2c, 0xa0, 0x2c)) < 30, axis=2).sum() == 0


def test_the_command_opens_a_real_window_that_saves_on_s_and_closes_on_q(xvfb, tmp_path):
    from xinput import XInput, wait_for_window
    out, shot = tmp_path / "grid.toml", tmp_path / "window.png"
    env = {**no_display_env(), "DISPLAY": xvfb, "MPLBACKEND": "TkAgg"}
    process = subprocess.Popen([sys.executable, "-P", "-m", "sim2d", "model", str(out), "--from", "paper-5x5",
                                "--screenshot", str(shot)], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    user = XInput(xvfb)
    try:
        wait_for_window(xvfb, process, timeout=60)
        user.move(300, 300)
        user.press("s")
        time.sleep(0.5)
        user.press("q")
        stdout, stderr = process.communicate(timeout=30)
    finally:
        user.close()
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0 and stderr == "", stderr
    assert stdout.strip() == f"{out}: saved, 5 x 5 grid, 25 points, 1 fixed"
    paper = sim2d.load_scene("paper-5x5")
    scene = sim2d.load_scene(out)
    assert scene.name == "grid" and scene.fixed == paper.fixed and scene.km == paper.km
    assert shot.stat().st_size > 10_000


@pytest.mark.parametrize("rows, cols", [(8, 10), (30, 20)])
def test_a_new_grid_hangs_from_two_corners_as_a_net_not_a_bungee_cord(rows, cols):
    """Pinned by its top corners, a new grid hangs as the shipped hanging cloth does (half its
    springs at most 12 % longer, 17 % for a net 30 points tall, but at the corners that carry
    it; its lowest point about 1.4 heights down), not as the default material did (km = 1 N/m on 1 kg points: springs four times their
    length, the 8 x 10 net 16 heights down after 5 s): its material is a net's of its size, in
    the shipped cloth's proportions."""
    design = Design.empty_grid(sim2d.FRONT_END, rows, cols, "net")
    design.set_fixed((0, 0), True)
    design.set_fixed((0, cols - 1), True)
    scene = design.scene().replace(duration=5.0)
    run = sim2d.simulate(scene)
    spacing = scene.spacing
    x = run.x[-1]
    assert x[..., 1].min() > -1.6 * rows * spacing, "it hangs, it does not fall away"
    down = np.linalg.norm(np.diff(x, axis=0), axis=-1)
    assert np.median(down) < 1.25 * spacing, "its springs stretched by some percent, not fourfold"
    shipped = sim2d.load_scene("hanging-cloth")
    assert net_material(shipped.rows, shipped.cols, shipped.spacing, shipped.mass, shipped.gravity) == \
        pytest.approx({"km": shipped.km, "kc": shipped.kc, "damping": shipped.damping, "dt": shipped.dt}, rel=0.02)


def test_its_keys_make_the_material_stiffer_or_softer_and_the_net_hangs_accordingly(tmp_path):
    """k doubles the springs' stiffness (dt shrinks by its square root: the same share of a
    period), K halves it, d and D the damping; the window says so, and the saved scene has it.
    Pinned by two corners, the stiffer net sags less."""
    modeller = open_modeller(Design.empty_grid(sim2d.FRONT_END, 8, 10, "net"), tmp_path / "net.toml")
    design = modeller.design
    design.set_fixed((0, 0), True)
    design.set_fixed((0, 9), True)
    soft = design.scene()
    key(modeller, "k")
    key(modeller, "k")
    key(modeller, "d")
    stiff = design.scene()
    assert stiff.km == pytest.approx(4 * soft.km) and stiff.dt == pytest.approx(soft.dt / 2)
    assert stiff.damping == pytest.approx(2 * soft.damping)
    assert f"km {stiff.km:.3g} N/m" in modeller.status.get_text() and "material now" in modeller.message.get_text()
    key(modeller, "s")
    assert sim2d.load_scene(tmp_path / "net.toml").km == pytest.approx(stiff.km)
    sags = [-sim2d.simulate(scene.replace(duration=4.0)).x[-1][..., 1].min() for scene in (soft, stiff)]
    assert sags[1] < 0.9 * sags[0]
    key(modeller, "K")
    key(modeller, "D")
    assert design.base.km == pytest.approx(2 * soft.km) and design.base.damping == pytest.approx(soft.damping)
