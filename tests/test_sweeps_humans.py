"""Sweeps with a Boltzmann human: the ``beta_h`` factor (SPEC §6.5, β_H beside β_R).

``beta_h = inf`` is the paper's optimal human (the rows of the sweep without the factor); a
finite ``β_H`` gives rows of exact expectations over the human's choice given ``c ∈ C_R``,
checked here against a brute-force sum over the choices, each evaluated on its own.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import csmisspec_theory as cs
from csmisspec_theory.core.pipeline import evaluate
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.models import BoltzmannRobot
from csmisspec_theory.models.humans import GivenChoices
from csmisspec_theory.reproduction import evaluate_setup, setup_world
from csmisspec_theory.sweeps import (
    SweepConfig,
    load_results,
    parse_config,
    plan_tasks,
    result_masks,
    run_sweep,
)
from csmisspec_theory.worlds.gridworld import theta_star_at

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

BETAS_H = (math.inf, 0.5, 4.0)


def config(out: Path, **kw: Any) -> SweepConfig:
    """World 0, three classes, β_R = 1, β_H ∈ {inf, 0.5, 4}, K = 12, 4 tuples a cell."""
    args: dict[str, Any] = {
        "worlds": (0,),
        "classes": ("A1", "B2", "B3"),
        "betas": (1.0,),
        "betas_h": BETAS_H,
        "ks": (12,),
        "tuples": 4,
        "tuples_per_task": 4,
        "output": str(out),
    }
    args.update(kw)
    return SweepConfig(**args)


@pytest.fixture(scope="module")
def rows(tmp_path_factory: pytest.TempPathFactory) -> Any:
    out = tmp_path_factory.mktemp("humans") / "out"
    run = run_sweep(config(out), workers=0, progress="none")
    assert (run.computed, run.remaining, run.rows) == (9, 0, 36)
    return load_results(out)


@pytest.fixture(scope="module")
def setup() -> Any:
    prior = cs.circle_prior(12)
    return setup_world("world 0", cs.paper_gridworlds()[0], prior, theta_star_at(prior))


def test_every_beta_h_evaluates_the_same_tuples(rows: Any) -> None:
    """The draw is keyed by world, class, K, seed and chunk: β_H changes the human, not the
    tuples, so the levels compare on the same tuples."""
    keys = ["class", "tuple_id"]
    levels = [rows[rows["beta_h"] == b].sort_values(keys).reset_index(drop=True) for b in BETAS_H]
    for other in levels[1:]:
        assert (other["robot"] == levels[0]["robot"]).all()
        assert (other["human"] == levels[0]["human"]).all()
    assert not np.array_equal(levels[1]["regret"], levels[2]["regret"])


def test_the_optimal_human_rows_are_the_paper_setting(rows: Any, setup: Any) -> None:
    part = rows[rows["beta_h"] == math.inf]
    r, h = result_masks(part, len(setup.master))
    res = evaluate_setup(setup, r, h, 1.0, keep_probs=False)
    np.testing.assert_array_equal(res.regret, part["regret"].to_numpy())
    np.testing.assert_array_equal(res.entropy_change, part["entropy_change"].to_numpy())
    np.testing.assert_array_equal(res.human_choice, part["human_choice"].to_numpy())
    assert (part["detection"] == 0.0).all()


def test_a_boltzmann_human_row_is_the_sum_over_its_choices(rows: Any, setup: Any) -> None:
    """By brute force: P(c | C_H) ∝ exp(β_H θ*·φ(c)) over C_H; detection is the mass outside
    C_R; each measure is the sum over c ∈ C_R ∩ C_H of P(c | c ∈ C_R) times the pipeline's
    value for the human who chose c (one evaluation per choice)."""
    values = np.asarray(setup.values, dtype=np.float64)
    checked = 0
    for beta_h in BETAS_H[1:]:
        part = rows[rows["beta_h"] == beta_h]
        r, h = result_masks(part, len(setup.master))
        assert (part["human_choice"] == -1).all()
        for i in range(len(part)):
            options = np.flatnonzero(h[i])
            weights = np.exp(beta_h * (values[options] - values[options].max()))
            p = dict(zip(options.tolist(), weights / weights.sum(), strict=True))
            kept = [c for c in options.tolist() if r[i, c]]
            detection = sum(p[c] for c in options.tolist() if not r[i, c])
            expected = {"regret": 0.0, "entropy_change": 0.0, "return_r": 0.0}
            for c in kept:
                one = evaluate(setup.problem, r[i : i + 1], h[i : i + 1],
                               human_model=GivenChoices(c), robot_model=BoltzmannRobot(1.0),
                               keep_probs=False)  # fmt: skip
                for name in expected:
                    expected[name] += p[c] / (1.0 - detection) * float(getattr(one, name)[0])
            row = part.iloc[i]
            assert row["detection"] == pytest.approx(detection, abs=1e-12)
            for name, value in expected.items():
                assert row[name] == pytest.approx(value, rel=1e-9, abs=1e-9), name
            checked += 1
    assert checked == 24


def test_a_noisy_human_is_detected_exactly_where_its_set_leaves_the_robots(rows: Any) -> None:
    """In B2 the robot's set contains the human's (C_R ⊋ C_H): a Boltzmann human is never
    detected. In A1 (C_R ⊊ C_H) and B3 (intersecting) part of C_H lies outside C_R, and a finite
    β_H gives every option positive mass: every tuple is detected with positive probability."""
    noisy = rows[np.isfinite(rows["beta_h"])]
    assert (noisy.loc[noisy["class"] == "B2", "detection"] == 0.0).all()
    for cls in ("A1", "B3"):
        assert (noisy.loc[noisy["class"] == cls, "detection"] > 0.0).all()


def test_beta_h_in_a_config_file_and_its_errors() -> None:
    cfg = parse_config({"grid": {"beta_h": [math.inf, 2.0]}})
    assert cfg.betas_h == (math.inf, 2.0)
    assert SweepConfig().betas_h == (math.inf,)
    assert {t.beta_h for t in plan_tasks(cfg)} == {math.inf, 2.0}
    with pytest.raises(InvalidArgumentError, match=r"grid.beta_h\[0\] must be a non-negative"):
        parse_config({"grid": {"beta_h": [-1.0]}})
    with pytest.raises(InvalidTypeError, match=r"grid.beta_h\[0\] must be a real"):
        parse_config({"grid": {"beta_h": ["x"]}})
    assert SweepConfig(betas_h=(2.0,)).config_hash != SweepConfig().config_hash
