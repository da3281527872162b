"""The compiled backend is the numpy reference, faster: the same forces, updates and runs to 1e-12.

Every force term the kernels compile, alone and together, in 2D and 3D, on surfaces with holes
and fixed points, at bends on both sides of the series' limit and at the folds where the
reference caps its levers; every integrator over whole runs of shipped scenes (with wind,
which the compiled path leaves to its own code); runs with contact (solids and pymunk bodies)
within the round-off that contact amplifies; and the same bits on one thread as on two.
"""

import math
import os
import signal
import subprocess
import sys

import numba
import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.core import kernels
from sim3d.core.grid import as_vector_field, vector_field
from sim3d.core.integrators import INTEGRATORS, make_integrator
from sim3d.core.model import Model
from sim3d.core.simulate import build_model
from sim3d.core.springs import SpringState
from sim3d.core.stability import STABILITY_CONSTANT, gershgorin
from sim3d.core.surface import Surface, grid_positions
from sim3d.core.updates import NUMPY_UPDATES

COMBINATIONS = [dict(km=3.0), dict(kc=0.2), dict(km=3.0, kc=0.2), dict(km=3.0, kc=0.2, damping=0.5),
                dict(km=3.0, kc=0.2, damping=0.5, gravity="down"), dict(gravity="down", damping=0.5)]


def _surface(dim: int, rows=7, cols=6, holes=True) -> Surface:
    down, right = np.zeros(dim), np.zeros(dim)
    down[1], right[0] = -1.0, 1.0
    x = grid_positions(rows, cols, 0.1, np.zeros(dim), down, right)
    fixed, present = np.zeros((rows, cols), bool), np.ones((rows, cols), bool)
    fixed[0, [0, -1]] = True
    if holes:
        present[3, 2] = present[5, 4] = present[6, 0] = False
    return Surface(x, np.linspace(0.5, 1.5, rows * cols).reshape(rows, cols), fixed, present)


def _models(dim: int, coefficients: dict, surface=None):
    surface = surface or _surface(dim)
    values = {"km": 0.0, "gravity": 0.0, **coefficients}
    if values.get("gravity") == "down":
        values["gravity"] = -9.81 * np.eye(dim)[1]
    return Model(surface, **values, backend="numpy"), Model(surface, **values, backend="numba")


def _close(a, b, scale=1.0, tolerance=1e-12):
    """|a - b| <= tolerance * scale, elementwise, with the largest difference in the message."""
    difference = float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) if np.size(a) else 0.0
    assert difference <= tolerance * scale, f"differ by {difference:.3g} (allowed {tolerance * scale:.3g})"


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("coefficients", COMBINATIONS, ids=lambda c: "+".join(c))
@pytest.mark.parametrize("bend", [0.0, 1e-4, 0.02, 0.3, 2.0])
def test_compiled_forces_equal_the_numpy_terms(dim, coefficients, bend):
    """Bends from none (the rest state) past the series' limit (0.25) to folds (2 rad noise)."""
    reference, compiled = _models(dim, coefficients)
    rng = np.random.default_rng(7)
    x = reference.surface.positions + bend * 0.1 * rng.standard_normal(reference.surface.positions.shape)
    v = rng.standard_normal(x.shape)
    expected, got = reference.force(x, v), compiled.force(x, v)
    _close(got, expected, scale=max(1.0, np.abs(expected).max()))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("coefficients", COMBINATIONS, ids=lambda c: "+".join(c))
@pytest.mark.parametrize("bend", [0.0, 0.02, 2.0])
def test_compiled_energies_equal_the_numpy_terms(dim, coefficients, bend):
    """The grid's elastic and curvature energy in one compiled pass (holes in the grid, folds
    to 2 rad of noise), and with a run's springs that have yielded and broken."""
    reference, compiled = _models(dim, coefficients)
    rng = np.random.default_rng(11)
    x = reference.surface.positions + bend * 0.1 * rng.standard_normal(reference.surface.positions.shape)
    v = rng.standard_normal(x.shape)
    springs = SpringState.of(reference.surface)
    springs.rest[0][::3] *= 1.2                        # yielded
    springs.intact[1][::2] = False                     # broken, and the angles they were arms of
    springs.angles[1][...] = springs.intact[1][reference.surface.families[1].arm_prev] \
        & springs.intact[1][reference.surface.families[1].arm_next]
    for run_springs in (None, springs):
        expected, got = reference.energies(x, v, springs=run_springs), compiled.energies(x, v, springs=run_springs)
        assert expected.keys() == got.keys()
        for name in expected:
            _close(got[name], expected[name], scale=max(1e-300, abs(expected[name])), tolerance=1e-13)


