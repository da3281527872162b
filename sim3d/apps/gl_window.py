"""The live window on Qt, the surface drawn with OpenGL: a run that plays in real time, that
the mouse pulls and the controls change, laid out to be read from the back of a classroom.

The window owns nothing physical: it shows a :class:`~sim3d.apps.live.LiveRun`, its frames
timed by a :class:`~sim3d.apps.playback.Playback` (the same clock as matplotlib's window,
:mod:`sim3d.apps.viewer`), and passes the user's actions on. Qt's own widgets make the
controls; :class:`~sim3d.apps.gl_view.SurfaceView` draws the surface.

Layout: the words across the top (the scene, the status line, a warning in red), the surface
in the middle with the strain's colour bar and the energy ledger to its right, the controls in
a strip along the bottom. Everything is sized from one font, :data:`FONT_PIXELS` times the
window's scale (by default the window's height over 768, at least 1; the window fills the
screen unless given a size): the whole window fits a 1024 x 768 screen at 14 px text and
grows with the screen.
"""

import time

import numpy as np
from pyqtgraph.Qt import QtCore, QtGui, QtWidgets

from ..core.atomic import atomic_path
from ..core.errors import one_line
from ..core.keys import INTEGRATOR_NAMES
from .display import qt_application
from .gl_view import SurfaceView
from .live import LiveRun
from .live_picture import STRAIN_COLOURS, LedgerLines, StrainScale, gravity_direction, slider_ranges
from .playback import Playback

__all__ = ["FONT_PIXELS", "LiveWindow", "open_window", "window_scale"]

#: The text's height at scale 1 [px]: readable at 1280 x 720 on a projector.
FONT_PIXELS = 14
#: The window size that scale 1 is made for [px]; a larger window scales everything up.
BASE_WIDTH, BASE_HEIGHT = 1024, 768
#: Frames between redraws of the words, and of the ledger.
TEXT_EVERY, LEDGER_EVERY = 10, 5
RED = "#c0392b"


