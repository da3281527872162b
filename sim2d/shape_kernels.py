"""The contact passes against pymunk shapes, compiled (backend ``"numba"``): :mod:`sim2d.rigid`'s
numpy geometry, point by point.

For each shape, the test is what the contact constraint does with its numpy methods
(:meth:`sim3d.core.constraints.Contacts._touching`): cull the paths by the shape's box over
the step, find where each path first enters the shape (cut into the pieces of the body's
turn), place the points that entered, and find the points that end inside without having
entered along their path; the response is ``Contacts._respond``'s. The arithmetic is the
numpy methods', in the same order, so the two agree to round-off (the tests hold them to it).
What it saves is the numpy calls, a few dozen a shape and pass, which cost more than the
arithmetic on a cloth of 64 x 64 points. Where no shape is on a free body, a step's whole
contact is :func:`first_pass_serial` (or :func:`first_pass_parallel`) and :func:`settle_all`,
called by :class:`sim3d.core.compiled_contact.CompiledPasses`; where one is, the passes stay
in Python and each one's swept test of all shapes is one call of :func:`sweep`. A path whose
end is farther from the shape's core than its radius, skin and length together is not tested
further: it can neither enter nor end inside.

A shape is one flat record (:class:`ShapeRecord`): a header, its edges, its walls, its vertices
and the body's poses over the step, rows ``(x, y, r00, r01, r10, r11)`` (position and rotation
matrix) at the start, at the end of each piece of its turn, the last at the end. The passes
are :mod:`sim3d.solid_kernels`' in two dimensions (numba caches a pass only with its test
fixed, so each front end compiles its own).
"""

import math

import numpy as np

from sim3d.core.compiled_contact import BLOCK, CHUNKS, ENTERED, INSIDE, NONE, CompiledPasses, records
from sim3d.core.kernels import njit, prange

__all__ = ["ShapeRecord", "compiled_passes", "first_pass_parallel", "first_pass_serial", "settle_all", "sweep"]

# a shape's numbers (floats), at the start of its record: its skin, radius, whether it has an
# inside and a normal to fall back on; its friction, whether it moves, its body's velocity,
# angular velocity and centre of gravity
_SKIN, _RADIUS, _SOLID, _FALLBACK, _FRICTION, _MOVING, _VX, _VY, _OMEGA, _GX, _GY = range(11)
_HEADER = 11
# its layout (ints): where its parts start in the records, and how many of each
_AT, _EDGES, _EDGE_COUNT, _WALLS, _WALL_COUNT, _VERTICES, _VERTEX_COUNT, _POSES, _PIECES = range(9)

_kernel = njit(cache=True, error_model="numpy")
# The small helpers are inlined where they are called: a call of a compiled function counts the
# references to the arrays it is passed, which costs more than the arithmetic of a point. A
# point's whole test (_test) and response (_respond) are compiled once and called: inlined into
# every pass they made a scene's first step compile for 34 s instead of 22 (then cached), for
# 15 to 40 % less contact time at 256 x 256.
_inline = njit(cache=True, error_model="numpy", inline="always")


