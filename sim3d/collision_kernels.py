"""Compiled kernels of self-collision (:mod:`sim3d.self_collision`): which points come
near which triangles of the surface over a step, and the contact response between them.

Points and triangles are (n, 3) and (m, 3) arrays: positions ``x0`` at the step's start and
``x1`` at its end, each point moving on the straight line between them (as the triangles'
corners do).

1. :func:`candidates`: a spatial hash. Each triangle goes into the cells its box over the step
   (grown by a margin) meets, cells as large as such a box on average, so a triangle is in
   about 8; each point looks in the cells its own path's box meets. A pair is kept once, in
   the cell that holds the low corner of the two boxes' overlap. It is made for many steps
   at once: :func:`pair_distances` and :func:`movement` say which of its pairs a step must
   look at.
2. :func:`classify`: for each candidate pair, whether the point's path crossed the triangle
   (the first root in [0, 1] of the cubic ``(p - a) . ((b - a) x (c - a))`` of the time, at
   which the point is in the triangle), or else whether it ends nearer than the thickness; and
   for either, the barycentric coordinates of the contact and the normal the point must be
   left along. Pairs that cannot have touched (the end distance exceeds what the point and
   the triangle's corners moved) cost one closest-point test.
3. :func:`respond`: Gauss-Seidel over the contacts: each pushes the point and the triangle's
   corners apart along its normal towards the thickness, removes their approaching relative
   speed (inelastic, by impulses weighted by inverse mass: momentum kept, kinetic energy only
   lost) and takes friction off the sliding speed, at most ``mu`` times the normal impulse.
"""

import math

import numpy as np

from .core.kernels import njit, prange  # importing kernels sets numba up, with signals held

__all__ = ["candidates", "classify", "compact", "movement", "pair_distances", "respond", "triangle_boxes"]

#: Kinds of contact :func:`classify` finds.
NONE, NEAR, CROSSED = 0, 1, 2
#: Barycentric slack of "the point is in the triangle" at a crossing, relative: a path through
#: an edge counts for both triangles of it (a crossing is never missed between them).
_INSIDE_SLACK = 1e-9


@njit(cache=True)
def triangle_boxes(x0, x1, triangles, margin, low, high):
    """The box of each triangle over the step, grown by ``margin``, into low, high (m, 3)."""
    for t in range(triangles.shape[0]):
        for d in range(3):
            lo, hi = np.inf, -np.inf
            for corner in range(3):
                k = triangles[t, corner]
                lo = min(lo, x0[k, d], x1[k, d])
                hi = max(hi, x0[k, d], x1[k, d])
            low[t, d] = lo - margin
            high[t, d] = hi + margin


@njit(cache=True)
def _bucket(i, j, k, mask):
    return ((i * 73856093) ^ (j * 19349663) ^ (k * 83492791)) & mask


@njit(cache=True)
def _cells_of(low, high, t, cell):
    """The range of cells (i0, i1, j0, j1, k0, k1) that triangle t's box meets."""
    return (int(math.floor(low[t, 0] / cell)), int(math.floor(high[t, 0] / cell)),
            int(math.floor(low[t, 1] / cell)), int(math.floor(high[t, 1] / cell)),
            int(math.floor(low[t, 2] / cell)), int(math.floor(high[t, 2] / cell)))


@njit(cache=True)
def _hash_triangles(low, high, cell, mask):
    """Bucket starts (mask + 2,) and the triangle of each entry, bucket by bucket, in the order of
    the triangles. A triangle is in a bucket as often as it has cells there (a rare hash
    collision), one entry after the other: :func:`candidates` passes over the repeats."""
    m = low.shape[0]
    count = np.zeros(mask + 2, np.int64)
    for t in range(m):
        i0, i1, j0, j1, k0, k1 = _cells_of(low, high, t, cell)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    count[_bucket(i, j, k, mask) + 1] += 1
    for b in range(mask + 1):
        count[b + 1] += count[b]
    entries = np.empty(count[mask + 1], np.int64)
    filled = count[:-1].copy()
    for t in range(m):
        i0, i1, j0, j1, k0, k1 = _cells_of(low, high, t, cell)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    b = _bucket(i, j, k, mask)
                    entries[filled[b]] = t
                    filled[b] += 1
    return count, entries