class LiveWindow(QtWidgets.QMainWindow):
    """The live window on ``live``. frames: close after that many frames (None: when the user
    closes it); screenshot: a PNG file that gets the window as last drawn, however it closes;
    scale: the size of everything (text :data:`FONT_PIXELS` × scale px high); size: the
    window's (width, height) [px] (None: most of the screen)."""

    def __init__(self, live: LiveRun, *, frames: int | None = None, screenshot=None, scale: float = 1.0,
                 size: tuple[int, int] | None = None, clock=time.perf_counter):
        super().__init__()
        self.live, self.max_frames, self.screenshot, self.scale = live, frames, screenshot, scale
        self.clock = clock
        self.playback = Playback(live, clock)
        self.strain_scale = StrainScale()
        self.closed = False
        #: called when the window has closed
        self.on_close = None
        self.setWindowTitle(f"{one_line(live.scene.name)} — live")
        font = self.font()
        font.setPixelSize(round(FONT_PIXELS * scale))
        self.setFont(font)
        self._build()
        if size is not None:
            self.resize(*size)
        self.timer = QtCore.QTimer(self)
        self.timer.setSingleShot(True)
        self.timer.setTimerType(QtCore.Qt.TimerType.PreciseTimer)     # 60 frames a second, not 58
        self.timer.timeout.connect(self.frame)
        self.draw(everything=True)

    # -- the loop -------------------------------------------------------------------------------

    def start(self) -> None:
        self.timer.start(1)

    def frame(self) -> None:
        """One frame: apply the controls' changes, simulate the time since the last frame, draw."""
        if self.closed:
            return
        playback = self.playback
        was_playing = playback.playing
        started = playback.advance()
        if was_playing and not playback.playing:
            self._show_playing(False)                    # a blow-up paused it: say so on the button
        else:
            self.draw()
        if self.max_frames is not None and playback.frames >= self.max_frames:
            self.close()
            return
        self.timer.start(playback.wait_ms(started))

    def draw(self, everything: bool = False) -> None:
        """The surface every frame (sent to the GPU now, shown by the view when Qt's event loop
        next runs); the words and the ledger a few times a second, or with ``everything``."""
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            live = self.live
            strains = live.strains()
            if self.strain_scale.fit(strains, live.springs_present()):
                self.strain_bar.show_range(self.strain_scale)
            self.view.show_state(strains, self.strain_scale.edges())
            self.view.update()
            frames = self.playback.frames
            if everything or frames % TEXT_EVERY == 0:
                self._show_words()
            if everything or frames % LEDGER_EVERY == 0:
                self.ledger.show(*self.lines.read())

    def summary(self) -> str:
        """``N frames in S s (F fps), simulated T s (R× real time)``."""
        return self.playback.summary()

    def achieved_speed(self) -> float | None:
        return self.playback.achieved_speed()

    # -- layout ---------------------------------------------------------------------------------

    def _build(self) -> None:
        live, em = self.live, self.fontMetrics().height()
        self.view = SurfaceView(live, scale=self.scale, actions=self)
        self.view_box = QtWidgets.QWidget.createWindowContainer(self.view)
        self.view_box.setMinimumSize(200, 150)
        self.view_box.setFocusPolicy(QtCore.Qt.FocusPolicy.NoFocus)
        self.title = QtWidgets.QLabel()
        bold = self.title.font()
        bold.setBold(True)
        bold.setPixelSize(round(1.2 * FONT_PIXELS * self.scale))
        self.title.setFont(bold)
        self.status = QtWidgets.QLabel()
        mono = QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.SystemFont.FixedFont)
        mono.setPixelSize(round(FONT_PIXELS * self.scale))
        self.status.setFont(mono)
        self.warning = QtWidgets.QLabel()
        self.warning.setWordWrap(True)
        self.warning.setStyleSheet(f"color: {RED}")
        self.warning.setMinimumHeight(2 * em)
        words = QtWidgets.QVBoxLayout()
        for label in (self.title, self.status, self.warning):
            label.setTextInteractionFlags(QtCore.Qt.TextInteractionFlag.NoTextInteraction)
            words.addWidget(label)
        words.setSpacing(round(0.15 * em))

        self.strain_bar = StrainBar(em)
        self.strain_bar.show_range(self.strain_scale)
        self.lines = LedgerLines(live)
        self.ledger = LedgerView(self.lines.labels, self.lines.colours, em)
        side = QtWidgets.QVBoxLayout()
        side.addWidget(self.strain_bar)
        side.addSpacing(round(0.5 * em))
        side.addWidget(self.ledger)
        side.addStretch(1)
        side_panel = QtWidgets.QWidget()
        side_panel.setLayout(side)
        side_panel.setFixedWidth(round(19 * em))

        middle = QtWidgets.QHBoxLayout()
        middle.addWidget(self.view_box, 1)
        middle.addWidget(side_panel)

        whole = QtWidgets.QVBoxLayout()
        whole.addLayout(words)
        whole.addLayout(middle, 1)
        whole.addLayout(self._controls())
        margin = round(0.5 * em)
        whole.setContentsMargins(margin, margin, margin, margin)
        centre = QtWidgets.QWidget()
        centre.setLayout(whole)
        self.setCentralWidget(centre)

    def _controls(self):
        """The strip of controls: play, step, reset, speed, the integrator; the sliders."""
        live, scene = self.live, self.live.scene
        grid = QtWidgets.QGridLayout()
        buttons = QtWidgets.QHBoxLayout()
        self.buttons = {}
        for name, action in (("pause", self.toggle_play), ("step", self.step_once), ("reset", self.reset)):
            button = QtWidgets.QPushButton(name)
            button.setFocusPolicy(QtCore.Qt.FocusPolicy.NoFocus)
            button.clicked.connect(action)
            buttons.addWidget(button)
            self.buttons[name] = button
        grid.addLayout(buttons, 0, 0, 1, 3)
        self.sliders = {"speed": Slider("speed", 1 / 16, 4.0, 1.0, self._set_speed, unit="×")}
        direction = gravity_direction(scene)
        for r in slider_ranges(live):
            self.sliders[r.key] = Slider(r.label, r.low, r.high, r.value, self._asker(r.key, direction), off=r.off,
                                         log=r.log)
        self.integrators = QtWidgets.QComboBox()
        self.integrators.addItems(INTEGRATOR_NAMES)
        self.integrators.setCurrentText(scene.integrator)
        self.integrators.setFocusPolicy(QtCore.Qt.FocusPolicy.NoFocus)
        self.integrators.currentTextChanged.connect(lambda name: self.playback.ask(integrator=name))
        places = {"speed": (0, 1), "km": (1, 0), "kc": (1, 1), "damping": (1, 2), "dt": (2, 0), "gravity": (2, 1)}
        for key, (row, column) in places.items():
            self.sliders[key].place(grid, row, column, self.fontMetrics().height())
        integrator = QtWidgets.QHBoxLayout()
        integrator.addWidget(QtWidgets.QLabel("integrator"))
        integrator.addWidget(self.integrators, 1)
        grid.addLayout(integrator, 0, 6, 1, 3)
        help_text = QtWidgets.QLabel("drag a point: pull it · right-click: pin/unpin\n"
                                     "space: play/pause · → step · r reset · +/− speed · q close")
        grid.addWidget(help_text, 2, 6, 1, 3)
        for column in (1, 4, 7):
            grid.setColumnStretch(column, 1)
        grid.setHorizontalSpacing(round(0.5 * self.fontMetrics().height()))
        return grid

    def _asker(self, key: str, direction: np.ndarray):
        """What the slider of scene value ``key`` calls with its value: the change asked of the
        next frame (gravity's magnitude along ``direction``)."""
        if key == "gravity":
            return lambda g: self.playback.ask(gravity=[float(a) for a in g * direction])
        return lambda value: self.playback.ask(**{key: value})

    def keyPressEvent(self, event):     # noqa: N802 (Qt's name): the window's keys (and the view's)
        self.key(event)

    def key(self, event) -> None:
        """space: play or pause; → or .: one step; r: reset; + and −: the speed; q, ctrl+w: close."""
        keys, control = QtCore.Qt.Key, event.modifiers() & QtCore.Qt.KeyboardModifier.ControlModifier
        speed = self.sliders["speed"]
        actions = {keys.Key_Space: self.toggle_play, keys.Key_Right: self.step_once, keys.Key_Period: self.step_once,
                   keys.Key_R: self.reset, keys.Key_Plus: lambda: speed.set(self.playback.speed * 2),
                   keys.Key_Equal: lambda: speed.set(self.playback.speed * 2),
                   keys.Key_Minus: lambda: speed.set(self.playback.speed / 2), keys.Key_Q: self.close}
        if control and event.key() == keys.Key_W:
            self.close()
        elif not control and event.key() in actions:
            actions[event.key()]()
        else:
            event.ignore()

    def _show_words(self) -> None:
        title, status, warning = self.playback.words()
        self.title.setText(title)
        self.status.setText(status)
        self.status.setStyleSheet(f"color: {RED}" if self.playback.behind() else "")
        self.warning.setText(warning)

    # -- actions ----------------------------------------------------------------------------------

    def toggle_play(self) -> None:
        if self.live.blow_up is None:
            self._show_playing(not self.playback.playing)

    def step_once(self) -> None:
        """Pause, then take one step of dt."""
        self.playback.step_once()
        self._show_playing(False)

    def reset(self) -> None:
        """The scene as opened: a new state; the controls back to where they started."""
        for slider in self.sliders.values():
            if slider is not self.sliders["speed"]:
                slider.reset()
        self.integrators.blockSignals(True)
        self.integrators.setCurrentText(self.live.opened.integrator)
        self.integrators.blockSignals(False)
        self.playback.forget_asked()
        self.live.reset()
        self.lines = LedgerLines(self.live)
        self.strain_scale.reset()
        self.strain_bar.show_range(self.strain_scale)
        self.view.reframe()
        self._show_playing(True)

    def _show_playing(self, playing: bool) -> None:
        self.playback.playing = playing
        self.buttons["pause"].setText("pause" if playing else "play")
        self.draw(everything=True)

    def _set_speed(self, speed: float) -> None:
        self.playback.speed = speed

    # the view's mouse (see SurfaceView)
    def press(self, point, button: int, where) -> None:
        if button == 3:
            self.playback.apply_asked()
            self.live.toggle_pin(point)
        else:
            self.live.grab(point, where)
        self.draw(everything=True)

    def drag(self, where) -> None:
        self.live.move(where)

    def release(self) -> None:
        self.live.release()

    # -- closing ----------------------------------------------------------------------------------

    def save_screenshot(self, path) -> None:
        """The window's pixels as drawn now, as a PNG (written atomically)."""
        self.draw(everything=True)
        image = self.grab().toImage()           # the widgets; the view is a window of its own:
        painter = QtGui.QPainter(image)         # its picture goes where it is shown
        painter.drawImage(self.view_box.mapTo(self, QtCore.QPoint(0, 0)), self.view.grabFramebuffer())
        painter.end()
        with atomic_path(path) as tmp:
            if not image.save(str(tmp), "PNG"):
                raise OSError(f"cannot write {path}")

    def closeEvent(self, event):        # noqa: N802 (Qt's name): the window closes, however asked
        if not self.closed:
            self.timer.stop()
            if self.screenshot is not None:
                self.save_screenshot(self.screenshot)
                self.screenshot = None
            self.closed = True
            if self.on_close is not None:
                self.on_close()
        super().closeEvent(event)


