"""The command line shared by ``sim2d`` and ``sim3d``: list, describe and run scenes.

Each front end calls :func:`main` with itself (its name, dimension and shipped scenes). Every
error prints one line on stderr, and no output file is written unless the run succeeds: exit
status 2 for what a user can cause (a bad scene, a bad option, a run that blows up), 3 for what
the machine refuses (a disk full, a permission, a limit, memory), 130 and 143 for SIGINT and
SIGTERM.
"""

import argparse
import contextlib
import os
import signal
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..core.atomic import atomic_paths
from ..core.errors import EnvironmentFault, SceneError, SimulationError, one_line, os_problem, shown
from ..core.frontend import FrontEnd
from ..core.keys import BACKEND_NAMES, INTEGRATOR_NAMES, SCENE_KEYS, markdown_table
from ..core.profile import Timers, shares
from ..core.scene import Scene, did_you_mean, load_scene, parse_value, scene_names
from ..core.simulate import build_model, memory_needed, simulate
from ..core.stability import STABILITY_CONSTANT, gershgorin, stability
from ..core.static import solve_static
from ..core.trajectory import load_trajectory
from .bench import format_table, ladder, work_precision
from .describe import describe

__all__ = ["main"]

OUTPUT_SUFFIXES = {"save": ".npz", "gif": ".gif", "png": ".png", "energy_png": ".png"}
#: Grids of more points than this say when the frequency estimate is skipped (it would cost seconds).
LARGE_GRID = 10_000
#: Points times iterations that the frequency estimate may always take (about a tenth of a second).
CHEAP_ESTIMATE = 2_000_000
#: The most rungs of a bench's ladder (each halves dt: 30 halvings are a billion times finer),
#: and the most runs timed per rung.
MAX_RUNGS = 30
#: The GIF's defaults on the command line: large enough for a projector (480 pixels wide).
GIF = {"fps": 20.0, "speed": 1.0, "size": 6.0, "dpi": 80}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, like every other error here."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _parser(prog: str, dim: int) -> argparse.ArgumentParser:
    parser = _Parser(
        prog=prog,
        description=f"Mass-spring simulation of deformable surfaces in {dim}D "
                    "(Nedel, 'Modelagem e Animacao de Superficies Deformaveis').",
        epilog=f"SCENE is the name of a shipped scene (see '{prog} list') or a path to a .toml scene file.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    commands.add_parser("list", help="the shipped scenes, one line each")
    commands.add_parser("keys", help="the keys of a scene file: unit, default, dimension and meaning (Markdown)")
    describe_cmd = commands.add_parser("describe", help="what a scene models: points, springs, forces, constraints")
    run = commands.add_parser("run", help="simulate a scene; optionally save it, render a GIF or a PNG")
    bench = commands.add_parser("bench", help="speed against error: every integrator over a ladder of dt")
    view = commands.add_parser(
        "view", help="a live window: play the scene, drag points, change km, kc, dt... as it runs",
        description="A live window on the scene: it plays in real time (or says how far behind it is), "
                    "with sliders for km, kc, damping, gravity, dt and the speed, a choice of integrator, "
                    "and an energy ledger. The mouse: drag a point to pull it (3D: elsewhere, turn the view; the "
                    "wheel zooms); "
                    "right-click a point to pin or unpin it. The keys: space plays or pauses, the right arrow "
                    "takes one step, r resets, + and - change the speed, q closes.")
    model = commands.add_parser(
        "model", help="draw a surface's shape in M[i, j] with the mouse, and save it as a scene file",
        description="The modeller: a window on the matrix M[i, j], row 0 on top. A click adds or removes a "
                    "point, shift-click fixes or frees it, and dragging paints; the springs that will exist "
                    "are drawn, all at rest at the start. The keys: s saves OUT.toml, v runs the design in "
                    "the live window, f fills every point in, k and K make the springs twice or half as stiff, "
                    "d and D the damping, q closes. It starts from a new grid (--rows, --cols: the material "
                    "of a net of its size), from a scene (--from: its material, time and obstacles are kept), or from "
                    "OUT.toml if it exists.")
    model.add_argument("out", metavar="OUT.toml", help="the scene file to save to")
    model.add_argument("--rows", type=int, metavar="R", help="a new grid of R rows (with --cols)")
    model.add_argument("--cols", type=int, metavar="C", help="a new grid of C columns (with --rows)")
    model.add_argument("--from", dest="from_scene", metavar="SCENE",
                       help=f"start from a scene: a shipped scene's name (see '{prog} list') or a .toml file")
    model.add_argument("--screenshot", metavar="FILE.png", help="on closing, write the window as last drawn")
    render = commands.add_parser("render", help="draw a saved run (run --save) without simulating it again")
    render.add_argument("run_file", metavar="RUN.npz", help="a run saved by 'run --save'")
    for cmd in (describe_cmd, run, bench, view):
        cmd.add_argument("scene", metavar="SCENE", help=f"a shipped scene's name (see '{prog} list') or a .toml file")
        cmd.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                         help="override a scene value, written as in a scene file (TOML), e.g. --set km=2 "
                              "--set gravity=[0,-1]; repeatable; the keys are the scene file's (sim2d keys)")
        if cmd is not view:
            cmd.add_argument("--duration", type=float, metavar="S", help="simulated time [s]")
        cmd.add_argument("--dt", type=float, metavar="S", help="time step [s]")
        cmd.add_argument("--backend", choices=list(BACKEND_NAMES), metavar="NAME",
                         help="numba (compiled, the default) or numpy (the readable reference)")
    for cmd in (describe_cmd, run, view):        # bench runs every integrator, or those of --integrators
        cmd.add_argument("--integrator", choices=list(INTEGRATOR_NAMES), metavar="NAME",
                         help="one of: " + ", ".join(INTEGRATOR_NAMES))
    bench.add_argument("--rungs", type=int, default=5, metavar="N", help="dts in the ladder, halving (default 5)")
    bench.add_argument("--coarsest", type=float, metavar="S", help="largest dt of the ladder (default: 8 dt)")
    bench.add_argument("--repeat", type=int, default=3, metavar="N", help="runs timed per dt (median; default 3)")
    bench.add_argument("--integrators", metavar="A,B", help="which integrators (default: all)")
    run.add_argument("--save", metavar="OUT.npz", help="write times, positions, velocities, energies and the scene")
    for cmd in (run, render):
        cmd.add_argument("--gif", metavar="OUT.gif", help="write an animated GIF of the run")
        cmd.add_argument("--png", metavar="OUT.png", help="write moments of the run side by side (start, middle and "
                                                           "end, or the times of --at)")
        cmd.add_argument("--energy-png", metavar="OUT.png", help="write the run's energies over time")
        cmd.add_argument("--at", metavar="T1,T2,...", help="times [s] of the --png panels")
        cmd.add_argument("--fps", type=float, metavar="F",
                         help=f"most frames a second of the --gif (default {GIF['fps']:g})")
        cmd.add_argument("--speed", type=float, metavar="S",
                         help=f"simulated seconds a second of the --gif (default {GIF['speed']:g}: real time)")
        cmd.add_argument("--size", type=float, metavar="INCHES",
                         help=f"width of the --gif, and of each --png panel (default {GIF['size']:g} and 4)")
        cmd.add_argument("--dpi", type=int, metavar="N",
                         help=f"dots an inch of the --gif and --png (default {GIF['dpi']} and 100)")
    render.add_argument("--quiet", action="store_true", help="print nothing but errors")
    view.add_argument("--frames", type=int, metavar="N", help="close the window after N frames (scripts, tests)")
    view.add_argument("--screenshot", metavar="FILE.png", help="on closing, write the window as last drawn")
    view.add_argument("--size", metavar="WxH", help="the window's size in pixels, as 1280x720 (default: the screen)")
    view.add_argument("--scale", type=float, metavar="X",
                      help="the size of text and controls, 0.5 to 4 (default: the window's height / 768, "
                           "1 to 2; text 14 px high at 1)")
    view.add_argument("--window", choices=("qt", "matplotlib"),
                      help="qt: drawn with OpenGL, fast (the default); matplotlib: the slower window "
                           "that needs neither Qt nor OpenGL")
    run.add_argument("--static", action="store_true",
                     help="find the resting shape directly (the minimum of the potential energy) "
                          "instead of simulating in time")
    run.add_argument("--profile", action="store_true",
                     help="after the run, print the share of the time of each force term, the contact pass, "
                          "the rigid bodies and the rest")
    run.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return parser


