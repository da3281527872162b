"""Running a scene: build its model, step it, sample it, and stop cleanly if it blows up.

The loop is the paper's section 5: for t = 0, dt, 2 dt, ...: forces, accelerations, velocities,
positions (inside the integrator), then the constraints. Every ``sample_every`` seconds the
state and its energies are saved; every :data:`CHECK_EVERY` steps the run is checked for
divergence, since an explicit method can run away for many steps before anything is
non-finite.
"""

from collections.abc import Callable

import numpy as np

from .errors import BlowUpError, SceneError
from .integrators import make_integrator
from .model import Model, State
from .profile import Timers
from .scene import Scene, table_of
from .springs import SpringGeometry
from .stability import gershgorin, stability
from .surface import Surface, grid_positions
from .trajectory import LOSSES, Trajectory

__all__ = ["MAX_STRETCH", "Guard", "build_model", "memory_needed", "simulate", "with_world"]

#: A spring longer than this many rest lengths means the run has diverged...
MAX_STRETCH = 1000.0
#: ... and so does a total energy grown by this many times the system's energy scale.
ENERGY_GROWTH = 100.0
#: Steps between divergence checks (and at every sample).
CHECK_EVERY = 25
#: About how many (rows, cols, dim) arrays a run holds besides its samples: the model, the
#: state, every term's and integrator's buffers (measured: 58 at 256 x 256 in 3D, rounded up),
#: and on the numba backend the compiled forces' tables and buffers (about 17 more in 3D).
ARRAYS_A_RUN_HOLDS = 64
COMPILED_ARRAYS = 18


def build_model(scene: Scene, world=None, forces=()) -> Model:
    """The model of a scene: its surface, the force terms it uses (its front end's among them),
    its constraints, and the recipe of its world of moving bodies.

    world: that recipe, if made already (default: the scene's front end makes it); forces:
    functions of the surface that make more force terms (a live window's hand).
    """
    front_end = scene.front_end
    if front_end.surface is not None:
        x0, explicit = front_end.surface(scene)
    else:
        x0, explicit = grid_positions(scene.rows, scene.cols, scene.spacing, scene.origin, scene.row_dir,
                                      scene.col_dir), None
    present, fixed = scene.point_masks()
    surface = Surface(x0, scene.mass, fixed, present, explicit=explicit)
    terms = tuple(front_end.forces(scene, surface)) + tuple(make(surface) for make in forces)
    model = Model(surface, km=scene.km, kc=scene.kc, damping=scene.damping, gravity=scene.gravity, forces=terms,
                  obstacles=scene.solids(), world=world if world is not None else front_end.world(scene),
                  self_collision=front_end.self_contact(scene, surface),
                  backend=scene.backend, yield_strain=scene.yield_strain, break_strain=scene.break_strain,
                  velocity=scene.velocity)
    _check_representable(model, scene)
    return model


def _check_representable(model: Model, scene: Scene) -> None:
    """Refuse values that each pass their own check but together leave floating point (a
    spacing of 1e300 m, a stiffness of 1e300 N/m on 1 kg, a mass of 5e-324 kg): the run would
    be all inf and nan."""
    s = model.surface
    with np.errstate(all="ignore"):
        rest = [r[m] for r, m in zip(s.spring_rest_length, s.spring_present) if m.any()]
        if not np.isfinite(s.positions).all() or any(not np.isfinite(r).all() or (r <= 0).any() for r in rest):
            raise SceneError(f"{scene.source}: 'spacing' {scene.spacing:g} m (with 'origin' and the grid) "
                             "overflows the numbers a run can hold: use metres of a sane size")
        if not np.isfinite(model.inverse_mass).all():
            raise SceneError(f"{scene.source}: 'mass' is too small: 1 / mass overflows (at least 1e-300 kg a point)")
        if not np.isfinite(gershgorin(model)):
            raise SceneError(f"{scene.source}: 'km' {scene.km:g} and 'kc' {scene.kc:g} on masses of "
                             f"{float(s.mass[s.present].min()):g} kg overflow: the springs' frequency "
                             "is beyond floating point")
        if not np.isfinite(model.energy_scale()):
            raise SceneError(f"{scene.source}: 'gravity' {list(scene.gravity)} on this surface overflows: "
                             "its energy is beyond floating point")


