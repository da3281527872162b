"""Closed objects made of faces (the paper's section 7): a tube and a box, as the matrix ``M`` holds them.

A sheet's springs are the grid's four families of shifts (:mod:`sim3d.core.grid`). A tube and a
box are not sheets: their faces are stitched at seams, so their springs and angular springs
are listed one by one (:class:`~sim3d.core.grid.ExplicitFamily`), made here from the rule the
paper gives inside a face, carried across the seams:

- ``tube``: ``M[i, j]``, the columns wrap around, so ``M[i, cols - 1]`` is a neighbour of
  ``M[i, 0]``; its points start on circles of circumference ``cols * spacing`` around
  ``row_dir``, ``M[0, 0]`` at ``origin`` and ``M[0, 1]`` a step along ``col_dir`` from it.
- ``box``: the points on the surface of a ``rows x cols x layers`` lattice of spacing ``r``,
  node ``(a, b, c)`` at ``origin + r (a row_dir + b col_dir + c (row_dir x col_dir))``, held in
  ``M`` as ``M[c * rows + a, b]`` (the points inside the box are absent). Each of its six
  faces is a grid; a point on an edge has the neighbours it would have if its two faces were
  unfolded flat, and a corner none but its springs.

Springs join each point to its neighbours in a face (the 8 of section 2: along the face's two
axes and its two diagonals); an angular spring sits at each point between opposite
neighbours, in the face or across the seam. Every one starts at rest: its rest length and its
rest bend are the initial shape's (:class:`~sim3d.core.surface.Surface`).
"""

import numpy as np

from .core.grid import SPRING_OFFSETS, ExplicitFamily
from .core.point_sets import box_points
from .core.surface import grid_positions

__all__ = ["box", "box_cells", "cells_of", "surface_of", "tube", "tube_cells"]


def _families(springs: set, angles: list) -> list[ExplicitFamily]:
    """Springs ((p, q, diagonal) flat pairs) and angles ((prev, centre, next, diagonal)) as two
    families: along the axes, and along the diagonals."""
    families = []
    for diagonal in (False, True):
        pairs = np.array(sorted((p, q) for p, q, d in springs if d == diagonal), dtype=np.int64).reshape(-1, 2)
        triples = np.array(sorted((a, c, b) for a, c, b, d in angles if d == diagonal), dtype=np.int64).reshape(-1, 3)
        families.append(ExplicitFamily(diagonal, pairs[:, 0], pairs[:, 1], triples[:, 0], triples[:, 1], triples[:, 2]))
    return families


def _frame(row_dir, col_dir) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """row_dir, col_dir made orthogonal to it, and their cross product: unit vectors."""
    u = np.asarray(row_dir, float) / np.linalg.norm(row_dir)
    v = np.asarray(col_dir, float) - np.dot(col_dir, u) * u
    v /= np.linalg.norm(v)
    return u, v, np.cross(u, v)


def tube(rows: int, cols: int, spacing: float, origin, row_dir, col_dir) -> tuple[np.ndarray, list]:
    """The tube's positions (rows, cols, 3) and its spring families."""
    u, v, w = _frame(row_dir, col_dir)
    radius = cols * spacing / (2 * np.pi)
    theta = 2 * np.pi * np.arange(cols) / cols
    centre = np.asarray(origin, float) + radius * w           # M[0, 0] at origin, M[0, 1] along col_dir
    ring = radius * (np.sin(theta)[:, None] * v - np.cos(theta)[:, None] * w)
    positions = centre + spacing * np.arange(rows)[:, None, None] * u + ring[None]
    flat = lambda i, j: i * cols + j % cols                   # noqa: E731 (the wrap, in one place)
    springs, angles = set(), []
    for di, dj in SPRING_OFFSETS:
        diagonal = di != 0 and dj != 0
        for i in range(rows):
            for j in range(cols):
                if 0 <= i + di < rows:
                    springs.add((flat(i, j), flat(i + di, j + dj), diagonal))
                if 0 <= i - di and i + di < rows:
                    angles.append((flat(i - di, j - dj), flat(i, j), flat(i + di, j + dj), diagonal))
    return positions, _families(springs, angles)


def tube_cells(rows: int, cols: int) -> np.ndarray:
    """The tube's quadrilaterals (n, 4), flat corner indices, the wrapping ones too."""
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(cols), indexing="ij")
    i, j = i.reshape(-1), j.reshape(-1)
    k = (j + 1) % cols
    return np.stack([i * cols + j, i * cols + k, (i + 1) * cols + k, (i + 1) * cols + j], axis=1)


def _box_nodes(rows: int, cols: int, layers: int):
    """The lattice's size, and each node's flat index in M (-1 inside the box)."""
    size = np.array([rows, cols, layers])
    flat = np.arange(layers * rows * cols).reshape(layers, rows, cols).transpose(1, 2, 0)    # (a, b, c)
    on = box_points(rows, cols, layers).reshape(layers, rows, cols).transpose(1, 2, 0)
    return size, np.where(on, flat, -1)


def _faces(size):
    """Each face: (its axis, its side 0 or size - 1, its two in-face axes)."""
    return [(axis, side, [k for k in range(3) if k != axis]) for axis in range(3) for side in (0, size[axis] - 1)]