@pytest.mark.parametrize("dim", [2, 3])
def test_compiled_forces_are_finite_and_equal_at_degenerate_shapes(dim):
    """A spring squeezed to zero length (the direction is zero), arms folded back on each other
    (cos = -1) and at right angles (cos = 0): where the series gives way to atan2."""
    reference, compiled = _models(dim, dict(km=2.0, kc=0.3, damping=0.1))
    x = reference.surface.positions.copy()
    x[2, 2] = x[2, 3]                          # a zero-length spring
    x[4, 2] = x[4, 0]                          # folded: (4, 1)'s arms point opposite ways
    x[1, 4] = x[1, 3] + 0.1 * np.eye(dim)[1]   # a right angle at (1, 3)
    v = np.zeros_like(x)
    expected, got = reference.force(x, v), compiled.force(x, v)
    assert np.isfinite(got).all()
    _close(got, expected, scale=np.abs(expected).max())
    x[5, 1] = x[5, 2]                          # an arm of no length (its cosine -0.0 against an
    x[5, 3] = x[5, 2] - 0.05                   # arm pointing down all axes): no bend
    expected, got = reference.energies(x, v), compiled.energies(x, v)
    for name in ("elastic", "curvature"):
        _close(got[name], expected[name], scale=expected[name])


def test_the_series_gives_phi_over_sin_phi_to_round_off_below_its_limit():
    s = np.linspace(1e-9, kernels._SERIES_LIMIT, 20001)
    series = np.polyval(kernels._ASIN_SERIES[::-1], s * s)
    exact = np.arcsin(s) / s
    assert np.max(np.abs(series / exact - 1)) < 3e-16
    first_dropped = math.comb(28, 14) / 4**14 / 29 * kernels._SERIES_LIMIT**28
    assert first_dropped < 1e-17


@pytest.mark.parametrize("name", ["kick_drift", "kick", "drift"])
def test_compiled_updates_equal_numpy_bit_for_bit(name):
    from sim3d.core.compiled import UPDATES
    rng = np.random.default_rng(3)
    fields = [as_vector_field(rng.standard_normal((9, 8, 3))) for _ in range(3)]
    copies = [as_vector_field(f.copy()) for f in fields]      # copy() alone is not stored plane by plane
    arguments = {"kick_drift": (0, 1, 2), "kick": (1, 2), "drift": (0, 1)}[name]
    getattr(NUMPY_UPDATES, name)(*(fields[i] for i in arguments), 0.013)
    getattr(UPDATES, name)(*(copies[i] for i in arguments), 0.013)
    for a, b in zip(fields, copies):
        if b is not copies[2] or name == "drift":       # kick_drift may use a as scratch
            assert np.array_equal(a, b)


SMOOTH_RUNS = [("2d", "paper-5x5", 2.0), ("2d", "hanging-cloth", 1.0), ("3d", "paper-5x5-3d", 2.0), ("3d", "flag", 0.3)]


