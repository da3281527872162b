"""Self-collision's kernels in numpy: the readable twin of :mod:`sim3d.collision_kernels`.

The same functions with the same arguments, and the same arithmetic in the same order, so
that the two agree bit for bit (the tests hold them to it): what the kernels do pair by pair
in parallel loops is done here for all pairs at once, with a mask for each branch. Two things
stay loops: the bisection of a crossing's time (60 halvings at most, all pairs together) and
the Gauss-Seidel response, whose every push moves points that the next pair reads. The
spatial hash of :func:`~sim3d.collision_kernels.candidates` becomes a test of every point's
box against every triangle's, its pairs put in the order the hash finds them (point by point,
cell by cell of the point's path, triangle by triangle).

A scene with ``backend = "numpy"`` runs these; they are slower than the kernels by far, and
meant for reading, changing and checking.
"""

import math

import numpy as np

__all__ = ["CROSSED", "NEAR", "NONE", "candidates", "classify", "compact", "movement", "pair_distances", "respond",
           "triangle_boxes"]

#: Kinds of contact :func:`classify` finds (as the kernels').
NONE, NEAR, CROSSED = 0, 1, 2
#: Barycentric slack of "the point is in the triangle" at a crossing (as the kernels').
_INSIDE_SLACK = 1e-9
#: How many (point, triangle) box tests a chunk of :func:`candidates` holds at once.
_CHUNK = 1 << 22


def triangle_boxes(x0, x1, triangles, margin, low, high):
    """The box of each triangle over the step, grown by ``margin``, into low, high (m, 3)."""
    low[...] = np.minimum(x0[triangles].min(axis=1), x1[triangles].min(axis=1)) - margin
    high[...] = np.maximum(x0[triangles].max(axis=1), x1[triangles].max(axis=1)) + margin


