"""A run never changes its model: the model's energy and force at given positions are the same
before and after any run, on every shipped scene and both backends, no array it holds is
written, and runs of one model stepped in turn end where each ends alone, bit for bit."""

from pathlib import Path

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.core.integrators import make_integrator

from helpers import perturbed

IMPLICIT = ("implicit-euler", "bdf2")
SHIPPED = [(package, path.stem) for package in (sim2d, sim3d)
           for path in sorted(Path(package.SCENE_DIR).glob("*.toml"))]


def _scene(package, name, backend):
    return package.load_scene(name).replace(backend=backend)


def _probe(model, x):
    """The model's energies and force at positions x (and x moved a little): what a run must not change."""
    s = model.surface
    v = perturbed(np.zeros_like(x), 0.01, seed=1)
    moved = x + np.where(s.free[..., None], perturbed(np.zeros_like(x), 0.02 * model.size() / max(s.rows, s.cols)), 0)
    return [model.energies(y, v) for y in (x, moved)], [model.force(y, v) for y in (x, moved)]


def _arrays(model) -> dict[str, bytes]:
    """Every array the model holds, however deep in its parts (surface, terms, compiled tables,
    contacts, self-collision), by where it is: a run must write into none of them."""
    found, seen = {}, set()

    def walk(value, where, depth):
        if id(value) in seen or depth > 6:
            return
        seen.add(id(value))
        if isinstance(value, np.ndarray):
            found[where] = value.tobytes()
        elif isinstance(value, list | tuple):
            for n, item in enumerate(value):
                walk(item, f"{where}[{n}]", depth + 1)
        elif isinstance(value, dict):
            for key, item in value.items():
                walk(item, f"{where}[{key!r}]", depth + 1)
        elif type(value).__module__.split(".")[0] in ("sim2d", "sim3d") and hasattr(value, "__dict__"):
            for key, item in vars(value).items():
                walk(item, f"{where}.{key}", depth + 1)

    walk(model, "model", 0)
    return found


def _run(model, scene, steps):
    integrator = make_integrator(scene.integrator, model)
    state = model.initial_state()
    for _ in range(steps):
        integrator.step(state, scene.dt)
    return state


@pytest.mark.parametrize("backend", ["numpy", "numba"])
@pytest.mark.parametrize("package, name", SHIPPED, ids=[name for _, name in SHIPPED])
def test_a_run_leaves_its_model_as_it_was(package, name, backend):
    scene = _scene(package, name, backend)
    model = package.build_model(scene)
    before, arrays = _probe(model, model.surface.positions), _arrays(model)
    state = _run(model, scene, 10 if scene.integrator in IMPLICIT else 40)   # an implicit step costs ten
    after = _probe(model, model.surface.positions)
    changed = [where for where, data in _arrays(model).items() if arrays.get(where) != data]
    assert not changed, f"the run wrote into {changed}"
    assert before[0] == after[0]
    for f0, f1 in zip(before[1], after[1]):
        np.testing.assert_array_equal(f0, f1)
    # and at the positions the run reached, a fresh model of the scene agrees with it
    fresh = package.build_model(scene)
    assert _probe(fresh, state.x)[0] == _probe(model, state.x)[0]


@pytest.mark.parametrize("backend", ["numpy", "numba"])
@pytest.mark.parametrize("package, name", [(sim2d, "yield-strip"), (sim2d, "notch-tear"), (sim3d, "tear"),
                                           (sim3d, "fold"), (sim2d, "drape-ball"), (sim3d, "pillow-on-sphere")])
def test_two_runs_of_one_model_stepped_in_turn_equal_two_runs_alone(package, name, backend):
    """Springs that yield and break, self-collision's pair lists and contact memory are each
    run's own: interleaving two runs (the second started a little apart) changes neither."""
    scene = _scene(package, name, backend)
    steps = min(scene.step_count, 300)
    model = package.build_model(scene)
    integrators = [make_integrator(scene.integrator, model) for _ in range(2)]
    states = [model.initial_state() for _ in range(2)]
    states[1].v += np.where(model.surface.free[..., None], 0.3, 0.0)
    for _ in range(steps):
        for integrator, state in zip(integrators, states):
            integrator.step(state, scene.dt)
    alone = [_run(package.build_model(scene), scene, steps)]
    other = package.build_model(scene)
    second = other.initial_state()
    second.v += np.where(other.surface.free[..., None], 0.3, 0.0)
    integrator = make_integrator(scene.integrator, other)
    for _ in range(steps):
        integrator.step(second, scene.dt)
    alone.append(second)
    for together, by_itself in zip(states, alone):
        np.testing.assert_array_equal(together.x, by_itself.x)
        np.testing.assert_array_equal(together.v, by_itself.v)
        if together.springs is not None:
            for a, b in zip(together.springs.rest + together.springs.intact,
                            by_itself.springs.rest + by_itself.springs.intact):
                np.testing.assert_array_equal(a, b)
