"""The compiled step (backend ``"numba"``): the forces of :mod:`sim3d.core.forces`, compiled.

The numpy force terms are the reference a student reads; these kernels are what a class runs,
and tests hold the two equal (to 1e-12 over a run). Three passes over the grid, each parallel
over rows and each writing only its own rows, so that no two threads write the same memory,
no atomics are needed and a run is bitwise the same on any number of threads:

1. :func:`spring_geometry`: each spring's unit direction, tension ``km (l - L0)`` and the lever
   ``1 / l`` of an angle's arm, measured once (by the point it starts at);
2. :func:`angle_scales`: each angular spring's ``kc phi / sin(phi)`` and ``cos(phi)``, once
   (by its centre);
3. :func:`gather_forces`: each point sums gravity, its own springs, the angles it belongs to
   (as centre or as an end) and damping, in one fixed order.

Arrays are the planes of :mod:`sim3d.core.grid` (``x[d, k]``, point ``(i, j)`` at
``k = i * cols + j``). The per-spring buffers are ``(4, PAD + rows * cols + PAD)``, one row a
family of :data:`~sim3d.core.grid.SPRING_OFFSETS`, padded with zeros by two rows and two
points at each end, so that the gather reads ``k - 2 s ... k + s`` without a bounds test: a
spring or angle that does not exist has a zero tension or scale, and a direction that stays
zero. The inner loops have no branches, which lets the compiler vectorise them.
"""

import contextlib
import math
import os
import threading
from collections import namedtuple

import numpy as np

# Idle threads sleep between parallel loops instead of spinning: with every core busy (another
# program, a test run), spinning threads wait on a descheduled one at every loop and a step
# took 500 times as long (28 steps/s instead of 14,900 at 5 x 5). Set before numba starts its
# OpenMP threads; a user's own setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from .atomic import signals_held  # noqa: E402

# An interrupt that breaks into numba's import leaves the process to die of SIGINT at its exit,
# after its message: held back until the import is done (a few tenths of a second).
with signals_held():
    from numba import njit, prange
    from numba.core import event

from .forces.curvature import _TINY_SINE
from .grid import SPRING_OFFSETS
from .springs import _TINY_LENGTH

__all__ = ["SpringBuffers", "SpringScratch", "SurfaceTables", "advance", "angle_scales", "drift", "forces_then_step",
           "gas_pressure", "gather_forces", "gather_forces_then_step", "kick", "kick_drift", "listed_angles",
           "listed_springs", "spring_geometry", "surface_forces"]

_OFFSETS = np.array(SPRING_OFFSETS, dtype=np.int64)

#: Taylor coefficients of ``asin(s) / s`` in powers of s^2, (2n)! / (4^n (n!)^2 (2n + 1)).
_ASIN_SERIES = np.array([math.comb(2 * n, n) / 4**n / (2 * n + 1) for n in range(14)])
#: Below this sine (and with cos > 0, a bend under 14 degrees) the series gives phi / sin(phi)
#: to round-off (its first dropped term is 7e-20), a tenth of the cost of atan2.
_SERIES_LIMIT = 0.25


class _SignalsHeldWhileCompiling(event.Listener):
    """numba sets itself up, compiles and loads its cache through LLVM, whose callbacks into
    Python swallow an exception: an interrupt that landed in one (at a run's first step, or in
    the 17 s of a machine's first compile) was lost, and the run went on, or the process died
    of it after its message. So SIGINT and SIGTERM are held while numba holds its compiler
    lock (from the outermost acquire to its release), then acted on. Signals are the main
    thread's business: another thread's compiles are not counted."""

    def __init__(self):
        self._depth, self._held = 0, contextlib.ExitStack()

    def on_start(self, event):
        if threading.current_thread() is threading.main_thread():
            if self._depth == 0:
                self._held.enter_context(signals_held())
            self._depth += 1

    def on_end(self, event):
        if threading.current_thread() is threading.main_thread():
            self._depth -= 1
            if self._depth == 0:
                self._held.close()


event.register("numba:compiler_lock", _SignalsHeldWhileCompiling())


