"""The live window (sim3d.apps.viewer), driven headless through matplotlib's own event API:
presses, drags and releases on the canvas, slider and button clicks, key presses. Then one
real window under a virtual X server (Xvfb), as a user would open it."""

import re
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest
from matplotlib.backend_bases import KeyEvent, MouseEvent
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import sim2d
import sim3d
from sim3d.apps.live import LiveRun
from sim3d.apps.viewer import MOST_POINTS_DRAWN, Viewer

from helpers import no_display_env, one_spring_scene, period_along_x, sim2d_command, stretch_and_let_go

SUMMARY = re.compile(r"^(\d+) frames in ([\d.]+) s \(([\d.]+) fps\), simulated ([\d.e+-]+) s \(([\d.]+)× real time\)"
                     r"(; said it was behind in \d+ frames)?$")


class Clock:
    """A wall clock that moves only when told: frames of exactly 1/60 s, steps that cost nothing
    (or ``cost`` seconds each time it is read)."""

    def __init__(self, cost=0.0):
        self.now, self.cost = 0.0, cost

    def __call__(self):
        self.now += self.cost
        return self.now


def open_viewer(scene, **options) -> tuple[Viewer, Clock]:
    figure = Figure(figsize=(13, 7.5), dpi=100)
    FigureCanvasAgg(figure)
    clock = Clock(options.pop("cost", 0.0))
    viewer = Viewer(LiveRun(scene), figure, clock=clock, **options)
    figure.canvas.draw()
    return viewer, clock


def frames(viewer: Viewer, clock: Clock, count: int) -> None:
    for _ in range(count):
        clock.now += 1 / 60
        viewer.frame()


def mouse(viewer: Viewer, kind: str, xy, button=1) -> None:
    canvas = viewer.figure.canvas
    canvas.callbacks.process(kind, MouseEvent(kind, canvas, *xy, button=button))


def click(viewer: Viewer, xy, button=1) -> None:
    mouse(viewer, "button_press_event", xy, button)
    mouse(viewer, "button_release_event", xy, button)


def key(viewer: Viewer, name: str) -> None:
    canvas = viewer.figure.canvas
    canvas.callbacks.process("key_press_event", KeyEvent("key_press_event", canvas, name, 0, 0))


def on_screen(viewer: Viewer, point) -> np.ndarray:
    """Where a grid point is drawn now, in pixels."""
    return viewer.drawing.screen(viewer.live.state.x[point][None])[0]


def centre_of(ax) -> tuple[float, float]:
    box = ax.bbox
    return (box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2


def paper():
    return sim2d.load_scene("paper-5x5")


def test_a_dragged_point_follows_the_cursor():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 30)
    start = np.round(on_screen(viewer, (4, 4)))          # events are in whole pixels
    mouse(viewer, "button_press_event", start)
    assert viewer.live.hand.point == (4, 4)
    for k in range(1, 21):                               # 60 px right, 40 up, over a third of a second
        mouse(viewer, "motion_notify_event", start + np.array([3.0, 2.0]) * k)
        frames(viewer, clock, 1)
    end = start + [60.0, 40.0]
    mouse(viewer, "motion_notify_event", end)            # the picture may have grown: the same pixel again
    cursor = viewer.ax.transData.inverted().transform(end)
    np.testing.assert_allclose(viewer.live.hand.target, cursor)
    frames(viewer, clock, 120)
    assert np.linalg.norm(viewer.live.state.x[4, 4] - viewer.live.hand.target) < 0.02 * viewer.live.scene.spacing
    mouse(viewer, "button_release_event", end)
    assert viewer.live.hand.point is None
    assert viewer.energy_ledger()["mouse"] != 0.0


def test_the_picture_holds_still_while_a_point_is_dragged():
    """Were the axes to grow while the mouse holds a point, the same pixel would mean a point
    further away, which the hand would pull to, and the axes would grow again: a runaway."""
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 30)
    box = viewer.ax.bbox
    mouse(viewer, "button_press_event", np.round(on_screen(viewer, (4, 4))))
    edge = np.round([box.x1 - 5, box.y1 - 5])             # the top right corner of the picture
    limits = viewer.ax.get_xlim(), viewer.ax.get_ylim()
    targets = []
    for _ in range(60):
        mouse(viewer, "motion_notify_event", edge)
        targets.append(viewer.live.hand.target.copy())
        frames(viewer, clock, 2)
    assert (viewer.ax.get_xlim(), viewer.ax.get_ylim()) == limits
    np.testing.assert_array_equal(targets[-1], targets[0])
    assert viewer.live.blow_up is None
    mouse(viewer, "button_release_event", edge)


