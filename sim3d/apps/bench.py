"""Speed against error: runs of a scene over a ladder of dt for each integrator, measured
against a reference, the way ODE-solver suites draw work-precision diagrams.

- The reference is the project's own: RK4 at a dt far below the ladder's, and its accuracy is
  checked by halving that dt once more: the change must be far below the smallest error the
  ladder reports (:attr:`Reference.self_error`).
- Error: the distance between corresponding points of a run and the reference at the
  sample times, in grid spacings: the largest (``max``), the RMS, and at the final time.
- Energy drift: the largest |E(t) - E(0)| over the system's energy scale
  (:meth:`~sim3d.core.model.Model.energy_scale`, for the paper scene the work of gravity over the
  net's size), which, unlike E(0), does not depend on where the origin is.
- Cost: wall time of the whole run, the median of repeats.

All dts of a ladder divide its sample interval, so every run is sampled at the same times.
"""

import os
import platform
import statistics
import time
from dataclasses import dataclass

import numpy as np

from ..core.errors import BlowUpError
from ..core.integrators import INTEGRATORS
from ..core.scene import Scene
from ..core.simulate import build_model, simulate

__all__ = ["Reference", "Row", "format_table", "ladder", "machine", "reference", "work_precision"]


def machine() -> str:
    """The machine a measurement was made on: CPU, cores, Python, NumPy."""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor() or platform.machine()
    return f"{cpu} ({os.cpu_count()} cores), Python {platform.python_version()}, NumPy {np.__version__}"


@dataclass(frozen=True)
class Reference:
    x: np.ndarray            # positions at the sample times, (T, rows, cols, dim)
    dt: float
    self_error: float        # in spacings: how much halving its dt changed it
    duration: float = 0.0    # the simulated time [s] (the scene's, rounded to whole coarsest steps)


@dataclass(frozen=True)
class Row:
    integrator: str
    dt: float
    seconds: float | None    # None: the run blew up
    max_error: float | None
    rms_error: float | None
    final_error: float | None
    energy_drift: float | None


def ladder(scene: Scene, rungs: int = 6, coarsest: float | None = None) -> list[float]:
    """dts from ``coarsest`` (default: 8 times the scene's dt) halving ``rungs - 1`` times."""
    coarsest = coarsest or 8 * scene.dt
    return [coarsest / 2**k for k in range(rungs)]


def _sampled(scene: Scene, dts) -> Scene:
    """The scene sampled every ``max(dts)`` seconds, which every dt of the ladder divides, for
    a whole number of them (the duration rounded to the nearest, at least one): every run of
    the ladder then has its samples at the same times."""
    coarsest = max(dts)
    return scene.replace(sample_every=coarsest, duration=coarsest * max(1, round(scene.duration / coarsest)))


def reference(scene: Scene, finest: float, refine: int = 8) -> Reference:
    """RK4 at ``finest / refine``, checked against RK4 at half that."""
    dt = finest / refine
    run = simulate(scene.replace(integrator="rk4", dt=dt))
    finer = simulate(scene.replace(integrator="rk4", dt=dt / 2))
    return Reference(run.x, dt, _distances(finer.x, run.x, scene.spacing).max(), scene.duration)


def _distances(x, ref, spacing):
    return np.linalg.norm(x - ref, axis=-1) / spacing


def work_precision(scene: Scene, integrators=tuple(INTEGRATORS), dts=None, repeat: int = 3, ref=None):
    """(rows, reference): one row per integrator and dt of the ladder."""
    dts = dts or ladder(scene)
    scene = _sampled(scene, dts)
    ref = ref or reference(scene, min(dts))
    scale = build_model(scene).energy_scale()
    rows = []
    for name in integrators:
        for dt in dts:
            rows.append(_measure(scene.replace(integrator=name, dt=dt), ref, repeat, scale))
    return rows, ref


def _measure(scene: Scene, ref: Reference, repeat: int, scale: float) -> Row:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        try:
            run = simulate(scene)
        except BlowUpError:
            return Row(scene.integrator, scene.dt, None, None, None, None, None)
        times.append(time.perf_counter() - start)
    distance = _distances(run.x, ref.x, scene.spacing)
    total = run.energy["total"]
    drift = float(np.abs(total - total[0]).max() / scale)
    if not np.isfinite(distance).all() or distance.max() > 1e3:
        return Row(scene.integrator, scene.dt, None, None, None, None, None)
    return Row(scene.integrator, scene.dt, statistics.median(times), float(distance.max()),
               float(np.sqrt(np.mean(distance**2))), float(distance[-1].max()), drift)


def format_table(scene: Scene, rows, ref: Reference) -> str:
    """The rows as a Markdown table, with a line on the reference."""
    lines = [f"{scene.name}, {ref.duration:g} s simulated: error in grid spacings against RK4 at dt = {ref.dt:.3g} s "
             f"(itself within {ref.self_error:.1e} spacings of RK4 at half that dt)", "",
             "| integrator | dt [s] | wall time [s] | max error | RMS error | final error | energy drift |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        if r.seconds is None:
            lines.append(f"| {r.integrator} | {r.dt:.4g} | blew up | | | | |")
        else:
            lines.append(f"| {r.integrator} | {r.dt:.4g} | {r.seconds:.3f} | {r.max_error:.2e} | {r.rms_error:.2e} "
                         f"| {r.final_error:.2e} | {r.energy_drift:.2e} |")
    return "\n".join(lines)
