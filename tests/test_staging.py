"""Output folders written whole, by one writer at a time (reproduction/staging.py)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from csmisspec_theory.cli import main
from csmisspec_theory.errors import ImpossibleRequestError
from csmisspec_theory.reproduction.staging import lock_path, staged_output


def test_entries_move_into_the_folder_only_when_the_body_succeeds(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "kept.txt").write_text("old", encoding="utf-8")
    (out / "replaced.txt").write_text("old", encoding="utf-8")
    (out / "sub").mkdir()
    (out / "sub" / "stale.txt").write_text("old", encoding="utf-8")
    with staged_output(out) as tmp:
        assert tmp.parent == tmp_path
        assert tmp.name.startswith(".out.partial-")
        (tmp / "replaced.txt").write_text("new", encoding="utf-8")
        (tmp / "sub").mkdir()
        (tmp / "sub" / "fresh.txt").write_text("new", encoding="utf-8")
        assert lock_path(out).is_file()
        assert not (out / "sub" / "fresh.txt").exists()  # nothing visible before the end
    assert (out / "kept.txt").read_text(encoding="utf-8") == "old"
    assert (out / "replaced.txt").read_text(encoding="utf-8") == "new"
    assert sorted(p.name for p in (out / "sub").iterdir()) == ["fresh.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_failing_body_leaves_the_folder_as_it_was(tmp_path: Path) -> None:
    out = tmp_path / "out"

    def interrupted() -> None:
        with staged_output(out) as tmp:
            (tmp / "half.csv").write_text("a,b\n", encoding="utf-8")
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        interrupted()
    assert list(tmp_path.iterdir()) == []


def test_a_second_writer_is_refused_naming_the_folder_and_the_holder(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with staged_output(out):
        with pytest.raises(ImpossibleRequestError) as err, staged_output(out):
            pytest.fail("a second writer got in")
        assert str(out) in str(err.value)
        assert f"PID {os.getpid()}" in str(err.value)
        with staged_output(tmp_path / "other"):  # another folder beside it is free
            pass
    with staged_output(out):  # and the first folder is free again afterwards
        pass


def test_only_the_folders_own_stale_staging_folders_are_removed(tmp_path: Path) -> None:
    out = tmp_path / "out"
    stale = tmp_path / ".out.partial-abc123"
    stale.mkdir()
    (stale / "samples.csv").write_text("half", encoding="utf-8")
    lock_path(out).write_text("999999999\n", encoding="utf-8")  # a dead holder's lock file
    other = tmp_path / ".outer.partial-xyz"  # the staging folder of another output folder
    other.mkdir()
    with staged_output(out) as tmp:
        assert not stale.exists()
        (tmp / "a.txt").write_text("a", encoding="utf-8")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".outer.partial-xyz", "out"]


def test_the_command_line_refuses_a_second_writer_in_one_line(tmp_path: Path) -> None:
    out = tmp_path / "results"
    runner = CliRunner()
    with staged_output(out):
        for args in (
            ["reproduce", "--smoke", "--no-figures", "--out", str(out)],
            ["experiment", "biases", "--smoke", "--out", str(out)],
        ):
            result = runner.invoke(main, args)
            assert result.exit_code != 0
            lines = result.output.strip().splitlines()
            assert len(lines) == 1, result.output
            assert "another run" in lines[0]
            assert str(out) in lines[0]


def test_reproduce_without_matplotlib_says_how_to_skip_the_figures(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib now fails
    out = tmp_path / "results"
    result = CliRunner().invoke(main, ["reproduce", "--smoke", "--out", str(out)])
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    assert "--no-figures" in lines[0]
    assert "csmisspec-theory[figures]" in lines[0]
    assert list(tmp_path.iterdir()) == []  # refused before any work
