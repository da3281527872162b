"""What the live window shows of a run, whatever draws it: springs banded by strain, the
strain scale, and the energy ledger's lines.

- Springs are coloured by their strain ``(l - L0) / L0`` in :data:`STRAIN_BANDS` bands of a
  diverging map centred on the rest length (blue shorter, grey at rest, red longer). The scale
  spans at least :data:`STRAIN_RANGE` either side and widens (to 1, 2 or 5 times a power of ten)
  to hold all but the most strained springs.
- The ledger: each energy stored now, each work done since the start, and what is left over;
  its bars are fractions of a span that widens as needed.
"""

from typing import NamedTuple

import numpy as np

__all__ = ["LEDGER_COLOURS", "LEDGER_LABELS", "STRAIN_BANDS", "STRAIN_COLOURS", "LedgerLines", "SliderRange",
           "StrainScale", "gravity_direction", "slider_ranges", "spring_segments"]

#: The strain that the colour map spans at least, either side of the rest length; it widens to
#: hold all but the most strained springs (this percentile of them), which show the end colours.
STRAIN_RANGE = 0.05
STRAIN_PERCENTILE = 95
#: Bands of strain that the springs are coloured by (odd: the middle one is the rest length).
STRAIN_BANDS = 11
#: The bands' colours (RGB, 0-1), most compressed first: blue, grey at rest (seen on white and
#: on dark backgrounds, in 2D and 3D), red; evenly between the three.
_ENDS = np.array([[0x21, 0x66, 0xac], [0x8c, 0x8c, 0x8c], [0xb2, 0x18, 0x2b]]) / 255
STRAIN_COLOURS = np.array([np.interp(np.linspace(0, 2, STRAIN_BANDS), [0, 1, 2], _ENDS[:, c]) for c in range(3)]).T
#: Grids of more points than this show their springs only (dots would hide the colours).
MOST_POINTS_DRAWN = 150
#: Grids of more points than this show their structural springs only: the shear springs, as
#: many again, would hide the structural ones' colours.
MOST_SHEAR_DRAWN = 40 * 40
#: Colours of the ledger's lines; and the lines' labels (a step in which the contact pass acts
#: is charged to it whole, the integrator's mismatch in that step too: see sim3d.apps.live).
LEDGER_COLOURS = {"kinetic": "#d62728", "gravitational": "#2ca02c", "elastic": "#1f77b4",
                  "curvature": "#9467bd", "gas": "#17becf", "bodies": "#ff7f0e", "damping": "#8c564b",
                  "wind": "#2a7f62",
                  "mouse": "#e377c2", "contact": "#7f7f7f", "plastic flow": "#c49c94", "fracture": "#f7b6d2",
                  "sliders": "#bcbd22", "left over": "#000000"}
LEDGER_LABELS = {"bodies": "rigid bodies", "gas": "gas (inside)", "damping": "work: damping",
                 "wind": "work: wind", "mouse": "work: mouse", "contact": "work: contact (+ error)",
                 "plastic flow": "lost: plastic flow", "fracture": "lost: broken springs",
                 "sliders": "work: sliders", "left over": "left over (error)"}


class SliderRange(NamedTuple):
    """A slider of the live window: the scene key it sets, its label, its ends, its value to
    start with, whether its leftmost notch turns the force off (0), and whether it is spaced in
    decades (log) or evenly."""

    key: str
    label: str
    low: float
    high: float
    value: float
    off: bool
    log: bool


def slider_ranges(live) -> list[SliderRange]:
    """The live window's sliders for a :class:`~sim3d.apps.live.LiveRun`: km, kc and damping
    from a hundredth to a hundred times the scene's value (or, where the scene has none, a value
    of the scene's own scale; kc and damping can be turned off), dt from a twentieth to twenty
    times, gravity's magnitude from 0 to twice the scene's (20 m/s² if it has none)."""
    scene = live.scene
    km, kc, c = scene.km, scene.kc, scene.damping
    mass = float(np.mean(live.surface.mass[live.surface.present]))
    km_reference = km or 1.0
    kc_reference = kc or 0.01 * km_reference * scene.spacing ** 2
    damping_reference = c or 0.1 * np.sqrt(km_reference * mass)
    magnitude = float(np.linalg.norm(scene.gravity))
    return [SliderRange("km", "km [N/m]", km_reference / 100, km_reference * 100, km, not km, True),
            SliderRange("kc", "kc [N·m/rad²]", kc_reference / 100, kc_reference * 100, kc, True, True),
            SliderRange("damping", "damping [kg/s]", damping_reference / 100, damping_reference * 100, c, True, True),
            SliderRange("dt", "dt [s]", scene.dt / 20, scene.dt * 20, scene.dt, False, True),
            SliderRange("gravity", "gravity [m/s²]", 0.0, 2 * magnitude if magnitude else 20.0, magnitude, False,
                        False)]


def gravity_direction(scene) -> np.ndarray:
    """The direction the gravity slider sets gravity along: the scene's, or down (-y) if it has none."""
    g = np.asarray(scene.gravity, float)
    return g / np.linalg.norm(g) if np.any(g) else -np.eye(scene.dim)[1]


