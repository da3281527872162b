"""The static description of a deformable surface: grid, rest state, masses, fixed points.

This is the paper's geometric model (section 2) plus what does not change during a run:
the rest lengths of the springs (taken from the initial configuration, so that every spring is
at rest at ``t = 0``, as the paper requires), the mass of each point, which points are fixed
(section 4.1) and which do not exist at all (a non-rectangular surface, section 7).
The time-varying part — positions and velocities — lives in :class:`sim3d.core.model.State`.
"""

from dataclasses import dataclass, field

import numpy as np

from .grid import ExplicitFamily, SpringFamily, planes, spring_families, vector_field

__all__ = ["Surface", "bends", "grid_positions"]

#: Arms of angular springs shorter than this fraction of their rest length have their lever
#: capped, so that a spring squeezed to (almost) zero length gives a bounded bending force
#: instead of 1/0.
MIN_LENGTH_FRACTION = 1e-3


def grid_positions(rows: int, cols: int, spacing: float, origin, row_dir, col_dir) -> np.ndarray:
    """``x[i, j] = origin + spacing * (i * row_dir + j * col_dir)``, shape ``(rows, cols, dim)``."""
    origin, row_dir, col_dir = (np.asarray(a, dtype=float) for a in (origin, row_dir, col_dir))
    i = np.arange(rows)[:, None, None]
    j = np.arange(cols)[None, :, None]
    return origin + spacing * (i * row_dir + j * col_dir)


def bends(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The bend ``phi = pi - theta`` [rad] between arms ``a`` (into the centre) and ``b`` (out
    of it), (dim, n) each: 0 for a straight pair, accurate near it (atan2 of sine and cosine)."""
    length = np.maximum(np.linalg.norm(a, axis=0), 1e-300) * np.maximum(np.linalg.norm(b, axis=0), 1e-300)
    cos = np.sum(a * b, axis=0) / length
    sin = np.linalg.norm(b * np.sum(a * a, axis=0) - a * np.sum(a * b, axis=0), axis=0) / (
        np.maximum(np.linalg.norm(a, axis=0), 1e-300) * length)
    return np.arctan2(sin, cos)


@dataclass(eq=False)
class Surface:
    """A ``rows x cols`` surface in ``dim`` dimensions, at rest in ``positions``.

    positions: rest (initial) positions [m], shape (rows, cols, dim)
    mass: mass of each point [kg], shape (rows, cols) or a scalar
    fixed: bool (rows, cols), points that never move
    present: bool (rows, cols), points that exist (default: all)
    explicit: the springs and angular springs listed one by one
        (:class:`~sim3d.core.grid.ExplicitFamily`, a closed surface's), instead of the grid's
    angle_rest_bend: per family, each angular spring's bend at rest [rad] (an explicit
        family's, the initial shape's: a tube's or a box's angles are bent at rest), or None
        (the paper's: straight, 180 degrees)
    angle_arm_rest: per explicit family, the rest lengths of each angle's two arms (2, n), or None
    """

    positions: np.ndarray
    mass: np.ndarray | float = 1.0
    fixed: np.ndarray | None = None
    present: np.ndarray | None = None
    explicit: list[ExplicitFamily] | None = None
    families: list[SpringFamily | ExplicitFamily] = field(init=False)
    spring_rest_length: list[np.ndarray] = field(init=False)
    spring_min_length: list[np.ndarray] = field(init=False)
    spring_present: list[np.ndarray] = field(init=False)
    angle_present: list[np.ndarray] = field(init=False)
    angle_rest_bend: list[np.ndarray | None] = field(init=False)
    angle_arm_rest: list[np.ndarray | None] = field(init=False)

    def __post_init__(self):
        rows, cols, dim = np.shape(self.positions)
        x = vector_field(rows, cols, dim)
        x[...] = self.positions
        self.positions = x
        self.mass = np.broadcast_to(np.asarray(self.mass, dtype=float), (rows, cols)).copy()
        self.fixed = np.zeros((rows, cols), bool) if self.fixed is None else np.asarray(self.fixed, bool)
        self.present = np.ones((rows, cols), bool) if self.present is None else np.asarray(self.present, bool)
        self.mass[~self.present] = 0.0
        self.families = list(self.explicit) if self.explicit is not None else spring_families(rows, cols)
        self.spring_rest_length, self.spring_min_length = [], []
        self.spring_present, self.angle_present = [], []
        self.angle_rest_bend, self.angle_arm_rest = [], []
        flat, present = planes(x), self.present.reshape(-1)
        for family in self.families:
            springs = family.inside & present[family.start] & present[family.end]
            rest = np.linalg.norm(flat[:, family.end] - flat[:, family.start], axis=0)
            rest[~springs | (rest == 0)] = 1.0  # not springs: any positive length will do
            self.spring_rest_length.append(rest)
            self.spring_min_length.append(MIN_LENGTH_FRACTION * rest)
            self.spring_present.append(springs)
            if family.explicit:
                prev, centre, after = family.angle_prev, family.angle_center, family.angle_next
                self.angle_present.append(present[prev] & present[centre] & present[after])
                a, b = flat[:, centre] - flat[:, prev], flat[:, after] - flat[:, centre]
                arms = np.stack([np.linalg.norm(a, axis=0), np.linalg.norm(b, axis=0)])
                self.angle_arm_rest.append(np.where(arms > 0, arms, 1.0))
                self.angle_rest_bend.append(bends(a, b))
            else:
                self.angle_present.append(springs[family.arm_prev] & springs[family.arm_next])
                self.angle_arm_rest.append(None)
                self.angle_rest_bend.append(None)

    @property
    def rows(self) -> int:
        return self.positions.shape[0]

    @property
    def cols(self) -> int:
        return self.positions.shape[1]

    @property
    def dim(self) -> int:
        return self.positions.shape[2]

    @property
    def held(self) -> np.ndarray:
        """bool (rows, cols): points whose acceleration is always zero, the fixed and the absent ones."""
        return self.fixed | ~self.present

    @property
    def free(self) -> np.ndarray:
        """bool (rows, cols): points that move, the present ones that are not fixed."""
        return ~self.held

    @property
    def spring_count(self) -> int:
        return sum(int(mask.sum()) for mask in self.spring_present)

    @property
    def angle_count(self) -> int:
        return sum(int(mask.sum()) for mask in self.angle_present)

    def spring_count_by_kind(self) -> dict[str, int]:
        """Springs along rows and columns ("structural") and along diagonals ("shear")."""
        counts = {"structural": 0, "shear": 0}
        for family, mask in zip(self.families, self.spring_present):
            counts["shear" if family.is_diagonal else "structural"] += int(mask.sum())
        return counts