class ShapeRecord:
    """One shape's record for the kernels: its numbers (floats) and its layout (ints), the part
    that never changes (the geometry, :class:`sim2d.rigid._Geometry`: edges with their start,
    end, outward normal and squared length; walls, the straight parts of its boundary, in
    :meth:`~sim2d.rigid._Geometry._walls`' order; vertices) made once, the rest written in
    place each step (:meth:`update`); ``version`` counts the updates (a
    :class:`sim3d.core.compiled_contact.Record`)."""

    #: the columns of the layout that are positions in the numbers
    POSITIONS = (_AT, _EDGES, _WALLS, _VERTICES, _POSES)

    def __init__(self, geometry, skin: float, friction: float):
        edges = np.column_stack([geometry.start, geometry.end, geometry.normals, geometry.edge_length2])
        walls = np.array([[*a, *b, *n] for a, b, n in geometry._walls()], float).reshape(-1, 6)
        header = np.zeros(_HEADER)
        header[[_SKIN, _RADIUS, _SOLID, _FALLBACK, _FRICTION]] = (
            skin, geometry.radius, geometry.solid_core, geometry.solid_core or np.any(geometry.edge_length2), friction)
        self._static = np.concatenate([header, edges.ravel(), walls.ravel(),
                                       np.asarray(geometry.vertices, float).ravel()])
        at_walls = _HEADER + 7 * len(edges)
        at_vertices = at_walls + 6 * len(walls)
        self.layout = np.array([0, _HEADER, len(edges), at_walls, len(walls), at_vertices, len(geometry.vertices),
                                at_vertices + 2 * len(geometry.vertices), -1], np.int64)
        self.numbers, self.version, self.moving = None, 0, False
        self.box = np.zeros(4)              # over the step: low x, y, high x, y

    def update(self, poses, low, high, motion=None) -> "ShapeRecord":
        """This step's: the body's poses over it (position (2,), rotation (2, 2)) at its start,
        at the end of each piece of its turn and at its end; the shape's box over it (low,
        high); for a body that moves, ``motion``: (velocity (2,) [m/s], angular velocity
        [rad/s], centre of gravity (2,) [m])."""
        if len(poses) - 1 != self.layout[_PIECES]:
            self.layout[_PIECES] = len(poses) - 1
            self.numbers = np.concatenate([self._static, np.zeros(6 * len(poses))])
        rec = self.numbers
        self.box[:2], self.box[2:] = low, high
        if motion is not None:
            (rec[_VX], rec[_VY]), rec[_OMEGA], (rec[_GX], rec[_GY]) = motion
            rec[_MOVING], self.moving = 1.0, True
        at = self.layout[_POSES]
        for (x, y), r in poses:
            rec[at:at + 6] = x, y, r[0, 0], r[0, 1], r[1, 0], r[1, 1]
            at += 6
        self.version += 1
        return self


@_inline
def _query(qx, qy, rec, lay, s):
    """``_Geometry.query`` of one point in the shape's frame: (signed distance, closest x, y,
    normal x, y)."""
    at, edges, k = lay[s, _AT], lay[s, _EDGES], lay[s, _EDGE_COUNT]
    radius = rec[at + _RADIUS]
    best, j = np.inf, 0
    nearest_x = nearest_y = offset_x = offset_y = 0.0
    for edge in range(k):
        e = edges + 7 * edge
        sx, sy = rec[e], rec[e + 1]
        ex, ey = rec[e + 2] - sx, rec[e + 3] - sy
        wx, wy = qx - sx, qy - sy
        u = min(max((wx * ex + wy * ey) / max(rec[e + 6], 1e-300), 0.0), 1.0)
        px, py = sx + u * ex, sy + u * ey
        ox, oy = qx - px, qy - py
        d2 = ox * ox + oy * oy
        if d2 < best:
            best, j = d2, edge
            nearest_x, nearest_y, offset_x, offset_y = px, py, ox, oy
    distance = math.sqrt(best)
    if distance > 0:
        scale = max(distance, 1e-300)
        nx, ny = offset_x / scale, offset_y / scale
    elif rec[at + _FALLBACK]:
        nx, ny = rec[edges + 7 * j + 4], rec[edges + 7 * j + 5]
    else:
        nx, ny = 0.0, 1.0
    cx, cy = nearest_x, nearest_y
    if rec[at + _SOLID]:
        deepest, depth, inside = 0, -np.inf, True
        for edge in range(k):
            e = edges + 7 * edge
            plane = (qx - rec[e]) * rec[e + 4] + (qy - rec[e + 1]) * rec[e + 5]
            if plane >= 0:
                inside = False
                break
            if plane > depth:
                depth, deepest = plane, edge
        if inside:
            distance = depth
            nx, ny = rec[edges + 7 * deepest + 4], rec[edges + 7 * deepest + 5]
            cx, cy = qx - depth * nx, qy - depth * ny
    return distance - radius, cx + radius * nx, cy + radius * ny, nx, ny


