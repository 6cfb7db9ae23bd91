"""Lava maps: a seeded generator of blob-like continuous lava, and loading and saving grids."""

from __future__ import annotations

import io
import os
from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import (
    InvalidArgumentError,
    InvalidTypeError,
    MissingFileError,
    describe_os_error,
)
from csmisspec_theory.validation import (
    MAX_MAGNITUDE,
    as_int,
    as_path,
    as_sequence,
    check_real,
    check_rng,
    check_size,
)
from csmisspec_theory.worlds.gridworld.world import MAX_CELLS, Cell, as_cell, validate_lava

__all__ = ["MAX_LAVA_FILE_BYTES", "generate_lava", "load_lava", "save_lava"]

_TEXT_SUFFIXES = (".csv", ".txt")

MAX_LAVA_FILE_BYTES = 16 * 2**20
"""The most bytes :func:`load_lava` reads (16 MiB).

A grid holds at most :data:`~csmisspec_theory.worlds.gridworld.world.MAX_CELLS` cells: as
``.npy`` that is 320 KB, as text with every value written by :func:`repr` about 1 MB, so the
limit leaves room for comments and wide spacing while a link to ``/dev/zero`` or a huge file
is refused after one bounded read."""

MIN_RADIUS = 1e-3
"""The narrowest bump :func:`generate_lava` accepts, in cells."""

MAX_BLOBS = 10_000
"""The most bumps :func:`generate_lava` sums (each costs one pass over the grid)."""


def generate_lava(
    shape: tuple[int, int],
    *,
    rng: np.random.Generator,
    n_blobs: int = 8,
    radius: tuple[float, float] = (1.0, 2.5),
    peak: tuple[float, float] = (0.6, 1.0),
    floor: float = 0.1,
    clear: Iterable[Cell] = (),
) -> npt.NDArray[np.float64]:
    r"""Generate a blob-like, continuous lava map.

    The map is a sum of ``n_blobs`` isotropic Gaussian bumps
    ``a_i · exp(−‖x − c_i‖² / (2 r_i²))`` with centres ``c_i`` uniform over the grid, radii
    ``r_i ~ U(radius)`` (in cells) and peaks ``a_i ~ U(peak)``, clipped to ``[0, 1]``. Values
    below ``floor`` are set to 0, so lava comes in connected blobs separated by lava-free
    ground; the cells in ``clear`` are set to 0 (for instance the start and the goal).

    Args:
        shape: ``(H, W)``, both ``≥ 1``, at most ``MAX_CELLS`` cells (a Gridworld's limit).
        rng: The source of randomness; the same generator state gives the same map.
        n_blobs: Number of bumps, in ``0..MAX_BLOBS`` (0 gives a lava-free map).
        radius: ``(low, high)`` range of the bump radii in cells,
            ``MIN_RADIUS ≤ low ≤ high ≤ 1e100``.
        peak: ``(low, high)`` range of the bump heights, ``0 ≤ low ≤ high``.
        floor: Values below it become 0, in ``[0, 1)``.
        clear: Cells ``(row, col)`` to force lava-free.

    Returns:
        A new ``(H, W)`` float64 array with values in ``[0, 1]``.

    Raises:
        InvalidTypeError: When ``rng`` is not a :class:`numpy.random.Generator` or a size is
            not an integer.
        InvalidArgumentError: For a non-positive size, a negative ``n_blobs`` or a range that
            is empty or out of bounds.

    Examples:
        >>> lava = generate_lava((4, 6), rng=np.random.default_rng(0), clear=[(0, 0)])
        >>> lava.shape, float(lava[0, 0]), bool(((0 <= lava) & (lava <= 1)).all())
        ((4, 6), 0.0, True)
    """
    check_rng(rng)
    if not isinstance(shape, tuple | list) or len(shape) != 2:
        raise InvalidTypeError(f"shape must be a pair (H, W) of integers, got {shape!r}")
    n_rows = as_int(shape[0], "shape[0] (H)")
    n_cols = as_int(shape[1], "shape[1] (W)")
    if n_rows < 1 or n_cols < 1:
        raise InvalidArgumentError(f"shape must have H >= 1 and W >= 1, got {(n_rows, n_cols)}")
    if n_rows * n_cols > MAX_CELLS:
        raise InvalidArgumentError(
            f"shape {(n_rows, n_cols)} has {n_rows * n_cols:,} cells, over the limit of "
            f"{MAX_CELLS:,} of a Gridworld"
        )
    blobs = check_size(n_blobs, "n_blobs", low=0, limit=MAX_BLOBS)
    r_low, r_high = _range(radius, "radius")
    if not MIN_RADIUS <= r_low <= r_high:
        raise InvalidArgumentError(
            f"radius must satisfy {MIN_RADIUS:g} <= low <= high, got {radius!r} (a bump "
            "narrower than that is a single cell's spike, and 2r² would underflow)"
        )
    p_low, p_high = _range(peak, "peak")
    if not 0.0 <= p_low <= p_high:
        raise InvalidArgumentError(f"peak must satisfy 0 <= low <= high, got {peak!r}")
    floor_f = check_real(floor, "floor", low=0.0)
    if not floor_f < 1.0:
        raise InvalidArgumentError(f"floor must be in [0, 1), got {floor!r}")
    clear_cells = [as_cell(c, "clear cell", (n_rows, n_cols)) for c in as_sequence(clear, "clear")]

    centres = rng.uniform(0.0, 1.0, size=(blobs, 2)) * np.array([n_rows, n_cols]) - 0.5
    radii = rng.uniform(r_low, r_high, size=blobs)
    peaks = rng.uniform(p_low, p_high, size=blobs)
    rows = np.arange(n_rows, dtype=np.float64)[:, None]
    cols = np.arange(n_cols, dtype=np.float64)[None, :]
    lava = np.zeros((n_rows, n_cols), dtype=np.float64)
    for (cr, cc), r, a in zip(centres, radii, peaks, strict=True):
        lava += a * np.exp(-((rows - cr) ** 2 + (cols - cc) ** 2) / (2.0 * r * r))
    lava = np.clip(lava, 0.0, 1.0)
    lava[lava < floor_f] = 0.0
    for r_, c_ in clear_cells:
        lava[r_, c_] = 0.0
    return lava


