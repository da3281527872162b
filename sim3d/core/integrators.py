"""Time integrators, behind one interface so that more can be added without touching forces.

An integrator advances a :class:`~sim3d.core.model.State` by ``dt`` in place, using only its
:class:`~sim3d.core.model.Dynamics`: ``acceleration`` (forces, with fixed points held),
``resultant`` (the implicit step's gradient) and ``constrain`` (contact at the end of the step), so
every integrator honours every constraint. Each step starts the same way, ``dynamics.begin(state)``
(the forces take the run's own springs, where they yield or break), and ends the same way,
:meth:`_Buffered.finish`: the clock moves on (the one place it does) and the constraints are
applied.
"""

from typing import Protocol

import numpy as np

from .control import Control
from .forces import Damping
from .grid import field_of, planes, vector_field
from .keys import INTEGRATOR_NAMES
from .model import Model, State
from .nonlinear_solve import minimise
from .profile import Timers
from .step import step

__all__ = ["BDF2", "INTEGRATORS", "RK4", "ExplicitEuler", "ImplicitEuler", "Integrator", "SemiImplicitEuler",
           "VelocityVerlet", "make_integrator"]


class Integrator(Protocol):
    """name and summary: what the command line shows; velocity_weights: Butcher's ``b``, the
    weight of each stage's acceleration in the step's velocity change, ``v1 - v0 = dt sum_i
    b_i a_i``, the stages in the order the step evaluates them (through
    :meth:`Dynamics.acceleration <sim3d.core.model.Dynamics.acceleration>`, or
    :meth:`~sim3d.core.model.Dynamics.stage` where no acceleration is needed): what an energy
    ledger needs to count each force's work as the step applies it (:mod:`sim3d.apps.ledger`)."""

    name: str
    summary: str
    velocity_weights: tuple[float, ...]

    def step(self, state: State, dt: float) -> None: ...

    def forget(self) -> None: ...


class _Buffered:
    """An integrator bound to a model's :class:`~sim3d.core.model.Dynamics` (its own buffers),
    with one acceleration buffer."""

    def __init__(self, model: Model, timers: Timers | None = None, control: Control | None = None):
        self.model = model
        self.dynamics = model.dynamics(timers, control)
        self._a = self._field()

    def _field(self) -> np.ndarray:
        """A new zeroed buffer shaped like the positions."""
        s = self.model.surface
        return vector_field(s.rows, s.cols, s.dim)

    def forget(self) -> None:
        """The forces have changed while the state has not (a hand moved its cursor): nothing
        computed at the state may be reused."""

    def finish(self, state: State, dt: float) -> None:
        """The end of every step: the clock moves on by dt, then the constraints act."""
        state.tick(dt)
        self.dynamics.constrain(state, dt)


class SemiImplicitEuler(_Buffered):
    """The paper's scheme (section 5): first order, symplectic; energy stays bounded."""

    name = "semi-implicit-euler"
    summary = "v += a dt; x += v dt (the paper's method; symplectic, 1st order)"
    velocity_weights = (1.0,)

    def step(self, state: State, dt: float) -> None:
        step(self.dynamics, state, dt)          # sim3d/core/step.py: the paper's section 5, in one place


class ExplicitEuler(_Buffered):
    """Forward Euler: first order, gains energy on every oscillation (kept for teaching)."""

    name = "explicit-euler"
    summary = "x += v dt; v += a dt (forward Euler; gains energy, 1st order)"
    velocity_weights = (1.0,)

    def step(self, state: State, dt: float) -> None:
        self.dynamics.begin(state)
        a = self.dynamics.acceleration(state.x, state.v, self._a, state.t)
        self.model.updates.drift(state.x, state.v, dt)    # x1 = x0 + v0 dt
        self.model.updates.kick(state.v, a, dt)           # v1 = v0 + a(x0, v0) dt
        self.finish(state, dt)


