r"""Detecting a wrong choice set from the choices: evidence, Bayes factors, a rank check (§6.4).

A *choice-set hypothesis* says, for each of ``N`` observations, which set the human chose
from (explicit sets, or a robust model such as independent availability). Its evidence is

.. math::

    \mathcal{E}(H) = \sum_k p_k \prod_{i=1}^N P_H(c_i \mid \theta_k),
    \qquad
    \log \mathrm{BF}(H_1 : H_0) = \log \mathcal{E}(H_1) - \log \mathcal{E}(H_0),

computed from per-observation log-likelihoods ``(N, K)`` summed in log space (the product of
likelihoods of :func:`~csmisspec_theory.core.sequential.posterior_sequence`).

The **posterior-predictive rank check** asks whether the observed choices rank as the
hypothesis predicts: with ``ρ_k(c, C)`` the number of elements of ``C`` strictly better than
``c`` under ``θ_k``, ``T_k = Σ_i ρ_k(c_i, C_i)`` and ``B`` the posterior under the hypothesis,

.. math::

    p = \sum_k B_k \, P\bigl(T_k^{\mathrm{rep}} \ge T_k^{\mathrm{obs}} \mid \theta_k\bigr),

where the replicated choices are drawn from the Boltzmann model of each ``C_i``; the law of
``T^{rep}`` is an exact convolution of the per-observation rank laws (no sampling). A small
``p`` says the choices are worse-ranked than the hypothesis can explain.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.inference import Observation
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.models.robust import candidate_log_likelihoods, robust_posterior
from csmisspec_theory.validation import (
    TIE_TOL,
    as_sequence,
    bool_mask,
    check_beta,
    check_instance,
    float_array,
    index_array,
    log_array,
)

__all__ = [
    "auc",
    "log_bayes_factor",
    "log_evidence",
    "observation_log_likelihoods",
    "rank_check",
]

FloatArray = npt.NDArray[np.float64]


def _log_prior(prior: Prior) -> FloatArray:
    check_instance(prior, Prior, "prior")
    with np.errstate(divide="ignore"):
        out: FloatArray = np.log(prior.weights)
    return out


def _loglik_table(loglik: npt.ArrayLike, prior: Prior) -> FloatArray:
    check_instance(prior, Prior, "prior")
    ll = log_array(loglik, "loglik", 2)
    if ll.shape[1] != prior.k or ll.shape[0] == 0:
        raise InvalidArgumentError(
            f"loglik must be an (N >= 1, K = {prior.k}) array of log-likelihoods, got {ll.shape}"
        )
    return ll


def observation_log_likelihoods(observations: Sequence[Observation], beta: float) -> FloatArray:
    """``log P(c_i | θ_k, C_i)`` ``(N, K)`` of Boltzmann observations (each its own ``U``).

    Examples:
        >>> prior = Prior([[1.0], [-1.0]])
        >>> obs = Observation.linear([[0.0], [1.0]], 1, prior)
        >>> observation_log_likelihoods([obs], 1.0).round(4).tolist()
        [[-0.3133, -1.3133]]
    """
    rows = []
    for i, o in enumerate(as_sequence(observations, "observations")):
        if not isinstance(o, Observation):
            raise InvalidTypeError(f"observations[{i}] must be an Observation, got {o!r}")
        n = o.values.shape[1]
        one = np.ones((1, n), dtype=bool)
        rows.append(candidate_log_likelihoods(o.values, one, [1.0], [o.chosen], beta)[0])
    if not rows:
        raise InvalidArgumentError("observations is empty; give at least one observation")
    return np.stack(rows)


def log_evidence(loglik: npt.ArrayLike, prior: Prior) -> float:
    r"""``log Σ_k p_k Π_i P(c_i | θ_k)`` from log-likelihoods ``(N, K)`` (log-sum-exp).

    Args:
        loglik: ``log P_H(c_i | θ_k)`` for each observation ``i`` and parameter ``k``.
        prior: The prior over the ``K`` parameters.

    Returns:
        The log evidence (``-inf`` when every parameter makes some observation impossible).

    Raises:
        InvalidArgumentError: For a table of the wrong shape or holding NaN or ``+inf``.

    Examples:
        >>> round(log_evidence([[math.log(0.5), math.log(0.1)]], Prior([[0.0], [1.0]])), 12)
        -1.203972804326
    """
    ll = _loglik_table(loglik, prior)
    terms = ll.sum(axis=0) + _log_prior(prior)
    top = float(terms.max())
    if not math.isfinite(top):
        return -math.inf
    with np.errstate(under="ignore"):
        return top + math.log(math.fsum(np.exp(terms - top).tolist()))


def log_bayes_factor(loglik_1: npt.ArrayLike, loglik_0: npt.ArrayLike, prior: Prior) -> float:
    """``log BF(H_1 : H_0) = log E(H_1) − log E(H_0)``; positive favours ``H_1``.

    Raises:
        InvalidArgumentError: When both evidences are zero (the factor is undefined).

    Examples:
        >>> prior = Prior([[0.0], [1.0]])
        >>> round(log_bayes_factor([[0.0, 0.0]], [[math.log(0.5)] * 2], prior), 12)
        0.693147180559
    """
    e1, e0 = log_evidence(loglik_1, prior), log_evidence(loglik_0, prior)
    if e1 == e0 == -math.inf:
        raise InvalidArgumentError("both hypotheses give the observations zero evidence")
    if e0 == -math.inf:
        return math.inf
    return e1 - e0


def _rank_laws(
    values: FloatArray, sets: npt.NDArray[np.bool_], chosen: npt.NDArray[np.intp], beta: float
) -> tuple[FloatArray, npt.NDArray[np.intp]]:
    """Per parameter, the exact law of ``T^rep`` ``(K, N·n + 1)`` and the observed ``T``."""
    k = values.shape[0]
    law = np.zeros((k, 1))
    law[:, 0] = 1.0
    observed = np.zeros(k, dtype=np.intp)
    for s, c in zip(sets, chosen, strict=True):
        cols = np.flatnonzero(s)
        u = values[:, cols]  # (K, m)
        better = (u[:, None, :] > u[:, :, None] + TIE_TOL).sum(axis=2)  # (K, m) rank of each
        observed += better[:, int(np.searchsorted(cols, c))]
        x = beta * u
        with np.errstate(under="ignore"):
            probs = np.exp(x - x.max(axis=1, keepdims=True))
        probs /= probs.sum(axis=1, keepdims=True)
        step = np.zeros((k, cols.size))
        np.add.at(step, (np.repeat(np.arange(k), cols.size), better.reshape(-1)), probs.ravel())
        new = np.zeros((k, law.shape[1] + cols.size - 1))
        for r in range(cols.size):
            new[:, r : r + law.shape[1]] += law * step[:, r : r + 1]
        law = new
    return law, observed


def rank_check(
    values: npt.ArrayLike,
    sets: npt.ArrayLike,
    chosen: npt.ArrayLike,
    prior: Prior,
    beta: float = 1.0,
) -> float:
    r"""The posterior-predictive p-value of the observed choices' ranks (module docstring).

    Args:
        values: Master value matrix ``U`` ``(K, n)``.
        sets: The hypothesis' sets of the ``N`` observations ``(N, n)``, boolean.
        chosen: The chosen master indices ``(N,)``, inside their sets.
        prior: The prior.
        beta: Finite rationality of the Boltzmann hypothesis.

    Returns:
        ``p ∈ [0, 1]``; small when the choices rank worse than the hypothesis predicts.

    Raises:
        InvalidArgumentError: For bad shapes, a choice outside its set or a bad ``beta``.

    Examples:
        One observation, the worst of two chosen, one parameter: ``P(T^rep ≥ 1) = 1/(1 + e)``.

        >>> p = rank_check([[0.0, 1.0]], [[True, True]], [0], Prior([[1.0]]))
        >>> round(p, 6), round(1 / (1 + math.e), 6)
        (0.268941, 0.268941)
    """
    u = float_array(values, "values", 2)
    c = index_array(chosen, "chosen", u.shape[1])
    s = bool_mask(sets, "sets", (c.size, u.shape[1]))
    check_instance(prior, Prior, "prior")
    if u.shape[0] != prior.k or c.size == 0:
        raise InvalidArgumentError(
            f"values must have K = {prior.k} rows and chosen at least one index; got "
            f"{u.shape} and {c.shape}"
        )
    b = check_beta(beta)
    if math.isinf(b):
        raise InvalidArgumentError("rank_check needs a finite beta, got inf")
    if not np.all(s[np.arange(c.size), c]):
        raise InvalidArgumentError("every chosen element must be inside its set")
    loglik = np.stack(
        [
            candidate_log_likelihoods(u, s[i : i + 1], [1.0], c[i : i + 1], b)[0]
            for i in range(c.size)
        ]
    )
    posterior = robust_posterior(loglik.sum(axis=0)[None, :], prior).probs[0]
    law, observed = _rank_laws(u, s, c, b)
    tail = np.array([law[k, observed[k] :].sum() for k in range(u.shape[0])])
    return float(min(1.0, max(0.0, math.fsum((posterior * tail).tolist()))))


def auc(positive: npt.ArrayLike, negative: npt.ArrayLike) -> float:
    """ROC AUC ``P(S⁺ > S⁻) + ½ P(S⁺ = S⁻)`` (Mann–Whitney; ties count one half).

    Args:
        positive: ``(n⁺,)`` scores of the positive cases (``±inf`` allowed, NaN refused).
        negative: ``(n⁻,)`` scores of the negative cases.

    Returns:
        The share of (positive, negative) pairs the positive wins, a tie counting ½.

    Raises:
        InvalidArgumentError: For an empty array or a NaN score.

    Notes:
        Time ``O((n⁺ + n⁻) log n⁻)``, memory ``O(n⁺ + n⁻)``: the negatives are sorted once and
        each positive counts the negatives below it and equal to it by binary search. The
        counts are exact integers, so the value is the all-pairs definition's to the bit.

    Examples:
        >>> auc([3.0, 2.0], [1.0, 2.0])
        0.875
    """
    pos = float_array(positive, "positive", 1, allow_inf=True)
    neg = float_array(negative, "negative", 1, allow_inf=True)
    if pos.size == 0 or neg.size == 0:
        raise InvalidArgumentError("auc needs non-empty arrays of positive and negative scores")
    ordered = np.sort(neg)
    below = np.searchsorted(ordered, pos, side="left")
    greater = int(below.sum())
    ties = int((np.searchsorted(ordered, pos, side="right") - below).sum())
    return float((greater + 0.5 * ties) / (pos.size * neg.size))