def _scene(args, front_end: FrontEnd) -> Scene:
    scene = load_scene(args.scene, front_end)
    changes = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise SceneError(f"--set {shown(item)}: expected KEY=VALUE, e.g. --set km=2")
        if key not in SCENE_KEYS:
            raise SceneError(f"--set: unknown key '{key}'{did_you_mean(key, SCENE_KEYS)}")
        changes[key] = parse_value(value.strip())
    for key in ("duration", "dt", "integrator", "backend"):
        if getattr(args, key, None) is not None:
            changes[key] = getattr(args, key)
    return scene.replace(**changes) if changes else scene


def _outputs(args) -> dict[str, Path]:
    """The requested output files, checked before the run so that a bad path fails fast."""
    outputs = {}
    for option, suffix in OUTPUT_SUFFIXES.items():
        value = getattr(args, option, None)
        if value is None:
            continue
        flag = option.replace("_", "-")           # energy_png is --energy-png
        try:
            outputs[option] = _output(flag, Path(value), suffix)
        except OSError as error:                  # a name too long to look up, say
            raise os_problem(f"--{flag} {shown(value)}", error) from None
    for option in ("fps", "speed", "size", "dpi"):
        value = getattr(args, option)
        if value is not None and not 0 < value < 1e4:
            raise SimulationError(f"--{option} {value:g}: must be positive and below 10000")
    if any(getattr(args, o) is not None for o in ("fps", "speed")) and "gif" not in outputs:
        raise SimulationError("--fps and --speed are the --gif's: add --gif OUT.gif")
    if args.at is not None and "png" not in outputs:
        raise SimulationError("--at gives the times of the --png panels: add --png OUT.png")
    return outputs