def candidates(x0, x1, triangles, points, margin, low, high):
    """(k, 2) pairs (point, triangle) of ``points`` and the triangles whose boxes over the step,
    grown by ``margin``, meet the point's path's box; low, high: scratch (m, 3)."""
    triangle_boxes(x0, x1, triangles, margin, low, high)
    m = triangles.shape[0]
    # the hash's cell, summed in the kernel's order (it decides which cell finds a pair first)
    cell = max(float(np.cumsum(((high - low) / (3 * m)).reshape(-1))[-1]) if m else 0.0, 1e-300)
    plo, phi = np.minimum(x0[points], x1[points]), np.maximum(x0[points], x1[points])
    found = []
    step = max(1, _CHUNK // max(m, 1))
    for begin in range(0, points.size, step):
        q = np.arange(begin, min(begin + step, points.size))
        lo, hi = plo[q][:, None, :], phi[q][:, None, :]
        meets = ~np.any((low[None] > hi) | (high[None] < lo), axis=-1)
        meets &= ~np.any(triangles[None] == points[q][:, None, None], axis=-1)      # not its own triangle
        qq, t = np.nonzero(meets)
        # the cell of the point's path that holds the low corner of the two boxes' overlap
        kept = np.floor(np.maximum(plo[q][qq], low[t]) / cell).astype(np.int64)
        order = np.lexsort((t, kept[:, 2], kept[:, 1], kept[:, 0], qq))
        found.append(np.column_stack([points[q][qq][order], t[order]]))
    return np.concatenate(found).astype(np.int64) if found else np.empty((0, 2), np.int64)


def _closest_on_triangle(p, a, b, c):
    """Barycentric coordinates (u, v, w), each (k,), of the point of each triangle abc nearest
    to each p (all (k, 3)): the kernel's seven regions, tried in its order."""
    ab, ac, ap = b - a, c - a, p - a
    d1 = ab[:, 0] * ap[:, 0] + ab[:, 1] * ap[:, 1] + ab[:, 2] * ap[:, 2]
    d2 = ac[:, 0] * ap[:, 0] + ac[:, 1] * ap[:, 1] + ac[:, 2] * ap[:, 2]
    bp = p - b
    d3 = ab[:, 0] * bp[:, 0] + ab[:, 1] * bp[:, 1] + ab[:, 2] * bp[:, 2]
    d4 = ac[:, 0] * bp[:, 0] + ac[:, 1] * bp[:, 1] + ac[:, 2] * bp[:, 2]
    vc = d1 * d4 - d3 * d2
    cp = p - c
    d5 = ab[:, 0] * cp[:, 0] + ab[:, 1] * cp[:, 1] + ab[:, 2] * cp[:, 2]
    d6 = ac[:, 0] * cp[:, 0] + ac[:, 1] * cp[:, 1] + ac[:, 2] * cp[:, 2]
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4
    with np.errstate(all="ignore"):             # each lane uses only its own region's quotient
        v_ab = d1 / (d1 - d3)
        w_ac = d2 / (d2 - d6)
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        denominator = 1.0 / (va + vb + vc)
        v_in, w_in = vb * denominator, vc * denominator
    regions = [
        (d1 <= 0.0) & (d2 <= 0.0),
        (d3 >= 0.0) & (d4 <= d3),
        (vc <= 0.0) & (d1 >= 0.0) & (d3 <= 0.0),
        (d6 >= 0.0) & (d5 <= d6),
        (vb <= 0.0) & (d2 >= 0.0) & (d6 <= 0.0),
        (va <= 0.0) & ((d4 - d3) >= 0.0) & ((d5 - d6) >= 0.0),
    ]
    one, zero = np.ones_like(d1), np.zeros_like(d1)
    u, v, w = 1.0 - v_in - w_in, v_in, w_in
    answers = [(one, zero, zero), (zero, one, zero), (1.0 - v_ab, v_ab, zero), (zero, zero, one),
               (1.0 - w_ac, zero, w_ac), (zero, 1.0 - w_bc, w_bc)]
    for region, (ru, rv, rw) in zip(reversed(regions), reversed(answers)):     # the first that holds wins
        u, v, w = np.where(region, ru, u), np.where(region, rv, v), np.where(region, rw, w)
    return u, v, w


def _at(x0, x1, k, tau):
    """Where points k are at time tau of the step (tau a number or (len(k), 1))."""
    return x0[k] + tau * (x1[k] - x0[k])


def _distance_at(x0, x1, p, a, b, c, tau):
    """(distance, u, v, w), each (k,): how far each point p is from its triangle abc at time tau."""
    tau = np.asarray(tau, float)
    tau = tau[:, None] if tau.ndim else tau
    P, A, B, C = (_at(x0, x1, k, tau) for k in (p, a, b, c))
    u, v, w = _closest_on_triangle(P, A, B, C)
    e = P - (u[:, None] * A + v[:, None] * B + w[:, None] * C)
    return np.sqrt(e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1] + e[:, 2] * e[:, 2]), u, v, w


def _cubic(c3, c2, c1, c0, tau):
    return ((c3 * tau + c2) * tau + c1) * tau + c0


def _cross(e, f):
    return (e[:, 1] * f[:, 2] - e[:, 2] * f[:, 1], e[:, 2] * f[:, 0] - e[:, 0] * f[:, 2],
            e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0])


