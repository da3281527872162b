"""The live window on Qt and OpenGL (sim3d.apps.gl_window), in a real window on a virtual X
server (Xvfb, Mesa's software OpenGL): driven in-process through Qt's own events (mouse presses
on the surface, button clicks, sliders, keys), its layout measured at classroom screen sizes;
then the command line's window, as a user opens it, closed by its keys."""

import re
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.apps.live import LiveRun
from sim3d.core.scene import scene_names

from helpers import no_display_env, sim2d_command
from xinput import XInput, wait_for_window

pytest.importorskip("pyqtgraph")
from pyqtgraph.Qt import QtCore, QtGui, QtTest, QtWidgets  # noqa: E402

from sim3d.apps.gl_window import FONT_PIXELS, LiveWindow  # noqa: E402

SUMMARY = re.compile(r"^(\d+) frames in ([\d.]+) s \(([\d.]+) fps\), simulated ([\d.e+-]+) s \(([\d.]+)× real time\)")


class Clock:
    """A wall clock that moves only when told (each read costs ``cost`` seconds)."""

    def __init__(self, cost=0.0):
        self.now, self.cost = 0.0, cost

    def __call__(self):
        self.now += self.cost
        return self.now


@pytest.fixture
def open_window(qt_app):
    """Open a window on a scene (shown, laid out), closed after the test."""
    opened = []

    def make(scene, size=(1280, 720), scale=1.0, cost=0.0, **options):
        clock = Clock(cost)
        window = LiveWindow(LiveRun(scene), scale=scale, size=size, clock=clock, **options)
        window.show()
        qt_app.processEvents()
        window.draw(everything=True)
        opened.append(window)
        return window, clock
    yield make
    for window in opened:
        window.close()
    qt_app.processEvents()


def frames(window, clock, count: int) -> None:
    for _ in range(count):
        clock.now += 1 / 60
        window.frame()


def press(view, where, button=QtCore.Qt.MouseButton.LeftButton) -> None:
    QtTest.QTest.mousePress(view, button, QtCore.Qt.KeyboardModifier.NoModifier, QtCore.QPoint(*map(round, where)))


def move(view, where) -> None:
    event = QtGui.QMouseEvent(QtCore.QEvent.Type.MouseMove, QtCore.QPointF(*where), QtCore.QPointF(*where),
                              QtCore.Qt.MouseButton.NoButton, QtCore.Qt.MouseButton.LeftButton,
                              QtCore.Qt.KeyboardModifier.NoModifier)
    QtWidgets.QApplication.sendEvent(view, event)


def release(view, where, button=QtCore.Qt.MouseButton.LeftButton) -> None:
    QtTest.QTest.mouseRelease(view, button, QtCore.Qt.KeyboardModifier.NoModifier, QtCore.QPoint(*map(round, where)))


def on_screen(window, point) -> np.ndarray:
    return window.view.screen(window.live.state.x[point][None])[0]


SHIPPED = [(front_end, name) for front_end in (sim2d, sim3d) for name in scene_names(front_end.FRONT_END.scene_dir)]


@pytest.mark.parametrize("front_end, name", SHIPPED, ids=[f"{f.__name__}-{n}" for f, n in SHIPPED])
def test_every_shipped_scene_plays_in_the_window_with_its_bodies(open_window, front_end, name):
    """Each scene as shipped opens and plays (a segment among its bodies, as `stairs` has,
    is drawn as its outline alone: it has no inside)."""
    window, clock = open_window(front_end.load_scene(name))
    frames(window, clock, 3)
    assert window.live.steps > 0 and window.live.blow_up is None
    bodies = window.live.scene.bodies() if window.live.state.world is not None else []
    assert len(window.view._bodies) == len(bodies)


