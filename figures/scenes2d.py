"""The 2D scenes with pymunk bodies: a GIF and a PNG of each, and how deep points get inside.

drape-ball, net-catch, stairs and paddle (``sim2d list``), each run with its shipped values:
``<scene>.gif`` (the whole run, real time, small enough for the README) and ``<scene>.png``
(four moments). For each scene it also prints, over every step of the run, the deepest any
point was inside an obstacle when the step's motion was done (before the contact pass) and
the deepest after it (what the run keeps). A wall of radius 0 has no inside: there, "before"
is how far past it a point's motion took it within the step, which the swept test undid, and
the last column counts the points that went through one from the end of a step to the next.

Run:  python figures/scenes2d.py                  (about a minute)
      python figures/scenes2d.py stairs --outdir /tmp --duration 1
"""

import argparse
import sys
from pathlib import Path

import numpy as np

import sim2d
from sim3d.core.constraints import Contacts
from sim3d.core.grid import planes

SCENES = ("drape-ball", "net-catch", "stairs", "paddle")
HERE = Path(__file__).resolve().parent


class DepthMeter(Contacts):
    """A model's contact pass that measures how deep points are before and after it."""

    def __init__(self, contacts: Contacts):
        vars(self).update(vars(contacts))
        self.before = self.after = 0.0
        self.through = 0
        self._last = None

    def _deepest(self, obstacles, start, points) -> float:
        deepest = 0.0
        for o in obstacles:
            deepest = max(deepest, -o.query(points)[0].min())
            if start is not None:        # past a thin wall: how far the end is behind where it entered
                hit, placed, normal, _ = o.sweep(start, points)
                if hit.any():
                    deepest = max(deepest, float(np.max(np.einsum("ij,ij->i", placed - points[hit], normal))) - o.skin)
        return deepest

    def apply(self, x, v, dt, t, contact):
        points, obstacles = planes(x).T.copy(), contact.obstacles
        start = self._start(points, planes(v).T, dt, t, contact)
        self.before = max(self.before, self._deepest(obstacles, start, points))
        super().apply(x, v, dt, t, contact)
        now = planes(x).T.copy()
        self.after = max(self.after, self._deepest(obstacles, None, now))
        if self._last is not None:
            walls = [o for o in obstacles if len(o.geometry.vertices) == 2 and o.geometry.radius == 0]
            self.through += sum(_through(wall, self._last, now) for wall in walls)
        self._last = now


def _through(wall, before, after) -> int:
    """How many points went from one side of a thin wall to the other, through it."""
    position, rotation = wall._end_pose
    a, b = wall.geometry.vertices @ rotation.T + position
    normal = np.array([a[1] - b[1], b[0] - a[0]])
    h0, h1 = (before - a) @ normal, (after - a) @ normal
    crossing = h0 * h1 < 0
    t = h0[crossing] / (h0[crossing] - h1[crossing])
    where = before[crossing] + t[:, None] * (after[crossing] - before[crossing])
    along = (where - a) @ (b - a) / ((b - a) @ (b - a))
    return int(np.sum((along >= 0) & (along <= 1)))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", default=SCENES, help="which scenes (default: all four)")
    parser.add_argument("--outdir", type=Path, default=HERE, help="where to write (default: next to this script)")
    parser.add_argument("--frames", type=int, default=60, help="most frames in each GIF")
    parser.add_argument("--duration", type=float, help="simulated time [s] (default: each scene's own)")
    args = parser.parse_args(argv)
    try:
        if not args.outdir.is_dir():
            raise sim2d.SimulationError(f"--outdir {args.outdir} is not a directory")
        print("| scene | steps | deepest before contact [m] | deepest after [m] | through a thin wall |")
        print("|---|---:|---:|---:|---:|")
        for name in args.scenes:
            scene = sim2d.load_scene(name)
            scene = scene.replace(duration=args.duration) if args.duration else scene
            model = sim2d.build_model(scene)
            meter = model.contacts = DepthMeter(model.contacts)      # measures as it goes
            run = sim2d.simulate(scene, model)
            end = run.t[-1]
            times = [0.0, end / 4, end / 2, end]
            sim2d.save_png(run, args.outdir / f"{name}.png", times, size=3.2, dpi=80)
            sim2d.save_gif(run, args.outdir / f"{name}.gif", fps=15, max_frames=args.frames, size=4.0, dpi=70,
                           colors=32)
            print(f"| `{name}` | {scene.step_count} | {meter.before:.2g} | {meter.after:.2g} | {meter.through} |")
        print(f"\nwrote {', '.join(args.scenes)} (.png and .gif) in {args.outdir}")
    except sim2d.SimulationError as error:
        print(f"scenes2d: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