#: What the kernels read of a model (or of a run whose springs yield or break): per family of
#: :data:`~sim3d.core.grid.SPRING_OFFSETS`, flat (4, rows * cols) arrays spring_k (km where a
#: spring starts, else 0), rest, min_length and angle_k (kc where an angle is centred, else 0);
#: weight (dim, rows * cols) [N]; damping [kg/s]; uses_angles: whether there are angular springs.
SurfaceTables = namedtuple("SurfaceTables", "weight damping spring_k rest min_length angle_k uses_angles")
#: A run's scratch for the kernels, (4, pad + n + pad) each, zero where no spring is: unit
#: (3, 4, ...), tension [N], lever [1/m] by spring start; scale [N m], cosine by angle centre.
SpringScratch = namedtuple("SpringScratch", "unit tension lever scale cosine")


class SpringBuffers:
    """One run's :class:`SpringScratch` (``scratch``) and its padding ``pad``, and ``zeros``:
    the third coordinate of a 2D surface."""

    def __init__(self, rows: int, cols: int):
        self.pad = 2 * cols + 2
        size = rows * cols + 2 * self.pad
        self.zeros = np.zeros(rows * cols)
        self.scratch = SpringScratch(np.zeros((3, 4, size)), *(np.zeros((4, size)) for _ in range(4)))


@njit(cache=True)
def _springs_along(x0, y0, z0, x1, y1, z1, spring_k, rest, min_length, ux, uy, uz, tension, lever):
    """Springs from points (x0, y0, z0) to (x1, y1, z1), 1-D slices alike: unit directions
    (zero at length 0), tensions ``spring_k (l - rest)`` [N], levers ``1 / max(l, min_length)``.
    Each loop writes one array, so that the compiler vectorises it (with more, it gives up
    proving that they do not overlap)."""
    length = lever
    for j in range(x0.size):
        d0, d1, d2 = x1[j] - x0[j], y1[j] - y0[j], z1[j] - z0[j]
        length[j] = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    for j in range(x0.size):
        ux[j] = (x1[j] - x0[j]) / max(length[j], _TINY_LENGTH)
    for j in range(x0.size):
        uy[j] = (y1[j] - y0[j]) / max(length[j], _TINY_LENGTH)
    for j in range(x0.size):
        uz[j] = (z1[j] - z0[j]) / max(length[j], _TINY_LENGTH)
    for j in range(x0.size):
        tension[j] = spring_k[j] * (length[j] - rest[j])
    for j in range(x0.size):
        lever[j] = 1.0 / max(length[j], min_length[j])


@njit(cache=True, parallel=True)
def spring_geometry(x, z, rows, cols, pad, spring_k, rest, min_length, unit, tension, lever):
    """Measure the spring from each point ``k`` to ``k + shift`` that lies in the grid, into the
    buffers at ``pad + k``; positions ``x`` (dim, rows * cols) [m], and ``z``: the third
    coordinate (``x[2]``, or zeros in 2D)."""
    for i in prange(rows):
        for f in range(4):
            di, dj = _OFFSETS[f, 0], _OFFSETS[f, 1]
            if i + di >= rows:
                continue
            a = i * cols + max(0, -dj)                  # the first and last + 1 spring of the row
            b = i * cols + min(cols, cols - dj)
            c = a + di * cols + dj                      # where they end
            e = b + di * cols + dj
            _springs_along(x[0, a:b], x[1, a:b], z[a:b], x[0, c:e], x[1, c:e], z[c:e],
                           spring_k[f, a:b], rest[f, a:b], min_length[f, a:b],
                           unit[0, f, pad + a:pad + b], unit[1, f, pad + a:pad + b], unit[2, f, pad + a:pad + b],
                           tension[f, pad + a:pad + b], lever[f, pad + a:pad + b])


