"""The live window as the README shows it: the paper's net, one point dragged by the mouse and
one pinned, drawn off-screen (no display needed) by the same code as ``sim2d view``.

The mouse is played through matplotlib's own event API, as a user's hand would: a press on
the bottom-right point, a drag to the right, a release, then a right-click that pins the
middle point. The clock is the window's frames (60 a second), so that the picture is the same
on every machine. Writes ``live-window.png`` next to this script, whatever the current folder.

Run:  python figures/live_window.py        (about 5 s)
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from matplotlib.backend_bases import MouseEvent
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import sim2d
from sim3d.apps.live import LiveRun
from sim3d.apps.viewer import FRAME_SECONDS, Viewer

HERE = Path(__file__).resolve().parent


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
    figure = Figure(figsize=(13, 7.5), dpi=100)
    FigureCanvasAgg(figure)
    clock = FrameClock()
    viewer = Viewer(LiveRun(sim2d.load_scene("paper-5x5")), figure, clock=clock)

    def play(frames: int) -> None:
        for _ in range(frames):
            clock.now += FRAME_SECONDS
            viewer.frame()

    def mouse(kind: str, xy, button: int = 1) -> None:
        figure.canvas.callbacks.process(kind, MouseEvent(kind, figure.canvas, *np.round(xy), button=button))

    play(240)                                         # four seconds of swinging
    start = viewer.drawing.screen(viewer.live.state.x[4, 4][None])[0]
    mouse("button_press_event", start)
    for k in range(1, 31):                            # half a second's drag, 90 px to the right, 30 up
        mouse("motion_notify_event", start + np.array([3.0, 1.0]) * k)
        play(1)
    play(30)
    mouse("button_release_event", start + [90.0, 30.0])
    play(20)
    middle = viewer.drawing.screen(viewer.live.state.x[2, 2][None])[0]
    mouse("button_press_event", middle, button=3)     # pin the middle point where it is
    mouse("button_release_event", middle, button=3)
    play(48)
    viewer.save_screenshot(args.out)
    print(f"wrote {args.out} (t = {viewer.live.state.t:.2f} s; {viewer.summary()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
