"""Atomic output files: write to a temporary file beside the target, then rename.

An interrupted or failed run never leaves a truncated ``.npz``, ``.png`` or ``.gif`` behind,
and never overwrites a good file with a broken one. Several outputs are all or none: they are
renamed together, with SIGINT and SIGTERM held back until the last is in place. Only SIGKILL
can leave a temporary file, and its name says what it is: ``.run.partial-k3j2.gif`` beside
``run.gif``.
"""

import contextlib
import os
import signal
import tempfile
import threading
from pathlib import Path

__all__ = ["atomic_path", "atomic_paths", "signals_held"]

#: The signals held back while finished outputs are renamed into place.
HELD_BACK = {signal.SIGINT, signal.SIGTERM}


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path with the same suffix as ``path``; rename it to ``path`` on success."""
    with atomic_paths({"path": path}) as staged:
        yield staged["path"]


@contextlib.contextmanager
def atomic_paths(paths):
    """All or nothing for several files: yield a temporary path for each of ``paths`` (a dict);
    rename them all to their targets only if the block succeeds, else remove them all."""
    staged = {}
    try:
        for key, path in paths.items():
            staged[key] = _temporary(Path(path))
        yield dict(staged)
        with signals_held():
            for key, path in paths.items():
                os.replace(staged.pop(key), path)
    finally:
        for tmp in staged.values():
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)


def _temporary(path: Path) -> Path:
    """A new empty file beside ``path``, named as a partial copy of it, with a normal file's mode."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem[:80]}.partial-", suffix=path.suffix, dir=path.parent or ".")
    except OSError as error:                 # say the file asked for, not the temporary one
        raise type(error)(error.errno, error.strerror, str(path)) from None
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private
    return Path(tmp)


@contextlib.contextmanager
def signals_held():
    """Hold SIGINT and SIGTERM back for the block, then act on any that came, as it would have
    (in the main thread, where Python handles signals; elsewhere the block just runs): for
    work that an interrupt would break into a worse error than itself (a library's encoder)
    or leave half done (renames). The handlers are swapped, not the signal mask, for a signal
    may be delivered to any thread of the process (numpy's, say)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    came = []
    previous = {number: signal.signal(number, lambda number, frame: came.append(number)) for number in HELD_BACK}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        for number in came[:1]:
            signal.raise_signal(number)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
