"""The README's and the docs' Python examples, the figure scripts and the benchmarks run as a user runs them."""

import re
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _python_blocks() -> list[tuple[str, str]]:
    """(file, code) of each Python block of the README's API section, then of docs/python-api.md."""
    readme = (ROOT / "README.md").read_text().split("## Python API", 1)[1].split("\n## ", 1)[0]
    docs = (ROOT / "docs" / "python-api.md").read_text()
    return [(name, code) for name, text in (("README.md", readme), ("docs/python-api.md", docs))
            for code in re.findall(r"```python\n(.*?)```", text, re.S)]


def test_every_python_block_of_the_api_pages_runs_and_prints_what_it_says(tmp_path, monkeypatch, capsys):
    """Each block runs on its own; a print whose comment starts with a value promises it."""
    blocks = _python_blocks()
    assert len(blocks) >= 3 and blocks[0][0] == "README.md"
    monkeypatch.chdir(tmp_path)
    for name, code in blocks:
        exec(compile(code, name, "exec"), {})
        printed = capsys.readouterr().out.splitlines()
        promises = [m.group(1) for m in re.finditer(r"^print\(.*\)[ \t]+# ([(\d][^:\n]*)", code, re.M)]
        assert len(printed) >= len(promises)
        for promise in promises:
            assert any(line.startswith(promise.strip()) for line in printed), (promise, printed)
    assert {p.name for p in tmp_path.iterdir()} == {"paper.npz", "paper.png", "paper.gif"}, "what the first one saves"


def test_figure3_script_writes_three_panels_and_an_animation(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "figure3.py"), "--outdir", str(tmp_path),
                             "--dpi", "40", "--frames", "8"], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    png = iio.imread(tmp_path / "figure3.png")
    assert png.ndim == 3 and png.shape[1] > 2.5 * png.shape[0], "three panels side by side"
    assert png.std() > 10, "not a blank picture"
    frames = iio.imread(tmp_path / "figure3.gif", index=None)
    assert 2 <= frames.shape[0] <= 9 and frames.std() > 10
    assert abs(frames[0].astype(float) - frames[-1]).mean() > 1, "the net moves between frames"


def test_figure3_script_refuses_a_missing_folder(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "figure3.py"), "--outdir", str(tmp_path / "no")],
                            capture_output=True, text=True)
    assert result.returncode == 2 and result.stderr.count("\n") == 1


def test_scaling_script_reports_every_case():
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "scaling.py"), "--sizes", "4", "8",
                             "--repeat", "1", "--budget", "0.01"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    rows = [line for line in result.stdout.splitlines() if re.match(r"\| \d+x\d+ ", line)]
    assert len(rows) == 2 * 2 * 2
    assert all(float(row.split("|")[5]) > 0 for row in rows)


def test_scenes3d_script_writes_a_gif_and_a_png(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "scenes3d.py"), "towel-nail",
                             "--outdir", str(tmp_path), "--frames", "2"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert iio.imread(tmp_path / "towel-nail.gif", index=None).shape[0] == 2
    assert iio.imread(tmp_path / "towel-nail.png").std() > 10


def test_scene_cost_script_reports_each_size():
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "scene_cost.py"), "--sizes", "8", "12",
                             "--seconds", "0.005", "--frames", "2"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    rows = [line for line in result.stdout.splitlines() if re.match(r"\| \d+x\d+ ", line)]
    assert [row.split("|")[1].strip() for row in rows] == ["8x8", "12x12"]
    shares = [float(cell.strip().rstrip("%")) for row in rows for cell in row.split("|")[5:8]]
    assert all(0 <= share <= 100 for share in shares)


def test_the_docs_pymunk_example_runs_and_prints_what_it_says(capsys):
    code = [code for _, code in _python_blocks() if "pymunk" in code][0]
    exec(compile(code, "docs/python-api.md", "exec"), {})
    promised = re.search(r"# (\(\d+, \d+, \d+\))", code).group(1)
    assert capsys.readouterr().out.splitlines()[0] == promised


def test_scenes2d_script_draws_a_scene_and_reports_its_depths(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "scenes2d.py"), "stairs", "--outdir", str(tmp_path),
                             "--frames", "6", "--duration", "0.8"], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    row = [line for line in result.stdout.splitlines() if line.startswith("| `stairs`")][0]
    assert row.split("|")[4].strip() == "0", "no point left inside"
    frames = iio.imread(tmp_path / "stairs.gif", index=None)
    assert 2 <= frames.shape[0] <= 7 and abs(frames[0].astype(float) - frames[-1]).mean() > 1


def test_obstacle_cost_script_prints_its_table():
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "obstacle_cost.py"), "--sizes", "16",
                             "--steps", "3"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "| 16x16 |" in result.stdout


def test_same_runs_script_records_and_finds_the_runs_unchanged(tmp_path):
    script = str(ROOT / "figures" / "same_runs.py")
    for action in ("record", "compare"):
        result = subprocess.run([sys.executable, script, action, str(tmp_path), "--duration", "0.02"],
                                capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
    assert result.stdout.count("bitwise the same") == len(list(tmp_path.glob("*.npz"))) >= 15


def test_live_window_script_draws_the_window_with_a_point_pinned(tmp_path):
    out = tmp_path / "live.png"
    result = subprocess.run([sys.executable, "-P", str(ROOT / "figures" / "live_window.py"), "--out", str(out)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "wrote" in result.stdout and "(60.0 fps)" in result.stdout       # its own clock: 60 frames a second
    image = iio.imread(out)
    assert image.shape[:2] == (720, 1280)                                   # a projector's size
    surface = image[int(0.15 * 720):int(0.85 * 720), int(0.01 * 1280):int(0.74 * 1280), :3].astype(int)
    pins = np.all(surface < 0x20, axis=2)                                    # the live window's pins are near black
    assert pins.sum() > 2 * 40                                               # the corner and the pinned point
