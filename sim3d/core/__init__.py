"""The dimension-free core shared by ``sim2d`` and ``sim3d``: nothing here knows the dimension.

Positions are ``(rows, cols, dim)`` arrays and the dimension is read from their last axis.
What a front end adds (its obstacle shapes, its world of moving bodies, its forces, its
pictures) it hands in explicitly as a :class:`~sim3d.core.frontend.FrontEnd`; nothing here
imports a front end, a rigid-body library or (but for drawing) matplotlib.

One module a job: :mod:`.grid` and :mod:`.surface` (the matrix ``M[i, j]``), :mod:`.springs`
(lengths and directions), :mod:`.forces` (one module per force), :mod:`.obstacles` and
:mod:`.constraints` (fixed points and contact), :mod:`.model` (model, state, dynamics),
:mod:`.integrators`, :mod:`.hessian` and :mod:`.nonlinear_solve` (the implicit steps' and the
static solve's matrix and minimiser), :mod:`.stability`, :mod:`.static`,
:mod:`.keys` and :mod:`.scene` (scene files), :mod:`.simulate` (the run loop),
:mod:`.trajectory`, :mod:`.render`, :mod:`.describe`, :mod:`.bench`, :mod:`.profile`,
:mod:`.atomic` and :mod:`.cli`.
"""
