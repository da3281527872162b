"""A force or constraint that a scene does not use is not evaluated at all (nor a library imported)."""

import subprocess
import sys

import pytest

import sim2d
from sim3d.core.constraints import Contacts
from sim3d.core.forces import Curvature, Damping


def _forbid(monkeypatch, cls, method):
    def called(*args, **kwargs):
        raise AssertionError(f"{cls.__name__}.{method} ran in a scene that does not use it")
    monkeypatch.setattr(cls, method, called)


def test_the_paper_scene_never_runs_curvature_damping_or_contact_code(monkeypatch):
    for cls, method in ((Curvature, "add_force"), (Curvature, "energy"), (Curvature, "__init__"),
                        (Damping, "add_force"), (Damping, "__init__"), (Contacts, "apply"), (Contacts, "__init__")):
        _forbid(monkeypatch, cls, method)
    run = sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=2.0))
    assert run.t.size == 21


@pytest.mark.parametrize("key, value, cls, method", [
    ("kc", 0.1, Curvature, "add_force"), ("damping", 0.1, Damping, "add_force"),
])
def test_the_term_runs_once_its_coefficient_is_set(key, value, cls, method, monkeypatch):
    """On the numpy backend, where each term runs its own code (the numba backend sums them in one pass)."""
    calls = []
    original = getattr(cls, method)
    monkeypatch.setattr(cls, method, lambda self, *a: calls.append(1) or original(self, *a))
    sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=0.1, backend="numpy", **{key: value}))
    assert len(calls) == 10


@pytest.mark.parametrize("kc", [0.0, 0.1])
def test_the_compiled_step_measures_angles_only_when_a_scene_has_angular_springs(kc, monkeypatch):
    from sim3d.core import kernels
    uses_angles = []
    def spy(original):
        return lambda *a: uses_angles.append(a[7].uses_angles) or original(*a)

    for name in ("surface_forces", "forces_then_step"):       # the forces alone, or with the step
        monkeypatch.setattr(kernels, name, spy(getattr(kernels, name)))
    sim2d.simulate(sim2d.load_scene("paper-5x5").replace(duration=0.1, backend="numba", kc=kc))
    assert uses_angles == [kc > 0] * 10


def test_starting_a_front_end_imports_neither_scipy_nor_numba():
    """scipy is for the implicit steps and the static solve, numba for the compiled backend:
    each is imported when a run needs it, so a start pays for neither (scipy.linalg costs
    0.27 s here, numba over 1 s)."""
    code = "import sim2d.__main__, sim3d.__main__, sys; print(sorted({m.split('.')[0] for m in sys.modules}))"
    loaded = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, check=True).stdout
    assert "'scipy'" not in loaded and "'numba'" not in loaded
