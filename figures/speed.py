"""How fast is the step, against what a user would write instead? Steps per second of a 3D cloth.

The case is the one the speed issue measured: an n x n sheet in 3D, 8-neighbour Hooke springs
(km = 100 N/m), angular springs (kc = 0.01 N m/rad^2), damping (0.01 kg/s), gravity, 1 kg a
point, two corners pinned, the paper's semi-implicit Euler at dt = 1 ms, float64. Contenders:

- the project, ``backend = "numpy"`` (the reference) and ``"numba"`` (on all cores, and on one);
- the peers of ``figures/peers.py`` that are installed (numba by hand, Taichi, Warp).

Each contender first runs 50 steps from the start and is compared with the numpy reference
(the largest distance of a point, in metres): a fast wrong answer is not a result. Then the
timing: ``--rounds`` rounds, each timing every contender once in turn (interleaved, so that
the machine's noise falls on all alike), each a batch of steps sized to about ``--budget``
seconds; the median is reported, and the machine's load before and after.

Run:  python figures/speed.py                       (about four minutes; prints Markdown)
      python figures/speed.py --sizes 64 128 --rounds 3 --no-peers
      python figures/speed.py --startup              (also: what a command-line run costs to start)
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sim3d.apps.bench import machine
from sim3d.core.integrators import make_integrator
from sim3d.core.model import Model
from sim3d.core.surface import Surface, grid_positions

sys.path.insert(0, str(Path(__file__).parent))
import peers  # noqa: E402

SIZES = (32, 64, 128, 256, 512)
PEER_SIZES = (64, 128, 256)
DT, CHECK_STEPS = 1e-3, 50


def cloth(n: int, backend: str = "numpy") -> Model:
    """The benchmark's sheet, n x n points, its top corners pinned."""
    down, right = np.array([0.0, -1.0, 0.0]), np.array([1.0, 0.0, 0.0])
    x = grid_positions(n, n, 1.0 / n, np.zeros(3), down, right)
    fixed = np.zeros((n, n), bool)
    fixed[0, 0] = fixed[0, -1] = True
    return Model(Surface(x, 1.0, fixed), km=100.0, kc=0.01, damping=0.01, gravity=9.81 * down, backend=backend)


class Project:
    """The project's own step, as a contender."""

    def __init__(self, model: Model, threads: int | None = None):
        self.name = f"this project, {model.backend}" + (f", {threads} thread" if threads else "")
        self.state, self.threads = model.initial_state(), threads
        self.integrator = make_integrator("semi-implicit-euler", model)

    def step(self, dt: float, count: int) -> None:
        if self.threads:
            import numba
            before = numba.get_num_threads()
            numba.set_num_threads(self.threads)
        try:
            for _ in range(count):
                self.integrator.step(self.state, dt)
        finally:
            if self.threads:
                numba.set_num_threads(before)

    def positions(self) -> np.ndarray:
        return self.state.x.reshape(-1, 3)


def contenders(n: int, with_peers: bool) -> list:
    found = [Project(cloth(n)), Project(cloth(n, "numba")), Project(cloth(n, "numba"), threads=1)]
    if with_peers:
        found += [cls(cloth(n)) for cls in peers.available().values()]
    return found


def disagreement(contender, reference: np.ndarray) -> float:
    """The largest distance [m] of a point from the reference after CHECK_STEPS steps."""
    contender.step(DT, CHECK_STEPS)
    return float(np.max(np.linalg.norm(contender.positions() - reference, axis=1)))


def steps_per_second(contender, budget: float, state: dict) -> float:
    """One timed batch; the batch size is found on the first call and kept."""
    if "batch" not in state:
        start, count = time.perf_counter(), 0
        while time.perf_counter() - start < 0.2 or count < 2:
            contender.step(DT, 1)
            count += 1
        state["batch"] = max(1, int(budget * count / (time.perf_counter() - start)))
    start = time.perf_counter()
    contender.step(DT, state["batch"])
    return state["batch"] / (time.perf_counter() - start)


def startup(scene: str = "paper-5x5-3d") -> list[tuple[str, float]]:
    """Wall time [s] of a whole short command-line run, by backend and numba cache."""
    command = [sys.executable, "-m", "sim3d", "run", scene, "--duration", "0.01", "--quiet"]
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label, backend in (("numpy backend", "numpy"), ("numba, first run on the machine (compiles)", "numba"),
                               ("numba, cached", "numba"), ("numba, cached (again)", "numba")):
            start = time.perf_counter()
            subprocess.run([*command, "--backend", backend], check=True, env=env)
            rows.append((label, time.perf_counter() - start))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=SIZES, help="grid sizes n (n x n points)")
    parser.add_argument("--peer-sizes", type=int, nargs="+", default=PEER_SIZES, help="sizes the peers run at")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds (the median is reported)")
    parser.add_argument("--budget", type=float, default=0.25, help="seconds per timed batch")
    parser.add_argument("--no-peers", action="store_true", help="time the project only")
    parser.add_argument("--startup", action="store_true", help="also time a command-line run's start")
    args = parser.parse_args(argv)
    if any(n < 2 for n in args.sizes) or args.rounds < 1 or args.budget <= 0:
        print("speed: error: sizes must be at least 2, --rounds at least 1, --budget positive", file=sys.stderr)
        return 2
    found = [cls.name for cls in peers.available().values()]
    missing = [cls.name for key, (cls, _) in peers.PEERS.items() if key not in peers.available()]
    print(f"Steps per second of the 3D cloth on {machine()}; load average {os.getloadavg()[0]:.2f} at the start.")
    print(f"Peers found: {', '.join(found) or 'none'}" + (f"; not installed: {', '.join(missing)}" if missing else ""))
    print()
    print("| grid | contender | steps/s | ns per point and step | × numpy | differs from numpy by |")
    print("|---:|---|---:|---:|---:|---:|")
    for n in args.sizes:
        reference = Project(cloth(n))
        reference.step(DT, CHECK_STEPS)
        field = contenders(n, not args.no_peers and n in args.peer_sizes)
        errors = [disagreement(c, reference.positions()) for c in field]
        states, speeds = [{} for _ in field], [[] for _ in field]
        for _ in range(args.rounds):
            for contender, state, speed in zip(field, states, speeds):
                speed.append(steps_per_second(contender, args.budget, state))
        medians = [statistics.median(s) for s in speeds]
        for contender, median, error in zip(field, medians, errors):
            print(f"| {n}×{n} | {contender.name} | {median:,.0f} | {1e9 / (median * n * n):.0f} | "
                  f"{median / medians[0]:.2f} | {error:.1e} m |", flush=True)
    print(f"\nLoad average {os.getloadavg()[0]:.2f} at the end.")
    if args.startup:
        print("\n| a 0.01 s run of paper-5x5-3d from the shell | wall time |\n|---|---:|")
        for label, seconds in startup():
            print(f"| {label} | {seconds:.2f} s |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
