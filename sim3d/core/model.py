"""A simulated system (:class:`Model`), the state of one run of it (:class:`State`), and the
model in motion (:class:`Dynamics`).

- :class:`Model` is what does not change during a run: the surface, the force terms its scene
  uses, its constraints, and the recipe of its world of moving bodies. Only what a scene needs
  is built: a term with a zero coefficient is not in ``terms`` at all and no obstacle means no
  contact pass, so an unused force costs nothing.
- :class:`State` is everything that changes: time, positions, velocities and, where the scene
  has them, the run's own moving bodies (a fresh world for every run) and its contact memory.
  A model simulated twice gives the same run twice; two runs share nothing that changes.
- :class:`Dynamics` evaluates a model for one run, with that run's buffers: the resultant
  force on every point, then ``a = F / m`` (the paper's section 5, first two bullets), with
  fixed points held by their constraint force; and, at the end of a step, the constraints:
  the world's bodies move over the same ``dt`` first, then contact is applied against the
  bodies where they now are, and the reaction impulses go back to them. Integrators
  (:mod:`sim3d.core.integrators`) use a Dynamics and nothing else.
"""

import contextlib
from dataclasses import dataclass, field

import numpy as np

from .constraints import Contacts, ContactState, inverse_mass
from .control import Control
from .forces import Curvature, Damping, Elasticity, ForceTerm, Gravity
from .grid import as_vector_field, vector_field
from .inelastic import Inelastic
from .keys import SCENE_KEYS
from .obstacles import RigidWorld
from .profile import Timers
from .springs import SpringGeometry, SpringState
from .surface import Surface
from .updates import NUMPY_UPDATES

__all__ = ["Dynamics", "Model", "State"]

_UNTIMED = contextlib.nullcontext()


@dataclass(eq=False)
class State:
    """Time t [s], positions x [m] and velocities v [m/s] ((rows, cols, dim) vector fields),
    and the run's own moving bodies (``world``), contact memory (``contact``) and springs that
    yield or break (``springs``, :mod:`sim3d.core.inelastic`), or None."""

    t: float
    x: np.ndarray
    v: np.ndarray
    world: RigidWorld | None = None
    contact: ContactState | None = None
    springs: SpringState | None = None
    _clock: tuple[float, float, int] = field(default=(0.0, 0.0, 0), repr=False)

    def tick(self, dt: float) -> float:
        """Advance the clock by one step of ``dt`` [s] and return the new time: the time of the
        last change of dt plus a whole number of steps, so that no round-off accumulates."""
        start, step, count = self._clock
        if dt != step or self.t != start + count * step:     # a new dt, or a clock set by hand
            start, step, count = self.t, dt, 0
        self._clock = (start, step, count + 1)
        self.t = start + (count + 1) * step
        return self.t


#: The scene keys' defaults, which the model's coefficients take where they are not given.
_DEFAULT = {name: key.default for name, key in SCENE_KEYS.items()}


