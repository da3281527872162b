"""What each step did to the energy, heard from the step itself: an energy ledger's books.

An integrator's velocity change is a weighted sum of the accelerations of its stages,
``v1 - v0 = dt sum_i b_i a_i`` (Butcher's weights ``b``: each integrator declares its own as
``velocity_weights``). The books listen to a run's :class:`~sim3d.core.model.Dynamics` (its one
hook, ``listener``): at every stage they hear of (:meth:`Dynamics.stage
<sim3d.core.model.Dynamics.stage>`) they keep the force of each term that stores no energy
(damping, wind, a hand's pull), and at the end of the step they sum them with the weights: the
term's ``kick``, such that ``dt kick . (v0 + v1) / 2`` is exactly the kinetic energy the term
gave in the integrator's own update. They also hear the constraint pass, before and after
(:meth:`before_constraints`, :meth:`after_constraints`). The integrators themselves know nothing of them.

Two integrators take more than their stages: velocity Verlet's first stage is the last stage
of the step before where that still holds (``first_same_as_last``), and BDF2 carries a third of
its last velocity change into the next (``carried_velocity``: a third of the last step's kicks,
where the constraint pass did not move the point).

The paper's step on the numba backend is one compiled pass (:meth:`Dynamics.forces_then_step
<sim3d.core.model.Dynamics.forces_then_step>`), and there the books hear no stage: the pass
books the step itself (:attr:`Dynamics.booking <sim3d.core.model.Dynamics.booking>`). The
compiled damping's force is ``-c v0``, and the pass has v0 and v1 of every point in hand as it
steps it: it sums the damping's work as it goes; the hand's spring is the pass's own, and its
work is that of one point; a term with code of its own (wind) is evaluated once for the pass
and kept, and the books take its work from it. So a window's step costs what the bare step
costs, and a few small sums.

A step in which the constraint pass acts (touches a point, or moves the world's bodies) is
charged to it whole: the contact's work is the step's change of energy less the kicks and what
the springs took. Over steps on end in which it acts, those changes add up to the energy at the
last one's end less the energy at the first one's start: so the books sum the energy only where
such a run of steps begins and ends, or when the ledger is read (a few times a second), not every
step, and the sums are the same but for round-off.
"""

import numpy as np

from ..core.grid import field_dot, vector_field

__all__ = ["StepBooks"]


