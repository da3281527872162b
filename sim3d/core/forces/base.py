"""The force-term protocol: what every force term of a model answers, and nothing more.

Integrators, the stability guard, the static solve, the energy ledger and the profiler use a
term only through :class:`ForceTerm`. A term adds its force into one array ``F`` shaped
``(rows, cols, dim)``; where it stores energy it gives it, so that each force is testable as
minus the gradient of its energy; and it gives the directional derivative of its force, which
the implicit step and the static solve need: analytic where the term allows it
(``analytic_derivative``), else by central differences of its own force (the model evaluates
those for all such terms together, :meth:`sim3d.core.model.Dynamics.derivative`).

A term of your own needs nothing else: written to this protocol, it runs on both backends
(without a compiled twin, the numba backend runs its numpy code), its energy (by its
``energy_name``) shows in runs, the live window's ledger and the static solve, and the stability
guard, the implicit steps and the static solve use it (``tests/test_own_force.py`` holds one).

Scratch memory belongs to the caller, not the term: ``workspace()`` makes a term's buffers,
and each run (each :class:`~sim3d.core.model.Dynamics`) keeps its own, so a model is shared by
runs without sharing anything that changes.
"""

from typing import Protocol

import numpy as np

__all__ = ["TWINS", "ForceTerm", "twin_of"]

#: The compiled twins a force term may name, and the kernels of :mod:`sim3d.core.kernels` that
#: they are (which read the term's ``weight``, ``km``, ``kc``, ``c``, or ``cells``, ``p0``, ``v0``).
TWINS = {"gravity": "gather_forces", "elasticity": "spring_geometry, gather_forces (listed_springs)",
         "curvature": "angle_scales, gather_forces (listed_angles)", "damping": "gather_forces",
         "gas": "gas_pressure"}


def twin_of(term) -> str | None:
    """The compiled twin that computes ``term`` (a name of :data:`TWINS`), or None: where the
    term names none, or where it inherits its twin but not its force (a subclass that changed
    ``add_force`` runs its own code)."""
    twin = getattr(term, "compiled_twin", None)
    if twin is None:
        return None
    if twin not in TWINS:
        raise ValueError(f"{term.name}: no compiled twin called {twin!r} (there are {', '.join(TWINS)})")
    owner = next(c for c in type(term).__mro__ if "compiled_twin" in vars(c))
    return twin if type(term).add_force is owner.add_force else None


class ForceTerm(Protocol):
    """One force of the paper's sum (section 3), or one we add.

    name: what ``describe`` and ``--profile`` print;
    energy_name: the energy it stores ("gravitational", "elastic", "curvature") or None;
    uses_springs: it reads the measured :class:`~sim3d.core.springs.SpringGeometry`;
    uses_velocity: it depends on the velocity (damping, wind);
    feeds_energy: it can do work on the surface from outside (wind), so a growing energy is no
        sign of a blow-up;
    analytic_derivative: :meth:`add_derivative` is implemented (else differences are taken);
    compiled_twin: the kernel that computes the same force on the numba backend (one of
        :data:`TWINS`: "gravity", "elasticity", "curvature", "damping",
        "gas"), or None: the compiled path then runs the term's own numpy code beside the
        kernels (``describe`` says which terms do). A subclass that changes ``add_force`` runs
        its own code too, unless it names a twin of its own.
    """

    name: str
    energy_name: str | None
    uses_springs: bool
    uses_velocity: bool
    feeds_energy: bool
    analytic_derivative: bool
    compiled_twin: str | None

    def workspace(self) -> object:
        """Buffers for :meth:`add_force` (None if it needs none), one set per run."""

    def add_force(self, F: np.ndarray, x: np.ndarray, v: np.ndarray, t: float, springs, work) -> None:
        """Add its force [N] at positions x [m], velocities v [m/s] and time t [s] into F."""

    def energy(self, x: np.ndarray, v: np.ndarray, springs) -> float:
        """Its stored energy [J] (0.0 if it stores none)."""

    def add_derivative(self, out: np.ndarray, dx: np.ndarray, dv: np.ndarray, x, v, t, springs) -> None:
        """Add ``dF/dx dx + dF/dv dv`` [N] at (x, v, t) into ``out`` (if ``analytic_derivative``)."""

    def add_diagonal(self, stiffness: np.ndarray, damping: np.ndarray) -> None:
        """Add estimates of each point's diagonal of ``-dF/dx`` [N/m] into ``stiffness`` and of
        ``-dF/dv`` [kg/s] into ``damping``, both flat (rows * cols,): for preconditioners and
        for Gershgorin's bound on the highest frequency."""

    def energy_scale(self, size: float) -> float:
        """A size of the energy it can store or release over a surface of ``size`` [m] (0 if
        none), so that the blow-up guard can tell a runaway from ordinary motion."""
