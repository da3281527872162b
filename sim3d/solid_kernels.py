"""The contact passes against the 3D solids, compiled (backend ``"numba"``): the half-plane and
:mod:`sim3d.solids`' sphere, capsule, box and cylinder, point by point.

Each solid's test is what the contact constraint does with its numpy methods
(:meth:`sim3d.core.constraints.Contacts._touching`): a half-plane takes the points that end
inside it to its surface; a swept solid culls the paths by its box, finds where each path
first enters it (its ``sweep``), places the points that entered (``_placed``), and takes
those that end inside without having entered along their path out along the normal, a skin
beyond. The arithmetic is the numpy methods', in the same order, so the two agree to
round-off (the tests hold them to it); what it saves is the numpy calls, a few dozen a solid
and pass. The passes themselves (:func:`first_pass_serial`, :func:`first_pass_parallel`,
:func:`settle_all`) are :mod:`sim2d.shape_kernels`' in three dimensions, for solids that never
move; :class:`sim3d.core.compiled_contact.CompiledPasses` calls them.

A solid is one row of numbers (:class:`SolidRecord`): its kind, friction and skin, then its
own numbers (see :data:`_PARAMS`).
"""

import math

import numpy as np

from .core.compiled_contact import BLOCK, CHUNKS, ENTERED, INSIDE, NONE, CompiledPasses
from .core.kernels import njit, prange
from .core.obstacles import SKIN, HalfPlane

__all__ = ["SolidRecord", "compiled_passes", "first_pass_parallel", "first_pass_serial", "settle_all"]

HALF_PLANE, SPHERE, CAPSULE, BOX, CYLINDER = range(5)
#: the kinds by the names :func:`sim3d.solids.kernel_numbers` gives them
_KINDS = {"half-plane": HALF_PLANE, "sphere": SPHERE, "capsule": CAPSULE, "box": BOX, "cylinder": CYLINDER}
# a solid's numbers: its kind, friction and skin, then its own from _P on
_KIND, _FRICTION, _SKIN, _P = 0, 1, 2, 3
_WIDTH = _P + 16
_UP = (0.0, 1.0, 0.0)

_kernel = njit(cache=True, error_model="numpy")
# The small helpers are inlined where they are called: a call of a compiled function counts the
# references to the arrays it is passed, which costs more than the arithmetic of a point. A
# point's whole test (_test) and response (_respond) are compiled once and called: inlined into
# every pass they made `tablecloth`'s first step compile for 74 s instead of 20 (then cached).
_inline = njit(cache=True, error_model="numpy", inline="always")


class SolidRecord:
    """A 3D solid's numbers for the kernels (a :class:`sim3d.core.compiled_contact.Record`): it
    never moves, so they never change; its box is unbounded for a half-plane."""

    POSITIONS = (0,)
    version, moving = 0, False

    def __init__(self, solid, numbers_of):
        name, params = numbers_of(solid)
        kind = _KINDS[name]
        self.numbers = np.zeros(_WIDTH)
        self.numbers[[_KIND, _FRICTION, _SKIN]] = kind, solid.friction, 0.0 if kind == HALF_PLANE else SKIN
        self.numbers[_P:_P + len(params)] = params
        self.layout = np.zeros(1, np.int64)
        self.box = (np.array([-np.inf] * 3 + [np.inf] * 3) if kind == HALF_PLANE
                    else np.concatenate(solid.bounds()))


def compiled_passes(obstacles, order, numbers_of) -> CompiledPasses | None:
    """The contact passes of one run against 3D solids, compiled (None if one is not 3D);
    ``numbers_of(solid)``: its kind's name and its numbers (:func:`sim3d.solids.kernel_numbers`)."""
    if any(isinstance(o, HalfPlane) and o.normal.size != 3 for o in obstacles):
        return None
    records = {id(solid): SolidRecord(solid, numbers_of) for solid in obstacles}     # they never change
    return CompiledPasses(obstacles, order, lambda solid: records[id(solid)],
                          (first_pass_serial, first_pass_parallel, settle_all))


@_inline
def _vec(rec, at):
    return rec[at], rec[at + 1], rec[at + 2]


@_inline
def _dot(ax, ay, az, bx, by, bz):
    return ax * bx + ay * by + az * bz