@njit(cache=True)
def _angles_along(angle_k, a0, a1, a2, b0, b1, b2, scale, cosine):
    """Angles between arms ``a`` (in) and ``b`` (out), unit vectors in 1-D slices alike:
    ``angle_k phi / sin(phi)`` [N m] into ``scale`` and ``cos(phi)`` into ``cosine``.

    The first loops have no branch, so they vectorise: they take ``phi / sin(phi) = asin(s) / s``
    from its series, exact to round-off for a bend under 14 degrees (``cos > 0``, ``sin < 0.25``);
    the last recomputes the few larger bends with atan2, as the reference does for all."""
    n = scale.size
    sin2 = scale
    for j in range(n):
        cosine[j] = a0[j] * b0[j] + a1[j] * b1[j] + a2[j] * b2[j]
    for j in range(n):
        sin2[j] = sin2_of(a0[j], a1[j], a2[j], b0[j], b1[j], b2[j], cosine[j])
    for j in range(n):
        total = 0.0
        for m in range(_ASIN_SERIES.size - 1, -1, -1):
            total = total * sin2[j] + _ASIN_SERIES[m]
        scale[j] = total * angle_k[j] if sin2[j] < _SERIES_LIMIT**2 else math.inf     # inf: past the series
    for j in range(n):
        if scale[j] == math.inf or (cosine[j] <= 0.0 and angle_k[j] != 0.0):
            sin = math.sqrt(sin2_of(a0[j], a1[j], a2[j], b0[j], b1[j], b2[j], cosine[j]))
            scale[j] = math.atan2(sin, cosine[j]) / max(sin, _TINY_SINE) * angle_k[j]


@njit(cache=True, inline="always")
def sin2_of(a0, a1, a2, b0, b1, b2, cos):
    """``|b - (a.b) a|^2``: the squared sine of the angle between unit vectors a and b."""
    s0, s1, s2 = b0 - a0 * cos, b1 - a1 * cos, b2 - a2 * cos
    return s0 * s0 + s1 * s1 + s2 * s2


@njit(cache=True, parallel=True)
def angle_scales(rows, cols, pad, angle_k, unit, scale, cosine):
    """For the angular spring centred at each point ``k`` (arms ``k - shift -> k -> k + shift``):
    ``angle_k phi / sin(phi)`` [N m] and ``cos(phi)``, from the arms' unit directions."""
    for i in prange(rows):
        for f in range(4):
            di, dj = _OFFSETS[f, 0], _OFFSETS[f, 1]
            if i - di < 0 or i + di >= rows:
                continue
            shift = di * cols + dj
            a = i * cols + abs(dj)                      # the first and last + 1 centre of the row
            b = i * cols + cols - abs(dj)
            p, q = pad + a, pad + b
            _angles_along(angle_k[f, a:b], unit[0, f, p - shift:q - shift], unit[1, f, p - shift:q - shift],
                          unit[2, f, p - shift:q - shift], unit[0, f, p:q], unit[1, f, p:q], unit[2, f, p:q],
                          scale[f, p:q], cosine[f, p:q])


@njit(cache=True)
def _forces_along(out, t_0, t_in, u_in2, u_in, u_0, u_out, le_0, le_in, sc_0, co_0, sc_out, co_out, sc_in, co_in):
    """Add one coordinate of one family's forces to a row of points ``out``, all 1-D slices
    alike: ``_0`` at the point, ``_in`` one shift before (``_in2`` two), ``_out`` one after.
    One loop a force, each vectorised."""
    for j in range(out.size):       # Hooke: the spring from this point, minus the one into it
        out[j] += t_0[j] * u_0[j] - t_in[j] * u_in[j]
    for j in range(out.size):       # the angle centred here: pull_a - pull_b, arms u_in and u_0
        out[j] += sc_0[j] * ((u_0[j] - u_in[j] * co_0[j]) * le_in[j] - (u_in[j] - u_0[j] * co_0[j]) * le_0[j])
    for j in range(out.size):       # the angle centred one shift on, whose first end this is: -pull_a
        out[j] -= sc_out[j] * le_0[j] * (u_out[j] - u_0[j] * co_out[j])
    for j in range(out.size):       # the angle centred one shift back, whose last end this is: +pull_b
        out[j] += sc_in[j] * le_in[j] * (u_in2[j] - u_in[j] * co_in[j])


