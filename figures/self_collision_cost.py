"""What self-collision costs: a step of an n x n sheet with ``self_collision = true`` against the
same step without, from the same states, in interleaved rounds.

The sheet is the shipped ``fold`` scene made square (n x n points, 0.8 m a side, 0.25 kg),
dropped upright on the floor. It is run with self-collision to three moments (``MOMENTS``):
while it falls (no layer touches another: what finding that out costs), while it folds onto
itself on the floor and once it lies still, folded (layers on layers: what keeping them
apart costs). From each, ``--steps`` steps are
timed with the model that has self-collision and with the one that has not, alternately,
``--rounds`` times; the table gives the median of each and their ratio, and how many points
lie within the detection distance (``PROXIMITY`` beyond the thickness) of another layer.

Run:  python figures/self_collision_cost.py               (64 x 64, numba and numpy; about two minutes)
      python figures/self_collision_cost.py --sizes 32 64 128 --backends numba
"""

import argparse
import copy
import statistics
import sys
import time

import numpy as np

import sim3d
from sim3d.core.integrators import make_integrator
from sim3d.core.simulate import build_model

#: When the steps are timed [s]: while the sheet falls, while it folds onto itself on the floor,
#: and once it lies still, folded.
MOMENTS = {"falling": 0.15, "folding": 1.2, "folded, still": 3.0}


def square_fold(n: int, backend: str):
    """The fold scene on an n x n grid, 0.8 m a side and 0.25 kg, dt scaled with the spacing."""
    scene = sim3d.load_scene("fold")
    spacing = 0.8 / (n - 1)
    return scene.replace(rows=n, cols=n, spacing=spacing, mass=0.25 / n**2, origin=[-0.4, 0.9, 0.0],
                         dt=scene.dt * spacing / scene.spacing, backend=backend)


def states(scene, moments):
    """The states of a run with self-collision at each of ``moments`` [s]."""
    model = build_model(scene)
    state, step = model.initial_state(), make_integrator(scene.integrator, model)
    found = []
    for moment in moments:
        while state.t < moment - 0.5 * scene.dt:
            step.step(state, scene.dt)
        found.append(copy.deepcopy(state))
    return found


def time_steps(model, scene, start, steps) -> float:
    """Seconds a step from ``start`` (a state of the run with self-collision), on ``model``."""
    state = model.initial_state()
    state.t, state.x[...], state.v[...] = start.t, start.x, start.v
    if state.contact is not None:
        state.contact.remember(state.x, state.t)
    step = make_integrator(scene.integrator, model)
    began = time.perf_counter()
    for _ in range(steps):
        step.step(state, scene.dt)
    return (time.perf_counter() - began) / steps


def touching(model, state) -> int:
    """Points within the detection distance (``PROXIMITY`` beyond the thickness) of a triangle
    not their own (not a grid neighbour's), at
    ``state``: those the response looks at (the layers end a thickness apart)."""
    collision = model.contacts.self_collision
    x = np.ascontiguousarray(state.x.reshape(-1, 3))
    pairs, kind, *_ = collision._detect(x, x, collision.start())
    return int(np.unique(pairs[:, 0]).size)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64], help="grid sizes n (n x n)")
    parser.add_argument("--backends", nargs="+", default=["numba", "numpy"], choices=["numba", "numpy"])
    parser.add_argument("--steps", type=int, default=40, help="steps timed in a round")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds")
    args = parser.parse_args(argv)
    print("| grid | backend | moment | points near a layer | step without [ms] | step with [ms] | with / without |")
    print("|---|---|---|---:|---:|---:|---:|")
    for n in args.sizes:
        for backend in args.backends:
            scene = square_fold(n, backend)
            with_it, without = build_model(scene), build_model(scene.replace(self_collision=False))
            for label, start in zip(MOMENTS, states(scene, MOMENTS.values())):
                time_steps(with_it, scene, start, 2)                 # compiled code loads
                time_steps(without, scene, start, 2)
                on, off = [], []
                for _ in range(args.rounds):
                    on.append(time_steps(with_it, scene, start, args.steps))
                    off.append(time_steps(without, scene, start, args.steps))
                a, b = statistics.median(off), statistics.median(on)
                print(f"| {n} x {n} | {backend} | {label} | {touching(with_it, start)} | {1e3 * a:.2f} | "
                      f"{1e3 * b:.2f} | {b / a:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
