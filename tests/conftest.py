import os
import shutil
import subprocess
import tempfile
from pathlib import Path

# numba's cache of compiled kernels is not safe for processes that write it at once: two of
# pytest-xdist's workers compiling the same kernel (for two signatures) on a cold cache left an
# index that points at the other one's code, and every later run that loaded it crashed
# (segmentation faults in a fresh clone's figure scripts and windows). Each worker, and the
# scripts it runs, keeps a cache of its own; set before numba is imported.
if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(tempfile.gettempdir()) / "deformable-surfaces-numba"
                                                 / os.environ["PYTEST_XDIST_WORKER"]))

import pytest
from hypothesis import settings
from hypothesis.configuration import set_hypothesis_home_dir

import sim2d
import sim3d

from helpers import DIMS

SOURCE = Path(__file__).resolve().parents[1]


#: what Python, pytest and the tools write beside the code on their own (caches), which the
#: tree check below does not count
_CACHES = {".git", ".venv", "__pycache__", ".pytest_cache", ".ruff_cache", "build"}

# hypothesis keeps no example database, and its other files (the constants it collects from
# the code) go to the temporary folder: nothing in the working tree (a test must leave it as it was)
set_hypothesis_home_dir(Path(tempfile.gettempdir()) / "deformable-surfaces-hypothesis")
settings.register_profile("suite", database=None)
settings.load_profile("suite")


def _tree() -> set[str]:
    """Every file under the checkout, less the caches."""
    found = set()
    for folder, subfolders, files in os.walk(SOURCE):
        subfolders[:] = [d for d in subfolders if d not in _CACHES and not d.endswith(".egg-info")]
        found.update(os.path.relpath(os.path.join(folder, f), SOURCE) for f in files)
    return found


def pytest_report_header(config):
    return f"testing the package installed at {Path(sim3d.__file__).parents[1]}"


def pytest_sessionstart(session):
    """On CI, the tests must import the installed package, not the source tree beside them
    (subprocesses the tests start run Python with -P, which keeps the current folder off the path)."""
    for package in (sim2d, sim3d):
        if os.environ.get("CI") and Path(package.__file__).resolve().parent == SOURCE / package.__name__:
            raise pytest.UsageError(f"{package.__name__} was imported from the source tree ({package.__file__}), "
                                    "not the installed package: run the environment's pytest, not python -m pytest")
    session.config.stash[_TREE] = _tree()


_TREE = pytest.StashKey[set]()


def pytest_sessionfinish(session, exitstatus):
    """The tests leave the checkout as they found it: a file they wrote there fails the run."""
    if hasattr(session.config, "workerinput") or _TREE not in session.config.stash:
        return                            # a pytest-xdist worker: the controller checks once
    written = sorted(_tree() - session.config.stash[_TREE])
    if written:
        session.config.get_terminal_writer().line(
            f"\nthe tests wrote into the checkout ({SOURCE}): {', '.join(written)}", red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


@pytest.fixture(params=DIMS, ids=lambda d: f"{d}d")
def dim(request):
    """Run a test in 2D and in 3D: the core is written once for any dimension."""
    return request.param


def _virtual_screen(size: str = "1600x1000", *, outlive: bool = False):
    """A virtual X server, started (Xvfb): its DISPLAY, then stopped; with ``outlive``, left to
    stop itself when its last client (this process) lets go of it. CI installs Xvfb (.ci/run);
    a machine without it skips, unless it is CI.

    Xvfb picks a free display number itself and says it once it takes clients (``-displayfd``):
    two of pytest-xdist's workers that looked for a free number at once took the same one, and
    one test's window opened on the other worker's server as it stopped."""
    if shutil.which("Xvfb") is None:
        if os.environ.get("CI"):
            pytest.fail("Xvfb is missing: .ci/run installs it")
        pytest.skip("Xvfb is not installed")
    read_end, write_end = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", f"{size}x24", "-nolisten", "tcp"]
                              + (["-terminate"] if outlive else []),
                              pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    with os.fdopen(read_end) as said:
        number = said.readline().strip()
    if not number:
        pytest.fail(f"Xvfb did not start (exit code {server.wait(timeout=10)})")
    try:
        yield f":{number}"
    finally:
        if not outlive:
            server.terminate()
            server.wait(timeout=10)


@pytest.fixture
def xvfb():
    """A virtual X server for the test's window: its DISPLAY."""
    yield from _virtual_screen()


@pytest.fixture(scope="session")
def qt_app():
    """The Qt application of the test process, on a virtual X server of its own (Qt binds a
    process to one display): for windows that the tests drive in-process. The server stops
    when the process ends (Qt's connection to it is the last), after Qt is gone: a server that
    goes first ends the process with an X error."""
    for display in _virtual_screen(outlive=True):
        os.environ["DISPLAY"] = display
        from sim3d.apps.display import qt_application
        app = qt_application()
        yield app
        for window in app.topLevelWidgets():
            window.close()
        app.processEvents()
