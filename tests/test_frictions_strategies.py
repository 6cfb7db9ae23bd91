"""The default strategies reach overflow-scale logits (issue 16; the property-test how-to)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from hypothesis import find, given, settings
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.strategies import feature_matrices, priors
from csmisspec_theory.strategies._formal import OVERFLOW_SCALE

EXP_OVERFLOW = float(np.log(np.finfo(np.float64).max))  # ≈ 709.78


def _naive_learner(
    features: npt.NDArray[np.float64], chosen: int, thetas: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """A Boltzmann posterior with no max-subtraction: right for small logits only."""
    with np.errstate(all="ignore"):
        lik = np.exp(thetas @ features.T)
        lik = lik[:, chosen] / lik.sum(axis=1)
        out: npt.NDArray[np.float64] = lik / lik.sum()
    return out


def test_the_defaults_catch_a_learner_without_max_subtraction() -> None:
    """With the default strategies, hypothesis finds a case where the naive learner is wrong
    (non-finite or off), within the default profile's examples: the how-to's claim holds."""
    pairs = st.tuples(feature_matrices(min_dim=3, max_dim=3, max_rows=6), priors(uniform=True))

    def wrong(case: tuple[npt.NDArray[np.float64], cs.Prior]) -> bool:
        features, prior = case
        mine = _naive_learner(features, 0, prior.thetas)
        ours = cs.posterior(features, 0, prior).probs
        return not (np.all(np.isfinite(mine)) and np.allclose(mine, ours, rtol=1e-9))

    features, prior = find(pairs, wrong, settings=settings(max_examples=30, database=None))
    assert wrong((features, prior))


@given(feature_matrices(min_dim=3, max_dim=3), priors())
def test_the_posterior_is_finite_on_the_default_overflow_scale(
    features: npt.NDArray[np.float64], prior: cs.Prior
) -> None:
    """Our log-space posterior stays a finite distribution at any default-drawn scale."""
    assert np.max(np.abs(features)) <= OVERFLOW_SCALE
    probs = cs.posterior(features, 0, prior).probs
    assert np.all(np.isfinite(probs))
    assert abs(probs.sum() - 1.0) <= 1e-12


def test_the_default_logits_pass_exps_overflow_point() -> None:
    """The largest default logit is far past ``log(float64 max)``: by the strategies' bounds
    (|φ| ≤ 10⁴, |θ| ≤ 3, d = 3) it can reach 9·10⁴, and a draw at the bounds gives it."""
    features = np.full((1, 3), OVERFLOW_SCALE)
    thetas = np.full((1, 3), 3.0)
    assert float((thetas @ features.T).max()) > 100 * EXP_OVERFLOW
