"""The live window's picture of the surface, drawn with OpenGL (pyqtgraph's GL view).

Springs are line segments coloured per vertex by their band of strain, points and pins are
dots, solids are flat opaque polygons and rigid bodies are redrawn at their poses: each
frame sends the GPU one array of segments and one of colours, so that a 64 x 64 cloth draws in
a few milliseconds even on Mesa's software renderer.

- 2D: an orthographic view of the plane, x to the right and y up; the wheel zooms.
- 3D: a perspective view with the world's y axis up; the mouse turns the view away from the
  points, the wheel zooms.

Both hold a box of the world that stays still while the surface moves inside it (so that the
motion is seen), grows at once when the surface leaves it and shrinks back slowly when the
surface keeps to a small part of it.

A left press near a point takes it (dragged in the plane through it that faces the camera), a
right press pins or unpins it: the view passes them on to its ``actions``.
"""

import importlib

import numpy as np
import pyqtgraph.opengl as gl
from OpenGL import GL
from pyqtgraph.opengl.GLViewWidget import GLViewMixin
from pyqtgraph.Qt import QT_LIB, QtCore, QtGui

from .live_picture import MOST_POINTS_DRAWN, MOST_SHEAR_DRAWN, STRAIN_COLOURS, spring_segments
from .render import grown_limits

QtOpenGL = importlib.import_module(f"{QT_LIB}.QtOpenGL")     # the Qt binding that pyqtgraph chose

__all__ = ["SurfaceView"]

#: How far (in pixels) from a point a press still takes it.
PICK_PIXELS = 20
#: The 3D camera's field of view across [degrees], and how far back it stands: this many times
#: what holds the box's bounding sphere (less than 1: a box's corners are seldom all in sight).
FIELD_OF_VIEW, ROOM = 40.0, 0.85
#: The view's box shrinks back when the surface keeps within this share of its size, by this
#: share of the way each frame.
SHRINK_BELOW, FOLLOW = 0.4, 0.05
BACKGROUND = (255, 255, 255, 255)
POINTS, PINS, HELD = (0.27, 0.27, 0.27, 1.0), (0.07, 0.07, 0.07, 1.0), (0.85, 0.2, 0.6, 1.0)
SOLID, SOLID_EDGE = (0.78, 0.78, 0.78, 1.0), (0.33, 0.33, 0.33, 1.0)
#: Where the solids' light comes from, in OpenGL's coordinates (z up): above, a little aside.
LIGHT = np.array([0.3, -0.4, 0.87]) / np.linalg.norm([0.3, -0.4, 0.87])
#: A plane's drawing: no depth test (all lie at z = 0), what comes later drawn over.
FLAT = {GL.GL_DEPTH_TEST: False, GL.GL_BLEND: True, GL.GL_CULL_FACE: False,
        "glBlendFunc": (GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)}
#: The bands' colours with their alpha, as OpenGL takes them.
BAND_RGBA = np.column_stack([STRAIN_COLOURS, np.ones(len(STRAIN_COLOURS))]).astype(np.float32)


def _hex(colour: str, alpha: float = 1.0) -> tuple:
    return tuple(int(colour[k:k + 2], 16) / 255 for k in (1, 3, 5)) + (alpha,)


