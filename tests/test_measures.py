"""Entropy change and regret (SPEC §2.5, paper Section 4.3) on finite option sets."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import csmisspec_theory as cs

REALS = st.floats(-3, 3, allow_nan=False, allow_infinity=False).map(lambda x: round(x, 4))


def _sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


@st.composite
def two_beliefs(draw: st.DrawFn) -> tuple[cs.Belief, cs.Belief, np.ndarray, np.ndarray]:
    """Two posteriors over one prior (from random sets of one option pool), a θ*, the pool."""
    n = draw(st.integers(1, 6))
    d = draw(st.integers(1, 3))
    k = draw(st.integers(1, 8))
    pool = draw(hnp.arrays(np.float64, (n, d), elements=REALS))
    prior = cs.Prior(
        draw(hnp.arrays(np.float64, (k, d), elements=REALS)),
        draw(hnp.arrays(np.float64, (k,), elements=st.floats(0.1, 3.0))),
    )
    beta = draw(st.sampled_from([0.0, 0.5, 1.0, 3.0]))
    beliefs = []
    for _ in range(2):
        rows = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
        chosen = draw(st.integers(0, len(rows) - 1))
        beliefs.append(cs.posterior(pool[rows], chosen, prior, beta))
    theta_star = draw(hnp.arrays(np.float64, (d,), elements=REALS))
    return beliefs[0], beliefs[1], theta_star, pool


@given(two_beliefs())
def test_entropy_change_is_exactly_antisymmetric(case) -> None:
    b_h, b_r, _, _ = case
    assert cs.entropy_change(b_h, b_r) == -cs.entropy_change(b_r, b_h)
    assert cs.entropy_change(b_h, b_h) == 0.0
    assert cs.entropy_change(b_h, b_r) == b_h.entropy() - b_r.entropy()


@given(two_beliefs())
def test_regret_is_exactly_antisymmetric(case) -> None:
    b_h, b_r, theta_star, pool = case
    plan = cs.choice_planner(pool)
    assert cs.regret(b_h, b_r, theta_star, plan) == -cs.regret(b_r, b_h, theta_star, plan)
    assert cs.regret(b_h, b_h, theta_star, plan) == 0.0


@given(two_beliefs())
def test_regret_is_the_difference_of_true_returns_of_the_mean_plans(case) -> None:
    """Regret = θ*·φ(best option for θ̄_H) − θ*·φ(best option for θ̄_R), away from near ties."""
    b_h, b_r, theta_star, pool = case
    returns = []
    for b in (b_h, b_r):
        mean = sum(p * th for p, th in zip(b.probs, b.thetas, strict=True))
        values = [float(np.dot(mean, phi)) for phi in pool]
        ranked = sorted(values, reverse=True)
        if len(ranked) > 1 and ranked[0] - ranked[1] < 1e-6:
            return  # a near tie: the tie rule is pinned by the hand examples
        returns.append(float(np.dot(theta_star, pool[values.index(ranked[0])])))
    got = cs.regret(b_h, b_r, theta_star, cs.choice_planner(pool))
    assert math.isclose(got, returns[0] - returns[1], rel_tol=0, abs_tol=1e-12)


def test_regret_worst_case_hand_example() -> None:
    """One-dimensional θ ∈ {1, −1}, θ* = 1, options φ ∈ {−1, 0, 1, 2}.

    ``C_H = {0, 1}``, the optimal human picks φ = 1: ``B_H = (σ(β), σ(−β))``, ``θ̄_H > 0``, the
    robot plans φ = 2, return 2. ``C_R = {1, 2}`` (c_H is now the worst of C_R):
    ``B_R = (σ(−β), σ(β))``, ``θ̄_R < 0``, the robot plans φ = −1, return −1. Regret 3. The
    tuple is B3.
    """
    options = np.array([[-1.0], [0.0], [1.0], [2.0]])
    prior = cs.Prior([[1.0], [-1.0]])
    beta = 1.0
    b_h = cs.posterior(options[[1, 2]], 1, prior, beta)
    b_r = cs.posterior(options[[2, 3]], 0, prior, beta)
    np.testing.assert_allclose(b_h.probs, [_sigmoid(beta), _sigmoid(-beta)], atol=1e-15)
    np.testing.assert_allclose(b_r.probs, [_sigmoid(-beta), _sigmoid(beta)], atol=1e-15)
    plan = cs.choice_planner(options)
    assert cs.regret(b_h, b_r, [1.0], plan) == 3.0
    assert cs.regret(b_r, b_h, [1.0], plan) == -3.0
    assert abs(cs.entropy_change(b_h, b_r)) < 1e-15  # mirror-image beliefs
    v = {-1.0: -1.0, 0.0: 0.0, 1.0: 1.0, 2.0: 2.0}
    c = cs.classify([1.0, 2.0], [0.0, 1.0], v)
    assert (str(c.code), c.human_choice) == ("B3", 1.0)


def test_regret_with_an_uninformed_robot_hand_example() -> None:
    """``C_R = {φ = 1}`` alone: the likelihood is 1 for every θ, so ``B_R`` is the prior and
    ``θ̄_R = 0``; every option ties at 0 and the planner takes the first (φ = −1): return −1.
    ``B_H`` as above plans φ = 2: regret 3. Entropy change ``H(σ(1)) − ln 2 < 0``."""
    options = np.array([[-1.0], [0.0], [1.0], [2.0]])
    prior = cs.Prior([[1.0], [-1.0]])
    b_h = cs.posterior(options[[1, 2]], 1, prior, 1.0)
    b_r = cs.posterior(options[[2]], 0, prior, 1.0)
    assert b_r.probs.tolist() == [0.5, 0.5]
    assert b_r.mean().tolist() == [0.0]
    assert cs.regret(b_h, b_r, [1.0], cs.choice_planner(options)) == 3.0
    s = _sigmoid(1.0)
    want = -(s * math.log(s) + (1 - s) * math.log(1 - s)) - math.log(2.0)
    assert math.isclose(cs.entropy_change(b_h, b_r), want, rel_tol=1e-12)
    assert cs.entropy_change(b_h, b_r) < 0


def test_regret_with_prior_beliefs_hand_example() -> None:
    """β = 0 beliefs are the priors: means (0.8, 0.2) and (0.3, 0.7) over θ ∈ {e₁, e₂}."""
    thetas = [[1.0, 0.0], [0.0, 1.0]]
    b_h = cs.posterior([[0.0, 0.0]], 0, cs.Prior(thetas, [0.8, 0.2]), 0.0)
    b_r = cs.posterior([[0.0, 0.0]], 0, cs.Prior(thetas, [0.3, 0.7]), 0.0)
    plan = cs.choice_planner([[1.0, 0.0], [0.0, 1.0]])
    # θ̄_H = (0.8, 0.2) plans (1, 0); θ̄_R = (0.3, 0.7) plans (0, 1).
    assert cs.regret(b_h, b_r, [1.0, 0.0], plan) == 1.0
    assert cs.regret(b_h, b_r, [0.0, 1.0], plan) == -1.0
    assert cs.regret(b_h, b_r, [2.0, 5.0], plan) == -3.0


def test_choice_planner_takes_the_first_option_within_1e_9() -> None:
    plan = cs.choice_planner([[1.0, 0.0], [0.0, 1.0], [0.0, 2.0]])
    assert plan(np.array([1.0, 0.0])).tolist() == [1.0, 0.0]
    assert plan(np.array([0.0, 1.0])).tolist() == [0.0, 2.0]
    # Option 0 scores 1, option 1 scores 1 + 5e-10 (a tie within 1e-9) or 1 + 2e-9 (no tie).
    plan2 = cs.choice_planner([[1.0, 0.0], [0.0, 1.0]])
    assert plan2(np.array([1.0, 1.0 + 5e-10])).tolist() == [1.0, 0.0]
    assert plan2(np.array([1.0, 1.0 + 2e-9])).tolist() == [0.0, 1.0]


def test_choice_planner_returns_a_copy() -> None:
    options = np.array([[1.0, 0.0]])
    out = cs.choice_planner(options)(np.array([1.0, 0.0]))
    out[0] = 7.0
    assert cs.choice_planner(options)(np.array([1.0, 0.0])).tolist() == [1.0, 0.0]


@pytest.mark.parametrize(
    ("theta", "phi", "want"),
    [([1.0, -2.0], [3.0, 1.0], 1.0), ([0.5], [4.0], 2.0), ([-1.0, 0.0, 2.0], [1.0, 9.0, 1.0], 1.0)],
)
def test_true_return_is_the_dot_product(theta, phi, want) -> None:
    assert cs.true_return(theta, phi) == want


def test_non_finite_true_parameters_are_an_error_not_a_silent_nan() -> None:
    """SPEC §2.3: non-finite parameters are a clear error, never a silent NaN."""
    prior = cs.Prior([[1.0], [-1.0]])
    b = cs.posterior([[0.0], [1.0]], 1, prior)
    plan = cs.choice_planner([[0.0], [1.0]])
    with pytest.raises(cs.InvalidArgumentError, match="finite"):
        cs.true_return([math.nan], [1.0])
    with pytest.raises(cs.InvalidArgumentError, match="finite"):
        cs.regret(b, b, [math.inf], plan)