def test_a_click_away_from_every_point_takes_none():
    viewer, clock = open_viewer(paper())
    corner = viewer.ax.bbox
    mouse(viewer, "button_press_event", (corner.x1 - 3, corner.y1 - 3))
    assert viewer.live.hand.point is None


def test_a_right_click_pins_a_point_and_another_unpins_it():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 60)
    where = on_screen(viewer, (4, 4))
    click(viewer, where, button=3)
    assert (4, 4) in viewer.live.scene.fixed
    held = viewer.live.state.x[4, 4].copy()
    frames(viewer, clock, 60)
    np.testing.assert_array_equal(viewer.live.state.x[4, 4], held)
    click(viewer, on_screen(viewer, (4, 4)), button=3)
    assert (4, 4) not in viewer.live.scene.fixed


def slider_press(viewer: Viewer, name: str, value: float) -> None:
    """Press the mouse on a slider where it means ``value`` (log sliders: log10 of it)."""
    widget = viewer.sliders[name]
    slider = getattr(widget, "slider", widget)
    position = np.log10(value) if slider is not widget else value
    box = slider.ax.bbox
    fraction = (position - slider.valmin) / (slider.valmax - slider.valmin)
    click(viewer, (box.x0 + fraction * box.width, (box.y0 + box.y1) / 2))


def test_the_km_slider_changes_the_period_as_sqrt_m_over_k():
    """One free point on one spring, stretched by the hand and let go: its period is
    2 pi sqrt(m / km); the km slider, moved with the mouse, changes it as that predicts."""
    viewer, clock = open_viewer(one_spring_scene())
    live = viewer.live
    stretch_and_let_go(live)
    before = period_along_x(live)
    slider_press(viewer, "km", 4.0)
    frames(viewer, clock, 1)                             # the change applies at the next frame
    km = live.scene.km
    assert km == pytest.approx(4.0, rel=0.03)            # a pixel of the slider's track
    after = period_along_x(live)
    assert before == pytest.approx(2 * np.pi, rel=2e-3)
    assert after == pytest.approx(2 * np.pi / np.sqrt(km), rel=2e-3)
    assert before / after == pytest.approx(np.sqrt(km / 1.0), rel=3e-3)


def test_space_pauses_the_right_arrow_steps_one_dt_and_r_resets():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 30)
    key(viewer, " ")
    assert not viewer.playing
    t = viewer.live.state.t
    frames(viewer, clock, 10)
    assert viewer.live.state.t == t
    key(viewer, "right")
    assert viewer.live.state.t == pytest.approx(t + viewer.live.scene.dt)
    key(viewer, "r")
    assert viewer.live.state.t == 0.0 and viewer.playing


def test_the_buttons_play_step_and_reset():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 10)
    click(viewer, centre_of(viewer.buttons["pause"].ax))
    assert not viewer.playing and viewer.buttons["pause"].label.get_text() == "play"
    t = viewer.live.state.t
    click(viewer, centre_of(viewer.buttons["step"].ax))
    assert viewer.live.state.t == pytest.approx(t + viewer.live.scene.dt)
    click(viewer, centre_of(viewer.buttons["reset"].ax))
    assert viewer.live.state.t == 0.0 and viewer.playing


def test_the_simulation_keeps_its_dt_and_keeps_up_with_the_speed_asked():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 120)                           # two seconds of frames
    assert viewer.live.state.t == pytest.approx(2.0, abs=viewer.live.scene.dt)
    viewer.speed_slider.set(0.25)
    frames(viewer, clock, 120)
    assert viewer.live.state.t == pytest.approx(2.5, abs=viewer.live.scene.dt)
    assert viewer.achieved_speed() == pytest.approx(0.25, rel=0.05)


def test_when_it_cannot_keep_up_it_says_so():
    """Each read of the clock costs 10 ms: the steps of a frame do not fit in its budget."""
    viewer, clock = open_viewer(sim2d.load_scene("hanging-cloth"), cost=0.01)
    frames(viewer, clock, 60)
    assert viewer.achieved_speed() < 0.5
    key(viewer, " ")
    key(viewer, " ")                                     # a pause and play again: the words drawn now
    achieved = viewer.achieved_speed()
    assert f"{achieved:.2g}× real time" in viewer.status.get_text() and viewer.status.get_color() == "#c0392b"
    assert f"cannot keep up: {achieved:.2g}× real time" in viewer.warning_text.get_text()


