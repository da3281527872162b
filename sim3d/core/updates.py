"""The integrators' vector updates, in numpy: the reference that :mod:`sim3d.core.compiled` compiles.

An integrator writes its recipe with these (``kick_drift`` is the paper's step); the model's
backend picks this numpy version or the compiled one, which computes the same numbers element
by element (bit for bit: the same products and sums, in the same order).
"""

import numpy as np

__all__ = ["NUMPY_UPDATES", "NumpyUpdates"]


class NumpyUpdates:
    """``x``, ``v``, ``a``: (rows, cols, dim) vector fields, updated in place; ``a`` may be
    overwritten (it is scratch once used)."""

    @staticmethod
    def kick_drift(x, v, a, dt):
        """Semi-implicit Euler: ``v1 = v0 + a dt; x1 = x0 + v1 dt``."""
        a *= dt
        v += a
        np.multiply(v, dt, out=a)
        x += a

    @staticmethod
    def kick(v, a, h):
        """``v += a h`` (a velocity kick over h [s])."""
        v += h * a

    @staticmethod
    def drift(x, v, h):
        """``x += v h`` (a drift over h [s])."""
        x += h * v


NUMPY_UPDATES = NumpyUpdates()
