"""Closed objects made of faces (sim3d.closed, sim3d.pressure): a tube whose
columns wrap round, a box of six faces stitched at their edges, and the gas inside a box.

Against physics: every spring and angular spring starts at rest; the forces are minus the
gradient of the energy, the gas's included; the energy with the gas's is conserved, to second
order with velocity Verlet; at equilibrium the springs hold the gas at the pressure Boyle's law
gives for the volume the surface encloses; the seams carry the forces a face carries inside it
(a tube turned by one column, a cube under its 48 symmetries, are the same runs); a pillow keeps
its volume when it lands and a box with neither gas nor angular springs collapses."""

import itertools

import numpy as np
import pytest

import sim3d
from sim3d.closed import box_cells, cells_of, tube_cells
from sim3d.core.errors import SceneError
from sim3d.core.grid import as_vector_field, vector_field
from sim3d.core.simulate import build_model
from sim3d.core.static import solve_static
from sim3d.pressure import Pressure, enclosed_volume


def scene(**values):
    base = {"dim": 3, "km": 50.0, "kc": 0.02, "spacing": 0.1, "mass": 0.01, "gravity": [0.0, 0.0, 0.0],
            "backend": "numpy", "dt": 5e-4, "duration": 0.2, "sample_every": 0.01}
    return sim3d.parse_scene({**base, **values})


TUBE = {"surface": "tube", "rows": 5, "cols": 8}
BOX = {"surface": "box", "rows": 4, "cols": 5, "layers": 3}


def potential(model, x) -> float:
    e = model.energies(as_vector_field(x), np.zeros_like(x))
    return e["gravitational"] + e["elastic"] + e["curvature"] + e["gas"]


@pytest.mark.parametrize("shape", [TUBE, BOX], ids=["tube", "box"])
def test_every_spring_and_angular_spring_starts_at_rest(shape):
    model = build_model(scene(**shape))
    state = model.initial_state()
    energies = model.energies(state.x, state.v)
    assert model.surface.angle_count > 0 and energies["elastic"] == 0.0 and energies["curvature"] < 1e-28
    assert np.abs(model.force(state.x, state.v)).max() < 1e-12


def test_a_tube_starts_on_circles_of_its_circumference_with_its_seam_stitched():
    s = scene(**TUBE, origin=[0.3, 1.0, -0.2], row_dir=[0.0, -1.0, 0.0], col_dir=[1.0, 0.0, 0.0])
    model = build_model(s)
    x = model.surface.positions
    assert np.allclose(x[0, 0], s.origin) and np.allclose(x[1, 0], [0.3, 0.9, -0.2])
    radius = s.cols * s.spacing / (2 * np.pi)
    axis = x[:, :, [0, 2]].mean(axis=1)
    assert np.allclose(np.linalg.norm(x[:, :, [0, 2]] - axis[:, None], axis=2), radius)
    assert x[0, 1, 0] > x[0, 0, 0]                              # M[0, 1] a step along col_dir
    pairs = {frozenset(p) for f in model.surface.families for p in zip(f.start.tolist(), f.end.tolist())}
    cols = s.cols
    for i in range(s.rows):                                     # the seam: M[i, cols - 1] beside M[i, 0]
        assert frozenset((i * cols + cols - 1, i * cols)) in pairs
    assert model.surface.spring_count == 5 * 8 + 4 * 8 + 2 * 4 * 8


def test_a_box_has_the_springs_of_its_six_faces_once_and_encloses_its_volume():
    s = scene(**BOX)
    model = build_model(s)
    rows, cols, layers = 4, 5, 3
    faces = [(rows, cols), (rows, cols), (rows, layers), (rows, layers), (cols, layers), (cols, layers)]
    in_faces = sum(m * (n - 1) + n * (m - 1) + 2 * (m - 1) * (n - 1) for m, n in faces)
    on_edges = 4 * ((rows - 1) + (cols - 1) + (layers - 1))     # each edge's springs are in two faces
    assert model.surface.spring_count == in_faces - on_edges
    assert model.surface.present.sum() == rows * cols * layers - (rows - 2) * (cols - 2) * (layers - 2)
    volume = enclosed_volume(as_vector_field(model.surface.positions), cells_of(s))
    assert volume == pytest.approx((rows - 1) * (cols - 1) * (layers - 1) * 0.1**3, rel=1e-12)
    assert len(box_cells(rows, cols, layers)) == 2 * ((rows - 1) * (cols - 1) + (rows - 1) * (layers - 1)
                                                      + (cols - 1) * (layers - 1))
    assert len(tube_cells(5, 8)) == 4 * 8