@pytest.mark.parametrize("scene", [sim2d.load_scene("paper-5x5"), sim3d.load_scene("paper-5x5-3d")], ids=["2d", "3d"])
def test_a_point_on_screen_and_the_mouse_there_are_the_same_point(open_window, scene):
    """The view's projection and its inverse: the cursor at a point's pixel, in the plane through
    it that faces the camera, is the point itself."""
    window, clock = open_window(scene)
    frames(window, clock, 20)
    x = window.live.state.x[scene.rows - 1, scene.cols - 1]
    where = window.view.screen(x[None])[0]
    assert 0 < where[0] < window.view.width() and 0 < where[1] < window.view.height()
    np.testing.assert_allclose(window.view.cursor(where, x), x, atol=1e-6 * scene.spacing)


@pytest.mark.parametrize("scene", [sim2d.load_scene("paper-5x5"), sim3d.load_scene("paper-5x5-3d")], ids=["2d", "3d"])
def test_dragging_a_point_pulls_it_to_the_cursor_and_letting_go_frees_it(open_window, scene):
    window, clock = open_window(scene)
    frames(window, clock, 10)
    view = window.view
    start = on_screen(window, (4, 4))
    press(view, start)
    assert window.live.hand.point == (4, 4)
    move(view, start + [60.0, -40.0])
    target = window.live.hand.target
    np.testing.assert_allclose(view.screen(target[None])[0], start + [60.0, -40.0], atol=0.5)
    frames(window, clock, 240)
    assert np.linalg.norm(window.live.state.x[4, 4] - target) < 0.05 * scene.spacing
    assert window.lines.values()["mouse"] != 0.0            # the hand's work is on the ledger
    release(view, start + [60.0, -40.0])
    assert window.live.hand.point is None


def test_a_right_click_pins_a_point_and_another_unpins_it(open_window):
    window, clock = open_window(sim2d.load_scene("paper-5x5"))
    frames(window, clock, 30)
    where = on_screen(window, (2, 2))
    press(window.view, where, QtCore.Qt.MouseButton.RightButton)
    assert (2, 2) in window.live.scene.fixed
    pinned = window.live.state.x[2, 2].copy()
    frames(window, clock, 60)
    np.testing.assert_array_equal(window.live.state.x[2, 2], pinned)
    press(window.view, on_screen(window, (2, 2)), QtCore.Qt.MouseButton.RightButton)
    assert (2, 2) not in window.live.scene.fixed


def test_the_buttons_pause_step_and_reset(open_window):
    window, clock = open_window(sim2d.load_scene("paper-5x5"))
    frames(window, clock, 30)
    window.buttons["pause"].click()
    assert not window.playback.playing and window.buttons["pause"].text() == "play"
    t = window.live.state.t
    frames(window, clock, 30)
    assert window.live.state.t == t                         # paused: frames go on, time does not
    window.buttons["step"].click()
    assert window.live.state.t == pytest.approx(t + window.live.scene.dt)
    window.buttons["reset"].click()
    assert window.live.state.t == 0.0 and window.playback.playing and window.buttons["pause"].text() == "pause"


def test_the_sliders_and_the_integrator_change_the_running_simulation(open_window):
    window, clock = open_window(sim2d.load_scene("paper-5x5"))
    frames(window, clock, 30)
    x, t = window.live.state.x.copy(), window.live.state.t
    window.sliders["km"].set(10.0)
    window.integrators.setCurrentText("rk4")
    window.sliders["gravity"].slider.setValue(0)
    frames(window, clock, 1)
    scene = window.live.scene
    assert scene.km == pytest.approx(10.0, rel=0.02) and scene.integrator == "rk4" and not any(scene.gravity)
    assert window.live.state.t > t and np.abs(window.live.state.x - x).max() < 0.1     # the same run, on
    window.sliders["damping"].slider.setValue(0)
    frames(window, clock, 1)
    assert window.live.scene.damping == 0.0 and window.sliders["damping"].number.text() == "off"
    window.buttons["reset"].click()
    assert window.live.scene.km == 1.0 and window.integrators.currentText() == "semi-implicit-euler"


