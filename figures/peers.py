"""What a user could write instead: the project's 3D step by hand in numba, Taichi and Warp.

Each peer is the same model as :class:`sim3d.core.model.Model` (gravity, the 8-neighbour Hooke
springs, the angular springs with the reference's capped levers, damping) stepped by the
paper's semi-implicit Euler, in float64, written the way each tool's own examples write a
mass-spring cloth: lists of springs and of angles, positions as an array of 3-vectors.

- ``numba, 1 thread``: a loop over the springs and one over the angles, each adding its forces
  to both ends (scatter); the classic serial code.
- ``numba, parallel``: each point gathers its own springs and angles from tables of what it
  belongs to (``prange`` over points, no two threads writing the same point). Each spring is
  then measured twice and each angle three times: the price of gathering without sharing.
- ``Taichi`` and ``Warp``: the scatter loops as kernels on the CPU. Taichi's are serialised
  (``ti.loop_config(serialize=True)``): in parallel, its float64 atomic adds are compare-and-swap
  loops and the step was 2 to 3 times slower (103 against 234 steps/s at 128 x 128). Warp runs
  CPU kernels on one thread, with its atomic adds.

Peers are optional: :func:`available` says which are installed. Used by ``figures/speed.py``,
which also checks each against the project's numpy reference before timing it.
"""

import importlib.util
import math

import numpy as np

__all__ = ["PEERS", "available"]


def _lists(model):
    """Springs (start, end, rest), angles (prev, centre, next, lever caps) and the point data of
    a project model, as flat arrays over point indices ``k = i * cols + j``."""
    s = model.surface
    starts, ends, rests, prevs, centres, nexts, cap_a, cap_b = ([] for _ in range(8))
    for family, rest, minimum, springs, angles in zip(s.families, s.spring_rest_length, s.spring_min_length,
                                                     s.spring_present, s.angle_present):
        k = np.flatnonzero(springs)
        starts.append(k), ends.append(k + family.shift), rests.append(rest[k])
        a = np.flatnonzero(angles)
        prevs.append(a), centres.append(a + family.shift), nexts.append(a + 2 * family.shift)
        cap_a.append(minimum[a]), cap_b.append(minimum[a + family.shift])
    cat = np.concatenate
    data = {
        "springs": np.stack([cat(starts), cat(ends)], axis=1).astype(np.int32), "rest": cat(rests),
        "angles": np.stack([cat(prevs), cat(centres), cat(nexts)], axis=1).astype(np.int32),
        "caps": np.stack([cat(cap_a), cat(cap_b)], axis=1),
        "km": model.km, "kc": model.kc, "c": model.damping,
        "inverse_mass": model.inverse_mass[..., 0].reshape(-1).copy(),
        "weight": (s.mass[..., None] * model.gravity).reshape(-1, 3),
        "x": s.positions.reshape(-1, 3).copy(),
    }
    return data


# ---------------------------------------------------------------------------------------- numba