def _output(flag: str, path: Path, suffix: str) -> Path:
    """``path``, checked as the output of ``--flag`` (see :func:`_checked_output`)."""
    return _checked_output(f"--{flag} {shown(str(path))}", path, suffix)


def _checked_output(what: str, path: Path, suffix: str) -> Path:
    """``path``, checked as an output file (``what``: the option and value the message names):
    its suffix, its folder, and that a file can be made there now (not after the run)."""
    if path.suffix.lower() != suffix:
        raise SimulationError(f"{what}: the file name must end in {suffix}")
    if not path.parent.is_dir():
        raise SimulationError(f"{what}: directory '{path.parent}' does not exist")
    if path.is_dir():
        raise SimulationError(f"{what}: is a directory")
    _check_writable(what, path)
    return path


def _check_writable(what: str, path: Path) -> None:
    """Fail now, not after the run, if a file cannot be made beside ``path`` (``what``: the
    option and value the message names)."""
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{path.stem[:40]}-probe-", dir=path.parent)
    except OSError as error:
        raise os_problem(f"{what}: cannot write in '{path.parent}'", error) from None
    os.close(fd)
    os.unlink(probe)
    if len(path.name.encode()) > _longest_name(path.parent):
        raise SimulationError(f"{what}: the file name is longer than "
                              f"{_longest_name(path.parent)} bytes, the most this folder's file system allows")