@_inline
def _may_be_inside(qx, qy, rec, lay, s):
    """False only where :func:`_query` would find the point outside: it is farther from the
    core than the radius (by a margin over round-off) and not inside a polygon's planes."""
    at, edges, k = lay[s, _AT], lay[s, _EDGES], lay[s, _EDGE_COUNT]
    radius = rec[at + _RADIUS]
    if rec[at + _SOLID]:
        height = -np.inf            # above the polygon's planes: at least this far from its core
        for edge in range(k):
            e = edges + 7 * edge
            height = max(height, (qx - rec[e]) * rec[e + 4] + (qy - rec[e + 1]) * rec[e + 5])
        if height < 0:
            return True
        if height > radius * (1 + 1e-9):
            return False
    if radius == 0:
        return False
    reach2 = radius * radius * (1 + 1e-9)
    for edge in range(k):
        e = edges + 7 * edge
        sx, sy = rec[e], rec[e + 1]
        ex, ey = rec[e + 2] - sx, rec[e + 3] - sy
        wx, wy = qx - sx, qy - sy
        u = 0.0 if rec[e + 6] == 0 else min(max((wx * ex + wy * ey) / rec[e + 6], 0.0), 1.0)
        ox, oy = qx - (sx + u * ex), qy - (sy + u * ey)
        if ox * ox + oy * oy < reach2:
            return True
    return False


@_inline
def _core_distance(qx, qy, rec, lay, s):
    """A lower bound on the distance from q (the shape's frame) to the shape's core (its
    polygon, segment or centre, before the radius grows it): the height above an edge's line
    (a polygon's, or a segment's on either side; negative inside a polygon), or the distance
    to a circle's centre."""
    at, edges, k = lay[s, _AT], lay[s, _EDGES], lay[s, _EDGE_COUNT]
    if k == 1 and rec[edges + 6] == 0:                  # a circle: its core is a point
        ox, oy = qx - rec[edges], qy - rec[edges + 1]
        return math.sqrt(ox * ox + oy * oy)
    solid = rec[at + _SOLID]
    bound = -np.inf
    for edge in range(k):
        e = edges + 7 * edge
        if rec[e + 6] == 0:
            continue
        height = (qx - rec[e]) * rec[e + 4] + (qy - rec[e + 1]) * rec[e + 5]
        bound = max(bound, height if solid else abs(height))
    return bound


@_inline
def _first_entry(sx, sy, ex, ey, rec, lay, s, settled, ends):
    """``_Geometry.first_entry`` of one path s -> e: (t, normal x, y), t inf if it does not enter."""
    at, walls, vertices = lay[s, _AT], lay[s, _WALLS], lay[s, _VERTICES]
    skin, radius = rec[at + _SKIN], rec[at + _RADIUS]
    dx, dy = ex - sx, ey - sy
    best, nx, ny = np.inf, 0.0, 0.0
    for w in range(lay[s, _WALL_COUNT]):
        o = walls + 6 * w
        ax, ay, bx, by, wx, wy = rec[o], rec[o + 1], rec[o + 2], rec[o + 3], rec[o + 4], rec[o + 5]
        before = (sx - ax) * wx + (sy - ay) * wy
        after = (ex - ax) * wx + (ey - ay) * wy
        if settled:
            crossing = before >= 0.5 * skin and after < 0
        else:
            crossing = before >= -0.5 * skin and after < (skin if ends else 0.0) and after < before
        if not crossing:
            continue
        t = min(max(max(before, 0.0) / (before - after), 0.0), 1.0)
        fx, fy = bx - ax, by - ay
        u = ((sx + t * dx - ax) * fx + (sy + t * dy - ay) * fy) / (fx * fx + fy * fy)
        if u >= 0 and u <= 1 and t < best:
            best, nx, ny = t, wx, wy
    if radius > 0:
        a2 = dx * dx + dy * dy
        for c in range(lay[s, _VERTEX_COUNT]):
            ox, oy = sx - rec[vertices + 2 * c], sy - rec[vertices + 2 * c + 1]
            b2 = dx * ox + dy * oy
            c2 = ox * ox + oy * oy - radius * radius
            discriminant = b2 * b2 - a2 * c2
            if c2 >= 0 and discriminant >= 0 and a2 > 0:
                t = (-b2 - math.sqrt(max(discriminant, 0.0))) / a2
                if t >= 0 and t <= 1 and t < best:
                    best = t
                    nx, ny = (ox + t * dx) / radius, (oy + t * dy) / radius
    return best, nx, ny


