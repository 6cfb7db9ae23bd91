"""The availability integral's contract (issue 22): every log-likelihood within 1e-9 absolute.

Two independent oracles: the exact sum over every availability subset, in log space (n ≤ 12),
and mpmath at 50 digits (the subset sum in arbitrary precision, and the integral itself by
mpmath's quadrature with a break at each factor's step for larger sets), in the regimes where a
rule accurate only in absolute terms fails: the choice far worse than several near-sure
options, gaps of thousands of nats, p from 1e-12 to 1 − 1e-12.
"""

from __future__ import annotations

import itertools

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.models.availability_integral import (
    GAUSS,
    KRONROD,
    NODES,
    log_availability_integral,
)
from csmisspec_theory.models.robust import availability_log_likelihoods

CONTRACT = 1e-9


def _log_subset_sum(x: np.ndarray, i: int, p: np.ndarray) -> float:
    """log P(i) = log Σ_{S ∋ i} Π_{j∈S} p_j Π_{j∉S} (1 − p_j) · softmax_i(S), in log space."""
    others = [j for j in range(x.size) if j != i and p[j] > 0]
    terms = []
    for r in range(len(others) + 1):
        for subset in itertools.combinations(others, r):
            chosen = set(subset)
            if any(p[j] == 1.0 for j in others if j not in chosen):
                continue
            log_w = np.log(p[i]) + sum(
                np.log(p[j]) if j in chosen else np.log1p(-p[j]) for j in others
            )
            xs = x[[i, *subset]]
            top = xs.max()
            terms.append(log_w + x[i] - (top + np.log(np.exp(xs - top).sum())))
    t = np.array(terms)
    return float(t.max() + np.log(np.exp(t - t.max()).sum()))


def _mp_log_subset_sum(x: np.ndarray, i: int, p: np.ndarray) -> float:
    """The same sum in 50-digit arithmetic."""
    with mpmath.workdps(50):
        xs = [mpmath.mpf(float(v)) for v in x]
        ps = [mpmath.mpf(float(v)) for v in p]
        others = [j for j in range(len(xs)) if j != i and ps[j] > 0]
        total = mpmath.mpf(0)
        for r in range(len(others) + 1):
            for subset in itertools.combinations(others, r):
                w = ps[i]
                for j in others:
                    w *= ps[j] if j in subset else 1 - ps[j]
                denominator = sum(mpmath.exp(xs[j] - xs[i]) for j in (i, *subset))
                total += w / denominator
        return float(mpmath.log(total))


def test_the_kronrod_rule_is_exact_to_degree_22_and_its_gauss_rule_to_13() -> None:
    for degree in range(23):
        exact = (1 + (-1) ** degree) / (degree + 1)
        assert KRONROD @ NODES**degree == pytest.approx(exact, abs=1e-15)
        if degree <= 13:
            assert GAUSS @ NODES**degree == pytest.approx(exact, abs=1e-15)
    assert abs(GAUSS @ NODES**14 - 2 / 15) > 1e-6


def test_the_issue_examples_are_exact() -> None:
    # the choice 50 nats worse than six options present with probability 1 − 1e-6
    ll = availability_log_likelihoods(
        [[0.0] + [50.0] * 6], [[True] * 7], [0], [1.0] + [1 - 1e-6] * 6
    )
    x, p = np.array([0.0] + [50.0] * 6), np.array([1.0] + [1 - 1e-6] * 6)
    assert ll[0, 0] == pytest.approx(_mp_log_subset_sum(x, 0, p), abs=CONTRACT)
    assert ll[0, 0] == pytest.approx(-51.792, abs=5e-4)
    U = np.array([[0.0] + [36.0] * 8, [0.0] + [50.0] * 8])
    belief = cs.AvailabilityRobot(0.99, 1.0).beliefs(
        U, np.ones((1, 9), bool), np.array([0]), cs.Prior([[1.0], [0.0]])
    )
    logs = [_mp_log_subset_sum(U[k], 0, np.full(9, 0.99)) for k in range(2)]
    exact = np.exp(logs) / np.exp(logs).sum()
    np.testing.assert_allclose(belief.probs[0], exact, rtol=CONTRACT)
    assert belief.probs[0, 0] == pytest.approx(0.5639, abs=1e-4)


