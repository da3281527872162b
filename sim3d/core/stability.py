"""How large may dt be? The highest natural frequency of a scene, and the explicit methods' limits.

An explicit method is stable on an oscillation of angular frequency ``w`` only while ``w dt``
stays below a constant of the method: 2 for semi-implicit Euler and velocity Verlet, 2 sqrt(2)
for RK4 (where its stability region crosses the imaginary axis); forward Euler grows every
undamped oscillation at every dt; implicit Euler and BDF2 are stable for any dt. So the largest stable dt
is that constant over the highest frequency of the surface.

We estimate ``w_max`` two ways at the initial state:

- power iteration on ``M^-1 K`` (K = -dF/dx, by matrix-free products of the force's
  derivative, :meth:`~sim3d.core.model.Dynamics.derivative`):
  converges to the largest eigenvalue, ``w_max^2``, from below;
- Gershgorin's bound, ``w_max^2 <= max_i 2 k_i / m_i`` with ``k_i`` the stiffness summed at point
  ``i``: cheap and never too small, but loose (how loose on the shipped scenes: docs/command-line.md).

The tests measure both against the dt at which runs actually blow up.
"""

from dataclasses import dataclass

import numpy as np

from .model import Model

__all__ = ["STABILITY_CONSTANT", "Stability", "gershgorin", "stability"]

#: Largest stable ``w dt`` of each explicit integrator (None: no stable dt; inf: any dt).
STABILITY_CONSTANT = {"explicit-euler": None, "semi-implicit-euler": 2.0, "velocity-verlet": 2.0,
                      "rk4": 2 * np.sqrt(2), "implicit-euler": np.inf,
                      "bdf2": np.inf}


@dataclass(frozen=True)
class Stability:
    """omega: w_max by power iteration [rad/s]; gershgorin: its upper bound [rad/s]."""

    omega: float
    gershgorin: float

    def max_dt(self, integrator: str) -> float | None:
        """The largest stable dt [s] for ``integrator``: None if there is none, inf if any."""
        constant = STABILITY_CONSTANT[integrator]
        if constant is None or constant == np.inf or self.omega == 0:
            return constant if constant is not None else None
        return constant / self.omega

    def describe(self, integrator: str) -> str:
        limits = ", ".join(f"{name} {_limit(self.max_dt(name))}" for name in STABILITY_CONSTANT)
        return (f"highest frequency {self.omega:.4g} rad/s (power iteration; Gershgorin bound {self.gershgorin:.4g}, "
                f"{self.gershgorin / self.omega if self.omega else np.inf:.2f} times it); largest stable dt: {limits}")


def _limit(dt) -> str:
    if dt is None:
        return "none (gains energy at every dt)"
    return "any" if dt == np.inf else f"{dt:.3g} s"


def gershgorin(model: Model) -> float:
    """Gershgorin's bound on the highest natural frequency [rad/s]: never below it, and as
    cheap as one look at each point's stiffness."""
    s = model.surface
    if not s.free.any():
        return 0.0
    stiffness = model.diagonal()[0]
    return float(np.sqrt(np.max(np.where(s.free, 2 * stiffness / np.where(s.free, s.mass, 1.0), 0.0))))


def stability(model: Model, iterations: int = 200, tolerance: float = 1e-6) -> Stability:
    """The highest natural frequency of ``model`` at its initial state."""
    s = model.surface
    free = model.free_filter
    if not free.any():
        return Stability(0.0, 0.0)
    mass = np.where(free > 0, s.mass[..., None], 1.0)
    bound = gershgorin(model)
    x = model.surface.positions
    derivative = model.dynamics().derivative(x, np.zeros_like(x), 0.0)
    w = np.random.default_rng(0).standard_normal(free.shape) * free
    out = np.zeros_like(w)
    eigenvalue = 0.0
    for _ in range(iterations):
        w /= np.abs(w).max() or 1.0         # first to its largest entry: its square cannot overflow
        w /= np.sqrt(np.sum(w * w))
        # symmetric form M^-1/2 K M^-1/2, so that the Rayleigh quotient converges from below
        derivative(w / np.sqrt(mass), np.zeros_like(w), out)
        out *= -free / np.sqrt(mass)
        previous, eigenvalue = eigenvalue, float(np.sum(w * out))
        w, out = out, w
        if abs(eigenvalue - previous) <= tolerance * abs(eigenvalue):
            break
    return Stability(float(np.sqrt(max(eigenvalue, 0.0))), bound)
