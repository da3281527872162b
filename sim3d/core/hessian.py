"""The springs' Hessian made definite, assembled banded and factored: the implicit steps' matrix.

The implicit step's equations are the minimum of the step's energy (see
:class:`~sim3d.core.integrators.ImplicitEuler`), whose Hessian is ``A = M + dt C + dt^2 K``
with K = -dF/dx. K of a Hooke spring of rest length L0 at length l along u is
``km (u u^T + (1 - L0 / l) (I - u u^T))``: a compressed spring (l < L0) makes it indefinite,
and for a stiff cloth the smallest compression is enough (``dt^2 km / m`` is 16,700 for
``stiff-drape``), so that conjugate gradients meet negative curvature at once. Here the
transverse part is clamped at zero, ``max(0, 1 - L0 / l)`` (Choi and Ko, 2002): the matrix is
symmetric positive definite, and the quasi-Newton solver (:mod:`sim3d.core.nonlinear_solve`)
corrects what it leaves out (the clamp, the angular springs, wind, a hand). The static solve
(:mod:`sim3d.core.static`) uses it too, with a pseudo-time step for dt.

Points are numbered along the shorter side of the grid and coordinates interleaved, so that A
is banded (half-bandwidth ``dim (short + 1) + dim - 1``); LAPACK's banded Cholesky (through
scipy) factors it. Held points (fixed, absent) are rows of the identity.
"""

import numpy as np
from scipy.linalg import cho_solve_banded, cholesky_banded

from .grid import planes
from .model import Model
from .springs import SpringGeometry, SpringState

__all__ = ["SpringHessian"]


class SpringHessian:
    """``M + dt C + dt^2 K+`` of ``model`` at positions x, factored (see the module); ``solve``
    applies its inverse. Only the model's own springs (km) and damping count."""

    def __init__(self, model: Model):
        s = model.surface
        rows, cols, n, dim = s.rows, s.cols, s.rows * s.cols, s.dim
        self.surface = s
        index = np.arange(n).reshape(rows, cols)
        order = (index if cols <= rows else index.T).reshape(-1)       # new position -> point
        self._rank = np.empty(n, dtype=np.int64)
        self._rank[order] = np.arange(n)
        self._dof = (self._rank[:, None] * dim + np.arange(dim)).reshape(-1)    # (point, coordinate) -> row
        self.km, self.c = model.km, model.damping
        self._held = s.held.reshape(-1)
        starts, ends = [np.zeros(0, dtype=np.int64)], [np.zeros(0, dtype=np.int64)]     # (no family on 1 x 1)
        for family, present in zip(s.families, s.spring_present):
            k = np.flatnonzero(present)
            starts.append(family.starts_of(k))
            ends.append(family.ends_of(k))
        self._start, self._end = np.concatenate(starts), np.concatenate(ends)
        self._rest = np.concatenate([np.zeros(0)] + [rest[present] for rest, present in
                                                     zip(s.spring_rest_length, s.spring_present)])
        self._present = s.spring_present
        # where each entry of each spring's dim x dim block goes in the band, flat: coupling
        # (start, a)-(end, c) with minus the block, the two diagonal blocks with plus it (their
        # upper halves); a held point's row and column get nothing
        a, c = np.meshgrid(np.arange(dim), np.arange(dim), indexing="ij")
        upper_half = (a <= c).reshape(-1)
        free_start, free_end = ~self._held[self._start], ~self._held[self._end]
        row = self._dof[self._start[:, None] * dim + a.reshape(-1)]
        col = self._dof[self._end[:, None] * dim + c.reshape(-1)]
        low, high = np.minimum(row, col), np.maximum(row, col)
        self.band = int((high - low).max(initial=dim - 1))
        width = n * dim
        entries, signs, picks = [], [], []
        for p, free in ((self._start, free_start), (self._end, free_end)):
            r2, c2 = self._dof[p[:, None] * dim + a.reshape(-1)], self._dof[p[:, None] * dim + c.reshape(-1)]
            keep = free[:, None] & upper_half[None, :]
            entries.append((self.band + r2 - c2) * width + c2)
            picks.append(keep)
            signs.append(1.0)
        keep = (free_start & free_end)[:, None] & np.ones(dim * dim, bool)
        entries.append((self.band + low - high) * width + high)
        picks.append(keep)
        signs.append(-1.0)
        self._entries = np.concatenate([e[k] for e, k in zip(entries, picks)])
        self._picks, self._signs = picks, signs
        self._diagonal_entries = self.band * width + self._dof
        self._geometry = SpringGeometry(s)
        self._upper = np.zeros((self.band + 1, width))      # the last matrix assembled
        self._factor = None
        self._rhs = np.empty(width)

    def factor(self, x: np.ndarray, dt: float, springs: SpringState | None = None) -> None:
        """Assemble and factor the matrix at positions ``x`` [m] for a step of ``dt`` [s], with a
        run's ``springs`` (their rest lengths; a broken one adds nothing; default: as built)."""
        s, dim = self.surface, self.surface.dim
        geometry = self._geometry.measure(x)
        if self.km and self._start.size:
            unit = np.concatenate([u[:, present] for u, present in zip(geometry.unit, self._present)], axis=1).T
            inverse = np.concatenate([inv[present] for inv, present in zip(geometry.inv_length, self._present)])
            rest = self._rest if springs is None else self._gathered(springs.rest)
            transverse = np.maximum(0.0, 1.0 - rest * inverse)
            blocks = (dt * dt * self.km) * ((1 - transverse)[:, None, None] * unit[:, :, None] * unit[:, None, :]
                                             + transverse[:, None, None] * np.eye(dim))
            if springs is not None:
                blocks *= self._gathered(springs.intact)[:, None, None]
            flat = blocks.reshape(-1, dim * dim)
            values = np.concatenate([sign * flat[pick] for sign, pick in zip(self._signs, self._picks)])
        else:
            values = np.zeros(0)
        upper = np.bincount(self._entries, weights=values, minlength=self._upper.size).reshape(self._upper.shape)
        diagonal = np.repeat(s.mass.reshape(-1) + dt * self.c, dim)
        diagonal[np.repeat(self._held, dim)] = 1.0
        upper.reshape(-1)[self._diagonal_entries] += diagonal
        self._upper = upper
        self._factor = cholesky_banded(upper, lower=False, check_finite=False)

    def _gathered(self, per_family: list[np.ndarray]) -> np.ndarray:
        """One value a spring of the surface as built, in the matrix's order of springs."""
        return np.concatenate([np.zeros(0)] + [values[present] for values, present in zip(per_family, self._present)])

    def solve(self, r: np.ndarray, out: np.ndarray) -> np.ndarray:
        """``out = A^-1 r`` for vector fields (rows, cols, dim)."""
        s = self.surface
        rhs = self._rhs
        rhs[self._dof] = planes(r).T.reshape(-1)
        solution = cho_solve_banded((self._factor, False), rhs, check_finite=False)
        planes(out)[...] = solution[self._dof].reshape(s.rows * s.cols, s.dim).T
        return out