def test_an_unstable_dt_warns_and_a_blow_up_pauses_with_the_guards_message():
    viewer, clock = open_viewer(paper().replace(km=50.0))
    slider_press(viewer, "dt", 0.2)
    frames(viewer, clock, 12)
    assert "stable limit" in viewer.warning_text.get_text()
    frames(viewer, clock, 600)
    assert viewer.live.blow_up is not None and not viewer.playing
    frames(viewer, clock, 12)
    assert "blew up" in viewer.warning_text.get_text() and "reset" in viewer.warning_text.get_text()
    key(viewer, "r")
    assert viewer.live.blow_up is None and viewer.live.scene.dt == 0.01


def test_choosing_an_integrator_applies_it_to_the_running_state():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 30)
    x, t = viewer.live.state.x.copy(), viewer.live.state.t
    radio = viewer.integrators
    label = next(text for text in radio.labels if text.get_text() == "rk4")
    box = label.get_window_extent(viewer.figure.canvas.get_renderer())
    click(viewer, ((box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2))
    assert radio.value_selected == "rk4"
    clock.now += 1 / 60
    viewer._apply_pending()
    assert viewer.live.scene.integrator == "rk4"
    np.testing.assert_array_equal(viewer.live.state.x, x)
    frames(viewer, clock, 10)
    assert viewer.live.state.t > t


def test_the_ledger_on_screen_balances():
    viewer, clock = open_viewer(paper().replace(damping=0.05))
    frames(viewer, clock, 60)
    mouse(viewer, "button_press_event", on_screen(viewer, (4, 4)))
    mouse(viewer, "motion_notify_event", on_screen(viewer, (4, 4)) + [40.0, 0.0])
    frames(viewer, clock, 60)
    ledger = viewer.energy_ledger()
    stored = sum(ledger[k] for k in ("kinetic", "gravitational", "elastic", "curvature", "bodies"))
    works = sum(ledger[k] for k in ("damping", "wind", "mouse", "contact", "sliders"))
    assert stored == pytest.approx(viewer.live.ledger.start + works + ledger["left over"], abs=1e-12)
    assert ledger["damping"] < 0 and ledger["mouse"] != 0
    key(viewer, " ")                                     # paused, the ledger holds still
    frames(viewer, clock, 12)                            # and is drawn again within a dozen frames
    shown = {name: float(text.get_text()) for name, text in zip(viewer.ledger_names, viewer.ledger_numbers)}
    for name, value in shown.items():
        assert value == pytest.approx(viewer.energy_ledger()[name], rel=0.01, abs=1e-9), name


def test_what_is_blitted_is_what_a_full_draw_shows():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 30)
    key(viewer, " ")
    frames(viewer, clock, 24)                            # every part redrawn since the pause
    blitted = np.asarray(viewer.figure.canvas.buffer_rgba()).copy()
    viewer.figure.canvas.draw()
    np.testing.assert_array_equal(np.asarray(viewer.figure.canvas.buffer_rgba()), blitted)


def test_springs_are_coloured_by_strain_on_a_scale_centred_on_rest_length():
    viewer, clock = open_viewer(paper())
    frames(viewer, clock, 120)
    edges = viewer.colorbar.norm.boundaries
    np.testing.assert_allclose(edges, -edges[::-1], atol=1e-15)           # symmetric about 0
    strains = viewer.live.strains()
    surface = viewer.live.surface
    family = next(f for f, (fam, present) in enumerate(zip(surface.families, surface.spring_present))
                  if not fam.is_diagonal and present.any())
    strain = strains[family][surface.spring_present[family]][0]
    band = int(np.clip(np.digitize(strain, edges[1:-1]), 0, len(edges) - 2))
    drawn = viewer.drawing.springs[0][band].get_xydata()
    assert len(drawn) and np.isfinite(drawn).any()                       # that spring's band is drawn