def _runs(front: str, name: str, duration: float, integrator: str, **changes):
    """The scene's run on the numpy and on the numba backend, and the scene."""
    module = sim2d if front == "2d" else sim3d
    scene = module.load_scene(name).replace(duration=duration, integrator=integrator, **changes)
    if integrator == "explicit-euler":     # it is unstable: round-off grows exponentially, whoever computes it
        scene = scene.replace(duration=20 * scene.dt)
    if STABILITY_CONSTANT[integrator] == np.inf:    # each step a solve: 60 of them compare as well
        scene = scene.replace(duration=min(scene.duration, 60 * scene.dt))
    return [module.simulate(scene.replace(backend=b)) for b in ("numpy", "numba")] + [scene]


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("front, name, duration", SMOOTH_RUNS, ids=[r[1] for r in SMOOTH_RUNS])
def test_every_integrator_gives_the_same_run_on_both_backends(front, name, duration, integrator):
    """Positions to 1e-12 of the surface's size, velocities to 1e-12 of the speed at which the
    fastest mode (frequency w) would cross it, ``w size`` (a position's round-off, times w, is
    a velocity's), and every energy to 1e-12 of its scale."""
    reference, compiled, scene = _runs(front, name, duration, integrator)
    size = float(np.ptp(reference.x[0].reshape(-1, scene.dim), axis=0).max())
    _close(compiled.x, reference.x, scale=size)
    _close(compiled.v, reference.v, scale=max(np.abs(reference.v).max(), gershgorin(build_model(scene)) * size))
    energy_scale = max(1.0, np.abs(reference.energy["total"]).max())
    for kind, values in reference.energy.items():
        _close(compiled.energy[kind], values, scale=energy_scale)


CONTACT_RUNS = [("2d", "net-catch", 0.5), ("3d", "sheet-on-sphere", 0.5)]


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "rk4"])
@pytest.mark.parametrize("front, name, duration", CONTACT_RUNS, ids=[r[1] for r in CONTACT_RUNS])
def test_with_contact_the_backends_differ_no_more_than_a_run_does_when_its_start_moves_by_one_ulp(
        front, name, duration, integrator):
    """Contact is not smooth (a point is inside or not, sticks or slides, is caught by a sweep
    or pushed out at the step's end), so round-off grows over a run whatever computes it: these
    runs move by 4e-10 to 4e-9 m when the whole surface starts one ulp to one side or another
    (sheet-on-sphere, RK4: 6e-10 to +x, 4e-9 to -x). The backends must differ by no more than
    twice the largest of those."""
    reference, compiled, scene = _runs(front, name, duration, integrator)
    module = sim2d if front == "2d" else sim3d
    sensitivity = 0.0
    for axis in range(scene.dim):
        for side in (np.inf, -np.inf):
            origin = list(scene.origin)
            origin[axis] = float(np.nextafter(origin[axis], side)) if origin[axis] else float(np.copysign(1e-16, side))
            moved = module.simulate(scene.replace(backend="numpy", origin=origin))
            sensitivity = max(sensitivity, float(np.max(np.abs(moved.x - reference.x))))
    assert 0 < sensitivity < 1e-6
    assert float(np.max(np.abs(compiled.x - reference.x))) <= 2 * sensitivity


@pytest.mark.parametrize("dim", [2, 3])
def test_a_compiled_run_is_the_same_bits_on_one_thread_and_on_all(dim):
    surface = _surface(dim, rows=40, cols=33)
    runs = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        model = _models(dim, COMBINATIONS[4], surface)[1]
        state, step = model.initial_state(), make_integrator("semi-implicit-euler", model)
        numba.set_num_threads(threads)
        try:
            for _ in range(50):
                step.step(state, 1e-3)
        finally:
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        runs.append(state.x.copy())
    assert np.array_equal(runs[0], runs[1])


def test_a_model_without_a_compiled_term_adds_its_own_forces_on_the_numba_backend():
    """Wind alone (no springs, no gravity): the compiled path has nothing to do."""
    from sim3d.wind import Wind
    surface = _surface(3, holes=False)
    wind = Wind([1.0, 0.0, 2.0], surface.present)
    reference = Model(surface, forces=(wind,), backend="numpy", km=0.0, gravity=0.0)
    compiled = Model(surface, forces=(wind,), backend="numba", km=0.0, gravity=0.0)
    assert compiled.compiled is None
    x, v = surface.positions + 0.01, vector_field(surface.rows, surface.cols, 3)
    assert np.array_equal(compiled.force(x, v), reference.force(x, v))


def test_an_unknown_backend_is_refused():
    with pytest.raises(ValueError, match="backend"):
        Model(_surface(2), km=1.0, backend="cuda", gravity=0.0)