class StrainScale:
    """The range of strain that the colours span now, either side of the rest length."""

    def __init__(self):
        self.range = STRAIN_RANGE

    def reset(self) -> None:
        self.range = STRAIN_RANGE

    def edges(self) -> np.ndarray:
        """The bounds of the bands of strain, symmetric about the rest length."""
        return np.linspace(-self.range, self.range, STRAIN_BANDS + 1)

    def fit(self, strains: list[np.ndarray], present: list[np.ndarray]) -> bool:
        """Widen or narrow the range to the strains of the springs present now (each family's);
        returns whether it changed (the colour bar is then redrawn)."""
        shown = [s[p] for s, p in zip(strains, present) if p.any()]
        with np.errstate(invalid="ignore"):
            typical = float(np.percentile(np.abs(np.concatenate(shown)), STRAIN_PERCENTILE)) if shown else 0.0
        wanted = max(typical, STRAIN_RANGE)
        if np.isfinite(wanted) and not 0.2 * self.range <= wanted <= self.range:
            self.range = _round_up(wanted)         # 1, 2 or 5 times a power of ten
            return True
        return False

    def ticks(self) -> list[tuple[float, str]]:
        """Five ticks of the colour bar: (strain, label)."""
        r = self.range
        return [(t, f"{t:+.3g}" if t else "0 (rest)") for t in (-r, -r / 2, 0.0, r / 2, r)]


def spring_segments(surface, springs_present, x: np.ndarray, strains: list[np.ndarray], edges: np.ndarray,
                    shear: bool = True) -> list[tuple[np.ndarray, np.ndarray]]:
    """For the structural springs, then the shear springs (none without ``shear``), of those
    present now (``springs_present``: each family's, bool): their ends, (n, 2, dim), and the band
    of strain of each, (n,) ints (``edges``: the bands' bounds, the first and last open)."""
    flat = np.ascontiguousarray(x).reshape(-1, surface.dim)
    out = []
    for diagonal in (False, True):
        ends, values = [], []
        for family, present, strain in zip(surface.families, springs_present, strains):
            if family.is_diagonal == diagonal and present.any() and (shear or not diagonal):
                ends.append(np.stack([flat[family.start][present], flat[family.end][present]], axis=1))
                values.append(strain[present])
        ends = np.concatenate(ends) if ends else np.zeros((0, 2, surface.dim))
        out.append((ends, np.digitize(np.concatenate(values) if values else np.zeros(0), edges[1:-1])))
    return out


class LedgerLines:
    """The ledger's lines for a :class:`~sim3d.apps.live.LiveRun` ``live``: which (:attr:`names`),
    their values now, and the span their bars are fractions of."""

    def __init__(self, live):
        self.live = live
        energies = live.energies()              # ENERGY_KINDS, and any term's of one's own
        #: the stored energies shown (all but a world's bodies without one, a gas without a box)
        self.stored = [k for k in energies if (k != "bodies" or live.state.world is not None)
                       and (k != "gas" or live.scene.pressure)]
        self.names = self.stored + live.works_shown() + ["left over"]
        self.labels = [LEDGER_LABELS.get(k, k) for k in self.names]
        self.colours = [LEDGER_COLOURS.get(k, "#17becf") for k in self.names]
        # the bars' scale [J]: to start with, the size of the system's energy (the work of
        # gravity over its size, springs stretched by a hundredth); it widens as needed
        self.span = live.model.energy_scale()
        self._scale = None                       # (model, its energy scale [J])

    def values(self) -> dict[str, float]:
        """The ledger now [J]: each energy stored now, each work done since the start, and what
        is left over (stored now = stored at the start + the works + what is left over)."""
        energies = self.live.energies()
        values = {**energies, **self.live.ledger.work}
        values["left over"] = self.live.residual(energies)
        return values

    def read(self) -> tuple[list[float], list[float], str]:
        """Each line's value [J], its bar as a fraction of the span (-1 to 1), and the line
        under the bars (the total at the start and now, the bars' span)."""
        values = self.values()
        shown = [values.get(k, 0.0) for k in self.names]
        span = max([abs(v) for v in shown if np.isfinite(v)] + [1e-12])
        if span > self.span or span < 0.05 * self.span:
            self.span = 2 * span
        bars = [v / self.span if np.isfinite(v) else 0.0 for v in shown]
        total = sum(values[k] for k in self.stored)
        if self._scale is None or self._scale[0] is not self.live.model:
            self._scale = self.live.model, self.live.model.energy_scale()
        scale = self._scale[1]
        return shown, bars, (f"start {_rounded(self.live.ledger.start, scale)} J, now {_rounded(total, scale)} J; "
                             f"bars: ±{self.span:.2g} J")


def _rounded(value: float, scale: float) -> str:
    """An energy [J] to 5 digits, and 0 where it is round-off against the energy ``scale``."""
    return f"{0.0 if abs(value) < 1e-12 * scale else value:.5g}"


def _round_up(value: float) -> float:
    """The least of 1, 2 and 5 times a power of ten that is at least ``value`` (> 0)."""
    power = 10.0 ** np.floor(np.log10(value))
    return float(next(m * power for m in (1, 2, 5, 10) if m * power >= value))