class Model:
    """The surface, its force terms (only those in use), its constraints, the recipe of its world."""

    def __init__(self, surface: Surface, *, km=_DEFAULT["km"], kc=_DEFAULT["kc"], damping=_DEFAULT["damping"],
                 gravity=None, forces=(), obstacles=(), world=None, self_collision=None, backend=_DEFAULT["backend"],
                 yield_strain=_DEFAULT["yield_strain"], break_strain=_DEFAULT["break_strain"], velocity=None):
        """Coefficients as in a scene file, with its defaults (:data:`~sim3d.core.keys.SCENE_KEYS`;
        ``yield_strain`` and ``break_strain`` too: see :mod:`sim3d.core.inelastic`); ``gravity``:
        a vector [m/s^2] (default: the key table's for the surface's dimension; 0 turns it off);
        ``velocity``: every point's at the start [m/s], a vector
        or a (rows, cols, dim) array (default: at rest); ``forces``: more terms (a front end's, such as wind);
        ``obstacles``: solids that never move; ``world``: a recipe that makes each run a
        :class:`~sim3d.core.obstacles.RigidWorld` of its own (or None); ``self_collision``:
        the surface's contact with itself, made by its front end (3D:
        :class:`~sim3d.self_collision.SelfCollision`), or None; ``backend``: "numpy"
        (the reference) or "numba" (the same forces and updates, compiled)."""
        self.surface = surface
        if gravity is None:
            gravity = SCENE_KEYS["gravity"].default_for(surface.dim)
        gravity = np.asarray(gravity, dtype=float)
        #: the coefficients of the paper's springs and of the damping [N/m, N m/rad^2, kg/s]
        self.km, self.kc, self.damping = float(km), float(kc), float(damping)
        #: the acceleration of gravity [m/s^2], (dim,) (zero: no gravity term)
        self.gravity = gravity
        terms: list[ForceTerm] = []
        if np.any(gravity):
            terms.append(Gravity(surface.mass, gravity))
        if km:
            terms.append(Elasticity(surface, km))
        curvature = Curvature(surface, kc) if kc else None
        if curvature is not None:
            terms.append(curvature)
        if damping:
            terms.append(Damping(surface, damping))
        self.terms = tuple(terms) + tuple(forces)
        self.world = world
        self.backend = backend
        #: the compiled resultant of the standard terms (backend "numba"), or None
        self.compiled = None
        #: the integrators' vector updates (:class:`~sim3d.core.updates.NumpyUpdates`, or their compiled twin)
        self.updates = NUMPY_UPDATES
        if backend == "numba":
            from .compiled import UPDATES, CompiledForces  # numba is imported only when asked for
            compiled = CompiledForces(surface, self.terms)
            self.compiled = compiled if compiled.terms else None
            self.updates = UPDATES
        elif backend != "numpy":
            raise ValueError(f"backend must be 'numpy' or 'numba', got {backend!r}")
        self.contacts = (Contacts(surface, obstacles, self_collision, compiled=backend == "numba")
                         if obstacles or world is not None or self_collision is not None else None)
        #: yield and fracture of the Hooke springs, or None (the scene has neither)
        self.inelastic = None
        if (yield_strain or break_strain) and km:
            self.inelastic = Inelastic(surface, km, curvature, yield_strain, break_strain)
        #: every free point's velocity at the start [m/s] (rows, cols, dim), or None (at rest)
        self.initial_velocity = None
        if velocity is not None and np.any(velocity):
            self.initial_velocity = np.where(surface.free[..., None], np.broadcast_to(
                np.asarray(velocity, float), surface.positions.shape), 0.0)
        #: whether some force depends on the velocity (integrators that split x and v care)
        self.velocity_dependent = any(term.uses_velocity for term in self.terms)
        #: 1 / m at free points, 0 at held ones, as a (rows, cols, dim) vector field
        self.inverse_mass = vector_field(surface.rows, surface.cols, surface.dim)
        self.inverse_mass[...] = inverse_mass(surface)[..., None]
        #: 1.0 at free points, 0.0 at held ones, (rows, cols, dim): filters the implicit solves
        self.free_filter = (self.inverse_mass > 0).astype(float)
        # 1 / rest length of each spring, 0 where a family's shift is not a spring
        self._inverse_rest_length = [present / rest for present, rest in
                                     zip(surface.spring_present, surface.spring_rest_length)]

    def initial_state(self) -> State:
        """A run's start: the surface at rest in its initial configuration at ``t = 0``, with a
        world of its own."""
        s = self.surface
        x = vector_field(s.rows, s.cols, s.dim)
        x[...] = s.positions
        v = vector_field(s.rows, s.cols, s.dim)
        if self.initial_velocity is not None:
            v[...] = self.initial_velocity
        world = self.world() if self.world is not None else None
        contact = self.contacts.start(x, world) if self.contacts is not None else None
        springs = self.inelastic.start() if self.inelastic is not None else None
        return State(0.0, x, v, world, contact, springs)

    def dynamics(self, timers: Timers | None = None, control: Control | None = None) -> "Dynamics":
        """The model in motion, with buffers of its own (and ``timers``, to profile a run;
        ``control``, a user's input from outside, :mod:`sim3d.core.control`)."""
        return Dynamics(self, timers, control)

    def force(self, x: np.ndarray, v: np.ndarray | None = None, t: float = 0.0) -> np.ndarray:
        """The sum of the force terms [N] at any (rows, cols, dim) positions and velocities, as a
        new array — before the fixed points' constraint force, which cancels it there. A
        convenience for tests and notebooks (a run uses :meth:`Dynamics.resultant`)."""
        v = np.zeros_like(x) if v is None else v
        out = vector_field(*np.shape(x))
        return np.array(self.dynamics().resultant(as_vector_field(x), as_vector_field(v), out, t))

    def energies(self, x: np.ndarray, v: np.ndarray, geometry: SpringGeometry | None = None,
                 springs: SpringState | None = None) -> dict[str, float]:
        """The surface's kinetic, gravitational, elastic, curvature and gas energy [J] (zero for
        unused terms), the energy of each other term that stores some (by its ``energy_name``),
        and "bodies": 0 here (the world's bodies are not a function of x and v; a run
        adds their energy, see :func:`~sim3d.core.simulate.simulate`). ``geometry``: buffers to
        measure the springs into (a run's own; default: new ones); ``springs``: a run's own
        (default: as built)."""
        x, v = as_vector_field(x), as_vector_field(v)
        energies = {"kinetic": 0.5 * float(np.sum(self.surface.mass[..., None] * v * v)),
                    "gravitational": 0.0, "elastic": 0.0, "curvature": 0.0, "gas": 0.0, "bodies": 0.0}
        for name, energy in self._stored(x, v, geometry, springs):
            energies[name] = energies.get(name, 0.0) + energy
        return energies

    def stored_energy(self, x: np.ndarray, v: np.ndarray, geometry: SpringGeometry | None = None,
                      springs: SpringState | None = None) -> float:
        """The energy the force terms store at (x, v) [J]: :meth:`energies` but the kinetic."""
        x, v = as_vector_field(x), as_vector_field(v)
        return sum(energy for _, energy in self._stored(x, v, geometry, springs))

    def _stored(self, x, v, geometry, springs):
        """(energy name, energy [J]) of each term that stores some: on the numba backend, a
        grid's springs and angles summed in one compiled pass; the others by their own code,
        the springs measured for them only if one needs them; ``x`` and ``v`` vector fields."""
        compiled = (self.compiled.energies(x, springs) if self.compiled is not None and self.compiled.one_pass
                    else {})
        rest = [term for n, term in enumerate(self.terms) if term.energy_name and n not in compiled]
        measured = ((geometry or SpringGeometry(self.surface)).measure(x, springs)
                    if any(term.uses_springs for term in rest) else None)
        for n, energy in compiled.items():
            yield self.terms[n].energy_name, energy
        for term in rest:
            yield term.energy_name, term.energy(x, v, measured)

    def energies_of(self, state: State, geometry: SpringGeometry | None = None) -> dict[str, float]:
        """The surface's energies at ``state`` and, if it has a world, its bodies' energy now [J]."""
        energies = self.energies(state.x, state.v, geometry, state.springs)
        if state.world is not None:
            energies["bodies"] = state.world.energy()
        return energies

    def size(self) -> float:
        """The size of the surface at rest [m]: the diagonal of its bounding box."""
        x = self.surface.positions
        return float(np.linalg.norm(np.ptp(x.reshape(-1, self.surface.dim), axis=0)))

    def energy_scale(self) -> float:
        """A size of this system's energy [J], the same wherever its origin is, to tell a blow-up
        from ordinary motion: the largest of each term's own scale (the work of gravity over the
        surface's size, the energy of every spring stretched by a hundredth of its rest length)
        and the elastic and curvature energy it starts with."""
        x = self.surface.positions
        start = self.energies(x, np.zeros_like(x))
        scales = [term.energy_scale(self.size()) for term in self.terms]
        return max(*scales, start["elastic"] + start["curvature"], 1e-300)

    def diagonal(self) -> tuple[np.ndarray, np.ndarray]:
        """Each point's estimated diagonal of ``-dF/dx`` [N/m] and of ``-dF/dv`` [kg/s], both
        (rows, cols): the sum of the terms' (see :meth:`ForceTerm.add_diagonal`)."""
        s = self.surface
        stiffness, damping = np.zeros(s.rows * s.cols), np.zeros(s.rows * s.cols)
        for term in self.terms:
            term.add_diagonal(stiffness, damping)
        return stiffness.reshape(s.rows, s.cols), damping.reshape(s.rows, s.cols)

    def max_stretch(self, x: np.ndarray, geometry: SpringGeometry | None = None,
                    springs: SpringState | None = None) -> float:
        """Largest ratio of a spring's length to its rest length (1 at rest); ``geometry`` as in
        :meth:`energies`; ``springs``: a run's own (:mod:`.inelastic`), whose rest lengths count
        and whose broken springs do not (a piece torn off goes where it will)."""
        measured = (geometry or SpringGeometry(self.surface)).measure(as_vector_field(x))
        if springs is None:
            return max([1.0] + [float(np.max(length * inverse)) for length, inverse in
                                zip(measured.length, self._inverse_rest_length) if length.size])
        return max([1.0] + [float(np.max(length[intact] / rest[intact])) for length, rest, intact in
                            zip(measured.length, springs.rest, springs.intact) if intact.any()])

    def starting_inside(self) -> list[tuple[str, int]]:
        """(obstacle name, how many free points) for each obstacle that points start inside."""
        if self.contacts is None:
            return []
        state = self.initial_state()
        return self.contacts.starting_inside(state.x, state.contact.obstacles)


