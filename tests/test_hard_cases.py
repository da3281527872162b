"""Hard cases: each states what must hold, for every integrator for which it should."""

import time
import tracemalloc

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.core.integrators import INTEGRATORS, make_integrator
from sim3d.core.model import Model
from sim3d.core.obstacles import HalfPlane
from sim3d.core.stability import STABILITY_CONSTANT, stability
from sim3d.core.surface import Surface

from helpers import flat_grid

EXPLICIT = [name for name in INTEGRATORS if STABILITY_CONSTANT[name] != np.inf]
IMPLICIT = [name for name in INTEGRATORS if name not in EXPLICIT]
#: The integrators that can be stable at all (forward Euler gains energy at every dt).
STABLE = [name for name in INTEGRATORS if name != "explicit-euler"]


def _steps(model, integrator, dt, n, x=None):
    state, step = model.initial_state(), make_integrator(integrator, model)
    if x is not None:
        state.x[...] = x
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(n):
            step.step(state, dt)
    return state


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_stiffness_1e4_with_a_large_dt(integrator):
    """Explicit methods are stopped with the message; implicit Euler stays finite and bounded."""
    scene = sim2d.load_scene("hanging-cloth").replace(km=1e4, dt=1 / 30, duration=1.0, sample_every=1 / 30,
                                                      integrator=integrator)
    if integrator in EXPLICIT:
        with pytest.raises(sim2d.BlowUpError, match="blew up at step .* try"):
            sim2d.simulate(scene)
    else:
        run = sim2d.simulate(scene)
        assert np.isfinite(run.x).all() and sim2d.build_model(scene).max_stretch(run.x[-1]) < 1.05


@pytest.mark.parametrize("integrator", STABLE)
def test_mass_ratios_of_1e3_between_neighbours(integrator):
    """A checkerboard of 1 kg and 1 g points, at half the predicted stable dt (implicit Euler:
    at 20 times it, as it can): stays bounded."""
    mass = np.where(np.add.outer(np.arange(8), np.arange(8)) % 2 == 0, 1.0, 1e-3).tolist()
    scene = sim2d.parse_scene(dict(rows=8, cols=8, spacing=0.1, mass=mass, km=1000.0, kc=1e-3, gravity=[0.0, -9.81],
                             fixed=[[0, 0], [0, 7]], duration=2.0, integrator=integrator))
    bound = stability(sim2d.build_model(scene)).max_dt("semi-implicit-euler")
    dt = 20 * bound if integrator in IMPLICIT else bound / 2
    run = sim2d.simulate(scene.replace(dt=dt, sample_every=0.05 if dt < 0.05 else dt))
    assert np.isfinite(run.x).all()
    assert sim2d.build_model(scene).max_stretch(run.x[-1]) < 2.5     # 32 kg hang from two corners


