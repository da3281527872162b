"""How fast is a time step? Steps per second for square grids, 2D and 3D, with and without
curvature springs.

Each case is a cloth pinned by its two top corners under gravity (km = 100 N/m, mass 1 kg,
dt = 1 ms, the paper's semi-implicit Euler); the timing is the median over repeats of a
batch of steps, after a warm-up, of the time step alone (no sampling, no rendering).

Run:  python figures/scaling.py                 (about a minute; prints a Markdown table)
      python figures/scaling.py --sizes 16 32 --repeat 3
"""

import argparse
import statistics
import sys
import time

import numpy as np

from sim3d.apps.bench import machine
from sim3d.core.integrators import make_integrator
from sim3d.core.model import Model
from sim3d.core.surface import Surface, grid_positions

SIZES = (16, 32, 64, 128, 256)


def cloth(n: int, dim: int, kc: float) -> Model:
    down, right = np.zeros(dim), np.zeros(dim)
    down[1], right[0] = -1.0, 1.0
    x = grid_positions(n, n, 1.0 / n, np.zeros(dim), down, right)
    fixed = np.zeros((n, n), bool)
    fixed[0, 0] = fixed[0, -1] = True
    return Model(Surface(x, 1.0, fixed), km=100.0, kc=kc, gravity=9.81 * down, backend="numpy")


def seconds_per_step(model: Model, repeat: int, budget: float) -> float:
    """Median time of one step [s]: batches sized to take about ``budget`` seconds each."""
    state, step = model.initial_state(), make_integrator("semi-implicit-euler", model)
    start = time.perf_counter()
    warm = 0
    while time.perf_counter() - start < 0.1 or warm < 3:   # warm-up, and a first estimate
        step.step(state, 1e-3)
        warm += 1
    batch = max(1, int(budget / ((time.perf_counter() - start) / warm)))
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(batch):
            step.step(state, 1e-3)
        times.append((time.perf_counter() - start) / batch)
    assert np.isfinite(state.x).all(), "the benchmark cloth blew up"
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=SIZES, help="grid sizes n (n x n points)")
    parser.add_argument("--repeat", type=int, default=5, help="batches per case (the median is reported)")
    parser.add_argument("--budget", type=float, default=0.3, help="seconds per batch")
    args = parser.parse_args(argv)
    if any(n < 2 for n in args.sizes) or args.repeat < 1 or args.budget <= 0:
        print("scaling: error: sizes must be at least 2, --repeat at least 1, --budget positive", file=sys.stderr)
        return 2
    print(f"Time step cost on {machine()}\n")
    print("| grid | points | dim | curvature | ms/step | steps/s |")
    print("|---:|---:|---:|:---:|---:|---:|")
    for n in args.sizes:
        for dim in (2, 3):
            for kc in (0.0, 0.01):
                t = seconds_per_step(cloth(n, dim, kc), args.repeat, args.budget)
                print(f"| {n}x{n} | {n * n} | {dim} | {'yes' if kc else 'no'} | {1e3 * t:.3f} | {1 / t:,.0f} |",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
