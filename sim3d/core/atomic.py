"""Atomic output files: write to a temporary file beside the target, then rename.

An interrupted or failed run never leaves a truncated ``.npz``, ``.png`` or ``.gif`` behind,
and never overwrites a good file with a broken one.
"""

import contextlib
import os
import tempfile
from pathlib import Path

__all__ = ["atomic_path", "atomic_paths"]


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path with the same suffix as ``path``; rename it to ``path`` on success."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=path.suffix, dir=path.parent or ".")
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; give it a normal file's mode
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_paths(paths):
    """All or nothing for several files: yield a temporary path for each of ``paths`` (a dict);
    rename them all to their targets only if the block succeeds, else remove them all."""
    with contextlib.ExitStack() as stack:
        yield {key: stack.enter_context(atomic_path(path)) for key, path in paths.items()}


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