@njit(cache=True)
def candidates(x0, x1, triangles, points, margin, low, high):
    """(k, 2) pairs (point, triangle) of ``points`` and the triangles whose boxes over the step,
    grown by ``margin``, meet the point's path's box; low, high: scratch (m, 3)."""
    triangle_boxes(x0, x1, triangles, margin, low, high)
    m = triangles.shape[0]
    cell = 0.0                                  # the boxes' mean extent: a box in about 8 cells
    for t in range(m):
        for d in range(3):
            cell += (high[t, d] - low[t, d]) / (3 * m)
    cell = max(cell, 1e-300)
    size = 1
    while size < 2 * m:                         # a table that stays in the cache
        size *= 2
    mask = size - 1
    start, entries = _hash_triangles(low, high, cell, mask)
    out = np.empty((8 * points.size + 64, 2), np.int64)
    found = 0
    for q in range(points.size):
        p = points[q]
        plo0, plo1, plo2 = min(x0[p, 0], x1[p, 0]), min(x0[p, 1], x1[p, 1]), min(x0[p, 2], x1[p, 2])
        phi0, phi1, phi2 = max(x0[p, 0], x1[p, 0]), max(x0[p, 1], x1[p, 1]), max(x0[p, 2], x1[p, 2])
        i0, i1 = int(math.floor(plo0 / cell)), int(math.floor(phi0 / cell))
        j0, j1 = int(math.floor(plo1 / cell)), int(math.floor(phi1 / cell))
        k0, k1 = int(math.floor(plo2 / cell)), int(math.floor(phi2 / cell))
        several = i1 > i0 or j1 > j0 or k1 > k0
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    b = _bucket(i, j, k, mask)
                    for e in range(start[b], start[b + 1]):
                        t = entries[e]
                        if e > start[b] and entries[e - 1] == t:
                            continue            # two of its cells in one bucket: met once
                        if (low[t, 0] > phi0 or high[t, 0] < plo0 or low[t, 1] > phi1 or high[t, 1] < plo1
                                or low[t, 2] > phi2 or high[t, 2] < plo2):
                            continue
                        if triangles[t, 0] == p or triangles[t, 1] == p or triangles[t, 2] == p:
                            continue
                        # met in several of the point's cells: kept in the one holding the low
                        # corner of the two boxes' overlap
                        if several and (int(math.floor(max(plo0, low[t, 0]) / cell)) != i
                                        or int(math.floor(max(plo1, low[t, 1]) / cell)) != j
                                        or int(math.floor(max(plo2, low[t, 2]) / cell)) != k):
                            continue
                        if found == out.shape[0]:
                            grown = np.empty((2 * out.shape[0], 2), np.int64)
                            grown[:found] = out[:found]
                            out = grown
                        out[found, 0] = p
                        out[found, 1] = t
                        found += 1
    return out[:found]


@njit(cache=True)
def _closest_on_triangle(p0, p1, p2, a0, a1, a2, b0, b1, b2, c0, c1, c2):
    """Barycentric coordinates (u, v, w) of the point of triangle abc nearest to p (Ericson,
    Real-Time Collision Detection, 5.1.5)."""
    ab0, ab1, ab2 = b0 - a0, b1 - a1, b2 - a2
    ac0, ac1, ac2 = c0 - a0, c1 - a1, c2 - a2
    ap0, ap1, ap2 = p0 - a0, p1 - a1, p2 - a2
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:
        return 1.0, 0.0, 0.0
    bp0, bp1, bp2 = p0 - b0, p1 - b1, p2 - b2
    d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
    d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
    if d3 >= 0.0 and d4 <= d3:
        return 0.0, 1.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return 1.0 - v, v, 0.0
    cp0, cp1, cp2 = p0 - c0, p1 - c1, p2 - c2
    d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
    d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
    if d6 >= 0.0 and d5 <= d6:
        return 0.0, 0.0, 1.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return 1.0 - w, 0.0, w
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return 0.0, 1.0 - w, w
    denominator = 1.0 / (va + vb + vc)
    v, w = vb * denominator, vc * denominator
    return 1.0 - v - w, v, w


