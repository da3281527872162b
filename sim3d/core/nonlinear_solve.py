"""Quasi-Newton minimisation (L-BFGS) with a factored first guess of the Hessian.

The implicit step's equations are the stationary point of an energy (for forces that store
energy, and damping): ``v1`` minimises ``1/2 |v1 - v0|_M^2 + U(x0 + dt v1) + dt/2 c |v1|^2``,
whose gradient is ``M (v1 - v0) - dt F``. L-BFGS needs only that gradient and the energy; its
curvature pairs correct, iteration by iteration, a first guess ``P`` of the Hessian that the
caller factors (:class:`~sim3d.core.hessian.SpringHessian`, refreshed as it sees fit): the
scheme of Liu, Bouaziz and Kavan, "Quasi-Newton methods for real-time simulation of
hyperelastic materials" (2017), with the springs' own Hessian for P. A
backtracking line search on the energy (Armijo) keeps every step downhill; without an energy
(wind, a hand) the gradient's norm is the merit.

Vectors are flat float arrays; the caller's functions fill them.
"""

from collections import deque

import numpy as np

__all__ = ["minimise"]

#: Armijo's sufficient decrease, and the line search's halvings at most.
ARMIJO, HALVINGS = 1e-4, 12


def minimise(gradient, energy, precondition, v: np.ndarray, converged, *, max_iterations: int = 100,
             memory: int = 8):
    """Minimise from ``v`` (changed in place) until ``converged(v, g, s)`` (s: the last step
    taken, None before the first); returns (iterations, converged).

    gradient(v, out): fills ``out`` with the gradient at v (zero on held entries);
    energy(v): the energy at v, or None if there is none (then the gradient's norm is the merit);
    precondition(r, out): fills ``out`` with ``P^-1 r`` for the first guess P of the Hessian;
    memory: curvature pairs kept.
    """
    g, trial, g_trial, d, q = (np.empty_like(v) for _ in range(5))
    pairs = deque(maxlen=memory)                  # (s, y, 1 / y.s)
    gradient(v, g)
    merit = energy(v)
    taken = None
    for iteration in range(max_iterations + 1):
        if converged(v, g, taken):
            return iteration, True
        if iteration == max_iterations:
            break
        _direction(g, pairs, precondition, q, d)
        slope = float(np.dot(g, d))
        if slope >= 0.0:                          # not downhill (an old pair misleads): start afresh
            pairs.clear()
            _direction(g, pairs, precondition, q, d)
            slope = float(np.dot(g, d))
        step, merit = _line_search(gradient, energy, v, g, d, slope, merit, trial, g_trial)
        np.subtract(trial, v, out=d)              # s = the step taken
        np.subtract(g_trial, g, out=q)            # y = the change of the gradient
        curvature = float(np.dot(d, q))
        if curvature > 1e-300:
            pairs.append((d.copy(), q.copy(), 1.0 / curvature))
        taken = d
        v[...] = trial
        g[...] = g_trial
    return max_iterations, False


def _direction(g, pairs, precondition, q, d):
    """``d = -H g`` by L-BFGS's two loops, H the inverse-Hessian estimate built on ``P^-1``."""
    q[...] = g
    alphas = []
    for s, y, rho in reversed(pairs):
        alpha = rho * float(np.dot(s, q))
        q -= alpha * y
        alphas.append(alpha)
    precondition(q, d)
    for (s, y, rho), alpha in zip(pairs, reversed(alphas)):
        beta = rho * float(np.dot(y, d))
        d += (alpha - beta) * s
    np.negative(d, out=d)


def _line_search(gradient, energy, v, g, d, slope, merit, trial, g_trial):
    """(step, merit at the point taken): the largest step in 1, 1/2, 1/4 ... along ``d`` that
    lowers the energy enough (Armijo) or, where the change is below the energy's round-off or
    there is no energy, lowers the gradient's norm. ``trial`` and ``g_trial`` get the point and
    its gradient (the gradient is evaluated only where the energy cannot decide)."""
    norm = float(np.dot(g, g))
    step = 1.0
    for _ in range(HALVINGS):
        np.multiply(d, step, out=trial)
        trial += v
        if merit is not None and step * -slope > 1e-12 * max(abs(merit), 1e-300):
            new = energy(trial)
            if new <= merit + ARMIJO * step * slope:
                gradient(trial, g_trial)
                return step, new
        else:
            gradient(trial, g_trial)
            if float(np.dot(g_trial, g_trial)) < norm:
                return step, energy(trial) if merit is not None else None
        step /= 2
    gradient(trial, g_trial)                      # the smallest step tried: progress, if little
    return step * 2, energy(trial) if merit is not None else None