def memory_needed(scene: Scene) -> tuple[int, int]:
    """(bytes the saved samples take, bytes the rest of a run takes), estimated before it starts:
    positions and velocities of every sample, and :data:`ARRAYS_A_RUN_HOLDS` arrays of the grid."""
    field = int(np.prod(scene.grid_shape)) * scene.dim * 8
    samples = scene.step_count // scene.sample_stride + 2
    arrays = ARRAYS_A_RUN_HOLDS + (COMPILED_ARRAYS if scene.backend == "numba" else 0)
    # springs that yield or break: each sample's rest length (8 bytes) and intact flag (1) of 4 families
    springs = 4 * scene.rows * scene.cols * 9 if scene.yield_strain or scene.break_strain else 0
    return samples * (2 * field + springs + 8 * 8), arrays * field


def simulate(scene: Scene, model: Model | None = None, timers: Timers | None = None,
             progress: Callable[[int], object] | None = None) -> Trajectory:
    """Run ``scene`` from rest for its duration; returns the sampled :class:`Trajectory`.

    model: the scene's model, if already built (see :func:`build_model`); timers: filled with
    the time each part of the step takes (see :mod:`sim3d.core.profile`); progress: told how
    many more steps are done, every few steps (a progress bar's ``update``).
    Raises :class:`BlowUpError` (naming the step, the time and a smaller dt) if it diverges.
    """
    model = model or build_model(scene)
    integrator = make_integrator(scene.integrator, model, timers)
    state = model.initial_state()
    steps, stride, dt = scene.step_count, scene.sample_stride, scene.dt
    samples = []
    guard = Guard(model, scene, state)
    with np.errstate(over="ignore", invalid="ignore"):
        for step in range(steps + 1):
            if step % stride == 0 or step == steps:
                samples.append(_sample(model, state, guard.geometry))
                guard.check(state, step, samples[-1][3])
            elif step % CHECK_EVERY == 0:
                guard.check(state, step)
            if progress is not None and step and step % CHECK_EVERY == 0:
                progress(CHECK_EVERY)
            if step < steps:
                integrator.step(state, dt)
    if progress is not None:
        progress(steps - steps // CHECK_EVERY * CHECK_EVERY)
    t = np.array([s[0] for s in samples])
    x = np.stack([s[1] for s in samples])
    v = np.stack([s[2] for s in samples])
    kinds = list(samples[0][3])         # trajectory.ENERGY_KINDS, and its own terms'
    energy = {kind: np.array([s[3][kind] for s in samples]) for kind in kinds}
    energy["total"] = sum(energy[kind] for kind in kinds)
    springs = None
    if state.springs is not None:
        energy.update({kind: np.array([s[5][kind] for s in samples]) for kind in LOSSES})
        springs = {name: np.stack([s[5][name] for s in samples]) for name in ("rest", "intact")}
    if state.world is None:
        return Trajectory(scene, t, x, v, energy, None, springs)
    return Trajectory(with_world(scene, state.world), t, x, v, energy, np.stack([s[4] for s in samples]), springs)


def _sample(model: Model, state: State, geometry: SpringGeometry):
    poses = state.world.poses() if state.world is not None else None
    springs = None
    if state.springs is not None:
        s = state.springs
        springs = {"plastic": s.plastic, "fracture": s.fracture, "rest": np.concatenate(s.rest),
                   "intact": np.concatenate(s.intact)}
    return (state.t, np.ascontiguousarray(state.x), np.ascontiguousarray(state.v),
            model.energies_of(state, geometry), poses, springs)


def with_world(scene: Scene, world) -> Scene:
    """The scene with its rigid bodies as the world has them (a user's own shapes included)."""
    return scene.replace(obstacles=[table_of(o) for o in scene.solids()] + [table_of(o) for o in world.tables()])


class Guard:
    """Stops a run that diverges: non-finite values, a spring stretched :data:`MAX_STRETCH`
    fold, or — unless a force or bodies that the scene moves feed energy in — a total energy
    grown by :data:`ENERGY_GROWTH` times the system's energy scale."""

    def __init__(self, model: Model, scene: Scene, state: State, explained: bool = False):
        """explained: the caller accounts for all work done from outside (an energy ledger
        gives :meth:`check` its residual), so that the energy check applies whatever the forces."""
        self.model, self.scene = model, scene
        self.geometry = SpringGeometry(model.surface)      # the run's buffers for its checks
        self.start = sum(model.energies_of(state).values())
        self.scale = model.energy_scale()
        if state.world is not None:     # the bodies' own energy, which their engine integrates to first order
            self.scale += state.world.energy_scale(model.size())
        self.energy_can_grow = not explained and (any(term.feeds_energy for term in model.terms)
                                                  or (state.world is not None and state.world.driven))

    def check(self, state: State, step: int, energies: dict | None = None, unexplained: float | None = None) -> None:
        """Raise :class:`BlowUpError` if the run at ``state`` (step ``step``) has diverged.
        energies: the state's, if measured already; unexplained: the energy gained that no
        known work explains [J] (an energy ledger's residual; default: all the energy gained)."""
        if not (np.isfinite(state.x).all() and np.isfinite(state.v).all()):
            problem = "positions or velocities are no longer finite"
        else:
            stretch = self.model.max_stretch(state.x, self.geometry, state.springs)
            energies = energies or self.model.energies_of(state, self.geometry)
            gained = sum(energies.values()) - self.start if unexplained is None else unexplained
            growth = 0.0 if self.energy_can_grow else gained / self.scale
            if stretch <= MAX_STRETCH and growth <= ENERGY_GROWTH:
                return
            problem = (f"a spring is {stretch:.3g} times its rest length" if stretch > MAX_STRETCH else
                       f"its energy grew by {growth:.3g} times its scale")
        raise BlowUpError(f"{self.scene.name}: the run blew up at step {step} (t = {state.t:.6g} s): {problem}; "
                          + _advice(self.model, self.scene))


def _advice(model: Model, scene: Scene) -> str:
    with np.errstate(all="ignore"):
        limit = stability(model)
    if not np.isfinite(limit.omega):
        return f"its highest frequency is beyond floating point: try a smaller dt (e.g. --dt {scene.dt / 4:.3g})"
    bound = limit.max_dt(scene.integrator)
    if bound is None:
        return (f"{scene.integrator} gains energy at every dt; try semi-implicit-euler, whose largest stable dt "
                f"here is about {limit.max_dt('semi-implicit-euler'):.3g} s")
    if bound == np.inf:
        return (f"{scene.integrator} is stable for any dt, so the scene itself must be feeding it energy; "
                f"a smaller dt (e.g. --dt {scene.dt / 4:.3g}) resolves its motion better")
    advice = f"the largest stable dt for {scene.integrator} is about {bound:.3g} s (highest frequency " \
             f"{limit.omega:.3g} rad/s, at rest)"
    if scene.dt > 0.5 * bound:         # loaded, the surface is stiffer than at rest: keep a margin
        return f"dt = {scene.dt:g} s is too large: {advice}; try a smaller dt (e.g. --dt {0.5 * bound:.3g})"
    return (f"dt = {scene.dt:g} s is below {advice}, but large deformations stiffen the springs; "
            f"try a smaller dt (e.g. --dt {scene.dt / 4:.3g})")
