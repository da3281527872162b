"""The topology of the matrix ``M[i, j]``: which points are tied by springs, as array slices.

Every spring joins a point ``p`` to ``p + offset`` for one of four offsets (the paper's 8
neighbours, each spring counted once): along a row, along a column and the two diagonals.
Each angular spring (section 3.3) sits at a point between its opposite neighbours
``p - offset`` and ``p + offset``: its two arms are two consecutive springs of one family,
which is why curvature reuses the springs' lengths and directions.

How the kernels see the grid: a ``(rows, cols, dim)`` array made by :func:`vector_field` is
stored one coordinate plane after another, so :func:`planes` views it as ``(dim, rows*cols)``
with point ``(i, j)`` at flat index ``k = i*cols + j``. An offset ``(di, dj)`` is then one
flat shift ``s = di*cols + dj``: spring ``k`` of a family joins ``k`` and ``k + s``, and the
whole family is the pair of slices ``[:-s]`` and ``[s:]`` — contiguous memory, no loop over
points or springs. The few shifts that would wrap around the end of a row are not springs;
:attr:`SpringFamily.inside` marks them, and the kernels give them zero stiffness.
"""

from dataclasses import dataclass

import numpy as np

__all__ = ["SPRING_OFFSETS", "ExplicitFamily", "SpringFamily", "as_vector_field", "field_dot", "field_of",
           "is_vector_field", "planes", "scatter_add", "spring_families", "vector_field"]

#: (di, dj) of the four spring families: along a row, along a column, the two diagonals.
SPRING_OFFSETS = ((0, 1), (1, 0), (1, 1), (1, -1))


@dataclass(frozen=True, eq=False)
class SpringFamily:
    """The springs ``k -- k + shift`` of one offset, in flat point indices.

    inside: bool (n - shift,): spring k really joins the neighbours ``(i, j)`` and
        ``(i + di, j + dj)`` of the grid (False where the shift wraps around a row)
    """

    offset: tuple[int, int]
    shift: int
    inside: np.ndarray

    @property
    def is_diagonal(self) -> bool:
        return self.offset[0] != 0 and self.offset[1] != 0

    # Springs, in point indices: spring k joins start[k] and end[k].
    @property
    def start(self) -> slice:
        return slice(0, -self.shift)

    @property
    def end(self) -> slice:
        return slice(self.shift, None)

    # Angular springs, in point indices: the angle at centre[k] between prev[k] and next[k]...
    @property
    def angle_prev(self) -> slice:
        return slice(0, -2 * self.shift)

    @property
    def angle_center(self) -> slice:
        return slice(self.shift, -self.shift)

    @property
    def angle_next(self) -> slice:
        return slice(2 * self.shift, None)

    # ... and in spring indices: its arms are springs arm_prev[k] (ending at the centre)
    # and arm_next[k] (starting there).
    @property
    def arm_prev(self) -> slice:
        return slice(0, -self.shift)

    @property
    def arm_next(self) -> slice:
        return slice(self.shift, None)

    #: its springs are shifts of the grid (not listed one by one, as :class:`ExplicitFamily`'s)
    explicit = False

    def starts_of(self, k: np.ndarray) -> np.ndarray:
        """The points springs ``k`` start at (a spring is numbered by its start)."""
        return k

    def ends_of(self, k: np.ndarray) -> np.ndarray:
        """The points springs ``k`` end at."""
        return k + self.shift


