"""Energy of the paper scene: bounded with the paper's semi-implicit Euler, growing with forward Euler."""

import numpy as np
import pytest

import sim2d


@pytest.fixture(scope="module")
def paper():
    return sim2d.load_scene("paper-5x5")


def _swing(trajectory):
    """The scale of the motion: the largest kinetic energy reached."""
    return trajectory.energy["kinetic"].max()


def test_energy_of_the_undamped_paper_scene_stays_bounded(paper):
    run = sim2d.simulate(paper.replace(duration=300.0))     # ~5 swings, 30 000 steps
    total = run.energy["total"]
    drift = np.abs(total - total[0]).max()
    assert drift < 0.01 * _swing(run)
    # bounded, not drifting: the last 100 s wander no further than the first 100 s
    third = total.size // 3
    assert np.abs(total[-third:] - total[0]).max() < 2 * np.abs(total[:third] - total[0]).max()


def test_forward_euler_visibly_gains_energy(paper):
    semi = sim2d.simulate(paper.replace(duration=100.0))
    forward = sim2d.simulate(paper.replace(duration=100.0, integrator="explicit-euler"))
    gain = forward.energy["total"][-1] - forward.energy["total"][0]
    semi_drift = np.abs(semi.energy["total"] - semi.energy["total"][0]).max()
    assert gain > 0.2 * _swing(semi)      # measured: 27% of the swing's kinetic energy in 100 s
    assert gain > 20 * semi_drift
    assert np.all(np.diff(forward.energy["total"][::50]) > 0), "it gains on every stretch of the run"


def test_energy_kinds_add_up_to_the_total(paper):
    run = sim2d.simulate(paper.replace(duration=5.0, kc=0.1, damping=0.05))
    kinds = ["kinetic", "gravitational", "elastic", "curvature"]
    np.testing.assert_allclose(sum(run.energy[k] for k in kinds), run.energy["total"])
    assert run.energy["curvature"][-1] > 0 and run.energy["elastic"][-1] > 0


def test_damping_only_ever_removes_energy(paper):
    run = sim2d.simulate(paper.replace(duration=60.0, damping=0.2))
    total = run.energy["total"]
    assert total[-1] < total[0] - 0.5 * _swing(sim2d.simulate(paper.replace(duration=60.0)))
    assert np.all(np.diff(total) < 1e-3 * np.abs(total).max())