@njit(cache=True)
def _at(x0, x1, k, tau):
    return (x0[k, 0] + tau * (x1[k, 0] - x0[k, 0]), x0[k, 1] + tau * (x1[k, 1] - x0[k, 1]),
            x0[k, 2] + tau * (x1[k, 2] - x0[k, 2]))


@njit(cache=True)
def _cubic(c3, c2, c1, c0, tau):
    return ((c3 * tau + c2) * tau + c1) * tau + c0


@njit(cache=True)
def _distance_at(x0, x1, p, a, b, c, tau):
    """(distance, u, v, w): how far point p is from triangle abc at time tau of the step."""
    p0, p1, p2 = _at(x0, x1, p, tau)
    a0, a1, a2 = _at(x0, x1, a, tau)
    b0, b1, b2 = _at(x0, x1, b, tau)
    c0, c1, c2 = _at(x0, x1, c, tau)
    u, v, w = _closest_on_triangle(p0, p1, p2, a0, a1, a2, b0, b1, b2, c0, c1, c2)
    e0, e1, e2 = p0 - (u * a0 + v * b0 + w * c0), p1 - (u * a1 + v * b1 + w * c1), p2 - (u * a2 + v * b2 + w * c2)
    return math.sqrt(e0 * e0 + e1 * e1 + e2 * e2), u, v, w


@njit(cache=True)
def _first_crossing(x0, x1, p, a, b, c, size):
    """The first time tau in [0, 1] at which point p is in triangle abc (both moving on straight
    lines), or -1: the roots of the coplanarity cubic, each checked for the point being in
    the triangle then (within a relative slack of ``size``, the triangle's size)."""
    # f(tau) = P . (E1 x E2), P = p - a, E1 = b - a, E2 = c - a, each linear in tau
    P0 = (x0[p, 0] - x0[a, 0], x0[p, 1] - x0[a, 1], x0[p, 2] - x0[a, 2])
    E0 = (x0[b, 0] - x0[a, 0], x0[b, 1] - x0[a, 1], x0[b, 2] - x0[a, 2])
    F0 = (x0[c, 0] - x0[a, 0], x0[c, 1] - x0[a, 1], x0[c, 2] - x0[a, 2])
    dP = (x1[p, 0] - x1[a, 0] - P0[0], x1[p, 1] - x1[a, 1] - P0[1], x1[p, 2] - x1[a, 2] - P0[2])
    dE = (x1[b, 0] - x1[a, 0] - E0[0], x1[b, 1] - x1[a, 1] - E0[1], x1[b, 2] - x1[a, 2] - E0[2])
    dF = (x1[c, 0] - x1[a, 0] - F0[0], x1[c, 1] - x1[a, 1] - F0[1], x1[c, 2] - x1[a, 2] - F0[2])
    n0 = (E0[1] * F0[2] - E0[2] * F0[1], E0[2] * F0[0] - E0[0] * F0[2], E0[0] * F0[1] - E0[1] * F0[0])
    n1 = (E0[1] * dF[2] - E0[2] * dF[1] + dE[1] * F0[2] - dE[2] * F0[1],
          E0[2] * dF[0] - E0[0] * dF[2] + dE[2] * F0[0] - dE[0] * F0[2],
          E0[0] * dF[1] - E0[1] * dF[0] + dE[0] * F0[1] - dE[1] * F0[0])
    n2 = (dE[1] * dF[2] - dE[2] * dF[1], dE[2] * dF[0] - dE[0] * dF[2], dE[0] * dF[1] - dE[1] * dF[0])
    k0 = P0[0] * n0[0] + P0[1] * n0[1] + P0[2] * n0[2]
    k1 = P0[0] * n1[0] + P0[1] * n1[1] + P0[2] * n1[2] + dP[0] * n0[0] + dP[1] * n0[1] + dP[2] * n0[2]
    k2 = P0[0] * n2[0] + P0[1] * n2[1] + P0[2] * n2[2] + dP[0] * n1[0] + dP[1] * n1[1] + dP[2] * n1[2]
    k3 = dP[0] * n2[0] + dP[1] * n2[1] + dP[2] * n2[2]
    # split [0, 1] where f turns (roots of f' = 3 k3 t^2 + 2 k2 t + k1), then bisect each
    # piece whose ends differ in sign
    cuts = np.empty(4)
    cuts[0] = 0.0
    count = 1
    qa, qb, qc = 3.0 * k3, 2.0 * k2, k1
    if qa != 0.0:
        disc = qb * qb - 4.0 * qa * qc
        if disc > 0.0:
            root = math.sqrt(disc)
            r1, r2 = (-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)
            if r1 > r2:
                r1, r2 = r2, r1
            if 0.0 < r1 < 1.0:
                cuts[count] = r1
                count += 1
            if 0.0 < r2 < 1.0:
                cuts[count] = r2
                count += 1
    elif qb != 0.0:
        r = -qc / qb
        if 0.0 < r < 1.0:
            cuts[count] = r
            count += 1
    cuts[count] = 1.0
    for piece in range(count):
        lo, hi = cuts[piece], cuts[piece + 1]
        flo, fhi = _cubic(k3, k2, k1, k0, lo), _cubic(k3, k2, k1, k0, hi)
        if flo * fhi > 0.0:
            continue
        if flo == 0.0:
            tau = lo
        elif fhi == 0.0:
            tau = hi
        else:
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                fmid = _cubic(k3, k2, k1, k0, mid)
                if (fmid < 0.0) == (flo < 0.0):
                    lo, flo = mid, fmid
                else:
                    hi = mid
                if hi - lo < 1e-14:
                    break
            tau = hi
        distance, _, _, _ = _distance_at(x0, x1, p, a, b, c, tau)
        if distance <= _INSIDE_SLACK * size:
            return tau
    return -1.0