class Slider:
    """A labelled slider with its value shown beside it: over a quantity that spans decades
    (``log``: its track is log10 of the value) or evenly; with ``off``, its leftmost notch
    means 0 (a force turned off)."""

    STEPS = 400

    def __init__(self, label: str, low: float, high: float, value: float, changed, *, off=False, log=True, unit=""):
        self.low, self.off, self.log, self.unit, self.changed = low, off, log, unit, changed
        if log:
            self.start, self.end = np.log10(low) - (0.3 if off else 0.0), np.log10(high)
        else:
            self.start, self.end = low, high
        self.label, self.number = QtWidgets.QLabel(label), QtWidgets.QLabel()
        self.slider = QtWidgets.QSlider(QtCore.Qt.Orientation.Horizontal)
        self.slider.setRange(0, self.STEPS)
        self.slider.setFocusPolicy(QtCore.Qt.FocusPolicy.NoFocus)
        self._initial = self._notch(value)
        self.slider.setValue(self._initial)
        self.slider.valueChanged.connect(self._moved)
        self._show()

    def place(self, grid, row: int, column: int, em: int) -> None:
        """In a grid of controls: label, slider, value, three columns a control (em: the
        window's line height [px])."""
        grid.addWidget(self.label, row, 3 * column)
        grid.addWidget(self.slider, row, 3 * column + 1)
        grid.addWidget(self.number, row, 3 * column + 2)
        self.number.setMinimumWidth(round(3.6 * em))

    def _notch(self, value: float) -> int:
        position = (np.log10(value) if value > 0 else self.start) if self.log else value
        return int(round((np.clip(position, self.start, self.end) - self.start) / (self.end - self.start) * self.STEPS))

    @property
    def value(self) -> float:
        position = self.start + self.slider.value() / self.STEPS * (self.end - self.start)
        if not self.log:
            return float(position)
        return 0.0 if self.off and position < np.log10(self.low) else float(10 ** position)

    def set(self, value: float) -> None:
        self.slider.setValue(self._notch(value))

    def reset(self) -> None:
        self.slider.blockSignals(True)
        self.slider.setValue(self._initial)
        self.slider.blockSignals(False)
        self._show()

    def _moved(self, _notch) -> None:
        self._show()
        self.changed(self.value)

    def _show(self) -> None:
        value = self.value
        self.number.setText("off" if self.off and value == 0 else f"{value:.3g}{self.unit}")