def _numba_kernels():
    from numba import njit, prange

    @njit(cache=True, inline="always")
    def angle_pulls(x, a, p, b, cap_a, cap_b, kc):
        """-F_A and +F_B of one angular spring, as in sim3d.core.forces.curvature (scalars)."""
        a0, a1, a2 = x[p, 0] - x[a, 0], x[p, 1] - x[a, 1], x[p, 2] - x[a, 2]
        b0, b1, b2 = x[b, 0] - x[p, 0], x[b, 1] - x[p, 1], x[b, 2] - x[p, 2]
        la, lb = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2), math.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
        ia, ib = 1.0 / max(la, 1e-300), 1.0 / max(lb, 1e-300)
        a0, a1, a2, b0, b1, b2 = a0 * ia, a1 * ia, a2 * ia, b0 * ib, b1 * ib, b2 * ib
        cos = a0 * b0 + a1 * b1 + a2 * b2
        s0, s1, s2 = b0 - cos * a0, b1 - cos * a1, b2 - cos * a2
        sin = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        scale = kc * math.atan2(sin, cos) / max(sin, 1e-12)
        sa, sb = scale / max(la, cap_a), scale / max(lb, cap_b)
        return (s0 * sa, s1 * sa, s2 * sa,
                (a0 - cos * b0) * sb, (a1 - cos * b1) * sb, (a2 - cos * b2) * sb)

    @njit(cache=True)
    def scatter_step(x, v, F, springs, rest, angles, caps, km, kc, c, weight, inverse_mass, dt):
        for k in range(x.shape[0]):
            for d in range(3):
                F[k, d] = weight[k, d] - c * v[k, d]
        for s in range(springs.shape[0]):
            i, j = springs[s, 0], springs[s, 1]
            d0, d1, d2 = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2]
            length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            t = km * (length - rest[s]) / max(length, 1e-300)
            F[i, 0] += t * d0
            F[i, 1] += t * d1
            F[i, 2] += t * d2
            F[j, 0] -= t * d0
            F[j, 1] -= t * d1
            F[j, 2] -= t * d2
        for n in range(angles.shape[0]):
            a, p, b = angles[n, 0], angles[n, 1], angles[n, 2]
            pa0, pa1, pa2, pb0, pb1, pb2 = angle_pulls(x, a, p, b, caps[n, 0], caps[n, 1], kc)
            F[a, 0] -= pa0
            F[a, 1] -= pa1
            F[a, 2] -= pa2
            F[b, 0] += pb0
            F[b, 1] += pb1
            F[b, 2] += pb2
            F[p, 0] += pa0 - pb0
            F[p, 1] += pa1 - pb1
            F[p, 2] += pa2 - pb2
        for k in range(x.shape[0]):
            for d in range(3):
                v[k, d] += F[k, d] * inverse_mass[k] * dt
                x[k, d] += v[k, d] * dt

    @njit(cache=True, parallel=True)
    def gather_step(x, v, x1, neighbours, rest, roles, caps, km, kc, c, weight, inverse_mass, dt):
        for k in prange(x.shape[0]):
            f0, f1, f2 = weight[k, 0] - c * v[k, 0], weight[k, 1] - c * v[k, 1], weight[k, 2] - c * v[k, 2]
            for m in range(neighbours.shape[1]):
                j = neighbours[k, m]
                if j >= 0:
                    d0, d1, d2 = x[j, 0] - x[k, 0], x[j, 1] - x[k, 1], x[j, 2] - x[k, 2]
                    length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                    t = km * (length - rest[k, m]) / max(length, 1e-300)
                    f0, f1, f2 = f0 + t * d0, f1 + t * d1, f2 + t * d2
            for m in range(roles.shape[1]):
                role = roles[k, m, 3]
                if role >= 0:
                    pa0, pa1, pa2, pb0, pb1, pb2 = angle_pulls(x, roles[k, m, 0], roles[k, m, 1], roles[k, m, 2],
                                                               caps[k, m, 0], caps[k, m, 1], kc)
                    if role == 0:
                        f0, f1, f2 = f0 - pa0, f1 - pa1, f2 - pa2
                    elif role == 2:
                        f0, f1, f2 = f0 + pb0, f1 + pb1, f2 + pb2
                    else:
                        f0, f1, f2 = f0 + pa0 - pb0, f1 + pa1 - pb1, f2 + pa2 - pb2
            w = inverse_mass[k] * dt
            v[k, 0] += f0 * w
            v[k, 1] += f1 * w
            v[k, 2] += f2 * w
            for d in range(3):
                x1[k, d] = x[k, d] + v[k, d] * dt

    return scatter_step, gather_step


class NumbaScatter:
    name = "numba, 1 thread (scatter)"

    def __init__(self, model):
        d = _lists(model)
        self.scatter, _ = _numba_kernels()
        self.x, self.v, self.F = d["x"], np.zeros_like(d["x"]), np.zeros_like(d["x"])
        self.args = (d["springs"], d["rest"], d["angles"], d["caps"], d["km"], d["kc"], d["c"], d["weight"],
                     d["inverse_mass"])

    def step(self, dt, count):
        from numba import set_num_threads
        set_num_threads(1)
        try:
            for _ in range(count):
                self.scatter(self.x, self.v, self.F, *self.args, dt)
        finally:
            from numba import config
            set_num_threads(config.NUMBA_NUM_THREADS)

    def positions(self):
        return self.x


