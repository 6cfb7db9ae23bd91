"""Repeated feedback: sequences of observations, correct and misspecified (SPEC §6.3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.pipeline import evaluate
from csmisspec_theory.core.sampling import sample_class_tuples
from csmisspec_theory.models import BoltzmannHuman, BoltzmannRobot, GivenChoices, OptimalHuman
from csmisspec_theory.models.repeated import (
    FeedbackStep,
    expected_next_mass,
    sequence_beliefs,
    sequence_measures,
)
from csmisspec_theory.reproduction import WorldSetup, pair_masks, setup_world

K = 24
THETA_STAR = 15  # the point nearest 225° of a 24-point circle (SPEC §2.4)


@pytest.fixture(scope="module")
def worlds() -> list[WorldSetup]:
    prior = cs.circle_prior(K)
    ts = cs.default_theta_star(K)
    return [setup_world(f"w{i}", w, prior, ts) for i, w in enumerate(cs.paper_gridworlds())]


@pytest.fixture(scope="module")
def pool(worlds: list[WorldSetup]) -> dict[str, list[FeedbackStep]]:
    """Tuples of each class in each paper world, with the optimal human's choice."""
    rng = np.random.default_rng(0)
    out: dict[str, list[FeedbackStep]] = {}
    for s in worlds:
        for c, pairs in sample_class_tuples(s.values, rng, per_class=3).items():
            r, h = pair_masks(pairs, s.problem.size)
            choice = OptimalHuman().choose(s.values, r, h)
            out.setdefault(str(c), []).extend(
                FeedbackStep(s.problem, r[i], h[i], int(choice[i])) for i in range(len(pairs))
            )
    return out


def test_theta_star_index() -> None:
    np.testing.assert_array_equal(cs.circle_prior(K).thetas[THETA_STAR], cs.default_theta_star(K))


@pytest.mark.parametrize("cls", ["A1", "A3", "B3"])
def test_sequence_equals_sequential_updates(pool: dict[str, list[FeedbackStep]], cls: str) -> None:
    prior = cs.circle_prior(K)
    g = np.random.default_rng(5)
    steps = [pool[cls][i] for i in g.integers(0, len(pool[cls]), 8)]
    bh, br = sequence_beliefs(steps, prior, beta=1.5)
    for side, batch in (("human", bh), ("robot", br)):
        current = prior
        for n, step in enumerate(steps):
            obs = step.observation(side)
            current = cs.Prior(prior.thetas, cs.posterior_values(obs.values, obs.chosen, current,
                                                                 1.5).probs)  # fmt: skip
            np.testing.assert_allclose(batch.probs[n], current.weights, rtol=1e-12, atol=1e-15)


def test_one_observation_is_the_pipeline(pool: dict[str, list[FeedbackStep]]) -> None:
    step = pool["B2"][0]
    prior = cs.circle_prior(K)
    row = sequence_measures([step, pool["A1"][0]], prior)
    ref = evaluate(step.problem, step.robot[None], step.human[None],
                   human_model=GivenChoices(step.choice), robot_model=BoltzmannRobot())  # fmt: skip
    assert row.regret[0] == ref.regret[0]
    assert row.entropy_change[0] == ref.entropy_change[0]
    assert str(row.classification.classes()[0]) == "B2"


@settings(max_examples=10)  # each example enumerates the next choice over a paper world
@given(
    st.integers(0, 2**32 - 1), st.integers(0, 5), st.sampled_from(["A1", "A2", "A3", "B2", "B3"])
)
def test_correct_mass_on_theta_star_is_a_submartingale(
    pool: dict[str, list[FeedbackStep]], seed: int, length: int, cls: str
) -> None:
    """With the correct C_H and a Boltzmann human of the robot's β, the expected mass on θ* after
    one more observation is at least the current mass (exactly, by enumerating the choice), at
    any history drawn by that human on the paper worlds: the mass does not fall in expectation.
    """
    prior = cs.circle_prior(K)
    g = np.random.default_rng(seed)
    human = BoltzmannHuman(1.0)
    history = []
    for i in g.integers(0, len(pool[cls]), length):
        base = pool[cls][i]
        c = int(human.sample(base.problem.true_values, base.human[None], base.human[None], g)[0])
        history.append(FeedbackStep(base.problem, base.human, base.human, c))
    nxt = pool[cls][int(g.integers(0, len(pool[cls])))]
    now, expected = expected_next_mass(history, nxt.problem, nxt.human, prior, THETA_STAR)
    assert expected >= now - 1e-12


