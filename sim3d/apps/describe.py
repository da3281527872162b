"""A plain-text account of what a scene models, from the model that would run it.

It lists the terms that are actually built — a force with a zero coefficient, or a
constraint with nothing to act on, is shown as "off (not evaluated)" because it is not in
the model at all.
"""

import numpy as np

from ..core.forces.base import twin_of
from ..core.integrators import INTEGRATORS
from ..core.keys import SCENE_KEYS
from ..core.scene import Scene
from ..core.simulate import build_model
from ..core.stability import stability

__all__ = ["describe", "scene_value"]

_BACKENDS = {"numba": "numba (the forces and updates compiled, on every core)",
             "numpy": "numpy (the readable reference, one array operation at a time)"}


def _vector(values) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def scene_value(scene: Scene, key: str, symbol: str | None = None) -> str:
    """``symbol = value unit`` of a scene key, its unit from the table of scene keys."""
    value = getattr(scene, key)
    unit = SCENE_KEYS[key].unit
    shown = _vector(value) if isinstance(value, tuple) else f"{value:g}"
    return f"{symbol or key} = {shown}" + (f" {unit}" if unit else "")


def _obstacle(table, kind) -> str:
    """One obstacle in a few words: its shape, what its kind adds (how a body moves), its friction."""
    details = [kind.describe(table)] if kind.describe is not None else []
    if table.friction:
        details.append(f"friction {table.friction:g}")
    return table.shape + (f" ({'; '.join(d for d in details if d)})" if any(details) else "")


def describe(scene: Scene, model=None) -> str:
    """Several lines: surface, springs, forces, constraints, time stepping. ``model``: the
    scene's, if built already (with terms of one's own, say)."""
    model = model or build_model(scene)
    surface = model.surface
    active = {term.name for term in model.terms}
    masses = surface.mass[surface.present]
    mass = f"{masses[0]:g} kg per point" if np.all(masses == masses[0]) else \
        f"{masses.min():g} to {masses.max():g} kg per point"
    kinds = surface.spring_count_by_kind()
    absent = int((~surface.present).sum())

    obstacles = [_obstacle(o, scene.front_end.obstacle_kinds[o.shape]) for o in scene.obstacles]

    def state(name, text):
        return text if name in active else "off (coefficient 0: not evaluated)"

    lines = [
        f"{scene.name}: {scene.description}" if scene.description else scene.name,
        f"  file:        {scene.source}",
        f"  surface:     {_surface(scene, absent)}"
        + f", spacing r = {scene.spacing:g} m, {mass} ({masses.sum():g} kg in all)",
        f"  springs:     {surface.spring_count} Hooke springs ({kinds['structural']} along rows and "
        f"columns, {kinds['shear']} diagonal), rest lengths from the initial "
        + ("grid" if scene.surface == "sheet" else "shape, across the seams as inside a face"),
        *([f"               {_inelastic(scene)}"] if model.inelastic is not None else []),
        f"  angular:     {surface.angle_count} curvature and torsion springs "
        + ("(rest angle 180 deg)" if scene.surface == "sheet" else "(at rest in the initial shape: bent round "
           + ("the tube)" if scene.surface == "tube" else "the box's edges, none at its corners)"))
        if "curvature" in active else "  angular:     none (kc = 0: no curvature and torsion springs are built)",
        "  forces:",
        f"    gravity      {state('gravity', 'm g, ' + scene_value(scene, 'gravity', 'g'))}",
        f"    elasticity   {state('elasticity', scene_value(scene, 'km'))}",
        f"    curvature    {state('curvature', scene_value(scene, 'kc'))}",
        f"    damping      {state('damping', '-c v, ' + scene_value(scene, 'damping', 'c'))}",
        *(f"    {name:<12} {state(name, text)}" for name, text in scene.front_end.describe_forces(scene)),
        *([f"    pressure     {_gas(model)}"] if scene.pressure else []),
        *(f"    {term.name:<12} {type(term).__name__} (a term of one's own)" for term in _own_terms(model, scene)),
        "  constraints:",
        f"    fixed points {len(scene.fixed)}" + (f": {', '.join(f'[{i}, {j}]' for i, j in scene.fixed)}"
                                                  if 0 < len(scene.fixed) <= 8 else ""),
        f"    obstacles    {', '.join(obstacles) or 'none (no contact pass)'}",
        *([f"    itself       {scene.layer_thickness:g} m between layers, friction {scene.self_friction:g} "
           "(self-collision)"] if scene.self_collision else []),
        *([f"  start:       thrown: the free points' speeds up to {_fastest(model):g} m/s (velocity)"]
          if model.initial_velocity is not None else []),
        f"  time:        dt = {scene.dt:g} s, {scene.step_count} steps ({scene.step_count * scene.dt:g} s), "
        f"a sample every {scene.sample_stride * scene.dt:g} s",
        f"  integrator:  {scene.integrator}: {INTEGRATORS[scene.integrator].summary}",
        f"  backend:     {_BACKENDS[scene.backend]}",
        *([f"               {_compiled(model)}"] if model.compiled is not None else []),
        f"  stability:   {stability(model).describe(scene.integrator)}",
    ]
    g = float(np.linalg.norm(scene.gravity))
    if scene.km and g:
        group = float(masses.max()) * g / (scene.km * scene.spacing)
        lines.append(f"  m g / (km r) = {group:.3g}: one point's weight stretches one spring by "
                     f"{group:.3g} grid spacings")
    return "\n".join(lines)