def test_a_3d_drag_moves_a_point_in_the_plane_facing_the_camera_and_the_view_still_turns():
    viewer, clock = open_viewer(sim3d.load_scene("paper-5x5-3d"))
    frames(viewer, clock, 30)
    ax = viewer.ax
    view = (ax.elev, ax.azim, ax.roll)
    corner = ax.bbox
    empty = np.array([corner.x0 + 10, corner.y0 + 10])
    mouse(viewer, "button_press_event", empty)
    mouse(viewer, "motion_notify_event", empty + [40.0, 0.0])
    mouse(viewer, "button_release_event", empty + [40.0, 0.0])
    assert (ax.elev, ax.azim, ax.roll) != view           # the mouse turns the view
    viewer.draw()
    view = (ax.elev, ax.azim, ax.roll)
    start = np.round(on_screen(viewer, (4, 4)))          # events are in whole pixels
    before = viewer.live.state.x[4, 4].copy()
    mouse(viewer, "button_press_event", start)
    assert viewer.live.hand.point == (4, 4)
    mouse(viewer, "motion_notify_event", start + [30.0, 20.0])
    target = viewer.live.hand.target
    assert (ax.elev, ax.azim, ax.roll) == view           # dragging a point does not turn the view
    assert np.linalg.norm(target - before) > 0.1
    assert viewer.drawing.depth(target) == pytest.approx(viewer.drawing.depth(before), abs=1e-9)   # as far away
    np.testing.assert_allclose(viewer.drawing.screen(target[None])[0], start + [30.0, 20.0], atol=0.5)
    frames(viewer, clock, 120)
    assert np.linalg.norm(viewer.live.state.x[4, 4] - target) < 0.02 * viewer.live.scene.spacing
    mouse(viewer, "button_release_event", start + [30.0, 20.0])
    mouse(viewer, "button_press_event", empty)
    mouse(viewer, "motion_notify_event", empty + [40.0, 0.0])
    assert (ax.elev, ax.azim, ax.roll) != view           # and after it, the view turns again


def test_after_its_frames_it_writes_the_screenshot_and_says_what_it_did(tmp_path):
    shot = tmp_path / "window.png"
    viewer, clock = open_viewer(paper(), frames=20, screenshot=shot)
    closed = []
    viewer.on_close = lambda: closed.append(True)
    frames(viewer, clock, 20)
    assert closed and viewer.closed
    image = iio.imread(shot)
    assert image.shape[:2] == (750, 1300)
    match = SUMMARY.match(viewer.summary())
    assert match and int(match[1]) == 20
    assert float(match[5]) == pytest.approx(1.0, rel=0.1)
    assert not list(tmp_path.glob(".*"))                 # nothing half-written beside it


# -- the command line ------------------------------------------------------------------------------

def test_view_without_a_display_says_so_in_one_line_and_suggests_a_gif():
    result = sim2d_command("view", "paper-5x5", env=no_display_env())
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and "no display" in lines[0] and "sim2d run paper-5x5 --gif paper-5x5.gif" in lines[0]


def test_with_a_display_but_neither_qt_nor_tk_it_names_the_missing_toolkit_and_how_to_install_it(xvfb):
    hide_tk = ("import sys; sys.modules['tkinter'] = sys.modules['PySide6'] = None; "
               "sys.argv = ['sim2d', 'view', 'paper-5x5']; "
               "from sim2d.__main__ import main; sys.exit(main())")
    env = {**no_display_env(), "DISPLAY": xvfb}
    result = subprocess.run([sys.executable, "-P", "-c", hide_tk], capture_output=True, text=True, env=env, timeout=120)
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and "tkinter is not installed" in lines[0] and "apt install python3-tk" in lines[0], lines


@pytest.mark.parametrize("args, problem", [
    (["--frames", "0"], "--frames 0: must be at least 1"),
    (["--screenshot", "shot.jpg"], "must end in .png"),
    (["--screenshot", "no/such/folder/shot.png"], "does not exist"),
    (["--set", "km=-1"], "'km'"),
])
def test_view_refuses_bad_options_in_one_line(args, problem):
    result = sim2d_command("view", "paper-5x5", *args, env=no_display_env())
    assert result.returncode == 2 and problem in result.stderr and len(result.stderr.splitlines()) == 1


def test_view_is_in_the_help():
    result = sim2d_command("view", "--help")
    assert result.returncode == 0 and "--frames" in result.stdout and "--screenshot" in result.stdout


# -- a real window -------------------------------------------------------------------------------------

def test_a_real_window_opens_plays_and_shows_itself(xvfb, tmp_path):
    shot = tmp_path / "window.png"
    env = {**no_display_env(), "DISPLAY": xvfb, "MPLBACKEND": "TkAgg"}
    result = sim2d_command("view", "paper-5x5", "--frames", "60", "--screenshot", str(shot), env=env)
    assert result.returncode == 0, result.stderr
    match = SUMMARY.match(result.stdout.strip())
    assert match, result.stdout
    frames_drawn, fps, simulated = int(match[1]), float(match[3]), float(match[4])
    assert frames_drawn == 60 and simulated > 0.3 and fps > 0
    image = iio.imread(shot)[..., :3].astype(int)
    assert image.shape[0] > 500 and image.shape[1] > 900       # the window, not a thumbnail
    # in the picture of the net: the pinned corner (a near-black triangle) and springs in the
    # colours of strain; beside it, the ledger's bars
    surface = image[int(0.15 * image.shape[0]):int(0.65 * image.shape[0]), int(0.05 * image.shape[1]):int(0.57 * image.shape[1])]
    pin = np.all(surface < 0x20, axis=2).sum()
    stretched = np.all(np.abs(surface - [0xb2, 0x18, 0x2b]) < 40, axis=2).sum()     # the map's red end
    at_rest = np.all(np.abs(surface - [0x8c, 0x8c, 0x8c]) < 12, axis=2).sum()       # its grey middle
    gravity_bar = np.all(np.abs(image - [0x2c, 0xa0, 0x2c]) < 30, axis=2).sum()
    assert pin > 20 and stretched + at_rest > 200 and gravity_bar > 20, (pin, stretched, at_rest, gravity_bar)


