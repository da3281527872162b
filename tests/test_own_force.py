"""A force term a student writes, here in the test file, with an energy of its own: a spring
that ties every point to where it started. It has no compiled twin, so the numba backend runs
its numpy code beside the kernels, and it says so; its energy shows in the runs, the energy
ledger and the static solve; the stability guard, the implicit steps and the static solve
use it through the protocol alone."""

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.apps.describe import describe
from sim3d.apps.live import LiveRun
from sim3d.core.forces import Elasticity
from sim3d.core.forces.base import twin_of
from sim3d.core.stability import stability
from sim3d.core.static import solve_static

from helpers import perturbed


class Tether:
    """``F = k (x0 - x)`` on every point, ``x0`` where it started: energy ``k/2 |x - x0|^2``."""

    name = "tether"
    energy_name = "tether"
    uses_springs = False
    uses_velocity = False
    feeds_energy = False
    analytic_derivative = True
    compiled_twin = None

    def __init__(self, surface, k: float):
        self.k, self.start = k, surface.positions.copy()

    def workspace(self):
        return None

    def add_force(self, F, x, v, t, springs, work):
        F += self.k * (self.start - x)

    def energy(self, x, v, springs) -> float:
        return 0.5 * self.k * float(np.sum((x - self.start) ** 2))

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        out -= self.k * dx

    def add_diagonal(self, stiffness, damping):
        stiffness += self.k

    def energy_scale(self, size: float) -> float:
        return self.k * size**2


K = 0.5               # about the net's own springs (km = 1): both shape the motion


def tether(k=K):
    """What build_model takes: functions of the surface that make more terms."""
    return (lambda surface: Tether(surface, k),)


def _scene(backend="numpy", **values):
    """The paper's net, hung by its corner, held back by the tether."""
    return sim2d.load_scene("paper-5x5").replace(backend=backend, duration=2.0, **values)


def _run(scene):
    return sim2d.simulate(scene, model=sim2d.build_model(scene, forces=tether()))


def test_it_runs_the_same_on_both_backends_and_changes_the_run():
    numpy_run, numba_run = _run(_scene("numpy")), _run(_scene("numba"))
    free_run = sim2d.simulate(_scene("numpy"))
    scale = np.abs(numpy_run.x).max()
    assert np.abs(numba_run.x - numpy_run.x).max() < 1e-12 * scale
    fall = np.abs(free_run.x - free_run.x[0]).max()
    assert np.abs(free_run.x - numpy_run.x).max() > 0.1 * fall, "the tether holds the net back"


def test_describe_says_that_it_runs_its_own_numpy_code():
    scene = _scene("numba")
    text = describe(scene, sim2d.build_model(scene, forces=tether()))
    (line,) = [line for line in text.splitlines() if "tether" in line and "numpy" in line]
    assert "no compiled twin" in line


@pytest.mark.parametrize("integrator", ["semi-implicit-euler", "velocity-verlet", "implicit-euler", "bdf2"])
def test_its_energy_is_counted_and_the_total_is_kept(integrator):
    scene = _scene(integrator=integrator, dt=0.01)
    run = _run(scene)
    assert "tether" in run.energy and run.energy["tether"].max() > 0.05 * np.ptp(run.energy["gravitational"])
    total = run.energy["total"]
    kept = abs(total - total[0]).max() / np.ptp(run.energy["gravitational"])
    # the symplectic methods keep it to their error; the implicit ones only lose it (they damp)
    if integrator in ("implicit-euler", "bdf2"):
        assert total[-1] < total[0] and np.all(np.diff(total) < 1e-9)
    else:
        assert kept < 0.05, kept


def test_the_stability_guard_counts_its_stiffness():
    """A stiff tether (k = 40 against the springs' 1) sets the highest frequency: each point of
    mass 1 has omega of at least sqrt(40), and the paper's method's limit is 2 / omega."""
    scene = _scene()
    plain = stability(sim2d.build_model(scene)).max_dt("semi-implicit-euler")
    tethered = stability(sim2d.build_model(scene, forces=tether(40.0))).max_dt("semi-implicit-euler")
    assert tethered < plain and tethered <= 2 / np.sqrt(40.0) * 1.0001


def test_the_static_solve_finds_the_tethered_rest_and_counts_its_energy():
    """A free point hangs where the tether, the springs and gravity balance: at the rest the
    net force is zero, and the energy is the least nearby."""
    scene = _scene()
    model = sim2d.build_model(scene, forces=tether())
    rest = solve_static(scene, model, tolerance=1e-10)
    assert rest.residual < 1e-10
    assert rest.trajectory.energy["tether"][0] > 0
    x = rest.trajectory.x[-1]
    energy = sum(v for k, v in model.energies(x, np.zeros_like(x)).items() if k != "kinetic")
    rng = np.random.default_rng(1)
    for _ in range(5):
        nudged = x + np.where(model.surface.free[..., None], 1e-3 * rng.standard_normal(x.shape), 0.0)
        assert sum(v for k, v in model.energies(nudged, np.zeros_like(x)).items() if k != "kinetic") > energy


def test_the_live_ledger_shows_its_energy_and_balances():
    scene = _scene()
    live = LiveRun(scene, forces=tether())
    kinetic = 0.0
    for _ in range(20):
        live.step(10)
        kinetic = max(kinetic, live.energies()["kinetic"])
    energies = live.energies()
    assert energies["tether"] > 0.1 * kinetic > 0
    # what is left over is the paper's method's own error, a few per cent of the motion's energy at dt = 0.01 s
    assert abs(live.residual()) < 0.05 * kinetic


def test_a_3d_run_takes_it_too():
    scene = sim3d.load_scene("paper-5x5-3d").replace(duration=1.0)
    runs = [sim3d.simulate(s, model=sim3d.build_model(s, forces=tether()))
            for s in (scene.replace(backend="numpy"), scene.replace(backend="numba"))]
    assert np.abs(runs[0].x - runs[1].x).max() < 1e-12 * np.abs(runs[0].x).max()
    assert runs[0].energy["tether"][-1] > 0


class DoubledSprings(Elasticity):
    """A student's change of the springs' force, by a subclass: twice Hooke's force."""

    def add_force(self, F, x, v, t, springs, work):
        super().add_force(F, x, v, t, springs, work)
        super().add_force(F, x, v, t, springs, work)


def test_a_term_that_changes_a_twins_force_runs_its_own_code_on_the_compiled_backend():
    """It inherits the compiled twin's name, not its force: the kernels must not stand in for it."""
    scene = _scene("numba", kc=0.0)
    model = sim2d.build_model(scene.replace(km=0.0), forces=(lambda surface: DoubledSprings(surface, 1.0),))
    assert twin_of(model.terms[-1]) is None
    x = perturbed(model.surface.positions, 0.05)
    expected = sim2d.build_model(scene.replace(km=2.0, backend="numpy")).force(x)
    np.testing.assert_allclose(model.force(x), expected, rtol=0, atol=1e-12)
    assert "elasticity (no compiled twin)" in describe(scene, model)