@njit(cache=True, inline="always")
def _gather_row(F, v, i, d, cols, pad, weight, damping, scratch):
    """Coordinate ``d`` of row ``i``'s resultants [N] into ``F`` (dim, rows * cols): each
    point's weight ``weight`` [N] (same shape), minus ``damping`` [kg/s] times its velocity ``v``
    [m/s], plus its springs (the ones from it and into it) and the angles it is the centre,
    first end or last end of."""
    unit, tension, lever, scale, cosine = scratch
    a, b = i * cols, (i + 1) * cols
    out = F[d, a:b]
    out[:] = weight[d, a:b]
    if damping != 0.0:                  # (without damping, v is not read: an infinite v stays out)
        for k in range(a, b):
            F[d, k] -= damping * v[d, k]
    for f in range(4):
        s = _OFFSETS[f, 0] * cols + _OFFSETS[f, 1]
        p, q = pad + a, pad + b
        u, t, le, sc, co = unit[d, f], tension[f], lever[f], scale[f], cosine[f]
        _forces_along(out, t[p:q], t[p - s:q - s], u[p - 2 * s:q - 2 * s], u[p - s:q - s], u[p:q],
                      u[p + s:q + s], le[p:q], le[p - s:q - s], sc[p:q], co[p:q], sc[p + s:q + s],
                      co[p + s:q + s], sc[p - s:q - s], co[p - s:q - s])


@njit(cache=True, inline="always")
def advance(x, v, a, dt):
    """The paper's update (section 5) of one coordinate, the one place the compiled backend
    writes it: ``v1 = v0 + a dt``, then ``x1 = x0 + v1 dt`` with the new velocity; returns
    (x1, v1). :meth:`sim3d.core.updates.NumpyUpdates.kick_drift` is its numpy twin."""
    v = v + a * dt
    return x + v * dt, v


@njit(cache=True, parallel=True)
def gather_forces(F, v, rows, cols, pad, weight, damping, scratch):
    """Every point's resultant [N] into ``F`` (see :func:`_gather_row`), in parallel over rows."""
    for i in prange(rows):
        for d in range(F.shape[0]):
            _gather_row(F, v, i, d, cols, pad, weight, damping, scratch)


@njit(cache=True, parallel=True)
def gather_forces_then_step(F, x, v, rows, cols, pad, weight, damping, scratch, inverse_mass, dt, added, book,
                            hand_point, hand_force):
    """:func:`gather_forces`, plus ``added`` [N] (the sum of the terms with code of their own,
    shaped as F; or (dim, 0): none), plus the hand's ``hand_force`` [N] (dim,) at the flat point
    ``hand_point`` (-1: none), then the paper's step from them (:func:`advance`, ``a = F / m``
    with ``inverse_mass`` [1/kg] shaped as F): the positions ``x`` are no longer read once the
    springs are measured, so each row is stepped as soon as its forces are summed. With ``book``,
    returns the damping's power summed over the step's two ends, ``sum v0 . (v0 + v1)``
    [m^2/s^2] (its work is ``-damping dt / 2`` times it), summed row by row whatever the threads;
    else 0."""
    powers = np.zeros(rows)
    for i in prange(rows):
        a, b = i * cols, (i + 1) * cols
        power = 0.0
        for d in range(F.shape[0]):
            _gather_row(F, v, i, d, cols, pad, weight, damping, scratch)
            if added.shape[1]:
                for k in range(a, b):
                    F[d, k] += added[d, k]
            if a <= hand_point < b:
                F[d, hand_point] += hand_force[d]
            for k in range(a, b):
                done = _step_point(F, x, v, inverse_mass, dt, d, k)
                if book:
                    power += done
        powers[i] = power
    return powers.sum()


@njit(cache=True, inline="always")
def _step_point(F, x, v, inverse_mass, dt, d, k):
    """:func:`advance` of coordinate ``d`` of point ``k`` by its force; returns ``v0 (v0 + v1)``
    there, the damping's power over the step's two ends (in units of ``-damping / 2``)."""
    v0 = v[d, k]
    x[d, k], v[d, k] = advance(x[d, k], v0, F[d, k] * inverse_mass[d, k], dt)
    return v0 * (v0 + v[d, k])


@njit(cache=True)
def _measure(x, z, rows, cols, pad, tables, scratch):
    """The first two passes: every spring (:func:`spring_geometry`), then every angle
    (:func:`angle_scales`) if the surface has angular springs."""
    weight, damping, spring_k, rest, min_length, angle_k, uses_angles = tables
    unit, tension, lever, scale, cosine = scratch
    spring_geometry(x, z, rows, cols, pad, spring_k, rest, min_length, unit, tension, lever)
    if uses_angles:
        angle_scales(rows, cols, pad, angle_k, unit, scale, cosine)