def _longest_name(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _times(text: str | None, scene: Scene) -> list[float]:
    end = scene.step_count * scene.dt
    if text is None:
        return [0.0, end / 2, end]
    try:
        times = [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise SimulationError(f"--at {text}: expected times in seconds separated by commas, e.g. --at 0,5,10") from None
    if not times:
        raise SimulationError(f"--at {shown(text)}: expected times in seconds separated by commas, e.g. --at 0,5,10")
    if any(not 0 <= t <= end for t in times):
        raise SimulationError(f"--at {text}: every time must be between 0 and the duration, {end:g} s")
    return times


def _check_memory(scene: Scene) -> None:
    """Refuse, before any work, a run that needs more memory than the machine has free (or
    than the limit the user set, ``ulimit -v``), naming the keys that would make it fit."""
    samples, rest = memory_needed(scene)
    free = _free_memory()
    if free is None or samples + rest <= free:
        return
    gib, count = 2**30, scene.step_count // scene.sample_stride + 2
    raise EnvironmentFault(
        f"{scene.name}: this run needs about {(samples + rest) / gib:.2g} GiB ({count} samples of "
        f"{int(np.prod(scene.grid_shape)):,} points: {samples / gib:.2g} GiB; "
        f"the step's arrays: {rest / gib:.2g} GiB) but "
        f"{free / gib:.2g} GiB is free: sample less often (sample_every), run for less (duration) "
        "or on a smaller grid (rows, cols)")


def _free_memory() -> int | None:
    """Bytes this process may still take: the machine's available memory, or less under a
    limit on the address space; None if neither can be read."""
    free = []
    try:
        with open("/proc/meminfo") as f:
            free += [int(line.split()[1]) * 1024 for line in f if line.startswith("MemAvailable:")]
    except OSError:
        pass
    try:
        import resource
        limit = resource.getrlimit(resource.RLIMIT_AS)[0]
        if limit != resource.RLIM_INFINITY:
            with open("/proc/self/statm") as f:
                used = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            free.append(max(limit - used, 0))
    except (OSError, ValueError, ImportError):
        pass
    return min(free) if free else None


def _stability_warning(model, scene: Scene, say) -> str | None:
    """Why this run may blow up, if ``dt`` exceeds the integrator's stable limit. The estimate
    of the highest frequency (power iteration) is skipped where Gershgorin's bound already
    proves ``dt`` stable, and where it is not costs at most a twentieth of the run's steps (or
    a tenth of a second, on a small grid)."""
    constant = STABILITY_CONSTANT[scene.integrator]
    if constant == np.inf:
        return None
    if constant is None:
        return None if scene.damping else f"{scene.integrator} gains energy at every dt (a lesson, not a bug)"
    bound = gershgorin(model)
    if bound == 0:
        return None
    if scene.dt <= constant / bound:
        if model.surface.rows * model.surface.cols > LARGE_GRID:
            say(f"{scene.name}: dt is within Gershgorin's bound on the stable dt ({constant / bound:.3g} s): "
                "the frequency estimate was skipped")
        return None
    points = model.surface.rows * model.surface.cols
    cheap = points * 200 <= CHEAP_ESTIMATE                 # a small grid: the full estimate, in milliseconds
    limit = stability(model, iterations=200 if cheap else int(np.clip(scene.step_count // 20, 10, 200)))
    bound = limit.max_dt(scene.integrator)
    if scene.dt > bound:
        return (f"dt = {scene.dt:g} s exceeds the largest stable dt for {scene.integrator}, about {bound:.3g} s "
                f"(highest frequency {limit.omega:.3g} rad/s): expect it to blow up")
    return None


def _bench(args, scene: Scene) -> None:
    names = [n.strip() for n in args.integrators.split(",")] if args.integrators is not None else list(INTEGRATOR_NAMES)
    unknown = [shown(n) for n in names if n not in INTEGRATOR_NAMES]
    if unknown:
        raise SimulationError(f"--integrators: unknown {', '.join(unknown)} (known: {', '.join(INTEGRATOR_NAMES)})")
    if not 1 <= args.rungs <= MAX_RUNGS or not 1 <= args.repeat <= MAX_RUNGS:
        raise SimulationError(f"--rungs {args.rungs} and --repeat {args.repeat}: each must be from 1 to {MAX_RUNGS}")
    if args.coarsest is not None and not 0 < args.coarsest < float("inf"):
        raise SimulationError(f"--coarsest {args.coarsest:g}: must be a positive time step [s]")
    dts = ladder(scene, args.rungs, args.coarsest)
    if max(dts) > scene.duration:
        raise SimulationError(f"--coarsest {max(dts):g} s is longer than the duration, {scene.duration:g} s")
    rows, ref = work_precision(scene, names, dts, args.repeat)
    print(format_table(scene, rows, ref))


def _penetration_warning(model) -> str | None:
    """Which obstacles points start inside: they are pushed out at the first step, which
    stretches springs and so adds energy the run did not start with."""
    inside = model.starting_inside()
    if not inside:
        return None
    where = ", ".join(f"{n} inside the {name}" for name, n in inside)
    return f"points start inside obstacles ({where}): the first step pushes them out, adding energy"


def _run(args, scene: Scene, prog: str) -> None:
    outputs = _outputs(args)
    say = (lambda *a: None) if args.quiet else print
    _check_memory(scene)
    model = build_model(scene)
    if args.static:
        return _run_static(args, scene, model, outputs, say)
    times = _times(args.at, scene) if "png" in outputs else None
    for warning in (_stability_warning(model, scene, say), _penetration_warning(model)):
        if warning and not args.quiet:
            print(f"{prog}: warning: {warning}", file=sys.stderr)
    timers = Timers() if args.profile else None
    start = time.perf_counter()
    with _progress_bar(args.quiet, scene.step_count, f"{scene.name}: simulating", "step") as bar:
        trajectory = simulate(scene, model, timers, progress=bar.update)
    elapsed = time.perf_counter() - start
    steps = scene.step_count
    say(f"{scene.name}: {steps} steps of {scene.integrator} (dt = {scene.dt:g} s, "
        f"{steps * scene.dt:g} s simulated) in {elapsed:.2f} s ({steps / elapsed:,.0f} steps/s)")
    total = trajectory.energy["total"]
    scale = model.energy_scale()
    printed = [_energy(e, scale) for e in (total[0], total[-1], total.min(), total.max())]
    say(f"total energy: {printed[0]} J at start, {printed[1]} J at end (range {printed[2]} .. {printed[3]} J)")
    if trajectory.springs is not None:
        intact = trajectory.springs["intact"]
        broken = int(intact[0].sum() - intact[-1].sum())
        say(f"springs: plastic flow took {_energy(trajectory.energy['plastic'][-1], scale)} J, "
            f"{broken} broken springs {_energy(trajectory.energy['fracture'][-1], scale)} J")
    if timers:
        say("time per term: " + ", ".join(f"{name} {share:.0%}" for name, share in shares(timers, elapsed).items()))
        if scene.backend == "numba":
            say("(the numba backend sums gravity, springs, curvature and damping in one compiled pass: "
                "--backend numpy times each term)")
    _write(trajectory, outputs, times, say, pictures=_pictures(args), quiet=args.quiet)


def _energy(value: float, scale: float) -> str:
    """An energy [J] to 6 digits, and 0 where it is round-off against the system's energy ``scale``."""
    return f"{0.0 if abs(value) < 1e-12 * scale else value:.6g}"


def _progress_bar(quiet: bool, total: int | None, what: str, unit: str) -> tqdm:
    """A progress bar on stderr that shows itself only after a couple of seconds, and never
    with --quiet or when stdout is not a terminal (a script, a pipe, a test)."""
    return tqdm(total=total, desc=what, unit=unit, delay=2.0, leave=False,
                disable=quiet or not sys.stdout.isatty())


def _pictures(args) -> dict:
    """The options of the pictures: the GIF's (its defaults those of :data:`GIF`) and the PNG's."""
    gif = {key: getattr(args, key) if getattr(args, key) is not None else default for key, default in GIF.items()}
    png = {key: getattr(args, key) for key in ("size", "dpi") if getattr(args, key) is not None}
    return {"gif": gif, "png": png}


def _write(trajectory, outputs: dict, times, say, labels=None, pictures=None, quiet=False) -> None:
    """Write the requested outputs, all or none."""
    samples = trajectory.t.size
    details = {"save": f"{samples} sample{'s' if samples > 1 else ''}",
               "png": ", ".join(labels) if labels else f"t = {', '.join(f'{t:g}' for t in times or [])} s"}
    try:
        with atomic_paths(outputs) as staged:
            if "save" in staged:
                trajectory.save(staged["save"])
            if "png" in staged:
                _render().save_png(trajectory, staged["png"], times, labels=labels, **pictures["png"])
            if "gif" in staged:
                with _progress_bar(quiet, None, f"{trajectory.scene.name}: drawing the GIF", "frame") as bar:
                    frames = _render().save_gif(trajectory, staged["gif"], progress=bar.update, **pictures["gif"])
                details["gif"] = f"{frames} frames"
            if "energy_png" in staged:
                _render().save_energy_png(trajectory, staged["energy_png"], **pictures["png"])
                drawn = [kind for kind, values in trajectory.energy.items() if kind != "total" and np.any(values)]
                details["energy_png"] = f"{', '.join(drawn)} and total"
    except OSError as error:                 # the disk filled, a limit was hit: nothing was kept
        names = ", ".join(shown(str(path)) for path in outputs.values())
        raise os_problem(f"cannot write {names} (none was kept)", error) from None
    for option, path in outputs.items():
        say(f"wrote {path} ({details[option]})")


def _render_saved(args, front_end: FrontEnd) -> int:
    """Draw a saved run: its PNG, GIF and energy plot, without simulating it again."""
    outputs = _outputs(args)
    if not outputs:
        raise SimulationError("render: ask for --png, --gif or --energy-png")
    trajectory = load_trajectory(args.run_file, front_end)
    times = _times(args.at, trajectory.scene) if "png" in outputs else None
    _write(trajectory, outputs, times, (lambda *a: None) if args.quiet else print, pictures=_pictures(args),
           quiet=args.quiet)
    return 0


def _render():
    from . import render  # matplotlib and imageio load only when a picture is drawn
    return render


def _screenshot(args) -> Path | None:
    """The window's ``--screenshot`` file, checked before the window opens."""
    if args.screenshot is None:
        return None
    return _output("screenshot", Path(args.screenshot), ".png")


def _model(args, front_end: FrontEnd, prog: str) -> None:
    """The modeller's window on a new grid, a scene, or the scene file it saves to; on closing,
    one line: what was saved."""
    out = _checked_output(f"model {shown(args.out)}", Path(args.out), ".toml")
    from .modeller import MOST_POINTS, open_modeller
    design = _design(args, out, front_end)
    if design.present.size > MOST_POINTS:
        raise SimulationError(f"model: {design.base.name} is {design.shape[0]} x {design.shape[1]} points: the "
                              f"modeller draws at most {MOST_POINTS}; draw a larger shape as a picture "
                              "(the 'mask_image' key)")
    if design.base.surface != "sheet":
        raise SimulationError(f"model: {design.base.name} is a {design.base.surface}: the modeller draws a sheet's "
                              "shape (a tube's and a box's points are all there)")
    screenshot = _screenshot(args)
    from .viewer import NoDisplayError  # matplotlib's window loads only here
    try:
        modeller = open_modeller(design, out, screenshot=screenshot)
    except NoDisplayError as error:
        raise SimulationError(f"model: {error}; write the surface's shape as a mask in a scene file instead "
                              f"(the 'mask' key of sim2d keys)") from None
    print(modeller.summary())


def _design(args, out: Path, front_end: FrontEnd):
    """What the modeller starts from: --rows and --cols, --from SCENE, or OUT.toml itself."""
    from .modeller import MOST_POINTS, Design
    grid = (args.rows, args.cols)
    if args.from_scene is not None and grid != (None, None):
        raise SimulationError("model: give either --rows and --cols (a new grid) or --from SCENE, not both")
    if args.from_scene is not None:
        return Design(load_scene(args.from_scene, front_end), name=out.stem)
    if grid == (None, None):
        if not out.is_file():
            raise SimulationError(f"model {shown(args.out)}: no such scene file yet: give --rows R --cols C "
                                  f"for a new grid, or --from SCENE to start from a scene")
        return Design(load_scene(out, front_end))
    if None in grid:
        raise SimulationError("model: --rows and --cols go together: give both")
    rows, cols = grid
    if rows < 2 or cols < 2:
        raise SimulationError(f"model: --rows {rows} --cols {cols}: a surface needs at least 2 rows and 2 columns")
    if rows * cols > MOST_POINTS:
        raise SimulationError(f"model: --rows {rows} --cols {cols} is {rows * cols} points: the modeller draws at "
                              f"most {MOST_POINTS}; draw a larger shape as a picture (the 'mask_image' key)")
    return Design.empty_grid(front_end, rows, cols, out.stem)


def _view(args, scene: Scene, prog: str) -> None:
    """The live window; on closing, one line: frames, wall time, fps, simulated time, speed."""
    if args.frames is not None and args.frames < 1:
        raise SimulationError(f"--frames {args.frames}: must be at least 1")
    size = _window_size(args.size)
    if args.scale is not None and not 0.5 <= args.scale <= 4:
        raise SimulationError(f"--scale {args.scale:g}: must be from 0.5 to 4")
    screenshot = _screenshot(args)
    from .display import NoDisplayError, check_qt, has_qt
    from .live import LiveRun
    toolkit = args.window or ("qt" if has_qt() else "matplotlib")
    if toolkit == "matplotlib" and (size or args.scale):
        raise SimulationError("--size and --scale size the Qt window: not with --window matplotlib")
    try:
        if toolkit == "qt":
            check_qt()              # before the kernels are compiled for a window that cannot open
            from .gl_window import open_window
            options = {"size": size, "scale": args.scale}
        else:
            from .viewer import check_display, open_window
            check_display()
            options = {}
        live = _prepare(scene, prog) if scene.backend == "numba" else LiveRun(scene)
        window = open_window(live, frames=args.frames, screenshot=screenshot, **options)
    except NoDisplayError as error:
        name = Path(args.scene).stem
        raise SimulationError(f"view: {error}; draw the run to a file instead: "
                              f"{prog} run {args.scene} --gif {name}.gif") from None
    print(window.summary())


def _window_size(text: str | None) -> tuple[int, int] | None:
    """``--size WxH`` as (width, height) pixels."""
    if text is None:
        return None
    width, _, height = text.lower().partition("x")
    if not (width.isdigit() and height.isdigit()):
        raise SimulationError(f"--size {shown(text)}: give the window's width and height in pixels, as 1280x720")
    if not (320 <= int(width) <= 10000 and 240 <= int(height) <= 10000):
        raise SimulationError(f"--size {shown(text)}: from 320x240 to 10000x10000 pixels")
    return int(width), int(height)


def _prepare(scene: Scene, prog: str):
    """The scene's live run, its kernels compiled before the window opens, saying so where that
    takes long (the first time: numba caches them), never inside a frozen window."""
    import threading

    from .live import compile_estimate, prepare
    done, start = threading.Event(), time.perf_counter()

    def tell():
        if not done.wait(3.0):
            print(f"{prog}: compiling {scene.name}'s kernels before the window opens ({compile_estimate(scene)} "
                  f"the first time; numba caches them for later runs) ...", flush=True)

    teller = threading.Thread(target=tell, daemon=True)
    teller.start()
    live = prepare(scene)
    done.set()
    teller.join()
    elapsed = time.perf_counter() - start
    if elapsed > 3.0:
        print(f"{prog}: ready in {elapsed:.0f} s", flush=True)
    return live


def _run_static(args, scene: Scene, model, outputs: dict, say) -> None:
    if "gif" in outputs or args.at is not None or args.profile:
        raise SimulationError("--static finds one shape: --gif, --at and --profile need a run in time")
    start = time.perf_counter()
    equilibrium = solve_static(scene, model)
    say(f"{scene.name}: static equilibrium in {equilibrium.iterations} iterations "
        f"({time.perf_counter() - start:.2f} s); largest net force on a free point {equilibrium.residual:.3g} N")
    _write(equilibrium.trajectory, outputs, [0.0], say, labels=["at rest (static equilibrium)"],
           pictures=_pictures(args), quiet=args.quiet)


def main(argv, front_end: FrontEnd) -> int:
    """Run the command line of ``front_end``; returns the exit status (0, or 2 for a user's error)."""
    prog = front_end.name
    args = _parser(prog, front_end.dim).parse_args(argv)
    interrupts = _Interrupts()
    with warnings.catch_warnings(), interrupts:
        # numpy's warnings of overflow are the run's business (the guard stops it, in one line)
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            return _main(args, prog, front_end)
        except Exception:
            if interrupts.came is None:
                raise
            # a library that an interrupt broke into may fail with an error of its own
            # (matplotlib, Pillow): the interrupt is what happened
            return _interrupted(prog, interrupts.came)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that it unwinds (and removes its temporary
    files) as an interrupt does."""


class _Interrupts:
    """While the command runs: SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated`
    (in the main thread, where signals are handled), and the one that came is remembered."""

    def __init__(self):
        self.came = None
        self._previous = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for number in (signal.SIGINT, signal.SIGTERM):
                self._previous[number] = signal.signal(number, self._raise)
        return self

    def _raise(self, number, frame):
        self.came = number
        raise Terminated() if number == signal.SIGTERM else KeyboardInterrupt()

    def __exit__(self, *exc):
        for number, handler in self._previous.items():
            signal.signal(number, handler)
        return False


def _interrupted(prog: str, number) -> int:
    terminated = number == signal.SIGTERM
    print(f"{prog}: {'terminated' if terminated else 'interrupted'}; no output written", file=sys.stderr)
    return 143 if terminated else 130


def _main(args, prog: str, front_end: FrontEnd) -> int:
    try:
        if args.command == "list":
            for name in scene_names(front_end.scene_dir):
                scene = load_scene(name, front_end)
                size = f"{scene.rows}x{scene.cols}" + (f"x{scene.layers}" if scene.surface == "box" else "")
                print(f"{name:<16} {size:>5}  {scene.description}")
            return 0
        if args.command == "keys":
            print(markdown_table())
            return 0
        if args.command == "render":
            return _render_saved(args, front_end)
        if args.command == "model":
            _model(args, front_end, prog)
            return 0
        scene = _scene(args, front_end)
        if args.command == "describe":
            print(describe(scene))
        elif args.command == "bench":
            _bench(args, scene)
        elif args.command == "view":
            _view(args, scene, prog)
        else:
            _run(args, scene, prog)
        return 0
    except SimulationError as error:
        print(f"{prog}: error: {one_line(str(error))}", file=sys.stderr)
        return 2
    except EnvironmentFault as error:
        print(f"{prog}: error: {one_line(str(error))}", file=sys.stderr)
        return 3
    except MemoryError:
        print(f"{prog}: error: out of memory: a smaller grid, a shorter duration or a larger "
              "sample_every needs less", file=sys.stderr)
        return 3
    except KeyboardInterrupt as interrupt:
        return _interrupted(prog, signal.SIGTERM if isinstance(interrupt, Terminated) else signal.SIGINT)
    except BrokenPipeError:            # e.g. piped into head: stop quietly
        sys.stdout = None
        return 0
    except OSError as error:           # the machine's, not the input's: stdout on a full disk, say
        problem = os_problem(f"{error.filename or 'output'}", error)
        with contextlib.suppress(OSError):
            print(f"{prog}: error: {one_line(str(problem))}", file=sys.stderr)
        return 2 if isinstance(problem, SimulationError) else 3
