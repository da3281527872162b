"""Static equilibrium: the resting shape of a scene, found directly instead of by a long run.

The paper simulates "static and dynamic behaviour"; at rest, the net force on every free
point is zero, which makes the resting shape a minimum of the potential energy (gravity,
springs, curvature). We minimise it by L-BFGS (:mod:`sim3d.core.nonlinear_solve`) with the
implicit step's factored matrix for its first guess of the Hessian
(:class:`~sim3d.core.hessian.SpringHessian`): the springs' stiffness made definite, plus the
masses over a pseudo-time step squared, ``M / tau^2``. That term is what lets it start from
a flat grid, where the stiffness is singular (a flat sheet has none out of its plane, and a
spring at rest none across itself): the first steps are those of a fall in ``tau``, and as
the springs take the load their stiffness takes over. The factor is refreshed at the current
shape every :data:`REFACTOR_EVERY` iterations; a line search on the energy keeps every step
downhill.
"""

from dataclasses import dataclass

import numpy as np

from .errors import SimulationError
from .forces import Damping
from .grid import field_of, planes, vector_field
from .model import Model
from .nonlinear_solve import minimise
from .scene import Scene
from .simulate import build_model
from .trajectory import Trajectory

__all__ = ["Equilibrium", "find_equilibrium", "solve_static"]

#: the pseudo-time step, in units of ``sqrt(size / g)`` (a fall over the surface's size takes
#: sqrt(2) of it), and the iterations between fresh factors. Measured (towel-nail, curtain: iterations,
#: seconds): 0.5 and 3: 533, 1.8 s; 84, 0.3 s. 0.25 and 5: 776, 2.3 s; 99, 0.35 s. 0.1 and 3:
#: 472, 2.6 s; 154, 0.5 s. The path from a flat start is chaotic; the shape it ends at is not.
PSEUDO_TIME, REFACTOR_EVERY = 0.5, 3


@dataclass(eq=False)
class Equilibrium:
    """x: the resting positions [m] (rows, cols, dim); residual: the largest net force on a free
    point [N]; iterations: quasi-Newton iterations; trajectory: the shape as a one-sample run, to save or draw."""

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

    stiff = model.km > 0
    for family, present in zip(s.families, s.spring_present):
        for k in np.flatnonzero(present) if stiff else ():
            parent[root(int(family.starts_of(k)))] = root(int(family.ends_of(k)))
    anchored = {root(i) for i in np.flatnonzero(s.fixed.reshape(-1))}
    free = np.flatnonzero(~s.held.reshape(-1))
    return sum(root(i) not in anchored for i in free)


def _potential(model: Model, x, geometry=None) -> float:
    """The potential energy at x [J]: every stored energy but the kinetic one (gravity's, the
    springs', the angles', a box's gas's, a term of one's own's; ``geometry``: buffers to
    measure the springs into, as :meth:`~sim3d.core.model.Model.energies` takes them)."""
    return model.stored_energy(x, np.zeros_like(x), geometry)


def solve_static(scene: Scene, model: Model | None = None, *, tolerance=None, max_iterations=3000) -> Equilibrium:
    """The static equilibrium of ``scene`` (fixed points and forces; obstacles are not handled).

    tolerance: the largest net force [N] accepted on a free point (default: a millionth of
    the heaviest point's weight, or of km times the spacing without gravity).
    Raises SimulationError when the scene has no equilibrium or the solve does not converge.
    """
    model = model or build_model(scene)
    if scene.obstacles:
        raise SimulationError(f"{scene.name}: --static handles fixed points and forces, not obstacles")
    if model.inelastic is not None:
        raise SimulationError(f"{scene.name}: --static finds an elastic rest: it has no yield_strain or break_strain "
                              "(they depend on the path to it); run the scene instead")
    if model.initial_velocity is not None:
        raise SimulationError(f"{scene.name}: --static finds a rest: a 'velocity' to start with has no meaning there")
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
    energy = {kind: np.array([value]) for kind, value in energies.items()}
    energy["total"] = np.array([sum(energies.values())])
    shape = x[None]
    return Equilibrium(x, residual, iterations, Trajectory(scene, np.array([0.0]), shape, np.zeros_like(shape), energy))


def find_equilibrium(model: Model, tolerance: float, max_iterations: int = 3000, name: str = "surface"):
    """The minimum of the potential energy from the model's initial state (see the module),
    to a largest net force on a free point of at most ``tolerance`` [N]. Returns (x, residual,
    iterations); raises SimulationError if ``max_iterations`` do not get there."""
    s = model.surface
    free = model.free_filter
    dynamics = model.dynamics()
    x, zero, F = (vector_field(s.rows, s.cols, s.dim) for _ in range(3))

    def field(flat):
        return field_of(flat, s.rows, s.cols, s.dim)

    def gradient(w, out):                        # -F(x), on the free points
        x[...] = field(w)
        dynamics.resultant(x, zero, F)
        np.multiply(F, -free, out=field(out))

    stores_energy = all(term.energy_name or type(term) is Damping for term in model.terms)   # (v = 0: no damping)

    def energy(w):
        return _potential(model, field(w), dynamics.springs) if stores_energy else None   # the run's buffers

    g = float(np.linalg.norm(model.gravity))
    tau = PSEUDO_TIME * np.sqrt(model.size() / (g or 9.81))      # (a notional g without gravity)
    from .hessian import SpringHessian  # scipy's import is paid by static solves only
    hessian = SpringHessian(model)
    solves = 0

    def precondition(r, out):                    # x holds the iterate: its gradient was the last taken
        nonlocal solves
        if solves % REFACTOR_EVERY == 0:
            hessian.factor(x, tau)               # M + tau c + tau^2 K+ (damping: more of the same)
        solves += 1
        hessian.solve(field(r), field(out))
        out *= tau * tau

    def converged(w, gradient_now, taken):
        return _largest(field(gradient_now)) <= tolerance

    x[...] = s.positions
    w = planes(x).reshape(-1).copy()
    iterations, done = minimise(gradient, energy, precondition, w, converged, max_iterations=max_iterations)
    net = np.empty_like(w)
    gradient(w, net)
    residual = _largest(field(net))
    if not done:
        raise SimulationError(f"{name}: --static did not converge in {max_iterations} iterations "
                              f"(largest net force still {residual:.3g} N)")
    return np.ascontiguousarray(field(w)), residual, iterations


def _largest(force) -> float:
    return float(np.linalg.norm(force, axis=-1).max(initial=0.0))
