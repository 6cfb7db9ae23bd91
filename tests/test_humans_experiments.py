"""β-misspecification's swap property and the smoke runs of the humans experiments (SPEC §6.3)."""

from __future__ import annotations

import csv
import math
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.models import BoltzmannHuman, BoltzmannRobot
from csmisspec_theory.models.expectation import expected_evaluation
from csmisspec_theory.reproduction import WorldSetup, setup_world

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


@pytest.fixture(scope="module")
def world1() -> WorldSetup:
    prior = cs.circle_prior(24)
    return setup_world("world 1", cs.paper_gridworlds()[1], prior, cs.default_theta_star(24))


betas = st.sampled_from([0.0, 0.1, 0.5, 1.0, 2.0, 7.5, math.inf])


@given(st.data(), betas, st.sampled_from([0.1, 0.5, 1.0, 3.0]))
def test_same_robot_beta_keeps_the_swap_antisymmetric(
    world1: WorldSetup, data: st.DataObject, beta_h: float, beta_r: float
) -> None:
    """For any pair, β_H and β_R (one β_R on both sides), the exact expected ΔH and regret of
    ⟨C_x, C_y⟩ and ⟨C_y, C_x⟩ negate each other, and so do their detection-free parts."""
    n = world1.problem.size
    shared = data.draw(st.integers(0, n - 1), label="shared element")
    x = np.array(data.draw(st.lists(st.booleans(), min_size=n, max_size=n), label="C_x"))
    y = np.array(data.draw(st.lists(st.booleans(), min_size=n, max_size=n), label="C_y"))
    x[shared] = y[shared] = True  # the sets intersect by construction
    r, h = np.stack([x, y]), np.stack([y, x])
    if math.isinf(beta_h):  # the optimal human: both orientations must be undetected (C9)
        choice = cs.OptimalHuman().choose(world1.values, r, h)
        assume(bool(r[np.arange(2), choice].all()))
    e = expected_evaluation(world1.problem, r, h, human_model=BoltzmannHuman(beta_h),
                            robot_model=BoltzmannRobot(beta_r))  # fmt: skip
    assert abs(e.regret[0] + e.regret[1]) <= 1e-12
    assert abs(e.entropy_change[0] + e.entropy_change[1]) <= 1e-12


@pytest.mark.parametrize(
    ("script", "outputs"),
    [
        ("beta_misspecification.py", ["beta_grid.csv", "beta_grid.md", "beta_heatmap.png"]),
        ("biases.py", ["biases.csv", "biases.md", "biases.png"]),
        ("repeated_feedback.py", ["repeated.csv", "repeated.md", "repeated.png"]),
    ],
)
def test_experiment_smoke(
    script: str, outputs: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    monkeypatch.setattr(sys, "argv", [script, "--smoke", "--out", str(out)])
    runpy.run_path(str(EXPERIMENTS / script), run_name="__main__")
    assert capsys.readouterr().out.strip()
    for name in outputs:
        assert (out / name).stat().st_size > 0
    with (out / outputs[0]).open() as f:
        rows = list(csv.DictReader(f))
    assert rows


def test_beta_baseline_is_on_both_grids_and_deterministic(tmp_path: Path) -> None:
    mod = runpy.run_path(str(EXPERIMENTS / "beta_misspecification.py"))
    config = mod["Config"](k=24, per_class=1, worlds=(0,), beta_r=(3.0,), beta_h=(math.inf,),
                           out=str(tmp_path))  # fmt: skip
    assert config.beta_r == (1.0, 3.0)
    assert config.beta_h == (1.0, math.inf)
    assert mod["grid"](config) == mod["grid"](config)
    with pytest.raises(cs.InvalidArgumentError, match="finite"):
        mod["Config"](beta_r=(math.inf,))


def test_paper_cell_of_the_beta_grid_is_the_paper_setting() -> None:
    """β_H = ∞, β_R = 1 on the grid equals run_randomized (optimal human) on the same seed."""
    from csmisspec_theory.reproduction import run_randomized

    mod = runpy.run_path(str(EXPERIMENTS / "beta_misspecification.py"))
    config = mod["Config"](k=24, per_class=2, worlds=(0, 2), beta_r=(1.0,), beta_h=(math.inf,))
    rows = {(r["class"], r["beta_h"]): r for r in mod["grid"](config)}
    prior = cs.circle_prior(24)
    setups = [setup_world(f"world {i}", cs.paper_gridworlds()[i], prior,
                          cs.default_theta_star(24)) for i in (0, 2)]  # fmt: skip
    run = run_randomized(setups, 1.0, np.random.default_rng(0), per_class=2)
    for c in ("A1", "A2", "A3", "B2", "B3"):
        row = rows[(c, math.inf)]
        assert row["mean_regret"] == pytest.approx(float(run.pooled("regret", c).mean()), abs=1e-12)
        assert row["mean_entropy_change"] == pytest.approx(
            float(run.pooled("entropy_change", c).mean()), abs=1e-12
        )
