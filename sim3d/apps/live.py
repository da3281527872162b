"""The physics of the live window: one run that a class watches, pauses, pulls and changes.

:class:`LiveRun` owns a scene's run while it is shown: the model, the integrator, the state,
the hand (the mouse's hold on a point) and the energy ledger. The window
(:mod:`sim3d.apps.viewer`) draws it and passes the user's actions on; everything physical is
here, so that the tests drive it without a window.

- Changing a coefficient (``km``, ``kc``, ``damping``, gravity, ``dt``, the integrator) builds
  the changed scene's model and keeps the state: the run goes on from where it was. Reset is a
  new state of the scene as it was opened.
- The hand pulls the point it holds towards the cursor by a stiff, damped spring: the run's
  :class:`~sim3d.core.control.Control`, a force term of the run's dynamics (not of the model),
  so that every integrator (the implicit one too) sees it, and taking, moving or letting go of
  a point builds nothing. A fixed point is carried instead.
- A right-click pins a point (the hand takes its kinetic energy) or unpins it.
- The ledger: the energies stored now; the work done on the surface by each force that stores
  none (damping, wind, the hand), by the constraint pass and by changed sliders; and what is
  left over, the integrator's own error. Each such force's work over a step is the kinetic
  energy it gave in the integrator's own velocity update, ``dt kick . (v0 + v1) / 2`` with
  the kick the books heard from the step (:class:`~sim3d.apps.ledger.StepBooks`: every stage
  of RK4, the reused acceleration of velocity Verlet, a third of BDF2's last kick): exact for
  every explicit method, and for the implicit ones to their tolerance, so that the ledger adds
  no error of its own.
- A step in which the constraint pass acts is charged to it whole: its work and the step's
  own mismatch, for the two cannot be told apart there (a point resting on the floor sinks
  ``g dt^2`` into it each step and is put back).
"""

from dataclasses import dataclass, field

import numpy as np

from ..core.control import Control, Hand
from ..core.errors import BlowUpError
from ..core.integrators import make_integrator
from ..core.scene import Scene
from ..core.simulate import CHECK_EVERY, Guard, build_model
from ..core.springs import SpringGeometry
from ..core.stability import STABILITY_CONSTANT, stability
from ..core.surface import Surface
from .ledger import StepBooks

__all__ = ["LiveRun"]

#: How stiff the hand's spring is for explicit integrators: its own ``omega dt``, far inside
#: every explicit method's stability limit (2 for the symplectic ones).
HAND_OMEGA_DT = 0.25
#: The hand's spring's damping ratio: a dragged point follows with little ringing.
HAND_DAMPING_RATIO = 0.5
#: The window's run is checked by the guard (its energies measured: more than the step itself
#: costs at 32 x 32) every this many steps, a few times a second of the simulation, and for
#: points gone out of all bounds at every call (:meth:`LiveRun.step`, once a frame).
LIVE_CHECK_EVERY = 4 * CHECK_EVERY
#: Points this many times the surface's size from where they started mean a blow-up, whatever
#: the guard's last check said.
MAX_REACH = 1e6
#: Implicit Euler is stable at any dt: there the hand is at least this many times stiffer than
#: the springs that meet at the point, so that it follows the cursor at a dt far above the limit.
HAND_OVER_SPRINGS = 20.0
#: The ledger's lines of work, in the order shown: the force terms that store no energy (by
#: their names; a front end's other such terms get lines of their own, after these), the
#: constraint pass, the springs that yield and break (what they took, as negative work) and
#: the sliders.
WORKS = ("damping", "wind", "mouse", "contact", "plastic flow", "fracture", "sliders")


@dataclass
class Ledger:
    """Where the energy went since the start [J]: ``work`` done on the surface by each cause
    (:data:`WORKS`), and the total energy it started with."""

    start: float
    work: dict[str, float] = field(default_factory=lambda: dict.fromkeys(WORKS, 0.0))