@_inline
def _unit(x, y, z, fx, fy, fz):
    """(x, y, z) normalised, or the fallback where it has no length (``_unit``)."""
    length = math.sqrt(x * x + y * y + z * z)
    if length > 0:
        return x / length, y / length, z / length
    return fx, fy, fz


@_inline
def _roots(fx, fy, fz, dx, dy, dz, radius):
    """``_roots``: the interval of t in which ``|f + t d| < radius``, (inf, -inf) if none."""
    a, b, c = _dot(dx, dy, dz, dx, dy, dz), _dot(fx, fy, fz, dx, dy, dz), _dot(fx, fy, fz, fx, fy, fz) - radius**2
    disc = b * b - a * c
    if disc > 0 and a > 0 and not (c >= 0 and b >= 0):
        root = math.sqrt(disc)
        return (-b - root) / a, (-b + root) / a
    return np.inf, -np.inf


@_inline
def _slab(start, step, half):
    """``_slab``: the interval of t in which ``start + t step`` is inside (-half, half)."""
    if step != 0:
        t1, t2 = (-half - start) / step, (half - start) / step
        return min(t1, t2), max(t1, t2)
    if abs(start) < half:
        return -np.inf, np.inf
    return np.inf, -np.inf


@_inline
def _placed(sx, sy, sz, ex, ey, ez, t, nx, ny, nz):
    """``_placed``: the end brought back along the normal onto the plane that touches the solid
    at the entry, a skin beyond."""
    depth = _dot(ex - (sx + t * (ex - sx)), ey - (sy + t * (ey - sy)), ez - (sz + t * (ez - sz)), nx, ny, nz)
    return ex - (depth - SKIN) * nx, ey - (depth - SKIN) * ny, ez - (depth - SKIN) * nz


@_inline
def _nearest_on_axis(px, py, pz, rec, at):
    """A capsule's ``_nearest_on_axis``."""
    ax, ay, az = rec[at + 3] - rec[at], rec[at + 4] - rec[at + 1], rec[at + 5] - rec[at + 2]
    length2 = _dot(ax, ay, az, ax, ay, az)
    s = 0.0
    if length2 > 0:
        s = min(max(_dot(px - rec[at], py - rec[at + 1], pz - rec[at + 2], ax, ay, az) / length2, 0.0), 1.0)
    return rec[at] + s * ax, rec[at + 1] + s * ay, rec[at + 2] + s * az


@_inline
def _box_local(px, py, pz, rec, at):
    """A point relative to a box's centre, along its axes: ``(p - center) @ axes``."""
    ox, oy, oz = px - rec[at], py - rec[at + 1], pz - rec[at + 2]
    m = at + 6
    return (ox * rec[m] + oy * rec[m + 3] + oz * rec[m + 6], ox * rec[m + 1] + oy * rec[m + 4] + oz * rec[m + 7],
            ox * rec[m + 2] + oy * rec[m + 5] + oz * rec[m + 8])


@_inline
def _box_world(lx, ly, lz, rec, at):
    """A vector along a box's axes in the world: ``local @ axes.T``."""
    m = at + 6
    return (lx * rec[m] + ly * rec[m + 1] + lz * rec[m + 2], lx * rec[m + 3] + ly * rec[m + 4] + lz * rec[m + 5],
            lx * rec[m + 6] + ly * rec[m + 7] + lz * rec[m + 8])


