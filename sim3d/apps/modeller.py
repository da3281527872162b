"""The modeller: draw a surface's shape in ``M[i, j]`` with the mouse and save it as a scene.

The window shows the matrix as the paper writes it, row 0 on top: each cell a point that
exists or not. A click adds or removes a point and shift-click fixes or frees one; dragging
paints what the first click did over every cell it crosses. The springs that will exist are
drawn between present neighbours (the 8 of each point, section 2 of the paper), and counted
with the angular springs. Every spring starts at rest by construction, for a run takes its
rest lengths from the grid's spacing (:mod:`sim3d.core.surface`).

Saving writes a scene file: the shape as a ``mask`` (when some point is absent), the fixed
points as slices (``[0, "*"]``), and every other key of the scene it started from. The window
can open the design in the live viewer (:mod:`sim3d.apps.viewer`) as it is now, saved or not.
"""

import os

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.ticker import FuncFormatter, MaxNLocator

from ..core.atomic import atomic_path
from ..core.errors import SceneError, one_line
from ..core.point_sets import compact_points, text_of_mask
from ..core.scene import Scene, parse_scene
from ..core.surface import Surface, grid_positions
from .display import has_qt, qt_application
from .live import LiveRun
from .viewer import button_row, new_window, open_window, save_screenshot

__all__ = ["MOST_POINTS", "Design", "Modeller", "open_modeller"]

#: The largest grid the modeller draws (a point must stay big enough to click): larger
#: surfaces are drawn as a ``mask_image``.
MOST_POINTS = 100 * 100
#: How far (in cells) from a point a click still takes it.
PICK_CELLS = 0.5
#: A new grid's material, in the shipped hanging-cloth's proportions (20 x 20, 50 N/m, 10 g,
#: 5 cm): its springs as stiff, to the weight of the points below them, so that a net hangs as
#: a net and not as a bungee cord; its damping as large a share of critical, its bending as
#: stiff to its stretching, and its dt as fine a share of the springs' period.
NET_STIFFNESS = 1.27        # km * spacing / (the longer side's points * m * g)
NET_DAMPING_RATIO = 0.014   # c / (2 sqrt(km m))
NET_BENDING = 0.008         # kc / (km spacing^2)
NET_OMEGA_DT = 0.07         # sqrt(km / m) dt

#: The colours of the run's 2D pictures: springs, points, fixed points; and where no point is.
STRUCTURAL, SHEAR, POINTS, FIXED, NO_POINT = "#1f3b73", "#9bb0d6", "#1f3b73", "#d62728", "#c8c8c8"


def net_material(rows: int, cols: int, spacing: float, mass: float, gravity) -> dict:
    """km, kc, damping and dt for a new ``rows x cols`` grid of ``mass`` [kg] points ``spacing``
    [m] apart under ``gravity`` [m/s^2] that hangs as a net (see :data:`NET_STIFFNESS`)."""
    g = max(float(np.linalg.norm(gravity)), 1e-3)
    km = NET_STIFFNESS * max(rows, cols) * mass * g / spacing
    omega = np.sqrt(km / mass)
    dt = float(f"{NET_OMEGA_DT / omega:.2g}")
    return {"km": float(f"{km:.3g}"), "kc": float(f"{NET_BENDING * km * spacing**2:.3g}"),
            "damping": float(f"{2 * NET_DAMPING_RATIO * np.sqrt(km * mass):.3g}"), "dt": dt}


