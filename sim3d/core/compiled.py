"""The numba backend's glue: a model's standard forces and the integrators' updates, compiled.

:class:`CompiledForces` evaluates, in the kernels of :mod:`sim3d.core.kernels`, the force terms
of a model that name a compiled twin (``compiled_twin``, one of :data:`~sim3d.core.forces.base.TWINS`: gravity,
elasticity, curvature, damping, a box's gas; the first term of each) as one resultant; any other
term (wind, a hand's pull, a second damping, a term of your own) is added by its own numpy code
after it. A closed surface's springs and angular
springs, listed one by one, have kernels of their own, which one thread runs. The numpy terms
stay the model's terms: energies, the stability bound, the analytic derivatives and the energy
ledger's books use them on either backend; the gradients of the implicit steps and the static
solve take the resultant, and so the compiled one. :data:`UPDATES` are the integrators' vector
updates.

Only this module and :mod:`sim3d.core.kernels` import numba, and a model imports them only when
its scene asks for ``backend = "numba"``: the numpy backend never pays numba's import.
"""

import threading

import numpy as np

from . import kernels
from .forces.base import twin_of
from .grid import SPRING_OFFSETS, planes
from .springs import SpringState
from .surface import MIN_LENGTH_FRACTION, Surface

__all__ = ["UPDATES", "CompiledForces", "RunBuffers"]

