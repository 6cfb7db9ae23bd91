"""``csmisspec experiment``: every experiment ships with the package and runs from the CLI."""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from csmisspec_theory.cli import main
from csmisspec_theory.experiments import NAMES, experiment_module

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = ROOT / "experiments"
PACKAGED = ROOT / "csmisspec_theory" / "experiments"


REPOSITORY_ONLY = {
    "sensitivity": "runs the sweep configs of docs/examples/ (a clone's files) on the sweep engine",
}
"""Scripts of ``experiments/`` that are not packaged experiments, each with its reason."""


def test_the_registry_names_every_packaged_module_and_every_thin_script() -> None:
    modules = {p.stem.replace("_", "-") for p in PACKAGED.glob("*.py") if p.stem != "__init__"}
    scripts = {p.stem.replace("_", "-") for p in SCRIPTS.glob("*.py")} - set(REPOSITORY_ONLY)
    assert set(NAMES) == modules == scripts


@pytest.mark.parametrize("name", NAMES)
def test_a_thin_script_exposes_its_modules_names(name: str) -> None:
    module = experiment_module(name)
    script = runpy.run_path(str(SCRIPTS / f"{name.replace('-', '_')}.py"))
    for attr in ("Config", "SMOKE", "main", "parser"):
        assert script[attr] is getattr(module, attr)


def test_without_a_name_it_lists_every_experiment_with_its_summary() -> None:
    result = CliRunner().invoke(main, ["experiment"])
    assert result.exit_code == 0
    rows = [line.split(maxsplit=1) for line in result.output.splitlines()[1:]]
    assert [r[0] for r in rows] == list(NAMES)
    assert all(len(r) == 2 and r[1] for r in rows)  # a summary line beside each


def test_an_unknown_experiment_is_one_line_and_a_nonzero_exit() -> None:
    result = CliRunner().invoke(main, ["experiment", "no-such-thing"])
    assert result.exit_code == 1
    assert result.output.count("\n") == 1
    assert "unknown experiment 'no-such-thing'" in result.output


def test_an_experiment_runs_with_its_own_options() -> None:
    result = CliRunner().invoke(main, ["experiment", "exact-enumeration", "--smoke"])
    assert result.exit_code == 0, result.output
    assert "world 0" in result.output


def test_its_help_names_the_command_it_was_run_as() -> None:
    result = CliRunner().invoke(main, ["experiment", "goal-bias", "--help"])
    assert result.exit_code == 0
    assert result.output.startswith("usage: csmisspec experiment goal-bias")


def test_an_output_folder_is_written_whole_and_named(tmp_path: Path) -> None:
    out = tmp_path / "rep"
    (out / "old").mkdir(parents=True)  # an entry the run does not write stays
    args = ["experiment", "repeated-feedback", "--smoke", "--out", str(out)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    written = sorted(p.name for p in out.iterdir())
    assert written == ["old", "repeated.csv", "repeated.md", "repeated.png"]
    assert f"wrote repeated.csv, repeated.md, repeated.png to {out}" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]  # no staging folder, no lock


@pytest.mark.parametrize("name", ["biases", "repeated-feedback", "beta-misspecification"])
def test_without_matplotlib_an_experiment_names_the_extra_before_any_work(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib now fails
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["experiment", name, "--smoke", "--out", str(out)])
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [result.output.strip()]
    assert "pip install 'csmisspec-theory[figures]'" in result.output
    assert list(tmp_path.iterdir()) == []