class SurfaceView(GLViewMixin, QtOpenGL.QOpenGLWindow):
    """An OpenGL view of a :class:`~sim3d.apps.live.LiveRun` ``live``; ``scale``: the window's
    scale (lines and dots are that much thicker); ``actions``: told of the mouse's presses on
    points (``press(point, button, where)``, ``drag(where)``, ``release()``) and of the keys
    pressed in the view (``key(event)``).

    A window of its own (set in the live window by ``QWidget.createWindowContainer``) rather
    than pyqtgraph's widget: it shows its frames itself, where a widget's are composed into the
    whole window's picture, which costs a software renderer about 5 ms more a frame."""

    def __init__(self, live, *, scale: float = 1.0, actions=None):
        super().__init__()
        self.live, self.actions, self.scale = live, actions, scale
        self.setBackgroundColor(BACKGROUND)
        self.dim = live.surface.dim
        self._holding = False
        self._zoom = 1.0                          # the wheel's, over the fitted view
        self._box = None                          # the box of the world in view (low, high) [m]
        self._make_items()
        self.frame_surface(self._limits_now(), at_once=True)

    # -- coordinates ---------------------------------------------------------------------------

    def to_gl(self, x: np.ndarray) -> np.ndarray:
        """World positions (n, dim) [m] as OpenGL's (n, 3): 2D in the plane z = 0; 3D with y up."""
        x = np.asarray(x, float)
        if self.dim == 2:
            return np.column_stack([x[:, 0], x[:, 1], np.zeros(len(x))]).astype(np.float32)
        return np.column_stack([x[:, 0], -x[:, 2], x[:, 1]]).astype(np.float32)

    def from_gl(self, g: np.ndarray) -> np.ndarray:
        g = np.asarray(g, float)
        return g[:2].copy() if self.dim == 2 else np.array([g[0], g[2], -g[1]])

    def deviceWidth(self):          # noqa: N802 (pyqtgraph's name): a window's pixel ratio, not a widget's
        return int(self.width() * self.devicePixelRatio())

    def deviceHeight(self):         # noqa: N802 (pyqtgraph's name)
        return int(self.height() * self.devicePixelRatio())

    def projectionMatrix(self, region=None, viewport=None):     # noqa: N802 (pyqtgraph's name)
        """2D: orthographic, ``_half`` metres from the middle to the top edge. 3D: pyqtgraph's."""
        if viewport is None:
            viewport = region = (0, 0, self.deviceWidth(), self.deviceHeight())
        if self.dim == 3:
            return super().projectionMatrix(region, viewport)
        x0, y0, w, h = viewport
        half_h = self._half
        half_w = half_h * w / max(h, 1)
        left = half_w * ((region[0] - x0) * (2.0 / w) - 1)
        right = half_w * ((region[0] + region[2] - x0) * (2.0 / w) - 1)
        bottom = half_h * ((region[1] - y0) * (2.0 / h) - 1)
        top = half_h * ((region[1] + region[3] - y0) * (2.0 / h) - 1)
        distance = self.opts["distance"]
        m = QtGui.QMatrix4x4()
        m.ortho(left, right, bottom, top, 0.001 * distance, 1000 * distance)
        return m

    def _camera(self) -> np.ndarray:
        """World-to-clip matrix (4, 4) of OpenGL's coordinates, as the camera is now."""
        m = self.projectionMatrix() * self.viewMatrix()
        return np.array(m.data(), float).reshape(4, 4).T

    def screen(self, x: np.ndarray) -> np.ndarray:
        """Where the points ``x`` (n, dim) [m] are in the view, in its pixels from the top left."""
        g = np.column_stack([self.to_gl(x), np.ones(len(x))])
        clip = g @ self._camera().T
        ndc = clip[:, :3] / clip[:, 3:4]
        return np.column_stack([(ndc[:, 0] + 1) / 2 * self.width(), (1 - ndc[:, 1]) / 2 * self.height()])

    def cursor(self, where, anchor: np.ndarray) -> np.ndarray:
        """The world point [m] under the view's pixel ``where`` (x, y), in the plane through
        ``anchor`` that faces the camera."""
        camera = self._camera()
        a = camera @ np.append(self.to_gl(anchor[None])[0], 1.0)
        depth = a[2] / a[3]
        ndc = np.array([2 * where[0] / self.width() - 1, 1 - 2 * where[1] / self.height(), depth, 1.0])
        g = np.linalg.solve(camera, ndc)
        return self.from_gl(g[:3] / g[3])

    # -- items -----------------------------------------------------------------------------------

    def _make_items(self) -> None:
        live, s = self.live, self.scale
        drawing = live.scene.front_end.drawing()
        state = live.state
        low, high = self._limits_now()
        middle, half = (low + high) / 2, (high - low) / 2
        limits = (middle - 3 * half, middle + 3 * half)
        solids = [self.to_gl(p) for p in drawing.still_polygons(live.scene, limits)]
        if solids:
            self.addItem(_filled(solids, SOLID, lit=self.dim == 3))
            if self.dim == 2:           # (a 3D solid's many small faces outlined would hide it)
                self.addItem(_outlined(solids, SOLID_EDGE, width=s))
        poses = state.world.poses() if state.world is not None else None
        self._bodies_now = drawing.body_outlines(live.scene, poses)
        self._poses = None                        # the bodies' poses as last drawn
        self._bodies = []
        for outline, spoke, colour in self._bodies_now(poses):
            g = self.to_gl(outline)
            # a segment (two corners) has no inside: its outline alone, drawn thicker
            fill = _filled([g], _hex(colour)) if len(g) >= 3 else None
            edge = _outlined([g], SOLID_EDGE, s if fill is not None else 2 * s)
            parts = [fill, edge]
            for item in parts:
                if item is not None:
                    self.addItem(item)
            if spoke is not None:
                parts.append(gl.GLLinePlotItem(pos=self.to_gl(spoke), color=SOLID_EDGE, width=s, mode="lines"))
                self.addItem(parts[-1])
            self._bodies.append(parts)
        points = live.surface.present.sum()
        self._shear = points <= MOST_SHEAR_DRAWN
        self._dots = points <= MOST_POINTS_DRAWN
        self.springs = [gl.GLLinePlotItem(pos=np.zeros((2, 3), np.float32), width=w * s, mode="lines",
                                          antialias=False, glOptions="opaque")
                        for w in (2.5 if self.dim == 2 else 2.0, 1.0)]
        for item in reversed(self.springs):        # the structural springs over the shear ones
            self.addItem(item)
        # the points, the pins and the point held as one item: each item costs a software
        # renderer about a millisecond, whatever it draws
        self.dots = gl.GLScatterPlotItem(pos=np.zeros((0, 3)), pxMode=True, glOptions="translucent")
        self.addItem(self.dots)
        if self.dim == 2:       # all in one plane: drawn in the order added (solids, bodies, springs, dots)
            for item in self.items:
                item.setGLOptions(FLAT)

    def show_state(self, strains: list[np.ndarray], strain_edges: np.ndarray) -> None:
        """Send the run's state now to the GPU: springs by strain (each family's, as
        :meth:`LiveRun.strains` gives them), points, pins, bodies; and frame the view on the
        surface (not while a point is held: a pixel keeps its meaning)."""
        live = self.live
        surface, state = live.surface, live.state
        present = live.springs_present()
        for item, (ends, band) in zip(self.springs, spring_segments(surface, present, state.x, strains,
                                                                    strain_edges, shear=self._shear)):
            if len(ends):
                item.setData(pos=self.to_gl(ends.reshape(-1, self.dim)), color=np.repeat(BAND_RGBA[band], 2, axis=0))
            item.setVisible(bool(len(ends)))
        free = state.x[surface.free] if self._dots else np.zeros((0, self.dim))
        pins = state.x[surface.fixed & surface.present]
        held = live.hand.point
        held_at = state.x[held][None] if held is not None else np.zeros((0, self.dim))
        kinds = [(free, POINTS, 6), (pins, PINS, 13), (held_at, HELD, 17)]
        where = np.concatenate([x for x, _, _ in kinds])
        self.dots.setVisible(bool(len(where)))
        if len(where):
            self.dots.setData(pos=self.to_gl(where),
                              color=np.concatenate([np.tile(c, (len(x), 1)) for x, c, _ in kinds]).astype(np.float32),
                              size=np.concatenate([np.full(len(x), size * self.scale) for x, _, size in kinds]))
        if self._bodies:
            poses = state.world.poses()
            moved = np.ones(len(poses), bool) if self._poses is None else np.any(poses != self._poses, axis=1)
            self._poses = poses.copy()
            for parts, (outline, spoke, _), changed in zip(self._bodies, self._bodies_now(poses), moved):
                if not changed:                 # a body at rest (a static one always): as drawn
                    continue
                g = self.to_gl(outline)
                if parts[0] is not None:
                    parts[0].setMeshData(vertexes=g, faces=_fan(len(g)))
                parts[1].setData(pos=_loop(g))
                if spoke is not None:
                    parts[2].setData(pos=self.to_gl(spoke))
        if held is None and live.blow_up is None:
            self.frame_surface(self._limits_now())

    def _limits_now(self):
        """The box (low, high) [m] of the surface's present points now (finite ones)."""
        x = self.live.state.x[self.live.surface.present]
        x = x[np.isfinite(x).all(axis=1)]
        if not len(x):
            x = self.live.surface.positions[self.live.surface.present]
        spacing = self.live.scene.spacing
        return x.min(axis=0) - spacing, x.max(axis=0) + spacing

    def frame_surface(self, limits, at_once: bool = False) -> None:
        """Hold the surface's box ``limits`` (low, high) in view. The view shows a box of the
        world that stays still while the surface moves inside it (so that the surface is seen
        to move), grows at once when the surface leaves it, and shrinks back slowly when the
        surface keeps to a small part of it; ``at_once``: the box fitted to it now (a reset)."""
        low, high = limits
        spacing = self.live.scene.spacing
        if at_once or self._box is None:
            middle, half = (low + high) / 2, (high - low) / 2
            self._box = (middle - 1.15 * half, middle + 1.15 * half)
        else:
            grown = grown_limits(self._box, np.array([low, high]), spacing)
            if grown is not None:
                self._box = grown
            elif np.max(high - low) < SHRINK_BELOW * np.max(self._box[1] - self._box[0]):
                middle, half = (low + high) / 2, 0.575 * (high - low)
                self._box = tuple(old + FOLLOW * (new - old) for old, new in
                                  zip(self._box, (middle - half, middle + half)))
            else:
                return
        self._show_box(at_once)

    def _show_box(self, at_once: bool = False) -> None:
        """The camera on the box: 2D, the orthographic view's middle and height; 3D, its middle,
        and far enough back to hold all of it (and, ``at_once``, the scene's view angles)."""
        if self.dim == 2:
            middle = (self._box[0] + self._box[1]) / 2
            self._fit_box()
            self.opts["center"] = QtGui.QVector3D(float(middle[0]), float(middle[1]), 0.0)
            self.setCameraPosition(distance=1.0, elevation=90, azimuth=-90)
            return
        g = self.to_gl(np.array(self._box))
        middle = g.mean(axis=0)
        radius = 0.5 * float(np.linalg.norm(g[1] - g[0]))
        self.opts["center"] = QtGui.QVector3D(*(float(c) for c in middle))
        wide = np.tan(np.radians(FIELD_OF_VIEW / 2))                  # pyqtgraph's field of view is across
        half_angle = min(np.arctan(wide), np.arctan(wide * max(self.height(), 1) / max(self.width(), 1)))
        self.opts["distance"] = ROOM * radius / np.sin(half_angle) * self._zoom
        if at_once:
            elevation, azimuth = self.live.scene.view
            self.setCameraParams(fov=FIELD_OF_VIEW, elevation=elevation, azimuth=azimuth - 90)

    def reframe(self) -> None:
        """Back to the view a scene opens with (reset)."""
        self._zoom = 1.0
        self.frame_surface(self._limits_now(), at_once=True)

    def resizeGL(self, w, h):      # noqa: N802 (Qt's name): the plane keeps its box in view
        super().resizeGL(w, h)
        if self.dim == 2 and self._box is not None:
            self._fit_box()

    def _fit_box(self) -> None:
        """The orthographic view's height for the box to show, at the view's shape and zoom."""
        blow, bhigh = self._box
        aspect = max(self.width(), 1) / max(self.height(), 1)      # (a window not shown yet: square)
        self._half = float(max((bhigh[1] - blow[1]) / 2, (bhigh[0] - blow[0]) / 2 / aspect)) * self._zoom

    # -- the mouse ---------------------------------------------------------------------------------

    def pick(self, where) -> tuple[int, int] | None:
        """The present point nearest the view's pixel ``where``, if within :data:`PICK_PIXELS`."""
        surface = self.live.surface
        indices = np.argwhere(surface.present)
        screen = self.screen(self.live.state.x[surface.present])
        distance = np.hypot(screen[:, 0] - where[0], screen[:, 1] - where[1])
        distance[~np.isfinite(distance)] = np.inf
        nearest = int(np.argmin(distance))
        return tuple(int(k) for k in indices[nearest]) if distance[nearest] <= PICK_PIXELS else None

    def mousePressEvent(self, event):       # noqa: N802 (Qt's name)
        where = (event.position().x(), event.position().y())
        point = self.pick(where)
        button = {QtCore.Qt.MouseButton.LeftButton: 1, QtCore.Qt.MouseButton.RightButton: 3}.get(event.button())
        if point is not None and button is not None and self.actions is not None:
            self._holding = button == 1
            self.actions.press(point, button, self.cursor(where, self.live.state.x[point]))
            return
        super().mousePressEvent(event)

    def mouseMoveEvent(self, event):        # noqa: N802 (Qt's name)
        where = (event.position().x(), event.position().y())
        held = self.live.hand.point
        if self._holding and held is not None:
            self.actions.drag(self.cursor(where, self.live.state.x[held]))
            return
        if self.dim == 3:
            super().mouseMoveEvent(event)        # turn (or, with ctrl, pan) the view

    def mouseReleaseEvent(self, event):     # noqa: N802 (Qt's name)
        if self._holding and event.button() == QtCore.Qt.MouseButton.LeftButton:
            self._holding = False
            self.actions.release()

    def wheelEvent(self, event):            # noqa: N802 (Qt's name)
        self._zoom *= 0.999 ** event.angleDelta().y()
        if self._box is not None:
            self._show_box()
        self.update()

    def keyPressEvent(self, event):         # noqa: N802 (Qt's name): the live window's keys, not the view's
        if self.actions is not None:
            self.actions.key(event)