def test_the_enclosed_volume_is_a_sphere_s_for_a_box_blown_round_and_follows_any_linear_map():
    """The volume, checked against geometry: a box's points moved onto a sphere enclose a little
    less than the sphere (an inscribed polyhedron), less and less so the finer the box; and a
    linear map A scales it by det A."""
    errors = []
    for n in (7, 13):
        s = scene(surface="box", rows=n, cols=n, layers=n, spacing=1.0 / (n - 1), origin=[-0.5, -0.5, -0.5],
                  row_dir=[1.0, 0.0, 0.0], col_dir=[0.0, 1.0, 0.0])
        x = build_model(s).surface.positions.copy()
        on = s.point_masks()[0]
        x[on] /= np.linalg.norm(x[on], axis=1, keepdims=True)              # onto the unit sphere
        volume = enclosed_volume(as_vector_field(x), cells_of(s))
        errors.append(4 / 3 * np.pi - volume)
    assert 0 < errors[1] < errors[0] / 3 and errors[1] < 0.01 * 4 / 3 * np.pi
    A = np.array([[1.3, 0.2, -0.1], [0.0, 0.8, 0.4], [0.3, 0.0, 1.1]])
    mapped = enclosed_volume(as_vector_field(x @ A.T), cells_of(s))
    assert mapped == pytest.approx(np.linalg.det(A) * volume, rel=1e-12)


