"""The paper's step (section 5) in one place: what a run of the paper's method does every dt.

For ``t = 0, dt, 2 dt, ...``: the resultant force on every point; ``a = F / m``;
``v = v + a dt``; ``x = x + v dt`` (semi-implicit, or symplectic, Euler: the position moves
with the new velocity); then the constraints that are not forces. This is the code every run
of ``integrator = "semi-implicit-euler"`` (the default) goes through, on both backends:

- the forces are the model's terms, one module each in :mod:`sim3d.core.forces` (gravity,
  elasticity, curvature, damping, a box's gas) and the front ends' (wind). On the numba
  backend the terms that have a compiled twin (``describe`` lists them) are summed by
  :func:`sim3d.core.kernels.surface_forces`, the others by their own numpy code;
- a run's control (the live window's hand, :mod:`sim3d.core.control`) acts through force terms
  of the run's dynamics, after the model's; an energy ledger hears the forces through one hook,
  :meth:`Dynamics.stage <sim3d.core.model.Dynamics.stage>`;
- the update is :meth:`sim3d.core.updates.NumpyUpdates.kick_drift` (numpy) or
  :func:`sim3d.core.kernels.advance` (numba), each written once;
- on the numba backend with no timers running, the whole step up to the constraints is one
  pass over a grid, :func:`sim3d.core.kernels.forces_then_step` (a closed surface's: its forces,
  then a pass that steps from them): the terms without a compiled twin (wind) are summed first
  and the pass adds their sum to its own, and the hand's spring is the pass's own; the same
  numbers (bit for bit where at most one such term acts), without writing the forces out and
  reading them back. An energy ledger hears the step's one stage before it.

The other integrators (:mod:`sim3d.core.integrators`) are built of the same parts.
"""

from .model import Dynamics, State

__all__ = ["step"]


def step(dynamics: Dynamics, state: State, dt: float) -> None:
    """Advance ``state`` by ``dt`` [s] in place with the paper's method.

    ``dynamics``: the model in motion (:meth:`Model.dynamics <sim3d.core.model.Model.dynamics>`),
    which holds the run's scratch buffers; the model itself is never changed."""
    model = dynamics.model
    dynamics.begin(state)                         # the forces take the run's springs as they are now
    dynamics.stage(state.x, state.v, state.t)     # the forces v changes by: an energy ledger hears them
    if dynamics.fusable:
        dynamics.forces_then_step(state, dt)      # numba: all that follows to the clock, in one pass
    else:
        a = dynamics.scratch                      # one (rows, cols, dim) buffer of the run's
        dynamics.resultant(state.x, state.v, a, state.t)      # F: the sum of every force term
        a *= model.inverse_mass                   # a = F / m; 0 at a fixed point (its constraint)
        model.updates.kick_drift(state.x, state.v, a, dt)     # v += a dt; x += v dt
    state.tick(dt)                                # the clock: t += dt
    dynamics.constrain(state, dt)                 # contact and friction with the solids (and with
    #                                               the surface itself), then springs yield and break
