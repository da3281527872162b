"""3D solids answer the obstacle protocol exactly: checked against sampled surfaces and membership."""

import numpy as np
import pytest

from sim3d.solids import Box, Capsule, Cylinder, Sphere, rotation


def _fibonacci(n):
    k = np.arange(n) + 0.5
    polar, azimuth = np.arccos(1 - 2 * k / n), np.pi * (1 + 5**0.5) * k
    return np.stack([np.sin(polar) * np.cos(azimuth), np.cos(polar), np.sin(polar) * np.sin(azimuth)], axis=1)


def _grid(a, b, n):
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    return u.ravel(), v.ravel()


def _sphere_surface(s):
    return s.center + s.radius * _fibonacci(16000)


def _capsule_surface(s):
    axis = s.end - s.start
    unit = axis / np.linalg.norm(axis)
    e1 = np.cross(unit, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(unit, e1)
    u, v = _grid(0, 1, 140)
    ring = np.cos(2 * np.pi * u)[:, None] * e1 + np.sin(2 * np.pi * u)[:, None] * e2
    side = s.start + v[:, None] * axis + s.radius * ring
    ball = s.radius * _fibonacci(16000)
    caps = [s.start + ball[ball @ unit <= 0], s.end + ball[ball @ unit >= 0]]
    return np.concatenate([side] + caps)


def _box_surface(s):
    half, faces = s.size / 2, []
    u, v = _grid(0, 1, 90)
    for k in range(3):
        i, j = [a for a in range(3) if a != k]
        for side in (-1, 1):
            p = np.zeros((u.size, 3))
            p[:, k] = side * half[k]
            p[:, i], p[:, j] = (2 * u - 1) * half[i], (2 * v - 1) * half[j]
            faces.append(p)
    return s.center + np.concatenate(faces) @ s.axes.T


def _cylinder_surface(s):
    e1 = np.cross(s.axis, [1.0, 0, 0] if abs(s.axis[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(s.axis, e1)
    u, v = _grid(0, 1, 200)
    angle = 2 * np.pi * u
    ring = np.cos(angle)[:, None] * e1 + np.sin(angle)[:, None] * e2
    side = s.radius * ring + ((v - 0.5) * s.height)[:, None] * s.axis
    caps = [v[:, None] * s.radius * ring + sign * s.height / 2 * s.axis for sign in (-1, 1)]
    return s.center + np.concatenate([side] + caps)


def _inside(s, p):
    if isinstance(s, Sphere):
        return np.linalg.norm(p - s.center, axis=1) < s.radius
    if isinstance(s, Capsule):
        axis = s.end - s.start
        q = np.clip((p - s.start) @ axis / (axis @ axis), 0, 1)
        return np.linalg.norm(p - (s.start + q[:, None] * axis), axis=1) < s.radius
    if isinstance(s, Box):
        return np.all(np.abs((p - s.center) @ s.axes) < s.size / 2, axis=1)
    z = (p - s.center) @ s.axis
    r = np.linalg.norm(p - s.center - z[:, None] * s.axis, axis=1)
    return (r < s.radius) & (np.abs(z) < s.height / 2)


SOLIDS = {
    "sphere": (Sphere([0.1, 0.2, -0.3], 0.9), _sphere_surface),
    "capsule": (Capsule([-0.6, 0.0, 0.1], [0.5, 0.4, -0.2], 0.5), _capsule_surface),
    "box": (Box([0.1, -0.1, 0.2], [1.2, 0.5, 0.9], [20, 35, -50]), _box_surface),
    "cylinder": (Cylinder([0.0, 0.1, 0.0], 0.8, 0.3, [0.3, 1.0, 0.2]), _cylinder_surface),
}


@pytest.mark.parametrize("name", SOLIDS)
def test_solid_query_is_the_exact_signed_distance(name):
    solid, surface_of = SOLIDS[name]
    rng = np.random.default_rng(1)
    surface = surface_of(solid)
    near = surface[rng.choice(len(surface), 250)] + rng.normal(0, 0.15, (250, 3))
    points = np.concatenate([rng.uniform(-1.6, 1.6, (250, 3)), near])
    distance, closest, normal = solid.query(points)
    assert np.all(np.isfinite(distance)) and np.all(np.isfinite(closest)) and np.all(np.isfinite(normal))
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(closest + distance[:, None] * normal, points, atol=1e-12)
    # the sign says inside or outside, as an independent membership test does
    assert np.array_equal(distance < 0, _inside(solid, points))
    assert 0.1 < np.mean(distance < 0) < 0.5, "the sample covers both sides"
    # |distance| is the distance to the nearest point of a densely sampled surface (samples are
    # about 0.02-0.04 apart: that, not the solid, sets the tolerance below)
    nearest = np.min(np.linalg.norm(points[:, None] - surface[None], axis=2), axis=1)
    assert np.all(np.abs(distance) <= nearest + 1e-9)
    assert np.all(np.abs(distance) >= nearest - 0.025)
    # and the closest point lies on that surface
    assert np.min(np.linalg.norm(closest[:, None] - surface[None], axis=2), axis=1).max() < 0.025


@pytest.mark.parametrize("name", SOLIDS)
def test_degenerate_points_get_finite_answers(name):
    solid, _ = SOLIDS[name]
    centre = getattr(solid, "center", getattr(solid, "start", None))
    points = np.array([centre, centre + 1e-300, centre + [1e3, -1e3, 1e3]])
    assert all(np.all(np.isfinite(a)) for a in solid.query(points))


def test_rotation_is_orthonormal_and_composes_x_then_y_then_z():
    r = rotation(np.radians([30, 40, 50]))
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(rotation(np.radians([0, 0, 90])) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rotation(np.radians([90, 0, 90])) @ [0, 1, 0], rotation(np.radians([0, 0, 90])) @ [0, 0, 1], atol=1e-15)


@pytest.mark.parametrize("name", SOLIDS)
def test_contains_agrees_with_the_sign_of_the_distance(name):
    solid, _ = SOLIDS[name]
    points = np.random.default_rng(7).uniform(-1.6, 1.6, (5000, 3))
    assert np.array_equal(solid.contains(points), solid.query(points)[0] < 0)


@pytest.mark.parametrize("solid", [Capsule([0.0, -1.0, 0.0], [0.0, 1.0, 0.0], 0.5), Sphere([0.0, 0.0, 0.0], 0.5),
                                   Cylinder([0.0, 0.0, 0.0], 0.5, 2.0), Box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])],
                         ids=["capsule-on-its-axis", "sphere-centre", "cylinder-axis", "box-centre"])
def test_a_point_on_the_axis_or_centre_gets_a_closest_point_on_the_surface(solid):
    distance, closest, normal = solid.query(np.zeros((1, 3)))
    assert distance[0] < 0
    assert abs(solid.query(closest)[0][0]) < 1e-12, "the closest point is on the surface"
    np.testing.assert_allclose(closest[0], distance[0] * -normal[0], atol=1e-12)


def _paths(solid, n=1500, seed=0):
    """Random straight paths (n, 3) from starts outside the solid, many of them through it,
    some grazing it, some parallel to the box's faces or the cylinder's axis."""
    rng = np.random.default_rng(seed)
    low, high = solid.bounds()
    centre, reach = (low + high) / 2, (high - low) / 2
    start = centre + rng.uniform(-2, 2, (n, 3)) * reach
    end = centre + rng.uniform(-2, 2, (n, 3)) * reach
    if isinstance(solid, Box):
        end[: n // 8] = start[: n // 8] + np.outer(rng.uniform(-3, 3, n // 8), solid.axes[:, 1]) * reach.max()
    if isinstance(solid, Cylinder):
        end[: n // 8] = start[: n // 8] + np.outer(rng.uniform(-3, 3, n // 8), solid.axis) * reach.max()
    keep = ~_inside(solid, start)
    return start[keep], end[keep]


@pytest.mark.parametrize("name", SOLIDS)
def test_a_sweep_finds_the_first_entry_of_every_path_that_enters(name):
    """Against 1001 samples along each path: a path enters exactly when a sample is inside
    (a path that only grazes it between samples may be found too), at the fraction of the
    first sample inside (to the sampling); there the normal is the surface's; the point is
    placed outside, on the plane that touches the solid at the entry."""
    solid, _ = SOLIDS[name]
    start, end = _paths(solid)
    hit, placed, normal, t = solid.sweep(start, end)
    fractions = np.linspace(0, 1, 1001)
    samples = start[:, None, :] + fractions[None, :, None] * (end - start)[:, None, :]
    inside = _inside(solid, samples.reshape(-1, 3)).reshape(len(start), -1)
    seen = inside.any(axis=1)
    assert hit[seen].all(), "every path seen inside is caught"
    assert seen.sum() > 0.2 * len(start) and hit.sum() <= seen.sum() + 0.01 * len(start)
    first = fractions[np.argmax(inside[hit], axis=1)]
    seen_hits = inside[hit].any(axis=1)
    lag = first[seen_hits] - t[seen_hits]
    assert np.all(lag >= -1e-12) and np.all(lag <= 1 / 1000 + 1e-12)
    entry = start[hit] + t[:, None] * (end - start)[hit]
    distance, _, surface_normal = solid.query(entry)
    np.testing.assert_allclose(distance, 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1, atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", normal, surface_normal) > 0.99), "the surface's normal (or an edge's face's)"
    assert np.all(np.einsum("ij,ij->i", normal, (end - start)[hit]) <= 1e-12), "it moved into the solid"
    after, _, _ = solid.query(placed)
    assert np.all(after > 0), "placed outside"
    np.testing.assert_allclose(np.einsum("ij,ij->i", placed - entry, normal), 1e-9, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", SOLIDS)
def test_a_sweep_ignores_paths_that_start_inside_or_stay_outside(name):
    solid, _ = SOLIDS[name]
    low, high = solid.bounds()
    far = high + 5.0
    start = np.array([far, far + 1.0])
    hit, placed, _, _ = solid.sweep(start, start + 0.5)
    assert not hit.any() and placed.shape == (0, 3)
    centre = np.array([(low + high) / 2])                       # inside each of these solids
    assert _inside(solid, centre)[0]
    assert not solid.sweep(centre, centre + 10.0)[0].any(), "a start inside is the end-of-step test's"


@pytest.mark.parametrize("name", SOLIDS)
def test_the_bounds_hold_the_whole_solid(name):
    solid, surface = SOLIDS[name]
    low, high = solid.bounds()
    points = surface(solid)
    assert np.all(points >= low - 1e-12) and np.all(points <= high + 1e-12)
    assert np.allclose(points.min(axis=0), low, atol=0.02 * (high - low).max()), "and not much more"


@pytest.mark.parametrize("name", SOLIDS)
def test_a_path_from_just_outside_is_caught_and_one_along_the_surface_or_still_is_not(name):
    """Every step starts a skin outside where the last one put a point: moving in, it is
    caught at once; moving along the tangent plane (or not moving), it never enters."""
    solid, surface = SOLIDS[name]
    on = surface(solid)[::97]
    _, closest, normal = solid.query(on + 1e-3 * _fibonacci(len(on)))   # a normal at each point
    start = closest + 1e-9 * normal
    hit, placed, _, t = solid.sweep(start, start - 1e-3 * normal)
    assert hit.all() and np.all(t < 1e-5)
    assert np.all(solid.query(placed)[0] > 0)
    tangent = np.cross(normal, _fibonacci(len(on)))
    assert not solid.sweep(start, start + 1e-3 * tangent / np.linalg.norm(tangent, axis=1, keepdims=True)
                           + 1e-4 * normal)[0].any()
    assert not solid.sweep(start, start)[0].any(), "a point at rest"


def test_a_path_along_a_box_edge_or_a_cylinder_side_does_not_enter():
    box = Box([0.0, 0.0, 0.0], [2.0, 1.0, 2.0])
    assert not box.sweep(np.array([[-2.0, 0.5, 1.0]]), np.array([[2.0, 0.5, 1.0]]))[0].any()
    cylinder = Cylinder([0.0, 0.0, 0.0], 0.5, 1.0)
    assert not cylinder.sweep(np.array([[0.5, -2.0, 0.0]]), np.array([[0.5, 2.0, 0.0]]))[0].any()
    capsule = Capsule([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.5)                 # a ball, all ends
    hit, _, normal, t = capsule.sweep(np.array([[-2.0, 0.0, 0.0]]), np.array([[2.0, 0.0, 0.0]]))
    assert hit.all() and t[0] == pytest.approx(0.375) and normal[0] == pytest.approx([-1.0, 0.0, 0.0])
