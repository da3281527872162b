"""The live window: a run that plays in real time, that the mouse pulls and the sliders change.

The window owns nothing physical: it shows a :class:`~sim3d.apps.live.LiveRun` and passes the
user's actions on to it (a slider builds a new model and keeps the state; reset makes a new
state). It is built on matplotlib's own interactive backends and widgets, so it opens wherever
matplotlib can open a window (and in a notebook with an interactive backend). Each frame:

- the simulation keeps its fixed ``dt`` and takes as many steps as the requested speed needs
  for the time since the last frame, within a budget that keeps the window responsive; when
  the steps do not fit in it, the achieved speed is shown ("0.4x real time");
- the artists are updated in place (``set_data``, bar widths, texts), never made anew, and
  blitted: the surface every frame, the words and the ledger a few times a second.

The surface is drawn by its front end's drawing module (``Live`` in :mod:`sim2d.render2d` and
:mod:`sim3d.render3d`): springs coloured by strain on a diverging map centred on the rest length.
"""

import os
import textwrap
import time

import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.transforms import Bbox
from matplotlib.widgets import Button, RadioButtons, Slider

from ..core.atomic import atomic_path
from ..core.errors import one_line
from ..core.keys import INTEGRATOR_NAMES
from ..core.simulate import with_world
from ..core.trajectory import Trajectory
from .display import NoDisplayError
from .live import LiveRun
from .live_picture import (
    MOST_POINTS_DRAWN,
    MOST_SHEAR_DRAWN,
    STRAIN_BANDS,
    STRAIN_COLOURS,
    LedgerLines,
    StrainScale,
    gravity_direction,
    slider_ranges,
    spring_segments,
)
from .playback import FRAME_SECONDS, Playback

__all__ = ["FRAME_SECONDS", "NoDisplayError", "Viewer", "button_row", "new_window", "open_window", "save_screenshot"]

#: Frames between redraws of the words, and of the ledger (text is slow to draw: 2-3 ms a line).
TEXT_EVERY = 12
#: How far (in pixels) from a point a click still takes it.
PICK_PIXELS = 20
STRAIN_MAP = ListedColormap(STRAIN_COLOURS, "strain")


