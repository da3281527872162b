"""The student's loop of examples/step_by_hand.py is the simulator's run, bit for bit: the
paper's step has nothing hidden from it (forces term by term, the update, the clock, pymunk's
bodies, contact, springs that yield and break)."""

import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sim2d

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "step_by_hand.py"


@pytest.mark.parametrize("name", ["paper-5x5", "drape-ball", "net-catch", "yield-strip", "notch-tear"])
def test_the_loop_by_hand_is_the_simulators_run(name):
    step_by_hand = runpy.run_path(str(EXAMPLE))["step_by_hand"]
    scene = sim2d.load_scene(name).replace(duration=0.5, backend="numpy")
    state = step_by_hand(scene)
    run = sim2d.simulate(scene)
    assert state.t == run.t[-1]
    np.testing.assert_array_equal(state.x, run.x[-1])
    np.testing.assert_array_equal(state.v, run.v[-1])


def test_the_example_runs_from_the_command_line():
    result = subprocess.run([sys.executable, "-P", str(EXAMPLE), "paper-5x5"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("paper-5x5: t = 30 s, the last point at [")
