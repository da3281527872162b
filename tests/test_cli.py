"""The command line, end to end: list, describe, run with every output; errors are one line."""

import shutil
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest

import sim2d.__main__
import sim3d.__main__
import sim3d.apps.cli
from sim3d.apps.cli import _energy
from sim3d.apps.render import time_decimals


def run2d(*argv):
    return sim2d.__main__.main([str(a) for a in argv])


def test_list_shows_each_shipped_scene_on_one_line(capsys):
    assert run2d("list") == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == sorted(p.stem for p in sim2d.SCENE_DIR.glob("*.toml"))
    assert any(line.startswith("paper-5x5 ") for line in lines)


def test_describe_shows_what_is_modelled_and_what_is_not_evaluated(capsys):
    assert run2d("describe", "paper-5x5") == 0
    out = capsys.readouterr().out
    assert "5 x 5 points in 2D" in out and "72 Hooke springs (40 along rows and columns, 32 diagonal)" in out
    assert "angular:     none (kc = 0" in out and "48 curvature" not in out
    assert "curvature    off (coefficient 0: not evaluated)" in out
    assert "damping      off (coefficient 0: not evaluated)" in out
    assert "fixed points 1: [0, 0]" in out and "obstacles    none" in out
    assert "semi-implicit-euler" in out and "dt = 0.01 s, 3000 steps" in out


def test_describe_follows_set_overrides(capsys):
    assert run2d("describe", "paper-5x5", "--set", "kc=0.5", "--set", "gravity=[0, -1]", "--integrator", "explicit-euler") == 0
    out = capsys.readouterr().out
    assert "kc = 0.5 N·m/rad²" in out and "g = [0, -1] m/s²" in out and "explicit-euler" in out


def test_run_writes_npz_png_and_gif(tmp_path, capsys):
    npz, png, gif = tmp_path / "run.npz", tmp_path / "run.png", tmp_path / "run.gif"
    status = run2d("run", "paper-5x5", "--duration", "4", "--set", "km=2", "--save", npz,
                   "--png", png, "--at", "0,2,4", "--gif", gif)
    assert status == 0
    out = capsys.readouterr().out
    assert "400 steps of semi-implicit-euler" in out and f"wrote {npz}" in out
    run = sim2d.load_trajectory(npz)
    assert run.t.shape == (41,) and run.t[0] == 0.0 and run.t[-1] == pytest.approx(4.0)
    assert run.x.shape == run.v.shape == (41, 5, 5, 2)
    assert run.scene.km == 2.0 and run.scene.duration == 4.0
    assert set(run.energy) == {"kinetic", "gravitational", "elastic", "curvature", "gas", "bodies", "total"}
    with np.load(npz) as data:
        assert "scene" in data.files and 'name = "paper-5x5"' in str(data["scene"])
    picture = iio.imread(png)
    assert picture.ndim == 3 and picture.shape[1] > 2 * picture.shape[0], "three panels side by side"
    frames = iio.imread(gif, index=None)
    assert frames.shape[0] > 10 and frames.ndim == 4


def test_final_time_is_sampled_even_off_the_sampling_grid(tmp_path):
    npz = tmp_path / "run.npz"
    assert run2d("run", "paper-5x5", "--duration", "1.05", "--save", npz, "--quiet") == 0
    t = sim2d.load_trajectory(npz).t
    assert t[-1] == pytest.approx(1.05) and t[-2] == pytest.approx(1.0)


def test_sim3d_runs_a_3d_scene_file_through_the_same_code(tmp_path, capsys):
    npz = tmp_path / "run.npz"
    assert sim3d.__main__.main(["run", "paper-5x5-3d", "--duration", "2", "--save", str(npz)]) == 0
    assert sim3d.load_trajectory(npz).x.shape == (21, 5, 5, 3)