class Viewer:
    """A live window on ``live`` (a :class:`LiveRun`), drawn into ``figure``.

    frames: close after that many frames (None: when the user closes it); screenshot: a PNG
    file that gets the window as last drawn; clock: the wall clock [s] (tests pass their own).
    """

    def __init__(self, live: LiveRun, figure, *, frames: int | None = None, screenshot=None,
                 clock=time.perf_counter):
        self.live, self.figure, self.max_frames, self.screenshot = live, figure, frames, screenshot
        self._canvas = figure.canvas
        self.clock = clock
        #: called when the window is done (after ``frames``): the caller closes its window
        self.on_close = None
        self.closed = False
        self.playback = Playback(live, clock)
        self._dragging = False                   # the left button holds a point
        self._background = None              # part -> (its box, its still picture), after a full draw
        self._layout()
        # what moves, by the part of the window it is in: the surface every frame; the words
        # and the ledger a few times a second, for text is slow to draw
        # (its artists, its axes or figure box, every how many frames, at which frame of those)
        self._parts = {"surface": (self.drawing.artists, self.ax, 1, 0),
                       "words": ([self.title, self.status, self.warning_text], (0.0, 0.86, 0.72, 1.0), TEXT_EVERY, 0),
                       "ledger": (list(self.bars) + self.ledger_numbers + [self.balance], (0.75, 0.38, 1.0, 0.935),
                                  TEXT_EVERY, TEXT_EVERY // 2),
                       "colour bar": ([self.colorbar.ax], self.colorbar.ax, TEXT_EVERY, TEXT_EVERY // 4)}
        for artists, *_ in self._parts.values():
            for artist in artists:
                artist.set_animated(True)
        self._connect()
        self.draw()

    # -- the loop -------------------------------------------------------------------------------

    def frame(self) -> None:
        """One frame: apply the sliders' changes, simulate the time since the last frame, draw."""
        if self.figure.canvas is not self._canvas:      # its window was closed (the program goes on)
            self._closed(None)
            return
        playback = self.playback
        was_playing = playback.playing
        started = playback.advance()
        if was_playing and not playback.playing:
            self._show_playing(False)                    # a blow-up paused it: say so on the button
        self.draw()
        self.timer.interval = playback.wait_ms(started)
        if self.max_frames is not None and playback.frames >= self.max_frames:
            self.close()

    @property
    def playing(self) -> bool:
        return self.playback.playing

    @property
    def speed(self) -> float:
        return self.playback.speed

    @property
    def frames(self) -> int:
        return self.playback.frames

    def achieved_speed(self) -> float | None:
        """Simulated seconds per wall second over the last second or so of play (None before)."""
        return self.playback.achieved_speed()

    def fps(self) -> float:
        return self.playback.fps()

    def summary(self) -> str:
        """``N frames in S s (F fps), simulated T s (R× real time)``."""
        return self.playback.summary()

    def close(self) -> None:
        """Write the screenshot (if asked for) and close the window."""
        if self.screenshot is not None:
            self.save_screenshot(self.screenshot)
            self.screenshot = None
        self.timer.stop()
        self.closed = True
        if self.on_close is not None:
            self.on_close()

    def save_screenshot(self, path) -> None:
        """The window's pixels as last drawn, as a PNG (written atomically)."""
        self.draw(everything=True)              # the words and the ledger as of now
        save_screenshot(self.figure, path)

    # -- drawing ----------------------------------------------------------------------------------

    def _layout(self) -> None:
        live, fig = self.live, self.figure
        state = live.state
        scene = with_world(live.scene, state.world) if state.world is not None else live.scene   # a user's shapes too
        drawing = scene.front_end.drawing()
        self.ax = fig.add_axes((0.05, 0.35, 0.52, 0.5), projection=drawing.PROJECTION)
        self.strain_scale = StrainScale()
        colours = STRAIN_MAP
        self._strain_colours = ScalarMappable(BoundaryNorm(self.strain_scale.edges(), STRAIN_BANDS), colours)
        start = Trajectory(scene, np.zeros(1), state.x[None].copy(), state.v[None].copy(),
                           poses=state.world.poses()[None] if state.world is not None else None)
        low, high = drawing.limits(start)
        middle, half = (low + high) / 2, (high - low) / 2
        self._opening_limits = (middle - 1.15 * half, middle + 1.15 * half)
        self.drawing = drawing.Live(self.ax, scene, self._opening_limits,
                                    state.world.poses() if state.world is not None else None,
                                    [colours(k) for k in range(STRAIN_BANDS)])
        bar = fig.add_axes((0.575, 0.38, 0.012, 0.5))
        self.colorbar = fig.colorbar(self._strain_colours, cax=bar, extend="both")
        self._show_strain_range()
        self.colorbar.set_label("strain (l − L0) / L0 of each spring: blue shorter, red longer", fontsize="small")
        self.title = fig.text(0.05, 0.965, "", fontsize="large", weight="bold", parse_math=False)
        self.status = fig.text(0.05, 0.935, "", fontsize="medium", family="monospace")
        self.warning_text = fig.text(0.05, 0.925, "", color="#c0392b", fontsize="medium", va="top", parse_math=False)
        self.ledger_ax = fig.add_axes((0.76, 0.45, 0.15, 0.48))
        self._ledger_layout()
        self._widgets()

    def _ledger_layout(self) -> None:
        ax = self.ledger_ax
        self.lines = LedgerLines(self.live)
        self.ledger_names = self.lines.names
        n = len(self.ledger_names)
        self.bars = ax.barh(range(n), np.zeros(n), color=self.lines.colours)
        ax.set_yticks(range(n), self.lines.labels, fontsize="small")
        ax.invert_yaxis()
        ax.axvline(0.0, color="#333333", lw=0.8)
        ax.set_xlim(-1.05, 1.05)            # bars are fractions of the ledger's span: no axis to redraw
        ax.set_xticks([])
        ax.set_title("energy ledger [J]: stored, and work done since the start", fontsize="small")
        self.ledger_numbers = [ax.text(1.03, k, "", va="center", fontsize="small", family="monospace",
                                      transform=ax.get_yaxis_transform()) for k in range(n)]
        self.balance = ax.text(0.0, -0.12, "", transform=ax.transAxes, fontsize="small", family="monospace")

    def energy_ledger(self) -> dict[str, float]:
        """The ledger as drawn [J]: each energy stored now, each work done since the start, and
        what is left over (stored now = stored at the start + the works + what is left over)."""
        return self.lines.values()

    def draw(self, everything: bool = False) -> None:
        """Update the artists for the state now and draw them: the surface, and the words and
        the ledger when due (or with ``everything``). A state that blew up draws quietly."""
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            self._draw(everything)

    def _draw(self, everything: bool) -> None:
        live = self.live
        surface, state = live.surface, live.state
        strains, springs_present = live.strains(), live.springs_present()
        if self.strain_scale.fit(strains, springs_present):
            self._show_strain_range()
        springs = _spring_bands(surface, springs_present, state.x, strains, self.strain_scale.edges(),
                                shear=surface.present.sum() <= MOST_SHEAR_DRAWN)
        free = state.x[surface.free] if surface.present.sum() <= MOST_POINTS_DRAWN else np.zeros((0, surface.dim))
        pins = state.x[surface.fixed & surface.present]
        held = state.x[live.hand.point] if live.hand.point is not None else None
        poses = state.world.poses() if state.world is not None else None
        grow = live.hand.point is None and live.blow_up is None    # a pixel keeps its meaning under the hand
        # the view holds every point, drawn or not (a large grid's points are not drawn)
        regrown = self.drawing.show(springs, free, pins, held, poses,
                                    hold=state.x[surface.present] if grow else None)
        canvas = self.figure.canvas
        full = regrown or self._background is None
        due = [name for name, (_, _, every, offset) in self._parts.items()
               if full or everything or self.frames % every == offset]
        if "ledger" in due:
            self._draw_ledger()
        if "words" in due:
            self._draw_text()
        if full:
            canvas.draw_idle()              # the axes changed: all of it, then _on_draw
            return
        for name in due:                    # blitting: the still picture, then what moves
            artists = self._parts[name][0]
            box, still = self._background[name]
            canvas.restore_region(still)
            self._draw_artists(artists)
            canvas.blit(box)

    def _box(self, where):
        """The window's pixels of an axes with its labels, or of a (left, bottom, right, top)
        box of the figure."""
        if isinstance(where, tuple):
            return Bbox.from_extents(*where).transformed(self.figure.transFigure)
        return Bbox.union([where.bbox.padded(8), where.get_tightbbox(self.figure.canvas.get_renderer()).padded(2)])

    def _show_strain_range(self) -> None:
        """The colour bar for the range of strain now: bands, and ticks at round numbers."""
        self._strain_colours.norm = BoundaryNorm(self.strain_scale.edges(), STRAIN_BANDS)
        self.colorbar.update_normal(self._strain_colours)
        ticks = self.strain_scale.ticks()
        self.colorbar.set_ticks([t for t, _ in ticks], labels=[label for _, label in ticks])

    def _on_draw(self, _event) -> None:
        """After a full draw (the first, a slider, a rotation, a resize): keep the still picture
        and draw what moves over it."""
        canvas = self.figure.canvas
        boxes = {name: self._box(where) for name, (_, where, *_) in self._parts.items()}
        self._background = {name: (box, canvas.copy_from_bbox(box)) for name, box in boxes.items()}
        for artists, *_ in self._parts.values():
            self._draw_artists(artists)

    def _draw_artists(self, artists) -> None:
        for artist in artists:
            if hasattr(artist, "do_3d_projection"):
                artist.do_3d_projection()
            self.figure.draw_artist(artist)

    def _draw_ledger(self) -> None:
        """Update the ledger's bars (as fractions of its span, which widens as needed) and numbers."""
        values, bars, balance = self.lines.read()
        for bar, text, value, width in zip(self.bars, self.ledger_numbers, values, bars):
            bar.set_width(width)
            text.set_text(f"{value:+.3g}")
        self.balance.set_text(balance)

    def _draw_text(self) -> None:
        title, status, warning = self.playback.words()
        self.title.set_text(title)
        self.status.set_text(status)
        self.status.set_color("#c0392b" if self.playback.behind() else "#222222")
        self.warning_text.set_text(_wrapped(warning, 95))

    # -- widgets and events --------------------------------------------------------------------------

    def _widgets(self) -> None:
        fig, scene = self.figure, self.live.scene
        self.buttons = button_row(fig, {"pause": self.toggle_play, "step": self.step_once, "reset": self.reset},
                                  (0.05, 0.235), (0.075, 0.045), 0.085)
        self.speed_slider = _LogSlider(fig.add_axes((0.36, 0.245, 0.2, 0.03)), "speed", 1 / 16, 4.0, 1.0,
                                       self._set_speed, unit="×")
        self._gravity_direction = gravity_direction(scene)
        self.sliders = {}
        ranges = slider_ranges(self.live)
        for n, r in enumerate(ranges[:4]):                  # km, kc, damping, dt: decades
            ax = fig.add_axes((0.12 + (n % 2) * 0.32, 0.15 - (n // 2) * 0.06, 0.2, 0.03))
            self.sliders[r.key] = _LogSlider(ax, r.label, r.low, r.high, r.value,
                                             lambda v, key=r.key: self.playback.ask(**{key: v}), off=r.off)
        gravity = ranges[4]
        ax = fig.add_axes((0.12, 0.03, 0.2, 0.03))
        self.sliders["gravity"] = Slider(ax, gravity.label, gravity.low, gravity.high, valinit=gravity.value)
        self.sliders["gravity"].on_changed(
            lambda g: self.playback.ask(gravity=[float(a) for a in g * self._gravity_direction]))
        self.integrators = RadioButtons(fig.add_axes((0.76, 0.02, 0.2, 0.3)), INTEGRATOR_NAMES,
                                        active=INTEGRATOR_NAMES.index(scene.integrator))
        self.integrators.on_clicked(lambda name: self.playback.ask(integrator=name))
        fig.text(0.76, 0.33, "integrator", fontsize="small")
        fig.text(0.6, 0.245, "drag a point: pull it · right-click: pin/unpin\n"
                 "space: play/pause · → step · r reset", fontsize="x-small", va="center")

    def _connect(self) -> None:
        canvas = self.figure.canvas
        canvas.mpl_connect("button_press_event", self._press)
        canvas.mpl_connect("motion_notify_event", self._drag)
        canvas.mpl_connect("button_release_event", self._release)
        canvas.mpl_connect("key_press_event", self._key)
        canvas.mpl_connect("draw_event", self._on_draw)
        canvas.mpl_connect("close_event", self._closed)
        self.timer = canvas.new_timer(interval=int(1000 * FRAME_SECONDS))
        self.timer.add_callback(self.frame)

    def _closed(self, _event) -> None:
        """The window was closed by its own button or key: no frame comes after (the program
        may go on, with other windows: the modeller's). matplotlib says so with a close event
        for the button; for its key q, the figure is given a canvas without a window. The
        screenshot asked for is written all the same, from the figure as last laid out."""
        self.timer.stop()
        self.closed = True
        if self.screenshot is not None:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            FigureCanvasAgg(self.figure)        # the window's canvas is gone: draw off-screen
            self.save_screenshot(self.screenshot)
            self.screenshot = None

    def toggle_play(self) -> None:
        if self.live.blow_up is not None:
            return
        self._show_playing(not self.playing)

    def step_once(self) -> None:
        """Pause, then take one step of dt."""
        self.playback.step_once()
        self._show_playing(False)
        self.draw(everything=True)

    def reset(self) -> None:
        """The scene as opened: a new state; the sliders back to where they started."""
        for slider in self.sliders.values():
            slider.reset()
        self.integrators.set_active(INTEGRATOR_NAMES.index(self.live.opened.integrator))
        self.playback.forget_asked()
        self._release_hold()
        self.live.reset()
        self.strain_scale.reset()
        self._show_strain_range()
        self.drawing.fit(self._opening_limits)
        self._show_playing(True)
        self.draw(everything=True)

    def _show_playing(self, playing: bool) -> None:
        """Play or pause, and say so on the button (which is in the still picture: all is redrawn)."""
        self.playback.playing = playing
        self.buttons["pause"].label.set_text("pause" if playing else "play")
        self._draw_text()
        self.figure.canvas.draw_idle()

    def _set_speed(self, speed: float) -> None:
        self.playback.speed = speed

    def _apply_pending(self) -> None:
        self.playback.apply_asked()

    def _pick(self, event) -> tuple[int, int] | None:
        """The present point nearest the mouse, if within :data:`PICK_PIXELS`."""
        surface = self.live.surface
        where = np.argwhere(surface.present)
        screen = self.drawing.screen(self.live.state.x[surface.present])
        distance = np.hypot(screen[:, 0] - event.x, screen[:, 1] - event.y)
        nearest = int(np.argmin(distance))
        return tuple(int(k) for k in where[nearest]) if distance[nearest] <= PICK_PIXELS else None

    def _press(self, event) -> None:
        toolbar = getattr(self.figure.canvas, "toolbar", None)
        if event.inaxes is not self.ax or (toolbar is not None and toolbar.mode):   # zooming or panning
            return
        point = self._pick(event)
        if point is None:
            return
        if event.button == 3 and not self._dragging:
            self.live.toggle_pin(point)
        elif event.button == 1:
            if hasattr(self.ax, "disable_mouse_rotation"):     # 3D: the mouse drags the point, not the view
                self.ax.disable_mouse_rotation()
            self._dragging = True
            self.live.grab(point, self.drawing.cursor(event, self.live.state.x[point]))
        self.draw()

    def _drag(self, event) -> None:
        live = self.live
        if live.hand.point is None or event.x is None:
            return
        live.move(self.drawing.cursor(event, live.state.x[live.hand.point]))

    def _release(self, event) -> None:
        if event.button == 1 and self._dragging:
            self._release_hold()
            self.draw()

    def _release_hold(self) -> None:
        """Let go of the point held, if any, and give the mouse back to the 3D view."""
        if self._dragging:
            self._dragging = False
            self.live.release()
            if hasattr(self.ax, "mouse_init"):
                self.ax.mouse_init()

    def _key(self, event) -> None:
        actions = {" ": self.toggle_play, "right": self.step_once, ".": self.step_once, "r": self.reset,
                   "+": lambda: self.speed_slider.set(self.speed * 2),
                   "-": lambda: self.speed_slider.set(self.speed / 2)}
        if event.key in actions:
            actions[event.key]()


def button_row(fig, actions: dict, corner: tuple[float, float], size: tuple[float, float], step: float) -> dict:
    """A row of buttons, one per ``actions`` item (its label: what it calls), from ``corner``
    (figure fractions), each ``size``, ``step`` apart; returns them by label."""
    buttons = {}
    for n, (name, action) in enumerate(actions.items()):
        button = Button(fig.add_axes((corner[0] + n * step, corner[1], *size)), name)
        button.on_clicked(lambda _event, action=action: action())
        buttons[name] = button
    return buttons


class _LogSlider:
    """A slider over a quantity that spans decades (its track is log10 of the value); with
    ``off``, its leftmost notch means 0 (a force turned off)."""

    def __init__(self, ax, label: str, low: float, high: float, value: float, changed, *, off=False, unit=""):
        self.low, self.off, self.unit, self.changed = low, off, unit, changed
        start = np.log10(low) - (0.3 if off else 0.0)
        position = np.log10(value) if value > 0 else start
        self.slider = Slider(ax, label, start, np.log10(high), valinit=float(np.clip(position, start, np.log10(high))))
        self.slider.on_changed(self._moved)
        self._show(self.value)

    @property
    def value(self) -> float:
        position = self.slider.val
        return 0.0 if self.off and position < np.log10(self.low) else float(10 ** position)

    def set(self, value: float) -> None:
        self.slider.set_val(float(np.clip(np.log10(value), self.slider.valmin, self.slider.valmax)))

    def reset(self) -> None:
        self.slider.reset()

    def _moved(self, _position) -> None:
        self._show(self.value)
        self.changed(self.value)

    def _show(self, value: float) -> None:
        self.slider.valtext.set_text("off" if value == 0 else f"{value:.3g}{self.unit}")


def _spring_bands(surface, springs_present, x: np.ndarray, strains: list[np.ndarray], edges: np.ndarray,
                  shear: bool = True):
    """For the structural springs, then the shear springs: one polyline a band of strain, its
    springs (start, end) apart by a row of NaN, each (3 n, dim) (see
    :func:`~sim3d.apps.live_picture.spring_segments`)."""
    out = []
    for ends, band in spring_segments(surface, springs_present, x, strains, edges, shear):
        gaps = np.full((len(ends), 1, surface.dim), np.nan)
        springs = np.concatenate([ends, gaps], axis=1)
        out.append([springs[band == k].reshape(-1, surface.dim) for k in range(len(edges) - 1)])
    return out


def _wrapped(text: str, width: int) -> str:
    """``text`` broken into lines of about ``width`` characters."""
    return "\n".join(textwrap.wrap(text, width)) if text else ""


def check_display() -> None:
    """Raise :class:`NoDisplayError` where pyplot has no interactive backend to open a window with."""
    import matplotlib.pyplot as plt
    from matplotlib.backends import BackendFilter, backend_registry

    backend = plt.get_backend()
    if backend.lower() in backend_registry.list_builtin(BackendFilter.NON_INTERACTIVE):
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise NoDisplayError("no display to open a window on (DISPLAY is not set)")
        if not os.environ.get("MPLBACKEND") and not _has_tk():
            raise NoDisplayError("no window toolkit: Python's tkinter is not installed (Debian, Ubuntu: "
                                 "apt install python3-tk; or pip install PySide6 and set MPLBACKEND=QtAgg)")
        raise NoDisplayError(f"no display to open a window on (matplotlib's backend is {backend}, "
                             f"which draws only to files)")


def _has_tk() -> bool:
    """Whether Python's tkinter, matplotlib's default window toolkit, can be imported."""
    try:
        import tkinter  # noqa: F401
    except ImportError:
        return False
    return True


def new_window(figsize):
    """A figure in a window of pyplot's interactive backend. Raises :class:`NoDisplayError`."""
    import matplotlib.pyplot as plt

    check_display()
    try:
        return plt.figure(figsize=figsize)
    except Exception as error:      # a toolkit that cannot reach its display raises its own kind
        raise NoDisplayError(f"cannot open a window: {str(error).splitlines()[0] if str(error) else error!r}") from None


def save_screenshot(figure, path) -> None:
    """A window's pixels as drawn now, as a PNG (written atomically)."""
    import imageio.v3 as iio
    canvas = figure.canvas
    canvas.draw()
    pixels = np.asarray(canvas.buffer_rgba())[..., :3]
    png = iio.imwrite("<bytes>", pixels, extension=".png")
    with atomic_path(path) as tmp:
        tmp.write_bytes(png)


def open_window(live: LiveRun, *, frames: int | None = None, screenshot=None, block: bool = True) -> Viewer:
    """Open the live window on ``live`` with pyplot's interactive backend and run it until it is
    closed (or, with ``frames``, after that many frames). Raises :class:`NoDisplayError`."""
    import matplotlib.pyplot as plt

    figure = new_window(figsize=(13, 7.5))
    figure.canvas.manager.set_window_title(f"{one_line(live.scene.name)} — live")
    viewer = Viewer(live, figure, frames=frames, screenshot=screenshot)
    viewer.on_close = lambda: plt.close(figure)
    viewer.timer.start()
    plt.show(block=block)
    return viewer
