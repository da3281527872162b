"""The paper's 3D scenes: a GIF and a three-moment PNG of each, next to this script.

towel-nail, curtain, flag, tablecloth, sheet-on-sphere and fold (``sim3d list``), each run with its
shipped values and drawn with its own camera: ``<scene>.gif`` (the whole run, real time, small
enough for the README) and ``<scene>.png`` (start, middle, end).

Run:  python figures/scenes3d.py                  (about two minutes)
      python figures/scenes3d.py flag --outdir /tmp
"""

import argparse
import sys
from pathlib import Path

import sim3d

SCENES = ("towel-nail", "curtain", "flag", "tablecloth", "sheet-on-sphere", "fold")
HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", default=SCENES, help="which scenes (default: all six)")
    parser.add_argument("--outdir", type=Path, default=HERE, help="where to write (default: next to this script)")
    parser.add_argument("--frames", type=int, default=45, help="most frames in each GIF")
    args = parser.parse_args(argv)
    try:
        if not args.outdir.is_dir():
            raise sim3d.SimulationError(f"--outdir {args.outdir} is not a directory")
        for name in args.scenes:
            run = sim3d.simulate(sim3d.load_scene(name))
            end = run.t[-1]
            sim3d.save_png(run, args.outdir / f"{name}.png", [0.0, end / 2, end], size=3.2, dpi=80)
            sim3d.save_gif(run, args.outdir / f"{name}.gif", fps=15, max_frames=args.frames, size=4.0, dpi=70,
                           colors=32)
            print(f"wrote {args.outdir / name}.png and .gif")
    except sim3d.SimulationError as error:
        print(f"scenes3d: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
