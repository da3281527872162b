import os
from pathlib import Path

import pytest

import sim3d

from helpers import DIMS

SOURCE = Path(__file__).resolve().parents[1]


def pytest_report_header(config):
    return f"testing the package installed at {Path(sim3d.__file__).parents[1]}"


def pytest_sessionstart(session):
    """On CI, the tests must import the installed package, not the source tree beside them."""
    if os.environ.get("CI") and Path(sim3d.__file__).resolve().parent == SOURCE / "sim3d":
        raise pytest.UsageError(f"sim3d was imported from the source tree ({sim3d.__file__}), not the installed "
                                "package: run the environment's pytest, not python -m pytest")


@pytest.fixture(params=DIMS, ids=lambda d: f"{d}d")
def dim(request):
    """Run a test in 2D and in 3D: the core is written once for any dimension."""
    return request.param