class StepBooks:
    """What one step did, for an energy ledger: listen to ``integrator``'s dynamics.

    work: for each force term that stores no energy, by name, its work over the step [J]
        (after :meth:`close`), and kicked, their sum;
    kicks: for each such term that the stages are heard for (:meth:`hears`), by its index in the
        dynamics' terms, the sum
        over the step's stages of its weight in the velocity change times the force [N];
    v_free: the velocities before the constraints acted (v1 there), kept where a kick's work
        or BDF2's carry needs them;
    constrained: whether a constraint pass ran this step; acted: whether it changed anything
        (a point, or the world's bodies); the contact's work is collected with :meth:`account`
        after each step and :meth:`collect` when the ledger is read.
    """

    def __init__(self, integrator):
        self.integrator, self.dynamics = integrator, integrator.dynamics
        dynamics = self.dynamics
        self.model, shape = dynamics.model, dynamics.model.surface.positions.shape
        own = len(self.model.terms)         # the model's terms, then the control's
        unstored = [(n, term.name, n >= own) for n, term in enumerate(dynamics.terms) if not term.energy_name]
        #: whether the paper's step is taken in one compiled pass, which books the step itself:
        #: the forces of the terms with code of their own, and the compiled damping's work (its
        #: force is -c v0, and the pass has v0 and v1 in hand); then no stage is heard
        self._by_pass = self.integrator.name == "semi-implicit-euler" and dynamics.fusable
        dynamics.booking = self._by_pass
        compiled = self.model.compiled
        #: the terms whose work the pass books, (index, name): the compiled damping, the hand
        #: (the control's one term)
        self._pass_damping = next(((n, name) for n, name, of_control in unstored if self._by_pass and not of_control
                                   and n in compiled.indices and dynamics.terms[n].compiled_twin == "damping"), None)
        self._pass_hand = next(((n, name) for n, name, of_control in unstored if self._by_pass and of_control), None)
        booked = {term[0] for term in (self._pass_damping, self._pass_hand) if term is not None}
        self._unstored = [term for term in unstored if term[0] not in booked]
        # the pass's kicks are the forces it keeps (the paper's step has one stage, of weight 1)
        self.kicks = {n: dynamics.booked[n] if self._by_pass else vector_field(*shape) for n, _, _ in self._unstored}
        self._names = {n: dynamics.terms[n].name for n, _, _ in unstored}
        #: the work of the terms that store no energy over the step [J], by name (two terms of
        #: one name, the model's damping and one of a user's, add up; after :meth:`close`)
        self.work = {name: 0.0 for _, name, _ in unstored}
        self.kicked = 0.0                   # their sum [J]
        self._v0 = vector_field(*shape)
        self.v_free, self._x_free = vector_field(*shape), vector_field(*shape)
        self._carries = getattr(integrator, "carried_velocity", None) is not None
        self._x_start, self._v_start = vector_field(*shape), vector_field(*shape)
        self._springs_start = self._springs_of = None     # the run's springs at the step's start: a copy, and of what
        # each stage's forces by term, kept for the next steps; this step's, in order; the step
        # before's last stage; the step before's kicks (BDF2's carry)
        self._buffers: list[dict[int, np.ndarray]] = []
        self._stages: list[dict[int, np.ndarray]] = []
        self._last: dict[int, np.ndarray] | None = None
        self._kicks_before: dict[int, np.ndarray] | None = None
        #: a run of steps the pass acted in: [the energy at its start, the kicks, what the springs took]
        self._open: list[float] | None = None
        self._contact = 0.0                         # the contact's work not yet collected [J]
        self._bodies = None                         # the world's bodies' energy after the last step [J], if known
        dynamics.listener = self
        self.start(None)

    def hears(self) -> bool:
        """Whether the step's stages must be heard: a term that stores no energy may push (a
        hand that holds nothing cannot), and the pass does not book the step."""
        return not self._by_pass and self._kicked()

    def _kicked(self) -> bool:
        """Whether a term's kick has work to be summed at the step's end (heard, or booked by
        the pass): the velocities at both ends of the step are kept for it."""
        controlled = self.dynamics.controlled
        return any(not of_control or controlled for _, _, of_control in self._unstored)

    def start(self, state) -> None:
        """A new step of ``state``: no stage heard, no constraint pass yet; the velocities at its
        start if a stage is heard; with constraints, a copy of the start, whose energy a run of
        steps the pass acts in may begin or end with."""
        self._stages = []
        self.constrained, self.acted = False, False
        if self._by_pass:           # nothing heard; the hand's work is the pass's, the wind's is kicked
            self._hearing, self._kicks_now = False, bool(self._unstored)
        else:
            self._hearing = self._kicks_now = self._kicked()
        if self._kicks_now and state is not None:
            np.copyto(self._v0, state.v)
        if state is not None and (state.world is not None or state.contact is not None):
            np.copyto(self._x_start, state.x)
            np.copyto(self._v_start, state.v)
            springs = state.springs                 # copied again only when they have changed
            if springs is None or springs is not self._springs_of or springs.version != self._springs_start.version:
                self._springs_start = None if springs is None else springs.copy()
                self._springs_of = springs
            self._bodies_start = (self._bodies if self._bodies is not None
                                  else 0.0 if state.world is None else state.world.energy())

    # -- what the dynamics tell ------------------------------------------------------------

    def stage(self, x: np.ndarray, v: np.ndarray, t: float) -> None:
        """The step's velocity change uses the forces at (x, v, t): keep those of the terms
        that store no energy (a hand that holds nothing adds none)."""
        if not self._hearing:
            return
        if len(self._buffers) == len(self._stages):
            self._buffers.append({n: vector_field(*x.shape) for n, _, _ in self._unstored})
        forces, controlled = self._buffers[len(self._stages)], self.dynamics.controlled
        for n, _, of_control in self._unstored:
            if of_control and not controlled:
                forces[n].fill(0.0)
            else:
                self.dynamics.force_of(n, x, v, t, forces[n])
        self._stages.append(forces)

    def before_constraints(self, state) -> None:
        """The constraint pass is about to act on ``state``: the velocities before it, if a
        kick's work needs them, and the positions too for BDF2's carry (:meth:`_moved_points`)."""
        if self._kicks_now or self._carries:
            np.copyto(self.v_free, state.v)
        if self._carries:
            np.copyto(self._x_free, state.x)
        self._bodies_before = (self._bodies if self._bodies is not None       # the world has not moved since
                               else 0.0 if state.world is None else state.world.energy())

    def after_constraints(self, state, touched: bool) -> None:
        """The constraint pass has acted on ``state`` (springs have not yet yielded), and
        ``touched`` a point or not: whether it changed anything (a point, or the bodies)."""
        self.constrained = True
        self._bodies = 0.0 if state.world is None else state.world.energy()
        self.acted = touched or self._bodies != self._bodies_before

    def _moved_points(self, state) -> np.ndarray | None:
        """bool (rows, cols): the points the constraint pass moved in the step that left ``state``
        (None: no pass ran); asked only by BDF2's carry."""
        if not self.constrained:
            return None
        return np.any(state.x != self._x_free, axis=-1) | np.any(state.v != self.v_free, axis=-1)

    # -- the step's sums --------------------------------------------------------------------

    def close(self, state, dt: float) -> None:
        """The step of ``dt`` [s] is over: each kick (summed from the stages heard with the
        integrator's weights into :attr:`kicks`, or the force the pass booked) and its work,
        ``dt kick . (v0 + v1) / 2`` with ``v1`` the velocities before the constraints acted,
        into :attr:`work`; the compiled damping's work as the pass booked it."""
        work, names = self.work, self._names
        for name in work:
            work[name] = 0.0
        if self._kicks_now:
            if not self._by_pass:
                self._sum_stages(state)
            v1 = self.v_free if self.constrained else state.v
            for n, kick in self.kicks.items():
                work[names[n]] += 0.5 * dt * (field_dot(kick, self._v0) + field_dot(kick, v1))
        if self._pass_damping is not None:
            work[self._pass_damping[1]] += self.dynamics.damping_work
        if self._pass_hand is not None:
            work[self._pass_hand[1]] += self.dynamics.hand_work
        self.kicked = sum(work.values())

    def _sum_stages(self, state) -> None:
        """The step's stages into :attr:`kicks`, with the integrator's weights."""
        integrator, stages = self.integrator, self._stages
        if stages:
            weights = integrator.velocity_weights
            reuses = getattr(integrator, "first_same_as_last", False)
            if reuses and len(stages) == len(weights) - 1:
                stages = [self._last, *stages]      # its first stage was the last one's
            assert len(stages) == len(weights), "the books heard every stage of the step"
            carried = getattr(integrator, "carried_velocity", None)
            for n, kick in self.kicks.items():
                np.multiply(stages[0][n], weights[0], out=kick)
                for weight, forces in zip(weights[1:], stages[1:]):
                    kick += weight * forces[n]
                if carried:
                    kick += self._kicks_before[n] * carried
            if reuses:                              # what the next step may take as its first stage
                self._last = {n: force.copy() for n, force in stages[-1].items()}
            if carried is not None:                 # what the next step may carry a share of
                moved = self._moved_points(state)
                self._kicks_before = {n: kick.copy() if moved is None else kick * ~moved[..., None]
                                      for n, kick in self.kicks.items()}

    # -- the contact's work -------------------------------------------------------------------

    def account(self, kicked: float, took: float) -> None:
        """After a step: ``kicked``, the work of the terms that store no energy in it, and
        ``took``, what the springs took [J]. A step the pass acted in joins the run of them
        (one begins at the step's start); one it did not act in ends such a run at its start."""
        if not self.constrained:
            return
        if self.acted:
            if self._open is None:
                self._open = [self._start_energy(), 0.0, 0.0]
            self._open[1] += kicked
            self._open[2] += took
        elif self._open is not None:
            self._close(self._start_energy())

    def collect(self, state) -> float:
        """The contact's work since the last collection [J], a run of steps still going ended
        (and begun again) at ``state`` as it is now."""
        if self._open is not None:
            now = sum(self.model.energies_of(state, self.dynamics.springs).values())
            self._close(now)
            self._open = [now, 0.0, 0.0]
        work, self._contact = self._contact, 0.0
        return work

    def _close(self, energy: float) -> None:
        start, kicked, took = self._open
        self._contact += energy - start - kicked + took
        self._open = None

    def _start_energy(self) -> float:
        """The total energy at the start of the step just taken [J], from its copy."""
        surface = self.model.energies(self._x_start, self._v_start, self.dynamics.springs, self._springs_start)
        return sum(surface.values()) + self._bodies_start