def test_below_its_smallest_volume_the_gas_still_pushes_as_minus_its_energy_s_gradient():
    s = scene(surface="box", rows=3, cols=3, layers=3, pressure=100.0)
    model = build_model(s)
    gas = next(term for term in model.terms if isinstance(term, Pressure))
    centre = model.surface.positions[s.point_masks()[0]].mean(axis=0)
    x = as_vector_field(centre + 0.05 * (model.surface.positions - centre))     # V / V0 = 1.25e-4
    assert gas.volume(x) < 1e-3 * gas.v0
    force = _gas_force(model, gas, x)
    point, h = tuple(np.argwhere(s.point_masks()[0])[0]), 1e-7
    for d in range(3):
        plus, minus = x.copy(), x.copy()
        plus[point][d] += h
        minus[point][d] -= h
        gradient = (gas.energy(as_vector_field(plus), None, None) - gas.energy(as_vector_field(minus), None, None)) / (2 * h)
        assert force[point][d] == pytest.approx(-gradient, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("shape", [TUBE, {**BOX, "pressure": 200.0}], ids=["tube", "box with gas"])
def test_the_forces_are_minus_the_gradient_of_the_energy(shape):
    model = build_model(scene(**shape, gravity=[0.0, -9.81, 0.0]))
    rng = np.random.default_rng(4)
    present = model.surface.present
    x = as_vector_field(model.surface.positions + 0.02 * rng.standard_normal(model.surface.positions.shape)
                        * present[..., None])
    force = model.force(x)
    h, worst = 1e-6, 0.0
    for point in map(tuple, np.argwhere(present)[::3]):
        for d in range(3):
            plus, minus = x.copy(), x.copy()
            plus[point][d] += h
            minus[point][d] -= h
            worst = max(worst, abs(force[point][d] + (potential(model, plus) - potential(model, minus)) / (2 * h)))
    assert worst < 1e-7 * np.abs(force).max()


def test_the_energy_with_the_gas_s_is_conserved_to_second_order_with_velocity_verlet():
    drifts = []
    for dt in (1e-3, 5e-4):
        run = sim3d.simulate(scene(**BOX, pressure=200.0, integrator="velocity-verlet", dt=dt, duration=0.4))
        total = run.energy["total"]
        assert np.ptp(run.energy["gas"]) > 1.0 * np.ptp(total) * 100      # the gas does work...
        drifts.append(np.ptp(total))                                      # ... and the books balance
    assert drifts[1] < drifts[0] / 3.5
    assert drifts[1] < 1e-3 * np.ptp(run.energy["gas"])


@pytest.mark.parametrize("km", [30.0, 120.0])
def test_at_rest_the_springs_hold_the_gas_at_boyle_s_pressure_for_the_volume_enclosed(km):
    """A box blown up by its gas, without gravity, damped to rest: the pressure the springs hold
    (their virial: sum x . F_springs = -3 P V, V of degree 3 in x) is p0 V0 / V."""
    s = scene(**BOX, pressure=150.0, km=km)
    rest = solve_static(s, tolerance=1e-10)
    model = build_model(s)
    x = as_vector_field(rest.x)
    gas = next(term for term in model.terms if isinstance(term, Pressure))
    volume = gas.volume(x)
    springs = model.force(x) - _gas_force(model, gas, x)
    measured = -float(np.sum(x * springs)) / (3 * volume)
    assert volume > 1.1 * gas.v0                                  # it blew up
    assert rest.residual <= 1e-10 < 1e-8 * np.abs(springs).max()    # at rest: the gas holds the springs
    assert measured == pytest.approx(150.0 * gas.v0 / volume, rel=1e-6)


def _gas_force(model, gas, x):
    force = vector_field(*x.shape)
    gas.add_force(force, x, None, 0.0, None, None)
    return force


def test_a_tube_turned_by_one_column_is_the_same_run():
    """Hung by its top ring, gravity along its axis: the seam between column cols - 1 and 0 is
    like every other, so turning the tube about its axis by 2 pi / cols moves column j onto j + 1."""
    s = scene(**{**TUBE, "rows": 6, "cols": 10}, fixed=[[0, "*"]], gravity=[0.0, -9.81, 0.0],
              row_dir=[0.0, -1.0, 0.0], col_dir=[1.0, 0.0, 0.0], duration=0.5)
    run = sim3d.simulate(s)
    axis_point = build_model(s).surface.positions[0].mean(axis=0)
    turn = 2 * np.pi / s.cols        # about y, from col_dir (x) towards -(row_dir x col_dir) (-z): j to j + 1
    c, si = np.cos(turn), np.sin(turn)
    rotation = np.array([[c, 0.0, -si], [0.0, 1.0, 0.0], [si, 0.0, c]])
    x = run.x - axis_point
    turned = x @ rotation.T
    assert np.abs(run.x[0, :, 1] - axis_point - turned[0, :, 0]).max() < 1e-12    # the start, as laid out
    assert np.ptp(x[:, -1, 0, 1]) > 0.01                                          # it moves
    assert np.abs(np.roll(x, -1, axis=2) - turned).max() < 1e-9


def _cube_symmetries():
    """The 48 symmetries of a cube: signed permutations of the three axes."""
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            matrix = np.zeros((3, 3))
            matrix[range(3), perm] = signs
            yield matrix


def _node_map(n: int, matrix: np.ndarray) -> np.ndarray:
    """For a cube of n points a side: the flat M index each node goes to under ``matrix``."""
    index = np.full((n, n, n), -1)
    for a, b, c in itertools.product(range(n), repeat=3):
        if min(a, b, c) == 0 or max(a, b, c) == n - 1:
            index[a, b, c] = (c * n + a) * n + b
    moved = np.full(n * n * n, -1)
    centre = (n - 1) / 2
    for node in itertools.product(range(n), repeat=3):
        if index[node] >= 0:
            image = np.rint(matrix @ (np.array(node) - centre) + centre).astype(int)
            moved[index[node]] = index[tuple(image)]
    return moved


@pytest.mark.parametrize("dropped", [False, True], ids=["blown up", "dropped flat"])
def test_a_cube_of_one_material_keeps_its_symmetries(dropped):
    """The seams carry a face's forces: blown up by its gas the cube keeps all 48 of its
    symmetries; dropped flat on the floor, the 8 that keep the floor where it is."""
    n = 5
    values = {"surface": "box", "rows": n, "cols": n, "layers": n, "pressure": 100.0, "duration": 0.3,
              "row_dir": [1.0, 0.0, 0.0], "col_dir": [0.0, 1.0, 0.0], "origin": [-0.2, -0.2, 0.1]}
    if dropped:   # the lattice's third axis, x cross y, is up
        values.update(gravity=[0.0, 0.0, -9.81], row_dir=[1.0, 0.0, 0.0], col_dir=[0.0, 1.0, 0.0],
                      obstacles=[{"shape": "half-plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}])
    run = sim3d.simulate(scene(**values))
    centre = np.array([0.0, 0.0, 0.1 + 0.2])
    flat = run.x.reshape(len(run.t), -1, 3)
    assert np.ptp(flat[:, :, 2]) > 0.05
    kept = 0
    for matrix in _cube_symmetries():
        if dropped and not np.allclose(matrix[2], [0, 0, 1]):
            continue
        moved = _node_map(n, matrix)
        on = moved >= 0
        image = (flat[:, on] - centre) @ matrix.T + centre      # dropped: matrix keeps z, so the floor
        assert np.abs(image - flat[:, moved[on]]).max() < 1e-9, matrix
        kept += 1
    assert kept == (8 if dropped else 48)


def _volumes(run):
    cells = cells_of(run.scene)
    return np.array([enclosed_volume(as_vector_field(x), cells) for x in run.x])


def test_the_pillow_keeps_its_volume_when_it_lands_and_without_gas_or_bending_it_collapses():
    pillow = sim3d.load_scene("pillow")
    landed = sim3d.simulate(pillow)
    full = _volumes(landed)
    flat = _volumes(sim3d.simulate(pillow.replace(pressure=0.0, kc=0.0)))
    bottom = landed.x[:, landed.scene.point_masks()[0], 1].min(axis=1)
    assert bottom[-1] > -1e-9 and bottom[-1] < 0.01                                   # on the floor
    assert full[-1] >= 0.8 * full[0] and full.min() >= 0.8 * full[0]
    assert flat[-1] < 0.5 * flat[0]


@pytest.mark.parametrize("shape", [TUBE, {**BOX, "pressure": 200.0}], ids=["tube", "box with gas"])
def test_numba_and_numpy_give_the_same_closed_run(shape):
    """The compiled kernels of listed springs, angles and the gas against the numpy terms."""
    s = scene(**shape, gravity=[0.0, -9.81, 0.0], damping=0.01, duration=0.1)
    a, b = sim3d.simulate(s.replace(backend="numpy")), sim3d.simulate(s.replace(backend="numba"))
    assert np.abs(a.x - b.x).max() < 1e-12


@pytest.mark.parametrize("values, message", [
    ({"rows": 4, "cols": 4, "pressure": 100.0}, "'pressure' needs a closed surface, surface = \"box\": a sheet holds no gas"),
    ({**TUBE, "pressure": 100.0}, "a tube holds no gas (a tube is open at its ends)"),
    ({"rows": 4, "cols": 4, "layers": 3}, "'layers' needs surface = \"box\" (this surface is a sheet)"),
    ({"surface": "box", "rows": 4, "cols": 4}, "'layers' is required for a box"),
    ({"surface": "tube", "rows": 4, "cols": 2}, "'cols' must be at least 3 for a tube"),
    ({**TUBE, "absent": [[0, 0]]}, "'absent' cannot cut a tube"),
    ({**BOX, "mask": "#####\n" * 4}, "'mask' cannot cut a box"),
    ({**BOX, "fixed": [[5, 2]]}, "'fixed' point [5, 2] is inside the box"),
    ({**BOX, "break_strain": 0.5}, "'break_strain' is not supported on a box yet"),
    ({**TUBE, "wind": [1.0, 0.0, 0.0]}, "'wind' is not supported on a tube yet"),
    ({**TUBE, "self_collision": True}, "'self_collision' is not supported on a tube yet"),
    ({**BOX, "pressure": -1.0}, "'pressure' must not be negative"),
    ({"surface": "bag", "rows": 4, "cols": 4}, "'surface' must be one of sheet, tube, box"),
    ({**BOX, "col_dir": [0.6, 0.8, 0.0], "row_dir": [1.0, 0.0, 0.0]}, "'col_dir' must be perpendicular to row_dir"),
    ({"surface": "box", "rows": 400, "cols": 400, "layers": 400}, "'rows' x cols x layers = 64000000 points: more"),
])
def test_bad_closed_surfaces_are_named_in_one_line(values, message):
    with pytest.raises(SceneError) as error:
        scene(**values)
    assert message in str(error.value) and "\n" not in str(error.value)


def test_2d_scenes_have_no_closed_surfaces():
    with pytest.raises(SceneError, match="'surface' needs dim = 3: a tube or a box is a 3D object"):
        sim3d.core.scene.parse_scene({"rows": 4, "cols": 4, "surface": "tube"}, "s.toml",
                                     __import__("sim2d").FRONT_END)


def test_a_box_run_is_saved_read_back_and_drawn(tmp_path):
    run = sim3d.simulate(scene(**BOX, pressure=100.0, duration=0.05))
    run.save(tmp_path / "box.npz")
    again = sim3d.load_trajectory(tmp_path / "box.npz")
    assert np.array_equal(again.x, run.x) and again.scene.surface == "box" and again.scene.absent == run.scene.absent
    assert np.array_equal(again.energy["gas"], run.energy["gas"])
    sim3d.save_png(again, tmp_path / "box.png", [0.0, 0.05])
    assert (tmp_path / "box.png").stat().st_size > 5_000


def test_the_live_window_s_ledger_counts_the_gas_and_balances():
    """In the live run, the gas's energy is a stored line of the ledger: with nothing doing work
    from outside, what the ledger cannot explain is the integrator's own error, a small share
    of what the gas gave."""
    from sim3d.apps.live import LiveRun
    live = LiveRun(scene(**BOX, pressure=200.0, integrator="velocity-verlet", duration=1.0))
    live.step(300)
    stored = live.energies()
    assert stored["gas"] < -0.05                                      # the gas gave energy as it expanded
    assert abs(live.residual()) < 1e-3 * abs(stored["gas"])
