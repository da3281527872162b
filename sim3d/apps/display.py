"""Whether a window can open here, and with what: said in one line before anything is compiled.

The live window is drawn with Qt and OpenGL (PySide6, pyqtgraph, PyOpenGL: the project's
dependencies). Qt ends the process, with no exception to catch, when its X11 plugin lacks a
system library, so the libraries are looked for first and a missing one is named with the
Debian package that has it.
"""

import ctypes
import importlib.util
import os
import sys

from ..core.errors import SimulationError

__all__ = ["NoDisplayError", "check_qt", "has_qt", "qt_application"]

#: The system libraries that Qt's X11 plugin and OpenGL load, and the Debian packages with them.
QT_LIBRARIES = {"libGL.so.1": "libgl1", "libEGL.so.1": "libegl1", "libfontconfig.so.1": "libfontconfig1",
                "libxkbcommon.so.0": "libxkbcommon0", "libxkbcommon-x11.so.0": "libxkbcommon-x11-0",
                "libxcb-cursor.so.0": "libxcb-cursor0", "libxcb-icccm.so.4": "libxcb-icccm4",
                "libxcb-keysyms.so.1": "libxcb-keysyms1", "libxcb-shape.so.0": "libxcb-shape0",
                "libdbus-1.so.3": "libdbus-1-3"}
QT_PACKAGES = ("PySide6", "pyqtgraph", "OpenGL")


class NoDisplayError(SimulationError):
    """No window can be opened here (no display, a missing toolkit or library)."""


def has_qt() -> bool:
    """Whether the Qt window's Python packages are installed."""
    return not _missing()


def _missing() -> list[str]:
    """The Qt window's Python packages that are not installed."""
    def found(name):
        try:
            return importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):       # a package set aside (sys.modules[name] = None)
            return False
    return [name for name in QT_PACKAGES if not found(name)]


def check_qt() -> None:
    """Raise :class:`NoDisplayError` where the Qt window cannot open: no display, a Python
    package or a system library missing."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and sys.platform.startswith("linux"):
        raise NoDisplayError("no display to open a window on (DISPLAY is not set)")
    missing = _missing()
    if missing:
        raise NoDisplayError(f"no window toolkit: {', '.join(missing)} not installed "
                             f"(pip install PySide6-Essentials pyqtgraph PyOpenGL)")
    if sys.platform.startswith("linux") and os.environ.get("DISPLAY"):
        absent = [package for library, package in QT_LIBRARIES.items() if not _loads(library)]
        if absent:
            raise NoDisplayError(f"Qt cannot open a window: system libraries missing (Debian, Ubuntu: "
                                 f"apt install {' '.join(absent)})")


def _loads(library: str) -> bool:
    try:
        ctypes.CDLL(library)
    except OSError:
        return False
    return True


def qt_application():
    """The process's Qt application (made once, before matplotlib's Qt backend would make its
    own), after :func:`check_qt`."""
    check_qt()
    from pyqtgraph.Qt import QtCore, QtWidgets
    app = QtWidgets.QApplication.instance()
    if app is None:
        # pyqtgraph compiles each shader program once for the process: every window's OpenGL
        # context must share them, or a second window (the modeller's, a test's) draws nothing
        QtCore.QCoreApplication.setAttribute(QtCore.Qt.ApplicationAttribute.AA_ShareOpenGLContexts)
        app = QtWidgets.QApplication(sys.argv[:1])
    if app.primaryScreen() is None:
        raise NoDisplayError("no screen to open a window on")
    return app