def _triple_bent(bend, kc=0.05):
    x = np.zeros((1, 3, 3))
    x[0, :, 0] = [0.0, 1.0, 2.0]
    model = Model(Surface(x, 1.0, np.array([[False, True, False]])), km=10.0, kc=kc, gravity=0.0, backend="numpy")
    start = x.copy()
    start[0, 2, :2] = [1.0 + np.cos(bend), np.sin(bend)]
    return model, start


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("bend", [1e-8, np.pi - 1e-8, np.pi], ids=["near-straight", "almost-folded", "folded"])
def test_near_straight_and_folded_arms_with_curvature_springs(bend, integrator):
    model, start = _triple_bent(bend)
    state = _steps(model, integrator, 1e-3, 2000, start)
    assert np.isfinite(state.x).all() and np.isfinite(state.v).all()
    assert np.abs(state.v).max() < 10.0


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_a_zero_length_spring_two_coincident_points(integrator, dim):
    model = Model(Surface(flat_grid(3, 3, dim, 0.1), 0.01), km=10.0, kc=1e-3, gravity=0.0, backend="numpy")
    x = model.surface.positions.copy()
    x[1, 1] = x[1, 2]                       # the centre point on its right neighbour
    state = _steps(model, integrator, 1e-3, 500, x)
    assert np.isfinite(state.x).all() and np.isfinite(state.v).all()
    assert model.max_stretch(state.x) < 10.0


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_a_point_starting_inside_an_obstacle_is_pushed_out_in_the_first_step(integrator):
    up = np.array([0.0, 1.0])
    x = flat_grid(4, 4, 2, 0.1) + [0.0, 0.35]
    model = Model(Surface(x, 0.01), km=50.0, gravity=[0.0, -9.81], obstacles=[HalfPlane([0.0, 0.0], up)], backend="numpy")
    start = x.copy()
    start[-1, 1, 1] = -0.05
    state = _steps(model, integrator, 1e-3, 1, start)
    assert state.x[..., 1].min() >= 0.0 and np.isfinite(state.v).all() and np.abs(state.v).max() < 5.0
    if integrator in STABLE:                 # forward Euler's own energy gain takes over later
        state = _steps(model, integrator, 1e-3, 300, start)
        assert state.x[..., 1].min() >= 0.0 and np.abs(state.v).max() < 5.0


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet"])
def test_a_long_undamped_run_of_the_paper_net_keeps_its_energy_bounded(integrator):
    """30 000 steps of a 3 x 3 net of the paper's kind (the same km, mass, spacing, g and dt):
    a symplectic method's energy error stays within a bound set by dt, with no secular drift."""
    scene = sim2d.load_scene("paper-5x5").replace(rows=3, cols=3, duration=300.0, sample_every=1.0,
                                                  integrator=integrator)
    total = sim2d.simulate(scene).energy["total"]
    drift = np.abs(total - total[0]) / abs(total[0])
    half = total.size // 2
    # the error of a first-order method is of order dt, of a second-order one of order dt^2
    assert drift.max() < {"semi-implicit-euler": 2e-3, "velocity-verlet": 1.2e-5}[integrator]
    # it wanders as the chaotic swing explores its states, but does not climb: the second
    # half of the run reaches about the same largest drift as the first
    assert drift[half:].max() < 1.5 * drift[:half].max(), "bounded: no secular drift"


def test_a_256x256_grid_for_a_few_steps(capsys):
    """Memory and time are reported (run pytest with -s to see them), not asserted."""
    tracemalloc.start()
    scene = sim3d.parse_scene(dict(dim=3, rows=256, cols=256, spacing=0.01, mass=1e-4, km=10.0, kc=1e-5,
                             gravity=[0.0, -9.81, 0.0], fixed=[[0, 0], [0, 255]], dt=1e-4, duration=5e-4,
                             sample_every=5e-4))
    start = time.perf_counter()
    run = sim3d.simulate(scene)
    seconds = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    with capsys.disabled():
        print(f"\n256 x 256 3D, curvature: 5 steps and 2 samples in {seconds:.2f} s, peak memory {peak / 2**20:.0f} MiB")
    assert np.isfinite(run.x).all()


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_a_corner_pinned_cloth_at_rest_stays_at_rest(integrator, dim):
    """No gravity, nothing moving: no drift and no spin, to round-off."""
    fixed = np.zeros((6, 6), bool)
    fixed[0, 0] = True
    model = Model(Surface(flat_grid(6, 6, dim, 0.1), 0.01, fixed), km=50.0, kc=1e-3, damping=0.01, gravity=0.0, backend="numpy")
    state = _steps(model, integrator, 1e-3, 200 if integrator in IMPLICIT else 1000)
    assert np.abs(state.x - model.surface.positions).max() < 1e-12
    assert np.abs(state.v).max() < 1e-12


def test_a_wind_that_feeds_energy_in_is_not_mistaken_for_a_blow_up():
    scene = sim3d.load_scene("flag").replace(gravity=[0.0, 0.0, 0.0], fixed=[], wind_gust=0.0,
                                             wind=[15.0, 0.0, 7.5], duration=2.0)
    run = sim3d.simulate(scene)
    assert run.energy["total"][-1] > 100 * sim3d.build_model(scene).energy_scale()
    assert sim3d.build_model(scene).max_stretch(run.x[-1]) < 1.5
