"""Linear damping ``F = -c * v``: not in the paper, which mentions none; off by default."""

__all__ = ["Damping"]


class Damping:
    """Viscous drag of every point against a still medium; c: coefficient [kg/s]."""

    name = "damping"
    energy_name = None  # it dissipates: no stored energy
    uses_springs = False

    def __init__(self, c: float):
        self.c = float(c)

    def add_force(self, F, x, v, t, springs):
        F -= self.c * v

    def energy(self, x, v, springs) -> float:
        return 0.0