def test_the_compiled_threads_sleep_between_loops_unless_the_user_says_otherwise(tmp_path):
    """Spinning threads made a step 500 times slower whenever every core was busy."""
    code = "import os, sim3d.core.kernels; print(os.environ['OMP_WAIT_POLICY'])"
    for env, expected in (({}, "PASSIVE"), ({"OMP_WAIT_POLICY": "ACTIVE"}, "ACTIVE")):
        environment = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"} | env
        result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, cwd=tmp_path,
                                env=environment)
        assert result.stdout.strip() == expected, result.stderr


def test_a_negative_kc_and_a_second_damping_term_are_the_references_too():
    """Through the Python API (scenes refuse a negative kc): the kernels must not read a sign as
    a marker, and a term of a compiled class beyond the first is left to its own code."""
    from sim3d.core.forces import Damping
    surface = _surface(3)
    rng = np.random.default_rng(5)
    x = surface.positions + 0.03 * rng.standard_normal(surface.positions.shape)
    v = rng.standard_normal(x.shape)
    for values in (dict(km=2.0, kc=-0.2, gravity=0.0), dict(km=1.0, damping=0.5, gravity=0.0,
                                                           forces=(Damping(surface, 0.3),))):
        reference, compiled = (Model(surface, **values, backend=b) for b in ("numpy", "numba"))
        expected = reference.force(x, v)
        _close(compiled.force(x, v), expected, scale=np.abs(expected).max())


def test_the_fused_step_steps_backwards_with_a_negative_dt_as_the_reference_does():
    surface = _surface(3)
    runs = []
    for backend in ("numpy", "numba"):
        model = Model(surface, km=2.0, kc=0.1, gravity=[0.0, -9.81, 0.0], backend=backend)
        state, step = model.initial_state(), make_integrator("semi-implicit-euler", model)
        for dt in (1e-3, 1e-3, -1e-3):
            step.step(state, dt)
        runs.append(state.x.copy())
    _close(runs[1], runs[0], scale=1.0)
    assert not np.array_equal(runs[1], surface.positions)


def test_an_interrupt_during_a_compile_is_held_until_the_compile_ends():
    """LLVM's callbacks into Python swallow an exception, so an interrupt raised inside one was
    lost (the run went on) or killed the process after its message: numba's compiler lock holds
    signals back and acts on them when it is released. Here SIGINT is raised at the start of a
    compile; the handler must run once, after the compile has ended."""
    seen = []

    class RaiseAtStart(numba.core.event.Listener):
        def on_start(self, event):
            signal.raise_signal(signal.SIGINT)
            seen.append("compile started")

        def on_end(self, event):
            seen.append("compile ended")

    listener = RaiseAtStart()
    previous = signal.signal(signal.SIGINT, lambda number, frame: seen.append("handler"))
    numba.core.event.register("numba:compile", listener)
    try:
        assert numba.njit(lambda x: x + 1)(1) == 2        # a new function: compiled now, never cached
    finally:
        numba.core.event.unregister("numba:compile", listener)
        signal.signal(signal.SIGINT, previous)
    assert seen == ["compile started", "compile ended", "handler"]


def test_an_interrupt_during_numbas_import_is_held_until_the_import_ends():
    """An interrupt that broke into numba's import left the process to die of SIGINT at its exit,
    after its one-line message: the kernels hold signals back while they import numba. In a new
    process (numba not yet imported), SIGINT is raised as numba starts importing its decorators;
    the handler must find numba whole."""
    code = """if True:
        import importlib.abc, signal, sys
        whole = []
        signal.signal(signal.SIGINT, lambda n, f: whole.append(hasattr(sys.modules.get("numba"), "njit")))
        class RaiseOnImport(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path, target=None):
                if name == "numba.core.decorators":
                    signal.raise_signal(signal.SIGINT)
        sys.meta_path.insert(0, RaiseOnImport())
        import sim3d.core.kernels
        print(whole)"""
    result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, timeout=120)
    assert result.stdout.strip() == "[True]", result.stderr