class NumbaGather:
    name = "numba, parallel (gather)"

    def __init__(self, model):
        d = _lists(model)
        _, self.gather = _numba_kernels()
        n = d["x"].shape[0]
        neighbours, rest = -np.ones((n, 8), np.int64), np.ones((n, 8))
        fill = np.zeros(n, int)
        for (i, j), r in zip(d["springs"], d["rest"]):
            for k, other in ((i, j), (j, i)):
                neighbours[k, fill[k]], rest[k, fill[k]] = other, r
                fill[k] += 1
        roles, caps = -np.ones((n, 12, 4), np.int64), np.ones((n, 12, 2))
        fill[:] = 0
        for (a, p, b), cap in zip(d["angles"], d["caps"]):
            for k, role in ((a, 0), (p, 1), (b, 2)):
                roles[k, fill[k]], caps[k, fill[k]] = (a, p, b, role), cap
                fill[k] += 1
        self.x, self.v, self.x1 = d["x"], np.zeros_like(d["x"]), d["x"].copy()
        self.args = (neighbours, rest, roles, caps, d["km"], d["kc"], d["c"], d["weight"], d["inverse_mass"])

    def step(self, dt, count):
        for _ in range(count):
            self.gather(self.x, self.v, self.x1, *self.args, dt)
            self.x, self.x1 = self.x1, self.x

    def positions(self):
        return self.x


# --------------------------------------------------------------------------------------- Taichi

class Taichi:
    name = "Taichi (CPU, serial scatter)"

    def __init__(self, model):
        import taichi as ti
        ti.init(arch=ti.cpu, default_fp=ti.f64, log_level=ti.ERROR)
        d = _lists(model)
        n, m, q = d["x"].shape[0], d["springs"].shape[0], d["angles"].shape[0]
        x, v, F, weight = (ti.Vector.field(3, ti.f64, n) for _ in range(4))
        inverse_mass, rest = ti.field(ti.f64, n), ti.field(ti.f64, m)
        springs, angles = ti.Vector.field(2, ti.i32, m), ti.Vector.field(3, ti.i32, q)
        caps = ti.Vector.field(2, ti.f64, q)
        for field, value in ((x, d["x"]), (weight, d["weight"]), (inverse_mass, d["inverse_mass"]), (rest, d["rest"]),
                             (springs, d["springs"]), (angles, d["angles"]), (caps, d["caps"])):
            field.from_numpy(value)
        km, kc, c = d["km"], d["kc"], d["c"]

        @ti.kernel
        def step(dt: ti.f64):
            for k in x:
                F[k] = weight[k] - c * v[k]
            ti.loop_config(serialize=True)    # float64 atomics are compare-and-swap loops: 3x slower in parallel
            for s in springs:
                i, j = springs[s][0], springs[s][1]
                e = x[j] - x[i]
                length = e.norm()
                f = km * (length - rest[s]) / ti.max(length, 1e-300) * e
                F[i] += f
                F[j] -= f
            ti.loop_config(serialize=True)
            for n in angles:
                ia, ip, ib = angles[n][0], angles[n][1], angles[n][2]
                a, b = x[ip] - x[ia], x[ib] - x[ip]
                la, lb = a.norm(), b.norm()
                a, b = a / ti.max(la, 1e-300), b / ti.max(lb, 1e-300)
                cos = a.dot(b)
                pull_a = b - cos * a
                sin = pull_a.norm()
                scale = kc * ti.atan2(sin, cos) / ti.max(sin, 1e-12)
                pull_a *= scale / ti.max(la, caps[n][0])
                pull_b = (a - cos * b) * (scale / ti.max(lb, caps[n][1]))
                F[ia] -= pull_a
                F[ib] += pull_b
                F[ip] += pull_a - pull_b
            for k in x:
                v[k] += F[k] * inverse_mass[k] * dt
                x[k] += v[k] * dt

        self._step, self._x, self._sync = step, x, ti.sync

    def step(self, dt, count):
        for _ in range(count):
            self._step(dt)
        self._sync()

    def positions(self):
        return self._x.to_numpy()


# ----------------------------------------------------------------------------------------- Warp

