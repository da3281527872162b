"""Every input the command line can be given ends in one of two ways: exit 0 with the files it
promised, or one line on stderr (exit 2 for the input's fault, 3 for the machine's, 130 or 143
when interrupted) and no file at all. These are the cases that once ended in a traceback."""

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import sim2d.__main__

DEEP = "[" * 900 + "]" * 900


def run_cli(tmp_path, capsys, *args):
    """Run ``sim2d`` in this process, asking for a PNG in an empty folder: (status, stderr lines)."""
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    status = sim2d.__main__.main(["run", *args, "--png", str(out / "a.png"), "--quiet"])
    err = capsys.readouterr().err.splitlines()
    if status != 0:
        assert list(out.iterdir()) == [], "nothing is written after an error"
    return status, err


@pytest.mark.parametrize("args, problem", [
    (["paper-5x5", "--set", f"gravity={DEEP}"], "nested too deeply"),
    (["paper-5x5", "--set", "mass=" + "[" * 6 + "1.0" + "]" * 6], "nested more than 3 levels"),
    (["paper-5x5", "--dt", "1e-320"], "gives inf steps"),
    (["paper-5x5", "--set", "dt=1e-300", "--set", "duration=1e300"], "steps"),
    (["paper-5x5", "--set", "spacing=1e300"], "'spacing'"),
    (["paper-5x5", "--set", "mass=5e-324"], "'mass' is too small"),
    (["paper-5x5", "--set", "k\nm=2"], "'k\\nm'"),
    (["pa\nper-5x5"], "pa\\nper-5x5: no such scene"),
])
def test_input_that_once_raised_a_traceback_gets_one_line_and_exit_2(tmp_path, capsys, args, problem):
    status, err = run_cli(tmp_path, capsys, *args)
    assert status == 2 and len(err) == 1 and problem in err[0], err


@pytest.mark.parametrize("setting", ["km=1e300", "mass=1e-200"])
def test_a_run_at_the_edge_of_floating_point_blows_up_with_finite_advice(tmp_path, capsys, setting):
    status, err = run_cli(tmp_path, capsys, "paper-5x5", "--set", setting, "--duration", "1")
    assert status == 2 and len(err) == 1 and "blew up" in err[0]
    assert "nan" not in err[0], err[0]


def test_a_scene_file_nested_900_deep_is_refused_in_one_line(tmp_path, capsys):
    scene = tmp_path / "deep.toml"
    scene.write_text(f"rows = 3\ncols = 3\nmass = {DEEP}\n")
    status, err = run_cli(tmp_path, capsys, str(scene))
    assert status == 2 and len(err) == 1 and "nested too deeply" in err[0]


def test_a_scene_from_python_nested_900_deep_is_refused_without_recursing():
    value = 1.0
    for _ in range(900):
        value = [value]
    with pytest.raises(sim2d.SceneError, match="nested more than 3 levels"):
        sim2d.parse_scene({"rows": 3, "cols": 3, "mass": value})


def test_a_sample_interval_beyond_the_run_keeps_its_ends(tmp_path, capsys):
    status, err = run_cli(tmp_path, capsys, "paper-5x5", "--set", "sample_every=1e308", "--duration", "1")
    assert status == 0 and err == []


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")
def test_a_pipe_or_a_device_as_scene_file_is_refused_not_read_forever(tmp_path, capsys):
    fifo = tmp_path / "scene.toml"
    os.mkfifo(fifo)
    status, err = run_cli(tmp_path, capsys, str(fifo))
    assert status == 2 and "not a regular file" in err[0]
    endless = tmp_path / "zero.toml"
    endless.symlink_to("/dev/zero")
    status, err = run_cli(tmp_path, capsys, str(endless))
    assert status == 2 and "not a regular file" in err[0]


def test_a_scene_file_too_large_is_refused(tmp_path, capsys):
    big = tmp_path / "big.toml"
    with open(big, "wb") as f:
        f.truncate(65 * 2**20)
    status, err = run_cli(tmp_path, capsys, str(big))
    assert status == 2 and "larger than 64 MiB" in err[0]


