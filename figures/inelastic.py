"""Springs that yield and break: the shipped ``tear`` (3D) and ``yield-strip`` (2D) scenes, a
GIF and a PNG of each, and what their springs did.

``tear``: a sheet hung by its two top corners with a heavy hem; its springs yield at a strain
of 0.25 and break at 0.5. ``yield-strip``: a strip fixed by its top row and thrown downwards;
its springs yield at 0.1, and it is left longer. For each, the script prints how many springs
broke and when the first did, and the energy plastic flow and the broken springs took; for the
strip, its length at the start, at its longest and at the end, and its springs' rest lengths
at the start and at the end.

Run:  python figures/inelastic.py                  (about twenty seconds)
      python figures/inelastic.py --outdir /tmp
"""

import argparse
import sys
from pathlib import Path

import numpy as np

import sim2d
import sim3d
from sim3d.core.grid import spring_families
from sim3d.core.trajectory import spring_arrays

HERE = Path(__file__).resolve().parent


def report(run) -> None:
    """What the springs of a run did, in a few lines."""
    e, intact = run.energy, run.springs["intact"]
    broken = intact[0].sum() - intact.sum(axis=1)
    first = f", the first at t = {run.t[np.argmax(broken > 0)]:.2f} s" if broken[-1] else ""
    print(f"{run.scene.name}: {broken[-1]} springs broke{first}; plastic flow took {e['plastic'][-1]:.4g} J, "
          f"the broken springs {e['fracture'][-1]:.4g} J, of {e['total'][0]:.4g} J at the start")


def strip_lengths(run) -> None:
    """The strip's middle column, top to bottom: its length, and its springs' rest lengths."""
    scene = run.scene
    column = run.x[:, :, scene.cols // 2, 1]
    length = column[:, 0] - column[:, -1]
    families = spring_families(scene.rows, scene.cols)
    down = [k for k, f in enumerate(families) if f.offset == (1, 0)][0]
    first = spring_arrays(run.springs["rest"][0], families)[down]
    last = spring_arrays(run.springs["rest"][-1], families)[down]
    along = np.arange(scene.cols // 2, (scene.rows - 1) * scene.cols, scene.cols)   # the middle column's springs
    print(f"  length {length[0]:.4f} m at the start, {length.max():.4f} m at its longest, {length[-1]:.4f} m at the "
          f"end ({length[-1] / length[0] - 1:+.1%}); its springs' rest lengths {first[along].sum():.4f} -> "
          f"{last[along].sum():.4f} m")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", type=Path, default=HERE, help="where to write (default: next to this script)")
    args = parser.parse_args(argv)
    try:
        if not args.outdir.is_dir():
            raise sim3d.SimulationError(f"--outdir {args.outdir} is not a directory")
        tear = sim3d.simulate(sim3d.load_scene("tear"))
        sim3d.save_png(tear, args.outdir / "tear.png", [0.0, 0.5, 0.75, 2.0], size=3.2, dpi=80)
        sim3d.save_gif(tear, args.outdir / "tear.gif", fps=15, max_frames=45, size=4.0, dpi=70, colors=32)
        report(tear)
        strip = sim2d.simulate(sim2d.load_scene("yield-strip"))
        sim2d.save_png(strip, args.outdir / "yield-strip.png", [0.0, 0.15, 0.4, 3.0], size=3.2, dpi=80)
        sim2d.save_gif(strip, args.outdir / "yield-strip.gif", fps=15, max_frames=45, size=3.0, dpi=70, colors=32)
        report(strip)
        strip_lengths(strip)
        print(f"wrote {args.outdir}/tear.png, tear.gif, yield-strip.png and yield-strip.gif")
    except sim3d.SimulationError as error:
        print(f"inelastic: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