@_kernel
def _query(px, py, pz, rec, at):
    """The solid's ``query`` of one point: (signed distance, closest x, y, z, normal x, y, z)."""
    kind, p = rec[at + _KIND], at + _P
    if kind == HALF_PLANE:
        nx, ny, nz = _vec(rec, p + 3)
        d = _dot(px - rec[p], py - rec[p + 1], pz - rec[p + 2], nx, ny, nz)
        return d, px - d * nx, py - d * ny, pz - d * nz, nx, ny, nz
    if kind == SPHERE or kind == CAPSULE:
        if kind == SPHERE:
            cx, cy, cz = _vec(rec, p)
            fx, fy, fz = _UP
            radius = rec[p + 3]
        else:
            cx, cy, cz = _nearest_on_axis(px, py, pz, rec, p)
            fx, fy, fz = _vec(rec, p + 7)
            radius = rec[p + 6]
        ox, oy, oz = px - cx, py - cy, pz - cz
        nx, ny, nz = _unit(ox, oy, oz, fx, fy, fz)
        distance = math.sqrt(ox * ox + oy * oy + oz * oz) - radius
        return distance, cx + radius * nx, cy + radius * ny, cz + radius * nz, nx, ny, nz
    if kind == BOX:
        local = _box_local(px, py, pz, rec, p)
        half = _vec(rec, p + 3)
        outside, face, best = False, 0, -np.inf
        clamped = [0.0, 0.0, 0.0]
        for k in range(3):
            excess = abs(local[k]) - half[k]
            outside |= excess > 0
            if excess > best:
                best, face = excess, k
            clamped[k] = min(max(local[k], -half[k]), half[k])
        if outside:
            ox, oy, oz = local[0] - clamped[0], local[1] - clamped[1], local[2] - clamped[2]
            distance = math.sqrt(ox * ox + oy * oy + oz * oz)
            cl, nl = (clamped[0], clamped[1], clamped[2]), (ox / distance, oy / distance, oz / distance)
        else:
            side = -1.0 if local[face] < 0 else 1.0
            distance = best
            c, n = [local[0], local[1], local[2]], [0.0, 0.0, 0.0]
            c[face], n[face] = side * half[face], side
            cl, nl = (c[0], c[1], c[2]), (n[0], n[1], n[2])
        wx, wy, wz = _box_world(cl[0], cl[1], cl[2], rec, p)
        nx, ny, nz = _box_world(nl[0], nl[1], nl[2], rec, p)
        return distance, rec[p] + wx, rec[p + 1] + wy, rec[p + 2] + wz, nx, ny, nz
    # a cylinder: in the (r, z) half-plane the rectangle [0, R] x [-h, h]
    ax, ay, az = _vec(rec, p + 3)
    radius, half = rec[p + 6], rec[p + 7]
    ox, oy, oz = px - rec[p], py - rec[p + 1], pz - rec[p + 2]
    z = _dot(ox, oy, oz, ax, ay, az)
    rx, ry, rz = ox - z * ax, oy - z * ay, oz - z * az
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    ex, ey, ez = _unit(rx, ry, rz, rec[p + 8], rec[p + 9], rec[p + 10])
    dr, dz = r - radius, abs(z) - half
    if dr > 0 or dz > 0:
        rc, zc = min(r, radius), min(max(z, -half), half)
        out_r, out_z = r - rc, z - zc
        distance = math.hypot(out_r, out_z)
        closest_r, closest_z, n_r, n_z = rc, zc, out_r / distance, out_z / distance
    elif dr > dz:                           # inside, nearer the side than a cap
        distance, closest_r, closest_z, n_r, n_z = dr, radius, z, 1.0, 0.0
    else:
        sign_z = -1.0 if z < 0 else 1.0
        distance, closest_r, closest_z, n_r, n_z = dz, r, sign_z * half, 0.0, sign_z
    return (distance, rec[p] + closest_r * ex + closest_z * ax, rec[p + 1] + closest_r * ey + closest_z * ay,
            rec[p + 2] + closest_r * ez + closest_z * az, n_r * ex + n_z * ax, n_r * ey + n_z * ay,
            n_r * ez + n_z * az)


