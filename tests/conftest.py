import os
from pathlib import Path

import pytest

import sim2d
import sim3d

from helpers import DIMS

SOURCE = Path(__file__).resolve().parents[1]


def pytest_report_header(config):
    return f"testing the package installed at {Path(sim3d.__file__).parents[1]}"


def pytest_sessionstart(session):
    """On CI, the tests must import the installed package, not the source tree beside them
    (subprocesses the tests start run Python with -P, which keeps the current folder off the path)."""
    for package in (sim2d, sim3d):
        if os.environ.get("CI") and Path(package.__file__).resolve().parent == SOURCE / package.__name__:
            raise pytest.UsageError(f"{package.__name__} was imported from the source tree ({package.__file__}), "
                                    "not the installed package: run the environment's pytest, not python -m pytest")


@pytest.fixture(params=DIMS, ids=lambda d: f"{d}d")
def dim(request):
    """Run a test in 2D and in 3D: the core is written once for any dimension."""
    return request.param