class Design:
    """The surface being drawn: which points of ``M`` exist and which are fixed, on top of
    ``base``, the scene whose other keys (material, time, obstacles) the saved scene keeps."""

    def __init__(self, base: Scene, name: str | None = None):
        self.base, self.name = base, name or base.name
        self.present, self.fixed = base.point_masks()

    @classmethod
    def empty_grid(cls, front_end, rows: int, cols: int, name: str) -> "Design":
        """A new ``rows x cols`` surface, every point present and none fixed, with the material of
        a net of its size (:func:`net_material`) on the default scene."""
        base = parse_scene({"dim": front_end.dim, "rows": rows, "cols": cols, "name": name},
                           f"new {rows} x {cols} surface", front_end)
        return cls(base.replace(**net_material(rows, cols, base.spacing, base.mass, base.gravity)))

    @property
    def material(self) -> str:
        """The material the design runs and saves with, in a line."""
        b = self.base
        return f"km {b.km:.3g} N/m · kc {b.kc:.3g} N·m/rad² · damping {b.damping:.3g} kg/s · dt {1e3 * b.dt:.2g} ms"

    def scale_material(self, **factors) -> None:
        """Multiply the material's values (``km``, ``damping``) by the factors given: stiffer,
        softer, more or less damped. A stiffer spring shortens the period that ``dt`` must
        resolve, so ``dt`` goes with the square root of the stiffness (as the net's material
        set it: the same share of a period)."""
        b = self.base
        values = {key: getattr(b, key) * factor for key, factor in factors.items()}
        if "km" in factors:
            values["dt"] = b.dt / np.sqrt(factors["km"])
        self.base = b.replace(**values)

    @property
    def shape(self) -> tuple[int, int]:
        return self.present.shape

    def set_present(self, point, present: bool) -> None:
        """Add or remove a point (a point removed is no longer fixed)."""
        self.present[point] = present
        if not present:
            self.fixed[point] = False

    def set_fixed(self, point, fixed: bool) -> None:
        """Fix or free a point (a point fixed is added if it was absent)."""
        self.fixed[point] = fixed
        if fixed:
            self.present[point] = True

    def fill(self) -> None:
        """Every point present (the fixed ones stay fixed)."""
        self.present[:] = True

    def surface(self) -> Surface:
        """The surface drawn, laid out as the matrix is written: ``j`` to the right, ``i`` down, a cell apart."""
        rows, cols = self.shape
        positions = grid_positions(rows, cols, 1.0, (0.0, 0.0), (0.0, -1.0), (1.0, 0.0))
        return Surface(positions, fixed=self.fixed.copy(), present=self.present.copy())

    def changes(self) -> dict:
        """The scene keys the design sets: the grid, its mask if some point is absent, the fixed points."""
        rows, cols = self.shape
        changes = {"name": self.name, "rows": rows, "cols": cols, "absent": [],
                   "fixed": compact_points(map(tuple, np.argwhere(self.fixed).tolist()), rows, cols)}
        if not self.present.all():
            changes["mask"] = text_of_mask(self.present)
        return changes

    def scene(self) -> Scene:
        """The scene drawn, checked as a scene file is (a :class:`SceneError` says what is wrong)."""
        data = {key: value for key, value in self.base.to_dict().items() if key not in ("mask", "mask_image")}
        data.update(self.changes())
        return parse_scene(data, f"{self.name} (drawn in the modeller)", self.base.front_end)

    def save(self, path) -> Scene:
        """Write the scene drawn to ``path`` (atomically: a good file or none); returns it."""
        scene = self.scene()
        text = scene.to_toml()
        with atomic_path(path) as tmp:
            tmp.write_text(text)
        return scene


