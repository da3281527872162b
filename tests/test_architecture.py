"""The house: imports run one way, the core knows no front end and no application, and a 3D
run loads nothing 2D.

Three rooms: the simulator (``sim3d/core``), the applications built on it (``sim3d/apps``: the
command line, the windows, pictures, the bench, ``describe``) and the front ends (``sim2d``,
and the 3D one in ``sim3d``). The core's modules are listed in the order they may depend on
each other: each imports only modules before it; the applications' likewise, after the core.
pymunk is imported only where 2D obstacles are adapted, matplotlib only where pictures are
drawn, numba only where the compiled backend is.
"""

import ast
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sim2d
import sim3d

CORE = Path(sim3d.__file__).parent / "core"
APPS = Path(sim3d.__file__).parent / "apps"

#: The core's modules, each allowed to import only those listed before it.
CORE_ORDER = ["errors", "keys", "point_sets", "atomic", "profile", "frontend", "scene", "grid", "surface", "springs", "trajectory",
              "forces", "kernels", "compiled", "updates", "obstacles", "compiled_contact", "constraints", "inelastic", "control", "model", "hessian", "nonlinear_solve",
              "step", "integrators", "stability", "simulate", "static"]
#: The applications' modules, in the same way.
APPS_ORDER = ["describe", "bench", "render", "ledger", "live", "playback", "live_picture", "display", "viewer", "gl_view",
              "gl_window",
              "modeller", "cli", "api"]


#: The one import against those orders, inside a function: a run's rich display in a notebook
#: (Jupyter asks the object itself for it), which draws the run only when asked.
UPWARD = {("trajectory", "sim3d.apps.render")}


def _imports(path: Path) -> set[str]:
    """The modules a file imports, absolute, top-level imports and those inside functions alike."""
    package = ".".join(path.relative_to(CORE.parents[1]).with_suffix("").parts[:-1])
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
            module = f"{base}.{node.module}" if node.level and node.module else (node.module or base)
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def _core_module(path: Path) -> str:
    return path.relative_to(CORE).parts[0].removesuffix(".py")


def test_the_lists_name_every_module_of_the_core_and_of_the_applications():
    assert {_core_module(p) for p in CORE.glob("*") if p.name != "__init__.py" and p.suffix in (".py", "")} \
        - {"__pycache__"} == set(CORE_ORDER)
    assert {p.stem for p in APPS.glob("*.py") if p.name != "__init__.py"} == set(APPS_ORDER)


@pytest.mark.parametrize("path", sorted(CORE.rglob("*.py")), ids=lambda p: str(p.relative_to(CORE)))
def test_core_modules_import_only_the_core_modules_below_them_and_no_front_end(path):
    imports = _imports(path)
    assert not {m for m in imports if m.split(".")[0] in ("sim2d", "pymunk")}
    outside = {m for m in imports if m.startswith("sim3d.") and not m.startswith("sim3d.core")}
    allowed = [used for me, used in UPWARD if me == _core_module(path)]
    assert all(any(f"{used}.".startswith(f"{m}.") or m.startswith(f"{used}.") for used in allowed) for m in outside), \
        "the core imports neither the 3D front end nor an application"
    if path.name == "__init__.py" and path.parent == CORE:
        return
    me = CORE_ORDER.index(_core_module(path))
    for module in imports:
        if module.startswith("sim3d.core."):
            used = module.split(".")[2]
            assert used == CORE_ORDER[me] or CORE_ORDER.index(used) < me, f"{path.name} imports {used}"


@pytest.mark.parametrize("path", sorted(APPS.glob("*.py")), ids=lambda p: p.name)
def test_the_applications_import_the_core_and_the_applications_below_them_and_no_front_end(path):
    imports = _imports(path)
    assert not {m for m in imports if m.split(".")[0] in ("sim2d", "pymunk")}
    assert not {m for m in imports if m.startswith("sim3d.") and m.split(".")[1] not in ("core", "apps")}, \
        "an application knows no front end: a scene brings its own"
    if path.name == "__init__.py":
        return
    me = APPS_ORDER.index(path.stem)
    for module in imports:
        if module.startswith("sim3d.apps."):
            used = module.split(".")[2]
            assert used == path.stem or APPS_ORDER.index(used) < me, f"{path.name} imports {used}"