class CompiledForces:
    """The compiled resultant of a model's standard terms.

    terms: (index, term) of the model's terms it computes (the first to name each twin; the
    others are not its business);
    per family of :data:`~sim3d.core.grid.SPRING_OFFSETS`, flat (4, rows * cols) arrays:
    spring_k (km where a spring starts, else 0), rest, min_length, angle_k (kc where an angle
    is centred, else 0); weight (dim, rows * cols) [N]; damping [kg/s]. The tables are the
    springs as built: a run whose springs yield or break has its own (:meth:`tables`).
    """

    def __init__(self, surface: Surface, terms):
        s, n = surface, surface.rows * surface.cols
        self.surface = s
        by_twin = {}       # the first term to name each twin
        for index, term in enumerate(terms):
            twin = twin_of(term)
            if twin is not None and twin not in by_twin:
                by_twin[twin] = (index, term)
        self.terms = sorted(by_twin.values(), key=lambda pair: pair[0])
        self.indices = frozenset(index for index, _ in self.terms)
        by_twin = {twin: term for twin, (_, term) in by_twin.items()}
        km = self.km = by_twin["elasticity"].km if "elasticity" in by_twin else 0.0
        kc = self.kc = by_twin["curvature"].kc if "curvature" in by_twin else 0.0
        self.uses_angles = "curvature" in by_twin and s.explicit is None
        #: a closed surface's springs and angles, listed one by one (the grid's tables stay zero):
        #: per family (start, end, spring_k, rest) and (before, centre, after, angle_k, rest bend,
        #: shortest levers); their sums are not fused with a step (see :attr:`one_pass`)
        self.listed = [] if s.explicit is None else [
            ((f.start, f.end, km * present, rest),
             (f.angle_prev, f.angle_center, f.angle_next, kc * angles, bend, *(MIN_LENGTH_FRACTION * arms)))
            for f, present, rest, angles, bend, arms in zip(s.families, s.spring_present, s.spring_rest_length,
                                                           s.angle_present, s.angle_rest_bend, s.angle_arm_rest)]
        #: whether the forces and the paper's step are one pass over the grid (a grid's surface)
        self.one_pass = s.explicit is None
        self.spring_k, self.angle_k = np.zeros((4, n)), np.zeros((4, n))
        self.rest, self.min_length = np.ones((4, n)), np.ones((4, n))
        for family, rest, minimum, springs, angles in zip(s.families if s.explicit is None else (),
                                                         s.spring_rest_length, s.spring_min_length,
                                                         s.spring_present, s.angle_present):
            f, shift = self.family_row(family), family.shift
            self.spring_k[f, :n - shift] = km * springs
            self.rest[f, :n - shift] = rest
            self.min_length[f, :n - shift] = minimum
            self.angle_k[f, shift:n - shift] = kc * angles
        self.weight = np.zeros((s.dim, n))
        if "gravity" in by_twin:
            self.weight[...] = planes(by_twin["gravity"].weight)
        self.damping = by_twin["damping"].c if "damping" in by_twin else 0.0
        self.spring_terms, self.angle_terms = "elasticity" in by_twin, "curvature" in by_twin
        gas = by_twin.get("gas")
        #: a box's gas: its quadrilaterals, p0 V0 [J] and the least volume it is given [m^3], or None
        self.gas = (gas.cells, gas.p0 * gas.v0, gas.least_volume) if gas is not None else None
        self._energy_scratch = threading.local()      # each thread's scratch for :meth:`energies`
        #: the kernels' tables of the springs as built (a run whose springs change has its own)
        self.surface_tables = kernels.SurfaceTables(self.weight, self.damping, self.spring_k, self.rest,
                                                    self.min_length, self.angle_k, self.uses_angles)

    @staticmethod
    def family_row(family) -> int:
        """The row of a spring family in the flat tables (spring_k, rest, min_length, angle_k)."""
        return SPRING_OFFSETS.index(family.offset)

    def buffers(self) -> "RunBuffers":
        """Scratch for one run."""
        return RunBuffers(self.surface.rows, self.surface.cols)

    def tables(self, springs: SpringState | None, buffers: "RunBuffers") -> kernels.SurfaceTables:
        """The kernels' tables for a run with ``springs`` (None: as built, the model's own); a
        run's own spring_k, rest and angle_k are copies in its ``buffers``, filled again when its
        springs change."""
        if springs is None:
            return self.surface_tables
        if buffers.tables is None:
            buffers.tables = self.surface_tables._replace(spring_k=self.spring_k.copy(), rest=self.rest.copy(),
                                                          angle_k=self.angle_k.copy())
        if buffers.tables_of != (springs, springs.version):
            spring_k, rest, angle_k = buffers.tables.spring_k, buffers.tables.rest, buffers.tables.angle_k
            n = self.surface.rows * self.surface.cols
            for family, rests, intact, angles in zip(self.surface.families, springs.rest, springs.intact,
                                                     springs.angles):
                row, shift = self.family_row(family), family.shift
                rest[row, :n - shift] = rests
                spring_k[row, :n - shift] = self.km * intact
                angle_k[row, shift:n - shift] = self.kc * angles
            buffers.tables_of = (springs, springs.version)
        return buffers.tables

    def resultant(self, F: np.ndarray, x: np.ndarray, v: np.ndarray, buffers: "RunBuffers",
                  springs: SpringState | None = None) -> np.ndarray:
        """Set ``F`` [N] to the sum of the compiled terms at positions ``x`` [m] and velocities
        ``v`` [m/s], with a run's ``springs`` (None: as built); all three (rows, cols, dim) vector
        fields."""
        s, b = self.surface, buffers
        X = planes(x)
        kernels.surface_forces(planes(F), X, X[2] if s.dim == 3 else b.zeros, planes(v), s.rows, s.cols, b.pad,
                               self.tables(springs, buffers), b.scratch)
        for listed_springs, listed_angles in self.listed:   # a closed surface's
            if self.spring_terms:
                kernels.listed_springs(planes(F), X, *listed_springs)
            if self.angle_terms:
                kernels.listed_angles(planes(F), X, *listed_angles)
        if self.gas is not None:
            kernels.gas_pressure(planes(F), X, *self.gas)
        return F

    def energies(self, x: np.ndarray, springs: SpringState | None = None) -> dict[int, float]:
        """The energy [J] of its elasticity and curvature terms at positions ``x``, by the
        term's index in the model, in one compiled pass (a grid's surface only: :attr:`one_pass`;
        ``springs``: a run's own, None: as built). Its scratch is each thread's own (a model is
        shared by its runs), filled afresh each call."""
        b = getattr(self._energy_scratch, "buffers", None)
        if b is None:
            b = self._energy_scratch.buffers = self.buffers()
        s, tables = self.surface, self.tables(springs, b)
        X = planes(x)
        elastic, curvature = kernels.surface_energy(X, X[2] if s.dim == 3 else b.zeros, s.rows, s.cols, b.pad,
                                                    tables, b.scratch)
        twins = {"elasticity": elastic, "curvature": curvature}
        return {n: twins[twin_of(term)] for n, term in self.terms if twin_of(term) in twins}

    def forces_then_step(self, F: np.ndarray, x: np.ndarray, v: np.ndarray, buffers: "RunBuffers",
                         springs: SpringState | None, inverse_mass: np.ndarray, dt: float,
                         added: np.ndarray | None = None, book: bool = False,
                         hand: np.ndarray | None = None) -> tuple[float, float]:
        """:meth:`resultant` plus ``added`` [N] (the other terms' sum, a vector field; None:
        none) and the pull of the live window's ``hand`` (``(flat point, stiffness, damping,
        target...)``, see :func:`~sim3d.core.kernels.forces_then_step`; None: none), then the
        paper's step ``v += F / m dt; x += v dt`` over ``dt`` [s] in the same pass
        (``inverse_mass`` [1/kg], a vector field); a closed surface's forces are summed whole
        first (:attr:`one_pass`: its listed springs are not summed row by row), and the step
        taken from them in a second pass. Returns the work over the step [J] of
        the damping if ``book`` (``dt F . (v0 + v1) / 2`` with ``F = -c v0``, the force the
        step used; else 0) and of the hand."""
        s, b = self.surface, buffers
        added, hand = b.no_force if added is None else planes(added), b.no_hand if hand is None else hand
        X = planes(x)
        if self.one_pass:
            power, hand_work = kernels.forces_then_step(
                planes(F), X, X[2] if s.dim == 3 else b.zeros, planes(v), s.rows, s.cols, b.pad,
                self.tables(springs, buffers), b.scratch, planes(inverse_mass), dt, added, book, hand)
        else:                   # a closed surface's forces first, whole; then the step from them
            self.resultant(F, x, v, buffers, springs)
            power, hand_work = kernels.step_from_forces(planes(F), X, planes(v), planes(inverse_mass), dt, added,
                                                        book, hand)
        return -0.5 * self.damping * dt * power, hand_work


