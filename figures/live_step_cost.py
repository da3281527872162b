"""The live window's steps against the bare compiled step: what the energy ledger's books, the
hand and the window's run cost on top of the physics (no drawing).

For each scene: steps a second of the integrator alone (what `run` does), of the window's run
(`LiveRun.step`, the ledger listening), and of the window's run with a point held; the first
second of each (``--start``) is not counted: the steps are timed where a window shows them,
the contacts made. Rounds alternate, so
that a machine whose load changes shows it in every column alike.

    python figures/live_step_cost.py [--steps 400] [--rounds 2]
"""

import argparse
import time

import sim2d
import sim3d
from sim3d.apps.live import LiveRun
from sim3d.core.integrators import make_integrator
from sim3d.core.simulate import build_model

SCENES = {
    "drape": lambda: sim3d.load_scene("drape"),
    "hanging-cloth 32 x 32": lambda: sim2d.load_scene("hanging-cloth").replace(rows=32, cols=32),
    "drape-ball": lambda: sim2d.load_scene("drape-ball"),
    "tablecloth": lambda: sim3d.load_scene("tablecloth"),
    "paper-5x5": lambda: sim2d.load_scene("paper-5x5"),
    "net-catch": lambda: sim2d.load_scene("net-catch"),
    "notch-tear": lambda: sim2d.load_scene("notch-tear"),
    "flag": lambda: sim3d.load_scene("flag"),
    "pillow": lambda: sim3d.load_scene("pillow"),
    "tear": lambda: sim3d.load_scene("tear"),
    "fold": lambda: sim3d.load_scene("fold"),
    "sheet-on-sphere": lambda: sim3d.load_scene("sheet-on-sphere"),
}


def bare(scene, steps: int, start: float) -> float:
    model = build_model(scene)
    state, integrator = model.initial_state(), make_integrator(scene.integrator, model)
    for _ in range(max(20, round(start / scene.dt))):
        integrator.step(state, scene.dt)
    start = time.perf_counter()
    for _ in range(steps):
        integrator.step(state, scene.dt)
    return steps / (time.perf_counter() - start)


def live(scene, steps: int, start: float, held: bool = False) -> float:
    run = LiveRun(scene)
    run.step(max(20, round(start / scene.dt)))
    if held:
        point = (scene.rows // 2, scene.cols // 2)
        run.grab(point, run.state.x[point])
    start = time.perf_counter()
    run.step(steps)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--start", type=float, default=1.0, help="simulated seconds before the steps counted")
    parser.add_argument("--only", help="comma-separated scene names")
    args = parser.parse_args()
    print("| scene | real time needs [steps/s] | bare | window | window / bare | a point held |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, make in SCENES.items():
        if args.only and name not in args.only.split(","):
            continue
        scene = make()
        rates = {"bare": [], "live": [], "held": []}
        for _ in range(args.rounds):
            rates["bare"].append(bare(scene, args.steps, args.start))
            rates["live"].append(live(scene, args.steps, args.start))
            rates["held"].append(live(scene, args.steps, args.start, held=True))
        b, w, h = (max(rates[k]) for k in ("bare", "live", "held"))
        print(f"| {name} | {1 / scene.dt:.0f} | {b:.0f} | {w:.0f} | {w / b:.2f} | {h:.0f} |")


if __name__ == "__main__":
    main()