class StrainBar(QtWidgets.QWidget):
    """The strain's colour bar: the bands, ticks at round numbers, what the colours mean."""

    def __init__(self, em: int):
        """em: the window's line height [px] (a widget has the window's font only once placed)."""
        super().__init__()
        self.ticks = []
        self.setFixedHeight(round(4.6 * em))

    def show_range(self, scale: StrainScale) -> None:
        self.ticks = scale.ticks()
        self.update()

    def paintEvent(self, _event):       # noqa: N802 (Qt's name)
        painter = QtGui.QPainter(self)
        metrics = painter.fontMetrics()
        em, width = metrics.height(), self.width()
        painter.drawText(0, metrics.ascent(), "strain (l − L0)/L0 of each spring:")
        painter.drawText(0, em + metrics.ascent(), "blue shorter, red longer")
        top, height, left, right = round(2.2 * em), round(0.9 * em), round(0.3 * em), width - round(0.3 * em)
        band = (right - left) / len(STRAIN_COLOURS)
        for k, colour in enumerate(STRAIN_COLOURS):
            painter.fillRect(QtCore.QRectF(left + k * band, top, band + 0.5, height),
                             QtGui.QColor.fromRgbF(*colour))
        r = self.ticks[-1][0] if self.ticks else 1.0
        for value, label in self.ticks:
            x = left + (value + r) / (2 * r) * (right - left)
            painter.drawLine(QtCore.QPointF(x, top + height), QtCore.QPointF(x, top + height + 0.25 * em))
            text = metrics.horizontalAdvance(label)
            painter.drawText(QtCore.QPointF(min(max(x - text / 2, 0), width - text), top + height + 0.3 * em
                                            + metrics.ascent()), label)
        painter.end()


