"""The force terms of the paper (section 3), one module each, written once for any dimension.

Gravity, elasticity and curvature are the paper's; damping and wind (which the paper names
as the example of a force one simply adds to the sum) are ours.

Every term adds its force into one force array ``F`` shaped ``(rows, cols, dim)`` and, where it
has one, gives its energy, so that each force is testable as minus the gradient of its energy.
A term has:

- ``name``: what ``describe`` prints;
- ``energy_name``: the energy it stores ("gravitational", "elastic", "curvature") or None;
- ``uses_springs``: whether it reads the measured :class:`~sim3d.springs.SpringGeometry`;
- ``uses_velocity``: whether it depends on the velocity (damping, wind);
- ``add_force(F, x, v, t, springs)`` (``t``: time [s], for forces that vary in time, as
  wind) and ``energy(x, v, springs)``.

A scene builds only the terms whose coefficient is not zero (see :mod:`sim3d.model`).
"""

from .curvature import Curvature
from .damping import Damping
from .elasticity import Elasticity
from .gravity import Gravity
from .wind import Wind

__all__ = ["Curvature", "Damping", "Elasticity", "Gravity", "Wind"]