@njit(cache=True, parallel=True)
def pair_distances(x, triangles, pairs):
    """The distance (k,) of each pair's point from its triangle, the points at x."""
    distance = np.empty(pairs.shape[0])
    for q in prange(pairs.shape[0]):
        t = pairs[q, 1]
        distance[q], _, _, _ = _distance_at(x, x, pairs[q, 0], triangles[t, 0], triangles[t, 1], triangles[t, 2], 1.0)
    return distance


@njit(cache=True)
def movement(x0, x1, at, moved):
    """How far (n,) each point is, at the step's start x0 or at its end x1, whichever is
    further, from where it was at ``at``, once each of x0 and x1 is shifted by the mean of
    the moves to it (distances between the points do not change with such a shift): into
    ``moved``, and returns the largest."""
    n = at.shape[0]
    shift0, shift1 = np.zeros(3), np.zeros(3)
    for k in range(n):
        for d in range(3):
            shift0[d] += (x0[k, d] - at[k, d]) / n
            shift1[d] += (x1[k, d] - at[k, d]) / n
    largest = 0.0
    for k in range(n):
        e0, e1 = 0.0, 0.0
        for d in range(3):
            u, w = x0[k, d] - at[k, d] - shift0[d], x1[k, d] - at[k, d] - shift1[d]
            e0 += u * u
            e1 += w * w
        moved[k] = math.sqrt(max(e0, e1))
        largest = max(largest, moved[k])
    return largest


@njit(cache=True)
def _next_to(p, a, b, c, place):
    """Whether a corner of triangle abc is a grid neighbour of point p (``place``: the row and
    column (n, 2) of each point, looked up: integer division costs more than the rest)."""
    i, j = place[p, 0], place[p, 1]
    for k in (a, b, c):
        if abs(place[k, 0] - i) <= 1 and abs(place[k, 1] - j) <= 1:
            return True
    return False


