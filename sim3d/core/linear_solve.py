"""Conjugate gradients on the free points: the linear solve of the static solve.

It solves ``A x = b`` with ``A`` known only through its products with a vector (the
derivative of the force, :meth:`~sim3d.core.model.Dynamics.derivative`), never as a matrix.
(The implicit step factors a banded matrix instead: :mod:`sim3d.core.hessian`.)
Vectors are vector fields (rows, cols, dim); held points (fixed, absent) are filtered out by
a 0/1 mask, as in Baraff & Witkin's "Large steps in cloth simulation" (1998).
"""

import numpy as np

__all__ = ["conjugate_gradient"]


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
