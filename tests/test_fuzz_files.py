"""Bad lava files and paths: each is refused with the package's own error (issues 16, 25).

Binary, Latin-1, NUL-holding, empty, ragged and non-numeric grids, a ``.npy`` that is not one, a
directory, a missing file, a link to ``/dev/zero`` (read no further than the size limit) and a
file one byte over the limit; saving onto a directory or into a missing folder. A UTF-8 grid
with a byte-order mark loads.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import csmisspec_theory as cs
from csmisspec_theory.errors import CsMisspecError


def outcome(fn: Callable[..., Any], *args: Any) -> BaseException | None:
    """The package error ``fn(*args)`` raised, or ``None``; any other exception fails."""
    error: CsMisspecError | None = None
    try:
        fn(*args)
    except CsMisspecError as exc:
        error = exc
    except Exception as exc:
        raise AssertionError(f"{fn.__name__}{args!r} raised a raw {type(exc).__name__}") from exc
    assert error is None or str(error), "the package error has no message"
    return error


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("binary.csv", bytes(range(256))),
        ("latin1.csv", "0.5,é\n".encode("latin-1")),
        ("nul.txt", b"0.1 0.2\x00\n"),
        ("empty.csv", b""),
        ("ragged.csv", b"0.1,0.2\n0.3\n"),
        ("words.csv", b"lava,free\n"),
        ("huge.csv", b"1e400,0\n"),
        ("bad.npy", b"\x93NUMPY not really"),
    ],
)
def test_bad_lava_files_are_package_errors(tmp_path: Path, name: str, content: bytes) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    assert isinstance(outcome(cs.load_lava, path), CsMisspecError)


@pytest.mark.parametrize("suffix", [".csv", ".npy"])
def test_a_lava_file_linked_to_dev_zero_is_refused_after_a_bounded_read(
    tmp_path: Path, suffix: str
) -> None:
    """Issue 25: load_lava read a link to /dev/zero without end. It reads at most
    MAX_LAVA_FILE_BYTES + 1 bytes and refuses the file, naming it and the limit."""
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    link = tmp_path / f"zero{suffix}"
    link.symlink_to("/dev/zero")
    error = outcome(cs.load_lava, link)
    assert isinstance(error, CsMisspecError)
    assert "16 MiB" in str(error)
    assert str(link) in str(error)


def test_a_lava_file_over_the_limit_is_refused_and_one_at_it_is_read(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from csmisspec_theory.worlds.gridworld import lava

    path = tmp_path / "grid.csv"
    path.write_bytes(b"0.5,0.25\n")  # 9 bytes
    monkeypatch.setattr(lava, "MAX_LAVA_FILE_BYTES", 9)
    assert cs.load_lava(path).tolist() == [[0.5, 0.25]]
    monkeypatch.setattr(lava, "MAX_LAVA_FILE_BYTES", 8)
    assert isinstance(outcome(cs.load_lava, path), CsMisspecError)


def test_save_lava_onto_a_directory_or_into_a_missing_folder_is_a_package_error(
    tmp_path: Path,
) -> None:
    folder = tmp_path / "grid.csv"
    folder.mkdir()
    assert isinstance(outcome(cs.save_lava, folder, [[0.0]]), CsMisspecError)
    missing = outcome(cs.save_lava, tmp_path / "no" / "grid.csv", [[0.0]])
    assert isinstance(missing, FileNotFoundError)
    assert "no" in str(missing)


def test_a_directory_and_a_missing_file_are_package_errors(tmp_path: Path) -> None:
    folder = tmp_path / "grid.csv"
    folder.mkdir()
    assert isinstance(outcome(cs.load_lava, folder), CsMisspecError)
    missing = outcome(cs.load_lava, tmp_path / "missing.csv")
    assert isinstance(missing, CsMisspecError)
    assert isinstance(missing, FileNotFoundError)


def test_a_utf8_lava_file_with_a_byte_order_mark_loads(tmp_path: Path) -> None:
    path = tmp_path / "bom.csv"
    path.write_bytes("\ufeff0.0,0.5\n1.0,0.25\n".encode())
    assert cs.load_lava(path).tolist() == [[0.0, 0.5], [1.0, 0.25]]
