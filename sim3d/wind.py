"""Wind: aerodynamic drag of moving air on the surface (3D), the paper's example of an added force.

Each point ``p`` owns a patch of the surface with area vector ``a_p = A_p n_p`` (area times unit
normal), from the grid's tangents: ``a_p = w_p (dx/di x dx/dj)`` with central differences inside
and one-sided ones at the border, where ``w_p`` = 1/2 per border axis so that the patches tile
the surface (their areas add up to the surface's). The air moves at ``w(t)`` and the point at
``v_p``; with ``u = w(t) - v_p`` the relative air velocity and ``u_n = u . n_p`` its normal part,

    F_p = k * u_n * |u_n| * a_p,        k = rho * C_d / 2 [kg/m^3],

quadratic drag on the normal component only: a patch edge-on to the wind (``u_n = 0``) feels
nothing, one facing it feels ``k A u^2``; the sign of ``n_p`` does not matter. A gust modulates
the speed: ``w(t) = wind * (1 + gust * sin(2 pi t / period))``.
"""

import numpy as np

from .core.keys import SCENE_KEYS

__all__ = ["Wind", "area_vectors"]


def area_vectors(x: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Area vector [m^2] of each point's patch, (rows, cols, 3); ``weight`` (rows, cols)."""
    along_i = np.gradient(x, axis=0)
    along_j = np.gradient(x, axis=1)
    return weight[..., None] * np.cross(along_i, along_j)


def patch_weights(present: np.ndarray) -> np.ndarray:
    """1 inside, 1/2 on an edge, 1/4 at a corner, 0 for absent points: patches tile the grid."""
    rows, cols = present.shape
    wi, wj = np.ones(rows), np.ones(cols)
    wi[[0, -1]] = wj[[0, -1]] = 0.5
    return np.outer(wi, wj) * present


class Wind:
    """Drag of a uniform, optionally gusting wind.

    velocity: mean wind [m/s], (3,); gust: relative amplitude of the gusts; period: of the
    gusts [s]; drag: k = rho C_d / 2 [kg/m^3] (0.6 for air, C_d = 1); present: (rows, cols).
    """

    name = "wind"
    compiled_twin = None        # its own numpy code, on either backend
    energy_name = None  # the air does work on the surface: no stored energy
    uses_velocity = True
    uses_springs = False
    feeds_energy = True
    analytic_derivative = False     # its derivative is taken by differences of its force

    def __init__(self, velocity, present, *, gust=SCENE_KEYS["wind_gust"].default,
                 period=SCENE_KEYS["wind_period"].default, drag=SCENE_KEYS["wind_drag"].default):
        self.velocity = np.asarray(velocity, dtype=float)
        self.gust, self.period, self.drag = float(gust), float(period), float(drag)
        self.weight = patch_weights(present)

    def velocity_at(self, t: float) -> np.ndarray:
        """The wind velocity w(t) [m/s]."""
        return self.velocity * (1.0 + self.gust * np.sin(2 * np.pi * t / self.period))

    def workspace(self):
        return None

    def add_force(self, F, x, v, t, springs, work):
        a = area_vectors(x, self.weight)
        area = np.linalg.norm(a, axis=-1)
        u = self.velocity_at(t) - v
        normal_speed = np.einsum("ijk,ijk->ij", u, a) / np.maximum(area, 1e-300)
        F += (self.drag * normal_speed * np.abs(normal_speed))[..., None] * a

    def energy(self, x, v, springs) -> float:
        return 0.0

    def add_derivative(self, out, dx, dv, x, v, t, springs):
        raise NotImplementedError("wind's derivative is taken by differences (analytic_derivative is False)")

    def add_diagonal(self, stiffness, damping):
        """Left out of the preconditioners' diagonal: the drag's stiffness depends on the flow."""

    def energy_scale(self, size: float) -> float:
        return 0.0
