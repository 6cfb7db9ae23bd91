"""How-to: property-test your own reward learner with csmisspec_theory.strategies.

Save as ``tests/test_my_learner.py`` in your project and run ``pytest``; or run this file
directly (``python test_my_learner.py``), which calls each test once.
"""

import numpy as np

import csmisspec_theory as cs

# The strategies need the `strategies` extra (hypothesis); without it, this import stops with the
# package's MissingExtraError, which names the extra to install.
from csmisspec_theory.strategies import choice_set_pairs, feature_matrices, priors

# isort: split
from hypothesis import given
from hypothesis import strategies as st


def my_learner(features, chosen, thetas, beta=1.0):
    """Your reward learner. Here: a hand-written Boltzmann posterior (replace with yours).

    Both normalisations stay in log space: the default strategies draw logits up to ~10^5,
    where exp overflows and a likelihood can underflow to 0 under every θ.
    """
    logits = beta * np.asarray(thetas) @ np.asarray(features).T  # (K, n)
    top = logits.max(axis=1, keepdims=True)
    log_z = top[:, 0] + np.log(np.exp(logits - top).sum(axis=1))
    log_lik = logits[:, chosen] - log_z  # log P(chosen | θ), finite
    log_post = log_lik - log_lik.max()
    post = np.exp(log_post)
    return post / post.sum()


# 1. Pairs of a requested class are *built from the definition*, so they check a classifier
#    (ours, or yours) independently.
@given(choice_set_pairs("B3", distinct_rewards=True))
def test_b3_human_choice_is_not_the_optimum(pair):
    """In B3 the optimum is in C_R only, so the optimal human cannot pick it."""
    c = cs.classify(pair.robot, pair.human, pair.reward)
    assert str(c.code) == "B3"
    assert c.best in pair.robot
    assert c.best not in pair.human
    assert pair.reward[c.human_choice] < pair.reward[c.best]


# 2. Compare your learner with the package's log-space posterior on random feature matrices
#    and priors (uniform weights, as my_learner assumes).
@given(
    feature_matrices(min_dim=3, max_dim=3, max_rows=6),
    priors(dim=3, uniform=True, max_k=8),
    st.data(),
)
def test_my_learner_matches_rric(features, prior, data):
    """Your learner agrees with the package's posterior (paper, Eq. 2)."""
    chosen = data.draw(st.integers(0, features.shape[0] - 1), label="chosen")
    mine = my_learner(features, chosen, prior.thetas)
    ours = cs.posterior(features, chosen, prior).probs
    np.testing.assert_allclose(mine, ours, rtol=1e-9, atol=1e-12)


# 3. Theorem 1 for your measure: over a pair and its swap, an anti-symmetric measure has
#    expected value exactly zero under the symmetric distribution on the two.
@given(choice_set_pairs("A1", distinct_rewards=True))
def test_entropy_change_vanishes_over_a1_and_its_swap(pair):
    """Theorem 1 for entropy change on {A1 tuple, its A2 swap}."""
    features = {c: [float(pair.reward[c]), 1.0] for c in pair.master}  # (value, alive)
    prior = cs.Prior([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    c_h = cs.classify(pair.robot, pair.human, pair.reward).human_choice

    def delta_h(robot, human):
        b = [
            cs.posterior([features[x] for x in s], list(s).index(c_h), prior)
            for s in (human, robot)
        ]
        return cs.entropy_change(b[0], b[1])

    d = cs.SymmetricDistribution.closure([(pair.robot, pair.human)])
    assert d.expectation(delta_h) == 0.0


if __name__ == "__main__":
    test_b3_human_choice_is_not_the_optimum()
    test_my_learner_matches_rric()
    test_entropy_change_vanishes_over_a1_and_its_swap()
    print("all properties hold")
