"""How long one frame of a cloth takes to draw, toolkit by toolkit: the groundwork for a live
window that keeps real time (pyqtgraph on Qt, vispy, and matplotlib as the window draws now).

A grid of N x N points and its springs (the four families, as line segments), each spring
coloured by its strain in one of 11 bands, as the live window draws them, in a 900 x 700 window;
every frame the points move and the colours change, then the frame is drawn and finished
(glFinish for OpenGL). Prints the mean and the best of three runs of 200 frames, in ms.

    pip install PySide6-Essentials pyqtgraph vispy PyOpenGL    # not the project's dependencies
    xvfb-run -s "-screen 0 1920x1080x24" python figures/toolkit_cost.py pyqtgraph 64 3

(Debian's xvfb and libgl1-mesa-dri, and for Qt's xcb plugin libxkbcommon-x11-0 and libxcb-cursor0.)
"""

import sys
import time

import numpy as np


def grid(rows, cols, dim, t):
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    x = np.zeros((rows, cols, 3))
    x[..., 0] = j / cols
    x[..., 1] = -i / rows + 0.02 * np.sin(6 * j / cols + t)
    if dim == 3:
        x[..., 2] = 0.05 * np.cos(5 * i / rows + t)
    return x


def segments(rows, cols):
    k = np.arange(rows * cols).reshape(rows, cols)
    pairs = [np.stack([k[:, :-1], k[:, 1:]], -1), np.stack([k[:-1], k[1:]], -1),
             np.stack([k[:-1, :-1], k[1:, 1:]], -1), np.stack([k[:-1, 1:], k[1:, :-1]], -1)]
    return np.concatenate([p.reshape(-1, 2) for p in pairs])


BANDS = np.array([[0.13, 0.4, 0.67, 1], [0.26, 0.58, 0.76, 1], [0.57, 0.77, 0.87, 1], [0.82, 0.9, 0.94, 1],
                  [0.6, 0.6, 0.6, 1], [0.6, 0.6, 0.6, 1], [0.6, 0.6, 0.6, 1], [0.99, 0.86, 0.78, 1],
                  [0.96, 0.65, 0.51, 1], [0.84, 0.38, 0.3, 1], [0.7, 0.09, 0.17, 1]], np.float32)


def gl_finish():
    from OpenGL import GL
    GL.glFinish()


def pyqtgraph_frames(rows, cols, dim, frames):
    import pyqtgraph as pg
    from pyqtgraph.Qt import QtWidgets
    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    pairs = segments(rows, cols)
    if dim == 2:
        w = pg.PlotWidget()
        w.resize(900, 700)
        w.show()
        curves = [w.plotItem.plot([], [], pen=pg.mkPen(tuple(int(255 * c) for c in BANDS[b][:3]), width=1),
                                  connect="pairs") for b in range(11)]
        points = w.plotItem.plot([], [], pen=None, symbol="o", symbolSize=3)
    else:
        import pyqtgraph.opengl as gl
        w = gl.GLViewWidget()
        w.resize(900, 700)
        w.show()
        x0 = grid(rows, cols, dim, 0.0).reshape(-1, 3).astype(np.float32)
        lines = gl.GLLinePlotItem(pos=x0[pairs.reshape(-1)], mode="lines", antialias=False)
        w.addItem(lines)
        dots = gl.GLScatterPlotItem(pos=x0, size=3)
        w.addItem(dots)
    app.processEvents()
    times = []
    for f in range(frames):
        start = time.perf_counter()
        x = grid(rows, cols, dim, 0.05 * f).reshape(-1, 3)
        band = (np.arange(len(pairs)) + f) % 11
        if dim == 2:
            for b, curve in enumerate(curves):
                seg = pairs[band == b].reshape(-1)
                curve.setData(x[seg, 0], x[seg, 1], connect="pairs")
            points.setData(x[:, 0], x[:, 1])
            w.repaint()
        else:
            pos = x[pairs.reshape(-1)].astype(np.float32)
            color = np.repeat(BANDS[band], 2, axis=0)
            lines.setData(pos=pos, color=color, mode="lines")
            dots.setData(pos=x.astype(np.float32))
            w.repaint()
            gl_finish()
        app.processEvents()
        times.append(time.perf_counter() - start)
    w.close()
    return times


