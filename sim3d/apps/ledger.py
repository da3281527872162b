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

A step in which the constraint pass acts (moves a point, or the world's bodies) is charged to
it whole: the contact's work is the step's change of energy less the kicks and what the springs
took. Over steps on end in which it acts, those changes add up to the energy at the last one's
end less the energy at the first one's start: so the books sum the energy only where such a
run of steps begins and ends, or when the ledger is read (a few times a second), not every
step, and the sums are the same but for round-off. With that, and a term whose kick is zero by
construction (the hand while it holds nothing) not heard, the books cost little beside the
compiled step, which stays one compiled pass (:attr:`Dynamics.fusable
<sim3d.core.model.Dynamics.fusable>`).
"""

import numpy as np

from ..core.grid import vector_field

__all__ = ["StepBooks"]


class StepBooks:
    """What one step did, for an energy ledger: listen to ``integrator``'s dynamics.

    kicks: for each force term that stores no energy, by name, the sum over the step's stages
        of its weight in the velocity change times the force [N] (after :meth:`close`; zero
        where the step was not heard, :meth:`hears`);
    v_free: the velocities before the constraints acted (v1 there);
    constrained: whether a constraint pass ran this step; acted: whether it changed anything
        (a point, or the world's bodies); the contact's work is collected with :meth:`account`
        after each step and :meth:`collect` when the ledger is read.
    """

    def __init__(self, integrator):
        self.integrator, self.dynamics = integrator, integrator.dynamics
        dynamics = self.dynamics
        self.model, shape = dynamics.model, dynamics.model.surface.positions.shape
        own = len(self.model.terms)         # the model's terms, then the control's
        self._unstored = [(n, term.name, n >= own) for n, term in enumerate(dynamics.terms) if not term.energy_name]
        self.kicks = {name: vector_field(*shape) for _, name, _ in self._unstored}
        self.v_free, self._x_free = vector_field(*shape), vector_field(*shape)
        self._x_start, self._v_start = vector_field(*shape), vector_field(*shape)
        self._buffers: list[dict[str, np.ndarray]] = []     # each stage's forces, kept for the next steps
        self._stages: list[dict[str, np.ndarray]] = []      # this step's, in order
        self._last: dict[str, np.ndarray] | None = None     # the step before's last stage
        self._kicks_before: dict[str, np.ndarray] | None = None
        #: a run of steps the pass acted in: [the energy at its start, the kicks, what the springs took]
        self._open: list[float] | None = None
        self._contact = 0.0                         # the contact's work not yet collected [J]
        self._bodies = None                         # the world's bodies' energy after the last step [J], if known
        dynamics.listener = self
        self.start(None)

    def hears(self) -> bool:
        """Whether the step's stages must be heard: a term that stores no energy may push (a
        hand that holds nothing cannot)."""
        controlled = self.dynamics.controlled
        return any(not of_control or controlled for _, _, of_control in self._unstored)

    def start(self, state) -> None:
        """A new step of ``state``: no stage heard, no constraint pass yet; with constraints, a
        copy of the start, whose energy a run of steps the pass acts in may begin or end with."""
        self._stages = []
        self.constrained, self.acted = False, False
        if state is not None and (state.world is not None or state.contact is not None):
            np.copyto(self._x_start, state.x)
            np.copyto(self._v_start, state.v)
            self._springs_start = None if state.springs is None else state.springs.copy()
            self._bodies_start = (self._bodies if self._bodies is not None
                                  else 0.0 if state.world is None else state.world.energy())

    # -- what the dynamics tell ------------------------------------------------------------

    def stage(self, x: np.ndarray, v: np.ndarray, t: float) -> None:
        """The step's velocity change uses the forces at (x, v, t): keep those of the terms
        that store no energy (a hand that holds nothing adds none)."""
        if not self.hears():
            return
        if len(self._buffers) == len(self._stages):
            self._buffers.append({name: vector_field(*x.shape) for _, name, _ in self._unstored})
        forces, controlled = self._buffers[len(self._stages)], self.dynamics.controlled
        for n, name, of_control in self._unstored:
            if of_control and not controlled:
                forces[name].fill(0.0)
            else:
                self.dynamics.force_of(n, x, v, t, forces[name])
        self._stages.append(forces)

    def before_constraints(self, state) -> None:
        """The constraint pass is about to act on ``state``."""
        self.v_free[...] = state.v
        self._x_free[...] = state.x
        self._bodies_before = (self._bodies if self._bodies is not None       # the world has not moved since
                               else 0.0 if state.world is None else state.world.energy())

    def after_constraints(self, state) -> None:
        """The constraint pass has acted on ``state`` (springs have not yet yielded): whether it
        changed anything."""
        self.constrained = True
        self._bodies = 0.0 if state.world is None else state.world.energy()
        self.acted = (not (np.array_equal(state.x, self._x_free) and np.array_equal(state.v, self.v_free))
                      or self._bodies != self._bodies_before)

    def _moved_points(self, state) -> np.ndarray | None:
        """bool (rows, cols): the points the constraint pass moved in the step that left ``state``
        (None: no pass ran); asked only by BDF2's carry."""
        if not self.constrained:
            return None
        return np.any(state.x != self._x_free, axis=-1) | np.any(state.v != self.v_free, axis=-1)

    # -- the step's sums --------------------------------------------------------------------

    def close(self, state) -> None:
        """The step is over: sum its stages into :attr:`kicks` with the integrator's weights."""
        integrator, stages = self.integrator, self._stages
        if stages:
            weights = integrator.velocity_weights
            reuses = getattr(integrator, "first_same_as_last", False)
            if reuses and len(stages) == len(weights) - 1:
                stages = [self._last, *stages]      # its first stage was the last one's
            assert len(stages) == len(weights), "the books heard every stage of the step"
            carried = getattr(integrator, "carried_velocity", None)
            for name, kick in self.kicks.items():
                np.multiply(stages[0][name], weights[0], out=kick)
                for weight, forces in zip(weights[1:], stages[1:]):
                    kick += weight * forces[name]
                if carried:
                    kick += self._kicks_before[name] * carried
            if reuses:                              # what the next step may take as its first stage
                self._last = {name: force.copy() for name, force in stages[-1].items()}
            if carried is not None:                 # what the next step may carry a share of
                moved = self._moved_points(state)
                self._kicks_before = {name: kick.copy() if moved is None else kick * ~moved[..., None]
                                      for name, kick in self.kicks.items()}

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