@_kernel
def _sweep(sx, sy, sz, ex, ey, ez, rec, at):
    """The solid's ``sweep`` of one path: (path fraction, outward normal x, y, z at the entry),
    the fraction inf where it does not enter."""
    kind, p = rec[at + _KIND], at + _P
    dx, dy, dz = ex - sx, ey - sy, ez - sz
    if kind == SPHERE:
        radius = rec[p + 3]
        fx, fy, fz = sx - rec[p], sy - rec[p + 1], sz - rec[p + 2]
        t, _ = _roots(fx, fy, fz, dx, dy, dz, radius)
        if not (_dot(fx, fy, fz, fx, fy, fz) >= radius**2 and 0.0 <= t <= 1.0):
            return np.inf, 0.0, 0.0, 0.0
        return (t, (sx + t * dx - rec[p]) / radius, (sy + t * dy - rec[p + 1]) / radius,
                (sz + t * dz - rec[p + 2]) / radius)
    if kind == CAPSULE:
        radius = rec[p + 6]
        t = min(_roots(sx - rec[p], sy - rec[p + 1], sz - rec[p + 2], dx, dy, dz, radius)[0],
                _roots(sx - rec[p + 3], sy - rec[p + 4], sz - rec[p + 5], dx, dy, dz, radius)[0])
        ax, ay, az = rec[p + 3] - rec[p], rec[p + 4] - rec[p + 1], rec[p + 5] - rec[p + 2]
        length = math.sqrt(ax * ax + ay * ay + az * az)
        if length > 0:
            ux, uy, uz = ax / length, ay / length, az / length
            fx, fy, fz = sx - rec[p], sy - rec[p + 1], sz - rec[p + 2]
            fu, du = _dot(fx, fy, fz, ux, uy, uz), _dot(dx, dy, dz, ux, uy, uz)
            side, _ = _roots(fx - fu * ux, fy - fu * uy, fz - fu * uz, dx - du * ux, dy - du * uy, dz - du * uz,
                             radius)
            w = side if math.isfinite(side) else 0.0
            along = _dot(fx + w * dx, fy + w * dy, fz + w * dz, ux, uy, uz)
            if 0 <= along <= length:
                t = min(t, side)
        cx, cy, cz = _nearest_on_axis(sx, sy, sz, rec, p)
        if not (_dot(sx - cx, sy - cy, sz - cz, sx - cx, sy - cy, sz - cz) >= radius**2 and 0.0 <= t <= 1.0):
            return np.inf, 0.0, 0.0, 0.0
        qx, qy, qz = sx + t * dx, sy + t * dy, sz + t * dz
        cx, cy, cz = _nearest_on_axis(qx, qy, qz, rec, p)
        nx, ny, nz = _unit(qx - cx, qy - cy, qz - cz, _UP[0], _UP[1], _UP[2])
        return t, nx, ny, nz
    if kind == BOX:
        local = _box_local(sx, sy, sz, rec, p)
        m = p + 6
        step = (dx * rec[m] + dy * rec[m + 3] + dz * rec[m + 6], dx * rec[m + 1] + dy * rec[m + 4] + dz * rec[m + 7],
                dx * rec[m + 2] + dy * rec[m + 5] + dz * rec[m + 8])
        face, t, leave, outside = 0, -np.inf, np.inf, False
        for k in range(3):
            half = rec[p + 3 + k]
            enter, out = _slab(local[k], step[k], half)
            if enter > t:
                t, face = enter, k
            leave = min(leave, out)
            outside |= abs(local[k]) >= half
        if not (outside and 0.0 <= t <= 1.0 and t < leave):
            return np.inf, 0.0, 0.0, 0.0
        sign = -1.0 if step[face] > 0 else (1.0 if step[face] < 0 else 0.0)
        n = [0.0, 0.0, 0.0]
        n[face] = sign
        nx, ny, nz = _box_world(n[0], n[1], n[2], rec, p)
        return t, nx, ny, nz
    # a cylinder: inside the slab of its caps and the infinite cylinder at once
    ax, ay, az = _vec(rec, p + 3)
    radius, half = rec[p + 6], rec[p + 7]
    fx, fy, fz = sx - rec[p], sy - rec[p + 1], sz - rec[p + 2]
    z, dzz = _dot(fx, fy, fz, ax, ay, az), _dot(dx, dy, dz, ax, ay, az)
    cap_enter, cap_leave = _slab(z, dzz, half)
    rx, ry, rz = fx - z * ax, fy - z * ay, fz - z * az
    qx, qy, qz = dx - dzz * ax, dy - dzz * ay, dz - dzz * az
    within = _dot(rx, ry, rz, rx, ry, rz) < radius**2
    if _dot(qx, qy, qz, qx, qy, qz) == 0:         # moving along the axis: inside or not, all along
        side_enter, side_leave = (-np.inf, np.inf) if within else (np.inf, -np.inf)
    else:
        side_enter, side_leave = _roots(rx, ry, rz, qx, qy, qz, radius)
    through_cap = cap_enter >= side_enter
    t = cap_enter if through_cap else side_enter
    outside = abs(z) >= half or not within
    if not (outside and 0.0 <= t <= 1.0 and t < min(cap_leave, side_leave)):
        return np.inf, 0.0, 0.0, 0.0
    if through_cap:
        sign = -1.0 if dzz > 0 else (1.0 if dzz < 0 else 0.0)
        return t, sign * ax, sign * ay, sign * az
    nx, ny, nz = _unit(rx + t * qx, ry + t * qy, rz + t * qz, rec[p + 8], rec[p + 9], rec[p + 10])
    return t, nx, ny, nz


