"""What the pymunk obstacles cost: the contact pass against the force evaluation, per step.

A 2 m x 2 m 2D cloth (n x n points) lies over five pymunk shapes, one of each kind: a circle,
a box, a rounded convex poly, a thin segment (radius 0) and a kinematic paddle that turns. The
cloth starts across them, so the first step pushes the points inside out, and then falls onto
them: a contact-heavy load. After a few warm-up steps, each phase of the step is timed by
wrapping the model's calls: forces (``Model.resultant``), moving the bodies
(``world.advance``: a pymunk step) and contact (``Contacts.apply``: the whole pass, compiled
on the numba backend), in rounds, a run with the compiled contact pass and one with the numpy
pass (what the numpy backend makes, and what a run with a free body sweeps one shape at a
time) in turn; medians of the rounds. The points touching are counted at the end. For
comparison, the last column is what one call of pymunk's own ``point_query`` per point per
shape costs (the way the adapter does not work), timed once over the same points.

Run:  python figures/obstacle_cost.py              (64 and 256; about a minute)
      python figures/obstacle_cost.py --sizes 32 64 128 --steps 50 --rounds 5
"""

import argparse
import sys
import time

import numpy as np

import sim2d
from sim3d.core.integrators import make_integrator
from sim3d.core.profile import Timers, force_seconds

OBSTACLES = [
    {"shape": "circle", "center": [-0.5, -1.2], "radius": 0.3, "friction": 0.3},
    {"shape": "box", "center": [0.5, -1.3], "size": [0.6, 0.3], "angle": 10.0},
    {"shape": "poly", "vertices": [[-0.9, -2.0], [-0.3, -2.0], [-0.6, -1.6]], "radius": 0.05},
    {"shape": "segment", "start": [-1.0, -2.2], "end": [3.0, -2.4], "friction": 0.2},
    {"shape": "box", "center": [1.3, -1.6], "size": [0.6, 0.05], "body": "kinematic", "pivot": [1.0, -1.6],
     "angular_velocity": 90.0},
]


def cloth(n: int):
    """The n x n cloth of side 2 m and mass 1 kg over the five shapes, with dt a quarter of the
    stable limit of its stiffest springs (which shrinks as the grid is refined)."""
    spacing, mass, km = 2.0 / (n - 1), 1.0 / n**2, 50.0
    dt = 0.25 * 2.0 / np.sqrt(12.0 * km / mass)
    return sim2d.parse_scene({
        "name": f"obstacles-{n}", "rows": n, "cols": n, "spacing": spacing, "mass": mass, "km": km,
        "damping": 0.01 * mass, "origin": [-1.0, -0.9], "dt": dt, "duration": 1.0, "obstacles": OBSTACLES},
        f"<{n} x {n}>")


def _run(n: int, compiled: bool):
    """A model and a run of the n x n cloth, with the contact pass compiled or in numpy (the
    forces compiled either way), and its integrator and timers."""
    scene = cloth(n)
    model = sim2d.build_model(scene)
    model.contacts.compiled = compiled
    timers = Timers()
    return scene, model.initial_state(), make_integrator(scene.integrator, model, timers), timers


def measure(n: int, steps: int, rounds: int, warmup: int = 5) -> dict:
    """Median times per step over ``rounds`` rounds of ``steps`` steps, the compiled run's and
    the numpy one's taken in turn (each continuing its own run)."""
    runs = {compiled: _run(n, compiled) for compiled in (True, False)}
    for scene, state, integrator, _ in runs.values():
        for _ in range(warmup):
            integrator.step(state, scene.dt)
    times = {key: [] for key in ("forces", "contact", "world", "numpy contact")}
    for _ in range(rounds):
        for compiled, (scene, state, integrator, timers) in runs.items():
            timers.clear()
            for _ in range(steps):
                integrator.step(state, scene.dt)
            if compiled:
                times["forces"].append(force_seconds(timers) / steps)
                times["contact"].append(timers["contact"].total / steps)
                times["world"].append(timers["rigid bodies"].total / steps)
            else:
                times["numpy contact"].append(timers["contact"].total / steps)
    _, state, _, _ = runs[True]
    points = state.x.reshape(-1, 2)
    touching = sum(int((o.query(points)[0] < 2 * o.skin).sum()) for o in state.contact.obstacles)
    start = time.perf_counter()
    for o in state.contact.obstacles:
        for p in points:
            o.shape.point_query((p[0], p[1]))
    naive = time.perf_counter() - start
    return {"n": n, "touching": touching, "naive": naive, **{key: float(np.median(t)) for key, t in times.items()}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 256], help="grid sizes n (n x n)")
    parser.add_argument("--steps", type=int, default=50, help="steps timed in each round at each size")
    parser.add_argument("--rounds", type=int, default=3, help="rounds, the two contact passes in turn")
    args = parser.parse_args(argv)
    print("| grid | points touching | forces [ms] | contact [ms] | contact in numpy [ms] | pymunk step [ms] "
          "| contact / forces | point_query per point [ms] |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for n in args.sizes:
        r = measure(n, args.steps, args.rounds)
        print(f"| {n}x{n} | {r['touching']:,.0f} | {1e3 * r['forces']:.2f} | {1e3 * r['contact']:.2f} | "
              f"{1e3 * r['numpy contact']:.2f} | {1e3 * r['world']:.3f} | {r['contact'] / r['forces']:.2f} | "
              f"{1e3 * r['naive']:,.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
