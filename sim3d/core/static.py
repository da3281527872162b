"""Static equilibrium: the resting shape of a scene, found directly instead of by a long run.

The paper simulates "static and dynamic behaviour"; at rest, the net force on every free
point is zero, which makes the resting shape a minimum of the potential energy (gravity,
springs, curvature). We find it by Newton's method: each step solves ``K p = F`` (K = -dF/dx)
by conjugate gradients with the same matrix-free products as the implicit integrator
(:meth:`~sim3d.core.model.Dynamics.derivative`), then a backtracking line search on the energy keeps every step
downhill, so that it converges from the flat initial grid, where K is singular (a flat sheet
has no stiffness out of its plane). Where CG meets negative curvature it returns what it has
(at worst the preconditioned force), and a direction that is not downhill is replaced by the
force itself.
"""

from dataclasses import dataclass

import numpy as np

from .errors import SimulationError
from .forces import Elasticity
from .grid import as_vector_field, vector_field
from .linear_solve import conjugate_gradient
from .model import Model
from .scene import Scene
from .simulate import build_model
from .trajectory import ENERGY_KINDS, Trajectory

__all__ = ["Equilibrium", "find_equilibrium", "solve_static"]


@dataclass(eq=False)
class Equilibrium:
    """x: the resting positions [m] (rows, cols, dim); residual: the largest net force on a free
    point [N]; iterations: Newton steps; trajectory: the shape as a one-sample run, to save or draw."""

    x: np.ndarray
    residual: float
    iterations: int
    trajectory: Trajectory


def _loose_points(model: Model) -> int:
    """How many free points no chain of springs ties to a fixed point (they would fall away)."""
    s = model.surface
    n = s.rows * s.cols
    parent = np.arange(n)

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    stiff = any(isinstance(term, Elasticity) for term in model.terms)
    for family, present in zip(s.families, s.spring_present):
        for k in np.flatnonzero(present) if stiff else ():
            parent[root(k)] = root(k + family.shift)
    anchored = {root(i) for i in np.flatnonzero(s.fixed.reshape(-1))}
    free = np.flatnonzero(~s.held.reshape(-1))
    return sum(root(i) not in anchored for i in free)


def _potential(model: Model, x) -> float:
    e = model.energies(x, np.zeros_like(x))
    return e["gravitational"] + e["elastic"] + e["curvature"]


def solve_static(scene: Scene, model: Model | None = None, *, tolerance=None, max_iterations=200) -> Equilibrium:
    """The static equilibrium of ``scene`` (fixed points and forces; obstacles are not handled).

    tolerance: the largest net force [N] accepted on a free point (default: a millionth of
    the heaviest point's weight, or of km times the spacing without gravity).
    Raises SimulationError when the scene has no equilibrium or the solve does not converge.
    """
    model = model or build_model(scene)
    if scene.obstacles:
        raise SimulationError(f"{scene.name}: --static handles fixed points and forces, not obstacles")
    if any(term.feeds_energy for term in model.terms):
        raise SimulationError(f"{scene.name}: --static has no equilibrium with wind: it is a steady flow, not a rest")
    if any(scene.gravity) and not model.surface.fixed.any():
        raise SimulationError(f"{scene.name}: no static equilibrium: nothing is fixed and gravity pulls "
                              "the whole surface (it falls forever)")
    loose = _loose_points(model)
    if any(scene.gravity) and loose:
        raise SimulationError(f"{scene.name}: no static equilibrium: {loose} points are tied by no spring path "
                              "to a fixed point, and gravity pulls them away")
    weight = float(np.max(model.surface.mass) * np.linalg.norm(scene.gravity)) or scene.km * scene.spacing or 1.0
    x, residual, iterations = find_equilibrium(model, tolerance or 1e-6 * weight, max_iterations, scene.name)
    energies = model.energies(x, np.zeros_like(x))
    energy = {kind: np.array([energies[kind]]) for kind in ENERGY_KINDS}
    energy["total"] = np.array([sum(energies[kind] for kind in ENERGY_KINDS)])
    shape = x[None]
    return Equilibrium(x, residual, iterations, Trajectory(scene, np.array([0.0]), shape, np.zeros_like(shape), energy))


def find_equilibrium(model: Model, tolerance: float, max_iterations: int = 200, name: str = "surface"):
    """Newton's method with a line search, from the model's initial state, until the largest net
    force on a free point is at most ``tolerance`` [N]. Returns (x, residual, iterations)."""
    s = model.surface
    free = model.free_filter
    dynamics = model.dynamics()
    diagonal = as_vector_field(np.maximum(model.diagonal()[0][..., None] * np.ones(s.dim),
                                          1e-12 * tolerance / dynamics.spacing))
    x = vector_field(s.rows, s.cols, s.dim)
    x[...] = s.positions
    F = np.zeros_like(x)
    for iteration in range(max_iterations + 1):
        dynamics.resultant(x, np.zeros_like(x), F)
        F *= free
        residual = float(np.linalg.norm(F, axis=-1).max())
        if residual <= tolerance:
            return np.ascontiguousarray(x), residual, iteration
        if iteration == max_iterations:
            break
        at = dynamics.derivative(x, np.zeros_like(x), 0.0)

        def apply(w, out, at=at):              # K w, with K = -dF/dx
            return np.negative(at(w, np.zeros_like(w), out), out=out)

        p, _, _ = conjugate_gradient(apply, F, free, diagonal, tolerance=1e-6)
        x, _ = _line_search(model, dynamics, x, p, F)
    raise SimulationError(f"{name}: --static did not converge in {max_iterations} Newton steps "
                          f"(largest net force still {residual:.3g} N)")


def _line_search(model: Model, dynamics, x, p, F):
    """(x + a p, a == 1) for the largest a in 1, 1/2, 1/4, ... that lowers the energy enough (Armijo).

    Close to the answer the energy changes by less than its round-off; there a step is taken
    when it lowers the net force instead."""
    start, slope = _potential(model, x), float(np.sum(F * p))     # dE/da at 0 is -F.p
    if slope <= 0:                                                # not downhill: take the force itself
        p, slope = F / np.max(np.abs(F)) * model.surface.positions.std(), float(np.sum(F * F))
    free = model.free_filter
    force = float(np.sum(F * F))
    step = 1.0
    while step > 1e-12:
        trial = as_vector_field(x + step * p)
        if step * slope < 1e-9 * max(abs(start), 1e-300):        # below the energy's round-off
            G = dynamics.resultant(trial, np.zeros_like(trial), np.zeros_like(trial)) * free
            if float(np.sum(G * G)) < force:
                return trial, step == 1.0
        elif _potential(model, trial) <= start - 1e-4 * step * slope:
            return trial, step == 1.0
        step /= 2
    return x + step * p, False
