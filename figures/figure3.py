"""Figure 3 of the paper: three moments of the deformation of a 5 x 5 surface hung by one point.

Runs the shipped scene ``paper-5x5`` (km = 1, mass 1, kc = 0, fixed by its top-left corner,
the paper's semi-implicit Euler; g = 0.1 m/s^2 and r = 1 m, our choice, see the scene file)
and writes, next to this script whatever the current folder:

- ``figure3.png``: the three moments side by side, each titled with its time: at rest, fully
  stretched at the bottom of the swing, at the far end of the swing;
- ``figure3.gif``: the whole motion, at three times real time.

Run:  python figures/figure3.py            (about 5 s)
      python figures/figure3.py --help     (smaller or elsewhere, e.g. for a quick check)
"""

import argparse
import sys
from pathlib import Path

import sim2d

#: The three moments [s]: at rest; stretched most, at the bottom of the swing; the far end.
TIMES = (0.0, 13.0, 27.0)
HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", type=Path, default=HERE, help="where to write (default: next to this script)")
    parser.add_argument("--dpi", type=int, default=100, help="resolution of the PNG (the GIF uses 3/5 of it)")
    parser.add_argument("--frames", type=int, default=150, help="most frames in the GIF")
    args = parser.parse_args(argv)
    if not args.outdir.is_dir():
        print(f"figure3: error: --outdir {args.outdir} is not a directory", file=sys.stderr)
        return 2

    scene = sim2d.load_scene("paper-5x5")
    run = sim2d.simulate(scene)
    # the physical check the figure rests on: the paper's scheme keeps the energy bounded
    drift = abs(run.energy["total"] - run.energy["total"][0]).max()
    print(f"{scene.name}: {scene.step_count} steps, energy drift {drift:.2g} J "
          f"(largest kinetic energy {run.energy['kinetic'].max():.3g} J)")

    png, gif = args.outdir / "figure3.png", args.outdir / "figure3.gif"
    title = (f"Figure 3: a {scene.rows} x {scene.cols} surface, km = {scene.km:g}, mass {scene.mass:g}, "
             f"kc = {scene.kc:g}, fixed by one point (g = {-scene.gravity[1]:g} m/s^2, r = {scene.spacing:g} m)")
    sim2d.save_png(run, png, TIMES, dpi=args.dpi, title=title)
    # 100 frames in 32 colours: small enough to commit and show in the README
    sim2d.save_gif(run, gif, speed=3.0, fps=10, max_frames=args.frames, dpi=max(20, args.dpi * 3 // 5), colors=32)
    print(f"wrote {png}\nwrote {gif}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