class RunBuffers(kernels.SpringBuffers):
    """A run's scratch for the compiled forces, and its own spring tables where its springs
    yield or break (``tables``: (spring_k, rest, angle_k), filled for ``tables_of``: (springs,
    version)), so that the model's tables stay as built; ``no_force`` and ``no_hand``: the fused
    pass's ``added`` where no other term adds any (an empty field), and its ``hand`` where none
    holds a point."""

    def __init__(self, rows: int, cols: int):
        super().__init__(rows, cols)
        self.tables, self.tables_of = None, None
        self.no_force = np.zeros((3, 0))
        self.no_hand = np.array([-1.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def _flat(field: np.ndarray) -> np.ndarray:
    """The flat (dim * rows * cols,) view of a vector field (writes go through)."""
    return planes(field).reshape(-1)


class _CompiledUpdates:
    """The integrators' updates as compiled loops: :class:`sim3d.core.updates.NumpyUpdates`'
    arithmetic, element by element."""

    @staticmethod
    def kick_drift(x, v, a, dt):
        kernels.kick_drift(_flat(x), _flat(v), _flat(a), dt)

    @staticmethod
    def kick(v, a, h):
        kernels.kick(_flat(v), _flat(a), h)

    @staticmethod
    def drift(x, v, h):
        kernels.drift(_flat(x), _flat(v), h)


UPDATES = _CompiledUpdates()
