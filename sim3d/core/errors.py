"""Errors a user can cause, and how a message quotes what the user wrote.

The CLI prints an error as one line: status 2 for the input's fault (:class:`SimulationError`),
3 for the environment's (a disk full, a folder without permission, a limit), 130 or 143 when
interrupted. A message quotes a user's value short (:func:`shown`) and never breaks its line
(:func:`one_line`), whatever the value holds.
"""

import errno
import reprlib

__all__ = ["BlowUpError", "EnvironmentFault", "SceneError", "SimulationError", "os_problem", "one_line", "shown"]

#: Errors of the file system that the name a user gave causes (the others are the machine's).
_NAME_ERRNOS = {errno.ENAMETOOLONG, errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.EINVAL, errno.ELOOP}


class SimulationError(ValueError):
    """Base of every error that is the input's fault, not a bug: printed, never a traceback."""


class SceneError(SimulationError):
    """A scene file or value is malformed: the message names the file, the key and the problem."""


class BlowUpError(SimulationError):
    """A run diverged: the message names the step, the time and a smaller ``dt`` to try."""


class EnvironmentFault(Exception):
    """The machine refused what a good input asked for: a disk full, a folder without
    permission, a file-size or memory limit. The CLI prints one line and exits with status 3."""


def os_problem(what: str, error: OSError) -> Exception:
    """The error to raise for ``error`` met while doing ``what`` (e.g. "--png a.png: cannot
    write in '.'"): a :class:`SimulationError` if the name given is at fault (too long, not
    there), else an :class:`EnvironmentFault`."""
    message = f"{what}: {error.strerror or error}"
    return SimulationError(message) if error.errno in _NAME_ERRNOS else EnvironmentFault(message)


_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxtuple, _SHORT.maxdict = 3, 8, 8, 6
_SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = 80, 80, 40


def shown(value) -> str:
    """A user's value as a message quotes it: short (lists cut after 8 items and 3 levels, text
    after 80 characters), on one line, and without recursing into whatever depth it has."""
    return one_line(_SHORT.repr(value))


def one_line(text: str) -> str:
    """``text`` with every control character (a newline, a tab, an escape) written as its
    escape sequence, so that a message stays one line."""
    return "".join(c if c.isprintable() or c == " " else c.encode("unicode_escape").decode("ascii") for c in text)