def test_a_blow_up_pauses_the_run_and_says_so_on_the_button(open_window):
    window, clock = open_window(sim2d.load_scene("paper-5x5").replace(km=50.0))
    window.sliders["dt"].set(0.2)
    frames(window, clock, 600)
    assert window.live.blow_up is not None and not window.playback.playing
    assert window.buttons["pause"].text() == "play" and "blew up" in window.warning.text()


def test_the_speed_slider_sets_how_much_simulated_time_a_frame_takes(open_window):
    window, clock = open_window(sim2d.load_scene("paper-5x5"))
    window.sliders["speed"].set(0.25)
    frames(window, clock, 120)
    assert window.achieved_speed() == pytest.approx(0.25, rel=0.05)


def test_when_it_cannot_keep_up_it_says_so_in_red(open_window):
    """Each read of the clock costs 10 ms: a frame's steps do not fit in its budget."""
    window, clock = open_window(sim2d.load_scene("hanging-cloth"), cost=0.01)
    frames(window, clock, 60)
    window.draw(everything=True)
    achieved = window.achieved_speed()
    assert achieved < 0.5
    assert f"cannot keep up: {achieved:.2g}× real time" in window.warning.text()
    assert "c0392b" in window.status.styleSheet()
    assert "said it was behind" in window.summary()


def test_the_ledger_shows_the_runs_books(open_window):
    window, clock = open_window(sim2d.load_scene("drape-ball"))
    frames(window, clock, 60)
    window.draw(everything=True)
    values = window.lines.values()
    assert window.ledger.labels[0] == "kinetic" and "work: contact (+ error)" in window.ledger.labels
    shown = dict(zip(window.lines.names, window.ledger.values))
    assert shown["gravitational"] == pytest.approx(values["gravitational"])
    assert shown["left over"] == pytest.approx(values["left over"], abs=1e-12)


def test_the_3d_view_follows_a_falling_surface(open_window):
    """A cloth in free fall leaves its first box within a second: the view keeps all of it in sight."""
    window, clock = open_window(sim3d.load_scene("drape").replace(fixed=[]))
    frames(window, clock, 90)
    live = window.live
    assert live.state.x[..., 1].mean() < live.surface.positions[..., 1].mean() - 1.0
    where = window.view.screen(live.state.x[live.surface.present])
    assert (where >= 0).all() and (where[:, 0] <= window.view.width()).all()
    assert (where[:, 1] <= window.view.height()).all()


def _leaves(window):
    """The window's visible widgets that show text or take input, with their boxes in the window."""
    kinds = (QtWidgets.QLabel, QtWidgets.QAbstractButton, QtWidgets.QAbstractSlider, QtWidgets.QComboBox)
    widgets = [w for w in window.findChildren(QtWidgets.QWidget) if isinstance(w, kinds) and w.isVisible()]
    widgets += [window.ledger, window.strain_bar, window.view_box]
    return [(w, QtCore.QRect(w.mapTo(window, QtCore.QPoint(0, 0)), w.size())) for w in widgets]


@pytest.mark.parametrize("size, scale", [((1024, 768), 1.0), ((1280, 720), 1.0), ((1920, 1080), 1.5)],
                         ids=["1024x768", "1280x720", "1920x1080"])