_P = st.one_of(
    st.sampled_from([1e-12, 1e-6, 0.5, 0.99, 1 - 1e-6, 1 - 1e-12, 1.0]),
    st.floats(1e-12, 1 - 1e-12),
)


@st.composite
def _cases(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, int, float]:
    n = draw(st.integers(2, 9))
    # values on a few levels (clusters of near-sure options far above or below the choice)
    levels = draw(st.lists(st.floats(-3000, 3000), min_size=1, max_size=3))
    x = np.array([draw(st.sampled_from(levels)) + draw(st.floats(-2, 2)) for _ in range(n)])
    p = np.array([draw(_P) for _ in range(n)])
    i = draw(st.integers(0, n - 1))
    p[i] = draw(st.sampled_from([p[i], 1.0]))
    beta = draw(st.sampled_from([0.0, 1e-3, 1.0, 7.5]))
    return x, p, i, beta


@given(_cases())
def test_log_likelihoods_equal_the_subset_sum_within_1e9(
    case: tuple[np.ndarray, np.ndarray, int, float],
) -> None:
    x, p, i, beta = case
    ll = availability_log_likelihoods(x[None, :], np.ones((1, x.size), bool), [i], p, beta)
    assert ll[0, 0] == pytest.approx(_log_subset_sum(beta * x, i, p), abs=CONTRACT)


@pytest.mark.parametrize(
    ("gap", "p_near", "count"),
    [(30.0, 1e-6, 6), (36.0, 1e-2, 8), (200.0, 1e-12, 5), (2500.0, 1e-9, 4), (60.0, 1e-12, 11)],
)
def test_near_sure_better_options_against_50_digits(gap: float, p_near: float, count: int) -> None:
    x = np.array([0.0] + [gap + 0.1 * j for j in range(count)])
    p = np.array([0.7] + [1 - p_near] * count)
    ll = availability_log_likelihoods(x[None, :], np.ones((1, x.size), bool), [0], p)
    assert ll[0, 0] == pytest.approx(_mp_log_subset_sum(x, 0, p), abs=CONTRACT)


def _mp_log_integral(log_b: np.ndarray, p: np.ndarray) -> float:
    """log ∫ e^{-t} Π (1 − p_j + p_j e^{−b_j t}) dt by mpmath quadrature, breaks at 1/b_j."""
    with mpmath.workdps(50):
        b = [mpmath.exp(mpmath.mpf(float(v))) for v in log_b]
        ps = [mpmath.mpf(float(v)) for v in p]

        def f(t: mpmath.mpf) -> mpmath.mpf:
            out = mpmath.exp(-t)
            for bj, pj in zip(b, ps, strict=True):
                out *= 1 - pj + pj * mpmath.exp(-bj * t)
            return out

        breaks = sorted({mpmath.mpf(0), *(c / bj for bj in b for c in (1, 10)), mpmath.inf})
        return float(mpmath.log(mpmath.quad(f, breaks)))


@pytest.mark.parametrize("seed", range(4))
def test_larger_sets_against_mpmath_quadrature(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 24
    log_b = rng.choice([-40.0, -3.0, 0.0, 5.0, 30.0], size=n) + rng.uniform(-1, 1, n)
    p = rng.choice([1e-12, 0.3, 0.9, 1 - 1e-9, 1 - 1e-12], size=n)
    got = log_availability_integral(log_b[None, :], p)[0]
    assert got == pytest.approx(_mp_log_integral(log_b, p), abs=CONTRACT)


def test_every_row_is_finite_for_extreme_accepted_inputs() -> None:
    # β · values near the float range: each factor's step lies far outside any fixed window
    log_b = np.array([[1e300, -1e300, 0.0], [700.0, 710.0, -5000.0]])
    p = np.array([1 - 1e-12, 1e-12, 0.5])
    out = log_availability_integral(log_b, p)
    assert np.all(np.isfinite(out))
    # row 0: b_0 = e^{1e300} makes factor 0 equal q_0 for every t > 0, b_1 = e^{-1e300} makes
    # factor 1 equal 1, b_2 = 1: J = q_0 ∫ e^{-t} (q_2 + p_2 e^{-t}) dt = q_0 (1/2 + 1/4)
    expected = np.log1p(-p[0]) + np.log(0.75)
    assert out[0] == pytest.approx(expected, abs=CONTRACT)
