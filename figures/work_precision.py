"""Work-precision diagrams: wall time of a whole run against its error, one curve per
integrator over a ladder of dt, for three scenes (see sim3d.apps.bench for how error is measured).

Writes, next to this script: ``work_precision.png`` (log-log, one panel per scene) and
``work_precision.md`` (the same numbers as tables, with the machine noted).

Scenes: the paper's 5 x 5 net (30 s), a stiff 2D cloth (20 x 20, km = 1000) and a 3D drape
with curvature springs (32 x 32). Timings are medians of 3 runs.

Run:  python figures/work_precision.py            (about 12 minutes)
      python figures/work_precision.py --quick --outdir /tmp   (a tiny ladder, for a check)
"""

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

import sim2d  # noqa: E402
import sim3d  # noqa: E402
from sim3d.apps.bench import format_table, ladder, machine, work_precision  # noqa: E402
from sim3d.core.atomic import atomic_path  # noqa: E402
from sim3d.core.integrators import INTEGRATORS  # noqa: E402

HERE = Path(__file__).resolve().parent
#: scene, loader, coarsest dt, rungs
CASES = [("paper-5x5", sim2d.load_scene, 0.2, 6), ("stiff-cloth", sim2d.load_scene, 1 / 30, 7),
         ("drape", sim3d.load_scene, 0.004, 5)]
MARKERS = dict(zip(INTEGRATORS, "ovs^DP"))
COLOURS = {name: f"C{k}" for k, name in enumerate(INTEGRATORS)}   # the same in every panel


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", type=Path, default=HERE, help="where to write (default: next to this script)")
    parser.add_argument("--quick", action="store_true", help="short runs and a 2-rung ladder (for tests)")
    args = parser.parse_args(argv)
    if not args.outdir.is_dir():
        print(f"work_precision: error: --outdir {args.outdir} is not a directory", file=sys.stderr)
        return 2
    fig, axes = plt.subplots(1, len(CASES), figsize=(5 * len(CASES), 4.4), layout="constrained")
    tables = [f"# Work-precision\n\nMeasured on {machine()}; regenerate with `python figures/work_precision.py`.\n"]
    for ax, (name, load, coarsest, rungs) in zip(axes, CASES):
        scene = load(name)
        if args.quick:
            scene, rungs = scene.replace(duration=4 * coarsest), 2
        rows, ref = work_precision(scene, dts=ladder(scene, rungs, coarsest), repeat=1 if args.quick else 3)
        tables.append(format_table(scene, rows, ref) + "\n")
        for integrator in INTEGRATORS:
            ok = [r for r in rows if r.integrator == integrator and r.seconds is not None]
            if ok:
                ax.loglog([r.seconds for r in ok], [r.max_error for r in ok], marker=MARKERS[integrator],
                          color=COLOURS[integrator], label=integrator)
        ax.set_title(f"{name} ({scene.rows}x{scene.cols}, {scene.dim}D, {scene.duration:g} s)")
        ax.set_xlabel("wall time of the run [s]")
        ax.set_ylabel("largest error [grid spacings]")
        ax.grid(True, which="both", alpha=0.3)
        print(f"{name}: done", flush=True)
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle("Speed against error: each point is a whole run at one dt (missing points blew up)")
    png, md = args.outdir / "work_precision.png", args.outdir / "work_precision.md"
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    with atomic_path(md) as tmp:
        tmp.write_text("\n".join(tables))
    print(f"wrote {png}\nwrote {md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
