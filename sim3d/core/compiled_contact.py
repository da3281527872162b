"""What the compiled contact passes of the front ends share: their records and a run's calls.

On the numba backend a front end makes the passes of
:meth:`sim3d.core.constraints.Contacts.apply` (before self-collision) against obstacles that
never take a reaction (no free body) in compiled kernels of its own (:mod:`sim2d.shape_kernels`
for the 2D shapes, :mod:`sim3d.solid_kernels` for the 3D solids), one call a step: the first
pass, where each point goes to the obstacle its path met first, in parallel when there are
many points; then the settling passes over the points moved, each obstacle in the settling
order. The kernels are written for their dimension and their obstacles' numbers, point by
point (sharing one pass through compiled functions passed as arguments made it 1.8 times as
slow). What is the same for both is here:

- each obstacle's :class:`Record` (its numbers, layout and box over the step), and
  :func:`records`, which puts several end to end;
- :class:`CompiledPasses`, one run's calls: the records kept, those that changed rewritten,
  and each point's clearance. A point is tested only if its path may reach where an
  obstacle could catch it: its clearance is how far it was from there when last tested (at
  its anchor), and its path is no further from the anchor than the path's ends are,
  whatever moved it since (steps, self-collision, the live window's hand). It is kept in two
  columns: from the obstacles that stay still, and from those that move, whose boxes have
  grown by their growth since (a point resting near a still box is not tested again because
  a paddle far away turned). So a cloth far from every obstacle costs a few subtractions a
  point, and what is skipped is what the test would have passed over.
"""

from typing import Protocol

import numpy as np

__all__ = ["BLOCK", "CHUNKS", "ENTERED", "INSIDE", "NONE", "PARALLEL_POINTS", "CompiledPasses", "Record", "records"]

#: What a point's test found: nothing, an entry along its path, or an end inside without one.
NONE, ENTERED, INSIDE = 0, 1, 2
#: The first pass cuts the points into CHUNKS chunks tested in parallel when there are at
#: least PARALLEL_POINTS of them (waking the threads up costs more than testing fewer), and
#: deals them out in blocks of BLOCK points: the parts of a cloth that meet obstacles lie in
#: a few of its rows, which the threads then share.
CHUNKS, PARALLEL_POINTS, BLOCK = 32, 16384, 256


class Record(Protocol):
    """One obstacle's numbers for the kernels: ``numbers`` (floats), ``layout`` (ints: where its
    parts start in ``numbers``, in the columns ``POSITIONS``, and how many of each), ``box``
    (the low then the high corner of its box over the step, (2 dim,)), ``version``, which
    changes when they do, and ``moving``: whether it moves from step to step (a still one
    that someone moves has every point tested again)."""

    POSITIONS: tuple
    numbers: np.ndarray
    layout: np.ndarray
    box: np.ndarray
    version: int
    moving: bool


def records(shapes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The records of several obstacles as one: their numbers end to end, their layouts (m, k)
    moved to where each one's numbers start, and their boxes (m, 2 dim): kept apart, since the
    cull reads them for every point."""
    numbers = np.concatenate([shape.numbers for shape in shapes])
    layouts = np.array([shape.layout for shape in shapes])
    at = np.cumsum([0] + [shape.numbers.size for shape in shapes[:-1]])
    layouts[:, list(shapes[0].POSITIONS)] += at[:, None]
    return numbers, layouts, np.array([shape.box for shape in shapes])


class CompiledPasses:
    """The contact constraint's passes of one run against its obstacles, compiled.

    record_of(obstacle): its :class:`Record` now; kernels: the front end's compiled
    ``(first_pass_serial, first_pass_parallel, settle_all)``, called as
    ``first_pass(start, x, v, dt, points, rec, lay, boxes, placed_by, met, clearance, anchor,
    growth)``
    and ``settle_all(start, x, v, dt, rec, lay, boxes, order, passes, placed_by, met)``.

    Called as ``Contacts.apply`` would make its passes: ``start``, ``x``, ``v``: (n, dim)
    positions at the step's start, and the positions and velocities, changed in place;
    ``points``: the free points; ``passes``: how many passes at most; ``placed_by`` (n,):
    which obstacle last put each point (-1: none), filled in.
    """

    def __init__(self, obstacles, order, record_of, kernels):
        self.obstacles, self.order = list(obstacles), np.array(order, np.int64)
        self._record_of, self._kernels = record_of, kernels
        self._versions = self._sizes = self._rec = self._lay = self._boxes = None
        self._clearance = self._anchor = self._met = None
        self._growth = 0.0

    def _records(self):
        shapes = [self._record_of(o) for o in self.obstacles]
        versions = [shape.version for shape in shapes]
        if versions != self._versions:
            sizes = [shape.numbers.size for shape in shapes]
            if sizes == self._sizes:
                for k, shape in enumerate(shapes):         # the same layouts: new numbers where they changed
                    if versions[k] != self._versions[k]:
                        at = self._lay[k, 0]
                        self._rec[at:at + sizes[k]] = shape.numbers
                        dim = shape.box.size // 2
                        grown = np.maximum(np.maximum(self._boxes[k, :dim] - shape.box[:dim],
                                                      shape.box[dim:] - self._boxes[k, dim:]), 0.0)
                        if shape.moving:
                            self._growth += float(grown.sum()) * (1 + 1e-9)
                        else:                              # a still obstacle was moved (by a hand)
                            self._clearance = None
                        self._boxes[k] = shape.box
            else:
                self._rec, self._lay, self._boxes = records(shapes)
                self._clearance = None
            self._versions, self._sizes = versions, sizes
        return self._rec, self._lay, self._boxes

    def __call__(self, start: np.ndarray, x: np.ndarray, v: np.ndarray, dt: float, points: np.ndarray, passes: int,
                 placed_by: np.ndarray) -> None:
        rec, lay, boxes = self._records()
        if self._clearance is None:                        # every point is tested
            # from the still obstacles, and from the moving ones (counted with their growth)
            self._clearance, self._anchor = np.full((placed_by.size, 2), -np.inf), np.zeros_like(start)
            self._met = np.zeros(placed_by.size, bool)      # each call leaves it all False
        serial, parallel, settle_all = self._kernels
        first_pass = parallel if points.size >= PARALLEL_POINTS else serial
        first_pass(start, x, v, dt, points, rec, lay, boxes, placed_by, self._met, self._clearance, self._anchor,
                   self._growth)
        settle_all(start, x, v, dt, rec, lay, boxes, self.order, passes, placed_by, self._met)