@_inline
def _to_body(x, y, rec, pose):
    """World point (x, y) in the frame of the pose at ``pose``: ``(q - position) @ rotation``."""
    rx, ry = x - rec[pose], y - rec[pose + 1]
    return rx * rec[pose + 2] + ry * rec[pose + 4], rx * rec[pose + 3] + ry * rec[pose + 5]


@_inline
def _to_world(x, y, rec, pose, translate):
    """Body-frame (x, y) of the pose at ``pose`` in the world: ``q @ rotation.T (+ position)``."""
    wx, wy = x * rec[pose + 2] + y * rec[pose + 3], x * rec[pose + 4] + y * rec[pose + 5]
    if translate:
        return wx + rec[pose], wy + rec[pose + 1]
    return wx, wy


@_inline
def _first_entry_turning(x0, y0, x1, y1, sx, sy, ex, ey, rec, lay, s, settled):
    """Where the path (x0, y0) -> (x1, y1), from s to e in the body's frame, first enters the
    shape over a turn cut into ``pieces``, each taken as straight in the body's frame:
    (path fraction, normal x, y, entry point x, y in the body's frame at the end), as
    ``ShapeObstacle._first_entry`` finds it."""
    poses, pieces = lay[s, _POSES], lay[s, _PIECES]
    bx, by = sx, sy
    for k in range(pieces):
        if k + 1 == pieces:
            ax, ay = ex, ey
        else:
            f = (k + 1) / pieces
            ax, ay = _to_body(x0 + f * (x1 - x0), y0 + f * (y1 - y0), rec, poses + 6 * (k + 1))
        t, nx, ny = _first_entry(bx, by, ax, ay, rec, lay, s, settled, k + 1 == pieces)
        if math.isfinite(t):
            return (k + t) / pieces, nx, ny, bx + t * (ax - bx), by + t * (ay - by)
        bx, by = ax, ay
    return np.inf, 0.0, 0.0, 0.0, 0.0


@_kernel
def _test(x0, y0, x1, y1, rec, lay, s, settled):
    """One path (x0, y0) -> (x1, y1) whose box meets the shape's box over the step, against the
    shape s of the records (rec, lay): (what it
    found: NONE, ENTERED or INSIDE; where to put the point x, y; outward normal x, y; path
    fraction), as ``Contacts._touching`` finds it; and how far the end is from where the shape
    would catch a point (a lower bound, -inf if not known).

    A path whose end is farther from the shape's core than the radius, the skin and the path's
    length together neither enters the shape nor ends inside or within its skin: the distance
    to the core changes no faster than the point moves."""
    at, poses, pieces = lay[s, _AT], lay[s, _POSES], lay[s, _PIECES]
    last = poses + 6 * pieces
    skin = rec[at + _SKIN]
    sx, sy = _to_body(x0, y0, rec, poses)
    ex, ey = _to_body(x1, y1, rec, last)
    clear = -np.inf
    if pieces == 1:
        clear = (_core_distance(ex, ey, rec, lay, s) - rec[at + _RADIUS] - skin) * (1 - 1e-9)
        if clear > (abs(ex - sx) + abs(ey - sy)) * (1 + 1e-9) + 1e-300:
            return NONE, 0.0, 0.0, 0.0, 0.0, 0.0, clear
        t, nx, ny = _first_entry(sx, sy, ex, ey, rec, lay, s, settled, True)
        px, py = sx + t * (ex - sx), sy + t * (ey - sy)
    else:
        t, nx, ny, px, py = _first_entry_turning(x0, y0, x1, y1, sx, sy, ex, ey, rec, lay, s, settled)
    # a path that starts inside is pushed out, not caught (the full query only where it may)
    if math.isfinite(t) and (not _may_be_inside(sx, sy, rec, lay, s) or _query(sx, sy, rec, lay, s)[0] >= 0):
        depth = (ex - px) * nx + (ey - py) * ny
        qx, qy = _to_world(ex - (depth - skin) * nx, ey - (depth - skin) * ny, rec, last, True)
        mx, my = _to_world(nx, ny, rec, last, False)
        return ENTERED, qx, qy, mx, my, t, clear
    if not _may_be_inside(ex, ey, rec, lay, s):
        return NONE, 0.0, 0.0, 0.0, 0.0, 0.0, clear
    distance, cx, cy, mx, my = _query(ex, ey, rec, lay, s)
    if distance >= 0:
        return NONE, 0.0, 0.0, 0.0, 0.0, 0.0, clear
    wx, wy = _to_world(cx, cy, rec, last, True)
    mx, my = _to_world(mx, my, rec, last, False)
    return INSIDE, wx + skin * mx, wy + skin * my, mx, my, 1.0, clear