class VelocityVerlet(_Buffered):
    """Velocity Verlet (leapfrog): second order, symplectic, one force evaluation a step.

    The acceleration at the end of a step is reused at the start of the next, if the state is
    still the one it was computed at (contact, or a user dragging a point, may have changed it).
    A force that depends on the velocity (damping, wind) needs the end-of-step velocity, which is
    what is being computed: it is predicted with the half-step velocity and corrected once, one
    more force evaluation a step, which keeps second order (evaluating at the half-step velocity
    alone would make it first order).
    """

    name = "velocity-verlet"
    summary = "v += a dt/2; x += v dt; v += a(x) dt/2 (symplectic, 2nd order)"
    velocity_weights = (0.5, 0.5)
    #: the first stage is the last stage of the step before, where that still holds
    first_same_as_last = True

    def __init__(self, model: Model, timers: Timers | None = None, control: Control | None = None):
        super().__init__(model, timers, control)
        self._half = self._field()
        self._at = _Snapshot(self._field(), self._field())      # where self._a was computed, if it holds

    def forget(self) -> None:
        self._at.forget()

    def _still_valid(self, state: State, dt: float) -> bool:
        """Whether self._a is the acceleration of ``state`` as it is now (its velocities count
        if a force depends on them)."""
        return self._at.holds(state, dt, velocities=self.dynamics.velocity_dependent)

    def step(self, state: State, dt: float) -> None:
        self.dynamics.begin(state)
        a, dynamics, update = self._a, self.dynamics, self.model.updates
        if not self._still_valid(state, dt):
            dynamics.acceleration(state.x, state.v, a, state.t)
        t1 = state.t + dt
        update.kick(state.v, a, 0.5 * dt)        # v(t + dt/2)
        update.drift(state.x, state.v, dt)       # x1 = x0 + v(t + dt/2) dt
        if dynamics.velocity_dependent:          # predict v1 (not a stage), then a(x1, v1)
            dynamics.resultant(state.x, state.v, a, t1)
            a *= self.model.inverse_mass
            self._half[...] = state.v
            update.kick(state.v, a, 0.5 * dt)
            dynamics.acceleration(state.x, state.v, a, t1)
            state.v[...] = self._half
        else:
            dynamics.acceleration(state.x, state.v, a, t1)
        update.kick(state.v, a, 0.5 * dt)        # v1 = v(t + dt/2) + a(x1, v1) dt/2
        self.finish(state, dt)
        self._at.forget()
        if self.model.contacts is None and not self.dynamics.springs_changed:
            self._at.take(state, dt)


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two vector fields hold the same bits (a quick test: no copy, no float compare)."""
    return memoryview(a.transpose(2, 0, 1)).cast("B") == memoryview(b.transpose(2, 0, 1)).cast("B")


class _Snapshot:
    """The state a step ended at, kept bit for bit, so that an integrator may reuse what it
    computed there only while the state is still that one: contact, a reset or a dragged point
    change it from outside."""

    def __init__(self, x: np.ndarray, v: np.ndarray):
        self.x, self.v = x, v           # buffers shaped like the state's
        self.dt = None
        self._of = None                 # (state, t) kept, or None

    def take(self, state: State, dt: float) -> None:
        np.copyto(self.x, state.x)
        np.copyto(self.v, state.v)
        self.dt, self._of = dt, (state, state.t)

    def forget(self) -> None:
        self._of = None

    def holds(self, state: State, dt: float, velocities: bool = True) -> bool:
        """Whether ``state`` is still the one kept: the same object at the same time, its
        positions (and, if asked, velocities) bit for bit."""
        if self._of is None or self._of[0] is not state or abs(self._of[1] - state.t) > 1e-9 * dt:
            return False
        return _same_bits(self.x, state.x) and (not velocities or _same_bits(self.v, state.v))


class RK4(_Buffered):
    """Classical Runge-Kutta: fourth order, four force evaluations a step; the accuracy
    reference in practice. Not symplectic: over very long runs its energy drifts, slowly."""

    name = "rk4"
    summary = "classical Runge-Kutta (4 force evaluations a step, 4th order)"
    velocity_weights = (1 / 6, 2 / 6, 2 / 6, 1 / 6)

    def __init__(self, model: Model, timers: Timers | None = None, control: Control | None = None):
        super().__init__(model, timers, control)
        self._x, self._v, self._dx, self._dv = (self._field() for _ in range(4))

    def step(self, state: State, dt: float) -> None:
        self.dynamics.begin(state)
        x0, v0, t0, a = state.x, state.v, state.t, self._a
        xs, vs, dx, dv = self._x, self._v, self._dx, self._dv
        self.dynamics.acceleration(x0, v0, a, t0)                    # k1 = (v0, a0)
        dx[...], dv[...] = v0, a
        kx = v0
        for weight, fraction in ((2, 0.5), (2, 0.5), (1, 1.0)):      # k2, k3, k4
            np.add(x0, fraction * dt * kx, out=xs)
            np.add(v0, fraction * dt * a, out=vs)                    # the new k's position part
            self.dynamics.acceleration(xs, vs, a, t0 + fraction * dt)   # its velocity part
            dx += weight * vs
            dv += weight * a
            kx = vs
        x0 += dt / 6 * dx                      # x1 = x0 + dt/6 (k1 + 2 k2 + 2 k3 + k4)
        v0 += dt / 6 * dv
        self.finish(state, dt)


class ImplicitEuler(_Buffered):
    """Backward Euler: ``v1 = v0 + dt a(x0 + dt v1, v1)``, solved as the minimum of the step's
    energy ``1/2 |v1 - v0|_M^2 + U(x0 + dt v1) + dt/2 c |v1|^2`` (gradient ``M (v1 - v0) - dt F``)
    by L-BFGS, whose first guess of the Hessian is the springs' Hessian made definite, banded
    and factored (:mod:`sim3d.core.hessian`, :mod:`sim3d.core.nonlinear_solve`): once at the
    explicit guess ``x0 + dt v0``, again every :attr:`REFACTOR_EVERY` iterations. Each step
    starts from the old velocity and ends when the last correction is at most
    :attr:`TOLERANCE` of the step's own change of velocity ``v1 - v0``; fixed points are held
    out of the solve. Without an energy (wind, a hand) the line search watches the gradient.

    Stable for any dt on stiff springs, at a price it is worth knowing: it damps. An
    oscillation of angular frequency w loses a factor 1/sqrt(1 + (w dt)^2) of its amplitude
    every step, so the fast, stiff modes die at once and slow swings lose energy too.
    First order.
    """

    name = "implicit-euler"
    summary = "backward Euler, quasi-Newton on a factored Hessian (stable for stiff springs; damps; 1st order)"

    #: the last correction accepted, relative to the step's change of velocity; iterations at most
    TOLERANCE, MAX_ITERATIONS = 1e-4, 200
    #: iterations between fresh factors of the Hessian at the current iterate. A stiff cloth
    #: that buckles needs them (stiff-drape, 1e-4: 95 iterations a step with one factor a step,
    #: 26 with one every 5, 18 with one every iteration; 720, 284 and 430 ms a step); a step of
    #: a softer scene ends in 2 to 4 iterations, before the first.
    REFACTOR_EVERY = 5
    #: the step's velocity change is ``dt a(x1, v1)``: one stage, at the solution
    velocity_weights = (1.0,)

    def __init__(self, model: Model, timers: Timers | None = None, control: Control | None = None):
        super().__init__(model, timers, control)
        s = model.surface
        self._mass = self._field()
        self._mass[...] = s.mass[..., None]
        self._x1, self._v1, self._force, self._trial = (self._field() for _ in range(4))
        from .hessian import SpringHessian  # scipy's import is paid by implicit runs only
        self._hessian = SpringHessian(model)
        self._stored = [term for term in model.terms if term.energy_name]
        self._damping = [term.c for term in model.terms if type(term) is Damping]
        # the step's energy exists when every force stores energy or is a plain damping (and
        # no control acts: a hand's pull stores none)
        self._has_energy = len(self._stored) + len(self._damping) == len(model.terms)
        # a correction this small is round-off (a surface at rest, say), whatever the step's change
        self._velocity_floor = 1e-12 * np.sqrt(2 * model.energy_scale() / max(float(np.sum(s.mass)), 1e-300))
        self.last_iterations = 0

    def step(self, state: State, dt: float) -> None:
        self.dynamics.begin(state)
        x0, v0, v1, x1 = state.x, state.v, self._v1, self._x1
        self._solve(x0, v0, dt, state.t + dt)
        np.multiply(v1, dt, out=x1)
        x0 += x1
        self.dynamics.stage(x0, v1, state.t + dt)     # v1 - v0 = dt F(x1, v1) / m, to the tolerance
        v0[...] = v1
        self.finish(state, dt)

    def _solve(self, x0: np.ndarray, v0: np.ndarray, h: float, t1: float) -> None:
        """Into ``self._v1``: the v1 of ``v1 = v0 + h a(x0 + h v1, v1)`` at time ``t1``, the
        minimum of ``1/2 |v1 - v0|_M^2 + U(x0 + h v1) + h/2 c |v1|^2``, from v1 = v0."""
        x1, v1, F, mass = self._x1, self._v1, self._force, self._mass
        s, free = self.model.surface, self.model.free_filter

        def field(flat):
            return field_of(flat, s.rows, s.cols, s.dim)

        hessian = self._hessian
        np.multiply(v0, h, out=x1)
        np.add(x1, x0, out=x1)
        hessian.factor(x1, h, self.dynamics.run_springs)      # at the explicit guess x0 + h v0

        def gradient(w, out):                     # M (v - v0) - h F(x0 + h v, v), on the free points
            v, G = field(w), field(out)
            np.multiply(v, h, out=x1)
            np.add(x1, x0, out=x1)
            self.dynamics.resultant(x1, v, F, t1)
            np.subtract(v, v0, out=G)
            np.multiply(G, mass, out=G)
            np.subtract(G, h * F, out=G)
            np.multiply(G, free, out=G)

        def energy(w):
            if not self._has_energy or self.dynamics.controlled:
                return None
            v, x = field(w), self._trial
            np.multiply(v, h, out=x)
            np.add(x, x0, out=x)
            change = (v - v0) * free
            kinetic = 0.5 * float(np.sum(mass * change * change))
            # the run's scratch: each use measures first
            stored = self.model.stored_energy(x, v, self.dynamics.springs, self.dynamics.run_springs)
            return kinetic + stored + 0.5 * h * sum(self._damping) * float(np.sum(v * v * free))

        solves = 0

        def precondition(r, out):                 # x1 holds the iterate: its gradient was the last taken
            nonlocal solves
            solves += 1
            if solves % self.REFACTOR_EVERY == 0:
                hessian.factor(x1, h, self.dynamics.run_springs)
            hessian.solve(field(r), field(out))

        def converged(w, g, taken):
            if not np.any(g):
                return True
            change = float(np.linalg.norm((field(w) - v0) * free))
            return taken is not None and float(np.linalg.norm(taken)) <= self.TOLERANCE * change + self._velocity_floor

        v1[...] = v0                              # start from the old velocity
        flat = planes(v1).reshape(-1)
        self.last_iterations, _ = minimise(gradient, energy, precondition, flat, converged,
                                           max_iterations=self.MAX_ITERATIONS)


class BDF2(ImplicitEuler):
    """The second-order backward differentiation formula, as cloth codes use it (Choi and Ko,
    2002): ``x1 = x^ + h v1``, ``v1 = v^ + h a(x1, v1)`` with ``h = 2 dt / 3`` and the history
    ``x^ = (4 x0 - x-1) / 3``, ``v^ = (4 v0 - v-1) / 3`` of the last two states. That is the
    implicit Euler step's equation from (x^, v^) over h, solved the same way.

    Stable for any dt like backward Euler, and L-stable too (the stiff modes die), but it damps
    the slow ones far less: an oscillation with ``w dt = 0.3`` loses 0.17 % of its amplitude a
    step against backward Euler's 4.2 % (at 0.1: 0.0024 % against 0.5 %). Second order. The
    first step, a step after the state was changed from outside (a reset, a dragged point) and
    a step of another dt are backward Euler's: two states a dt apart are its history.
    """

    name = "bdf2"
    summary = "2nd-order backward differentiation (stable for stiff springs; damps far less than implicit Euler)"

    def __init__(self, model: Model, timers: Timers | None = None, control: Control | None = None):
        super().__init__(model, timers, control)
        self._x_before, self._v_before = self._field(), self._field()   # the state a dt before this one
        self._at = _Snapshot(self._field(), self._field())              # the state the last step ended at
        self._x_hat, self._v_hat = self._field(), self._field()
        self._history = False           # whether the last step used its history

    @property
    def velocity_weights(self) -> tuple[float, ...]:
        """``v1 - v0 = (v0 - v-1) / 3 + 2/3 dt a(x1, v1)`` with a history, else backward Euler's."""
        return (2.0 / 3.0,) if self._history else (1.0,)

    @property
    def carried_velocity(self) -> float:
        """The share of the last step's velocity change that this one carries (see above)."""
        return 1.0 / 3.0 if self._history else 0.0

    def _has_history(self, state: State, dt: float) -> bool:
        return self._at.holds(state, dt) and self._at.dt == dt

    def step(self, state: State, dt: float) -> None:
        self.dynamics.begin(state)
        t1 = state.t + dt
        history = self._history = self._has_history(state, dt)
        if history:
            x_hat, v_hat, h = self._x_hat, self._v_hat, 2.0 * dt / 3.0
            np.subtract(state.x, self._x_before, out=x_hat)      # x0 + (x0 - x-1) / 3: exact where
            x_hat /= 3.0                                         # nothing moved (a fixed point)
            x_hat += state.x
            np.subtract(state.v, self._v_before, out=v_hat)
            v_hat /= 3.0
            v_hat += state.v
        else:
            x_hat, v_hat, h = state.x, state.v, dt
        self._solve(x_hat, v_hat, h, t1)
        x1, v1 = self._x1, self._v1
        np.multiply(v1, h, out=x1)
        x1 += x_hat                                              # the step's end, before contact
        self.dynamics.stage(x1, v1, t1)
        np.copyto(self._x_before, state.x)
        np.copyto(self._v_before, state.v)
        state.x[...] = x1
        state.v[...] = v1
        self.finish(state, dt)
        # where contact moved a point, its history becomes uniform motion at its new velocity:
        # else the next steps would replay a third of the correction each (a landing would bounce)
        moved = np.any(state.x != x1, axis=-1) | np.any(state.v != v1, axis=-1)
        if moved.any():
            self._x_before[moved] = state.x[moved] - dt * state.v[moved]
            self._v_before[moved] = state.v[moved]
        self._at.take(state, dt)


INTEGRATORS = {cls.name: cls for cls in (ExplicitEuler, SemiImplicitEuler, VelocityVerlet, RK4, ImplicitEuler, BDF2)}
assert tuple(INTEGRATORS) == INTEGRATOR_NAMES, "the scene keys' list of integrators is this one"


def make_integrator(name: str, model: Model, timers: Timers | None = None,
                    control: Control | None = None) -> Integrator:
    """The integrator called ``name`` (a key of :data:`INTEGRATORS`), bound to ``model`` (and
    filling ``timers``, if given, as it steps; acted on by ``control``, if given)."""
    return INTEGRATORS[name](model, timers, control)
