"""The lessons in examples/ run from top to bottom and show what they teach (nbclient)."""

import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """Each lesson run once, in an empty folder of its own: (notebook, folder) by name."""
    runs = {}

    def run(name):
        if name not in runs:
            folder = tmp_path_factory.mktemp(Path(name).stem)
            notebook = nbformat.read(EXAMPLES / name, as_version=4)
            NotebookClient(notebook, timeout=600, kernel_name="python3",
                           resources={"metadata": {"path": str(folder)}}).execute()
            runs[name] = notebook, folder
        return runs[name]
    return run


def test_there_are_three_lessons():
    assert [p.name for p in NOTEBOOKS] == ["1-figure3.ipynb", "2-integrators.ipynb", "3-obstacles.ipynb"]


@pytest.mark.parametrize("name", [p.name for p in NOTEBOOKS])
def test_each_lesson_runs_and_every_code_cell_shows_its_result(name, executed):
    notebook, folder = executed(name)
    cells = [cell for cell in notebook.cells if cell.cell_type == "code"]
    for cell in cells:
        assert cell.outputs, f"no output from: {cell.source[:60]}"
        assert not [o for o in cell.outputs if o.output_type == "error"], cell.source[:60]
    shown = [kind for cell in cells for o in cell.outputs for kind in o.get("data", {})]
    assert "text/html" in shown, "an animation of a run"
    assert list(folder.iterdir()) == [], "a lesson writes no files"


def _printed(notebook) -> str:
    return "".join(o.get("text", "") for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs)


def test_the_integrators_lesson_shows_what_it_claims(executed):
    printed = _printed(executed("2-integrators.ipynb")[0])
    gains = {line.split()[0]: float(line.split()[-2]) for line in printed.splitlines() if "minus at the start" in line}
    assert gains["forward"] > 100 * abs(gains["semi-implicit"]), "forward Euler gains, the paper's method does not"
    assert "dt = 0.9 x the limit: bounded" in printed and "dt = 1.1 x the limit: paper-5x5: the run blew up" in printed


def test_the_obstacles_lesson_shows_coulombs_law(executed):
    printed = _printed(executed("3-obstacles.ipynb")[0])
    for line in (line for line in printed.splitlines() if line.startswith("mu = ")):
        speed, block = (float(value) for value in re.findall(r"(-?[\d.]+) m/s", line))
        assert speed == pytest.approx(block, abs=1e-6), line
