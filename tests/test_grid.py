"""The grid's springs are exactly the paper's 8-neighbour springs and 4 angular springs."""

import itertools

import numpy as np
import pytest

from sim3d.core.surface import Surface

from helpers import flat_grid


def _springs_by_brute_force(rows, cols, present):
    """Every unordered pair of existing points that are 8-neighbours."""
    pairs = set()
    for i, j, di, dj in itertools.product(range(rows), range(cols), (-1, 0, 1), (-1, 0, 1)):
        a, b = (i, j), (i + di, j + dj)
        if (di, dj) != (0, 0) and 0 <= b[0] < rows and 0 <= b[1] < cols and present[a] and present[b]:
            pairs.add(frozenset((a, b)))
    return pairs


@pytest.mark.parametrize("rows, cols", [(2, 2), (3, 5), (5, 3), (6, 6)])
def test_each_spring_joins_two_8_neighbours_once(rows, cols):
    present = np.ones((rows, cols), bool)
    present[rows // 2, cols // 2] = False   # a hole, as a non-rectangular surface has
    surface = Surface(flat_grid(rows, cols, 2), present=present)
    found = []
    for family, mask in zip(surface.families, surface.spring_present):
        for k in np.flatnonzero(mask):
            found.append(frozenset((divmod(int(k), cols), divmod(int(k + family.shift), cols))))
    assert len(found) == len(set(found)) == surface.spring_count
    assert set(found) == _springs_by_brute_force(rows, cols, present)


@pytest.mark.parametrize("rows, cols", [(2, 2), (4, 7)])
def test_spring_and_angle_counts_of_a_full_grid(rows, cols):
    surface = Surface(flat_grid(rows, cols, 3))
    kinds = surface.spring_count_by_kind()
    assert kinds["structural"] == rows * (cols - 1) + (rows - 1) * cols
    assert kinds["shear"] == 2 * (rows - 1) * (cols - 1)
    assert surface.angle_count == rows * (cols - 2) + (rows - 2) * cols + 2 * (rows - 2) * (cols - 2)


def test_angular_springs_sit_between_opposite_neighbours():
    rows, cols = 4, 5
    surface = Surface(flat_grid(rows, cols, 2))
    for family, mask in zip(surface.families, surface.angle_present):
        di, dj = family.offset
        centres = {divmod(int(k) + family.shift, cols) for k in np.flatnonzero(mask)}
        expected = {(i, j) for i in range(rows) for j in range(cols)
                    if 0 <= i - di and i + di < rows and 0 <= j - dj < cols and 0 <= j + dj < cols}
        assert centres == expected


def test_rest_lengths_come_from_the_initial_grid():
    surface = Surface(flat_grid(3, 3, 2, spacing=0.5))
    for family, rest, mask in zip(surface.families, surface.spring_rest_length, surface.spring_present):
        expected = 0.5 * np.sqrt(2) if family.is_diagonal else 0.5
        np.testing.assert_allclose(rest[mask], expected, rtol=1e-15)
