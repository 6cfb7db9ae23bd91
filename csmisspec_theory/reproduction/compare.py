"""Compare two result folders by meaning: what "deterministic" promises across machines.

SPEC §4: on one machine, numpy build and backend, a seed gives byte-identical outputs; across
machines (numpy dispatches ``exp``, ``log`` and reductions to different SIMD code on AVX-512,
AVX2, SSE and ARM, so the last bit of a float can move) every integer, string, class, count
and claim verdict is equal and every float agrees within a relative ``1e-9``. This module
checks the second promise: :func:`compare_folders` reads two folders written by
:func:`~csmisspec_theory.reproduction.run.reproduce` (or any folder of CSV, Markdown and JSON
files) and lists every difference that breaks it, naming the file, the row, the column and
both values.

* **CSV**: the header exactly; per cell, text that parses as an integer is compared exactly,
  text that parses as a float within the tolerance, any other text exactly.
* **JSON**: the same structure and keys; booleans, strings, integers and ``null`` exactly,
  floats within the tolerance (so every part of a claim's verdict is compared).
* **Markdown**: the text between numbers exactly; each number within the tolerance or one unit
  of its last printed digit, whichever is larger (a value printed to three decimals may round
  the other way when its fourth decimal is a 5 on one machine and a 4 on the other).

A file ending in ``.xz`` is read decompressed, so a large golden file can be stored compressed
and compared with its uncompressed counterpart.
"""

from __future__ import annotations

import csv
import io
import json
import lzma
import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from csmisspec_theory.errors import InvalidArgumentError, MissingFileError

__all__ = [
    "ATOL",
    "COMPARED_SUFFIXES",
    "RTOL",
    "Mismatch",
    "compare_folders",
    "floats_agree",
]