def vispy_frames(rows, cols, dim, frames):
    from vispy import app, scene
    app.use_app("pyside6")
    canvas = scene.SceneCanvas(size=(900, 700), show=True)
    view = canvas.central_widget.add_view()
    view.camera = scene.PanZoomCamera(aspect=1) if dim == 2 else scene.TurntableCamera(fov=30)
    pairs = segments(rows, cols)
    x0 = grid(rows, cols, dim, 0.0).reshape(-1, 3)[:, :dim].astype(np.float32)
    line = scene.visuals.Line(pos=x0[pairs.reshape(-1)], connect="segments", method="gl", parent=view.scene)
    dots = scene.visuals.Markers(pos=x0, size=3, parent=view.scene)
    view.camera.set_range((0, 1), (-1, 0.1))
    canvas.app.process_events()
    times = []
    for f in range(frames):
        start = time.perf_counter()
        x = grid(rows, cols, dim, 0.05 * f).reshape(-1, 3)
        band = (np.arange(len(pairs)) + f) % 11
        pos = x[pairs.reshape(-1)][:, :dim].astype(np.float32)
        line.set_data(pos=pos, color=np.repeat(BANDS[band], 2, axis=0))
        dots.set_data(x[:, :dim].astype(np.float32), size=3, edge_width=0)
        canvas.native.repaint()
        gl_finish()
        canvas.app.process_events()
        times.append(time.perf_counter() - start)
    canvas.close()
    return times


def matplotlib_frames(rows, cols, dim, frames):
    """The live window's way: TkAgg, one LineCollection per strain band, blitted."""
    import matplotlib
    matplotlib.use("TkAgg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    pairs = segments(rows, cols)
    fig = plt.figure(figsize=(9, 7), dpi=100)
    ax = fig.add_subplot(projection="3d" if dim == 3 else None)
    if dim == 3:
        from mpl_toolkits.mplot3d.art3d import Line3DCollection as Collection
    else:
        Collection = LineCollection
    bands = [Collection([], colors=[BANDS[b]], linewidths=0.8, animated=True) for b in range(11)]
    for c in bands:
        ax.add_collection(c)
    ax.set_xlim(0, 1)
    ax.set_ylim(-1, 0.1)
    if dim == 3:
        ax.set_zlim(-0.1, 0.1)
    plt.show(block=False)
    fig.canvas.draw()
    fig.canvas.flush_events()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    times = []
    for f in range(frames):
        start = time.perf_counter()
        x = grid(rows, cols, dim, 0.05 * f).reshape(-1, 3)[:, :dim]
        band = (np.arange(len(pairs)) + f) % 11
        for b, c in enumerate(bands):
            c.set_segments(x[pairs[band == b]])
        if dim == 3:                    # the 3D axes project while the figure draws: no blitting
            for c in bands:
                c.set_animated(False)
            fig.canvas.draw()
        else:
            fig.canvas.restore_region(background)
            for c in bands:
                ax.draw_artist(c)
            fig.canvas.blit(fig.bbox)
        fig.canvas.flush_events()
        times.append(time.perf_counter() - start)
    plt.close(fig)
    return times


def floor_frames(rows, cols, dim, frames):
    """The floor: an OpenGL window of the same size that draws nothing but its clear colour."""
    from vispy import app, gloo
    app.use_app("pyside6")
    canvas = _FLOOR.get("canvas")
    if canvas is None:                  # one window for all the runs (closing a bare one crashed)
        canvas = _FLOOR["canvas"] = app.Canvas(size=(900, 700), show=True)

        @canvas.connect
        def on_draw(event):
            gloo.clear(color=(1, 1, 1, 1))

    app.process_events()
    times = []
    for _ in range(frames):
        start = time.perf_counter()
        canvas.native.repaint()
        gl_finish()
        app.process_events()
        times.append(time.perf_counter() - start)
    return times


_FLOOR = {}

TOOLKITS = {"pyqtgraph": pyqtgraph_frames, "vispy": vispy_frames, "matplotlib": matplotlib_frames,
            "floor": floor_frames}

if __name__ == "__main__":
    if len(sys.argv) != 4 or sys.argv[1] not in TOOLKITS or sys.argv[3] not in ("2", "3"):
        sys.exit(f"usage: toolkit_cost.py {{{','.join(TOOLKITS)}}} N {{2,3}}")
    toolkit, n, dim = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    run = TOOLKITS[toolkit]
    try:
        import importlib
        importlib.import_module("vispy" if toolkit == "floor" else toolkit)
        if toolkit != "matplotlib":
            importlib.import_module("OpenGL")
    except ImportError as error:
        sys.exit(f"toolkit_cost.py: {error.name} is not installed (pip install PySide6-Essentials pyqtgraph vispy "
                 f"PyOpenGL)")
    run(n, n, dim, 20)                                      # warm up
    means = [1000 * np.mean(run(n, n, dim, 200)[10:]) for _ in range(3)]
    print(f"{toolkit:10s} {n:3d}x{n:<3d} {dim}D  mean {np.mean(means):6.2f} ms  best {min(means):6.2f} ms a frame")
