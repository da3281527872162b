"""A simulated run: sampled times, positions, velocities and energies, and its scene.

Saved as ``.npz`` (atomically) with the arrays ``t`` (T,), ``x`` and ``v`` (T, rows, cols, dim),
``energy_<kind>`` (T,) for kinetic, gravitational, elastic, curvature, gas, bodies and total,
``poses`` (T, obstacles, k) if rigid bodies move (each one's pose, as its front end defines
it: x, y and angle in 2D), where springs yield or break ``energy_plastic`` and
``energy_fracture`` (T,), the energy they have taken so far, and ``springs_rest`` and
``springs_intact`` (T, S), every spring's rest length and whether it is intact (the families
of :func:`~sim3d.core.grid.spring_families` end to end, see :func:`spring_arrays`), and
``scene``, the scene as TOML text, so that a saved run says what produced it.
"""

import tomllib
import zipfile
from dataclasses import dataclass, field

import numpy as np

from .atomic import atomic_path
from .errors import SimulationError
from .frontend import FrontEnd
from .scene import Scene, parse_scene

__all__ = ["ENERGY_KINDS", "LOSSES", "Trajectory", "load_trajectory", "spring_arrays"]

#: The surface's kinetic, gravitational, elastic and curvature energy, the gas's inside a box
#: (:mod:`sim3d.pressure`), and the rigid bodies' (kinetic and gravitational, of
#: dynamic ones; 0 without).
ENERGY_KINDS = ("kinetic", "gravitational", "elastic", "curvature", "gas", "bodies")
#: What springs that yield and break have taken so far [J]: plastic flow's heat, and the
#: energy of the springs that broke. The stored energies' total plus these is what the
#: forces' work makes it.
LOSSES = ("plastic", "fracture")


def spring_arrays(flat: np.ndarray, families) -> list[np.ndarray]:
    """A sample's springs, saved end to end (S,), as one array a spring family."""
    sizes = np.cumsum([family.inside.size for family in families])[:-1]
    return np.split(flat, sizes)


@dataclass(eq=False)
class Trajectory:
    """t: times [s] (T,); x: positions [m] and v: velocities [m/s], (T, rows, cols, dim);
    energy: kind -> (T,) [J] for each of :data:`ENERGY_KINDS`, of any other term's that stores
    energy (by its ``energy_name``), and "total" (the stored energy), and of :data:`LOSSES`
    where springs yield or break;
    poses: (T, obstacles, k), the pose of each obstacle of the run's world of moving bodies,
    in the order of the scene's body tables (2D: x, y [m] and angle [rad]), or None;
    springs: {"rest": (T, S) [m], "intact": (T, S) bool} where springs yield or break, else
    None (see :func:`spring_arrays`)."""

    scene: Scene
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    energy: dict[str, np.ndarray] = field(default_factory=dict)
    poses: np.ndarray | None = None
    springs: dict[str, np.ndarray] | None = None

    def _repr_html_(self) -> str:
        """In a notebook, a run shows itself as an animation (see :func:`sim3d.apps.render.show`)."""
        from ..apps import render  # matplotlib loads only when a picture is drawn
        return render.show(self)._repr_html_()

    def sample_at(self, time: float) -> int:
        """Index of the saved sample nearest to ``time`` [s]."""
        return int(np.argmin(np.abs(self.t - time)))

    def save(self, path) -> None:
        """Write the run to ``path`` (``.npz``), atomically."""
        arrays = {"t": self.t, "x": self.x, "v": self.v, "scene": np.array(self.scene.to_toml())}
        arrays.update({f"energy_{kind}": values for kind, values in self.energy.items()})
        if self.poses is not None:
            arrays["poses"] = self.poses
        if self.springs is not None:
            arrays.update({f"springs_{name}": values for name, values in self.springs.items()})
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)


def load_trajectory(path, front_end: FrontEnd) -> Trajectory:
    """Read a run of ``front_end``'s written by :meth:`Trajectory.save`; a file that is not one
    is a :class:`~sim3d.core.errors.SimulationError` naming it."""
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = {"t", "x", "v", "scene"} - set(data.files)
            if missing:
                raise SimulationError(f"{path}: not a saved run (it has no {', '.join(sorted(missing))})")
            scene = parse_scene(tomllib.loads(str(data["scene"])), str(path), front_end)
            energy = {k.removeprefix("energy_"): data[k] for k in data.files if k.startswith("energy_")}
            if energy:           # a run saved before the gas had its energy
                energy.setdefault("gas", np.zeros_like(data["t"]))
            poses = data["poses"] if "poses" in data.files else None
            springs = ({k.removeprefix("springs_"): data[k] for k in data.files if k.startswith("springs_")}
                       or None)
            return Trajectory(scene, data["t"], data["x"], data["v"], energy, poses, springs)
    except OSError as error:
        raise SimulationError(f"{path}: cannot read it: {error.strerror or error}") from None
    except (ValueError, EOFError, zipfile.BadZipFile, tomllib.TOMLDecodeError) as error:
        if isinstance(error, SimulationError):
            raise
        raise SimulationError(f"{path}: not a saved run (an .npz written by 'run --save')") from None
