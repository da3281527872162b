"""A simulated system: a surface, the force terms its scene uses, and its constraints.

:class:`Model` describes the system (nothing in that description changes during a run; it
also owns the scratch buffers of the force evaluation); :class:`State` holds the time-varying
part. ``Model.acceleration`` is the paper's section 5 first two bullets: the
resultant force on every point, then ``a = F / m`` — with fixed points held by their
constraint force. Integrators (:mod:`sim3d.integrators`) call it and nothing else.

Only what a scene needs is built: a term with a zero coefficient is not in ``terms`` at all
and no obstacle means no contact pass, so an unused force costs nothing.

Rigid bodies that move (a kinematic paddle, a dynamic ball) belong to a *world* (see
:class:`~sim3d.obstacles.RigidWorld`; in 2D, a pymunk space): at the end of every step the
world is advanced by the same ``dt`` first, then contact is applied against the bodies where
they now are, and the reaction impulses go back to them.
"""

from dataclasses import dataclass

import numpy as np

from .constraints import Contacts, free_inverse_mass
from .forces import Curvature, Damping, Elasticity, Gravity
from .grid import as_vector_field, vector_field
from .springs import SpringGeometry
from .surface import Surface

__all__ = ["Model", "State"]


@dataclass
class State:
    """Time [s], positions [m] and velocities [m/s], the latter two shaped (rows, cols, dim)."""

    t: float
    x: np.ndarray
    v: np.ndarray


class Model:
    """The surface, its force terms (only those in use) and its constraints."""

    def __init__(self, surface: Surface, *, km=0.0, kc=0.0, damping=0.0, gravity=None, wind=None,
                 obstacles=(), world=None):
        """Coefficients as in a scene file; ``wind``: a :class:`~sim3d.forces.Wind` or None;
        ``obstacles``: solids that do not move; ``world``: a
        :class:`~sim3d.obstacles.RigidWorld` whose obstacles move (or None)."""
        self.surface = surface
        dim = surface.dim
        gravity = np.zeros(dim) if gravity is None else np.asarray(gravity, dtype=float)
        self.terms = []
        if np.any(gravity):
            self.terms.append(Gravity(surface.mass, gravity))
        if km:
            self.terms.append(Elasticity(surface, km))
        if kc:
            self.terms.append(Curvature(surface, kc))
        if damping:
            self.terms.append(Damping(surface, damping))
        if wind is not None:
            self.terms.append(wind)
        self.world = world
        obstacles = list(obstacles) + (list(world.obstacles) if world is not None else [])
        self.contacts = Contacts(surface, obstacles) if obstacles else None
        self.springs = SpringGeometry(surface)
        self._needs_springs = any(term.uses_springs for term in self.terms)
        #: whether some force depends on the velocity (integrators that split x and v care)
        self.velocity_dependent = any(term.uses_velocity for term in self.terms)
        inverse_mass = free_inverse_mass(surface)
        self.inverse_mass = vector_field(surface.rows, surface.cols, dim)
        self.inverse_mass[...] = inverse_mass[..., None]
        #: 1 at free points, 0 at held ones, (rows, cols, dim): filters the implicit solves
        self.free = (self.inverse_mass > 0).astype(float)
        # 1 / rest length of each spring, 0 where a family's shift is not a spring
        self._inverse_rest_length = [present / rest for present, rest in
                                     zip(surface.spring_present, surface.spring_rest_length)]

    def initial_state(self) -> State:
        """The surface at rest in its initial configuration at ``t = 0``."""
        s = self.surface
        x = vector_field(s.rows, s.cols, s.dim)
        x[...] = s.positions
        if self.world is not None:
            self.world.reset()
        if self.contacts is not None:
            self.contacts.reset(x)
        return State(0.0, x, vector_field(s.rows, s.cols, s.dim))

    def resultant(self, x: np.ndarray, v: np.ndarray, out: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Sum of every force term at (x, v) and time t into ``out`` [N], shape (rows, cols, dim)."""
        out.fill(0.0)
        springs = self.springs.measure(x) if self._needs_springs else None
        for term in self.terms:
            term.add_force(out, x, v, t, springs)
        return out

    def force(self, x: np.ndarray, v: np.ndarray | None = None, t: float = 0.0) -> np.ndarray:
        """The sum of the force terms [N] at any (rows, cols, dim) positions and velocities, as a
        new array — before the fixed points' constraint force, which cancels it there. A
        convenience for tests and notebooks (the time step uses :meth:`resultant`)."""
        v = np.zeros_like(x) if v is None else v
        out = vector_field(*np.shape(x))
        return np.array(self.resultant(as_vector_field(x), as_vector_field(v), out, t))

    def acceleration(self, x: np.ndarray, v: np.ndarray, out: np.ndarray, t: float = 0.0) -> np.ndarray:
        """``a = F / m`` [m/s^2] into ``out``; zero at fixed points (their constraint force)."""
        self.resultant(x, v, out, t)
        out *= self.inverse_mass
        return out

    def constrain(self, state: State, dt: float) -> None:
        """Apply the position constraints (contact) at the end of a step of ``dt`` [s], after
        moving the rigid bodies of the world over the same step."""
        if self.world is not None:
            self.world.advance(dt)
        if self.contacts is not None:
            self.contacts.apply(state.x, state.v, dt, state.t)

    def energies(self, x: np.ndarray, v: np.ndarray) -> dict[str, float]:
        """The surface's kinetic, gravitational, elastic and curvature energy [J] (zero for unused
        terms), and "bodies": 0 here (the world's bodies are not a function of x and v; a run
        adds their energy, see :func:`~sim3d.simulate.simulate`)."""
        x, v = as_vector_field(x), as_vector_field(v)
        springs = self.springs.measure(x)
        energies = {"kinetic": 0.5 * float(np.sum(self.surface.mass[..., None] * v * v)),
                    "gravitational": 0.0, "elastic": 0.0, "curvature": 0.0, "bodies": 0.0}
        for term in self.terms:
            if term.energy_name:
                energies[term.energy_name] = term.energy(x, v, springs)
        return energies

    def energy_scale(self) -> float:
        """A size of this system's energy [J], the same wherever its origin is, to tell a blow-up
        from ordinary motion: the largest of the work of gravity over the surface's size, the
        energy of every spring stretched by a hundredth of its rest length, and the kinetic,
        elastic and curvature energy it starts with."""
        x = self.surface.positions
        size = float(np.linalg.norm(np.ptp(x.reshape(-1, self.surface.dim), axis=0)))
        weight = sum(float(np.linalg.norm(term.weight, axis=-1).sum()) for term in self.terms if term.name == "gravity")
        springs = sum(0.5 * float(np.sum(k * (0.01 * rest) ** 2)) for term in self.terms if term.name == "elasticity"
                      for k, rest in zip(term.stiffness, self.surface.spring_rest_length))
        start = self.energies(x, np.zeros_like(x))
        return max(weight * size, springs, start["elastic"] + start["curvature"], 1e-300)

    def max_stretch(self, x: np.ndarray) -> float:
        """Largest ratio of a spring's length to its rest length (1 at rest)."""
        springs = self.springs.measure(as_vector_field(x))
        return max([1.0] + [float(np.max(length * inverse)) for length, inverse in
                            zip(springs.length, self._inverse_rest_length) if length.size])