def box(rows: int, cols: int, layers: int, spacing: float, origin, row_dir, col_dir):
    """The box's positions (layers * rows, cols, 3), which points of M exist, and its spring families."""
    size, index = _box_nodes(rows, cols, layers)
    frame = np.stack(_frame(row_dir, col_dir))                       # rows: the lattice's three axes
    a, b, c = np.meshgrid(np.arange(rows), np.arange(cols), np.arange(layers), indexing="ij")
    where = np.asarray(origin, float) + spacing * np.stack([a, b, c], axis=-1) @ frame
    positions = np.zeros((layers * rows, cols, 3))
    present = np.zeros((layers * rows, cols), bool)
    flat_positions, flat_present = positions.reshape(-1, 3), present.reshape(-1)
    on = index >= 0
    flat_positions[index[on]] = where[on]
    flat_present[index[on]] = True

    def node(p):
        p = np.asarray(p)
        return int(index[tuple(p)]) if np.all(p >= 0) and np.all(p < size) else -1

    faces = _faces(size)
    springs = set()
    for axis, side, (s, t) in faces:
        for p in np.argwhere(on):
            if p[axis] != side:
                continue
            for ds, dt in SPRING_OFFSETS:
                q = p.copy()
                q[s] += ds
                q[t] += dt
                if node(q) >= 0:
                    springs.add((*sorted((node(p), node(q))), ds != 0 and dt != 0))
    angles = []
    for p in np.argwhere(on):
        on_faces = [(axis, side) for axis, side, _ in faces if p[axis] == side]
        for prev, nxt, diagonal in _opposites(p, on_faces, size):
            if node(prev) >= 0 and node(nxt) >= 0:
                angles.append((node(prev), node(p), node(nxt), diagonal))
    return positions, present, _families(springs, angles)


def _opposites(p, on_faces, size):
    """The pairs of opposite neighbours of lattice node ``p`` (prev, next, diagonal), in the
    face it lies on, or across the edge its two faces meet at (unfolded flat); none at a corner."""
    if len(on_faces) == 1:
        axis = on_faces[0][0]
        s, t = [k for k in range(3) if k != axis]
        for ds, dt in SPRING_OFFSETS:
            o = np.zeros(3, dtype=np.int64)
            o[s], o[t] = ds, dt
            yield p - o, p + o, ds != 0 and dt != 0
        return
    if len(on_faces) != 2:
        return
    (axis1, side1), (axis2, side2) = on_faces
    edge = 3 - axis1 - axis2                        # the axis the edge runs along
    e = np.zeros(3, dtype=np.int64)
    e[edge] = 1
    into1 = np.zeros(3, dtype=np.int64)             # into face 1 (whose axis is axis1): along axis2, away from its side
    into1[axis2] = 1 if side2 == 0 else -1
    into2 = np.zeros(3, dtype=np.int64)
    into2[axis1] = 1 if side1 == 0 else -1

    def unfolded(ds, dt):                           # the node at (ds along the edge, dt across: > 0 in face 1)
        return p + ds * e + (dt * into1 if dt > 0 else -dt * into2)

    for ds, dt in SPRING_OFFSETS:
        yield unfolded(-ds, -dt), unfolded(ds, dt), ds != 0 and dt != 0


def box_cells(rows: int, cols: int, layers: int) -> np.ndarray:
    """The box's quadrilaterals (n, 4), flat corner indices, ordered so that the right-hand rule
    gives the outward normal (a positive volume, :mod:`sim3d.pressure`)."""
    size, index = _box_nodes(rows, cols, layers)
    cells = []
    for axis, side, (s, t) in _faces(size):
        for ps in range(size[s] - 1):
            for pt in range(size[t] - 1):
                corners = []
                for ds, dt in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    q = np.zeros(3, dtype=np.int64)
                    q[axis], q[s], q[t] = side, ps + ds, pt + dt
                    corners.append(int(index[tuple(q)]))
                # (s, t, axis) is a right-handed frame when axis, s, t are cyclic; outward is
                # +axis on the far side, -axis on the near one
                cyclic = (s, t) == ((axis + 1) % 3, (axis + 2) % 3)
                cells.append(corners if cyclic == (side != 0) else corners[::-1])
    return np.array(cells, dtype=np.int64)


def surface_of(scene) -> tuple[np.ndarray, list | None]:
    """A scene's initial positions (M's shape, dim) and its explicit spring families (None for a
    sheet, whose springs are the grid's)."""
    if scene.surface == "tube":
        return tube(scene.rows, scene.cols, scene.spacing, scene.origin, scene.row_dir, scene.col_dir)
    if scene.surface == "box":
        positions, _, families = box(scene.rows, scene.cols, scene.layers, scene.spacing, scene.origin,
                                     scene.row_dir, scene.col_dir)
        return positions, families
    return grid_positions(scene.rows, scene.cols, scene.spacing, scene.origin, scene.row_dir, scene.col_dir), None


def cells_of(scene) -> np.ndarray:
    """A scene's quadrilaterals (n, 4), flat corner indices: a sheet's cells whose four corners
    exist, a tube's (the wrapping ones too), a box's (turned outward)."""
    if scene.surface == "tube":
        return tube_cells(scene.rows, scene.cols)
    if scene.surface == "box":
        return box_cells(scene.rows, scene.cols, scene.layers)
    present = scene.point_masks()[0]
    rows, cols = present.shape
    whole = present[:-1, :-1] & present[1:, :-1] & present[:-1, 1:] & present[1:, 1:]
    i, j = np.nonzero(whole)
    k = i * cols + j
    return np.stack([k, k + 1, k + cols + 1, k + cols], axis=1)