@njit(cache=True)
def surface_forces(F, x, z, v, rows, cols, pad, tables, scratch):
    """The resultant of the grid's forces [N] into ``F``: the three passes in one call from
    Python. ``tables``: :class:`SurfaceTables`; ``scratch``: :class:`SpringScratch`; ``z``: the
    third coordinate (``x[2]``, or zeros in 2D)."""
    _measure(x, z, rows, cols, pad, tables, scratch)
    gather_forces(F, v, rows, cols, pad, tables[0], tables[1], scratch)


@njit(cache=True)
def forces_then_step(F, x, z, v, rows, cols, pad, tables, scratch, inverse_mass, dt, added, book, hand):
    """:func:`surface_forces` plus ``added``, then the paper's step from them in the same pass
    (:func:`gather_forces_then_step`): the whole of :func:`sim3d.core.step.step` up to the clock.
    ``hand``: the live window's hand, ``(point, stiffness [N/m], damping [kg/s], target [m]...)``
    with the flat point -1 if it holds none, whose spring ``k (target - x) - c v`` pulls the
    point (:class:`~sim3d.core.control.Pull`). Returns the damping's power (see
    :func:`gather_forces_then_step`) and the hand's work over the step, ``dt F . (v0 + v1) / 2`` [J]."""
    point, force, v0 = _hand_pull(x, v, hand)
    _measure(x, z, rows, cols, pad, tables, scratch)
    power = gather_forces_then_step(F, x, v, rows, cols, pad, tables[0], tables[1], scratch, inverse_mass, dt,
                                    added, book, point, force)
    return power, _hand_work(v, point, force, v0, dt)


@njit(cache=True, parallel=True)
def _step_from(F, x, v, inverse_mass, dt, added, book, point, force):
    """:func:`gather_forces_then_step`'s step, from forces ``F`` summed already (the power
    summed point by point, whatever the threads)."""
    powers = np.zeros(F.shape[1])
    for k in prange(F.shape[1]):
        power = 0.0
        for d in range(F.shape[0]):
            if added.shape[1]:
                F[d, k] += added[d, k]
            if k == point:
                F[d, k] += force[d]
            done = _step_point(F, x, v, inverse_mass, dt, d, k)
            if book:
                power += done
        powers[k] = power
    return powers.sum()


@njit(cache=True)
def step_from_forces(F, x, v, inverse_mass, dt, added, book, hand):
    """The paper's step from the compiled forces ``F`` summed already (a closed surface's, whose
    listed springs are not summed row by row), as :func:`forces_then_step` takes it from the
    grid's: plus ``added`` and the ``hand``'s pull; returns the same two numbers."""
    point, force, v0 = _hand_pull(x, v, hand)
    power = _step_from(F, x, v, inverse_mass, dt, added, book, point, force)
    return power, _hand_work(v, point, force, v0, dt)


@njit(cache=True)
def _hand_pull(x, v, hand):
    """The hand's flat point (-1: none), its pull [N] and its velocity at the step's start."""
    dim, point = x.shape[0], int(hand[0])
    force, v0 = np.zeros(dim), np.zeros(dim)
    if point >= 0:
        for d in range(dim):
            force[d] = hand[1] * (hand[3 + d] - x[d, point]) - hand[2] * v[d, point]
            v0[d] = v[d, point]
    return point, force, v0


@njit(cache=True)
def _hand_work(v, point, force, v0, dt):
    """The hand's work over the step [J], ``dt F . (v0 + v1) / 2`` (0 if it holds none)."""
    work = 0.0
    if point >= 0:
        for d in range(force.size):
            work += 0.5 * dt * force[d] * (v0[d] + v[d, point])
    return work