class Modeller:
    """The modeller's window on ``design``, drawn into ``figure``; ``path``: the scene file it
    saves to; ``run_live``: called with the scene drawn to open it in the live viewer."""

    def __init__(self, design: Design, figure, path, *, run_live=None):
        self.design, self.figure, self.path, self.run_live = design, figure, path, run_live
        self.saved: Scene | None = None
        #: called on q: the caller closes its window
        self.on_close = None
        self.changed = False
        self._paint = None             # while the button is down: ("present" or "fixed", the value painted)
        self._last = None              # ... and where the mouse was last (axes coordinates)
        self._layout()
        self._connect()
        self.draw()

    # -- drawing ------------------------------------------------------------------------------

    def _layout(self) -> None:
        fig = self.figure
        rows, cols = self.design.shape
        self.ax = ax = fig.add_axes((0.08, 0.2, 0.88, 0.62))
        ax.set_aspect("equal")
        ax.set_xlim(-0.6, cols - 0.4)
        ax.set_ylim(-(rows - 0.4), 0.6)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{0.0 - y:g}"))
        ax.xaxis.tick_top()
        ax.xaxis.set_label_position("top")
        ax.set_xlabel("j (column of M)")
        ax.set_ylabel("i (row of M)")
        ax.format_coord = lambda x, y: f"M[{round(-y)}, {round(x)}]"      # the toolbar's read-out
        self.shear = ax.add_collection(LineCollection([], colors=SHEAR, linewidths=0.8, zorder=2))
        self.structural = ax.add_collection(LineCollection([], colors=STRUCTURAL, linewidths=1.4, zorder=2))
        size = float(np.clip(200 / max(rows, cols), 2.5, 9))
        self.holes = ax.plot([], [], "o", mfc="none", mec=NO_POINT, ms=size, zorder=1)[0]
        self.points = ax.plot([], [], "o", color=POINTS, ms=size * 0.8, zorder=3)[0]
        self.pins = ax.plot([], [], "^", color=FIXED, ms=size * 1.4, zorder=4)[0]
        self.title = fig.text(0.06, 0.955, "", fontsize="large", weight="bold", parse_math=False)
        self.status = fig.text(0.06, 0.075, "", family="monospace", fontsize="small", parse_math=False)
        self.message = fig.text(0.06, 0.02, "", fontsize="small", parse_math=False)
        fig.text(0.06, 0.925, "click: add or remove a point · shift-click: fix or free it · drag: paint · "
                 "s: save · v: run it live · f: fill · q: close\n"
                 "k / K: springs twice as stiff / half as stiff · d / D: twice / half the damping",
                 fontsize="small", va="top")
        self.buttons = button_row(fig, {"save": self.save, "run live": self.open_live, "fill": self.fill},
                                  (0.62, 0.03), (0.1, 0.05), 0.115)

    def draw(self) -> None:
        """Show the design as it is now: its points, its springs, its counts."""
        design = self.design
        surface = design.surface()
        flat = surface.positions.reshape(-1, 2)
        for lines, diagonal in ((self.structural, False), (self.shear, True)):
            segments = [np.stack([flat[f.start][mask], flat[f.end][mask]], axis=1)
                        for f, mask in zip(surface.families, surface.spring_present) if f.is_diagonal == diagonal]
            lines.set_segments(np.concatenate(segments))
        x = surface.positions
        for artist, where in ((self.points, design.present & ~design.fixed), (self.pins, design.fixed),
                              (self.holes, ~design.present)):
            artist.set_data(x[where][:, 0], x[where][:, 1])
        rows, cols = design.shape
        self.title.set_text(f"{one_line(design.name)} — modeller — {self.path}")
        kinds = surface.spring_count_by_kind()
        angular = f"{surface.angle_count} angular springs" + (" (off: kc = 0)" if not design.base.kc else "")
        self.status.set_text(f"{rows} x {cols} grid: {int(design.present.sum())} points "
                             f"({int(design.fixed.sum())} fixed), {surface.spring_count} springs\n"
                             f"({kinds['structural']} along rows and columns, {kinds['shear']} diagonal)\n"
                             f"and {angular}, all at rest at the start\n{design.material}")
        self.figure.canvas.draw_idle()

    def change_material(self, **factors) -> None:
        """The material made stiffer or softer, more or less damped (keys k, K, d, D)."""
        try:
            self.design.scale_material(**factors)
        except SceneError as error:
            self.say(f"cannot change the material: {error}", problem=True)
            return
        self.changed = True
        self.draw()
        self.say(f"material now: {self.design.material}")

    def say(self, text: str, problem: bool = False) -> None:
        self.message.set_text(one_line(text))
        self.message.set_color("#c0392b" if problem else "#1e6b30")
        self.figure.canvas.draw_idle()

    def screen(self, point) -> np.ndarray:
        """Where the cell of ``point`` (i, j) is drawn, in pixels."""
        i, j = point
        return self.ax.transData.transform((j, -i))

    # -- actions -------------------------------------------------------------------------------

    def save(self) -> None:
        """Write the scene file; a design that is not a scene (no point left) is said, not saved."""
        try:
            self.saved = self.design.save(self.path)
        except SceneError as error:
            self.say(f"not saved: {error}", problem=True)
            return
        except OSError as error:
            self.say(f"not saved: {self.path}: {error.strerror}", problem=True)
            return
        self.changed = False
        self.say(f"saved {self.path}")

    def open_live(self) -> None:
        """Open the design, as it is now, in the live viewer."""
        if self.run_live is None:
            self.say("no live viewer here (no window to open it in)", problem=True)
            return
        try:
            scene = self.design.scene()
        except SceneError as error:
            self.say(f"cannot run it: {error}", problem=True)
            return
        self.run_live(scene)
        self.say(f"opened {scene.name} in the live viewer")

    def fill(self) -> None:
        self.design.fill()
        self.changed = True
        self.draw()

    def summary(self) -> str:
        """One line for the command line on closing: what was saved, or that nothing was."""
        if self.saved is None:
            return f"{self.path}: not saved"
        points = self.saved.rows * self.saved.cols - len(self.saved.absent)
        return (f"{self.path}: saved, {self.saved.rows} x {self.saved.cols} grid, {points} points, "
                f"{len(self.saved.fixed)} fixed" + (" (the last changes were not saved)" if self.changed else ""))

    # -- the mouse and the keys ------------------------------------------------------------------

    def _connect(self) -> None:
        canvas = self.figure.canvas
        canvas.mpl_connect("button_press_event", self._press)
        canvas.mpl_connect("motion_notify_event", self._drag)
        canvas.mpl_connect("button_release_event", self._release)
        canvas.mpl_connect("key_press_event", self._key)

    def _pick(self, event) -> tuple[int, int] | None:
        """The cell under the mouse, if it is within :data:`PICK_CELLS` of one."""
        if event.inaxes is not self.ax or event.xdata is None:
            return None
        return self._cell(event.xdata, event.ydata)

    def _cell(self, x: float, y: float) -> tuple[int, int] | None:
        """The cell (i, j) at (x, y) in the axes' coordinates, if within :data:`PICK_CELLS` of one."""
        j, i = round(x), round(-y)
        rows, cols = self.design.shape
        if not (0 <= i < rows and 0 <= j < cols) or np.hypot(x - j, -y - i) > PICK_CELLS:
            return None
        return i, j

    def _press(self, event) -> None:
        toolbar = getattr(self.figure.canvas, "toolbar", None)
        if event.button != 1 or (toolbar is not None and toolbar.mode):     # zooming or panning
            return
        point = self._pick(event)
        if point is None:
            return
        design = self.design
        shift = "shift" in (event.key or "")
        self._paint = ("fixed", not design.fixed[point]) if shift else ("present", not design.present[point])
        self._last = np.array([event.xdata, event.ydata])
        self._apply(point)

    def _drag(self, event) -> None:
        """Paint every cell on the way from where the mouse was (a fast drag skips cells between
        the positions the toolkit reports)."""
        if self._paint is None or event.inaxes is not self.ax or event.xdata is None:
            return
        here = np.array([event.xdata, event.ydata])
        last = self._last if self._last is not None else here
        steps = max(1, int(np.ceil(np.linalg.norm(here - last) / 0.2)))
        for where in last + (here - last) * np.linspace(0.0, 1.0, steps + 1)[:, None]:
            point = self._cell(*where)
            if point is not None:
                self._apply(point)
        self._last = here

    def _release(self, event) -> None:
        if event.button == 1:
            self._paint = None

    def _apply(self, point) -> None:
        what, value = self._paint
        design = self.design
        before = (design.present[point], design.fixed[point])
        (design.set_fixed if what == "fixed" else design.set_present)(point, value)
        if (design.present[point], design.fixed[point]) != before:
            self.changed = True
            self.draw()

    def _key(self, event) -> None:
        actions = {"s": self.save, "v": self.open_live, "f": self.fill, "q": self.close,
                   "k": lambda: self.change_material(km=2.0), "K": lambda: self.change_material(km=0.5),
                   "d": lambda: self.change_material(damping=2.0), "D": lambda: self.change_material(damping=0.5)}
        if event.key in actions:
            actions[event.key]()

    def close(self) -> None:
        if self.on_close is not None:
            self.on_close()


