"""Springs that yield and break (the paper's section 7: "deformação definitiva das molas … ou,
ainda, a fratura"): a scene's ``yield_strain`` and ``break_strain``.

- Yield (perfect plasticity): when a Hooke spring's strain ``abs(l - L0) / L0`` would pass
  ``yield_strain``, its rest length ``L0`` follows, so that the strain stays at the limit: a
  permanent set, ``L0 = l / (1 + yield_strain)`` in tension and ``l / (1 - yield_strain)`` in
  compression. Released, the spring comes back to its new length, not its first.
- Fracture: a Hooke spring stretched past ``break_strain`` from its *first* rest length
  breaks for good (with perfect plasticity, the strain from the present rest length never
  passes the yield strain: what breaks a ductile spring is how far it has been drawn out), and
  the angular springs that have it as an arm go with it. A surface can tear into pieces.

Both act at the end of a step, after the constraints (:meth:`Inelastic.update`): the step's
forces used the springs as they were at its start, and the next step's use them as they are
now. A spring breaks at the first step whose end finds it stretched past the limit.

What changes is the run's (:class:`~sim3d.core.springs.SpringState`, ``State.springs``):
each spring's rest length, whether it is intact, and which angular springs still have both
arms. The force terms read them as arguments (the measured springs carry them), so that the
model is never changed by a run: runs of one model share nothing that changes, and a model
made anew in the middle of a run (a live window's slider) takes the run's springs as they are.

The energy ledger: plastic flow lowers the stored elastic energy by ``km / 2 ((l - L0)^2 -
(l - L0')^2)``, work turned into heat; a spring that breaks takes its elastic energy, and its
angular springs their bending energy, with it. Both are counted (``plastic`` and ``fracture``,
[J]), so that the energy stored plus what they took stays what the forces' work makes it.
A scene without these keys builds none of this and pays nothing.
"""

import numpy as np

from .springs import SpringState
from .surface import Surface

__all__ = ["Inelastic", "SpringState"]


class Inelastic:
    """Yield and fracture of a model's Hooke springs (see the module's docstring).

    km: the springs' stiffness [N/m]; curvature: the model's term (None where kc is 0);
    yield_strain, break_strain: the limits (0: off).
    """

    def __init__(self, surface: Surface, km: float, curvature, yield_strain: float, break_strain: float):
        self.surface, self.km, self.curvature = surface, float(km), curvature
        self.yield_strain, self.break_strain = float(yield_strain), float(break_strain)
        self.first = surface.spring_rest_length           # the breaking strain counts from these

    def start(self) -> SpringState:
        """A run's springs at its start: every spring at its first rest length, intact."""
        return SpringState.of(self.surface)

    def update(self, springs: SpringState, geometry) -> bool:
        """At the end of a step, with the springs measured there (``geometry``, a
        :class:`~sim3d.core.springs.SpringGeometry`): break the springs stretched past the
        limit, then let the others yield; returns whether any changed."""
        km, changed = self.km, False
        bends = None
        for f, family in enumerate(self.surface.families):
            rest, intact, length = springs.rest[f], springs.intact[f], geometry.length[f]
            if self.break_strain:
                first = self.first[f]
                snapping = intact & (length - first > self.break_strain * first)
                if snapping.any():
                    springs.fracture += 0.5 * km * float(np.sum((length[snapping] - rest[snapping]) ** 2))
                    if self.curvature is not None:
                        before = intact[family.arm_prev] & intact[family.arm_next]
                    intact[snapping] = False
                    springs.broken += int(snapping.sum())
                    springs.angles[f][...] = intact[family.arm_prev] & intact[family.arm_next]
                    if self.curvature is not None:
                        lost = before & ~springs.angles[f]
                        bends = bends if bends is not None else self.curvature.bend(geometry)
                        springs.fracture += 0.5 * self.curvature.kc * float(np.sum(bends[f][lost] ** 2))
                    changed = True
            if self.yield_strain:
                strain = (length - rest) / rest
                flowing = intact & (np.abs(strain) > self.yield_strain)
                if flowing.any():
                    now, old = length[flowing], rest[flowing]
                    new = now / (1.0 + np.copysign(self.yield_strain, strain[flowing]))
                    springs.plastic += 0.5 * km * float(np.sum((now - old) ** 2 - (now - new) ** 2))
                    rest[flowing] = new
                    changed = True
        if changed:
            springs.version += 1
        return changed
