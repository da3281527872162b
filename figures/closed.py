"""Closed objects made of faces: the shipped ``pillow`` and ``pillow-on-sphere`` (a box with gas
inside) and ``sleeve`` (a tube) scenes, a GIF and a PNG of each, and what the gas did.

For each box the script prints the volume it encloses at the start, at its smallest and at
the end, and the gas's pressure then (Boyle's law, ``P V = p0 V0``); for the sleeve, how far its
hem fell. Then the pillow again without gas and without angular springs, which collapses.

Run:  python figures/closed.py                  (about half a minute)
      python figures/closed.py --outdir /tmp
"""

import argparse
import sys
from pathlib import Path

import numpy as np

import sim3d
from sim3d.closed import cells_of
from sim3d.core.grid import as_vector_field
from sim3d.pressure import enclosed_volume

HERE = Path(__file__).resolve().parent


def volumes(run) -> np.ndarray:
    """The volume [m^3] the run's box encloses, at each sample."""
    cells = cells_of(run.scene)
    return np.array([enclosed_volume(as_vector_field(x), cells) for x in run.x])


def report_box(run) -> None:
    v, p0 = volumes(run), run.scene.pressure
    gas = f"; the gas at {p0 * v[0] / v[-1]:.4g} Pa at the end (p0 = {p0:g} Pa)" if p0 else ""
    print(f"{run.scene.name}: volume {v[0] * 1e3:.4g} L at the start, {v.min() / v[0]:.1%} of it at its smallest, "
          f"{v[-1] / v[0]:.1%} at the end{gas}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", type=Path, default=HERE, help="where to write (default: next to this script)")
    args = parser.parse_args(argv)
    try:
        if not args.outdir.is_dir():
            raise sim3d.SimulationError(f"--outdir {args.outdir} is not a directory")
        for name, times in (("pillow", [0.0, 0.3, 0.6, 2.0]), ("pillow-on-sphere", [0.0, 0.3, 0.6, 2.0]),
                            ("sleeve", [0.0, 0.4, 0.8, 2.5])):
            run = sim3d.simulate(sim3d.load_scene(name))
            sim3d.save_png(run, args.outdir / f"{name}.png", times, size=3.2, dpi=80)
            sim3d.save_gif(run, args.outdir / f"{name}.gif", fps=15, max_frames=45, size=4.0, dpi=70, colors=32)
            if run.scene.surface == "box":
                report_box(run)
            else:
                hem = run.x[:, -1, :, 1].mean(axis=1)
                print(f"{name}: its hem fell from y = {hem[0]:.3f} m to {hem[-1]:.3f} m")
        flat = sim3d.simulate(sim3d.load_scene("pillow").replace(pressure=0.0, kc=0.0, name="pillow, no gas, kc = 0"))
        report_box(flat)
        print(f"wrote {args.outdir}/pillow.png, .gif, pillow-on-sphere.png, .gif, sleeve.png and .gif")
    except sim3d.SimulationError as error:
        print(f"closed: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