def test_pymunk_is_imported_only_where_2d_obstacles_are_adapted_and_matplotlib_only_where_pictures_or_windows_are_drawn_or_read():
    root = CORE.parents[1]
    for path in sorted(root.glob("sim*/**/*.py")):
        imports = {m.split(".")[0] for m in _imports(path)}
        name = path.relative_to(root).as_posix()
        if "pymunk" in imports:
            assert name in ("sim2d/rigid.py", "sim2d/rigid_scene.py", "sim2d/__init__.py"), name
        if "numba" in imports:
            assert name in ("sim3d/core/kernels.py", "sim3d/core/compiled.py", "sim3d/collision_kernels.py"), name
        if {"matplotlib", "mpl_toolkits"} & imports:
            assert name in ("sim3d/apps/render.py", "sim3d/apps/viewer.py", "sim3d/apps/modeller.py",
                            "sim2d/render2d.py", "sim3d/render3d.py"), name
        if "imageio" in imports:        # pictures out, and a mask_image in
            assert name in ("sim3d/apps/render.py", "sim3d/apps/viewer.py", "sim3d/core/point_sets.py"), name


@pytest.mark.parametrize("run", [
    "sim3d.simulate(sim3d.load_scene('tablecloth').replace(duration=0.01))",
    "sim3d.__main__.main(['run', 'tablecloth', '--duration', '0.01', '--quiet', '--save', 'run.npz'])",
], ids=["api", "cli"])
def test_a_3d_run_loads_neither_pymunk_nor_matplotlib_nor_sim2d(run, tmp_path):
    code = (f"import sys, sim3d, sim3d.__main__\n{run}\n"
            "print(sorted(m for m in ('pymunk', 'matplotlib', 'imageio', 'sim2d') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize("backend, loaded", [("numpy", "False"), ("numba", "True")])
def test_numba_is_imported_only_when_a_scene_asks_for_its_backend(backend, loaded, tmp_path):
    code = (f"import sys, sim3d\nsim3d.simulate(sim3d.load_scene('paper-5x5-3d').replace(duration=0.01, "
            f"backend='{backend}'))\nprint('numba' in sys.modules)")
    result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == loaded


def test_a_2d_scene_carries_its_front_end_so_the_core_runs_it_without_any_registry():
    scene = sim2d.load_scene("drape-ball").replace(duration=0.05)
    assert scene.front_end is sim2d.FRONT_END
    through_the_core = sim3d.simulate(scene)
    np.testing.assert_array_equal(through_the_core.x, sim2d.simulate(scene).x)
    np.testing.assert_array_equal(through_the_core.poses, sim2d.simulate(scene).poses)


def test_each_front_end_refuses_the_other_ones_scenes_with_the_command_to_use():
    with pytest.raises(sim3d.SceneError, match="this is a 2D scene, run it with sim2d"):
        sim3d.parse_scene({"rows": 3, "cols": 3})
    with pytest.raises(sim2d.SceneError, match="this is a 3D scene, run it with sim3d"):
        sim2d.parse_scene({"rows": 3, "cols": 3, "dim": 3})



def test_the_package_under_test_has_every_module_and_scene_of_the_source_tree():
    """The tests run against the installed package: a module or a scene file left out of the
    package's data would be missing here."""
    source = Path(__file__).resolve().parents[1]
    for package in (sim2d, sim3d):
        installed = Path(package.__file__).parent
        for pattern in ("**/*.py", "scenes/*.toml"):
            expected = {p.relative_to(source / package.__name__) for p in (source / package.__name__).glob(pattern)}
            assert expected <= {p.relative_to(installed) for p in installed.glob(pattern)}, (package.__name__, pattern)


def test_sim3d_does_not_even_name_pymunk():
    """The 2D rigid-body engine is sim2d's business alone."""
    named = [p.name for p in Path(sim3d.__file__).parent.rglob("*.py") if "pymunk" in p.read_text().lower()]
    assert named == []


def test_sim2d_imports_the_core_and_the_applications_and_never_the_3d_front_end():
    root = Path(sim2d.__file__).parent
    for path in sorted(root.glob("*.py")):
        outside = {m for m in _imports(path) if m.startswith("sim3d") and m.split(".")[:2] not in
                   (["sim3d", "core"], ["sim3d", "apps"])}
        assert not outside, (path.name, outside)
    code = ("import sys, sim2d\nsim2d.simulate(sim2d.load_scene('drape-ball').replace(duration=0.01))\n"
            "print(sorted(m for m in sys.modules if m.startswith('sim3d.') and m.split('.')[1] not in ('core', 'apps')))")
    result = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]", "import sim2d loads no sim3d module outside the core and the applications"


def test_no_two_modules_import_each_other():
    """A module's imports run one way (the core's and the applications' by their lists above;
    here every package's, the front ends' too): the compiled solids take the solids' numbers
    from the solids, and do not import them."""
    root = CORE.parents[1]
    modules = {".".join(p.relative_to(root).with_suffix("").parts): p for p in root.glob("sim*/**/*.py")}
    imports = {name: {m for m in _imports(path) if m in modules} for name, path in modules.items()}
    both = {(a, b) for a in imports for b in imports[a] if a < b and a in imports.get(b, ())}
    upward = {tuple(sorted((f"sim3d.core.{me}", used))) for me, used in UPWARD}
    assert both == upward, "but a run's notebook display, drawn by the applications' render"