def test_a_3d_blow_up_leaves_the_window_whole_and_reset_brings_back_its_view():
    """A flag at ten times its dt reaches 1e200 m in a few steps, between two of the guard's
    checks: the window must stop it before drawing it, and keep its picture sane."""
    viewer, clock = open_viewer(sim3d.load_scene("flag"))
    limits = viewer.ax.get_xlim(), viewer.ax.get_ylim(), viewer.ax.get_zlim()
    slider_press(viewer, "dt", 0.005)
    frames(viewer, clock, 120)
    assert viewer.live.blow_up is not None and not viewer.playing
    assert all(np.all(np.isfinite(lim)) and np.ptp(lim) < 100 for lim in
               (viewer.ax.get_xlim(), viewer.ax.get_ylim(), viewer.ax.get_zlim()))
    viewer.figure.canvas.draw()                          # a full draw works
    key(viewer, "r")
    assert (viewer.ax.get_xlim(), viewer.ax.get_ylim(), viewer.ax.get_zlim()) == limits
    frames(viewer, clock, 5)
    assert viewer.live.blow_up is None and viewer.live.state.t > 0


def test_a_right_click_while_dragging_neither_pins_nor_lets_go_and_reset_gives_the_view_back():
    viewer, clock = open_viewer(sim3d.load_scene("paper-5x5-3d"))
    frames(viewer, clock, 10)
    start = np.round(on_screen(viewer, (4, 4)))
    mouse(viewer, "button_press_event", start)
    click(viewer, start, button=3)
    assert viewer.live.hand.point == (4, 4) and (4, 4) not in viewer.live.scene.fixed
    key(viewer, "r")                                     # reset in the middle of a drag
    mouse(viewer, "button_release_event", start)
    assert viewer.live.hand.point is None and viewer.ax._rotate_btn == [1]


def test_the_view_follows_a_large_surface_that_falls_out_of_it():
    """A grid of more points than the window draws (MOST_POINTS_DRAWN): the view still holds them all."""
    scene = sim2d.load_scene("hanging-cloth").replace(fixed=[])
    viewer, clock = open_viewer(scene)
    assert viewer.live.surface.present.sum() > MOST_POINTS_DRAWN
    frames(viewer, clock, 60)
    low, high = viewer.drawing.limits
    x = viewer.live.state.x[viewer.live.surface.present]
    assert x[:, 1].min() < viewer._opening_limits[0][1]          # it fell out of the opening view...
    assert (x >= low).all() and (x <= high).all()                 # ... and the view followed it


@pytest.mark.parametrize("closing", ["q", "ctrl+w"])
def test_the_screenshot_is_written_however_the_window_is_closed(xvfb, tmp_path, closing):
    """--screenshot says "on closing": closed by matplotlib's own keys, not after its frames."""
    from xinput import XInput, wait_for_window
    shot = tmp_path / "window.png"
    env = {**no_display_env(), "DISPLAY": xvfb, "MPLBACKEND": "TkAgg"}
    process = subprocess.Popen([sys.executable, "-P", "-m", "sim2d", "view", "paper-5x5", "--screenshot", str(shot)],
                               env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    user = XInput(xvfb)
    try:
        wait_for_window(xvfb, process)
        user.move(300, 300)
        if closing == "q":
            user.press("q")
        else:
            user.key("Control_L", True)
            user.press("w")
            user.key("Control_L", False)
        stdout, stderr = process.communicate(timeout=30)
    finally:
        user.close()
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, stderr
    assert SUMMARY.match(stdout.strip().splitlines()[-1]), stdout
    image = iio.imread(shot)[..., :3].astype(int)
    assert image.shape[0] > 500 and image.shape[1] > 900
    surface = image[int(0.15 * image.shape[0]):int(0.65 * image.shape[0]), int(0.05 * image.shape[1]):int(0.57 * image.shape[1])]
    assert np.all(surface < 0x20, axis=2).sum() > 20, "the net's pinned corner is in the picture"
