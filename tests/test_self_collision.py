"""Self-collision (a scene's ``self_collision = true``): a cloth that folds, coils or is pushed
against itself never passes through itself, its layers end at least ``thickness`` apart, and
no energy is gained.

Every step is checked by :mod:`tests.self_contact`, brute force and by another method than
the solver's (sampled sign changes of the signed volume, not the roots of a cubic): every
point's straight path from where the last step left it to where this one does, against
every triangle of the surface that is not its own. The same scenes without self-collision
pass through themselves, which is what shows that the checks can fail.
"""

import subprocess
import sys

import numpy as np
import pytest
from self_contact import crossings, smallest_gap, watched_run

import sim2d
import sim3d
from sim3d.apps.describe import describe
from sim3d.core.errors import SceneError
from sim3d.self_collision import triangles_of

FLOOR = {"shape": "half-plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0], "friction": 1.0}
#: 3 degrees off the vertical, so that a sheet dropped upright buckles one way
TILTED_DOWN = [0.0, -0.9986295347545738, 0.052335956242943835]


def _cloth(**keys):
    """A 25 mm cloth of 1 g points, soft in bending, with self-collision on."""
    scene = dict(name="cloth", dim=3, spacing=0.025, mass=0.001, km=200.0, kc=2e-6, damping=0.001,
                 gravity=[0.0, -9.81, 0.0], dt=0.0005, self_collision=True, col_dir=[1.0, 0.0, 0.0])
    return sim3d.parse_scene({**scene, **keys})


SCENES = {
    # a sheet dropped upright onto the floor: its foot sticks and it folds onto itself
    "sheet folding on the floor": dict(rows=16, cols=8, origin=[-0.0875, 0.45, 0.0], row_dir=TILTED_DOWN,
                                       duration=0.9, obstacles=[FLOOR]),
    # a long strip dropped upright: it coils as it lands
    "strip coiling as it lands": dict(rows=40, cols=3, origin=[-0.025, 1.1, 0.0], row_dir=TILTED_DOWN,
                                      duration=0.9, obstacles=[FLOOR]),
    # a towel laid over a thin rod (its middle column on it): its two halves fall and swing
    # into each other below it
    "towel over a thin rod": dict(rows=6, cols=23, origin=[-0.275, 0.31, -0.0625], row_dir=[0.0, 0.0, 1.0],
                                  duration=0.8, obstacles=[{"shape": "capsule", "start": [0.0, 0.3, -0.3],
                                                            "end": [0.0, 0.3, 0.3], "radius": 0.004,
                                                            "friction": 0.5}]),
}


@pytest.fixture(scope="module", params=SCENES)
def watched(request):
    scene = _cloth(**SCENES[request.param])
    return scene, watched_run(scene)


def test_no_point_ever_passes_through_a_triangle_of_the_surface(watched):
    _, (_, crossed, _, _) = watched
    assert crossed == []


def test_layers_end_at_least_the_thickness_apart(watched):
    scene, (model, _, _, x) = watched
    gap = smallest_gap(x, triangles_of(model.surface.present), scene.cols)
    assert gap >= 0.99 * scene.layer_thickness
    assert gap < 2 * scene.layer_thickness, "the layers are in contact: the scene tests something"


def test_no_energy_is_gained(watched):
    _, (_, _, energies, _) = watched
    start = energies[0]
    assert energies.max() <= start * (1 + 1e-9)
    assert energies[-1] < start


@pytest.mark.parametrize("name", SCENES)
def test_without_self_collision_the_same_scenes_pass_through_themselves(name):
    scene = _cloth(**SCENES[name]).replace(self_collision=False)
    _, crossed, _, _ = watched_run(scene, until_crossed=True)
    assert crossed, "the check finds crossings where nothing prevents them"


def test_the_lists_kept_from_step_to_step_find_what_a_new_search_finds():
    """The pairs near each other are listed once and kept for the steps after, and each round
    of a step looks again only where points moved (PairList, Detections): every detection of
    a folding sheet is compared with a search from scratch, by a second SelfCollision."""
    from sim3d.core.integrators import make_integrator
    from sim3d.core.simulate import build_model
    from sim3d.self_collision import SelfCollision

    scene = _cloth(**SCENES["sheet folding on the floor"])
    model = build_model(scene)
    collision = model.contacts.self_collision
    fresh = SelfCollision(model.surface, collision.thickness)
    fresh_memory = fresh.start()
    kept, listing = collision._detect, collision._listing
    counts = {"detections": 0, "contacts": 0, "lists": 0}

    def as_found(found):
        pairs, kind, _, _, gap, _ = found
        order = np.lexsort((pairs[:, 1], pairs[:, 0]))
        return pairs[order], kind[order], gap[order]

    def compared(x0, x1, memory, listed=None):
        found = kept(x0, x1, memory, listed)
        (pairs, kind, gap), (pairs_new, kind_new, gap_new) = as_found(found), as_found(fresh._detect(x0, x1, fresh_memory))
        assert np.array_equal(pairs, pairs_new) and np.array_equal(kind, kind_new)
        assert np.allclose(gap, gap_new, rtol=0, atol=1e-12)
        counts["detections"] += 1
        counts["contacts"] += len(pairs)
        return found

    def counted(at, memory):
        counts["lists"] += 1
        return listing(at, memory)

    collision._detect, collision._listing = compared, counted
    state, integrator = model.initial_state(), make_integrator(scene.integrator, model)
    for _ in range(scene.step_count):
        integrator.step(state, scene.dt)
    assert counts["contacts"] > 1000, "the sheet folds: there are contacts to find"
    assert counts["lists"] < scene.step_count / 4, "the list is kept for steps on end"
    assert counts["detections"] > scene.step_count


def test_the_contact_impulses_keep_momentum_and_only_take_kinetic_energy():
    from sim3d import collision_kernels as kernels

    rng = np.random.default_rng(1)
    n, m, k = 40, 30, 60
    triangles = np.array([rng.choice(n, 3, replace=False) for _ in range(m)], np.int64)
    pairs = np.array([(p, t) for p, t in zip(rng.integers(0, n, 3 * k), rng.integers(0, m, 3 * k))
                      if p not in triangles[t]][:k], np.int64)
    bary = rng.dirichlet(np.ones(3), len(pairs))
    normal = rng.standard_normal((len(pairs), 3))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    mass = rng.uniform(0.5, 2.0, n)
    x, v = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
    held = np.where(rng.random(n) < 0.2, 0.0, 1.0 / mass)           # some points may not be pushed
    before_p, before_k = (mass[:, None] * v).sum(0), 0.5 * (mass[:, None] * v * v).sum()
    kernels.respond(x, v, held, 1.0 / mass, triangles, pairs, bary, normal, np.full(len(pairs), 0.01), 0.01,
                    0.4, 1e-3, 4, 0.0, np.zeros(len(pairs)), np.zeros(len(pairs)))
    assert np.allclose((mass[:, None] * v).sum(0), before_p, rtol=0, atol=1e-12)
    assert 0.5 * (mass[:, None] * v * v).sum() < before_k


def test_a_point_stopped_on_a_moving_triangle_takes_its_velocity_and_friction_slows_sliding():
    from sim3d import collision_kernels as kernels

    x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.25, 0.001, 0.25]])
    triangles, pairs = np.array([[0, 1, 2]], np.int64), np.array([[3, 0]], np.int64)
    normal, bary = np.array([[0.0, 1.0, 0.0]]), np.array([[0.5, 0.25, 0.25]])
    for friction, slides in ((0.0, True), (10.0, False)):
        v = np.zeros((4, 3))
        v[3] = [1.0, -2.0, 0.0]                          # falling onto the triangle and sliding
        mass = np.ones(4)
        kernels.respond(x.copy(), v, 1 / mass, 1 / mass, triangles, pairs, bary, normal, np.array([0.01]),
                        0.01, friction, 1e-3, 1, 0.0, np.zeros(1), np.zeros(1))
        relative = v[3] - bary[0] @ v[:3]
        assert abs(relative[1]) < 1e-12                  # inelastic: no approach, no bounce
        assert (abs(relative[0]) > 0.5) == slides