@_inline
def _meets(x0, y0, x1, y1, boxes, s):
    """Whether the box of the path (x0, y0) -> (x1, y1) meets shape s's box over the step,
    without branches (taken for every point and shape, they cost more than the comparisons)."""
    return ((min(x0, x1) <= boxes[s, 2]) & (max(x0, x1) >= boxes[s, 0]) & (min(y0, y1) <= boxes[s, 3])
            & (max(y0, y1) >= boxes[s, 1]))


@_kernel
def _test_points(start, end, points, rec, lay, boxes, settled, found):
    """Test ``points`` against every shape, writing what each found into ``found`` (rows: shape,
    kind, point, placed x, y, normal x, y, when), as many as it has room for; returns how many
    there were (more than its room: some not written)."""
    total, room = 0, found.shape[1]
    for i in points:
        x0, y0, x1, y1 = start[i, 0], start[i, 1], end[i, 0], end[i, 1]
        for s in range(lay.shape[0]):
            if not _meets(x0, y0, x1, y1, boxes, s):
                continue
            kind, px, py, nx, ny, t, _ = _test(x0, y0, x1, y1, rec, lay, s, settled)
            if kind == NONE:
                continue
            if total < room:
                found[0, total], found[1, total], found[2, total], found[3, total] = s, kind, i, px
                found[4, total], found[5, total], found[6, total], found[7, total] = py, nx, ny, t
            total += 1
    return total


@_kernel
def _grouped(found, total, shapes):
    """The ``total`` entries found, by shape, within a shape the entered points then those
    inside, each in the order of the points (a stable counting sort): (points, where to put
    them (h, 2), outward normals (h, 2), path fractions), and where each shape's entries start
    (shapes + 1,)."""
    starts = np.zeros(2 * shapes + 1, np.int64)
    for e in range(total):
        starts[2 * int(found[0, e]) + int(found[1, e])] += 1     # the group 2 s + kind - 1, counted one on
    for g in range(2 * shapes):
        starts[g + 1] += starts[g]
    fill = starts[:-1].copy()
    point, placed, normal, when = np.empty(total, np.int64), np.empty((total, 2)), np.empty((total, 2)), np.empty(total)
    for e in range(total):
        g = 2 * int(found[0, e]) + int(found[1, e]) - 1
        k = fill[g]
        fill[g] += 1
        point[k], placed[k, 0], placed[k, 1] = int(found[2, e]), found[3, e], found[4, e]
        normal[k, 0], normal[k, 1], when[k] = found[5, e], found[6, e], found[7, e]
    return point, placed, normal, when, starts[::2].copy()


