"""Matrix-free linear algebra for the implicit step and the static solve.

Both need products of the force's Jacobian with a vector, never the Jacobian itself. We take
them as central finite differences of the resultant force along the vector,

    dF[dx, dv] = (F(x + h dx, v + h dv) - F(x - h dx, v - h dv)) / (2 h),

which works for every force term at once (springs, curvature, damping, wind) at the cost of
two force evaluations, with an error O(h^2) far below the solver tolerances: ``h`` is chosen
so that the largest displacement is 1e-6 of the grid spacing. Vectors are vector fields
(rows, cols, dim); held points (fixed, absent) are filtered out by a 0/1 mask, as in
Baraff & Witkin's "Large steps in cloth simulation" (1998).
"""

import numpy as np

from .grid import vector_field
from .model import Model

__all__ = ["ForceDerivative", "conjugate_gradient", "stiffness_per_point"]


def stiffness_per_point(model: Model) -> np.ndarray:
    """An estimate of each point's diagonal stiffness [N/m], (rows, cols): the sum of the
    spring constants at it, plus kc / r^2 for each angular spring it takes part in. The
    diagonal of the step's matrix, for Jacobi preconditioning and for Gershgorin bounds."""
    s = model.surface
    total = np.zeros(s.rows * s.cols)
    for term in model.terms:
        for family, k, rest in zip(s.families, getattr(term, "stiffness", ()), s.spring_rest_length):
            if term.name == "elasticity":
                total[family.start] += k
                total[family.end] += k
            elif term.name == "curvature":
                lever = 1.0 / rest[family.arm_prev] ** 2
                total[family.angle_prev] += k * lever
                total[family.angle_next] += k * lever
                total[family.angle_center] += 4 * k * lever
    return total.reshape(s.rows, s.cols)


class ForceDerivative:
    """``dF[dx, dv]`` at one (x, v, t) of a model, by central differences, into owned buffers."""

    def __init__(self, model: Model):
        s = model.surface
        self.model, self.spacing = model, float(np.min([r[m].min() for r, m in
                                                       zip(s.spring_rest_length, s.spring_present) if m.any()] or [1.0]))
        self._x, self._v, self._plus, self._minus = (vector_field(s.rows, s.cols, s.dim) for _ in range(4))

    def at(self, x, v, t):
        self.x, self.v, self.t = x, v, t
        return self

    def __call__(self, dx, dv, out):
        largest = max(float(np.abs(dx).max()), 1e-300)
        h = 1e-6 * self.spacing / largest
        m, x, v = self.model, self.x, self.v
        np.add(x, h * dx, out=self._x)
        np.add(v, h * dv, out=self._v)
        m.resultant(self._x, self._v, self._plus, self.t)
        np.subtract(x, h * dx, out=self._x)
        np.subtract(v, h * dv, out=self._v)
        m.resultant(self._x, self._v, self._minus, self.t)
        np.subtract(self._plus, self._minus, out=out)
        out /= 2 * h
        return out


def conjugate_gradient(apply, b, free, diagonal, *, tolerance=1e-6, max_iterations=300):
    """Solve ``A x = b`` for a symmetric ``A`` given as ``apply(p, out)``, on the free points,
    by conjugate gradients with a Jacobi (``diagonal``) preconditioner.

    free: 0/1 vector field; diagonal: positive vector field. Returns (x, iterations, converged).
    Stops early, with the last iterate, if ``A`` shows negative curvature along a search
    direction (a compressed spring can make it indefinite): the caller still gets a direction
    that reduces the residual.
    """
    x = np.zeros_like(b)
    r = b * free
    z = r / diagonal
    p = z.copy()
    q = np.zeros_like(b)
    rz = float(np.sum(r * z))
    target = tolerance**2 * float(np.sum(r * r))
    for iteration in range(1, max_iterations + 1):
        if float(np.sum(r * r)) <= target or rz == 0.0:
            return x, iteration - 1, True
        apply(p, q)
        q *= free
        curvature = float(np.sum(p * q))
        if curvature <= 0:
            return (x if iteration > 1 else z), iteration, False
        alpha = rz / curvature
        x += alpha * p
        r -= alpha * q
        np.divide(r, diagonal, out=z)
        rz, previous = float(np.sum(r * z)), rz
        p *= rz / previous
        p += z
    return x, max_iterations, False
