"""The symmetry theorem and the worst case, as properties on random gridworlds (issue 5).

Each test draws a random world, computes its master set under a small circle prior, draws
tuples of a class from the master set with the package's class-conditional samplers, and
evaluates them with the public ``evaluate_pairs``.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, event, given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.strategies import gridworlds

K = 16
PRIOR = cs.circle_prior(K)
THETA_STAR = cs.default_theta_star(K)
worlds = gridworlds(min_rows=2, max_rows=5, min_cols=2, max_cols=5, min_horizon=2, max_horizon=7)


def _master(world: cs.Gridworld) -> tuple[list[cs.Trajectory], np.ndarray]:
    master = cs.master_choice_set(world, PRIOR)
    values = np.array([t.return_under(THETA_STAR) for t in master])
    return master, values


def _draw(values: np.ndarray, code: str, size: int, seed: int, **kw: object):
    try:
        return cs.sample_tuples(values, code, size, np.random.default_rng(seed), **kw)
    except cs.ImpossibleRequestError:
        return None


@given(world=worlds, seed=st.integers(0, 2**32 - 1), beta=st.sampled_from([0.5, 1.0, 4.0]))
def test_symmetric_a1_a2_mixture_has_exactly_zero_expected_regret(world, seed, beta) -> None:
    """Theorem 1: D uniform on A1 tuples and their swaps (A2). An optimal human picks the same
    choice from both sets of a pair, so regret is exactly anti-symmetric and E_D = 0.0."""
    master, values = _master(world)
    a1 = _draw(values, "A1", 2, seed)
    assume(a1 is not None)
    support = [*a1, *[cs.swap(p) for p in a1]]
    evals = cs.evaluate_pairs(world, master, support, THETA_STAR, PRIOR, beta)
    regret = {p: e.regret for p, e in zip(support, evals, strict=True)}
    dh = {p: e.entropy_change for p, e in zip(support, evals, strict=True)}
    for p in a1:
        assert regret[cs.swap(p)] == -regret[p]
        assert dh[cs.swap(p)] == -dh[p]  # the A1/A2 mirror in entropy change
    d = cs.SymmetricDistribution.closure(a1)
    assert d.expectation(lambda x, y: regret[(x, y)]) == 0.0
    assert d.expectation(lambda x, y: dh[(x, y)]) == 0.0
    codes = {str(e.classification.code) for e in evals}
    assert codes <= {"A1", "A2"}


@given(world=worlds, seed=st.integers(0, 2**32 - 1))
def test_symmetric_a3_mixture_has_exactly_zero_expected_regret(world, seed) -> None:
    """Claim C9: A3 tuples in swap-closed halves; both orientations are A3 (non-DETECTABLE),
    so the optimal human's choice is the same and the mixture's expected regret is 0.0."""
    master, values = _master(world)
    a3 = _draw(values, "A3", 2, seed, symmetric=True)
    assume(a3 is not None)
    evals = cs.evaluate_pairs(world, master, a3, THETA_STAR, PRIOR, 1.0)
    assert all(str(e.classification.code) == "A3" for e in evals)
    assert evals[0].human_choice == evals[1].human_choice
    regret = {p: e.regret for p, e in zip(a3, evals, strict=True)}
    assert cs.SymmetricDistribution(a3).expectation(lambda x, y: regret[(x, y)]) == 0.0


@given(
    world=worlds,
    seed=st.integers(0, 2**32 - 1),
    code=st.sampled_from(["A1", "A2", "A3", "B2", "B3"]),
)
def test_worst_human_choice_only_in_b3_and_large_beta_abandons_theta_star(
    world, seed, code
) -> None:
    """Paper §6.2 and claim C7: if c_H is strictly the worst element of C_R (|C_R| ≥ 2) and
    |C_H| ≥ 2, the tuple is B3. Then as β → ∞ the misspecified belief's mass on θ* falls
    below the correct belief's: under θ*, c_H is optimal in C_H but the worst option in C_R.
    (The paper's proviso |C_H| ≥ 2 matters: B2 with C_H = {c_H} can have c_H worst.)"""
    master, values = _master(world)
    pairs = _draw(values, code, 1, seed)
    assume(pairs is not None)
    robot, human = pairs[0]
    ev = cs.evaluate_pairs(world, master, [(robot, human)], THETA_STAR, PRIOR, 1.0)[0]
    c = ev.human_choice_index
    others = [values[j] for j in robot if j != c]
    worst = len(robot) >= 2 and values[c] < min(others) - 1e-9
    if worst and len(human) >= 2:
        assert code == "B3"
        # In the β → ∞ limit: θ* makes c_H a strict non-maximiser of C_R, so B_R(θ*) = 0,
        # while c_H maximises θ* over C_H, so B_H(θ*) > 0.
        inf = cs.evaluate_pairs(world, master, [(robot, human)], THETA_STAR, PRIOR, math.inf)[0]
        k = cs.default_theta_star_index(K)
        assert inf.belief_r.probs[k] == 0.0
        assert inf.belief_h.probs[k] > 0.0
        event("c_H worst in C_R (B3)")


def test_worst_case_b3_instances_exist_in_a_paper_world_and_abandon_theta_star() -> None:
    """The random-grid property above only asserts when a worst case is drawn; here one is
    found deterministically (paper world 0, K = 72, fixed seed) and checked the same way."""
    prior = cs.circle_prior(72)
    theta_star = cs.default_theta_star(72)
    k = cs.default_theta_star_index(72)
    world = cs.paper_gridworlds()[0]
    master = cs.master_choice_set(world, prior)
    values = np.array([t.return_under(theta_star) for t in master])
    pairs = cs.sample_tuples(values, "B3", 200, np.random.default_rng(0))
    worst = [
        (r, h)
        for r, h in pairs
        if len(h) >= 2
        and (c := max(h, key=lambda j: values[j])) in r
        and all(values[c] < values[j] - 1e-9 for j in r if j != c)
    ]
    assert worst, "no B3 tuple with a worst c_H among 200 draws"
    evals = cs.evaluate_pairs(world, master, worst, theta_star, prior, math.inf)
    for ev in evals:
        assert str(ev.classification.code) == "B3"
        assert ev.belief_r.probs[k] == 0.0
        assert ev.belief_h.probs[k] > 0.0