class Warp:
    name = "Warp (CPU, 1 thread)"

    def __init__(self, model):
        import warp as wp
        wp.config.quiet = True
        wp.init()
        d = _lists(model)
        km, kc, c = d["km"], d["kc"], d["c"]
        self.wp = wp
        arr = lambda a, t: wp.array(a, dtype=t, device="cpu")   # noqa: E731
        self.x, self.v, self.F = arr(d["x"], wp.vec3d), arr(np.zeros_like(d["x"]), wp.vec3d), arr(d["x"], wp.vec3d)
        self.weight, self.inverse_mass = arr(d["weight"], wp.vec3d), arr(d["inverse_mass"], wp.float64)
        self.springs, self.rest = arr(d["springs"], wp.vec2i), arr(d["rest"], wp.float64)
        self.angles, self.caps = arr(d["angles"], wp.vec3i), arr(d["caps"], wp.vec2d)
        f64 = wp.float64

        @wp.kernel
        def start(F: wp.array(dtype=wp.vec3d), v: wp.array(dtype=wp.vec3d), weight: wp.array(dtype=wp.vec3d)):
            k = wp.tid()
            F[k] = weight[k] - f64(c) * v[k]

        @wp.kernel
        def springs(x: wp.array(dtype=wp.vec3d), F: wp.array(dtype=wp.vec3d), ends: wp.array(dtype=wp.vec2i),
                    rest: wp.array(dtype=wp.float64)):
            s = wp.tid()
            i, j = ends[s][0], ends[s][1]
            e = x[j] - x[i]
            length = wp.length(e)
            f = f64(km) * (length - rest[s]) / wp.max(length, f64(1e-300)) * e
            wp.atomic_add(F, i, f)
            wp.atomic_sub(F, j, f)

        @wp.kernel
        def angles(x: wp.array(dtype=wp.vec3d), F: wp.array(dtype=wp.vec3d), points: wp.array(dtype=wp.vec3i),
                   caps: wp.array(dtype=wp.vec2d)):
            n = wp.tid()
            ia, ip, ib = points[n][0], points[n][1], points[n][2]
            a, b = x[ip] - x[ia], x[ib] - x[ip]
            la, lb = wp.length(a), wp.length(b)
            a, b = a / wp.max(la, f64(1e-300)), b / wp.max(lb, f64(1e-300))
            cos = wp.dot(a, b)
            pull_a = b - cos * a
            sin = wp.length(pull_a)
            scale = f64(kc) * wp.atan2(sin, cos) / wp.max(sin, f64(1e-12))
            pull_a = pull_a * (scale / wp.max(la, caps[n][0]))
            pull_b = (a - cos * b) * (scale / wp.max(lb, caps[n][1]))
            wp.atomic_sub(F, ia, pull_a)
            wp.atomic_add(F, ib, pull_b)
            wp.atomic_add(F, ip, pull_a - pull_b)

        @wp.kernel
        def integrate(x: wp.array(dtype=wp.vec3d), v: wp.array(dtype=wp.vec3d), F: wp.array(dtype=wp.vec3d),
                      inverse_mass: wp.array(dtype=wp.float64), dt: wp.float64):
            k = wp.tid()
            v[k] = v[k] + F[k] * (inverse_mass[k] * dt)
            x[k] = x[k] + v[k] * dt

        self.kernels = start, springs, angles, integrate

    def step(self, dt, count):
        wp, (start, springs, angles, integrate) = self.wp, self.kernels
        n = self.x.shape[0]
        for _ in range(count):
            wp.launch(start, n, inputs=[self.F, self.v, self.weight], device="cpu")
            wp.launch(springs, self.springs.shape[0], inputs=[self.x, self.F, self.springs, self.rest], device="cpu")
            wp.launch(angles, self.angles.shape[0], inputs=[self.x, self.F, self.angles, self.caps], device="cpu")
            wp.launch(integrate, n, inputs=[self.x, self.v, self.F, self.inverse_mass, wp.float64(dt)], device="cpu")
        wp.synchronize()

    def positions(self):
        return self.x.numpy()


PEERS = {"numba-scatter": (NumbaScatter, "numba"), "numba-gather": (NumbaGather, "numba"),
         "taichi": (Taichi, "taichi"), "warp": (Warp, "warp")}


def available() -> dict:
    """The peers whose tool is installed, by key: {key: class}."""
    return {key: cls for key, (cls, module) in PEERS.items() if importlib.util.find_spec(module) is not None}