@njit(cache=True)
def _moved(x0, x1, k):
    d0, d1, d2 = x1[k, 0] - x0[k, 0], x1[k, 1] - x0[k, 1], x1[k, 2] - x0[k, 2]
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True)
def _start_side(x0, x1, p, a, b, c, m0, m1, m2):
    """+1 or -1: the side of triangle abc that point p started on, along the triangle's unit
    normal m at the end (the triangle may have turned over the step); if p started in the
    plane, the side opposite to where it ends."""
    e0, e1, e2 = x0[b, 0] - x0[a, 0], x0[b, 1] - x0[a, 1], x0[b, 2] - x0[a, 2]
    f0, f1, f2 = x0[c, 0] - x0[a, 0], x0[c, 1] - x0[a, 1], x0[c, 2] - x0[a, 2]
    n0, n1, n2 = e1 * f2 - e2 * f1, e2 * f0 - e0 * f2, e0 * f1 - e1 * f0
    start = (x0[p, 0] - x0[a, 0]) * n0 + (x0[p, 1] - x0[a, 1]) * n1 + (x0[p, 2] - x0[a, 2]) * n2
    if start == 0.0:
        end = (x1[p, 0] - x1[a, 0]) * m0 + (x1[p, 1] - x1[a, 1]) * m1 + (x1[p, 2] - x1[a, 2]) * m2
        return -1.0 if end > 0.0 else 1.0
    same = n0 * m0 + n1 * m1 + n2 * m2 >= 0.0
    return 1.0 if (start > 0.0) == same else -1.0


@njit(cache=True, parallel=True)
def classify(x0, x1, triangles, pairs, listed, moved, distance_within, start_within, place, changed, kind,
             bary, normal, gap, start_gap):
    """For each pair (point, triangle): kind (NONE, NEAR: ending nearer than
    ``distance_within``, CROSSED), and for either the barycentric coordinates (3,) of where
    they touch and the unit normal (3,) the point must be left along, the gap along it at the
    end, and (for NEAR) the distance at the start (measured only for pairs ending nearer than
    ``start_within``: for the others, their distance at the end). A pair whose ``listed``
    distance (k,), less what its point and its triangle's corners have ``moved`` (n,) since,
    is beyond both ``distance_within`` and how far they can have moved relative to each other
    is known not to touch (see :class:`~sim3d.self_collision.PairList`) and is NONE. A
    triangle with a corner next to the point in the grid (``place``: each point's row and
    column) counts only if the point crosses it: near a fold, the cloth's own springs keep
    such neighbours apart. Only
    pairs with a point that ``changed`` (n,) are looked at: the others keep what they had."""
    for q in prange(pairs.shape[0]):
        p, t = pairs[q, 0], pairs[q, 1]
        a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        if not (changed[p] or changed[a] or changed[b] or changed[c]):
            continue
        kind[q] = NONE
        apart = moved[p] + max(moved[a], moved[b], moved[c])
        if listed[q] - apart > max(distance_within, 2.0 * apart) * (1.0 + 1e-9):
            continue
        reach = _moved(x0, x1, p) + max(_moved(x0, x1, a), _moved(x0, x1, b), _moved(x0, x1, c))
        # first, the distance from the point's end to the triangle's box at the end: the pairs
        # listed with room to spare are most of them far
        outside = 0.0
        for d in range(3):
            lo = min(x1[a, d], x1[b, d], x1[c, d])
            hi = max(x1[a, d], x1[b, d], x1[c, d])
            out = max(lo - x1[p, d], x1[p, d] - hi, 0.0)
            outside += out * out
        limit = max(distance_within, reach) * (1.0 + 1e-9)
        if outside > limit * limit:
            continue
        distance, u, v, w = _distance_at(x0, x1, p, a, b, c, 1.0)
        # the triangle's normal at the end
        e0, e1, e2 = x1[b, 0] - x1[a, 0], x1[b, 1] - x1[a, 1], x1[b, 2] - x1[a, 2]
        f0, f1, f2 = x1[c, 0] - x1[a, 0], x1[c, 1] - x1[a, 1], x1[c, 2] - x1[a, 2]
        m0, m1, m2 = e1 * f2 - e2 * f1, e2 * f0 - e0 * f2, e0 * f1 - e1 * f0
        area = math.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
        if area == 0.0:
            continue
        m0, m1, m2 = m0 / area, m1 / area, m2 / area
        size = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) + math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        if distance <= reach * (1.0 + 1e-12) + _INSIDE_SLACK * size:
            tau = _first_crossing(x0, x1, p, a, b, c, size)
            if tau >= 0.0:
                _, u, v, w = _distance_at(x0, x1, p, a, b, c, tau)
                kind[q] = CROSSED
                bary[q, 0], bary[q, 1], bary[q, 2] = u, v, w
                side = _start_side(x0, x1, p, a, b, c, m0, m1, m2)
                normal[q, 0], normal[q, 1], normal[q, 2] = side * m0, side * m1, side * m2
                gap[q] = side * ((x1[p, 0] - (u * x1[a, 0] + v * x1[b, 0] + w * x1[c, 0])) * m0
                                 + (x1[p, 1] - (u * x1[a, 1] + v * x1[b, 1] + w * x1[c, 1])) * m1
                                 + (x1[p, 2] - (u * x1[a, 2] + v * x1[b, 2] + w * x1[c, 2])) * m2)
                continue
        if distance >= distance_within or _next_to(p, a, b, c, place):
            continue
        kind[q] = NEAR
        gap[q] = distance
        start_gap[q] = _distance_at(x0, x1, p, a, b, c, 0.0)[0] if distance < start_within else distance
        bary[q, 0], bary[q, 1], bary[q, 2] = u, v, w
        g0 = x1[p, 0] - (u * x1[a, 0] + v * x1[b, 0] + w * x1[c, 0])
        g1 = x1[p, 1] - (u * x1[a, 1] + v * x1[b, 1] + w * x1[c, 1])
        g2 = x1[p, 2] - (u * x1[a, 2] + v * x1[b, 2] + w * x1[c, 2])
        interior = u > 0.0 and v > 0.0 and w > 0.0
        if interior or distance == 0.0:
            side = g0 * m0 + g1 * m1 + g2 * m2
            sign = 1.0 if side >= 0.0 else -1.0
            normal[q, 0], normal[q, 1], normal[q, 2] = sign * m0, sign * m1, sign * m2
        else:
            normal[q, 0], normal[q, 1], normal[q, 2] = g0 / distance, g1 / distance, g2 / distance


