"""Self-collision's readable twin: the numpy kernels (:mod:`sim3d.collision_numpy`) are held to
the compiled ones (:mod:`sim3d.collision_kernels`) bit for bit, kernel by kernel, on every call
that a folding sheet's run makes (crossings, contacts, lists kept and made again), and a run
with ``backend = "numpy"`` to the same run compiled."""

import subprocess
import sys

import numpy as np
import pytest

import sim3d
from sim3d import collision_kernels, collision_numpy
from sim3d.core.integrators import make_integrator
from sim3d.core.simulate import build_model

#: The kernels a SelfCollision calls, and which of their arguments they write into.
WRITES = {"candidates": (5, 6), "pair_distances": (), "movement": (3,), "classify": (10, 11, 12, 13, 14),
          "compact": (6, 7, 8, 9, 10, 11), "respond": (0, 1, 14, 15)}


class Twinned:
    """The compiled kernels, each call also made with the numpy twin on copies of its
    arguments, and every output and every array written compared bit for bit."""

    CROSSED = collision_kernels.CROSSED

    def __init__(self):
        self.calls = dict.fromkeys(WRITES, 0)
        self.crossed = 0

    def __getattr__(self, name):
        compiled, twin = getattr(collision_kernels, name), getattr(collision_numpy, name)

        def both(*args):
            copies = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
            expected = compiled(*args)
            got = twin(*copies)
            if name == "classify":              # pairs in no contact keep stale numbers: compare the rest
                kind, found = args[10], args[10] != collision_kernels.NONE
                np.testing.assert_array_equal(copies[10], kind)
                for n in (11, 12, 13):
                    np.testing.assert_array_equal(copies[n][found], args[n][found], err_msg=f"{name} argument {n}")
                near = kind == collision_kernels.NEAR
                np.testing.assert_array_equal(copies[14][near], args[14][near])
                self.crossed += int(np.sum(kind == collision_kernels.CROSSED))
            else:
                for n in WRITES[name]:
                    if name == "compact":       # the rows gathered; the rest is scratch
                        rows = expected
                        np.testing.assert_array_equal(copies[n][:rows], args[n][:rows], err_msg=f"{name} {n}")
                    else:
                        np.testing.assert_array_equal(copies[n], args[n], err_msg=f"{name} argument {n}")
                np.testing.assert_array_equal(np.asarray(got), np.asarray(expected), err_msg=name)
            self.calls[name] += 1
            return expected

        return both


def _fold(**keys):
    """The shipped fold, smaller: a 10 x 6 sheet dropped upright folds onto itself on the floor."""
    return sim3d.load_scene("fold").replace(**{"rows": 10, "cols": 6, "origin": [-0.0625, 0.3, 0.0], "duration": 0.5,
                                               **keys})


def test_every_kernel_of_a_folding_sheets_run_is_the_twins_bit_for_bit():
    scene = _fold()
    model = build_model(scene)
    collision = model.contacts.self_collision
    twinned = collision._kernels = Twinned()
    state, integrator = model.initial_state(), make_integrator(scene.integrator, model)
    for _ in range(scene.step_count):
        integrator.step(state, scene.dt)
    assert twinned.calls["respond"] > 100 and twinned.calls["candidates"] > 5, twinned.calls
    assert twinned.calls["movement"] > 100 and twinned.calls["pair_distances"] > 5, twinned.calls


@pytest.mark.parametrize("travel", [0.0, 0.05, 0.5])
def test_the_candidates_are_the_hashs_in_its_order(travel):
    """Paths that meet one cell of the hash and paths across many: the same pairs, in the order
    the hash finds them (it decides the order of the Gauss-Seidel sweeps)."""
    rng = np.random.default_rng(7)
    x0 = rng.uniform(0.0, 1.0, (300, 3))
    x1 = x0 + travel * rng.standard_normal((300, 3))
    triangles = np.array([rng.choice(300, 3, replace=False) for _ in range(200)], np.int64)
    points = np.arange(0, 300, 2, dtype=np.int64)
    found = []
    for kernels in (collision_kernels, collision_numpy):
        low, high = np.empty((200, 3)), np.empty((200, 3))
        found.append(kernels.candidates(x0, x1, triangles, points, 0.01, low, high))
    np.testing.assert_array_equal(found[1], found[0])
    assert len(found[0]) > 100


