"""The stability guard's frequency estimate against normal modes, and against real blow-ups."""

import numpy as np
import pytest

import sim2d
from sim3d.core.model import Model
from sim3d.core.stability import stability
from sim3d.core.surface import Surface

K, M = 3.0, 0.5


def _chain(n, dim=2):
    """n + 2 masses in a row, the two ends fixed: a fixed-fixed chain of n free masses."""
    x = np.zeros((1, n + 2, dim))
    x[0, :, 0] = np.arange(n + 2)
    fixed = np.zeros((1, n + 2), bool)
    fixed[0, [0, -1]] = True
    return Model(Surface(x, M, fixed), km=K, gravity=0.0, backend="numpy")


@pytest.mark.parametrize("n", [1, 4, 9])
def test_highest_frequency_of_a_chain_is_its_highest_normal_mode(n, dim):
    omega = stability(_chain(n, dim)).omega
    exact = 2 * np.sqrt(K / M) * np.sin(n * np.pi / (2 * (n + 1)))
    assert omega == pytest.approx(exact, rel=1e-5)


def test_gershgorin_bounds_the_frequency_from_above_loosely():
    for scene in ("paper-5x5", "hanging-cloth", "floor-drop"):
        limit = stability(sim2d.build_model(sim2d.load_scene(scene)))
        assert 1.0 <= limit.gershgorin / limit.omega < 2.0


def _chain_scene(dt, integrator):
    return sim2d.parse_scene(dict(rows=2, cols=8, km=K, mass=M, gravity=[0.0, 0.0], fixed=[[0, 0], [1, 7]],
                            dt=dt, duration=600 * dt, integrator=integrator, sample_every=10 * dt))


def _perturbed_run(scene):
    model = sim2d.build_model(scene)
    model.surface.positions[...] += 0.01 * np.random.default_rng(3).standard_normal(model.surface.positions.shape)
    model.surface.positions[model.surface.fixed] = sim2d.build_model(scene).surface.positions[model.surface.fixed]
    return sim2d.simulate(scene, model)


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet", "rk4"])
def test_just_below_the_predicted_limit_is_stable_and_just_above_blows_up(integrator):
    bound = stability(sim2d.build_model(_chain_scene(0.1, integrator))).max_dt(integrator)
    run = _perturbed_run(_chain_scene(0.97 * bound, integrator))
    assert np.abs(run.x - run.x[0]).max() < 0.2
    with pytest.raises(sim2d.BlowUpError, match=f"largest stable dt for {integrator} is about {bound:.3g} s"):
        _perturbed_run(_chain_scene(1.05 * bound, integrator))


def test_on_a_hanging_cloth_the_limit_holds_within_its_measured_tightness():
    """Gravity stretches the cloth, which stiffens it: here runs blow up at about 0.9 of the
    limit predicted at rest (measured by bisection: 0.904). 0.8 of it is safe, 1.1 is not."""
    scene = sim2d.load_scene("hanging-cloth")
    bound = stability(sim2d.build_model(scene)).max_dt(scene.integrator)
    sim2d.simulate(scene.replace(dt=0.8 * bound, duration=1.0, sample_every=0.05))
    with pytest.raises(sim2d.BlowUpError):
        sim2d.simulate(scene.replace(dt=1.1 * bound, duration=1.0, sample_every=0.05))


def test_describe_prints_the_limits(capsys):
    import sim2d.__main__
    assert sim2d.__main__.main(["describe", "paper-5x5"]) == 0
    out = capsys.readouterr().out
    assert "highest frequency 2.638 rad/s (power iteration; Gershgorin bound 4" in out
    assert "semi-implicit-euler 0.758 s" in out and "explicit-euler none" in out and "implicit-euler any" in out
