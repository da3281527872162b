"""What a user does to a run from outside its physics: the :class:`Control`.

As Newton splits a simulation into its Model (what never changes during a run), its State
(what the physics evolves) and its Control (what drives it from outside), a run here has the
frozen :class:`~sim3d.core.model.Model`, the :class:`~sim3d.core.model.State`, and a Control:
the hand of the live window, the mouse's hold on a point. The run's dynamics read the control
at every force evaluation (:meth:`Model.dynamics <sim3d.core.model.Model.dynamics>`), so the
hand takes, moves and lets go of a point without a new model, and every integrator (the
implicit ones too) and the stability guard see its pull as one more force term.

The coefficients and the fixed points are the model's, as in Newton: a slider or a pin gives a
new model, and the state goes on (:meth:`sim3d.apps.live.LiveRun.change`).
"""

from dataclasses import dataclass, field

import numpy as np

from .surface import Surface

__all__ = ["Control", "Hand", "Pull"]


@dataclass
class Hand:
    """The mouse's hold on a point: the point (i, j) or None, the cursor [m] (a dim vector),
    and the stiffness [N/m] and damping [kg/s] of the spring that pulls the point there."""

    point: tuple[int, int] | None = None
    target: np.ndarray | None = None
    stiffness: float = 0.0
    damping: float = 0.0


@dataclass
class Control:
    """A run's input from outside: ``hand``, the mouse's hold on a point (none by default)."""

    hand: Hand = field(default_factory=Hand)

    @property
    def acting(self) -> bool:
        """Whether the control acts on the run now (the hand holds a point)."""
        return self.hand.point is not None

    def forces(self, surface: Surface) -> tuple["Pull"]:
        """The force terms through which this control acts on ``surface``."""
        return (Pull(surface, self),)


class Pull:
    """The hand's spring, ``F = k (target - x) - c v`` on the one point the control's hand
    holds (nothing while it holds none): a force term."""

    name = "mouse"
    compiled_twin = None        # its own numpy code, on either backend
    energy_name = None          # the hand does work on the surface: it stores none of its own
    uses_springs = False
    uses_velocity = True
    feeds_energy = True
    analytic_derivative = True

    def __init__(self, surface: Surface, control: Control):
        self.surface, self.control = surface, control

    def workspace(self):
        return None

    def add_force(self, F, x, v, t, springs, work):
        hand = self.control.hand
        if hand.point is not None:
            F[hand.point] += hand.stiffness * (hand.target - x[hand.point]) - hand.damping * v[hand.point]

    def energy(self, x, v, springs) -> float:
        return 0.0

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        hand = self.control.hand
        if hand.point is not None:
            out[hand.point] -= hand.stiffness * dx[hand.point] + hand.damping * dv[hand.point]

    def add_diagonal(self, stiffness, damping):
        hand = self.control.hand
        if hand.point is not None:
            k = hand.point[0] * self.surface.cols + hand.point[1]
            stiffness[k] += hand.stiffness
            damping[k] += hand.damping

    def energy_scale(self, size: float) -> float:
        return 0.0
