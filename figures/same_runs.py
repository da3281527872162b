"""Do the shipped scenes still run as they did? Record every shipped scene's run, then compare.

For a refactor that must not change results (or a faster kernel that must agree to round-off):
record the runs before the change, make it, and compare; the table gives, per scene, the
largest difference of times, positions, velocities, energies and rigid-body poses.

Run:  python figures/same_runs.py record DIR      (about a minute)
      python figures/same_runs.py compare DIR     (exit 1 if a difference exceeds --tolerance)
      python figures/same_runs.py compare DIR --backend numpy   (every scene on one backend)
"""

import argparse
import sys
from pathlib import Path

import numpy as np

import sim2d
import sim3d


def runs(duration: float | None, backend: str | None = None):
    """(name, run) of every shipped scene, 2D then 3D, for its own duration (or ``duration``),
    on its own backend (or ``backend``)."""
    for package in (sim2d, sim3d):
        for path in sorted(Path(package.SCENE_DIR).glob("*.toml")):
            scene = package.load_scene(path.stem)
            changes = {"duration": duration} if duration else {}
            if backend:
                changes["backend"] = backend
            yield path.stem, package.simulate(scene.replace(**changes) if changes else scene)


def arrays(run) -> dict:
    found = {"t": run.t, "x": run.x, "v": run.v, **{f"energy_{k}": e for k, e in run.energy.items()}}
    if run.poses is not None:
        found["poses"] = run.poses
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=["record", "compare"])
    parser.add_argument("folder", type=Path, help="where the recorded runs are (one .npz a scene)")
    parser.add_argument("--duration", type=float, help="simulated time [s] (default: each scene's own)")
    parser.add_argument("--tolerance", type=float, default=0.0, help="largest difference allowed (default 0)")
    parser.add_argument("--backend", choices=["numpy", "numba"], help="run every scene on it (default: its own)")
    args = parser.parse_args(argv)
    if args.action == "record":
        args.folder.mkdir(parents=True, exist_ok=True)
    elif not args.folder.is_dir():
        print(f"same_runs: error: {args.folder} is not a folder of recorded runs", file=sys.stderr)
        return 2
    worst = 0.0
    print("| scene | largest difference | where |\n|---|---:|---|")
    for name, run in runs(args.duration, args.backend):
        path = args.folder / f"{name}.npz"
        if args.action == "record":
            np.savez(path, **arrays(run))
            print(f"| `{name}` | recorded | |")
            continue
        with np.load(path) as recorded:
            now = arrays(run)
            if set(now) != set(recorded.files) or any(now[k].shape != recorded[k].shape for k in now):
                print(f"| `{name}` | not comparable | {sorted(set(now) ^ set(recorded.files)) or 'shapes'} |")
                worst = np.inf
                continue
            differences = {k: float(np.abs(now[k] - recorded[k]).max()) for k in now}
        largest = max(differences.values())
        worst = max(worst, largest)
        where = ", ".join(k for k, d in differences.items() if d > 0) or "bitwise the same"
        print(f"| `{name}` | {largest:.3g} | {where} |")
    return 1 if worst > args.tolerance else 0


if __name__ == "__main__":
    sys.exit(main())