@_kernel
def _test(start, x, i, rec, at, settled):
    """Point i's path from ``start`` to ``x`` against the solid at ``at``: (what it found, where
    to put the point x, y, z, outward normal x, y, z, path fraction, clearance: a lower bound on
    how far the end is from the half-plane, -inf for a solid, whose box bounds it)."""
    sx, sy, sz, ex, ey, ez = start[i, 0], start[i, 1], start[i, 2], x[i, 0], x[i, 1], x[i, 2]
    if rec[at + _KIND] == HALF_PLANE:
        distance, cx, cy, cz, nx, ny, nz = _query(ex, ey, ez, rec, at)
        if distance < 0:
            return INSIDE, cx, cy, cz, nx, ny, nz, 1.0, -np.inf
        return NONE, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, distance * (1 - 1e-9)
    t, nx, ny, nz = _sweep(sx, sy, sz, ex, ey, ez, rec, at)
    if math.isfinite(t):
        px, py, pz = _placed(sx, sy, sz, ex, ey, ez, t, nx, ny, nz)
        return ENTERED, px, py, pz, nx, ny, nz, t, -np.inf
    distance, cx, cy, cz, nx, ny, nz = _query(ex, ey, ez, rec, at)
    if distance < 0:
        skin = rec[at + _SKIN]
        return INSIDE, cx + skin * nx, cy + skin * ny, cz + skin * nz, nx, ny, nz, 1.0, -np.inf
    return NONE, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -np.inf


@_kernel
def _respond(i, px, py, pz, nx, ny, nz, start, x, v, dt, friction):
    """``Contacts._respond`` for point i and a solid that does not move: put the point at p,
    remove its velocity into the solid (outward normal n), take Coulomb friction off its
    sliding and move it with the velocity friction took; a point friction stops ends where it
    began the step, along the surface."""
    vx, vy, vz = v[i, 0], v[i, 1], v[i, 2]
    normal_speed = _dot(vx, vy, vz, nx, ny, nz)
    stopped = -min(normal_speed, 0.0)
    vx, vy, vz = vx + stopped * nx, vy + stopped * ny, vz + stopped * nz
    slip_x = slip_y = slip_z = 0.0
    stuck = False
    if friction > 0:
        along = normal_speed + stopped
        tx, ty, tz = vx - along * nx, vy - along * ny, vz - along * nz
        speed = math.sqrt(tx * tx + ty * ty + tz * tz)
        keep = min(max(1.0 - friction * stopped / max(speed, 1e-300), 0.0), 1.0)
        slip_x, slip_y, slip_z = (keep - 1.0) * tx, (keep - 1.0) * ty, (keep - 1.0) * tz
        vx, vy, vz = vx + slip_x, vy + slip_y, vz + slip_z
        stuck = keep == 0.0 and stopped > 0.0
    v[i, 0], v[i, 1], v[i, 2] = vx, vy, vz
    x[i, 0], x[i, 1], x[i, 2] = px + slip_x * dt, py + slip_y * dt, pz + slip_z * dt
    if stuck:
        dx, dy, dz = x[i, 0] - start[i, 0], x[i, 1] - start[i, 1], x[i, 2] - start[i, 2]
        across = _dot(dx, dy, dz, nx, ny, nz)
        x[i, 0], x[i, 1], x[i, 2] = x[i, 0] - (dx - across * nx), x[i, 1] - (dy - across * ny), x[i, 2] - (
            dz - across * nz)


@_inline
def _meets(start, x, i, boxes, s):
    """Whether the box of point i's path meets ``boxes[s]``, without branches."""
    meets = True
    for d in range(3):
        a, b = start[i, d], x[i, d]
        meets &= (min(a, b) <= boxes[s, 3 + d]) & (max(a, b) >= boxes[s, d])
    return meets


