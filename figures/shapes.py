"""Surfaces of any shape: the shipped ``notch-tear`` (2D, drawn by a mask of text) and
``ring-on-sphere`` (3D, drawn by a picture) scenes, a GIF and a PNG of each, and the modeller's
window on the notch-tear's design, drawn off-screen by the same code as ``sim2d model``.

``notch-tear``: a sheet hung by its top row, a slit cut into its side; its springs break at a
strain of 0.35, first at the slit's tip. ``ring-on-sphere``: a ring of cloth falls onto a ball.
The script prints where the first springs broke and how many points each surface has.

Run:  python figures/shapes.py                  (about twenty seconds)
      python figures/shapes.py --outdir /tmp
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import sim2d
import sim3d
from sim3d.apps.modeller import Design, Modeller
from sim3d.core.grid import spring_families
from sim3d.core.trajectory import spring_arrays

HERE = Path(__file__).resolve().parent


def first_broken(run) -> str:
    """The points at the ends of the springs that broke first, and when."""
    scene, intact = run.scene, run.springs["intact"]
    k = int(np.argmax(intact.sum(axis=1) < intact[0].sum()))
    families = spring_families(scene.rows, scene.cols)
    ends = set()
    for family, broken in zip(families, spring_arrays(intact[0] & ~intact[k], families)):
        for n in np.flatnonzero(broken):
            ends.update({divmod(int(n), scene.cols), divmod(int(n) + family.shift, scene.cols)})
    return f"t = {run.t[k]:.2f} s, between points {', '.join(f'[{i}, {j}]' for i, j in sorted(ends))}"


def modeller_window(path: Path) -> None:
    """The modeller on the notch-tear's design, as ``sim2d model notch.toml --from notch-tear`` opens it."""
    figure = Figure(figsize=(8.0, 6.2), dpi=90)
    FigureCanvasAgg(figure)
    modeller = Modeller(Design(sim2d.load_scene("notch-tear"), name="notch"), figure, "notch.toml")
    modeller.say("saved notch.toml")
    figure.savefig(path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", type=Path, default=HERE, help="where to write (default: next to this script)")
    args = parser.parse_args(argv)
    try:
        if not args.outdir.is_dir():
            raise sim3d.SimulationError(f"--outdir {args.outdir} is not a directory")
        notch = sim2d.simulate(sim2d.load_scene("notch-tear"))
        sim2d.save_png(notch, args.outdir / "notch-tear.png", [0.0, 0.22, 0.35, 1.2], size=3.2, dpi=80)
        sim2d.save_gif(notch, args.outdir / "notch-tear.gif", fps=15, max_frames=45, size=3.0, dpi=70, colors=32)
        present = notch.scene.rows * notch.scene.cols - len(notch.scene.absent)
        print(f"notch-tear: {present} points; the first springs broke at {first_broken(notch)}")
        ring = sim3d.simulate(sim3d.load_scene("ring-on-sphere"))
        sim3d.save_png(ring, args.outdir / "ring-on-sphere.png", [0.0, 0.5, 2.0], size=3.2, dpi=80)
        sim3d.save_gif(ring, args.outdir / "ring-on-sphere.gif", fps=15, max_frames=45, size=4.0, dpi=70, colors=32)
        present = ring.scene.rows * ring.scene.cols - len(ring.scene.absent)
        print(f"ring-on-sphere: {present} points of {ring.scene.rows} x {ring.scene.cols}")
        modeller_window(args.outdir / "modeller.png")
        print(f"wrote {args.outdir}/notch-tear.png, .gif, ring-on-sphere.png, .gif and modeller.png")
    except sim3d.SimulationError as error:
        print(f"shapes: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
