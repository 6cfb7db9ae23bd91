"""The feedback-types experiment: its --smoke preset runs and writes its table and rows."""

from __future__ import annotations

import csv
import runpy
import sys
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


def test_feedback_types_smoke(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    out = tmp_path / "out"
    script = str(EXPERIMENTS / "feedback_types.py")
    monkeypatch.setattr(sys, "argv", [script, "--smoke", "--out", str(out)])
    runpy.run_path(script, run_name="__main__")
    printed = capsys.readouterr().out
    assert "| type | class |" in printed
    with open(out / "tuples.csv", newline="") as f:
        tuples = list(csv.DictReader(f))
    kinds = {"demonstration", "comparison", "ranking", "estop", "correction", "world_state"}
    assert {r["type"] for r in tuples} == kinds
    assert len(tuples) == 2 * len(kinds)  # the preset: 2 tuples per type, one world
    with open(out / "summary.csv", newline="") as f:
        summary = list(csv.DictReader(f))
    for kind in kinds:  # shares of each type sum to one, and N adds up to the tuples drawn
        mine = [r for r in summary if r["type"] == kind]
        assert sum(int(r["n"]) for r in mine) == sum(r["type"] == kind for r in tuples)
        assert abs(sum(float(r["share"]) for r in mine) - 1.0) < 1e-12
    assert (out / "summary.md").read_text().startswith("| type |")


def test_feedback_types_is_deterministic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    texts = []
    for name in ("a", "b"):
        script = str(EXPERIMENTS / "feedback_types.py")
        monkeypatch.setattr(sys, "argv", [script, "--smoke", "--out", str(tmp_path / name)])
        runpy.run_path(script, run_name="__main__")
        texts.append((tmp_path / name / "tuples.csv").read_bytes())
    assert texts[0] == texts[1]
