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


def test_saved_energies_match_their_definitions_at_every_sample(paper):
    """Kinetic and gravitational energy recomputed from the saved x and v; elastic and
    curvature energy from their closed forms on the saved positions, by a fresh model."""
    scene = paper.replace(duration=5.0, kc=0.1, damping=0.05)
    run = sim2d.simulate(scene)
    g = np.array(scene.gravity)
    np.testing.assert_allclose(run.energy["kinetic"], 0.5 * scene.mass * (run.v**2).sum(axis=(1, 2, 3)), rtol=1e-12)
    np.testing.assert_allclose(run.energy["gravitational"], -scene.mass * (run.x @ g).sum(axis=(1, 2)), rtol=1e-12)
    model = sim2d.build_model(scene)
    for k in (10, 30, -1):
        e = model.energies(run.x[k], run.v[k])
        assert e["elastic"] == pytest.approx(run.energy["elastic"][k], rel=1e-12)
        assert e["curvature"] == pytest.approx(run.energy["curvature"][k], rel=1e-12)
    assert run.energy["curvature"][-1] > 0 and run.energy["elastic"][-1] > 0


def test_damping_drains_energy(paper):
    """The total falls by more than half the undamped swing's kinetic energy; sample to
    sample it may wobble up only by the scheme's own energy error (the undamped run's)."""
    undamped = sim2d.simulate(paper.replace(duration=60.0))
    run = sim2d.simulate(paper.replace(duration=60.0, damping=0.2))
    total = run.energy["total"]
    assert total[-1] < total[0] - 0.5 * _swing(undamped)
    wobble = np.abs(undamped.energy["total"] - undamped.energy["total"][0]).max()
    assert np.diff(total).max() < wobble