class LedgerView(QtWidgets.QWidget):
    """The energy ledger: a line for each energy stored and each work done since the start, a
    bar for its value (a fraction of the span), the number, and the balance under them."""

    def __init__(self, labels: list[str], colours: list[str], em: int):
        """em: the window's line height [px] (a widget has the window's font only once placed)."""
        super().__init__()
        self.labels, self.colours = labels, [QtGui.QColor(c) for c in colours]
        self.values, self.bars, self.balance = [0.0] * len(labels), [0.0] * len(labels), ""
        self.setMinimumHeight(round((len(labels) + 4.6) * 1.15 * em))     # the title, the lines, the balance

    def show(self, values, bars, balance: str) -> None:
        self.values, self.bars, self.balance = values, bars, balance
        self.update()

    def paintEvent(self, _event):       # noqa: N802 (Qt's name)
        painter = QtGui.QPainter(self)
        metrics = painter.fontMetrics()
        em, width = metrics.height(), self.width()
        row = 1.15 * em
        painter.drawText(0, metrics.ascent(), "energy ledger [J]: stored, and")
        painter.drawText(0, round(row) + metrics.ascent(), "work done since the start")
        label_width = max(metrics.horizontalAdvance(label) for label in self.labels) + round(0.4 * em)
        number_width = metrics.horizontalAdvance("+0.000e+00")
        bar_left, bar_right = label_width, width - number_width - round(0.3 * em)
        zero = (bar_left + bar_right) / 2
        top = 2.4 * row
        for k, (label, colour, value, bar) in enumerate(zip(self.labels, self.colours, self.values, self.bars)):
            y = top + k * row
            painter.setPen(self.palette().color(QtGui.QPalette.ColorRole.WindowText))
            painter.drawText(QtCore.QPointF(0, y + metrics.ascent()), label)
            painter.drawText(QtCore.QPointF(width - number_width, y + metrics.ascent()), f"{value:+.3g}")
            length = float(np.clip(bar, -1, 1)) * (bar_right - bar_left) / 2
            painter.fillRect(QtCore.QRectF(min(zero, zero + length), y + 0.15 * em, abs(length), 0.75 * em), colour)
        painter.setPen(QtGui.QColor("#333333"))
        painter.drawLine(QtCore.QPointF(zero, top), QtCore.QPointF(zero, top + len(self.labels) * row))
        painter.setPen(self.palette().color(QtGui.QPalette.ColorRole.WindowText))
        painter.drawText(QtCore.QRectF(0, top + len(self.labels) * row + 0.2 * em, width, 2.2 * em),
                         QtCore.Qt.TextFlag.TextWordWrap, self.balance)
        painter.end()


def window_scale(size: tuple[int, int], scale: float | None) -> float:
    """The scale asked for, or the window's: its height over :data:`BASE_HEIGHT` (and its
    width over :data:`BASE_WIDTH`), 1 to 2."""
    if scale is not None:
        return scale
    return float(np.clip(min(size[1] / BASE_HEIGHT, size[0] / BASE_WIDTH), 1.0, 2.0))


def open_window(live: LiveRun, *, frames: int | None = None, screenshot=None, block: bool = True,
                scale: float | None = None, size: tuple[int, int] | None = None) -> LiveWindow:
    """Open the live window on ``live`` and run it until it is closed (or, with ``frames``,
    after that many frames); ``block=False`` returns at once, the window left to the caller's
    Qt event loop. Raises :class:`~sim3d.apps.display.NoDisplayError`."""
    app = qt_application()
    if size is None:                    # the screen, less room for the desktop's own bars
        screen = app.primaryScreen().availableGeometry()
        size = (screen.width(), screen.height())
    scale = window_scale(size, scale)
    window = LiveWindow(live, frames=frames, screenshot=screenshot, scale=scale, size=size)
    window.show()
    window.activateWindow()             # the keys come to it (with no window manager too: Xvfb)
    window.raise_()
    window.start()
    if block:
        window.on_close = app.quit
        app.exec()
    return window
