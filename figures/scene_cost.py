"""Where does the time go? Steps per second of a 3D scene at several grid sizes, and the share
of forces, obstacles (contact), the rest of the step, and rendering its GIF.

The scene keeps its size and total mass as the grid is refined: spacing and mass per point
shrink, and dt shrinks with the spacing (the fastest spring period does). Each phase is timed
by wrapping the model's force and contact calls; rendering is timed on a few GIF frames.

Run:  python figures/scene_cost.py                 (tablecloth at 32, 64, 128; about a minute)
      python figures/scene_cost.py sheet-on-sphere --sizes 24 48 --seconds 0.1
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import sim3d
from sim3d.apps import render
from sim3d.core.profile import Timers, force_seconds
from sim3d.core.simulate import build_model


def refined(scene, n: int):
    """The scene on an n x n grid of the same size and mass."""
    side = scene.spacing * (scene.cols - 1)
    total_mass = scene.mass * scene.rows * scene.cols
    factor = (scene.cols - 1) / (n - 1)
    return scene.replace(rows=n, cols=n, spacing=side / (n - 1), mass=total_mass / n**2,
                         dt=scene.dt * factor, sample_every=scene.sample_every)


def measure(scene, steps: int, frames: int) -> dict:
    model = build_model(scene)
    sim3d.simulate(scene.replace(duration=2 * scene.dt, sample_every=scene.dt), model)   # warm up (compiled code loads)
    timers = Timers()
    run_scene = scene.replace(duration=steps * scene.dt, sample_every=steps * scene.dt / frames)
    start = time.perf_counter()
    run = sim3d.simulate(run_scene, model, timers)
    total = time.perf_counter() - start
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        render.save_gif(run, Path(folder) / "cost.gif", fps=1e9, max_frames=frames)
        rendering = (time.perf_counter() - start) / run.t.size
    return {"points": scene.rows * scene.cols, "step": total / steps, "forces": force_seconds(timers) / steps,
            "contacts": (timers["contact"].total if "contact" in timers else 0.0) / steps, "frame": rendering}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", default="tablecloth", help="a 3D scene (default: tablecloth)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[32, 64, 128], help="grid sizes n (n x n)")
    parser.add_argument("--seconds", type=float, default=0.3,
                        help="simulated time timed at each size (default 0.3 s: the tablecloth lands at 0.16 s)")
    parser.add_argument("--frames", type=int, default=5, help="GIF frames timed at each size")
    args = parser.parse_args(argv)
    try:
        base = sim3d.load_scene(args.scene)
        if min(args.sizes) < 2 or args.seconds <= 0 or args.frames < 2:
            raise sim3d.SimulationError("sizes must be at least 2, --seconds positive, --frames at least 2")
        print(f"{base.name}: cost of a step and of a GIF frame\n")
        print("| grid | points | steps/s | ms/step | forces | contact | rest of step | ms/GIF frame |")
        print("|---:|---:|---:|---:|---:|---:|---:|---:|")
        for n in args.sizes:
            scene = refined(base, n)
            c = measure(scene, max(1, round(args.seconds / scene.dt)), args.frames)
            rest = c["step"] - c["forces"] - c["contacts"]
            print(f"| {n}x{n} | {c['points']} | {1 / c['step']:,.0f} | {1e3 * c['step']:.2f} | "
                  f"{c['forces'] / c['step']:.0%} | {c['contacts'] / c['step']:.0%} | {rest / c['step']:.0%} | "
                  f"{1e3 * c['frame']:.0f} |", flush=True)
    except sim3d.SimulationError as error:
        print(f"scene_cost: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