class Dynamics:
    """A model in motion for one run: forces, accelerations, their derivative and the
    constraints, with the run's own buffers; ``timers`` (a :class:`~sim3d.core.profile.Timers`),
    if given, add up the time each part takes; ``control`` (a :class:`~sim3d.core.control.Control`),
    if given, acts through force terms of its own, after the model's (:attr:`terms`)."""

    def __init__(self, model: Model, timers: Timers | None = None, control: Control | None = None):
        self.model, self.timers, self.control = model, timers, control
        #: the model's force terms, then the control's
        self.terms = model.terms + (control.forces(model.surface) if control is not None else ())
        self.springs = SpringGeometry(model.surface)
        #: the springs of the state being stepped, where they yield or break (see :meth:`begin`)
        self.run_springs: SpringState | None = None
        #: whether the last step's end changed a spring (it yielded or broke)
        self.springs_changed = False
        #: who listens to the steps (an energy ledger's books, :mod:`sim3d.apps.ledger`), or
        #: None: it hears each stage of a step's velocity change and the constraint pass
        self.listener = None
        self.work = [term.workspace() for term in self.terms]
        self._terms = list(zip(self.terms, self.work))
        self._needs_springs = any(term.uses_springs for term in self.terms)
        compiled = model.compiled
        self._compiled_buffers = compiled.buffers() if compiled is not None else None
        self._force = vector_field(*model.surface.positions.shape) if compiled is not None else None
        #: the terms the compiled resultant leaves to their own code (all of them on numpy)
        self._uncompiled = [n for n in range(len(self.terms)) if compiled is None or n not in compiled.indices]
        #: of those, the model's that store no energy (wind): while a listener hears each stage's
        #: force of them, the step and the listener share one evaluation at a stage. A model's
        #: term is a function of (x, v, t) alone (one that reads the run's springs aside); a
        #: control's may change between two evaluations at the same (x, v, t), and is not shared
        #: (n -> the positions, velocities and time it was taken at, and the force)
        self._shared = {n for n in self._uncompiled if n < len(model.terms) and not self.terms[n].energy_name
                        and not self.terms[n].uses_springs}
        self._kept: dict[int, tuple] = {}
        own = len(model.terms)
        #: of those, the model's (the control's one term, the hand's pull, is the fused pass's own)
        self._own_uncompiled = [n for n in self._uncompiled if n < own]
        #: whether the paper's step can be taken inside the compiled pass
        self._fusable = compiled is not None and timers is None
        #: the fused pass's ``added``: the sum of the model's terms with code of their own
        self._added = vector_field(*model.surface.positions.shape) if self._fusable and self._own_uncompiled else None
        #: whether the fused pass books the step for a listener, which then need not evaluate
        #: any force: the force of each model's term with code of its own (:attr:`booked`),
        #: and the compiled damping's and the hand's work over the step (:attr:`damping_work`,
        #: :attr:`hand_work` [J])
        self.booking = False
        #: those terms' forces at the last booked step's start, by index
        self.booked = {n: vector_field(*model.surface.positions.shape) for n in self._own_uncompiled}
        self.damping_work = 0.0
        #: the hand's work over the last fused step [J] (the pass books it whether asked or not)
        self.hand_work = 0.0
        self._pull = np.zeros(6)
        #: a (rows, cols, dim) buffer of the run's, for the step's forces and accelerations
        self.scratch = vector_field(*model.surface.positions.shape)
        s = model.surface
        present = [r[m] for r, m in zip(s.spring_rest_length, s.spring_present) if m.any()]
        #: the shortest spring [m]: the scale of the differences' step
        self.spacing = float(min(r.min() for r in present)) if present else 1.0

    def begin(self, state: State) -> None:
        """A step of ``state`` begins: its springs (rest lengths, breaks) are those the forces
        take until the next step begins."""
        self.run_springs = state.springs

    def measure(self, x: np.ndarray, geometry: SpringGeometry | None = None) -> SpringGeometry:
        """The springs at positions ``x`` with the run's springs, measured into ``geometry``
        (default: the run's scratch, :attr:`springs`)."""
        return (geometry or self.springs).measure(x, self.run_springs)

    def resultant(self, x: np.ndarray, v: np.ndarray, out: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Sum of every force term at (x, v) and time t into ``out`` [N], shape (rows, cols, dim)."""
        return self._sum(None, x, v, out, t, self.springs)

    def _sum(self, terms, x, v, out, t, geometry) -> np.ndarray:
        """The sum of the forces of ``terms`` (indices; None: all) into ``out``, measuring the
        springs into ``geometry`` first if a term needs them; on the numba backend, the compiled
        resultant of all the standard terms when ``terms`` has them all, then the rest."""
        compiled = self.model.compiled
        if compiled is not None and (terms is None or compiled.indices <= set(terms)):
            with self._timer("compiled forces"):
                compiled.resultant(out, x, v, self._compiled_buffers, self.run_springs)
            rest = self._uncompiled if terms is None else [n for n in self._uncompiled if n in terms]
            return self._add(rest, x, v, out, t, geometry) if rest else out
        out.fill(0.0)
        return self._add(terms, x, v, out, t, geometry)

    def _add(self, terms, x, v, out, t, geometry) -> np.ndarray:
        """Add the forces of ``terms`` (indices; None: all) to ``out`` with their own code."""
        needs_springs = self._needs_springs if terms is None else any(self._terms[n][0].uses_springs for n in terms)
        shared = self._shared if self.listener is not None else ()
        if self.timers is None and not shared:      # the time step's path: nothing but the physics
            springs = self.measure(x, geometry) if needs_springs else None
            for term, work in (self._terms if terms is None else (self._terms[n] for n in terms)):
                term.add_force(out, x, v, t, springs, work)
            return out
        springs = None
        if needs_springs:
            with self._timer("spring geometry"):
                springs = self.measure(x, geometry)
        for n in range(len(self.terms)) if terms is None else terms:
            if n in shared:                 # the force kept from the listener's evaluation at (x, v, t)
                out += self._shared_force(n, x, v, t)
                continue
            term, work = self._terms[n]
            with self._timer(term.name):
                term.add_force(out, x, v, t, springs, work)
        return out

    @property
    def controlled(self) -> bool:
        """Whether the run's control acts now (a hand holds a point): its terms add a force."""
        return self.control is not None and self.control.acting

    @property
    def velocity_dependent(self) -> bool:
        """Whether some force depends on the velocity now (the model's, or the control's while
        it acts: a hand's damping)."""
        return self.model.velocity_dependent or self.controlled

    @property
    def fusable(self) -> bool:
        """Whether the paper's step can be taken inside the compiled force pass itself
        (:meth:`forces_then_step`): on the numba backend, with no timers (a closed surface's
        in two compiled passes, the forces then the step). A listener hears the step's one
        stage before the pass."""
        return self._fusable

    def forces_then_step(self, state: State, dt: float) -> None:
        """The forces and the paper's step, ``v += a dt; x += v dt``, in one compiled pass (where
        :attr:`fusable`). The model's terms with code of their own (wind) are summed first, at
        the same (x, v, t), and the pass adds their sum to its own; the hand's pull (the
        control's one term) is the pass's own. The same numbers as the two apart, bit for bit,
        where at most one such term adds a force once (with more, their sum is added at once:
        the same to round-off)."""
        added = None
        if self._own_uncompiled:
            added = self._added
            added.fill(0.0)
            if self.booking:
                self._book(state, added)
            else:
                self._add(self._own_uncompiled, state.x, state.v, added, state.t, self.springs)
        self.damping_work, self.hand_work = self.model.compiled.forces_then_step(
            self._force, state.x, state.v, self._compiled_buffers, state.springs, self.model.inverse_mass, dt,
            added, self.booking, self._hand_pull() if self.controlled else None)

    def _hand_pull(self) -> np.ndarray:
        """The hand's spring as the fused pass takes it: (flat point, stiffness, damping, target...)."""
        hand, pull = self.control.hand, self._pull
        pull[0] = hand.point[0] * self.model.surface.cols + hand.point[1]
        pull[1], pull[2] = hand.stiffness, hand.damping
        pull[3:3 + hand.target.size] = hand.target
        return pull

    def _book(self, state: State, added: np.ndarray) -> None:
        """The forces of the model's terms with code of their own at ``state``, each kept for
        the listener in :attr:`booked` and summed into ``added``, in order (:meth:`_add`'s sum)."""
        needs_springs = any(self.terms[n].uses_springs for n in self.booked)
        springs = self.measure(state.x) if needs_springs else None
        for n, force in self.booked.items():
            term, work = self._terms[n]
            force.fill(0.0)
            term.add_force(force, state.x, state.v, state.t, springs, work)
            added += force

    def _timer(self, name: str):
        """The timer called ``name``, or a context that does nothing when the run is not timed."""
        return _UNTIMED if self.timers is None else self.timers[name]

    def acceleration(self, x: np.ndarray, v: np.ndarray, out: np.ndarray, t: float = 0.0) -> np.ndarray:
        """``a = F / m`` [m/s^2] into ``out``, zero at fixed points (their constraint force): a
        stage of the step's velocity change (:meth:`stage`)."""
        self.resultant(x, v, out, t)
        out *= self.model.inverse_mass
        self.stage(x, v, t)
        return out

    def stage(self, x: np.ndarray, v: np.ndarray, t: float) -> None:
        """The step's velocity change uses the forces at (x, v, t): the listener, if any, hears it."""
        if self.listener is not None:
            self.listener.stage(x, v, t)

    def force_of(self, n: int, x: np.ndarray, v: np.ndarray, t: float, out: np.ndarray) -> np.ndarray:
        """The force of term ``n`` of :attr:`terms` alone at (x, v, t) into ``out`` [N]."""
        if self.listener is not None and n in self._shared:
            out[...] = self._shared_force(n, x, v, t)
            return out
        return self._sum([n], x, v, out, t, self.springs)

    def _shared_force(self, n: int, x, v, t) -> np.ndarray:
        """The force of term ``n`` at (x, v, t): kept from its last evaluation if that was at the
        same positions, velocities and time (compared by value: cheaper than most such terms),
        else evaluated and kept."""
        kept = self._kept.get(n)
        if kept is not None and kept[2] == t and np.array_equal(kept[0], x) and np.array_equal(kept[1], v):
            return kept[3]
        term, work = self._terms[n]
        if kept is None:
            kept = (np.empty_like(x), np.empty_like(v), t, np.empty_like(x))
        at_x, at_v, _, force = kept
        force.fill(0.0)
        with self._timer(term.name):
            term.add_force(force, x, v, t, None, work)     # (a shared term reads no springs)
        np.copyto(at_x, x)
        np.copyto(at_v, v)
        self._kept[n] = (at_x, at_v, t, force)
        return force

    def constrain(self, state: State, dt: float) -> None:
        """Apply the position constraints (contact) at the end of a step of ``dt`` [s], after
        moving the run's rigid bodies over the same step."""
        listener = self.listener if state.world is not None or state.contact is not None else None
        if listener is not None:
            listener.before_constraints(state)
        if state.world is not None:
            with self._timer("rigid bodies"):
                state.world.advance(dt)
        touched = False
        if state.contact is not None:
            with self._timer("contact"):
                touched = self.model.contacts.apply(state.x, state.v, dt, state.t, state.contact)
        if listener is not None:
            listener.after_constraints(state, touched)
        if state.springs is not None:       # the springs yield and break where the step left them
            with self._timer("yield and fracture"):
                self.springs_changed = self.model.inelastic.update(state.springs,
                                                                   self.springs.measure(state.x, state.springs))

    def derivative(self, x: np.ndarray, v: np.ndarray, t: float, analytic: bool = False):
        """``apply(dx, dv, out)``: the directional derivative ``dF/dx dx + dF/dv dv`` [N] of the
        resultant at (x, v, t) into ``out``, by central differences of the force,
        ``(F(x + h dx, v + h dv) - F(x - h dx, v - h dv)) / (2 h)``, with ``h`` such that the
        largest displacement is 1e-6 of the shortest spring (an error O(h^2), far below the
        solvers' tolerances). With ``analytic``, the terms that have an analytic derivative give
        their own and only the others are differenced.

        The stability bound's power iteration uses it (every term differenced); the implicit
        step and the static solve factor the springs' Hessian instead (:mod:`.hessian`).
        ``x`` and ``v`` are read when it is applied: keep them as they are while it is used."""
        s = self.model.surface
        exact = [n for n, term in enumerate(self.terms) if analytic and term.analytic_derivative]
        differenced = [n for n in range(len(self.terms)) if n not in exact]
        springs = self.measure(x, SpringGeometry(s)) if self._needs_springs and exact else None
        if differenced:
            shifted, plus, minus = (vector_field(s.rows, s.cols, s.dim) for _ in range(3))
            shifted_v, geometry = vector_field(s.rows, s.cols, s.dim), SpringGeometry(s)

        def apply(dx, dv, out):
            out.fill(0.0)
            for n in exact:
                self.terms[n].add_derivative(out, dx, dv, x, v, t, springs)
            if differenced:
                h = 1e-6 * self.spacing / max(float(np.abs(dx).max()), 1e-300)
                np.add(x, h * dx, out=shifted)
                np.add(v, h * dv, out=shifted_v)
                self._sum(differenced, shifted, shifted_v, plus, t, geometry)
                np.subtract(x, h * dx, out=shifted)
                np.subtract(v, h * dv, out=shifted_v)
                self._sum(differenced, shifted, shifted_v, minus, t, geometry)
                np.subtract(plus, minus, out=plus)
                np.divide(plus, 2 * h, out=plus)
                out += plus
            return out

        return apply