@_kernel
def _respond(i, s, px, py, nx, ny, start, x, v, dt, rec, lay):
    """``Contacts._respond`` for point i and shape s (not a free body's): put the point at
    (px, py), remove its velocity into the shape relative to the shape's surface (outward
    normal (nx, ny)), take Coulomb friction off its sliding, and move it with the velocity
    friction took; a point friction stops ends where it began the step relative to the shape
    (carried with a moving body), along its surface."""
    at = lay[s, _AT]
    moving = rec[at + _MOVING] != 0
    sx = sy = 0.0
    if moving:      # the body's velocity at the point: v + w x (p - centre of gravity)
        w = rec[at + _OMEGA]
        sx, sy = rec[at + _VX] + w * -(py - rec[at + _GY]), rec[at + _VY] + w * (px - rec[at + _GX])
    rx, ry = v[i, 0] - sx, v[i, 1] - sy
    normal_speed = rx * nx + ry * ny
    stopped = -min(normal_speed, 0.0)
    rx, ry = rx + stopped * nx, ry + stopped * ny
    slip_x = slip_y = 0.0
    stuck = False
    friction = rec[at + _FRICTION]
    if friction > 0:
        tx, ty = rx - (normal_speed + stopped) * nx, ry - (normal_speed + stopped) * ny
        speed = math.sqrt(tx * tx + ty * ty)
        keep = min(max(1.0 - friction * stopped / max(speed, 1e-300), 0.0), 1.0)
        slip_x, slip_y = (keep - 1.0) * tx, (keep - 1.0) * ty
        rx, ry = rx + slip_x, ry + slip_y
        stuck = keep == 0.0 and stopped > 0.0
    v[i, 0], v[i, 1] = rx + sx, ry + sy
    x[i, 0], x[i, 1] = px + slip_x * dt, py + slip_y * dt
    if stuck:
        ox, oy = start[i, 0], start[i, 1]
        if moving:                  # where a point fixed to the body at the start is at the end
            poses = lay[s, _POSES]
            bx, by = _to_body(ox, oy, rec, poses)
            ox, oy = _to_world(bx, by, rec, poses + 6 * lay[s, _PIECES], True)
        dx, dy = x[i, 0] - ox, x[i, 1] - oy
        across = dx * nx + dy * ny
        x[i, 0], x[i, 1] = x[i, 0] - (dx - across * nx), x[i, 1] - (dy - across * ny)


