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
"""

import numpy as np

from ..core.grid import vector_field

__all__ = ["StepBooks"]


class StepBooks:
    """What one step did, for an energy ledger: listen to ``integrator``'s dynamics.

    kicks: for each force term that stores no energy, by name, the sum over the step's stages
        of its weight in the velocity change times the force [N] (after :meth:`close`);
    v_free: the velocities before the constraints acted (v1 there);
    constrained: whether a constraint pass ran this step; constraint_work: the energy it
        changed [J]; energy: the total energy after it, less what springs that yield and
        break took in the step [J].
    """

    def __init__(self, integrator):
        self.integrator, self.dynamics = integrator, integrator.dynamics
        model, shape = self.dynamics.model, self.dynamics.model.surface.positions.shape
        self._unstored = [(n, term.name) for n, term in enumerate(self.dynamics.terms) if not term.energy_name]
        self.kicks = {name: vector_field(*shape) for _, name in self._unstored}
        self.v_free, self._x_free = vector_field(*shape), vector_field(*shape)
        self._stages: list[dict[str, np.ndarray]] = []      # this step's, in order
        self._last: dict[str, np.ndarray] | None = None     # the step before's last stage
        self._kicks_before: dict[str, np.ndarray] | None = None
        self._energies = model.energies_of
        self.dynamics.listener = self
        self.start()

    def start(self) -> None:
        """A new step: no stage heard, no constraint pass yet."""
        self._stages = []
        self.constrained, self.constraint_work, self.energy = False, 0.0, 0.0
        self._moved = None

    # -- what the dynamics tell ------------------------------------------------------------

    def stage(self, x: np.ndarray, v: np.ndarray, t: float) -> None:
        """The step's velocity change uses the forces at (x, v, t): keep those of the terms
        that store no energy."""
        forces = {}
        for n, name in self._unstored:
            forces[name] = self.dynamics.force_of(n, x, v, t, vector_field(*x.shape))
        self._stages.append(forces)

    def before_constraints(self, state) -> None:
        """The constraint pass is about to act on ``state``."""
        self.v_free[...] = state.v
        self._x_free[...] = state.x
        self._before = sum(self._energies(state, self.dynamics.springs).values())
        self._taken = 0.0 if state.springs is None else state.springs.plastic + state.springs.fracture

    def after_constraints(self, state) -> None:
        """The constraint pass has acted on ``state`` (springs have not yet yielded)."""
        self.energy = sum(self._energies(state, self.dynamics.springs).values())
        self.constraint_work = self.energy - self._before
        self.constrained = True
        self._moved = np.any(state.x != self._x_free, axis=-1) | np.any(state.v != self.v_free, axis=-1)

    # -- the step's sums --------------------------------------------------------------------

    def close(self, state) -> None:
        """The step is over: sum its stages into :attr:`kicks` with the integrator's weights."""
        integrator, stages = self.integrator, self._stages
        weights = integrator.velocity_weights
        if getattr(integrator, "first_same_as_last", False) and len(stages) == len(weights) - 1:
            stages = [self._last, *stages]          # its first stage was the last one's
        assert len(stages) == len(weights), "the books heard every stage of the step"
        carried = getattr(integrator, "carried_velocity", 0.0)
        for name, kick in self.kicks.items():
            kick.fill(0.0)
            if carried:
                kick += self._kicks_before[name] * carried
            for weight, forces in zip(weights, stages):
                kick += weight * forces[name]
        if self.constrained and state.springs is not None:   # the energy without what the springs took
            self.energy -= state.springs.plastic + state.springs.fracture - self._taken
        self._last = stages[-1] if stages else None
        moved = self._moved
        self._kicks_before = {name: kick.copy() if moved is None else kick * ~moved[..., None]
                              for name, kick in self.kicks.items()}
