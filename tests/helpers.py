"""Shared helpers: small surfaces in any dimension, finite-difference gradients, the command line in a process."""

import os
import subprocess
import sys

import numpy as np

from sim3d.core.model import Model
from sim3d.core.surface import Surface, grid_positions

DIMS = [2, 3]


def run_scene_file(main, text: str, folder):
    """Write ``text`` as a scene file in ``folder`` and run it with a CLI's ``main``, asking for
    an .npz and a GIF in an empty folder; returns (exit status, the scene's path, that folder)."""
    path = folder / "bad.toml"
    path.write_text(text + "\n")
    out = folder / "out"
    out.mkdir()
    status = main(["run", str(path), "--save", str(out / "a.npz"), "--gif", str(out / "a.gif")])
    return status, path, out


def flat_grid(rows, cols, dim, spacing=1.0):
    """A rows x cols grid in the x-y plane, row 0 on top (z = 0 in 3D)."""
    down, right = np.zeros(dim), np.zeros(dim)
    down[1], right[0] = -1.0, 1.0
    return grid_positions(rows, cols, spacing, np.zeros(dim), down, right)


def perturbed(x, amount, seed=0):
    """``x`` moved by random offsets of size ``amount`` (and, in 3D, out of the plane too)."""
    return x + amount * np.random.default_rng(seed).standard_normal(x.shape)


def model(rows=4, cols=5, dim=2, present=None, fixed=None, mass=1.0, km=0.0, gravity=0.0, backend="numpy",
          **coefficients) -> Model:
    """A model on a flat grid with only the terms asked for (no springs, no gravity: the key
    table's defaults are a scene's), on the numpy backend unless asked."""
    return Model(Surface(flat_grid(rows, cols, dim), mass, fixed, present), km=km, gravity=gravity, backend=backend,
                 **coefficients)


def potential(m: Model, x) -> float:
    """Total stored energy (all but kinetic) at positions x."""
    e = m.energies(x, np.zeros_like(x))
    return e["gravitational"] + e["elastic"] + e["curvature"]


def numerical_gradient(f, x, h=1e-6):
    g = np.zeros_like(x)
    for index in np.ndindex(x.shape):
        xp, xm = x.copy(), x.copy()
        xp[index] += h
        xm[index] -= h
        g[index] = (f(xp) - f(xm)) / (2 * h)
    return g


def thin_wall_crossings(state, before, after) -> int:
    """How many times a point went from one side of a wall of radius 0 to the other between two
    ends of steps, through the wall itself: a thin wall has no inside in which to find it."""
    count = 0
    for o in state.contact.obstacles:
        if len(o.geometry.vertices) != 2 or o.geometry.radius > 0:
            continue
        position, rotation = o._end_pose
        a, b = o.geometry.vertices @ rotation.T + position
        normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
        h0, h1 = (before - a) @ normal, (after - a) @ normal
        crossed = np.flatnonzero(np.sign(h0) * np.sign(h1) < 0)
        for k in crossed:               # pymunk decides whether the straight move met the segment
            count += o.shape.segment_query(tuple(before[k]), tuple(after[k])) is not None
    return count


def one_spring_scene():
    """The paper's scene cut to one free point on one horizontal spring (km = 1, mass 1, no
    gravity): its period is 2 pi sqrt(m / km)."""
    import sim2d
    return sim2d.load_scene("paper-5x5").replace(rows=2, cols=2, absent=[[1, 0], [1, 1]], gravity=[0.0, 0.0],
                                                 dt=0.001)


def stretch_and_let_go(live, amount=0.1):
    """Pull the free point of :func:`one_spring_scene` out by ``amount`` with the hand, hold it
    there half a second (the hand's damping settles it), and let go."""
    live.grab((0, 1), live.state.x[0, 1])
    live.move(live.state.x[0, 1] + [amount, 0.0])
    live.step(500)
    live.release()


def period_along_x(live, point=(0, 1), periods=4) -> float:
    """The mean period [s] of a point's oscillation along x, from the times its velocity turns
    from negative to positive, stepping the live run one dt at a time."""
    crossings, last = [], live.state.v[point][0]
    for _ in range(100_000):
        if len(crossings) == periods + 1:
            break
        assert live.step(1) == 1, live.blow_up
        v = live.state.v[point][0]
        if last < 0 <= v:
            crossings.append(live.state.t)
        last = v
    return float(np.mean(np.diff(crossings)))


def sim2d_command(*args, env=None, timeout=120, cwd=None):
    """Run the sim2d command line in a new process (-P: the installed package, not the source tree)."""
    return subprocess.run([sys.executable, "-P", "-m", "sim2d", *args], capture_output=True, text=True,
                          env=env, timeout=timeout, cwd=cwd)


def no_display_env() -> dict:
    """The environment without a display (nor a backend chosen for one)."""
    return {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MPLBACKEND")}