def _range(value: object, name: str) -> tuple[float, float]:
    """Validate a ``(low, high)`` pair of finite floats."""
    if not isinstance(value, tuple | list) or len(value) != 2:
        raise InvalidTypeError(f"{name} must be a (low, high) pair of numbers, got {value!r}")
    low = check_real(value[0], f"{name}[0] (low)", max_magnitude=MAX_MAGNITUDE)
    high = check_real(value[1], f"{name}[1] (high)", max_magnitude=MAX_MAGNITUDE)
    return low, high


def _suffix(path: str | os.PathLike[str]) -> str:
    suffix = as_path(path).suffix.lower()
    if suffix != ".npy" and suffix not in _TEXT_SUFFIXES:
        raise InvalidArgumentError(
            f"path must end in .npy, .csv or .txt, got {os.fspath(path)!r} (suffix {suffix!r})"
        )
    return suffix


def load_lava(path: str | os.PathLike[str]) -> npt.NDArray[np.float64]:
    """Load a lava grid from a ``.npy`` file or a plain-text grid (``.csv`` or ``.txt``).

    A text grid has one row of cells per line, values separated by commas and/or whitespace;
    blank lines and lines starting with ``#`` are ignored. Every row must have the same number
    of values, each a real number in ``[0, 1]``.

    Args:
        path: File to read; the format is chosen by its suffix.

    Returns:
        A read-only ``(H, W)`` float64 array, validated as for :class:`Gridworld`.

    Raises:
        MissingFileError: When the file does not exist (also a ``FileNotFoundError``).
        InvalidArgumentError: For an unknown suffix, a directory, an unreadable or pickled
            ``.npy`` file, a text file that is not UTF-8 (a byte-order mark is accepted), a
            text line with a non-numeric value, ragged rows, an empty grid, or values that are
            not finite or outside ``[0, 1]``, or a file over :data:`MAX_LAVA_FILE_BYTES` (read
            no further: a link to ``/dev/zero`` is refused at once). The message names the
            file (and line).
        InvalidTypeError: For a path that is not a string or path-like, or a ``.npy`` array of
            a non-numeric dtype.
    """
    suffix = _suffix(path)
    if not os.path.exists(path):
        raise MissingFileError(f"No such file or directory: {os.fspath(path)!r} (a lava file)")
    if os.path.isdir(path):
        raise InvalidArgumentError(f"{os.fspath(path)!r} is a directory, not a lava file")
    name = f"lava file {os.fspath(path)!r}"
    raw = _read_bounded(path, name)
    if suffix == ".npy":
        try:
            data = np.load(io.BytesIO(raw), allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            raise InvalidArgumentError(f"{name} is not a readable .npy array: {exc}") from None
        return validate_lava(data, name)
    rows: list[list[float]] = []
    try:
        text_all = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InvalidArgumentError(
            f"{name} is not UTF-8 text (byte {exc.start}); save it as UTF-8 or as .npy"
        ) from None
    if "\x00" in text_all:
        raise InvalidArgumentError(f"{name} is a binary file, not a text grid")
    for lineno, line in enumerate(text_all.splitlines(), start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        tokens = text.replace(",", " ").split()
        try:
            values = [float(tok) for tok in tokens]
        except ValueError:
            bad = next(t for t in tokens if not _is_float(t))
            raise InvalidArgumentError(
                f"{name}, line {lineno}: {bad!r} is not a number (expected values in [0, 1])"
            ) from None
        if rows and len(values) != len(rows[0]):
            raise InvalidArgumentError(
                f"{name}, line {lineno}: {len(values)} values, but the first row has "
                f"{len(rows[0])}; every row must have the same length"
            )
        rows.append(values)
    if not rows:
        raise InvalidArgumentError(f"{name} holds no grid rows")
    return validate_lava(np.array(rows, dtype=np.float64), name)


def _read_bounded(path: str | os.PathLike[str], name: str) -> bytes:
    """The file's bytes, refusing (after reading at most one byte more) a file over the limit."""
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_LAVA_FILE_BYTES + 1)
    except OSError as exc:
        raise InvalidArgumentError(f"{name} cannot be read: {describe_os_error(exc)}") from None
    if len(raw) > MAX_LAVA_FILE_BYTES:
        raise InvalidArgumentError(
            f"{name} is larger than the limit of {MAX_LAVA_FILE_BYTES:,} bytes "
            f"({MAX_LAVA_FILE_BYTES / 2**20:g} MiB) for a lava grid of at most {MAX_CELLS:,} "
            "cells; is it the right file?"
        )
    return raw


def _is_float(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def save_lava(path: str | os.PathLike[str], lava: npt.ArrayLike) -> None:
    """Save a lava grid as ``.npy`` or as a comma-separated text grid (``.csv`` or ``.txt``).

    Text grids write every value with :func:`repr`, so :func:`load_lava` reads back exactly the
    same floats.

    Args:
        path: Destination; the format is chosen by its suffix.
        lava: ``(H, W)`` lava grid, validated as for :class:`Gridworld`.

    Raises:
        InvalidArgumentError: For an unknown suffix, an invalid lava grid, a path that is a
            directory, or a file that cannot be written (the message names it and the reason).
        MissingFileError: When the folder to save into does not exist.
        InvalidTypeError: For a non-numeric lava grid or a path that is not path-like.

    Examples:
        >>> import tempfile, pathlib
        >>> with tempfile.TemporaryDirectory() as tmp:
        ...     p = pathlib.Path(tmp) / "lava.csv"
        ...     save_lava(p, [[0.0, 0.25], [1.0, 0.1]])
        ...     print(p.read_text(), end="")
        ...     load_lava(p).tolist()
        0.0,0.25
        1.0,0.1
        [[0.0, 0.25], [1.0, 0.1]]
    """
    suffix = _suffix(path)
    arr = validate_lava(lava)
    target = as_path(path)
    if target.is_dir():
        raise InvalidArgumentError(f"{os.fspath(path)!r} is a directory; give a file to save into")
    if not target.parent.is_dir():
        raise MissingFileError(
            f"cannot save lava to {os.fspath(path)!r}: the folder {os.fspath(target.parent)!r} "
            "does not exist"
        )
    try:
        if suffix == ".npy":
            with open(target, "wb") as handle:
                np.save(handle, np.array(arr), allow_pickle=False)
            return
        with open(target, "w", encoding="utf-8") as handle:
            for row in arr:
                handle.write(",".join(repr(float(v)) for v in row) + "\n")
    except OSError as exc:
        raise InvalidArgumentError(
            f"cannot save lava to {os.fspath(path)!r}: {describe_os_error(exc)}"
        ) from None
