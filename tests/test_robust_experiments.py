"""Smoke runs of the robust-inference and detection experiments (their --smoke presets)."""

from __future__ import annotations

import csv
import runpy
import sys
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


def _run(script: str, out: Path, monkeypatch: pytest.MonkeyPatch) -> list[dict[str, str]]:
    monkeypatch.setattr(sys, "argv", [script, "--smoke", "--out", str(out)])
    runpy.run_path(str(EXPERIMENTS / script), run_name="__main__")
    stem = script.removesuffix(".py")
    assert (out / f"{stem}.md").read_text().startswith("#")
    with (out / f"{stem}.csv").open() as f:
        return list(csv.DictReader(f))


def test_robust_inference_smoke(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    rows = _run("robust_inference.py", tmp_path, monkeypatch)
    assert "| B3 | robust + CVaR |" in capsys.readouterr().out
    # Five classes × five arms, every arm over the same tuples of a class.
    assert len(rows) == 25
    for c in ("A1", "A2", "A3", "B2", "B3"):
        sizes = {r["n"] for r in rows if r["class"] == c}
        assert sizes == {"4.0"}  # 2 tuples per class and world, 2 worlds


def test_detection_smoke_a_classes_are_undetectable(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    rows = _run("detection.py", tmp_path, monkeypatch)
    assert len(rows) == 10
    # In A1-A3 the optimal human's choice is the best of C_R, so each trial's observations are
    # its correct twin's: every score ties and the AUC is exactly 1/2 (a theorem, not chance).
    for r in rows:
        if r["class"].startswith("A"):
            assert float(r["auc log BF"]) == 0.5
            assert float(r["auc PPC"]) == 0.5
            assert float(r["tied"]) == 1.0


def test_bad_option_exits_with_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.setattr(sys, "argv", ["robust_inference.py", "--smoke", "--alpha", "0",
                                      "--out", str(tmp_path)])  # fmt: skip
    with pytest.raises(SystemExit) as exc:
        runpy.run_path(str(EXPERIMENTS / "robust_inference.py"), run_name="__main__")
    assert exc.value.code == 2
    assert "alpha must be a number in (0, 1]" in capsys.readouterr().err
