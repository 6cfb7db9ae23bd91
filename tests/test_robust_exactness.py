"""Exactness promises of the robust models (issue 22, item 5).

* ``cvar`` is exact for every ``α ∈ (0, 1]``, subnormal ``α`` included: below the worst atom's
  probability it is that atom's return, bit for bit.
* ``CandidateSetsRobot([C_R])`` and ``AvailabilityRobot(1.0)`` give ``BoltzmannRobot``'s
  posterior bit for bit at every ``β``, ``β = 0`` included (there the posterior is the prior).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from csmisspec_theory.core.inference import Prior
from csmisspec_theory.models import AvailabilityRobot, BoltzmannRobot, CandidateSetsRobot
from csmisspec_theory.models.cvar import cvar

_TINY = st.sampled_from([5e-324, 1e-320, 2.2250738585072014e-308, 1e-300, 1e-30, 1e-12])


@given(
    returns=arrays(
        np.float64, st.tuples(st.integers(1, 6), st.integers(1, 4)), elements=st.floats(-1e6, 1e6)
    ),
    seed=st.integers(0, 2**32 - 1),
    alpha=_TINY,
)
def test_cvar_at_a_tiny_alpha_is_the_worst_return_exactly(
    returns: np.ndarray, seed: int, alpha: float
) -> None:
    K = returns.shape[0]
    probs = np.random.default_rng(seed).dirichlet(np.ones(K))[None, :]
    probs = np.maximum(probs, 1e-6)
    probs /= probs.sum()
    # every atom has probability >= 1e-7 > alpha: the worst alpha-fraction is the worst atom
    got = cvar(returns, probs, alpha)
    np.testing.assert_array_equal(got[0], returns.min(axis=0))


def test_cvar_of_the_issue_example() -> None:
    assert cvar([[0.79301881]], [[1.0]], 5e-324).tolist() == [[0.79301881]]


@given(alpha=st.floats(1e-9, 1.0))
def test_cvar_is_the_integral_of_the_quantile_function(alpha: float) -> None:
    # returns 0, 10, 20 with probabilities 0.2, 0.3, 0.5: CVaR_α = (1/α) ∫_0^α q(u) du
    r, p = np.array([[0.0], [10.0], [20.0]]), np.array([[0.2, 0.3, 0.5]])
    cuts = np.array([0.0, 0.2, 0.5, 1.0])
    integral = sum(
        v * max(0.0, min(alpha, hi) - lo)
        for v, lo, hi in zip([0, 10, 20], cuts[:-1], cuts[1:], strict=True)
    )
    np.testing.assert_allclose(cvar(r, p, alpha)[0, 0], integral / alpha, rtol=1e-12, atol=1e-12)


@given(
    values=arrays(np.float64, (3, 4), elements=st.floats(-5, 5)),
    weights=arrays(np.float64, 3, elements=st.floats(0.01, 1)),
    chosen=st.integers(0, 3),
    beta=st.sampled_from([0.0, 0.5, 1.0, 3.0]),
)
def test_robust_robots_reduce_to_the_paper_robot_bit_for_bit(
    values: np.ndarray, weights: np.ndarray, chosen: int, beta: float
) -> None:
    prior = Prior([[1.0], [-1.0], [0.3]], weights)
    members = np.array([[True, True, False, True]])
    members[0, chosen] = True
    c = np.array([chosen])
    paper = BoltzmannRobot(beta).beliefs(values, members, c, prior).probs
    for robot in (CandidateSetsRobot(members, beta=beta), AvailabilityRobot(1.0, beta)):
        np.testing.assert_array_equal(robot.beliefs(values, members, c, prior).probs, paper)
    if beta == 0.0:
        np.testing.assert_array_equal(paper[0], prior.weights)
