"""A plain-text account of what a scene models, from the model that would run it.

It lists the terms that are actually built — a force with a zero coefficient, or a
constraint with nothing to act on, is shown as "off (not evaluated)" because it is not in
the model at all.
"""

import numpy as np

from .integrators import INTEGRATORS
from .scene import Scene
from .simulate import build_model
from .stability import stability

__all__ = ["describe"]


def _vector(values) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def _wind(scene: Scene) -> str:
    text = f"w = {_vector(scene.wind)} m/s, drag k = {scene.wind_drag:g} kg/m^3"
    if scene.wind_gust:
        text += f", gusts of {scene.wind_gust:g} x every {scene.wind_period:g} s"
    return text


def _obstacle(spec: dict) -> str:
    """One obstacle in a few words: its shape, how its body moves (2D rigid bodies), its friction."""
    details = []
    body = spec.get("body", "static")
    if body == "dynamic":
        details.append(f"dynamic, {spec['mass']:g} kg")
    elif body == "kinematic":
        motion = [f"v = {_vector(spec['velocity'])} m/s"] if any(spec["velocity"]) else []
        motion += [f"{spec['angular_velocity']:g} deg/s"] if spec["angular_velocity"] else []
        details.append("kinematic" + (f", {', '.join(motion)}" if motion else ""))
    if spec["friction"]:
        details.append(f"friction {spec['friction']:g}")
    return spec["shape"] + (f" ({'; '.join(details)})" if details else "")


def describe(scene: Scene) -> str:
    """Several lines: surface, springs, forces, constraints, time stepping."""
    model = build_model(scene)
    surface = model.surface
    active = {term.name for term in model.terms}
    masses = surface.mass[surface.present]
    mass = f"{masses[0]:g} kg per point" if np.all(masses == masses[0]) else \
        f"{masses.min():g} to {masses.max():g} kg per point"
    kinds = surface.spring_count_by_kind()
    absent = int((~surface.present).sum())

    def state(name, text):
        return text if name in active else "off (coefficient 0: not evaluated)"

    lines = [
        f"{scene.name}: {scene.description}" if scene.description else scene.name,
        f"  file:        {scene.source}",
        f"  surface:     {scene.rows} x {scene.cols} points in {scene.dim}D"
        + (f" ({absent} absent)" if absent else "")
        + f", spacing r = {scene.spacing:g} m, {mass} ({masses.sum():g} kg in all)",
        f"  springs:     {surface.spring_count} Hooke springs ({kinds['structural']} along rows and "
        f"columns, {kinds['shear']} diagonal), rest lengths from the initial grid",
        f"  angular:     {surface.angle_count} curvature and torsion springs (rest angle 180 deg)",
        "  forces:",
        f"    gravity      {state('gravity', f'm g, g = {_vector(scene.gravity)} m/s^2')}",
        f"    elasticity   {state('elasticity', f'km = {scene.km:g} N/m')}",
        f"    curvature    {state('curvature', f'kc = {scene.kc:g} N m/rad^2')}",
        f"    damping      {state('damping', f'-c v, c = {scene.damping:g} kg/s')}",
        f"    wind         {state('wind', _wind(scene))}",
        "  constraints:",
        f"    fixed points {len(scene.fixed)}" + (f": {', '.join(f'[{i}, {j}]' for i, j in scene.fixed)}"
                                                  if 0 < len(scene.fixed) <= 8 else ""),
        f"    obstacles    {', '.join(_obstacle(o) for o in scene.obstacles) or 'none (no contact pass)'}",
        f"  time:        dt = {scene.dt:g} s, {scene.step_count} steps ({scene.step_count * scene.dt:g} s), "
        f"a sample every {scene.sample_stride * scene.dt:g} s",
        f"  integrator:  {scene.integrator}: {INTEGRATORS[scene.integrator].summary}",
        f"  stability:   {stability(model).describe(scene.integrator)}",
    ]
    g = float(np.linalg.norm(scene.gravity))
    if scene.km and g:
        group = float(masses.max()) * g / (scene.km * scene.spacing)
        lines.append(f"  m g / (km r) = {group:.3g}: one point's weight stretches one spring by "
                     f"{group:.3g} grid spacings")
    return "\n".join(lines)