def open_modeller(design: Design, path, *, screenshot=None, block: bool = True) -> Modeller:
    """Open the modeller's window on ``design`` (saving to ``path``) with pyplot's interactive
    backend, until it is closed; "run live" opens the live viewer beside it. ``screenshot``:
    a PNG that gets the window as it was when it closed. Raises
    :class:`~sim3d.apps.display.NoDisplayError`. Where Qt is installed (and no MPLBACKEND is
    asked for), the modeller draws on matplotlib's Qt backend and the live window is the Qt one,
    both in one event loop."""
    import matplotlib.pyplot as plt
    qt = has_qt() and not os.environ.get("MPLBACKEND")
    if qt:
        qt_application()                # the live windows' Qt application, which matplotlib's Qt backend uses
        plt.switch_backend("QtAgg")
    rows, cols = design.shape
    width = float(np.clip(0.32 * cols + 1.5, 8.0, 13.0))
    figure = new_window(figsize=(width, float(np.clip(width * rows / cols * 0.85 + 1.6, 5.0, 9.0))))
    manager = figure.canvas.manager
    manager.set_window_title(f"{one_line(design.name)} — modeller")
    figure.canvas.mpl_disconnect(manager.key_press_handler_id)      # s, v, f and q are the modeller's
    live_windows = []

    def run_live(scene):
        if qt:
            from .gl_window import open_window as open_gl_window
            live_windows.append(open_gl_window(LiveRun(scene), block=False))
        else:
            live_windows.append(open_window(LiveRun(scene), block=False))

    modeller = Modeller(design, figure, path, run_live=run_live)
    shot = [screenshot]

    def take_screenshot(_event=None):
        if shot[0] is not None:
            save_screenshot(figure, shot.pop())
            shot.append(None)

    def close():
        take_screenshot()
        plt.close(figure)

    figure.canvas.mpl_connect("close_event", take_screenshot)       # the window's own close button
    modeller.on_close = close
    plt.show(block=block)
    return modeller