def test_the_checks_find_a_point_dropped_through_a_triangle():
    triangles = np.array([[0, 1, 2]])
    x0 = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.2, 0.01, 0.2]])
    x1 = x0.copy()
    x1[3, 1] = -0.01
    assert crossings(x0, x1, triangles) == 1
    x1[3, 0] = 2.0                                       # beside the triangle: no crossing
    x0[3, 0] = 2.0
    assert crossings(x0, x1, triangles) == 0


@pytest.mark.parametrize("keys, message", [
    (dict(thickness=0.01), "'thickness' needs self_collision = true"),
    (dict(self_friction=0.3), "'self_friction' needs self_collision = true"),
    (dict(self_collision=1), "'self_collision' must be true or false, got 1"),
    (dict(self_collision=True, thickness=-0.01), "'thickness' must be positive"),
])
def test_bad_self_collision_keys_get_one_line_that_names_the_key(keys, message):
    with pytest.raises(SceneError, match=message):
        sim3d.parse_scene(dict(name="s", dim=3, rows=3, cols=3, **keys))


def test_a_2d_scene_cannot_ask_for_self_collision():
    with pytest.raises(SceneError, match="'self_collision' needs dim = 3"):
        sim2d.parse_scene(dict(name="s", rows=3, cols=3, self_collision=True))


def test_the_thickness_defaults_to_a_quarter_of_the_spacing_and_a_scene_keeps_it_off_by_default():
    assert _cloth(rows=3, cols=3).layer_thickness == 0.025 / 4
    plain = sim3d.build_model(sim3d.parse_scene(dict(name="s", dim=3, rows=3, cols=3)))
    assert plain.contacts is None


def test_a_scene_without_self_collision_never_loads_it(tmp_path):
    code = ("import sys, sim3d\nsim3d.simulate(sim3d.load_scene('tablecloth').replace(duration=0.01, backend='numba'))"
            "\nprint(any(name.endswith(('self_collision', 'collision_kernels')) for name in sys.modules))")
    result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"


def test_describe_says_what_self_collision_keeps():
    text = describe(sim3d.load_scene("fold"))
    assert "0.00625 m between layers, friction 0 (self-collision)" in text
    assert "self-collision" not in describe(sim3d.load_scene("tablecloth"))
