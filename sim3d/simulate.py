"""Running a scene: build its model, step it, sample it, and stop cleanly if it blows up.

The loop is the paper's section 5: for t = 0, dt, 2 dt, ...: forces, accelerations, velocities,
positions (inside the integrator), then the constraints. Every ``sample_every`` seconds the
state and its energies are saved; every :data:`CHECK_EVERY` steps the run is checked for
divergence, since an explicit method can run away for many steps before anything is
non-finite.
"""

import numpy as np

from .errors import BlowUpError, SceneError
from .integrators import make_integrator
from .model import Model, State
from .forces import Wind
from .obstacles import HalfPlane
from .scene import Scene
from .solids import Box, Capsule, Cylinder, Sphere
from .surface import Surface, grid_positions
from .trajectory import ENERGY_KINDS, Trajectory

__all__ = ["MAX_STRETCH", "OBSTACLE_CLASSES", "WORLD_BUILDERS", "build_model", "build_obstacle", "build_world",
           "simulate"]

#: A spring longer than this many rest lengths means the run has diverged...
MAX_STRETCH = 1000.0
#: ... and so does a total energy grown by this many times the system's energy scale.
ENERGY_GROWTH = 100.0
#: Steps between divergence checks (and at every sample).
CHECK_EVERY = 25


#: The class of each obstacle shape of a scene file; its fields are the table's keys.
OBSTACLE_CLASSES = {"half-plane": HalfPlane, "sphere": Sphere, "box": Box, "cylinder": Cylinder, "capsule": Capsule}


#: Builders of the rigid bodies of a scene that move or may (pymunk in 2D), by dimension:
#: ``builder(scene) -> RigidWorld``. The package that owns them registers here on import
#: (:mod:`sim2d` does), so that this core never imports it.
WORLD_BUILDERS = {}


def build_obstacle(spec: dict):
    """The obstacle described by one validated ``[[obstacles]]`` table of a solid that never
    moves (the shapes of :data:`OBSTACLE_CLASSES`)."""
    keys = {key: value for key, value in spec.items() if key != "shape"}
    return OBSTACLE_CLASSES[spec["shape"]](**keys)


def build_world(scene: Scene):
    """The scene's rigid bodies as a :class:`~sim3d.obstacles.RigidWorld`, or None if it has none."""
    rigid = scene.rigid_bodies()
    if not rigid:
        return None
    if scene.dim not in WORLD_BUILDERS:
        raise SceneError(f"{scene.source}: {rigid[0]['shape']} obstacles are pymunk bodies: import sim2d to build them")
    return WORLD_BUILDERS[scene.dim](scene)


def build_model(scene: Scene, world=None) -> Model:
    """The model of a scene: its surface, the force terms it uses, its constraints.

    world: the scene's rigid bodies, if already built (default: :func:`build_world`).
    """
    x0 = grid_positions(scene.rows, scene.cols, scene.spacing, scene.origin, scene.row_dir, scene.col_dir)
    present, fixed = scene.point_masks()
    surface = Surface(x0, scene.mass, fixed, present)
    wind = None
    if any(scene.wind) and scene.wind_drag > 0:
        wind = Wind(scene.wind, present, gust=scene.wind_gust, period=scene.wind_period, drag=scene.wind_drag)
    fixed_solids = [build_obstacle(o) for o in scene.fixed_solids()]
    return Model(surface, km=scene.km, kc=scene.kc, damping=scene.damping, gravity=scene.gravity, wind=wind,
                 obstacles=fixed_solids, world=world if world is not None else build_world(scene))


def simulate(scene: Scene, model: Model | None = None) -> Trajectory:
    """Run ``scene`` from rest for its duration; returns the sampled :class:`Trajectory`.

    model: the scene's model, if already built (see :func:`build_model`).
    Raises :class:`BlowUpError` (naming the step, the time and a smaller dt) if it diverges.
    """
    model = model or build_model(scene)
    integrator = make_integrator(scene.integrator, model)
    state = model.initial_state()
    steps, stride, dt = scene.step_count, scene.sample_stride, scene.dt
    samples = []
    guard = _Guard(model, scene)
    with np.errstate(over="ignore", invalid="ignore"):
        for step in range(steps + 1):
            if step % stride == 0 or step == steps:
                samples.append(_sample(model, state))
                guard.check(state, step, samples[-1][3])
            elif step % CHECK_EVERY == 0:
                guard.check(state, step)
            if step < steps:
                integrator.step(state, dt)
                state.t = (step + 1) * dt   # no round-off drift in the clock
    t = np.array([s[0] for s in samples])
    x = np.stack([s[1] for s in samples])
    v = np.stack([s[2] for s in samples])
    energy = {kind: np.array([s[3][kind] for s in samples]) for kind in ENERGY_KINDS}
    energy["total"] = sum(energy[kind] for kind in ENERGY_KINDS)
    if model.world is None:
        return Trajectory(scene, t, x, v, energy)
    return Trajectory(_with_world(scene, model.world), t, x, v, energy, np.stack([s[4] for s in samples]))


def _sample(model: Model, state: State):
    poses = model.world.poses() if model.world is not None else None
    return (state.t, np.ascontiguousarray(state.x), np.ascontiguousarray(state.v),
            _energies(model, state.x, state.v), poses)


def _energies(model: Model, x: np.ndarray, v: np.ndarray) -> dict[str, float]:
    """The surface's energies at (x, v) and the world's bodies' energy now [J]."""
    energies = model.energies(x, v)
    if model.world is not None:
        energies["bodies"] = model.world.energy()
    return energies


def _with_world(scene: Scene, world) -> Scene:
    """The scene with its rigid bodies as the world has them (a user's own shapes included)."""
    return scene.replace(obstacles=scene.fixed_solids() + world.specs())


class _Guard:
    """Stops a run that diverges: non-finite values, a spring stretched :data:`MAX_STRETCH`
    fold, or — unless wind or kinematic bodies feed energy in — a total energy grown by
    :data:`ENERGY_GROWTH` times the system's energy scale."""

    def __init__(self, model: Model, scene: Scene):
        self.model, self.scene = model, scene
        x = model.surface.positions
        self.start = sum(_energies(model, x, np.zeros_like(x)).values())
        self.scale = model.energy_scale()
        if model.world is not None:     # the bodies' own energy, which pymunk integrates to first order
            size = float(np.linalg.norm(np.ptp(x.reshape(-1, model.surface.dim), axis=0)))
            self.scale += model.world.energy_scale(size)
        # wind and bodies that the scene moves feed energy in
        self.energy_can_grow = (any(term.name == "wind" for term in model.terms)
                                or (model.world is not None and model.world.driven))

    def check(self, state: State, step: int, energies: dict | None = None) -> None:
        if not (np.isfinite(state.x).all() and np.isfinite(state.v).all()):
            problem = "positions or velocities are no longer finite"
        else:
            stretch = self.model.max_stretch(state.x)
            energies = energies or _energies(self.model, state.x, state.v)
            growth = 0.0 if self.energy_can_grow else (sum(energies.values()) - self.start) / self.scale
            if stretch <= MAX_STRETCH and growth <= ENERGY_GROWTH:
                return
            problem = (f"a spring is {stretch:.3g} times its rest length" if stretch > MAX_STRETCH else
                       f"its energy grew by {growth:.3g} times its scale")
        raise BlowUpError(f"{self.scene.name}: the run blew up at step {step} (t = {state.t:.6g} s): {problem}; "
                          + _advice(self.model, self.scene))


def _advice(model: Model, scene: Scene) -> str:
    from .stability import stability   # only once something has gone wrong
    limit = stability(model)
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
