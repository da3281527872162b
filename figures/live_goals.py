"""The live window's goals, measured: every shipped scene of up to 32 x 32 points played by
`view SCENE --frames 300`, the 64 x 64 cloths and `stiff-drape`, against the same scene's bare
compiled step. Prints a Markdown table.

For each scene: the window's frames a second and real-time factor (its own closing line), and
the bare step's real-time factor over the same simulated time (a run of that long less a run of
0.01 s, as `run` makes them). The goals (issue 24): a scene whose bare step keeps
real time plays at >= 0.95x real time and >= 30 fps (`paper-5x5` and `paper-5x5-3d` at >= 60
fps); one whose bare step cannot reaches >= 90 % of it; 64 x 64 cloths >= 30 fps and >= 0.5x.
With ``--busy``, a second program keeps one core busy: the goal is then > 20 fps and a window
that says it is behind.

    xvfb-run -s "-screen 0 1280x720x24" python figures/live_goals.py [--busy] [--only drape,paper-5x5]

(Without a DISPLAY it starts its own Xvfb on :97.)
"""

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import sim2d
import sim3d
from sim3d.core.scene import scene_names

FRAMES = 300
#: Scenes of more points than this are left out, but for the ones below.
MOST_POINTS = 32 * 32
LARGER = [("sim2d", "hanging-cloth", ["rows=64", "cols=64"]), ("sim3d", "drape", ["rows=64", "cols=64"]),
          ("sim3d", "stiff-drape", [])]
SUMMARY = re.compile(r"(\d+) frames in ([\d.]+) s \(([\d.]+) fps\), simulated ([\d.e+-]+) s \(([\d.]+)× real time\)"
                     r"(; said it was behind in (\d+) frames)?")


def bare_real_time(front_end, scene, seconds: float) -> float:
    """The bare compiled step's real-time factor over the first ``seconds`` of the scene (the
    time the window played): a run of that long less a run of a few steps, as `run` makes them."""
    few = 4 * scene.dt
    front_end.simulate(scene.replace(duration=few))          # compiled, and cached
    start = time.perf_counter()
    front_end.simulate(scene.replace(duration=few))
    short = time.perf_counter() - start
    seconds = max(seconds, 0.5)
    start = time.perf_counter()
    front_end.simulate(scene.replace(duration=seconds))
    return (seconds - few) / max(time.perf_counter() - start - short, 1e-9)


def window(prog: str, name: str, sets: list[str]) -> dict:
    args = [str(Path(sys.executable).parent / prog), "view", name, "--frames", str(FRAMES)]
    for kv in sets:
        args += ["--set", kv]
    result = subprocess.run(args, capture_output=True, text=True, timeout=900)
    match = SUMMARY.search(result.stdout)
    if match is None:
        raise SystemExit(f"{prog} view {name}: {result.stderr.strip() or result.stdout.strip()}")
    return {"fps": float(match[3]), "simulated": float(match[4]), "real_time": float(match[5]),
            "behind": int(match[7] or 0)}


def cases(only):
    for prog, front_end in (("sim2d", sim2d), ("sim3d", sim3d)):
        for name in scene_names(front_end.FRONT_END.scene_dir if hasattr(front_end, "FRONT_END")
                                else Path(front_end.__file__).parent / "scenes"):
            scene = front_end.load_scene(name)
            if scene.rows * scene.cols <= MOST_POINTS and name != "stiff-drape":
                yield prog, name, []
    yield from LARGER


def goal(prog, name, sets, bare, busy) -> tuple[str, callable]:
    if busy:
        return "> 20 fps, says behind", lambda w: w["fps"] > 20 and (w["behind"] > 0 or w["real_time"] >= 0.95)
    if sets:
        return ">= 30 fps, >= 0.5x", lambda w: w["fps"] >= 30 and w["real_time"] >= 0.5
    if name == "stiff-drape":
        return "reported", lambda w: None
    fps = 60 if name.startswith("paper-5x5") else 30
    if bare < 1.0:
        return f">= 90 % of bare, >= {fps} fps", lambda w: w["real_time"] >= 0.9 * bare and w["fps"] >= fps
    return f">= 0.95x, >= {fps} fps", lambda w: w["real_time"] >= 0.95 and w["fps"] >= fps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--busy", action="store_true", help="a second program keeps one core busy")
    parser.add_argument("--only", help="comma-separated scene names")
    args = parser.parse_args()
    only = set(args.only.split(",")) if args.only else None
    xvfb = None
    if not os.environ.get("DISPLAY"):
        xvfb = subprocess.Popen(["Xvfb", ":97", "-screen", "0", "1280x720x24"], stderr=subprocess.DEVNULL)
        os.environ["DISPLAY"] = ":97"
        time.sleep(1.0)
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if args.busy else None
    front_ends = {"sim2d": sim2d, "sim3d": sim3d}
    print("| scene | points | window fps | window real time | bare step real time | window / bare | goal | met |")
    print("|---|---:|---:|---:|---:|---:|---|---|")
    try:
        for prog, name, sets in cases(only):
            if only and name not in only:
                continue
            scene = front_ends[prog].load_scene(name)
            for kv in sets:
                key, value = kv.split("=")
                scene = scene.replace(**{key: int(value)})
            w = window(prog, name, sets)
            bare = bare_real_time(front_ends[prog], scene, w["simulated"])
            text, met = goal(prog, name, sets, bare, args.busy)
            verdict = met(w)
            label = f"{prog} {name}" + (f" {' '.join(sets)}" if sets else "")
            print(f"| {label} | {scene.rows * scene.cols} | {w['fps']:.1f} | {w['real_time']:.2f}× | {bare:.2f}× | "
                  f"{w['real_time'] / min(bare, 1.0):.2f} | {text} | "
                  f"{'—' if verdict is None else 'yes' if verdict else '**no**'} |", flush=True)
    finally:
        if busy is not None:
            busy.kill()
        if xvfb is not None:
            xvfb.kill()


if __name__ == "__main__":
    main()