@njit(cache=True)
def surface_energy(x, z, rows, cols, pad, tables, scratch):
    """The grid's elastic and curvature energy [J], ``sum spring_k / 2 (l - rest)^2`` over its
    springs and ``sum angle_k / 2 phi^2`` over its angles (``phi`` the bend between an angle's
    arms), from the force pass's own measures (:func:`_measure`: the tension ``spring_k (l -
    rest)``, and ``angle_k phi / sin(phi)``); positions as :func:`surface_forces` takes them. The
    same sums as :class:`~sim3d.core.forces.Elasticity` and :class:`~sim3d.core.forces.Curvature`."""
    _measure(x, z, rows, cols, pad, tables, scratch)
    return _energy_sums(rows, cols, pad, tables.spring_k, tables.angle_k, scratch)


@njit(cache=True, parallel=True)
def _energy_sums(rows, cols, pad, spring_k, angle_k, scratch):
    """:func:`surface_energy`'s sums, row by row, from the measures in ``scratch``."""
    unit, tension, lever, scale, cosine = scratch
    sums = np.zeros((rows, 2))              # each row's (elastic, curvature): summed after
    for i in prange(rows):
        elastic, curvature = 0.0, 0.0
        for f in range(4):
            di, dj = _OFFSETS[f, 0], _OFFSETS[f, 1]
            shift = di * cols + dj
            if i + di < rows:               # the springs from the row: t^2 / (2 k) = k (l - rest)^2 / 2
                for k in range(i * cols + max(0, -dj), i * cols + min(cols, cols - dj)):
                    if spring_k[f, k] != 0.0:
                        t = tension[f, pad + k]
                        elastic += 0.5 * t * t / spring_k[f, k]
            if i - di >= 0 and i + di < rows:   # the angles centred on it: phi = scale sin(phi) / k
                for k in range(i * cols + abs(dj), i * cols + cols - abs(dj)):
                    if angle_k[f, k] != 0.0:
                        p = pad + k
                        sin = math.sqrt(sin2_of(unit[0, f, p - shift], unit[1, f, p - shift], unit[2, f, p - shift],
                                                unit[0, f, p], unit[1, f, p], unit[2, f, p], cosine[f, p]))
                        if sin == 0.0 and cosine[f, p] == 0.0:     # an arm of no length: no bend
                            continue
                        if cosine[f, p] <= 0.0:     # (atan2's branch divided by this: see _angles_along)
                            sin = max(sin, _TINY_SINE)
                        phi = scale[f, p] * sin / angle_k[f, k]
                        curvature += 0.5 * angle_k[f, k] * phi * phi
        sums[i, 0], sums[i, 1] = elastic, curvature
    return sums[:, 0].sum(), sums[:, 1].sum()


@njit(cache=True)
def listed_springs(F, x, start, end, spring_k, rest):
    """Add the Hooke forces of springs listed one by one (a closed surface's, whose points
    repeat: one thread) into ``F`` (3, n); positions ``x`` (3, n) [m]."""
    for s in range(start.size):
        a, b = start[s], end[s]
        d0, d1, d2 = x[0, b] - x[0, a], x[1, b] - x[1, a], x[2, b] - x[2, a]
        length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        pull = spring_k[s] * (length - rest[s]) / max(length, _TINY_LENGTH)
        F[0, a] += pull * d0
        F[1, a] += pull * d1
        F[2, a] += pull * d2
        F[0, b] -= pull * d0
        F[1, b] -= pull * d1
        F[2, b] -= pull * d2


