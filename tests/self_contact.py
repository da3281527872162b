"""An independent check of self-collision, brute force and by another method than the solver's:
every point against every triangle of the surface that is not its own, each step's straight
paths sampled in time (the solver finds the roots of a cubic; this looks for sign changes of
the signed volume between samples)."""

import numpy as np

from sim3d.self_collision import triangles_of


def _signed_volume(p, a, b, c):
    return np.einsum("...i,...i->...", p - a, np.cross(b - a, c - a))


def _barycentric(p, a, b, c):
    """(u, v, w) of p's projection on the plane of abc (arrays of triangles alike)."""
    e1, e2, d = b - a, c - a, p - a
    d00, d01, d11 = (e1 * e1).sum(-1), (e1 * e2).sum(-1), (e2 * e2).sum(-1)
    d20, d21 = (d * e1).sum(-1), (d * e2).sum(-1)
    denominator = d00 * d11 - d01 * d01
    v = (d11 * d20 - d01 * d21) / denominator
    w = (d00 * d21 - d01 * d20) / denominator
    return 1 - v - w, v, w


def _pairs(x0, x1, triangles, margin=0.0):
    """Every (point, triangle) not its own whose boxes over the step meet (grown by margin)."""
    corners0, corners1 = x0[triangles], x1[triangles]                      # (m, 3, 3)
    low = np.minimum(corners0.min(1), corners1.min(1)) - margin
    high = np.maximum(corners0.max(1), corners1.max(1)) + margin
    plow, phigh = np.minimum(x0, x1), np.maximum(x0, x1)
    meets = np.all((plow[:, None] <= high[None]) & (phigh[:, None] >= low[None]), axis=-1)
    meets[triangles[:, 0], np.arange(len(triangles))] = False
    meets[triangles[:, 1], np.arange(len(triangles))] = False
    meets[triangles[:, 2], np.arange(len(triangles))] = False
    return np.nonzero(meets)


def crossings(x0, x1, triangles, samples=32, slack=1e-9) -> int:
    """How many points' straight paths from x0 to x1 ((n, 3) each) pass through a triangle
    that is not their own, the triangles' corners moving on straight lines too."""
    point, triangle = _pairs(x0, x1, triangles)
    if point.size == 0:
        return 0
    tau = np.linspace(0.0, 1.0, samples + 1)[:, None, None]
    p = x0[point] + tau * (x1[point] - x0[point])                              # (s, k, 3)
    a, b, c = (x0[triangles[triangle, i]] + tau * (x1[triangles[triangle, i]] - x0[triangles[triangle, i]])
               for i in range(3))
    f = _signed_volume(p, a, b, c)                                             # (s, k)
    changes = (f[:-1] > 0) != (f[1:] > 0)           # from one side to the other (or onto the plane)
    crossed = np.zeros(point.size, bool)
    for s, k in zip(*np.nonzero(changes)):
        share = f[s, k] / (f[s, k] - f[s + 1, k]) if f[s, k] != f[s + 1, k] else 0.0  # linear within the sample
        u, v, w = _barycentric(*(q[s, k] + share * (q[s + 1, k] - q[s, k]) for q in (p, a, b, c)))
        crossed[k] |= min(u, v, w) >= -slack
    return int(crossed.sum())


def _distance_to_triangles(p, a, b, c):
    """Distance from points p to triangles abc (arrays alike): to the plane where the
    projection is inside, else to the nearest edge."""
    u, v, w = _barycentric(p, a, b, c)
    normal = np.cross(b - a, c - a)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    plane = np.abs(((p - a) * normal).sum(-1))

    def to_segment(s, e):
        t = np.clip(((p - s) * (e - s)).sum(-1) / ((e - s) ** 2).sum(-1), 0.0, 1.0)
        return np.linalg.norm(p - (s + t[..., None] * (e - s)), axis=-1)

    edges = np.minimum(np.minimum(to_segment(a, b), to_segment(b, c)), to_segment(c, a))
    inside = (u >= 0) & (v >= 0) & (w >= 0)
    return np.where(inside, plane, edges)


def smallest_gap(x, triangles, cols) -> float:
    """The least distance from a point to a triangle none of whose corners is the point or its
    neighbour in the grid (``cols`` points a row): the gap between layers."""
    point, triangle = _pairs(x, x, triangles, margin=1.0)
    i, j = point // cols, point % cols
    corners = triangles[triangle]
    near = np.any((np.abs(corners // cols - i[:, None]) <= 1) & (np.abs(corners % cols - j[:, None]) <= 1), axis=1)
    point, triangle = point[~near], triangle[~near]
    if point.size == 0:
        return np.inf
    a, b, c = (x[triangles[triangle, i]] for i in range(3))
    return float(_distance_to_triangles(x[point], a, b, c).min())


def watched_run(scene, until_crossed=False):
    """Run a scene step by step, checking each step's paths; returns (the model, the steps with
    a crossing as (step, how many points crossed), the energies after each step, the positions
    at the end). until_crossed: stop at the first crossing."""
    from sim3d.core.integrators import make_integrator
    from sim3d.core.simulate import build_model

    model = build_model(scene)
    state = model.initial_state()
    integrator = make_integrator(scene.integrator, model)
    triangles = triangles_of(model.surface.present)
    energies, crossed = [], []
    for step in range(scene.step_count):
        before = state.x.reshape(-1, 3).copy()
        integrator.step(state, scene.dt)
        count = crossings(before, state.x.reshape(-1, 3), triangles)
        if count:
            crossed.append((step, count))
            if until_crossed:
                break
        energies.append(sum(model.energies_of(state).values()))
        if not np.isfinite(energies[-1]):
            break
    return model, crossed, np.array(energies), state.x.reshape(-1, 3).copy()
