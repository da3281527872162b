"""Speed against error, measured: the bench command, the work-precision script, run --profile."""

import re
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import pytest

import sim2d
import sim2d.__main__
from sim3d.apps.bench import ladder, work_precision
from sim3d.core.integrators import INTEGRATORS

ROOT = Path(__file__).resolve().parents[1]


def test_errors_rank_the_integrators_by_order_at_the_same_dt():
    scene = sim2d.load_scene("paper-5x5").replace(duration=2.0)
    rows, ref = work_precision(scene, dts=[0.1], repeat=1)
    error = {r.integrator: r.max_error for r in rows}
    assert error["rk4"] < 0.1 * error["velocity-verlet"] < 0.01 * error["semi-implicit-euler"]
    assert ref.self_error < 1e-3 * min(error.values()), "the reference is far more accurate than what it measures"


def test_the_ladder_halves_from_the_coarsest_dt():
    assert ladder(sim2d.load_scene("paper-5x5"), 3, 0.2) == [0.2, 0.1, 0.05]


def test_bench_prints_a_row_per_integrator_and_dt(capsys):
    status = sim2d.__main__.main(["bench", "paper-5x5", "--duration", "2", "--rungs", "2", "--coarsest", "0.1",
                                  "--repeat", "1"])
    out = capsys.readouterr().out
    assert status == 0 and "against RK4 at dt = " in out
    rows = [line for line in out.splitlines() if re.match(r"\| [a-z0-9-]+ \| \d", line)]
    assert len(rows) == len(INTEGRATORS) * 2


def test_bench_refuses_an_unknown_integrator(capsys):
    assert sim2d.__main__.main(["bench", "paper-5x5", "--integrators", "rk4,leapfrog"]) == 2
    assert "unknown 'leapfrog'" in capsys.readouterr().err


@pytest.mark.parametrize("backend, parts", [
    ("numpy", {"gravity", "elasticity", "curvature", "damping", "spring geometry", "the rest"}),
    ("numba", {"compiled forces", "the rest"}),
])
def test_run_profile_gives_each_terms_share(backend, parts, capsys):
    assert sim2d.__main__.main(["run", "hanging-cloth", "--duration", "0.2", "--profile", "--backend", backend]) == 0
    line = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("time per term:"))
    shares = {name: float(share) for name, share in re.findall(r"([a-z ]+) (\d+)%", line.split(":", 1)[1])}
    assert parts <= {name.strip() for name in shares}
    assert 95 <= sum(shares.values()) <= 105


def test_work_precision_script_writes_a_diagram_and_tables(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "figures" / "work_precision.py"), "--quick",
                             "--outdir", str(tmp_path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert iio.imread(tmp_path / "work_precision.png").std() > 10
    tables = (tmp_path / "work_precision.md").read_text()
    assert tables.count("| integrator |") == 3 and "Measured on" in tables


def test_the_energy_drift_does_not_depend_on_where_the_origin_is():
    scene = sim2d.load_scene("paper-5x5").replace(duration=2.0)
    moved = scene.replace(origin=[0.0, 100.0])
    (here,), _ = work_precision(scene, ["semi-implicit-euler"], [0.08], repeat=1)
    (there,), _ = work_precision(moved, ["semi-implicit-euler"], [0.08], repeat=1)
    assert there.energy_drift == pytest.approx(here.energy_drift, rel=1e-6)
    assert there.max_error == pytest.approx(here.max_error, rel=1e-6)