def _first_crossing(x0, x1, p, a, b, c, size):
    """The first time tau (k,) in [0, 1] at which each point p is in its triangle abc, or -1:
    the roots of the coplanarity cubic, each checked for the point being in the triangle."""
    P0, E0, F0 = x0[p] - x0[a], x0[b] - x0[a], x0[c] - x0[a]
    dP, dE, dF = x1[p] - x1[a] - P0, x1[b] - x1[a] - E0, x1[c] - x1[a] - F0
    n0 = _cross(E0, F0)
    n1 = (E0[:, 1] * dF[:, 2] - E0[:, 2] * dF[:, 1] + dE[:, 1] * F0[:, 2] - dE[:, 2] * F0[:, 1],
          E0[:, 2] * dF[:, 0] - E0[:, 0] * dF[:, 2] + dE[:, 2] * F0[:, 0] - dE[:, 0] * F0[:, 2],
          E0[:, 0] * dF[:, 1] - E0[:, 1] * dF[:, 0] + dE[:, 0] * F0[:, 1] - dE[:, 1] * F0[:, 0])
    n2 = _cross(dE, dF)

    def dot(u, n):
        return u[:, 0] * n[0] + u[:, 1] * n[1] + u[:, 2] * n[2]

    k0 = dot(P0, n0)
    k1 = P0[:, 0] * n1[0] + P0[:, 1] * n1[1] + P0[:, 2] * n1[2] + dP[:, 0] * n0[0] + dP[:, 1] * n0[1] + dP[:, 2] * n0[2]
    k2 = P0[:, 0] * n2[0] + P0[:, 1] * n2[1] + P0[:, 2] * n2[2] + dP[:, 0] * n1[0] + dP[:, 1] * n1[1] + dP[:, 2] * n1[2]
    k3 = dot(dP, n2)
    # [0, 1] cut where the cubic turns (the roots of its derivative), as the kernel cuts it
    k = len(p)
    cuts = np.full((k, 4), np.nan)
    cuts[:, 0] = 0.0
    count = np.ones(k, np.int64)
    qa, qb, qc = 3.0 * k3, 2.0 * k2, k1
    with np.errstate(all="ignore"):
        disc = qb * qb - 4.0 * qa * qc
        root = np.sqrt(np.where(disc > 0.0, disc, 0.0))
        r1, r2 = (-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)
        r1, r2 = np.minimum(r1, r2), np.maximum(r1, r2)
        linear = -qc / qb
    quadratic = (qa != 0.0) & (disc > 0.0)
    for r, valid in ((r1, quadratic), (r2, quadratic), (linear, (qa == 0.0) & (qb != 0.0))):
        add = valid & (r > 0.0) & (r < 1.0)
        cuts[add, count[add]] = r[add]
        count += add
    cuts[np.arange(k), count] = 1.0
    tau_found = np.full(k, -1.0)
    for piece in range(3):
        open_ = (tau_found < 0.0) & (piece < count)
        if not open_.any():
            break
        lo, hi = cuts[:, piece].copy(), cuts[:, piece + 1].copy()
        with np.errstate(all="ignore"):
            flo, fhi = _cubic(k3, k2, k1, k0, lo), _cubic(k3, k2, k1, k0, hi)
        open_ &= ~(flo * fhi > 0.0)
        at_start = flo == 0.0                   # the piece starts at a root (else it ends at one, or halves)
        active = open_ & ~at_start & (fhi != 0.0)
        for _ in range(60):
            if not active.any():
                break
            mid = 0.5 * (lo + hi)
            fmid = _cubic(k3, k2, k1, k0, mid)
            low_side = (fmid < 0.0) == (flo < 0.0)
            lo, flo = np.where(active & low_side, mid, lo), np.where(active & low_side, fmid, flo)
            hi = np.where(active & ~low_side, mid, hi)
            active &= ~(hi - lo < 1e-14)
        tau = np.where(at_start, cuts[:, piece], hi)
        where = np.flatnonzero(open_)
        if where.size:
            distance, *_ = _distance_at(x0, x1, p[where], a[where], b[where], c[where], tau[where])
            inside = distance <= _INSIDE_SLACK * size[where]
            tau_found[where[inside]] = tau[where][inside]
    return tau_found


def pair_distances(x, triangles, pairs):
    """The distance (k,) of each pair's point from its triangle, the points at x."""
    corners = triangles[pairs[:, 1]]
    distance, *_ = _distance_at(x, x, pairs[:, 0], corners[:, 0], corners[:, 1], corners[:, 2], 1.0)
    return distance


