"""Time integrators, behind one interface so that more can be added without touching forces.

An integrator advances a :class:`~sim3d.model.State` by ``dt`` in place, using only
``model.acceleration`` (forces, with fixed points held) and ``model.constrain`` (contact at
the end of the step), so every integrator honours every constraint.
"""

from typing import Protocol

import numpy as np

from .grid import vector_field
from .model import Model, State

__all__ = ["INTEGRATORS", "ExplicitEuler", "Integrator", "SemiImplicitEuler", "make_integrator"]


class Integrator(Protocol):
    name: str
    summary: str

    def step(self, state: State, dt: float) -> None: ...


class _Buffered:
    """An integrator bound to a model, with one acceleration buffer."""

    def __init__(self, model: Model):
        self.model = model
        s = model.surface
        self._a = vector_field(s.rows, s.cols, s.dim)


class SemiImplicitEuler(_Buffered):
    """The paper's scheme (section 5): first order, symplectic; energy stays bounded."""

    name = "semi-implicit-euler"
    summary = "v += a dt; x += v dt (the paper's method; symplectic, 1st order)"

    def step(self, state: State, dt: float) -> None:
        a = self.model.acceleration(state.x, state.v, self._a, state.t)
        a *= dt
        state.v += a              # v1 = v0 + a dt
        np.multiply(state.v, dt, out=a)
        state.x += a              # x1 = x0 + v1 dt
        state.t += dt
        self.model.constrain(state, dt)


class ExplicitEuler(_Buffered):
    """Forward Euler: first order, gains energy on every oscillation (kept for teaching)."""

    def __init__(self, model: Model):
        super().__init__(model)
        s = model.surface
        self._step = vector_field(s.rows, s.cols, s.dim)

    name = "explicit-euler"
    summary = "x += v dt; v += a dt (forward Euler; gains energy, 1st order)"

    def step(self, state: State, dt: float) -> None:
        a = self.model.acceleration(state.x, state.v, self._a, state.t)
        a *= dt
        state.x += np.multiply(state.v, dt, out=self._step)   # x1 = x0 + v0 dt
        state.v += a                                          # v1 = v0 + a(x0, v0) dt
        state.t += dt
        self.model.constrain(state, dt)


INTEGRATORS = {cls.name: cls for cls in (SemiImplicitEuler, ExplicitEuler)}


def make_integrator(name: str, model: Model) -> Integrator:
    """The integrator called ``name`` (a key of :data:`INTEGRATORS`), bound to ``model``."""
    return INTEGRATORS[name](model)
