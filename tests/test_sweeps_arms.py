"""Sweeps over robot arms: the ``arm`` factor (SPEC §6.5 and §6.4, robust inference).

An arm swaps the robot model (the paper's Boltzmann robot on ``C_R``, independent availability,
its marginal over ``p``) and, with ``+cvar``, the planner of ``B_R``; ``B_H`` and the reference
plan stay the paper's. Each row is checked against the pipeline called directly with that
robot, as ``experiments/robust_inference.py`` does.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import csmisspec_theory as cs
from csmisspec_theory.core.pipeline import evaluate
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.models import (
    AvailabilityRobot,
    BoltzmannHuman,
    BoltzmannRobot,
    CVaRPlanner,
    MarginalAvailabilityRobot,
    OptimalHuman,
)
from csmisspec_theory.models.expectation import expected_evaluation
from csmisspec_theory.reproduction import setup_world
from csmisspec_theory.sweeps import (
    SweepConfig,
    load_results,
    parse_config,
    result_masks,
    run_sweep,
)
from csmisspec_theory.sweeps.config import ARMS
from csmisspec_theory.worlds.gridworld import theta_star_at

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

TOL = 1e-9


@pytest.fixture(scope="module")
def rows(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """World 0, A1 and B3, β_R = 1, β_H ∈ {inf, 2}, every arm, K = 12, 3 tuples a cell."""
    out = tmp_path_factory.mktemp("arms") / "out"
    cfg = SweepConfig(
        worlds=(0,), classes=("A1", "B3"), betas=(1.0,), betas_h=(math.inf, 2.0), arms=ARMS,
        ks=(12,), tuples=3, tuples_per_task=3, output=str(out),
    )  # fmt: skip
    run = run_sweep(cfg, workers=0, progress="none")
    assert (run.computed, run.rows) == (2 * 2 * len(ARMS), 2 * 2 * len(ARMS) * 3)
    return load_results(out)


@pytest.fixture(scope="module")
def setup() -> Any:
    prior = cs.circle_prior(12)
    return setup_world("world 0", cs.paper_gridworlds()[0], prior, theta_star_at(prior))


def _direct(setup: Any, arm: str, beta_h: float, r: np.ndarray, h: np.ndarray) -> Any:
    """The arm by hand: its robot and planner, the paper's B_H, the pipeline called directly."""
    inference, _, planning = arm.partition("+")
    model = {
        "paper": BoltzmannRobot(1.0),
        "availability": AvailabilityRobot(0.9, 1.0),
        "marginal": MarginalAvailabilityRobot((0.5, 0.7, 0.9, 1.0), beta=1.0),
    }[inference]
    problem = setup.problem
    if planning:
        planner = CVaRPlanner(setup.features, alpha=0.25, lam=0.5, plans=setup.master)
        problem = dataclasses.replace(problem, planner=planner)
    kw: dict[str, Any] = {"robot_model": model, "reference_model": BoltzmannRobot(1.0)}
    if math.isinf(beta_h):
        return evaluate(problem, r, h, human_model=OptimalHuman(TOL), tol=TOL, **kw)
    return expected_evaluation(problem, r, h, human_model=BoltzmannHuman(beta_h), **kw)


@pytest.mark.parametrize("beta_h", [math.inf, 2.0])
@pytest.mark.parametrize("arm", ARMS)
def test_an_arm_row_is_the_pipeline_with_that_robot(
    rows: Any, setup: Any, arm: str, beta_h: float
) -> None:
    """Entropies and the robot's return from the arm; the reference return and regret from the
    paper's plan on B_H (``experiments/robust_inference.py``'s convention)."""
    part = rows[(rows["arm"] == arm) & (rows["beta_h"] == beta_h)].sort_values(
        ["class", "tuple_id"]
    )
    r, h = result_masks(part, len(setup.master))
    got = _direct(setup, arm, beta_h, r, h)
    paper = _direct(setup, "paper", beta_h, r, h)
    for name in ("entropy_h", "entropy_r", "entropy_change", "return_r"):
        np.testing.assert_allclose(part[name], getattr(got, name), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(part["return_h"], paper.return_h, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(part["regret"], paper.return_h - got.return_r, atol=1e-9)


def test_every_arm_evaluates_the_same_tuples_and_they_differ(rows: Any) -> None:
    keys = ["beta_h", "class", "tuple_id"]
    parts = {a: rows[rows["arm"] == a].sort_values(keys).reset_index(drop=True) for a in ARMS}
    for a in ARMS[1:]:
        assert (parts[a]["robot"] == parts["paper"]["robot"]).all()
        assert (parts[a]["human"] == parts["paper"]["human"]).all()
        # B_H is the paper's in every arm.
        np.testing.assert_array_equal(parts[a]["entropy_h"], parts["paper"]["entropy_h"])
    assert not np.array_equal(parts["availability"]["entropy_r"], parts["paper"]["entropy_r"])


def test_arm_config_errors() -> None:
    assert SweepConfig().arms == ("paper",)
    assert parse_config({"grid": {"arm": ["paper", "marginal+cvar"]}}).arms == (
        "paper",
        "marginal+cvar",
    )
    with pytest.raises(InvalidArgumentError, match=r"grid.arm\[0\] must be one of paper"):
        parse_config({"grid": {"arm": ["robust"]}})
    with pytest.raises(InvalidArgumentError, match=r"robust arms .* need a finite grid\.beta"):
        SweepConfig(betas=(math.inf,), arms=("availability",))
    assert SweepConfig(betas=(math.inf,), arms=("paper+cvar",)).arms == ("paper+cvar",)


def test_the_paper_arm_is_the_default_sweep(tmp_path: Path) -> None:
    """Naming the paper arm changes nothing but the grid: the same rows as the default."""
    base: dict[str, Any] = {"worlds": (1,), "classes": ("A3",), "ks": (12,), "tuples": 2,
                            "tuples_per_task": 2}  # fmt: skip
    run_sweep(SweepConfig(**base, output=str(tmp_path / "a")), workers=0, progress="none")
    run_sweep(SweepConfig(**base, arms=("paper", "availability"), output=str(tmp_path / "b")),
              workers=0, progress="none")  # fmt: skip
    a = load_results(tmp_path / "a")
    b = load_results(tmp_path / "b")
    b = b[b["arm"] == "paper"].reset_index(drop=True)
    for col in a.columns:
        if col == "task":
            continue
        x, y = a[col].to_numpy(), b[col].to_numpy()
        assert (x == y).all() if x.dtype.kind != "f" else np.array_equal(x, y), col
