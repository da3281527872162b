"""Shared helpers: small surfaces in any dimension, and finite-difference gradients."""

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


def model(rows=4, cols=5, dim=2, present=None, fixed=None, mass=1.0, **coefficients) -> Model:
    return Model(Surface(flat_grid(rows, cols, dim), mass, fixed, present), **coefficients)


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