@dataclass(frozen=True, eq=False)
class ExplicitFamily:
    """Springs and angular springs listed one by one, in flat point indices: a closed
    surface's (:mod:`sim3d.closed`), whose seams no shift of the grid describes.

    diagonal: whether its springs are a face's diagonals (pictures draw them thin);
    start, end: spring k joins start[k] and end[k];
    angle_prev, angle_center, angle_next: the angle at angle_center[k] between its two
    neighbours. A point is in many of a family's springs, so forces are added with
    :func:`scatter_add`; an angle measures its own arms (it has no arm springs).
    """

    diagonal: bool
    start: np.ndarray
    end: np.ndarray
    angle_prev: np.ndarray
    angle_center: np.ndarray
    angle_next: np.ndarray
    explicit = True
    offset = None

    @property
    def is_diagonal(self) -> bool:
        return self.diagonal

    @property
    def inside(self) -> np.ndarray:
        return np.ones(self.start.size, bool)

    def starts_of(self, k: np.ndarray) -> np.ndarray:
        return self.start[k]

    def ends_of(self, k: np.ndarray) -> np.ndarray:
        return self.end[k]


def scatter_add(target: np.ndarray, index, values: np.ndarray, subtract: bool = False) -> None:
    """``target[..., index] += values`` (``-=`` with ``subtract``): at once where ``index`` is
    a grid family's slice, summed point by point where it is an explicit family's indices,
    which repeat. ``target``: (n,) or (dim, n)."""
    if isinstance(index, slice):
        if subtract:
            target[..., index] -= values
        else:
            target[..., index] += values
        return
    sign = -1.0 if subtract else 1.0
    if target.ndim == 1:
        target += sign * np.bincount(index, values, minlength=target.size)
        return
    dim, n = target.shape                   # one bincount for every coordinate: index + d n
    summed = np.bincount((np.arange(dim)[:, None] * n + index).reshape(-1), np.ravel(values), minlength=dim * n)
    target += sign * summed.reshape(dim, n)


def spring_families(rows: int, cols: int) -> list[SpringFamily]:
    """The spring families of a ``rows x cols`` grid: four, less those with no spring at all
    (a single row has no column springs)."""
    families = []
    i, j = np.divmod(np.arange(rows * cols), cols)
    for di, dj in SPRING_OFFSETS:
        shift = di * cols + dj
        inside = (i + di < rows) & (0 <= j + dj) & (j + dj < cols)
        if shift > 0 and inside.any():
            families.append(SpringFamily((di, dj), shift, inside[:-shift]))
    return families


def vector_field(rows: int, cols: int, dim: int) -> np.ndarray:
    """A zeroed ``(rows, cols, dim)`` array stored plane by plane, as :func:`planes` needs."""
    return np.zeros((dim, rows, cols)).transpose(1, 2, 0)


def field_of(flat: np.ndarray, rows: int, cols: int, dim: int) -> np.ndarray:
    """The :func:`vector_field` view (rows, cols, dim) of a flat array of its planes, the
    inverse of ``planes(field).reshape(-1)``: for solvers that see a field as one vector."""
    return flat.reshape(dim, rows, cols).transpose(1, 2, 0)


def is_vector_field(a: np.ndarray) -> bool:
    """Whether ``a`` (rows, cols, dim) is stored plane by plane, as :func:`vector_field` makes it."""
    return a.dtype == float and a.transpose(2, 0, 1).flags.c_contiguous


def as_vector_field(a) -> np.ndarray:
    """``a`` itself if it is stored as :func:`vector_field` makes it, else such a copy of it."""
    a = np.asarray(a, dtype=float)
    if is_vector_field(a):
        return a
    field = vector_field(*a.shape)
    field[...] = a
    return field


def field_dot(a: np.ndarray, b: np.ndarray) -> float:
    """The sum over a field's points of ``a . b`` (two (rows, cols, dim) arrays), read plane by
    plane as :func:`vector_field` stores them (a dot of the (rows, cols, dim) views copies both)."""
    return float(np.vdot(a.transpose(2, 0, 1), b.transpose(2, 0, 1)))


def planes(field: np.ndarray) -> np.ndarray:
    """The ``(dim, rows*cols)`` view of a :func:`vector_field` array (writes go through)."""
    rows, cols, dim = field.shape
    flat = field.transpose(2, 0, 1)
    if not flat.flags.c_contiguous:
        raise ValueError("the force kernels need arrays made by sim3d.core.grid.vector_field")
    return flat.reshape(dim, rows * cols)