def _own_terms(model, scene) -> list:
    """The model's terms that neither the scene's keys nor its front end made."""
    named = {"gravity", "elasticity", "curvature", "damping", "pressure"}
    named |= {name for name, _ in scene.front_end.describe_forces(scene)}
    return [term for term in model.terms if term.name not in named]


def _compiled(model) -> str:
    """Which terms the kernels compute on the numba backend, and which run their own numpy code."""
    compiled = model.compiled
    twins = [term.name for _, term in compiled.terms]
    own = [f"{term.name} ({'no compiled twin' if twin_of(term) is None else 'a second ' + twin_of(term)})"
           for n, term in enumerate(model.terms) if n not in compiled.indices]
    return (f"compiled (sim3d/core/kernels.py): {', '.join(twins) or 'none'}"
            + (f"; their own numpy code: {', '.join(own)}" if own else ""))


def _surface(scene, absent: int) -> str:
    """The surface: a sheet's grid (and what it leaves out), a tube, a box."""
    if scene.surface == "tube":
        return (f"a tube of {scene.rows} x {scene.cols} points in 3D, its columns wrapping round "
                f"(circumference {scene.cols * scene.spacing:g} m)")
    if scene.surface == "box":
        return (f"a closed box of {scene.rows} x {scene.cols} x {scene.layers} points, "
                f"{scene.rows * scene.cols * scene.layers - absent} on its six faces "
                f"(M is {scene.layers * scene.rows} x {scene.cols})")
    cut = f" ({absent} absent{_shape(scene)})" if absent else ""
    return f"{scene.rows} x {scene.cols} points in {scene.dim}D{cut}"


def _gas(model) -> str:
    """The gas inside a box."""
    gas = next(term for term in model.terms if term.name == "pressure")
    return (f"P A n on each point's patch, isothermal P V = p0 V0: p0 = {gas.p0:g} Pa, "
            f"V0 = {gas.v0:.4g} m³")


def _shape(scene) -> str:
    """Where the surface's shape comes from, if a mask gives it."""
    if scene.mask_image is not None:
        return f": the shape of the picture {scene.mask_image}"
    return ": the shape of its mask" if scene.mask is not None else ""


def _inelastic(scene) -> str:
    """What the scene's springs do past their elastic range."""
    parts = []
    if scene.yield_strain:
        parts.append(f"yield at a strain of {scene.yield_strain:g} and keep the set (perfect plasticity)")
    if scene.break_strain:
        parts.append(f"break past a strain of {scene.break_strain:g} from their first length")
    return "they " + ", and ".join(parts)


def _fastest(model) -> float:
    return float(np.linalg.norm(model.initial_velocity, axis=-1).max())