def movement(x0, x1, at, moved):
    """How far (n,) each point is, at the step's start x0 or at its end x1, whichever is
    further, from where it was at ``at``, once each of x0 and x1 is shifted by the mean of the
    moves to it: into ``moved``, and returns the largest."""
    n = at.shape[0]
    shift0 = np.cumsum((x0 - at) / n, axis=0)[-1]          # summed point by point, as the kernel
    shift1 = np.cumsum((x1 - at) / n, axis=0)[-1]
    u, w = x0 - at - shift0, x1 - at - shift1
    e0 = 0.0 + u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1] + u[:, 2] * u[:, 2]
    e1 = 0.0 + w[:, 0] * w[:, 0] + w[:, 1] * w[:, 1] + w[:, 2] * w[:, 2]
    moved[...] = np.sqrt(np.maximum(e0, e1))
    return float(max(moved.max(initial=0.0), 0.0))


def _moved(x0, x1, k):
    d = x1[k] - x0[k]
    return np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])


def _start_side(x0, x1, p, a, b, c, m):
    """+1 or -1 (k,): the side of each triangle that its point started on, along the unit
    normal m at the end; if the point started in the plane, the side opposite its end."""
    n = _cross(x0[b] - x0[a], x0[c] - x0[a])
    s = x0[p] - x0[a]
    start = s[:, 0] * n[0] + s[:, 1] * n[1] + s[:, 2] * n[2]
    e = x1[p] - x1[a]
    end = e[:, 0] * m[0] + e[:, 1] * m[1] + e[:, 2] * m[2]
    same = n[0] * m[0] + n[1] * m[1] + n[2] * m[2] >= 0.0
    return np.where(start == 0.0, np.where(end > 0.0, -1.0, 1.0), np.where((start > 0.0) == same, 1.0, -1.0))


def classify(x0, x1, triangles, pairs, listed, moved, distance_within, start_within, place, changed, kind,
             bary, normal, gap, start_gap):
    """For each pair (point, triangle) with a point that ``changed``: kind, barycentric
    coordinates, normal, gap and start gap, as :func:`sim3d.collision_kernels.classify` gives
    them (see there)."""
    p, t = pairs[:, 0], pairs[:, 1]
    a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
    q = np.flatnonzero(changed[p] | changed[a] | changed[b] | changed[c])
    kind[q] = NONE
    p, a, b, c = p[q], a[q], b[q], c[q]
    apart = moved[p] + np.maximum(np.maximum(moved[a], moved[b]), moved[c])
    keep = ~(listed[q] - apart > np.maximum(distance_within, 2.0 * apart) * (1.0 + 1e-9))
    q, p, a, b, c = q[keep], p[keep], a[keep], b[keep], c[keep]
    reach = _moved(x0, x1, p) + np.maximum(np.maximum(_moved(x0, x1, a), _moved(x0, x1, b)), _moved(x0, x1, c))
    outside = np.zeros(len(q))
    for d in range(3):
        lo = np.minimum(np.minimum(x1[a, d], x1[b, d]), x1[c, d])
        hi = np.maximum(np.maximum(x1[a, d], x1[b, d]), x1[c, d])
        out = np.maximum(np.maximum(lo - x1[p, d], x1[p, d] - hi), 0.0)
        outside += out * out
    limit = np.maximum(distance_within, reach) * (1.0 + 1e-9)
    keep = ~(outside > limit * limit)
    q, p, a, b, c, reach = q[keep], p[keep], a[keep], b[keep], c[keep], reach[keep]
    distance, u, v, w = _distance_at(x0, x1, p, a, b, c, 1.0)
    e, f = x1[b] - x1[a], x1[c] - x1[a]
    m = _cross(e, f)
    area = np.sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2])
    keep = area != 0.0
    q, p, a, b, c, reach, distance, u, v, w, e, f, area = (z[keep] for z in (q, p, a, b, c, reach, distance, u, v, w,
                                                                              e, f, area))
    m = tuple(component[keep] / area for component in m)
    size = (np.sqrt(e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1] + e[:, 2] * e[:, 2])
            + np.sqrt(f[:, 0] * f[:, 0] + f[:, 1] * f[:, 1] + f[:, 2] * f[:, 2]))
    tau = np.full(len(q), -1.0)
    maybe = distance <= reach * (1.0 + 1e-12) + _INSIDE_SLACK * size
    if maybe.any():
        tau[maybe] = _first_crossing(x0, x1, p[maybe], a[maybe], b[maybe], c[maybe], size[maybe])
    crossed = tau >= 0.0
    if crossed.any():
        s = np.flatnonzero(crossed)
        _, cu, cv, cw = _distance_at(x0, x1, p[s], a[s], b[s], c[s], tau[s])
        ms = tuple(component[s] for component in m)
        side = _start_side(x0, x1, p[s], a[s], b[s], c[s], ms)
        kind[q[s]] = CROSSED
        bary[q[s]] = np.column_stack([cu, cv, cw])
        normal[q[s]] = np.column_stack([side * ms[0], side * ms[1], side * ms[2]])
        g = x1[p[s]] - (cu[:, None] * x1[a[s]] + cv[:, None] * x1[b[s]] + cw[:, None] * x1[c[s]])
        gap[q[s]] = side * (g[:, 0] * ms[0] + g[:, 1] * ms[1] + g[:, 2] * ms[2])
    near = ~crossed & (distance < distance_within) & ~_next_to(p, a, b, c, place)
    if near.any():
        s = np.flatnonzero(near)
        ps, as_, bs, cs, ds, us, vs, ws = p[s], a[s], b[s], c[s], distance[s], u[s], v[s], w[s]
        kind[q[s]] = NEAR
        gap[q[s]] = ds
        at_start = ds < start_within
        started = ds.copy()
        if at_start.any():
            started[at_start] = _distance_at(x0, x1, ps[at_start], as_[at_start], bs[at_start], cs[at_start], 0.0)[0]
        start_gap[q[s]] = started
        bary[q[s]] = np.column_stack([us, vs, ws])
        g = x1[ps] - (us[:, None] * x1[as_] + vs[:, None] * x1[bs] + ws[:, None] * x1[cs])
        ms = tuple(component[s] for component in m)
        side = g[:, 0] * ms[0] + g[:, 1] * ms[1] + g[:, 2] * ms[2]
        sign = np.where(side >= 0.0, 1.0, -1.0)
        flat = ((us > 0.0) & (vs > 0.0) & (ws > 0.0)) | (ds == 0.0)
        with np.errstate(all="ignore"):
            along = g / ds[:, None]
        normal[q[s]] = np.where(flat[:, None], np.column_stack([sign * ms[0], sign * ms[1], sign * ms[2]]), along)


