"""The live window as the README shows it: the paper's net, one point dragged by the mouse and
one pinned, in the same window as ``sim2d view`` (Qt, the surface drawn with OpenGL).

The mouse is played through Qt's own events on the surface's view, as a user's hand would: a
press on the bottom-right point, a drag up and to the right, a release, then a right-click that
pins the middle point. The clock is the window's frames (60 a second), so that the picture is
the same on every machine. The window is 1280 x 720, a classroom projector's size. Without a
display, it opens on a virtual one (Xvfb, which must be installed). Writes ``live-window.png``
next to this script, whatever the current folder.

Run:  python figures/live_window.py        (about 5 s)
"""

import argparse
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import sim2d
from sim3d.apps.live import LiveRun

HERE = Path(__file__).resolve().parent
SIZE = (1280, 720)


class FrameClock:
    """Wall time that moves by one frame when told, and not while the steps run."""

    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "live-window.png", help="the PNG to write")
    args = parser.parse_args(argv)
    if not os.environ.get("DISPLAY"):
        if shutil.which("Xvfb") is None:
            sys.exit("live_window.py: no display, and no Xvfb to make one (apt install xvfb)")
        # it stops itself when this process, its last client, lets go of it (after Qt has)
        subprocess.Popen(["Xvfb", ":98", "-screen", "0", f"{SIZE[0]}x{SIZE[1]}x24", "-nolisten", "tcp", "-terminate"],
                         stderr=subprocess.DEVNULL)
        os.environ["DISPLAY"] = ":98"
        time.sleep(1.0)
    return _draw(args.out)


def _draw(out: Path) -> int:
    from pyqtgraph.Qt import QtCore, QtGui, QtWidgets

    from sim3d.apps.display import qt_application
    from sim3d.apps.gl_window import LiveWindow
    from sim3d.apps.playback import FRAME_SECONDS

    app = qt_application()
    clock = FrameClock()
    window = LiveWindow(LiveRun(sim2d.load_scene("paper-5x5")), scale=1.0, size=SIZE, clock=clock)
    window.show()
    app.processEvents()
    view = window.view

    def play(frames: int) -> None:
        for _ in range(frames):
            clock.now += FRAME_SECONDS
            window.frame()
            app.processEvents()

    def mouse(kind, xy, button=QtCore.Qt.MouseButton.LeftButton) -> None:
        where = QtCore.QPointF(*np.round(xy))
        held = button if kind != QtCore.QEvent.Type.MouseButtonRelease else QtCore.Qt.MouseButton.NoButton
        QtWidgets.QApplication.sendEvent(view, QtGui.QMouseEvent(kind, where, where, button, held,
                                                                 QtCore.Qt.KeyboardModifier.NoModifier))

    play(240)                                         # four seconds of swinging
    start = view.screen(window.live.state.x[4, 4][None])[0]
    mouse(QtCore.QEvent.Type.MouseButtonPress, start)
    for k in range(1, 31):                            # half a second's drag, 90 px to the right, 30 up
        mouse(QtCore.QEvent.Type.MouseMove, start + np.array([3.0, -1.0]) * k)
        play(1)
    play(30)
    mouse(QtCore.QEvent.Type.MouseButtonRelease, start + [90.0, -30.0])
    play(20)
    middle = view.screen(window.live.state.x[2, 2][None])[0]
    mouse(QtCore.QEvent.Type.MouseButtonPress, middle, QtCore.Qt.MouseButton.RightButton)   # pin it where it is
    mouse(QtCore.QEvent.Type.MouseButtonRelease, middle, QtCore.Qt.MouseButton.RightButton)
    play(48)
    window.save_screenshot(out)
    print(f"wrote {out} (t = {window.live.state.t:.2f} s; {window.summary()})")
    window.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
