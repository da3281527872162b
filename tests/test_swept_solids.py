"""No point passes through a 3D solid, however thin the solid or fast the point (issue: a sheet
dropped at 3.4 m/s fell through a plate 1 cm thick, with no point ever found inside it).

Each step is checked along every point's straight path from where the last step left it to
where this one does, sampled at 51 fractions: a path through a solid goes deep into it; one
that slides over a round solid dips in by at most its chord's sag (``L^2 / 8 R``, well under
a quarter of the solid's half-thickness here).
"""

import numpy as np
import pytest

import sim3d
from sim3d.core.integrators import make_integrator
from sim3d.core.simulate import build_model

FLOOR = {"shape": "half-plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0]}
#: thin solids under the sheet's points (its rows and columns fall at -0.225 + 0.05 k), and
#: half their thickness [m]
THIN = {
    "plate": ({"shape": "box", "center": [0.0, 0.3, 0.0], "size": [0.8, 0.01, 0.8]}, 0.005),
    "tilted plate": ({"shape": "box", "center": [0.0, 0.3, 0.0], "size": [0.8, 0.01, 0.8], "angles": [10, 30, 5]},
                     0.005),
    "disc": ({"shape": "cylinder", "center": [0.0, 0.3, 0.0], "radius": 0.4, "height": 0.01}, 0.005),
    "rod": ({"shape": "capsule", "start": [-0.5, 0.3, 0.025], "end": [0.5, 0.3, 0.025], "radius": 0.004}, 0.004),
    "ball": ({"shape": "sphere", "center": [0.025, 0.3, 0.025], "radius": 0.01}, 0.01),
}


def _sheet(solid, height, damping, dt=0.002, duration=None, origin=None):
    """The issue's sheet: 10 x 10, spacing 0.05 m, 3 g a point, km = 120, kc = 5e-4, over a
    floor, at dt = 2 ms (0.56 of its stable dt), for its fall onto the solid and 0.15 s more."""
    duration = duration or np.sqrt(2 * (height - 0.3) / 9.81) + 0.15
    return sim3d.parse_scene(dict(
        name="drop", dim=3, rows=10, cols=10, spacing=0.05, mass=0.003, km=120.0, kc=5e-4, damping=damping,
        gravity=[0.0, -9.81, 0.0], origin=origin or [-0.225, height, -0.225], row_dir=[0.0, 0.0, 1.0],
        col_dir=[1.0, 0.0, 0.0], dt=dt, duration=duration, obstacles=[solid, FLOOR]))


def _run(scene, velocity=None):
    """(the deepest any path between step ends went into the solid [m], how many points ended a
    step inside it, the last state)."""
    model = build_model(scene)
    solid = model.contacts.solids[0]
    state, step = model.initial_state(), make_integrator("semi-implicit-euler", model)
    if velocity is not None:
        state.v[...] = velocity
    fractions = np.linspace(0.0, 1.0, 51)[None, :, None]
    deepest, ended_inside = 0.0, 0
    for _ in range(scene.step_count):
        before = state.x.reshape(-1, 3).copy()
        step.step(state, scene.dt)
        after = state.x.reshape(-1, 3)
        path = (before[:, None, :] + fractions * (after - before)[:, None, :]).reshape(-1, 3)
        deepest = max(deepest, -float(solid.query(path)[0].min()))
        ended_inside += int(np.count_nonzero(solid.contains(after)))
    return deepest, ended_inside, state


@pytest.mark.parametrize("name", THIN)
@pytest.mark.parametrize("height, damping", [(1.2, 0.006), (3.6, 0.0)])
def test_a_sheet_dropped_fast_on_a_thin_solid_never_passes_through_it(name, height, damping):
    """At 3.1 m/s (from 1.2 m, damped: 6.2 mm a step) and 8.0 m/s (from 3.6 m, undamped: 16 mm
    a step, more than three times the plate's thickness)."""
    solid, half_thickness = THIN[name]
    deepest, ended_inside, state = _run(_sheet(solid, height, damping))
    assert ended_inside == 0
    assert deepest < 0.25 * half_thickness
    if name in ("plate", "disc"):                          # (the tilted plate lets it slide off)
        assert state.x[..., 1].min() > 0.3, "it lies on the plate, not on the floor"


@pytest.mark.parametrize("origin, velocity", [([-0.9, 0.303], [6.0, -0.4]), ([-0.45, 0.306], [6.0, -0.3])])
def test_a_sheet_thrown_at_a_plates_edge_does_not_cut_through_it(origin, velocity):
    """Thrown sideways at 6 m/s, 12 mm a step: from within the plate's thickness (2 mm under its
    top face), so that it meets the side face head on; and from 1 mm above the top face, half of
    it over the plate already, so that it comes down onto the top face 3 degrees from it and
    meets the edge at about that angle."""
    solid, _ = THIN["plate"]
    scene = _sheet(solid, None, 0.0, duration=0.3, origin=[origin[0], origin[1], -0.225])
    deepest, ended_inside, state = _run(scene, velocity=np.array([velocity[0], velocity[1], 0.0]))
    assert ended_inside == 0
    assert deepest == 0.0
