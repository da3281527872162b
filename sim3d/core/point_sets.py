"""Sets of points of ``M[i, j]`` as a scene file writes them: index slices, masks and pictures.

A scene names its fixed and absent points as ``[i, j]`` entries whose indices may be an
integer, a slice ``"a:b"`` or ``"a:b:s"`` (``b`` excluded, as in Python) or ``"*"`` for all, so
``[0, "*"]`` is the top row. Its shape may be a ``mask``, one line of text a row and one
character a point (``#`` a point, ``.`` none), or a ``mask_image``, one pixel a point (dark
pixels are points). Every function here checks what it reads and says what is wrong in words
that a scene's error message can carry (raising :class:`ValueError`); the scene reader adds
the file and the key.

This module depends on nothing of the core but its errors: imageio loads only when a picture is read.
"""

import warnings
from pathlib import Path

import numpy as np

from .errors import shown

__all__ = ["POINT", "NO_POINT", "box_points", "compact_points", "expand_entry", "mask_of_picture", "mask_of_text",
           "text_of_mask"]

#: The characters of a mask: a point, and no point.
POINT, NO_POINT = "#", "."
#: A pixel is a point when its lightness (0 black .. 1 white, over white where transparent) is below this.
DARK = 0.5


def _index(text: str, n: int, axis: str) -> range:
    """The indices one entry's ``text`` selects along an axis of ``n`` points (``axis``: "rows"
    or "columns"): an integer, ``"a:b"``, ``"a:b:s"`` or ``"*"``."""
    last = "i" if axis == "rows" else "j"
    if text.strip() == "*":
        return range(n)
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise ValueError(f"\"{text}\" is not an index: write an integer, \"a:b\", \"a:b:s\" or \"*\"")
    try:
        numbers = [int(p) if p.strip() else None for p in parts]
    except ValueError:
        raise ValueError(f"\"{text}\" is not a slice: its parts must be integers, as in \"0:4\" or \"::2\"") from None
    start, stop, step = (numbers + [None])[:3]
    start, stop, step = 0 if start is None else start, n if stop is None else stop, 1 if step is None else step
    if step <= 0:
        raise ValueError(f"slice \"{text}\" must have a positive step, got {step}")
    if start < 0 or stop < 0:
        raise ValueError(f"slice \"{text}\" must not be negative (count from 0)")
    if start >= n or stop > n:
        raise ValueError(f"slice \"{text}\" goes past the grid's {n} {axis} ({last} in 0..{n - 1})")
    if start >= stop:
        raise ValueError(f"slice \"{text}\" selects no {axis[:-1]}")
    return range(start, stop, step)


def _toml(entry) -> str:
    """An entry as a message quotes it: short, one line, strings in double quotes as in TOML."""
    return shown(entry).replace("'", '"')


def expand_entry(entry, rows: int, cols: int) -> list[tuple[int, int]]:
    """The points one ``[i, j]`` entry names, row by row; a ValueError says what is wrong."""
    if not isinstance(entry, list) or len(entry) != 2:
        raise ValueError(f"must be a list of [i, j] pairs, got {_toml(entry)}")
    for index in entry:
        if isinstance(index, bool) or not isinstance(index, (int, str)):
            raise ValueError("must be a list of [i, j] pairs of integers or slices (\"a:b\", \"*\"), "
                             f"got {_toml(entry)}")
    i, j = entry
    if isinstance(i, int) and isinstance(j, int):
        if not (0 <= i < rows and 0 <= j < cols):
            raise ValueError(f"point {entry} is outside the {rows} x {cols} grid "
                             f"(i in 0..{rows - 1}, j in 0..{cols - 1})")
        return [(i, j)]
    axes = []
    for index, n, axis, letter in ((i, rows, "rows", "i"), (j, cols, "columns", "j")):
        if isinstance(index, str):
            try:
                axes.append(_index(index, n, axis))
            except ValueError as error:
                raise ValueError(f"entry {_toml(entry)}: {error}") from None
        elif 0 <= index < n:
            axes.append([index])
        else:
            raise ValueError(f"entry {_toml(entry)}: {axis[:-1]} {index} is outside the {rows} x {cols} grid "
                             f"({letter} in 0..{n - 1})")
    return [(i, j) for i in axes[0] for j in axes[1]]


def _runs(indices: list[int]) -> list[tuple[int, int]]:
    """Consecutive runs of sorted ``indices``, as (first, last + 1)."""
    runs = []
    for k in indices:
        if runs and runs[-1][1] == k:
            runs[-1] = (runs[-1][0], k + 1)
        else:
            runs.append((k, k + 1))
    return runs


def _written(run: tuple[int, int], n: int, star: bool):
    """A run of indices as a scene writes it: an integer, ``"a:b"``, or ``"*"`` for all ``n`` (with ``star``)."""
    start, stop = run
    if stop - start == 1:
        return start
    return "*" if star and (start, stop) == (0, n) else f"{start}:{stop}"