def test_a_3d_scene_given_to_sim2d_is_refused_with_a_hint(capsys):
    scene = sim3d.SCENE_DIR / "paper-5x5-3d.toml"
    assert run2d("run", scene) == 2
    assert "run it with sim3d" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["run", "no-such-scene"], "no such scene file or shipped scene"),
    (["run", "paper-5x5", "--set", "colour=red"], "--set: unknown key 'colour'"),
    (["run", "paper-5x5", "--set", "kc=0.1", "--set", "damp=1"], "--set: unknown key 'damp' (did you mean 'damping'?)"),
    (["run", "paper-5x5", "--set", "km=-2"], "paper-5x5.toml (changed: km): 'km' must not be negative"),
    (["run", "paper-5x5", "--dt", "100"], "'dt' must not be longer than the duration"),
    (["run", "paper-5x5", "--save", "OUT"], "must end in .npz"),
    (["run", "paper-5x5", "--save", "/proc/run.npz"], "cannot write in '/proc'"),
    (["run", "paper-5x5", "--png", "OUT/a.png", "--at", ""], "expected times in seconds"),
    (["run", "paper-5x5", "--set", "km"], "expected KEY=VALUE"),
    (["run", "paper-5x5", "--save", "out.txt"], "must end in .npz"),
    (["run", "paper-5x5", "--png", "nowhere/out.png"], "directory 'nowhere' does not exist"),
    (["run", "paper-5x5", "--at", "0,1"], "add --png"),
    (["run", "paper-5x5", "--png", "OUT/a.png", "--at", "0,99"], "between 0 and the duration"),
    (["run", "paper-5x5", "--png", "OUT/a.png", "--at", "zero"], "expected times in seconds"),
    (["run", "paper-5x5", "--dt", "-1"], "'dt' must be positive"),
])
def test_bad_options_give_one_line_and_exit_2(argv, message, tmp_path, capsys):
    argv = [a.replace("OUT", str(tmp_path)) for a in argv]
    assert run2d(*argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [["run", "paper-5x5", "--dt", "abc"], ["run"], ["run", "paper-5x5", "--integrator", "rk5"],
                                  ["run", "paper-5x5", "--set", "km", "=", "2"], ["fly"]])
def test_bad_arguments_give_one_line_and_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        run2d(*argv)
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.count("\n") == 1 and "error:" in err and "--help" in err


def test_an_output_path_that_is_a_directory_is_refused_before_the_run(tmp_path, capsys):
    (tmp_path / "run.npz").mkdir()
    assert run2d("run", "paper-5x5", "--save", tmp_path / "run.npz", "--png", tmp_path / "run.png") == 2
    assert "is a directory" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]


def test_outputs_are_all_written_or_none(tmp_path, monkeypatch, capsys):
    """If the last picture fails, the run's .npz and .png are not left behind either; a full
    disk is the machine's fault, not the input's: status 3."""
    import sim3d.apps.render

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "run.gif"))
    monkeypatch.setattr(sim3d.apps.render, "save_gif", fail)
    status = run2d("run", "paper-5x5", "--duration", "1", "--save", tmp_path / "run.npz",
                   "--png", tmp_path / "run.png", "--gif", tmp_path / "run.gif")
    assert status == 3 and "No space left on device" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_run_that_blows_up_stops_with_step_time_and_advice_and_writes_nothing(tmp_path, capsys):
    npz, gif = tmp_path / "run.npz", tmp_path / "run.gif"
    status = run2d("run", "paper-5x5", "--dt", "0.8", "--save", npz, "--gif", gif)
    warning, err = capsys.readouterr().err.splitlines()
    assert "warning: dt = 0.8 s exceeds the largest stable dt for semi-implicit-euler, about 0.758 s" in warning
    assert status == 2
    assert "blew up at step" in err and "(t = " in err
    assert "largest stable dt for semi-implicit-euler is about 0.758 s" in err and "(e.g. --dt 0.379)" in err
    assert list(tmp_path.iterdir()) == []


def test_an_explicit_run_away_is_caught_before_anything_is_non_finite(capsys):
    """Forward Euler grows exponentially: the energy check fires while all is still finite,
    and the advice is a method that can be stable."""
    assert run2d("run", "paper-5x5", "--integrator", "explicit-euler", "--dt", "0.3") == 2
    err = capsys.readouterr().err
    assert "its energy grew by" in err and "explicit-euler gains energy at every dt; try semi-implicit-euler" in err


def test_python_dash_m_and_help_work_from_a_fresh_process():
    for package in ("sim2d", "sim3d"):
        result = subprocess.run([sys.executable, "-P", "-m", package, "--help"], capture_output=True, text=True)
        assert result.returncode == 0 and "list" in result.stdout and "describe" in result.stdout
    result = subprocess.run([sys.executable, "-P", "-m", "sim2d", "run", "paper-5x5", "--duration", "1"],
                            capture_output=True, text=True)
    assert result.returncode == 0 and "100 steps" in result.stdout


def test_each_command_names_the_other_one_for_the_other_dimensions_shipped_scenes(capsys):
    assert sim3d.__main__.main(["run", "drape-ball"]) == 2
    assert "drape-ball: is a shipped 2D scene: run it with sim2d" in capsys.readouterr().err
    assert run2d("describe", "towel-nail") == 2
    assert "towel-nail: is a shipped 3D scene: run it with sim3d" in capsys.readouterr().err