RTOL = 1e-9
"""Relative tolerance of a float across machines (SPEC §4)."""
ATOL = 1e-12
"""Absolute floor near zero: a cancellation that gives ``3e-17`` here may give ``-1e-17``
elsewhere (every measure the package reports is of order ``1e-3`` or larger, or exactly 0)."""
COMPARED_SUFFIXES = (".csv", ".md", ".json")
"""The files compared; figures (PNG) and ``metadata.json`` (times, versions) are not."""
_SKIPPED = frozenset({"metadata.json"})
_NUMBER = re.compile(r"[-+−]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
_MAX_REPORTED = 50


@dataclass(frozen=True)
class Mismatch:
    """One difference between two result folders that breaks the cross-machine promise.

    Attributes:
        file: the file's name (without ``.xz``).
        where: the place in the file: ``row 12, column 'regret'`` for a CSV, a JSON path such
            as ``C4.parts.A1, A3 positive``, or ``line 7`` for Markdown.
        expected: the value in the first (reference) folder, as text.
        actual: the value in the second folder, as text.
    """

    file: str
    where: str
    expected: str
    actual: str

    def __str__(self) -> str:
        return f"{self.file}, {self.where}: expected {self.expected}, got {self.actual}"


def floats_agree(a: float, b: float, *, rtol: float = RTOL, atol: float = ATOL) -> bool:
    """Whether two floats agree within ``max(rtol · max(|a|, |b|), atol)``.

    Infinities agree only with themselves, NaN with NaN (a result file holds neither today;
    a NaN on both sides is the same written value).

    Example:
        >>> floats_agree(0.1 + 0.2, 0.3), floats_agree(1.0, 1.0 + 1e-6)
        (True, False)
    """
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= max(rtol * max(abs(a), abs(b)), atol)


def _read_text(path: Path) -> str:
    data = path.read_bytes()
    if path.suffix == ".xz":
        data = lzma.decompress(data)
    return data.decode("utf-8")


def _logical_name(path: Path) -> str:
    return path.name[: -len(".xz")] if path.suffix == ".xz" else path.name


def _compared_files(folder: Path) -> dict[str, Path]:
    if not folder.is_dir():
        raise MissingFileError(f"results folder {str(folder)!r} does not exist or is no folder")
    files: dict[str, Path] = {}
    for path in sorted(folder.iterdir()):
        name = _logical_name(path)
        if path.is_file() and Path(name).suffix in COMPARED_SUFFIXES and name not in _SKIPPED:
            files[name] = path
    return files


def _cell_kind(text: str) -> tuple[str, Any]:
    try:
        return "int", int(text)
    except ValueError:
        pass
    try:
        return "float", float(text)
    except ValueError:
        return "str", text


def _values_agree(expected: str, actual: str, rtol: float, atol: float) -> bool:
    if expected == actual:
        return True
    kind_e, e = _cell_kind(expected)
    kind_a, a = _cell_kind(actual)
    if "str" in (kind_e, kind_a):
        return False
    if kind_e == kind_a == "int":
        return bool(e == a)
    return floats_agree(float(e), float(a), rtol=rtol, atol=atol)


def _compare_csv(name: str, ref: str, new: str, rtol: float, atol: float) -> Iterator[Mismatch]:
    ref_rows = list(csv.reader(io.StringIO(ref)))
    new_rows = list(csv.reader(io.StringIO(new)))
    header = ref_rows[0] if ref_rows else []
    if (new_rows[0] if new_rows else []) != header:
        yield Mismatch(name, "header", ",".join(header), ",".join(new_rows[0] if new_rows else []))
        return
    if len(ref_rows) != len(new_rows):
        yield Mismatch(name, "row count", str(len(ref_rows) - 1), str(len(new_rows) - 1))
    for i, (r, n) in enumerate(zip(ref_rows[1:], new_rows[1:], strict=False), start=1):
        if len(r) != len(n):
            yield Mismatch(name, f"row {i}", ",".join(r), ",".join(n))
            continue
        for column, e, a in zip(header, r, n, strict=True):
            if not _values_agree(e, a, rtol, atol):
                yield Mismatch(name, f"row {i}, column {column!r}", e, a)


def _compare_json(
    name: str, path: str, ref: Any, new: Any, rtol: float, atol: float
) -> Iterator[Mismatch]:
    where = path or "(top)"
    if isinstance(ref, dict) and isinstance(new, dict):
        if list(ref) != list(new):
            yield Mismatch(name, f"{where}: keys", repr(list(ref)), repr(list(new)))
            return
        for key in ref:
            yield from _compare_json(
                name, f"{path}.{key}" if path else str(key), ref[key], new[key], rtol, atol
            )
    elif isinstance(ref, list) and isinstance(new, list):
        if len(ref) != len(new):
            yield Mismatch(name, f"{where}: length", str(len(ref)), str(len(new)))
            return
        for i, (r, n) in enumerate(zip(ref, new, strict=True)):
            yield from _compare_json(name, f"{path}[{i}]", r, n, rtol, atol)
    elif isinstance(ref, float) and isinstance(new, float):
        if not floats_agree(ref, new, rtol=rtol, atol=atol):
            yield Mismatch(name, where, repr(ref), repr(new))
    elif type(ref) is not type(new) or ref != new:
        yield Mismatch(name, where, json.dumps(ref), json.dumps(new))


def _last_digit_unit(token: str) -> float:
    mantissa, _, exponent = token.replace("−", "-").lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def _as_float(token: str) -> float:
    return float(token.replace("−", "-"))


def _compare_markdown(
    name: str, ref: str, new: str, rtol: float, atol: float
) -> Iterator[Mismatch]:
    ref_lines, new_lines = ref.splitlines(), new.splitlines()
    if len(ref_lines) != len(new_lines):
        yield Mismatch(name, "line count", str(len(ref_lines)), str(len(new_lines)))
    for i, (r, n) in enumerate(zip(ref_lines, new_lines, strict=False), start=1):
        if r == n:
            continue
        r_numbers, n_numbers = _NUMBER.findall(r), _NUMBER.findall(n)
        same_text = _NUMBER.split(r) == _NUMBER.split(n) and len(r_numbers) == len(n_numbers)
        if not same_text:
            yield Mismatch(name, f"line {i}", r, n)
            continue
        for e, a in zip(r_numbers, n_numbers, strict=True):
            unit = max(_last_digit_unit(e), _last_digit_unit(a))
            if e != a and not floats_agree(
                _as_float(e), _as_float(a), rtol=rtol, atol=max(atol, unit * (1 + 1e-9))
            ):
                yield Mismatch(name, f"line {i}", e, a)


def compare_folders(
    reference: str | Path,
    actual: str | Path,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
    files: Sequence[str] | None = None,
) -> list[Mismatch]:
    r"""Every difference between two result folders beyond the cross-machine promise.

    Args:
        reference: the recorded folder (for example ``tests/goldens/default``).
        actual: the folder to check, e.g. the output of ``csmisspec reproduce``.
        rtol: relative tolerance of floats (at most ``1e-9``, the promise).
        atol: absolute floor near zero.
        files: the file names to compare (default: every CSV, Markdown and JSON file of
            ``reference`` but ``metadata.json``); each must exist in both folders.

    Returns:
        The mismatches, in file order (at most 50 per file); empty when the folders agree.
        A file in one folder and not the other is a mismatch named ``(file)``.

    Raises:
        MissingFileError: a folder does not exist.
        InvalidArgumentError: a tolerance is negative, NaN, or ``rtol`` is above ``1e-9``.

    Example:
        >>> import tempfile, pathlib
        >>> a, b = (pathlib.Path(tempfile.mkdtemp()) for _ in range(2))
        >>> _ = (a / "t.csv").write_text("class,n,mean\nA1,24,0.30000000000000004\n")
        >>> _ = (b / "t.csv").write_text("class,n,mean\nA1,24,0.3\n")
        >>> compare_folders(a, b)
        []
        >>> _ = (b / "t.csv").write_text("class,n,mean\nA1,25,0.3\n")
        >>> print(compare_folders(a, b)[0])
        t.csv, row 1, column 'n': expected 24, got 25
    """
    if not (0.0 <= rtol <= RTOL) or not (0.0 <= atol < math.inf):
        raise InvalidArgumentError(
            f"rtol must be in [0, {RTOL}] and atol finite and >= 0, got rtol={rtol!r}, "
            f"atol={atol!r}"
        )
    ref_files = _compared_files(Path(reference))
    new_files = _compared_files(Path(actual))
    names = list(files) if files is not None else list(ref_files)
    mismatches: list[Mismatch] = []
    for name in names:
        if name not in ref_files or name not in new_files:
            side = "reference" if name not in ref_files else "actual"
            mismatches.append(Mismatch(name, "(file)", "present", f"missing in the {side} folder"))
            continue
        ref, new = _read_text(ref_files[name]), _read_text(new_files[name])
        if ref == new:
            continue
        suffix = Path(name).suffix
        if suffix == ".csv":
            found = _compare_csv(name, ref, new, rtol, atol)
        elif suffix == ".json":
            found = _compare_json(name, "", json.loads(ref), json.loads(new), rtol, atol)
        else:
            found = _compare_markdown(name, ref, new, rtol, atol)
        for count, mismatch in enumerate(found):
            if count == _MAX_REPORTED:
                break
            mismatches.append(mismatch)
    if files is None:
        mismatches.extend(
            Mismatch(name, "(file)", "missing in the reference folder", "present")
            for name in new_files
            if name not in ref_files
        )
    return mismatches