def test_optimal_human_mass_can_fall_pathwise(pool: dict[str, list[FeedbackStep]]) -> None:
    """The pathwise version is false: with the optimal human (β_H = ∞ against the robot's β = 1)
    the correct posterior's mass on θ* falls somewhere along seeded B2 sequences."""
    prior = cs.circle_prior(K)
    falls = 0
    for seed in range(5):
        g = np.random.default_rng(seed)
        steps = [pool["B2"][i] for i in g.integers(0, len(pool["B2"]), 12)]
        bh, _ = sequence_beliefs(steps, prior)
        falls += int((np.diff(bh.probs[:, THETA_STAR]) < -1e-6).any())
    assert falls >= 1


def test_feedback_step_validation(pool: dict[str, list[FeedbackStep]]) -> None:
    step = pool["A1"][0]  # A1: C_R ⊊ C_H, so C_H holds an element outside C_R
    outside = int(np.flatnonzero(step.human & ~step.robot)[0])
    with pytest.raises(cs.InvalidArgumentError, match="both C_R and C_H"):
        FeedbackStep(step.problem, step.robot, step.human, outside)
    with pytest.raises(cs.InvalidArgumentError, match="shape"):
        FeedbackStep(step.problem, step.robot[:-1], step.human, step.choice)
    with pytest.raises(cs.InvalidArgumentError, match="empty"):
        sequence_beliefs([], cs.circle_prior(K))


@pytest.mark.parametrize("beta", [0.0, 1.5, np.inf])
def test_every_prefix_is_the_posterior_of_that_prefix_bit_for_bit(
    pool: dict[str, list[FeedbackStep]], beta: float
) -> None:
    prior = cs.circle_prior(K)
    steps = [pool["A1"][i % len(pool["A1"])] for i in range(6)]
    obs = [s.observation("robot") for s in steps]
    rows = cs.posterior_prefixes(obs, prior, beta).probs
    assert rows.shape == (6, K)
    for n in range(6):
        np.testing.assert_array_equal(
            rows[n], cs.posterior_sequence(obs[: n + 1], prior, beta).probs
        )


def test_sequence_beliefs_of_2000_steps_is_one_pass(
    pool: dict[str, list[FeedbackStep]], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 25: 2,000 steps took minutes (each prefix recomputed from scratch). One pass
    computes each step's likelihood once per side: 2 × 2,000 kernel calls, not ~2 × 2,000²/2."""
    from csmisspec_theory.core import sequential

    calls = 0
    kernel = sequential.boltzmann_log_likelihoods

    def counted(*args: object, **kwargs: object) -> object:
        nonlocal calls
        calls += 1
        return kernel(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(sequential, "boltzmann_log_likelihoods", counted)
    steps = [pool["B3"][i % len(pool["B3"])] for i in range(2000)]
    bh, br = sequence_beliefs(steps, cs.circle_prior(K), 1.0)
    assert calls == 2 * 2000
    assert bh.probs.shape == br.probs.shape == (2000, K)
    np.testing.assert_allclose(bh.probs.sum(axis=1), 1.0, rtol=1e-12)


@pytest.mark.parametrize("beta", [0.25, 3.0])
def test_expected_next_mass_draws_the_next_choice_with_the_models_beta(
    pool: dict[str, list[FeedbackStep]], beta: float
) -> None:
    """E[B^{(n+1)}(θ_k)] = Σ_j P_β(j | θ_k, C_H) B^{(n+1)}(θ_k | j), with P_β the Boltzmann
    human of the model's β (not β = 1), enumerated here with plain floats and sequential
    updates by posterior_values."""
    prior = cs.circle_prior(K)
    history = pool["A3"][:3]
    nxt = pool["B2"][0]
    current = prior
    for s in history:
        o = s.observation("human")
        current = cs.Prior(
            prior.thetas, cs.posterior_values(o.values, o.chosen, current, beta).probs
        )
    cols = np.flatnonzero(nxt.human)
    u = [float(nxt.problem.values[THETA_STAR, c]) for c in cols]
    top = max(u)
    weights = [np.exp(beta * (x - top)) for x in u]
    expected = 0.0
    for j, wj in enumerate(weights):
        after = cs.posterior_values(nxt.problem.values[:, cols], j, current, beta)
        expected += wj / sum(weights) * float(after.probs[THETA_STAR])
    now, got = expected_next_mass(history, nxt.problem, nxt.human, prior, THETA_STAR, beta)
    assert now == pytest.approx(float(current.weights[THETA_STAR]), rel=1e-10)
    assert got == pytest.approx(expected, rel=1e-10)