@njit(cache=True)
def listed_angles(F, x, before, centre, after, angle_k, rest_bend, min_prev, min_next):
    """Add the forces of angular springs listed one by one, at rest at the bend ``rest_bend``
    [rad] (``E = k/2 (phi - phi0)^2``, :class:`~sim3d.core.forces.Curvature`), into ``F`` (3, n);
    ``min_prev``, ``min_next``: the shortest each arm's lever counts [m]."""
    for m in range(centre.size):
        if angle_k[m] == 0.0:
            continue
        p, c, n = before[m], centre[m], after[m]
        a0, a1, a2 = x[0, c] - x[0, p], x[1, c] - x[1, p], x[2, c] - x[2, p]
        b0, b1, b2 = x[0, n] - x[0, c], x[1, n] - x[1, c], x[2, n] - x[2, c]
        la = max(math.sqrt(a0 * a0 + a1 * a1 + a2 * a2), 1e-300)
        lb = max(math.sqrt(b0 * b0 + b1 * b1 + b2 * b2), 1e-300)
        a0, a1, a2, b0, b1, b2 = a0 / la, a1 / la, a2 / la, b0 / lb, b1 / lb, b2 / lb
        cos = a0 * b0 + a1 * b1 + a2 * b2
        p0, p1, p2 = b0 - cos * a0, b1 - cos * a1, b2 - cos * a2           # pull_a
        q0, q1, q2 = a0 - cos * b0, a1 - cos * b1, a2 - cos * b2           # pull_b
        sin = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        scale = angle_k[m] * (math.atan2(sin, cos) - rest_bend[m]) / max(sin, _TINY_SINE)
        sa, sb = scale / max(la, min_prev[m]), scale / max(lb, min_next[m])
        F[0, p] -= sa * p0
        F[1, p] -= sa * p1
        F[2, p] -= sa * p2
        F[0, n] += sb * q0
        F[1, n] += sb * q1
        F[2, n] += sb * q2
        F[0, c] += sa * p0 - sb * q0
        F[1, c] += sa * p1 - sb * q1
        F[2, c] += sa * p2 - sb * q2


@njit(cache=True, inline="always")
def _quadrilateral(x, cells, q):
    """Quadrilateral q's centroid m and ``S = sum x_k x x_k+1``, as (m0, m1, m2, s0, s1, s2)."""
    m0 = m1 = m2 = s0 = s1 = s2 = 0.0
    for k in range(4):
        a, b = cells[q, k], cells[q, (k + 1) % 4]
        m0 += 0.25 * x[0, a]
        m1 += 0.25 * x[1, a]
        m2 += 0.25 * x[2, a]
        s0 += x[1, a] * x[2, b] - x[2, a] * x[1, b]
        s1 += x[2, a] * x[0, b] - x[0, a] * x[2, b]
        s2 += x[0, a] * x[1, b] - x[1, a] * x[0, b]
    return m0, m1, m2, s0, s1, s2


@njit(cache=True)
def gas_pressure(F, x, cells, p0v0, least):
    """Add the push of a box's gas (:class:`~sim3d.pressure.Pressure`) into ``F``
    (3, n): the volume the quadrilaterals ``cells`` (q, 4) enclose, each cut into four
    triangles about its centroid, then ``P dV/dx`` with ``P = p0 V0 / max(V, least)``."""
    volume = 0.0
    for q in range(cells.shape[0]):
        m0, m1, m2, s0, s1, s2 = _quadrilateral(x, cells, q)
        volume += (m0 * s0 + m1 * s1 + m2 * s2) / 6.0
    pressure = p0v0 / max(volume, least) / 6.0
    for q in range(cells.shape[0]):            # the volume first, then its gradient: the same sums again
        m0, m1, m2, s0, s1, s2 = _quadrilateral(x, cells, q)
        for k in range(4):      # dV/dx_k = (m x x_k-1 + x_k+1 x m + S / 4) / 6
            p, n, c = cells[q, (k + 3) % 4], cells[q, (k + 1) % 4], cells[q, k]
            F[0, c] += pressure * (m1 * x[2, p] - m2 * x[1, p] + x[1, n] * m2 - x[2, n] * m1 + 0.25 * s0)
            F[1, c] += pressure * (m2 * x[0, p] - m0 * x[2, p] + x[2, n] * m0 - x[0, n] * m2 + 0.25 * s1)
            F[2, c] += pressure * (m0 * x[1, p] - m1 * x[0, p] + x[0, n] * m1 - x[1, n] * m0 + 0.25 * s2)


@njit(cache=True, parallel=True)
def kick_drift(x, v, a, dt):
    """Semi-implicit Euler, flat arrays: :func:`advance` on every coordinate."""
    for k in prange(x.size):
        x[k], v[k] = advance(x[k], v[k], a[k], dt)


@njit(cache=True, parallel=True)
def kick(v, a, h):
    """``v += a h``, flat arrays (a velocity kick of h [s])."""
    for k in prange(v.size):
        v[k] += a[k] * h


@njit(cache=True, parallel=True)
def drift(x, v, h):
    """``x += v h``, flat arrays (a drift of h [s])."""
    for k in prange(x.size):
        x[k] += v[k] * h
