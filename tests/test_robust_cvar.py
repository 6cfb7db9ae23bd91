"""The CVaR planner (SPEC §6.4): mean limits and brute force over tiny candidate sets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from csmisspec_theory.core.inference import Prior
from csmisspec_theory.core.measures import BeliefPlanner, ChoicePlanner
from csmisspec_theory.core.pipeline import ChoiceProblem, evaluate
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.models import BoltzmannRobot, CVaRPlanner, OptimalHuman
from csmisspec_theory.models.cvar import cvar


@st.composite
def planning_cases(draw):
    k, n, d = draw(st.integers(1, 5)), draw(st.integers(1, 5)), draw(st.integers(1, 3))
    ints = st.integers(-4, 4)  # small integers: sums are exact, ties are real ties
    thetas = np.array(draw(st.lists(ints, min_size=k * d, max_size=k * d)), float).reshape(k, d)
    feats = np.array(draw(st.lists(ints, min_size=n * d, max_size=n * d)), float).reshape(n, d)
    raw = np.array(draw(st.lists(st.integers(0, 8), min_size=k, max_size=k)), float) + 1e-3
    return thetas, feats, raw / raw.sum()


def brute_cvar(returns: np.ndarray, probs: np.ndarray, alpha: float) -> float:
    """CVaR as the optimum of its dual LP over the atoms: min over weights q ≤ p/α, Σq = 1."""
    # Expand the distribution into atoms of mass 1/L on a fine common grid when exact: instead
    # use the definition sup_t { t − E[(t − r)^+] / α }, maximised over the atoms t = r_k.
    best = -np.inf
    for t in returns:
        best = max(best, t - float(np.sum(probs * np.maximum(t - returns, 0.0))) / alpha)
    return best


@given(planning_cases(), st.sampled_from([0.1, 0.25, 0.5, 0.8, 1.0]))
def test_cvar_equals_the_rockafellar_uryasev_form(case, alpha: float) -> None:
    thetas, feats, probs = case
    returns = thetas @ feats.T
    ours = cvar(returns, probs[None, :], alpha)[0]
    for j in range(feats.shape[0]):
        assert ours[j] == pytest.approx(brute_cvar(returns[:, j], probs, alpha), abs=1e-9)


@given(planning_cases(), st.sampled_from([0.1, 0.5, 1.0]), st.sampled_from([0.0, 0.3, 0.7]))
def test_plan_is_the_brute_force_argmax_with_first_tie(case, alpha: float, lam: float) -> None:
    thetas, feats, probs = case
    returns = thetas @ feats.T
    scores = [
        lam * float(probs @ returns[:, j]) + (1 - lam) * brute_cvar(returns[:, j], probs, alpha)
        for j in range(feats.shape[0])
    ]
    top = max(scores)
    expected = next(j for j, s in enumerate(scores) if s >= top - 1e-9 + 1e-12)
    plans, chosen = CVaRPlanner(feats, alpha=alpha, lam=lam).plan_beliefs(probs[None], thetas)
    # Scores within rounding of the tie tolerance are ambiguous; the pick must be a maximiser.
    assert scores[plans[0]] >= top - 1e-9 - 1e-12
    if all(abs(s - top) > 1e-6 or s == top for s in scores):
        assert plans[0] == expected
    assert np.array_equal(chosen[0], feats[plans[0]])


@given(planning_cases(), st.sampled_from([0.1, 0.5, 1.0]))
def test_lambda_one_is_the_mean_planner(case, alpha: float) -> None:
    thetas, feats, probs = case
    ours, _ = CVaRPlanner(feats, alpha=alpha, lam=1.0).plan_beliefs(probs[None], thetas)
    mean_plan, _ = ChoicePlanner(feats).plan((probs @ thetas)[None, :])
    expected_scores = (probs @ thetas) @ feats.T
    # Same maximisers; the same first one unless rounding separates near-ties.
    assert expected_scores[ours[0]] >= expected_scores.max() - 1e-9 - 1e-12
    assert expected_scores[mean_plan[0]] >= expected_scores.max() - 1e-9 - 1e-12


@given(planning_cases(), st.sampled_from([0.0, 0.4]))
def test_alpha_one_is_the_mean(case, lam: float) -> None:
    thetas, feats, probs = case
    returns = thetas @ feats.T
    planner = CVaRPlanner(feats, alpha=1.0, lam=lam)
    np.testing.assert_allclose(planner.scores(probs[None], thetas)[0], probs @ returns, atol=1e-12)


def test_cvar_hand_value_splits_the_boundary_atom() -> None:
    # Returns 0 (p 0.2) and 10 (p 0.8); α = 0.3 takes 0.2 at 0 and 0.1 at 10: 1 / 0.3.
    assert cvar([[0.0], [10.0]], [[0.2, 0.8]], 0.3)[0, 0] == pytest.approx(10 / 3, abs=1e-12)


def test_cvar_planner_runs_through_the_pipeline() -> None:
    options = [[1.0, 1.0], [3.0, -2.0], [0.0, 0.0]]
    prior = Prior([[1.0, 0.0], [0.0, 1.0]])
    planner = CVaRPlanner(options, alpha=0.02, lam=0.0)
    assert isinstance(planner, BeliefPlanner)
    problem = ChoiceProblem.linear(options, prior, [1.0, 0.0], planner)
    full = np.ones((1, 3), dtype=bool)
    batch = evaluate(problem, full, full, human_model=OptimalHuman(),
                     robot_model=BoltzmannRobot())  # fmt: skip
    # The human picks option 1 (return 3 under θ*). By hand, B = (e^3/(e + e^3 + 1),
    # e^-2/(e + e^-2 + 1)) normalised = (0.960, 0.040): the worst 2 % is the atom θ_1, where
    # the safe option 0 (1) beats the gamble (−2) and option 2 (0): plan 0, return 1.
    assert batch.plans[int(batch.plan_r[0])] == 0
    assert float(batch.return_r[0]) == 1.0
    # The mean planner (λ = 1) takes the gamble: θ̄ · φ = 0.96·3 − 0.04·2 > 1.
    mean = evaluate(dataclasses.replace(problem, planner=CVaRPlanner(options, lam=1.0)), full,
                    full, human_model=OptimalHuman(), robot_model=BoltzmannRobot())  # fmt: skip
    assert mean.plans[int(mean.plan_r[0])] == 1


@pytest.mark.parametrize(("alpha", "lam"), [(0.0, 0.5), (1.5, 0.5), (0.5, -0.1), (0.5, 2.0)])
def test_bad_alpha_or_lambda(alpha: float, lam: float) -> None:
    with pytest.raises(InvalidArgumentError):
        CVaRPlanner([[1.0]], alpha=alpha, lam=lam)
