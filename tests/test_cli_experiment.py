"""``csmisspec experiment``: every experiment script is reachable from the command line."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from csmisspec_theory.cli import main

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


def test_without_a_name_it_lists_every_script() -> None:
    result = CliRunner().invoke(main, ["experiment"])
    assert result.exit_code == 0
    listed = {line.strip() for line in result.output.splitlines()[1:]}
    assert listed == {p.stem.replace("_", "-") for p in EXPERIMENTS.glob("*.py")}


def test_an_unknown_script_is_one_line_and_a_nonzero_exit() -> None:
    result = CliRunner().invoke(main, ["experiment", "no-such-thing"])
    assert result.exit_code == 1
    assert result.output.count("\n") == 1
    assert "unknown experiment 'no-such-thing'" in result.output


def test_a_script_runs_with_its_own_options(tmp_path: Path) -> None:
    result = CliRunner().invoke(main, ["experiment", "exact-enumeration", "--smoke"])
    assert result.exit_code == 0, result.output
    assert "world 0" in result.output