def test_a_name_with_markup_is_drawn_as_plain_text(tmp_path, capsys):
    status, err = run_cli(tmp_path, capsys, "paper-5x5", "--set", r'name="$x^$ \frac{$"', "--duration", "1")
    assert status == 0 and err == []


def test_an_output_name_too_long_for_the_file_system_is_the_inputs_fault(tmp_path, capsys):
    status = sim2d.__main__.main(["run", "paper-5x5", "--png", str(tmp_path / ("a" * 300 + ".png")), "--quiet"])
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1 and "file name" in err[0].lower() and list(tmp_path.iterdir()) == []


def test_a_full_stdout_is_the_machines_fault_exit_3():
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    with open("/dev/full", "w") as full:
        result = subprocess.run([sys.executable, "-P", "-m", "sim2d", "run", "paper-5x5", "--duration", "1"],
                                stdout=full, stderr=subprocess.PIPE, text=True)
    assert result.returncode == 3 and result.stderr.count("\n") == 1 and "No space left" in result.stderr


def test_a_file_size_limit_hit_while_writing_leaves_nothing_and_exits_3(tmp_path):
    limit = "import resource, runpy, sys; resource.setrlimit(resource.RLIMIT_FSIZE, (50_000, 50_000)); "
    code = limit + "sys.argv = ['sim2d'] + sys.argv[1:]; runpy.run_module('sim2d', run_name='__main__')"
    result = subprocess.run([sys.executable, "-P", "-c", code, "run", "paper-5x5", "--duration", "5", "--quiet",
                             "--save", str(tmp_path / "r.npz"), "--gif", str(tmp_path / "r.gif")],
                            capture_output=True, text=True)
    assert result.returncode == 3, result.stderr
    assert result.stderr.count("\n") == 1 and "File too large" in result.stderr and "none was kept" in result.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, problem", [
    (["--rungs", "1100"], "--rungs 1100"),
    (["--integrators", ""], "unknown ''"),
    (["--coarsest", "inf"], "--coarsest"),
])
def test_bench_refuses_bad_options_in_one_line(capsys, args, problem):
    assert sim2d.__main__.main(["bench", "paper-5x5", *args]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and problem in err[0]


def test_a_direction_given_huge_is_normalised_without_overflow():
    floor = sim2d.load_scene("floor-drop").replace(duration=0.5)
    tables = floor.to_dict()["obstacles"]
    tables[0]["normal"] = [0.0, 1e200]
    assert np.array_equal(sim2d.simulate(floor).x, sim2d.simulate(floor.replace(obstacles=tables)).x)


def test_the_frequency_estimate_is_skipped_where_gershgorin_proves_dt_stable(capsys):
    assert sim2d.__main__.main(["run", "hanging-cloth", "--set", "rows=110", "--set", "cols=110",
                                "--duration", "0.002"]) == 0
    assert "the frequency estimate was skipped" in capsys.readouterr().out


def test_a_run_that_needs_more_memory_than_is_left_is_refused_before_it_starts(tmp_path):
    code = ("import resource, runpy, sys; resource.setrlimit(resource.RLIMIT_AS, (1_500_000_000, 1_500_000_000)); "
            "sys.argv = ['sim3d'] + sys.argv[1:]; runpy.run_module('sim3d', run_name='__main__')")
    result = subprocess.run([sys.executable, "-P", "-c", code, "run", "tablecloth", "--set", "rows=1000", "--set",
                             "cols=1000", "--set", "duration=4.2", "--set", "sample_every=0.05", "--quiet",
                             "--save", str(tmp_path / "r.npz")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 3, result.stderr
    assert result.stderr.count("\n") == 1 and "GiB" in result.stderr and "sample_every" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_bench_rounds_a_duration_that_is_not_whole_coarsest_steps(capsys):
    assert sim2d.__main__.main(["bench", "paper-5x5", "--duration", "1", "--rungs", "1", "--repeat", "1"]) == 0
    assert "0.96 s simulated" in capsys.readouterr().out


def test_an_interrupt_at_any_moment_leaves_all_the_outputs_or_none(tmp_path):
    """SIGINT and SIGTERM at random moments of a run that writes three files: each time, exit
    0 with all three, or 130 / 143 with none (and no temporary file), in one line. The moments
    start once Python has loaded the program (timed here, for a loaded machine is slower):
    before that, an interrupt is Python's own."""
    rng = random.Random(3)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-P", "-c", "import sim2d.__main__"], check=True)
    loaded = 1.5 * (time.perf_counter() - start)
    trials = 0
    for attempt in range(12):
        if trials == 6:
            break
        folder = tmp_path / str(attempt)
        folder.mkdir()
        number = (signal.SIGINT, signal.SIGTERM)[attempt % 2]
        process = subprocess.Popen(
            [sys.executable, "-P", "-m", "sim2d", "run", "hanging-cloth", "--duration", "0.6", "--quiet",
             "--save", str(folder / "r.npz"), "--gif", str(folder / "r.gif"), "--png", str(folder / "r.png")],
            stderr=subprocess.PIPE, text=True)
        time.sleep(loaded + rng.uniform(0.0, 2.0))
        process.send_signal(number)
        err = process.communicate(timeout=120)[1]
        names = sorted(p.name for p in folder.iterdir())
        if process.returncode == -number:       # Python's own end, before the program took the signal
            assert names == [], names           # (a loaded machine loads it slower than timed): again
            continue
        trials += 1
        if process.returncode == 0:
            assert names == ["r.gif", "r.npz", "r.png"], names
        else:
            assert process.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[number], err
            assert names == [] and err.count("\n") == 1 and "no output written" in err, (names, err)
    assert trials == 6, f"only {trials} of 12 interrupts came after the program had loaded"


@pytest.mark.parametrize("name", ["paddle", "net-catch"])
def test_two_runs_of_a_scene_with_pymunk_bodies_are_bitwise_the_same(name):
    scene = sim2d.load_scene(name).replace(duration=0.3)
    first, second = sim2d.simulate(scene), sim2d.simulate(scene)
    assert np.array_equal(first.x, second.x) and np.array_equal(first.v, second.v)
    assert np.array_equal(first.poses, second.poses)


def test_at_rest_the_springs_pull_with_exactly_zero_and_a_pinned_cloth_stays_put():
    """Rest lengths are measured by the code that measures lengths in a run, so Hooke's forces
    at rest are 0.0 exactly. The angular springs' rest angle is the paper's 180 degrees, which
    a grid in floating point meets only to round-off (1e-16 rad): forces of 1e-19 N, a drift
    far below a femtometre."""
    from sim3d.core.grid import vector_field
    scene = sim2d.load_scene("hanging-cloth").replace(gravity=[0.0, 0.0], duration=2.0)
    model = sim2d.build_model(scene)
    dynamics, x = model.dynamics(), model.surface.positions
    names = [term.name for term in model.terms]
    force = vector_field(*x.shape)
    dynamics._sum([names.index("elasticity")], x, np.zeros_like(x), force, 0.0, dynamics.springs)
    assert np.all(force == 0.0)
    run = sim2d.simulate(scene)
    assert np.abs(run.x - run.x[0]).max() < 1e-15


def test_a_folder_without_permission_is_the_machines_fault_exit_3(tmp_path, capsys, monkeypatch):
    """(Root may write anywhere, so the refusal is played: the probe file cannot be made.)"""
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    status = sim2d.__main__.main(["run", "paper-5x5", "--png", str(tmp_path / "a.png"), "--quiet"])
    err = capsys.readouterr().err.splitlines()
    assert status == 3 and len(err) == 1 and "Permission denied" in err[0] and list(tmp_path.iterdir()) == []