@_inline
def _first_pass_points(start, x, v, dt, points, first, last, rec, lay, boxes, placed_by, met, clearance, anchor,
                       growth):
    """The first pass over ``points[first:last]`` (as :mod:`sim2d.shape_kernels`' in 2D): each
    point goes to the solid its path met first, and is marked in ``met`` if any met it; a
    point is tested only if its path's ends are near enough its ``anchor`` to use up its
    ``clearance`` from still obstacles (its first column: see
    :mod:`sim3d.core.compiled_contact`; 3D solids never move), and gets both anew."""
    for c in range(first, last):
        i = points[c]
        start_away = abs(start[i, 0] - anchor[i, 0]) + abs(start[i, 1] - anchor[i, 1]) + abs(start[i, 2] - anchor[i, 2])
        end_away = abs(x[i, 0] - anchor[i, 0]) + abs(x[i, 1] - anchor[i, 1]) + abs(x[i, 2] - anchor[i, 2])
        if clearance[i, 0] - (max(start_away, end_away) * (1 + 1e-9) + 1e-300) > 0.0:
            continue
        best, chosen, clear = np.inf, -1, np.inf
        bx = by = bz = bnx = bny = bnz = 0.0
        for s in range(lay.shape[0]):
            if not _meets(start, x, i, boxes, s):
                clear = min(clear, max(boxes[s, 0] - x[i, 0], x[i, 0] - boxes[s, 3], boxes[s, 1] - x[i, 1],
                                       x[i, 1] - boxes[s, 4], boxes[s, 2] - x[i, 2], x[i, 2] - boxes[s, 5]))
                continue
            kind, px, py, pz, nx, ny, nz, t, solid_clear = _test(start, x, i, rec, lay[s, 0], False)
            clear = min(clear, solid_clear)
            if kind != NONE:
                met[i] = True
                if t < best:
                    best, chosen, bx, by, bz, bnx, bny, bnz = t, s, px, py, pz, nx, ny, nz
        if chosen >= 0:
            _respond(i, bx, by, bz, bnx, bny, bnz, start, x, v, dt, rec[lay[chosen, 0] + _FRICTION])
            placed_by[i] = chosen
        clearance[i, 0] = -np.inf if met[i] else clear * (1 - 1e-9)
        anchor[i, 0], anchor[i, 1], anchor[i, 2] = x[i, 0], x[i, 1], x[i, 2]


@njit(cache=True, error_model="numpy", parallel=True)
def first_pass_parallel(start, x, v, dt, points, rec, lay, boxes, placed_by, met, clearance, anchor, growth):
    """The first pass in :data:`~sim3d.core.compiled_contact.CHUNKS` parallel chunks, each of
    every CHUNKS-th block of points."""
    blocks = (points.size + BLOCK - 1) // BLOCK
    for c in prange(CHUNKS):
        for b in range(c, blocks, CHUNKS):
            _first_pass_points(start, x, v, dt, points, b * BLOCK, min((b + 1) * BLOCK, points.size), rec, lay,
                               boxes, placed_by, met, clearance, anchor, growth)


@_kernel
def first_pass_serial(start, x, v, dt, points, rec, lay, boxes, placed_by, met, clearance, anchor, growth):
    """The first pass, in one thread."""
    _first_pass_points(start, x, v, dt, points, 0, points.size, rec, lay, boxes, placed_by, met, clearance, anchor,
                       growth)


@_kernel
def settle_all(start, x, v, dt, rec, lay, boxes, order, passes, placed_by, met):
    """The passes after the first (``Contacts._settle``), over the points the last one moved, up
    to ``passes`` in all, each solid in the settling ``order``; leaves ``met`` all False."""
    moved = np.flatnonzero(met)
    met[moved] = False                      # from now on, the points touched in a pass
    for _ in range(passes - 1):
        if moved.size == 0 or lay.shape[0] == 1:
            break
        for s in order:
            at = lay[s, 0]
            for i in moved:
                if placed_by[i] == s or not _meets(start, x, i, boxes, s):
                    continue
                kind, px, py, pz, nx, ny, nz, _, _ = _test(start, x, i, rec, at, True)
                if kind != NONE:
                    _respond(i, px, py, pz, nx, ny, nz, start, x, v, dt, rec[at + _FRICTION])
                    placed_by[i] = s
                    met[i] = True
        moved = moved[met[moved]]           # the points touched (all among those moved), in order
        met[moved] = False