def compact_points(points, rows: int, cols: int, *, star: bool = True) -> list[list]:
    """``[i, j]`` entries that name exactly ``points``, in as few entries as rows of
    consecutive points allow: a whole row is ``[i, "*"]``, a block ``["a:b", "c:d"]``.
    Without ``star`` a whole row is ``[i, "0:cols"]``: the same points on a grid of another size."""
    by_row: dict[int, list[int]] = {}
    for i, j in sorted(set(points)):
        by_row.setdefault(i, []).append(j)
    rows_of_run: dict[tuple[int, int], list[int]] = {}
    for i, js in by_row.items():
        for run in _runs(js):
            rows_of_run.setdefault(run, []).append(i)
    entries = []
    for run, run_rows in rows_of_run.items():
        for row_run in _runs(run_rows):
            entries.append((row_run, run))
    return [[_written(row_run, rows, star), _written(run, cols, star)] for row_run, run in sorted(entries)]


def mask_of_text(text: str, most_points: int | None = None) -> np.ndarray:
    """The boolean (rows, cols) mask a text draws: one line a row, ``#`` a point, ``.`` none.
    Blank lines before and after and the spaces around each line are left out; more than
    ``most_points`` characters are refused before they are read."""
    if most_points is not None and len(text) > 8 * most_points:     # room for lines' ends and indents
        raise ValueError(f"has {len(text)} characters: more than the {most_points:.0e} points a surface may have")
    lines = [line.strip() for line in text.splitlines()]
    while lines and not lines[0]:
        lines.pop(0)
    while lines and not lines[-1]:
        lines.pop()
    if len(lines) < 2:
        raise ValueError(f"must have at least 2 lines (rows of points), got {len(lines)}")
    for n, line in enumerate(lines):
        if not line:
            raise ValueError(f"line {n + 1} is empty: every line is a row of points")
        wrong = next((c for c in line if c not in (POINT, NO_POINT)), None)
        if wrong is not None:
            raise ValueError(f"line {n + 1}, column {line.index(wrong) + 1}: {wrong!r} is neither "
                             f"'{POINT}' (a point) nor '{NO_POINT}' (no point)")
        if len(line) != len(lines[0]):
            raise ValueError(f"line {n + 1} has {len(line)} characters and line 1 has {len(lines[0])}: "
                             "every line must be as long")
    if most_points is not None and len(lines) * len(lines[0]) > most_points:
        raise ValueError(f"is {len(lines)} x {len(lines[0])} points: more than {most_points:.0e}")
    if len(lines[0]) < 2:
        raise ValueError(f"lines must have at least 2 characters (columns of points), got {len(lines[0])}")
    return np.frombuffer("".join(lines).encode("ascii"), dtype=np.uint8).reshape(len(lines), -1) == ord(POINT)


def text_of_mask(mask: np.ndarray) -> str:
    """The text of a boolean (rows, cols) mask, one line a row (what :func:`mask_of_text` reads)."""
    return "\n".join("".join(POINT if p else NO_POINT for p in row) for row in np.asarray(mask, bool)) + "\n"


def mask_of_picture(path: Path, most_points: int) -> np.ndarray:
    """The boolean mask of a picture file, one pixel a point: dark pixels (lightness below
    :data:`DARK`, transparent ones counted as white) are points."""
    import imageio.v3 as iio  # loads only when a scene has a picture
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"cannot read picture '{path}': no such file")
    try:
        with warnings.catch_warnings():       # imageio tries every plugin on a file that is no picture
            warnings.simplefilter("ignore")
            shape = iio.improps(path, index=0).shape
            if shape[0] * shape[1] > most_points:
                raise ValueError(f"picture '{path}' is {shape[1]} x {shape[0]} pixels: "
                                 f"more than {most_points:.0e} points")
            pixels = np.asarray(iio.imread(path, index=0))
    except ValueError:
        raise
    except Exception as error:        # imageio's plugins raise their own kinds
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise ValueError(f"cannot read picture '{path}' (a PNG, GIF, BMP or JPEG file?): {reason}") from None
    if pixels.ndim not in (2, 3) or (pixels.ndim == 3 and pixels.shape[2] not in (1, 2, 3, 4)):
        raise ValueError(f"picture '{path}' has pixels of shape {pixels.shape[2:]}: not grey, RGB or RGBA")
    full = np.iinfo(pixels.dtype).max if np.issubdtype(pixels.dtype, np.integer) else 1.0
    values = pixels.astype(float) / full
    if values.ndim == 2:
        values = values[..., None]
    colour = values[..., :3] if values.shape[2] >= 3 else values[..., :1]
    lightness = colour @ np.array([0.299, 0.587, 0.114]) if colour.shape[2] == 3 else colour[..., 0]
    if values.shape[2] in (2, 4):                     # over white where transparent
        alpha = values[..., -1]
        lightness = alpha * lightness + (1 - alpha)
    if lightness.shape[0] < 2 or lightness.shape[1] < 2:
        raise ValueError(f"picture '{path}' is {lightness.shape[1]} x {lightness.shape[0]} pixels: a surface needs "
                         "at least 2 rows and 2 columns of points")
    return lightness < DARK


def box_points(rows: int, cols: int, layers: int) -> np.ndarray:
    """The points of ``M`` (layers * rows, cols) a box has: lattice node ``(a, b, c)`` is
    ``M[c * rows + a, b]``, and those inside the box are not points."""
    c, a, b = np.meshgrid(np.arange(layers), np.arange(rows), np.arange(cols), indexing="ij")
    on = (a == 0) | (a == rows - 1) | (b == 0) | (b == cols - 1) | (c == 0) | (c == layers - 1)
    return on.reshape(layers * rows, cols)
