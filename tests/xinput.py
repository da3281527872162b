"""A user's mouse and keyboard on a real X display: input sent through the X server's XTest
extension (libXtst, which .ci/run installs beside Xvfb), so that a window under test gets the
same events as from a person, through its toolkit's own event loop."""

import ctypes
import time

from PIL import ImageGrab

__all__ = ["XInput", "screen_of", "wait_for_window"]

#: Time for the window to handle an event before the next one comes [s].
SETTLE = 0.1


class XInput:
    """The pointer and the keys of X display ``display`` (":99")."""

    def __init__(self, display: str):
        self.display = display
        x11, xtst = ctypes.cdll.LoadLibrary("libX11.so.6"), ctypes.cdll.LoadLibrary("libXtst.so.6")
        x11.XOpenDisplay.restype, x11.XOpenDisplay.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
        x11.XStringToKeysym.restype, x11.XStringToKeysym.argtypes = ctypes.c_ulong, [ctypes.c_char_p]
        x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
        x11.XFlush.argtypes = x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        xtst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                              ctypes.c_ulong]
        xtst.XTestFakeButtonEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        self.x11, self.xtst = x11, xtst
        self.connection = x11.XOpenDisplay(display.encode())
        if not self.connection:
            raise RuntimeError(f"cannot open X display {display}")

    def close(self) -> None:
        self.x11.XCloseDisplay(self.connection)

    def _sent(self) -> None:
        self.x11.XFlush(self.connection)
        time.sleep(SETTLE)

    def move(self, x: float, y: float) -> None:
        """The pointer to screen pixel (x, y), from the top left."""
        self.xtst.XTestFakeMotionEvent(self.connection, -1, round(x), round(y), 0)
        self._sent()

    def button(self, down: bool, number: int = 1) -> None:
        self.xtst.XTestFakeButtonEvent(self.connection, number, int(down), 0)
        self._sent()

    def key(self, name: str, down: bool) -> None:
        """A key by its X name ("s", "Shift_L") pressed or let go."""
        code = self.x11.XKeysymToKeycode(self.connection, self.x11.XStringToKeysym(name.encode()))
        self.xtst.XTestFakeKeyEvent(self.connection, code, int(down), 0)
        self._sent()

    def click(self, x: float, y: float, *, shift: bool = False) -> None:
        self.move(x, y)
        if shift:
            self.key("Shift_L", True)
        self.button(True)
        self.button(False)
        if shift:
            self.key("Shift_L", False)

    def press(self, name: str) -> None:
        self.key(name, True)
        self.key(name, False)


def screen_of(display: str):
    """What the X display shows now, as a PIL image."""
    return ImageGrab.grab(xdisplay=display)


def wait_for_window(display: str, process, timeout: float = 90.0) -> None:
    """Until ``process`` has opened its window on ``display`` (the screen is black until then),
    and a second more for it to draw; fails if the process ends or the time runs out first."""
    deadline = time.monotonic() + timeout
    while max(high for _, high in screen_of(display).crop((0, 0, 200, 200)).getextrema()) == 0:
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()
        time.sleep(0.2)
    time.sleep(1.0)
