"""A model does not change during a run; a state holds all that does; terms answer one protocol."""

import pickle

import numpy as np
import pymunk
import pytest

import sim2d
import sim3d
from sim3d.core.forces.base import ForceTerm
from sim3d.core.grid import as_vector_field
from sim3d.core.integrators import make_integrator
from sim3d.wind import Wind

from helpers import model, perturbed

PROTOCOL = [name for name in ForceTerm.__annotations__] + [
    name for name in vars(ForceTerm) if not name.startswith("_") and callable(getattr(ForceTerm, name))]


@pytest.mark.parametrize("name", ["net-catch", "paddle", "paper-5x5"])
def test_a_model_simulated_twice_gives_the_same_run_twice(name):
    scene = sim2d.load_scene(name).replace(duration=0.5)
    built = sim2d.build_model(scene)
    first, second = sim2d.simulate(scene, built), sim2d.simulate(scene, built)
    np.testing.assert_array_equal(first.x, second.x)
    np.testing.assert_array_equal(first.v, second.v)
    if first.poses is not None:
        np.testing.assert_array_equal(first.poses, second.poses)


def test_two_runs_of_one_model_stepped_in_turn_share_nothing():
    """A dynamic ball, a net and contact memory: two runs interleaved step by step end exactly
    where each ends alone."""
    scene = sim2d.load_scene("net-catch")
    built = sim2d.build_model(scene)

    def start(v0):
        state = built.initial_state()
        state.v[...] = v0
        return state, make_integrator(scene.integrator, built)

    a, b = start(0.0), start(np.array([0.3, 0.0]))
    for _ in range(400):
        for state, integrator in (a, b):
            integrator.step(state, scene.dt)
    alone = start(np.array([0.3, 0.0]))
    for _ in range(400):
        alone[1].step(alone[0], scene.dt)
    np.testing.assert_array_equal(b[0].x, alone[0].x)
    assert b[0].world is not a[0].world and b[0].world.poses()[0, 1] == alone[0].world.poses()[0, 1]
    assert np.abs(a[0].x - b[0].x).max() > 1e-3, "and the two runs did differ"


def test_the_clock_counts_whole_steps_without_round_off():
    m = model(3, 3, 2, km=1.0)
    state, integrator = m.initial_state(), make_integrator("semi-implicit-euler", m)
    for _ in range(1000):
        integrator.step(state, 0.1)
    assert state.t == 1000 * 0.1          # not 0.1 added a thousand times (99.9999999999986)


def _terms(dim):
    m = model(4, 5, dim, mass=np.linspace(0.5, 2.0, 20).reshape(4, 5), km=2.0, kc=0.5, damping=0.3,
              gravity=[0.3, -1.0, 0.2][:dim])
    terms = list(m.terms)
    if dim == 3:
        terms.append(Wind([3.0, 0.0, 1.0], np.ones((4, 5), bool), gust=0.5))
    return m, terms


def test_every_force_term_answers_the_whole_protocol(dim):
    _, terms = _terms(dim)
    assert {term.name for term in terms} >= {"gravity", "elasticity", "curvature", "damping"}
    for term in terms:
        missing = [name for name in PROTOCOL if not hasattr(term, name)]
        assert not missing, (term.name, missing)


def test_each_analytic_derivative_is_the_derivative_of_its_force(dim):
    """dF/dx dx + dF/dv dv, against central differences of the term's own force."""
    m, terms = _terms(dim)
    dynamics = m.dynamics()
    rng = np.random.default_rng(dim)
    x = perturbed(m.surface.positions, 0.2, seed=dim)
    v = rng.standard_normal(x.shape)
    dx, dv = rng.standard_normal(x.shape), rng.standard_normal(x.shape)

    def force(term, x, v):
        out = np.zeros_like(x)
        springs = dynamics.springs.measure(np.asarray(_field(x)))
        term.add_force(out, x, v, 0.0, springs, term.workspace())
        return out

    h = 1e-6
    for term in terms:
        if not term.analytic_derivative:
            continue
        out = np.zeros_like(x)
        term.add_derivative(out, dx, dv, _field(x), v, 0.0, dynamics.springs.measure(_field(x)))
        expected = (force(term, _field(x + h * dx), v + h * dv) - force(term, _field(x - h * dx), v - h * dv)) / (2 * h)
        np.testing.assert_allclose(out, expected, rtol=0, atol=1e-7 * max(1.0, np.abs(expected).max()),
                                   err_msg=term.name)


@pytest.mark.parametrize("analytic", [False, True], ids=["differences", "analytic"])
def test_the_model_derivative_is_the_derivative_of_the_resultant(dim, analytic):
    """By differences of every term (what the solvers use), or adding the analytic terms' own."""
    m, _ = _terms(dim)
    dynamics = m.dynamics()
    rng = np.random.default_rng(7)
    x = _field(perturbed(m.surface.positions, 0.2, seed=3))
    v, dx, dv = (rng.standard_normal(x.shape) for _ in range(3))
    apply = dynamics.derivative(x, v, 0.0, analytic=analytic)
    h = 1e-6
    expected = (m.force(_field(x + h * dx), v + h * dv) - m.force(_field(x - h * dx), v - h * dv)) / (2 * h)
    np.testing.assert_allclose(apply(dx, dv, np.zeros_like(x)), expected, rtol=0, atol=1e-6)


def test_the_stability_guard_and_the_energy_scale_ask_the_terms_only():
    """The scale is the largest term's own; a wind makes a growing energy no sign of blow-up."""
    scene = sim3d.load_scene("flag")
    built = sim3d.build_model(scene)
    assert built.energy_scale() == max(term.energy_scale(built.size()) for term in built.terms)
    assert any(term.feeds_energy for term in built.terms)


def _field(a):
    return as_vector_field(np.array(a))


def test_velocity_verlet_sees_a_point_moved_between_steps():
    """A live window drags points between steps: the acceleration kept from the last step must
    not be reused then (the run must be the one a fresh integrator gives)."""
    scene = sim2d.load_scene("paper-5x5").replace(integrator="velocity-verlet")
    built = sim2d.build_model(scene)
    kept, fresh = built.initial_state(), built.initial_state()
    integrator = make_integrator("velocity-verlet", built)
    for _ in range(10):
        integrator.step(kept, scene.dt)
    fresh.x[...], fresh.v[...], fresh.t = kept.x, kept.v, kept.t
    kept.x[4, 4] += [0.5, 0.0]
    fresh.x[4, 4] += [0.5, 0.0]
    integrator.step(kept, scene.dt)
    make_integrator("velocity-verlet", built).step(fresh, scene.dt)
    np.testing.assert_array_equal(kept.x, fresh.x)


def test_scenes_and_runs_pickle_so_that_they_can_go_to_other_processes():
    for scene in (sim2d.load_scene("net-catch").replace(duration=0.05), sim3d.load_scene("flag").replace(duration=0.05)):
        again = pickle.loads(pickle.dumps(scene))
        assert again.front_end is scene.front_end and again.to_dict() == scene.to_dict()
        run = sim3d.simulate(scene)
        np.testing.assert_array_equal(pickle.loads(pickle.dumps(run)).x, run.x)


def test_a_space_and_a_model_are_not_both_given():
    scene = sim2d.load_scene("paper-5x5")
    with pytest.raises(ValueError, match="not both"):
        sim2d.simulate(scene, sim2d.build_model(scene), space=pymunk.Space())