@njit(cache=True)
def compact(pairs, kind, bary, normal, gap, start_gap, found, found_kind, found_bary, found_normal, found_gap,
            found_start_gap):
    """Gather the pairs that :func:`classify` found in contact (kind not NONE), with its other
    outputs, into the first rows of the ``found`` arrays, in order; returns how many."""
    count = 0
    for q in range(pairs.shape[0]):
        if kind[q] == NONE:
            continue
        found[count, 0], found[count, 1] = pairs[q, 0], pairs[q, 1]
        found_kind[count], found_gap[count], found_start_gap[count] = kind[q], gap[q], start_gap[q]
        for d in range(3):
            found_bary[count, d], found_normal[count, d] = bary[q, d], normal[q, d]
        count += 1
    return count


@njit(cache=True)
def respond(x1, v, held, weight, triangles, pairs, bary, normal, target, thickness, friction, dt, sweeps,
            tolerance, normal_impulse, tangential_impulse):
    """Gauss-Seidel over the pairs near each other (with their barycentric coordinates and
    normals): in each sweep, each pair whose gap falls short of its ``target`` is pushed apart
    to it along its normal, the point against the triangle's corners, and a pair in contact
    (short of its target, or nearer than ``thickness``) has its approach stopped and friction
    taken off its sliding, at most ``friction`` times the normal impulse so far. Pairs not yet
    in contact are there for the pushes: a push that brings a point to another layer meets it
    within the same sweeps. Sweeps go on until no target is short by more than ``tolerance``
    when a sweep begins, ``sweeps`` at most.

    weight: inverse masses, for the impulses, which therefore keep momentum and only ever take
    kinetic energy; held: the inverse masses for the pushes, 0 at points that must stay where
    they are (placed by a solid), and no point is pushed further than the gap's shortfall (a
    contact whose movable corner has a small share in it would otherwise throw that corner).
    Impulses are per unit of effective inverse mass, accumulated in normal_impulse and
    tangential_impulse. Returns the largest shortfall of a target when the last sweep began.

    A sweep passes over a pair not in contact whose points have not moved since it last
    looked at it: its gap has not changed (most pairs, most sweeps)."""
    worst = 0.0
    moved_in = np.full(x1.shape[0], -2, np.int64)          # the last sweep that moved each point
    contact = np.zeros(pairs.shape[0], np.bool_)
    for sweep in range(sweeps):
        if sweep and worst <= tolerance:
            break
        worst = 0.0
        for q in range(pairs.shape[0]):
            p, t = pairs[q, 0], pairs[q, 1]
            corners = triangles[t]
            if (sweep and not contact[q] and moved_in[p] < sweep - 1 and moved_in[corners[0]] < sweep - 1
                    and moved_in[corners[1]] < sweep - 1 and moved_in[corners[2]] < sweep - 1):
                continue
            n0, n1, n2 = normal[q, 0], normal[q, 1], normal[q, 2]
            gap = x1[p, 0] * n0 + x1[p, 1] * n1 + x1[p, 2] * n2
            for i in range(3):
                k = corners[i]
                gap -= bary[q, i] * (x1[k, 0] * n0 + x1[k, 1] * n1 + x1[k, 2] * n2)
            short = target[q] - gap
            contact[q] = short > 0.0 or gap < thickness
            if short > 0.0:
                worst = max(worst, short)
                H, largest = held[p], held[p]
                for i in range(3):
                    H += bary[q, i] * bary[q, i] * held[corners[i]]
                    largest = max(largest, bary[q, i] * held[corners[i]])
                if H > 0.0:
                    push = min(short / H, short / largest)
                    for d in range(3):
                        x1[p, d] += held[p] * push * normal[q, d]
                    moved_in[p] = sweep
                    for i in range(3):
                        k = corners[i]
                        moved_in[k] = sweep
                        for d in range(3):
                            x1[k, d] -= bary[q, i] * held[k] * push * normal[q, d]
            if not contact[q]:
                continue
            W = weight[p]
            for i in range(3):
                W += bary[q, i] * bary[q, i] * weight[corners[i]]
            if W == 0.0:
                continue
            # relative velocity of the point and the triangle's contact point
            r0, r1, r2 = v[p, 0], v[p, 1], v[p, 2]
            for i in range(3):
                k = corners[i]
                r0 -= bary[q, i] * v[k, 0]
                r1 -= bary[q, i] * v[k, 1]
                r2 -= bary[q, i] * v[k, 2]
            approach = r0 * n0 + r1 * n1 + r2 * n2
            if approach < 0.0:
                impulse = -approach / W
                normal_impulse[q] += impulse
                _kick(x1, v, weight, corners, bary[q], p, impulse * n0, impulse * n1, impulse * n2, 0.0)
                r0, r1, r2 = r0 - approach * n0, r1 - approach * n1, r2 - approach * n2
            elif short <= 0.0:
                continue
            if friction > 0.0:
                along = r0 * n0 + r1 * n1 + r2 * n2
                s0, s1, s2 = r0 - along * n0, r1 - along * n1, r2 - along * n2
                speed = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
                allowed = friction * normal_impulse[q] - tangential_impulse[q]
                if speed > 0.0 and allowed > 0.0:
                    impulse = min(speed / W, allowed)
                    tangential_impulse[q] += impulse
                    scale = -impulse / speed
                    _kick(x1, v, weight, corners, bary[q], p, scale * s0, scale * s1, scale * s2, dt)
                    moved_in[p] = moved_in[corners[0]] = moved_in[corners[1]] = moved_in[corners[2]] = sweep
    return worst


@njit(cache=True)
def _kick(x1, v, weight, corners, bary, p, j0, j1, j2, dt):
    """Impulse j (per unit effective inverse mass) on point p and -j on the triangle's contact
    point, shared by its corners; positions move with the change over ``dt`` (0: they do not)."""
    w = weight[p]
    v[p, 0] += w * j0
    v[p, 1] += w * j1
    v[p, 2] += w * j2
    x1[p, 0] += w * j0 * dt
    x1[p, 1] += w * j1 * dt
    x1[p, 2] += w * j2 * dt
    for i in range(3):
        k = corners[i]
        s = bary[i] * weight[k]
        v[k, 0] -= s * j0
        v[k, 1] -= s * j1
        v[k, 2] -= s * j2
        x1[k, 0] -= s * j0 * dt
        x1[k, 1] -= s * j1 * dt
        x1[k, 2] -= s * j2 * dt