def test_many_crossings_and_contacts_are_classified_the_same_by_both():
    """Points and triangles that move far over the step, many of them through each other (the
    cubic with one, two or three roots in the step), others ending near: kinds, contact points,
    normals and gaps the same, bit for bit."""
    rng = np.random.default_rng(3)
    n, m = 400, 300
    x0 = rng.uniform(0.0, 1.0, (n, 3))
    x1 = x0 + 0.2 * rng.standard_normal((n, 3))
    triangles = np.array([rng.choice(n, 3, replace=False) for _ in range(m)], np.int64)
    place = np.column_stack([np.arange(n) * 3, np.zeros(n)]).astype(np.int64)      # no two points neighbours
    pairs = collision_kernels.candidates(x0, x1, triangles, np.arange(n), 0.05, np.empty((m, 3)), np.empty((m, 3)))
    outputs = []
    for kernels in (collision_kernels, collision_numpy):
        k = len(pairs)
        kind, bary, normal = np.zeros(k, np.int64), np.zeros((k, 3)), np.zeros((k, 3))
        gap, start_gap = np.zeros(k), np.zeros(k)
        kernels.classify(x0, x1, triangles, pairs, np.zeros(k), np.zeros(n), 0.05, 0.0525, place, np.ones(n, bool),
                         kind, bary, normal, gap, start_gap)
        outputs.append((kind, bary, normal, gap, np.where(kind == collision_kernels.NEAR, start_gap, 0.0)))
    for compiled, twin in zip(*outputs):
        np.testing.assert_array_equal(twin, compiled)
    kind = outputs[0][0]
    assert np.sum(kind == collision_kernels.CROSSED) > 20 and np.sum(kind == collision_kernels.NEAR) > 20


def test_a_crossing_is_found_the_same_by_both():
    """A point dropped through a triangle in one step: both find the crossing, at the same time
    and place, and put the point back the same."""
    x0 = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.2, 0.05, 0.3]])
    x1 = x0.copy()
    x1[3, 1] = -0.05
    triangles = np.array([[0, 1, 2]], np.int64)
    pairs = np.array([[3, 0]], np.int64)
    place = np.array([[0, 0], [0, 5], [5, 0], [9, 9]], np.int64)
    outputs = []
    for kernels in (collision_kernels, collision_numpy):
        kind, bary, normal = np.zeros(1, np.int64), np.zeros((1, 3)), np.zeros((1, 3))
        gap, start_gap = np.zeros(1), np.zeros(1)
        kernels.classify(x0, x1, triangles, pairs, np.zeros(1), np.zeros(4), 0.01, 0.0105, place, np.ones(4, bool),
                         kind, bary, normal, gap, start_gap)
        outputs.append((kind, bary, normal, gap))
    for compiled, twin in zip(*outputs):
        np.testing.assert_array_equal(twin, compiled)
    assert outputs[1][0][0] == collision_numpy.CROSSED
    np.testing.assert_allclose(outputs[1][2][0], [0.0, 1.0, 0.0])          # back up, the side it came from


@pytest.mark.parametrize("friction", [0.0, 0.6])
def test_a_run_on_the_numpy_backend_is_the_compiled_run(friction):
    """The whole of a self-colliding run: forces, contact with the floor and with itself. The
    forces differ between the backends by round-off (their sums are ordered differently), and
    so the runs do, by no more."""
    numpy_run = sim3d.simulate(_fold(backend="numpy", self_friction=friction, duration=0.3))
    compiled_run = sim3d.simulate(_fold(backend="numba", self_friction=friction, duration=0.3))
    assert np.abs(numpy_run.x - compiled_run.x).max() < 1e-9 * np.abs(compiled_run.x).max()


def test_a_self_colliding_run_on_the_numpy_backend_loads_no_numba(tmp_path):
    code = ("import sys, sim3d\nsim3d.simulate(sim3d.load_scene('fold').replace(rows=6, cols=4, duration=0.02, "
            "backend='numpy'))\nprint('numba' in sys.modules)")
    result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"