class LiveRun:
    """A scene's run as the live window shows it: step it, change it, pull it, read its ledger.

    ``scene``: the scene as opened (reset returns to it). ``world``: the recipe of its world of
    moving bodies if the caller has one (made from a user's own 2D space), else the scene's.
    ``forces``: functions of the surface that make more force terms (one's own), as
    :func:`~sim3d.core.simulate.build_model` takes them.
    """

    def __init__(self, scene: Scene, world=None, forces=()):
        self.opened, self._world, self._forces = scene, world, tuple(forces)
        self._stable_for = None         # the scene values that the stability limit was found for
        self.reset()

    # -- the run -------------------------------------------------------------------------

    def reset(self) -> None:
        """A new run of the scene as it was opened: new state, new ledger, nothing held."""
        self.scene, self.control, self.state = self.opened, Control(), None
        self._build()
        self.state = self.model.initial_state()
        self.guard = Guard(self.model, self.scene, self.state, explained=True)     # guards the new state
        self._ledger = Ledger(self._total())
        self.steps = 0
        self.blow_up: str | None = None

    def step(self, count: int = 1) -> int:
        """Take up to ``count`` steps of ``dt``; returns how many were taken (fewer if the run
        blew up: it is then stopped, with the guard's message in :attr:`blow_up`)."""
        books, state, work, dt = self.books, self.state, self._ledger.work, self.scene.dt
        taken = 0
        with np.errstate(over="ignore", invalid="ignore"):
            while taken < count and self.blow_up is None:
                books.start(state)
                self.integrator.step(state, dt)
                books.close(state, dt)
                for name, done in books.work.items():
                    work[name] = work.get(name, 0.0) + done
                books.account(books.kicked, self._springs_took())   # a pass that acts takes the step's mismatch too
                taken += 1
                self.steps += 1
                if self.steps % LIVE_CHECK_EVERY == 0:
                    self.check()
        if self.blow_up is None and taken:
            self._check_finite()
        return taken

    def _springs_took(self) -> float:
        """What the springs' yield and fracture took in the step just taken [J], now on the
        ledger's lines (0 where the scene has neither)."""
        springs, work = self.state.springs, self._ledger.work
        if springs is None:
            return 0.0
        lost = (work["plastic flow"] + work["fracture"]) + springs.plastic + springs.fracture
        work["plastic flow"], work["fracture"] = -springs.plastic, -springs.fracture
        return lost

    def check(self) -> None:
        """Stop the run if it has diverged, with the guard's message in :attr:`blow_up`."""
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                energies = self.energies()
                self.guard.check(self.state, self.steps, energies, unexplained=self.residual(energies))
        except BlowUpError as error:
            self.blow_up = str(error)

    def _check_finite(self) -> None:
        """Between the guard's checks, the cheap one: a blow-up that has reached infinity (or
        left any sane size) in fewer steps is stopped before it is drawn."""
        x = self.state.x
        if not np.isfinite(x).all() or np.abs(x - self.surface.positions).max() > MAX_REACH * self.model.size():
            self.check()
            if self.blow_up is None:
                self.blow_up = (f"{self.scene.name}: the run blew up at step {self.steps} "
                                f"(t = {self.state.t:.6g} s): points left any sane size; try a smaller dt")

    def change(self, **values) -> None:
        """Set scene values (``km``, ``kc``, ``damping``, ``gravity``, ``dt``, ``integrator``,
        ``fixed``) on the running simulation: a new model, the same state. The energy that the
        change itself adds (the same positions, stiffer springs) goes to the ledger's "sliders"."""
        self._collect()
        before = self._total()
        self.scene = self.scene.replace(**values)
        self._build()
        self._ledger.work["sliders"] += self._total() - before

    # -- the hand --------------------------------------------------------------------------

    def grab(self, point: tuple[int, int], target) -> None:
        """Hold ``point`` (i, j), pulled towards ``target`` [m] (a fixed point is carried there)."""
        self.control.hand = Hand(tuple(int(k) for k in point), np.array(target, float))
        self._hold()
        self.move(target)

    def move(self, target) -> None:
        """Move the cursor to ``target`` [m]. A held fixed point goes there with it, and the
        energy that costs is the hand's work."""
        hand = self.hand
        if hand.point is None:
            return
        hand.target = np.array(target, float)
        if self.surface.fixed[hand.point]:
            self._collect()
            before = self._total()
            self.state.x[hand.point] = hand.target
            self._ledger.work["mouse"] += self._total() - before
        self.integrator.forget()

    def release(self) -> None:
        """Let go of the point held."""
        if self.hand.point is not None:
            self.control.hand = Hand()
            self.integrator.forget()

    def toggle_pin(self, point: tuple[int, int]) -> None:
        """Pin a free point where it is (the hand takes its kinetic energy) or unpin a fixed one."""
        i, j = (int(k) for k in point)
        if not self.surface.present[i, j]:
            return
        self._collect()
        fixed = set(self.scene.fixed)
        if (i, j) in fixed:
            fixed.discard((i, j))
        else:
            fixed.add((i, j))
            v = self.state.v[i, j]
            self._ledger.work["mouse"] -= 0.5 * self.surface.mass[i, j] * float(v @ v)
            self.state.v[i, j] = 0.0
        self.change(fixed=[list(p) for p in sorted(fixed)])

    # -- what the window shows -------------------------------------------------------------

    def energies(self) -> dict[str, float]:
        """The energies stored now [J]: kinetic, gravitational, elastic, curvature, bodies."""
        return self.model.energies_of(self.state, self._geometry)

    def residual(self, energies: dict[str, float] | None = None) -> float:
        """What the ledger cannot explain [J]: the energy now, less the energy at the start and
        every work done since. The integrator's own error (and round-off)."""
        energies = self.energies() if energies is None else energies
        return sum(energies.values()) - self._ledger.start - sum(self.ledger.work.values())

    def works_shown(self) -> list[str]:
        """The ledger's lines of work that this run can make nonzero: damping, the hand and the
        sliders always (a slider can turn damping on), the others where the scene has them."""
        names = [term.name for term in self.model.terms if not term.energy_name]
        lines = [w for w in WORKS if w in ("damping", "mouse", "sliders") or w in names
                 or (w == "contact" and (self.state.world is not None or self.state.contact is not None))
                 or (w == "plastic flow" and self.scene.yield_strain > 0)
                 or (w == "fracture" and self.scene.break_strain > 0)]
        return lines + [name for name in names if name not in WORKS]

    def strains(self) -> list[np.ndarray]:
        """Each spring family's strain ``(l - L0) / L0`` now, flat as in
        :attr:`Surface.spring_present` (meaningless where no spring is)."""
        springs = self._geometry.measure(self.state.x, self.state.springs)
        return [length / rest - 1.0 for length, rest in zip(springs.length, springs.rest)]

    def springs_present(self) -> list[np.ndarray]:
        """Each spring family's springs that exist now (those that broke are gone), flat as in
        :attr:`Surface.spring_present`."""
        return self.surface.spring_present if self.state.springs is None else self.state.springs.intact

    def warning(self) -> str | None:
        """Why the current dt and integrator will blow up, or None: the guard's stability limit."""
        name, dt = self.scene.integrator, self.scene.dt
        limit = self._stability.max_dt(name)
        if limit is None:
            return f"{name} gains energy at every dt: watch the residual grow"
        if dt > limit:
            return f"dt = {dt:.3g} s is above {name}'s stable limit of {limit:.3g} s: it will blow up"
        return None

    @property
    def surface(self) -> Surface:
        return self.model.surface

    @property
    def ledger(self) -> Ledger:
        """Where the energy went since the start, as of now (the books' contact work collected)."""
        self._collect()
        return self._ledger

    def _collect(self) -> None:
        self._ledger.work["contact"] += self.books.collect(self.state)

    @property
    def hand(self) -> Hand:
        """The mouse's hold on a point (the run's control)."""
        return self.control.hand

    # -- inside ------------------------------------------------------------------------------

    def _build(self) -> None:
        """The model of the current scene, its integrator acted on by the run's control, the
        books that listen to it, and the guard of the state, which stays."""
        model = self.model = build_model(self.scene, self._world, self._forces)
        if self._stable_for != self._stability_key():
            self._stable_for, self._stability = self._stability_key(), stability(model)
        if self.hand.point is not None:
            self._hold()            # a new dt or integrator: a hand as stiff as they allow
        self.integrator = make_integrator(self.scene.integrator, model, control=self.control)
        self.books = StepBooks(self.integrator)
        self._geometry = SpringGeometry(model.surface)
        if self.state is not None:
            self.guard = Guard(model, self.scene, self.state, explained=True)

    def _stability_key(self):
        s = self.scene
        return s.km, s.kc, s.damping, s.gravity, s.fixed

    def _hold(self) -> None:
        """Set the hand's spring for the point held: stiff, yet stable for the integrator. It is
        as stiff as the scene's own dt allows, and softer at a larger dt, but no stiffer at a
        smaller one: so that a smaller dt resolves the same hand better."""
        hand, model = self.hand, self.model
        i, j = hand.point
        mass = model.surface.mass[i, j]
        stiffness = mass * (HAND_OMEGA_DT / max(self.scene.dt, self.opened.dt)) ** 2
        if STABILITY_CONSTANT[self.scene.integrator] == np.inf:     # an implicit step: stiffer is no harm
            stiffness = max(stiffness, HAND_OVER_SPRINGS * model.diagonal()[0][i, j])
        hand.stiffness = stiffness
        hand.damping = HAND_DAMPING_RATIO * 2 * np.sqrt(stiffness * mass)

    def _total(self) -> float:
        return sum(self.energies().values())


def prepare(scene: Scene, world=None) -> LiveRun:
    """A live run of ``scene``, with every kernel it uses compiled before its window opens (numba
    compiles a kernel when it is first called, and caches it for later runs): it takes a step as
    the window takes them (the books listening), and one with a point held, then is reset."""
    run = LiveRun(scene, world)
    run.step(1)
    free = np.argwhere(run.surface.free)
    if len(free):
        point = tuple(free[len(free) // 2])
        run.grab(point, run.state.x[point])
        run.step(1)
    run.reset()
    return run


def compile_estimate(scene: Scene) -> str:
    """About how long :func:`prepare` takes on a cold cache, as measured on 2 cores: the forces
    about 10 s, contact with 2D shapes or 3D solids about 30 s more, self-collision
    about 40 s more."""
    seconds = 10 + (30 if scene.obstacles else 0) + (40 if scene.self_collision else 0)
    return f"about {seconds} s"