def _fan(n: int) -> np.ndarray:
    """The triangles (n - 2, 3) of a convex polygon of n corners, from its first corner."""
    k = np.arange(1, n - 1)
    return np.column_stack([np.zeros_like(k), k, k + 1]).astype(np.int32)


def _loop(g: np.ndarray) -> np.ndarray:
    """A closed outline (n, 3) as segments (2 n, 3)."""
    return np.stack([g, np.roll(g, -1, axis=0)], axis=1).reshape(-1, 3)


def _filled(polygons: list[np.ndarray], colour, lit: bool = False) -> gl.GLMeshItem:
    """Convex polygons (each (k, 3), OpenGL's coordinates) as one opaque mesh; ``lit``: each face
    shaded by how much it faces a light from above (both sides alike), so that a sphere looks
    round and a floor stays light."""
    vertices, faces, shades, start = [], [], [], 0
    for p in polygons:
        vertices.append(p)
        faces.append(_fan(len(p)) + start)
        normal = np.cross(p[1] - p[0], p[2] - p[0])
        length = np.linalg.norm(normal)
        shade = 0.5 + 0.5 * abs(normal @ LIGHT) / length if length > 0 else 1.0
        shades += [shade] * (len(p) - 2)
        start += len(p)
    options = {}
    if lit:
        colours = np.array(colour, np.float32)[None].repeat(len(shades), axis=0)
        colours[:, :3] *= np.array(shades, np.float32)[:, None]
        options["faceColors"] = colours
    else:
        options["color"] = colour
    return gl.GLMeshItem(vertexes=np.concatenate(vertices).astype(np.float32), faces=np.concatenate(faces),
                         smooth=False, drawEdges=False, glOptions="opaque", **options)


def _outlined(polygons: list[np.ndarray], colour, width: float) -> gl.GLLinePlotItem:
    return gl.GLLinePlotItem(pos=np.concatenate([_loop(p) for p in polygons]).astype(np.float32), color=colour,
                             width=width, mode="lines", antialias=False, glOptions="opaque")