def _next_to(p, a, b, c, place):
    """Whether a corner of each triangle abc is a grid neighbour of its point p."""
    i, j = place[p, 0], place[p, 1]
    near = np.zeros(len(p), bool)
    for k in (a, b, c):
        near |= (np.abs(place[k, 0] - i) <= 1) & (np.abs(place[k, 1] - j) <= 1)
    return near


def compact(pairs, kind, bary, normal, gap, start_gap, found, found_kind, found_bary, found_normal, found_gap,
            found_start_gap):
    """Gather the pairs in contact (kind not NONE), with the rest, into the first rows of the
    ``found`` arrays, in order; returns how many."""
    touching = np.flatnonzero(kind != NONE)
    count = len(touching)
    for into, source in ((found, pairs), (found_kind, kind), (found_bary, bary), (found_normal, normal),
                         (found_gap, gap), (found_start_gap, start_gap)):
        into[:count] = source[touching]
    return count


def respond(x1, v, held, weight, triangles, pairs, bary, normal, target, thickness, friction, dt, sweeps,
            tolerance, normal_impulse, tangential_impulse):
    """Gauss-Seidel over the pairs near each other, as :func:`sim3d.collision_kernels.respond`
    (see there): pushes to each pair's target along its normal, inelastic impulses and friction.
    Returns the largest shortfall of a target when the last sweep began."""
    X, V = x1.tolist(), v.tolist()                      # Python floats: the same doubles, faster one by one
    held_, weight_ = held.tolist(), weight.tolist()
    corners_of, bary_ = triangles[pairs[:, 1]].tolist(), bary.tolist()
    normal_, target_ = normal.tolist(), target.tolist()
    points = pairs[:, 0].tolist()
    jn, jt = normal_impulse.tolist(), tangential_impulse.tolist()
    moved_in = [-2] * len(X)                            # the last sweep that moved each point
    contact = [False] * len(points)
    worst = 0.0
    for sweep in range(sweeps):
        if sweep and worst <= tolerance:
            break
        worst = 0.0
        for q, p in enumerate(points):
            corners, beta, n = corners_of[q], bary_[q], normal_[q]
            if (sweep and not contact[q] and moved_in[p] < sweep - 1 and moved_in[corners[0]] < sweep - 1
                    and moved_in[corners[1]] < sweep - 1 and moved_in[corners[2]] < sweep - 1):
                continue
            n0, n1, n2 = n
            gap = X[p][0] * n0 + X[p][1] * n1 + X[p][2] * n2
            for i in range(3):
                k = corners[i]
                gap -= beta[i] * (X[k][0] * n0 + X[k][1] * n1 + X[k][2] * n2)
            short = target_[q] - gap
            contact[q] = short > 0.0 or gap < thickness
            if short > 0.0:
                worst = max(worst, short)
                H, largest = held_[p], held_[p]
                for i in range(3):
                    H += beta[i] * beta[i] * held_[corners[i]]
                    largest = max(largest, beta[i] * held_[corners[i]])
                if H > 0.0:
                    push = min(short / H, short / largest)
                    for d in range(3):
                        X[p][d] += held_[p] * push * n[d]
                    moved_in[p] = sweep
                    for i in range(3):
                        k = corners[i]
                        moved_in[k] = sweep
                        for d in range(3):
                            X[k][d] -= beta[i] * held_[k] * push * n[d]
            if not contact[q]:
                continue
            W = weight_[p]
            for i in range(3):
                W += beta[i] * beta[i] * weight_[corners[i]]
            if W == 0.0:
                continue
            r0, r1, r2 = V[p]
            for i in range(3):
                k = corners[i]
                r0 -= beta[i] * V[k][0]
                r1 -= beta[i] * V[k][1]
                r2 -= beta[i] * V[k][2]
            approach = r0 * n0 + r1 * n1 + r2 * n2
            if approach < 0.0:
                impulse = -approach / W
                jn[q] += impulse
                _kick(X, V, weight_, corners, beta, p, impulse * n0, impulse * n1, impulse * n2, 0.0)
                r0, r1, r2 = r0 - approach * n0, r1 - approach * n1, r2 - approach * n2
            elif short <= 0.0:
                continue
            if friction > 0.0:
                along = r0 * n0 + r1 * n1 + r2 * n2
                s0, s1, s2 = r0 - along * n0, r1 - along * n1, r2 - along * n2
                speed = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
                allowed = friction * jn[q] - jt[q]
                if speed > 0.0 and allowed > 0.0:
                    impulse = min(speed / W, allowed)
                    jt[q] += impulse
                    scale = -impulse / speed
                    _kick(X, V, weight_, corners, beta, p, scale * s0, scale * s1, scale * s2, dt)
                    moved_in[p] = moved_in[corners[0]] = moved_in[corners[1]] = moved_in[corners[2]] = sweep
    x1[...], v[...] = X, V
    normal_impulse[...], tangential_impulse[...] = jn, jt
    return worst


def _kick(X, V, weight, corners, bary, p, j0, j1, j2, dt):
    """Impulse j on point p and -j on the triangle's contact point, shared by its corners;
    positions move with the change over ``dt`` (0: they do not)."""
    w = weight[p]
    V[p][0] += w * j0
    V[p][1] += w * j1
    V[p][2] += w * j2
    X[p][0] += w * j0 * dt
    X[p][1] += w * j1 * dt
    X[p][2] += w * j2 * dt
    for i in range(3):
        k = corners[i]
        s = bary[i] * weight[k]
        V[k][0] -= s * j0
        V[k][1] -= s * j1
        V[k][2] -= s * j2
        X[k][0] -= s * j0 * dt
        X[k][1] -= s * j1 * dt
        X[k][2] -= s * j2 * dt