def test_printed_energies_show_round_off_as_zero():
    scale = sim2d.build_model(sim2d.load_scene("paper-5x5")).energy_scale()
    assert _energy(3e-17, scale) == "0" and _energy(-2.5, scale) == "-2.5"


def test_gif_options_set_its_size_and_pace(tmp_path, capsys):
    slow, fast = tmp_path / "slow.gif", tmp_path / "fast.gif"
    assert run2d("run", "paper-5x5", "--duration", "4", "--gif", slow, "--quiet") == 0
    assert run2d("run", "paper-5x5", "--duration", "4", "--gif", fast, "--speed", "4", "--fps", "10",
                 "--size", "3", "--dpi", "50", "--quiet") == 0
    default, small = iio.imread(slow, index=None), iio.imread(fast, index=None)
    assert default.shape[2] == 480, "wide enough for a projector by default"
    assert small.shape[2] == 150 and small.shape[0] < default.shape[0] / 3, "4 times faster, 10 frames a second"


@pytest.mark.parametrize("options, message", [
    (["--fps", "0"], "--fps 0: must be positive"),
    (["--dpi", "-3"], "--dpi -3: must be positive"),
    (["--speed", "2"], "--fps and --speed are the --gif's: add --gif OUT.gif"),
])
def test_bad_picture_options_are_one_line(options, message, tmp_path, capsys):
    gif = ["--gif", str(tmp_path / "a.gif")] if "--speed" not in options else []
    assert run2d("run", "paper-5x5", "--duration", "1", *gif, *options) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("interval", [0.1, 0.05, 1 / 30, 1.5, 2.0, 0.25, 0.02])
def test_gif_titles_never_show_two_frames_at_the_same_time(interval):
    decimals = time_decimals(interval)
    shown = [f"{k * interval:.{decimals}f}" for k in range(200)]
    assert len(set(shown)) == len(shown)


def test_render_draws_a_saved_run_without_simulating_it_again(tmp_path, capsys, monkeypatch):
    npz = tmp_path / "run.npz"
    assert run2d("run", "net-catch", "--duration", "1", "--save", npz, "--quiet") == 0

    def no_simulation(*args, **kwargs):
        raise AssertionError("render simulated the scene again")

    monkeypatch.setattr(sim3d.apps.cli, "simulate", no_simulation)
    png, gif, energy = tmp_path / "p.png", tmp_path / "g.gif", tmp_path / "e.png"
    assert run2d("render", npz, "--png", png, "--at", "0,1", "--gif", gif, "--energy-png", energy, "--quiet") == 0
    assert iio.imread(png).shape[1] > 1.8 * iio.imread(png).shape[0], "two panels"
    assert iio.imread(gif, index=None).shape[0] > 10
    plot = iio.imread(energy)
    assert plot.std() > 10 and plot.shape[1] > plot.shape[0]


@pytest.mark.parametrize("contents, message", [
    (b"not a run", "not a saved run"), (None, "cannot read it: No such file"),
])
def test_render_of_something_that_is_not_a_saved_run_is_one_line(contents, message, tmp_path, capsys):
    npz = tmp_path / "run.npz"
    if contents is not None:
        npz.write_bytes(contents)
    assert run2d("render", npz, "--png", tmp_path / "p.png") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and not (tmp_path / "p.png").exists()


def test_a_run_reports_its_progress_step_by_step_to_the_last():
    scene = sim2d.load_scene("paper-5x5").replace(duration=1.07)
    done = []
    sim2d.simulate(scene, progress=done.append)
    assert sum(done) == scene.step_count and len(done) > 1


def test_a_progress_bar_is_only_drawn_in_a_terminal(tmp_path):
    """Under a pseudo-terminal a run of a few seconds draws its bar on stderr; piped, none."""
    program = tmp_path / "long_run.py"
    program.write_text("import sim2d.__main__\nsim2d.__main__.main(['run', 'paper-5x5', '--duration', '500'])\n")
    piped = subprocess.run([sys.executable, "-P", str(program)], capture_output=True, text=True, cwd=tmp_path)
    assert piped.returncode == 0 and "simulating" not in piped.stderr
    script = shutil.which("script")
    if script is None:
        pytest.skip("no 'script' command to run it in a pseudo-terminal")
    shown = subprocess.run([script, "-qec", f"stty cols 100 rows 24; {sys.executable} -P {program}", "/dev/null"],
                           capture_output=True, text=True, cwd=tmp_path)
    assert shown.returncode == 0 and "paper-5x5: simulating" in shown.stdout