@pytest.mark.parametrize("scene", [sim2d.load_scene("drape-ball"), sim3d.load_scene("tablecloth")], ids=["2d", "3d"])
def test_the_window_fits_classroom_screens_with_no_label_cut_or_overlapping(open_window, scene, size, scale, tmp_path):
    """Every control inside the window, none over another, each as wide as its text; the text
    14 px high at least; the ledger's lines all drawn. The screenshot is the picture to look at."""
    window, clock = open_window(scene, size=size, scale=scale, screenshot=tmp_path / "window.png")
    frames(window, clock, 5)
    assert (window.width(), window.height()) == size
    assert window.font().pixelSize() >= FONT_PIXELS * scale
    inside = window.rect()
    boxes = _leaves(window)
    for widget, box in boxes:
        assert inside.contains(box), (widget, box, inside)
        if isinstance(widget, (QtWidgets.QLabel, QtWidgets.QAbstractButton)) and widget.text():
            lines = widget.text().splitlines()
            needed = max(widget.fontMetrics().horizontalAdvance(line) for line in lines)
            assert box.width() >= needed or (isinstance(widget, QtWidgets.QLabel) and widget.wordWrap()), \
                (widget.text(), box.width(), needed)
    for n, (a, box_a) in enumerate(boxes):
        for b, box_b in boxes[n + 1:]:
            assert not box_a.intersects(box_b), (a, b, box_a, box_b)
    assert window.ledger.height() >= window.ledger.minimumHeight()
    assert window.view_box.width() >= 0.5 * size[0] and window.view_box.height() >= 0.55 * size[1]
    window.close()
    assert iio.imread(tmp_path / "window.png").shape[:2] == (size[1], size[0])


# -- the command line ------------------------------------------------------------------------------

def test_view_opens_the_qt_window_and_writes_its_screenshot(xvfb, tmp_path):
    shot = tmp_path / "window.png"
    env = {**no_display_env(), "DISPLAY": xvfb}
    result = sim2d_command("view", "paper-5x5", "--frames", "60", "--size", "1024x768", "--screenshot", str(shot),
                           env=env, timeout=300)
    assert result.returncode == 0, result.stderr
    match = SUMMARY.match(result.stdout.splitlines()[-1])
    assert match and int(match[1]) == 60
    image = iio.imread(shot)
    assert image.shape[:2] == (768, 1024) and len(np.unique(image.reshape(-1, image.shape[2]), axis=0)) > 20


@pytest.mark.parametrize("keys", [["q"], ["Control_L", "w"]], ids=["q", "ctrl+w"])
def test_a_window_closed_by_its_keys_still_writes_its_screenshot(xvfb, tmp_path, keys):
    shot = tmp_path / "window.png"
    env = {**no_display_env(), "DISPLAY": xvfb}
    process = subprocess.Popen([sys.executable, "-P", "-m", "sim2d", "view", "paper-5x5", "--screenshot", str(shot)],
                               env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_window(xvfb, process)
        user = XInput(xvfb)
        user.move(300, 300)                          # the window under the pointer has the keys
        for name in keys:
            user.key(name, True)
        for name in reversed(keys):
            user.key(name, False)
        user.close()
        out, err = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 0, err
    assert SUMMARY.match(out.splitlines()[-1])
    assert iio.imread(shot).shape[2] in (3, 4)


def test_without_a_display_view_says_so_before_compiling_anything():
    result = sim2d_command("view", "paper-5x5", env=no_display_env())
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1 and "no display" in result.stderr


def test_a_missing_system_library_is_named_with_its_package(monkeypatch):
    from sim3d.apps import display
    monkeypatch.setenv("DISPLAY", ":12345")
    monkeypatch.setattr(display, "_loads", lambda library: library != "libxcb-cursor.so.0")
    with pytest.raises(display.NoDisplayError, match="apt install libxcb-cursor0"):
        display.check_qt()


@pytest.mark.parametrize("option, problem", [
    (["--size", "big"], "--size 'big': give the window's width and height in pixels"),
    (["--size", "100x100"], "from 320x240"),
    (["--size", "1024x768", "--window", "matplotlib"], "size the Qt window"),
    (["--scale", "9"], "--scale 9: must be from 0.5 to 4"),
    (["--window", "matplotlib", "--scale", "2"], "size the Qt window"),
])
def test_view_refuses_bad_window_options_in_one_line(option, problem):
    result = sim2d_command("view", "paper-5x5", *option, env=no_display_env())
    assert result.returncode == 2 and problem in result.stderr and len(result.stderr.splitlines()) == 1