@_inline
def _first_pass_points(start, x, v, dt, points, first, last, rec, lay, boxes, placed_by, met, clearance, anchor,
                       growth):
    """The first pass over ``points[first:last]``: each point goes to the shape its path met
    first (the first of them where two met it at once), and is marked in ``met`` if any met it.

    A point is tested only if its path may reach where a shape could catch it: its
    ``clearance`` (how far it was from there, at ``anchor``, when last tested: from the shapes
    that stay still, and from those that move plus their boxes' growth over the run then)
    less how far its path's ends are from ``anchor`` must not pass 0 (still shapes) or
    ``growth`` (moving ones: their boxes' growth over the run now). Whatever moved the point
    since (a step, self-collision, a hand), the path is no further from ``anchor`` than its
    ends are. The points it tests get both anew."""
    for c in range(first, last):
        i = points[c]
        x0, y0, x1, y1 = start[i, 0], start[i, 1], x[i, 0], x[i, 1]
        ax, ay = anchor[i, 0], anchor[i, 1]
        away = max(abs(x0 - ax) + abs(y0 - ay), abs(x1 - ax) + abs(y1 - ay)) * (1 + 1e-9) + 1e-300
        if clearance[i, 0] - away > 0.0 and clearance[i, 1] - away > growth:
            continue
        best, chosen, still, moving = np.inf, -1, np.inf, np.inf
        bx = by = bnx = bny = 0.0
        for s in range(lay.shape[0]):
            moves = rec[lay[s, _AT] + _MOVING] != 0
            if not _meets(x0, y0, x1, y1, boxes, s):
                clear = max(boxes[s, 0] - x1, x1 - boxes[s, 2], boxes[s, 1] - y1, y1 - boxes[s, 3])
                if moves:
                    moving = min(moving, clear)
                else:
                    still = min(still, clear)
                continue
            kind, px, py, nx, ny, t, shape_clear = _test(x0, y0, x1, y1, rec, lay, s, False)
            if moves:
                moving = -np.inf
            else:
                still = min(still, shape_clear)
            if kind != NONE:
                met[i] = True
                if t < best:
                    best, chosen, bx, by, bnx, bny = t, s, px, py, nx, ny
        if chosen >= 0:
            _respond(i, chosen, bx, by, bnx, bny, start, x, v, dt, rec, lay)
            placed_by[i] = chosen
        if met[i]:
            clearance[i, 0] = clearance[i, 1] = -np.inf
        else:
            clearance[i, 0], clearance[i, 1] = still * (1 - 1e-9), moving * (1 - 1e-9) + growth
        anchor[i, 0], anchor[i, 1] = x1, y1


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
def _settle(start, x, v, dt, moved, rec, lay, boxes, order, placed_by, touched):
    """``Contacts._settle``: one more pass over the points ``moved``, each shape in the settling
    ``order`` looking along their paths as the last pass left them; returns the points it moved
    (``touched``, all False before, is left so)."""
    for s in order:
        for i in moved:
            if placed_by[i] == s:
                continue
            x0, y0, x1, y1 = start[i, 0], start[i, 1], x[i, 0], x[i, 1]
            if not _meets(x0, y0, x1, y1, boxes, s):
                continue
            kind, px, py, nx, ny, t, _ = _test(x0, y0, x1, y1, rec, lay, s, True)
            if kind != NONE:
                _respond(i, s, px, py, nx, ny, start, x, v, dt, rec, lay)
                placed_by[i] = s
                touched[i] = True
    again = moved[touched[moved]]           # the points touched (all among those moved), in order
    touched[again] = False
    return again


@_kernel
def settle_all(start, x, v, dt, rec, lay, boxes, order, passes, placed_by, met):
    """The passes after the first, over the points the last one moved (up to ``passes`` in all);
    leaves ``met`` (the points the first pass met) all False."""
    moved = np.flatnonzero(met)
    met[moved] = False              # from now on, the points touched in a pass
    for _ in range(passes - 1):
        if moved.size == 0 or lay.shape[0] == 1:
            break
        moved = _settle(start, x, v, dt, moved, rec, lay, boxes, order, placed_by, met)


def compiled_passes(obstacles, order) -> CompiledPasses:
    """The contact passes of one run against pymunk shapes (none on a free body), compiled."""
    return CompiledPasses(obstacles, order, lambda shape: shape._record(),
                          (first_pass_serial, first_pass_parallel, settle_all))


_scratch = np.empty(0)


def sweep(start: np.ndarray, end: np.ndarray, points: np.ndarray, shapes, settled: bool) -> list:
    """The swept test of the paths from ``start`` to ``end`` (n, 2) of ``points`` (indices)
    against each of ``shapes`` (their :class:`ShapeRecord`), in one pass over the points: for
    each shape, (points, where to put them, outward normals, path fractions), the points that
    entered it along their path first, then those that end inside it without having entered,
    each in the order of ``points``. Points that meet more than two shapes each on average
    are tested again, with room for them all."""
    global _scratch
    rec, lay, boxes = records(shapes)
    room = 2 * points.size + 16
    while True:
        if _scratch.size < 8 * room:
            _scratch = np.empty(8 * room)
        found = _scratch[:8 * room].reshape(8, room)
        total = _test_points(start, end, points, rec, lay, boxes, settled, found)
        if total <= room:
            break
        room = total
    point, placed, normal, when, starts = _grouped(found, total, len(shapes))
    return [(point[a:b], placed[a:b], normal[a:b], when[a:b]) for a, b in zip(starts[:-1], starts[1:])]
