"""The force terms of the paper (section 3), one module each, written once for any dimension.

Gravity, elasticity and curvature are the paper's; damping is ours. A front end may add terms
of its own (the 3D wind, :mod:`sim3d.wind`, the paper's example of a force one simply adds to
the sum). Every term answers the :class:`~sim3d.core.forces.base.ForceTerm` protocol, and a
scene builds only the terms whose coefficient is not zero (see :mod:`sim3d.core.model`).
"""

from .base import ForceTerm
from .curvature import Curvature
from .damping import Damping
from .elasticity import Elasticity
from .gravity import Gravity

__all__ = ["Curvature", "Damping", "Elasticity", "ForceTerm", "Gravity"]
