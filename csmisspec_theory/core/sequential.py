r"""Posteriors after a sequence of independent observations (SPEC §6.1).

Several independent observations multiply their likelihoods:

.. math::

    B(\theta_k \mid c_1 \ldots c_m) \propto p_k \prod_{i \le m} P(c_i \mid \theta_k, C_i),

computed in log space with the log-likelihoods added in the order given (for ``β = +inf`` the
``1/m``-or-0 likelihoods of :mod:`~csmisspec_theory.core.inference` multiplied instead).
:func:`posterior_sequence` gives the belief after the whole sequence; :func:`posterior_prefixes`
gives it after every prefix in one pass, each row the same bits as
:func:`posterior_sequence` of that prefix.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Belief, BeliefBatch, Prior
from csmisspec_theory.core.inference import (
    Observation,
    argmax_likelihoods,
    boltzmann_log_likelihoods,
    normalise_argmax_likelihoods,
    normalise_log_likelihoods,
    scaled_values,
)
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_sequence, check_beta, readonly

__all__ = ["posterior_prefixes", "posterior_sequence"]

FloatArray = npt.NDArray[np.float64]


def _checked(observations: object, prior: object) -> tuple[Observation, ...]:
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    obs = as_sequence(observations, "observations")
    if not obs:
        raise InvalidArgumentError("observations is empty; give at least one observation")
    for i, o in enumerate(obs):
        if not isinstance(o, Observation):
            raise InvalidTypeError(f"observations[{i}] must be an Observation, got {o!r:.80}")
        if o.values.shape[0] != prior.k:
            raise InvalidArgumentError(
                f"observations[{i}] has {o.values.shape[0]} value rows, the prior has K = "
                f"{prior.k} parameters"
            )
    return obs


def _prefix_probs(obs: Sequence[Observation], prior: Prior, b: float, every: bool) -> FloatArray:
    """Posterior rows after each prefix (``every``) or after the whole sequence only."""
    m = len(obs)
    rows = m if every else 1
    if b == 0.0:
        return np.tile(prior.weights, (rows, 1))
    acc = np.empty((rows, prior.k), dtype=np.float64)
    running: FloatArray | None = None
    for i, o in enumerate(obs):
        members = np.ones((1, o.values.shape[1]), dtype=bool)
        pick = np.array([o.chosen], dtype=np.intp)
        if math.isinf(b):
            step = argmax_likelihoods(o.values, members, pick)
            running = step if running is None else running * step
        else:
            step = boltzmann_log_likelihoods(scaled_values(o.values, b), members, pick)
            running = step if running is None else running + step
        if every or i == m - 1:
            acc[i if every else 0] = running[0]
    if math.isinf(b):
        return normalise_argmax_likelihoods(acc, prior.weights, 0)
    return normalise_log_likelihoods(acc, prior.weights)


def posterior_sequence(
    observations: Sequence[Observation], prior: Prior, beta: float = 1.0
) -> Belief:
    r"""The posterior after several independent observations: the product of their likelihoods.

    ``B(θ_k | c_1…c_m) ∝ p_k Π_i P(c_i | θ_k, C_i)``, with the log-likelihoods added in the order
    given. It equals updating on one observation at a time, using each posterior as the next
    prior (to rounding), and for one observation it is
    :func:`~csmisspec_theory.core.inference.posterior_values` exactly.

    Args:
        observations: The observations, each with a value matrix of ``K = prior.k`` rows.
        prior: The prior.
        beta: Rationality ``β`` (shared by the observations).

    Raises:
        InvalidTypeError: For observations that are not an ordered collection of
            :class:`~csmisspec_theory.core.inference.Observation` objects, or a prior that is
            not a :class:`~csmisspec_theory.core.beliefs.Prior`.
        InvalidArgumentError: For no observations, a value matrix with the wrong number of rows,
            or a bad ``beta``.
        ImpossibleObservationError: With ``beta = inf``, when no parameter with prior mass
            explains every observation.

    Examples:
        >>> prior = Prior([[1.0], [-1.0]])
        >>> obs = Observation.linear([[0.0], [1.0]], 1, prior)
        >>> posterior_sequence([obs, obs], prior).probs.round(4).tolist()
        [0.8808, 0.1192]
    """
    obs = _checked(observations, prior)
    probs = _prefix_probs(obs, prior, check_beta(beta), every=False)
    return BeliefBatch(readonly(probs), prior.thetas)[0]


def posterior_prefixes(
    observations: Sequence[Observation], prior: Prior, beta: float = 1.0
) -> BeliefBatch:
    r"""The posterior after each prefix ``c_1…c_n``, ``n = 1..m``, in one pass: ``m`` rows.

    Row ``n − 1`` is :func:`posterior_sequence` of the first ``n`` observations, to the last bit
    (the same running sum of log-likelihoods, normalised row by row).

    Args:
        observations: As in :func:`posterior_sequence`.
        prior: The prior.
        beta: Rationality ``β``.

    Returns:
        A :class:`~csmisspec_theory.core.beliefs.BeliefBatch` of ``m`` rows.

    Raises:
        InvalidTypeError: As :func:`posterior_sequence`.
        InvalidArgumentError: As :func:`posterior_sequence`.
        ImpossibleObservationError: With ``beta = inf``, naming the first prefix that no
            parameter with prior mass explains.

    Examples:
        >>> prior = Prior([[1.0], [-1.0]])
        >>> obs = Observation.linear([[0.0], [1.0]], 1, prior)
        >>> posterior_prefixes([obs, obs], prior).probs.round(4).tolist()
        [[0.7311, 0.2689], [0.8808, 0.1192]]

    Notes:
        Time ``O(Σ_i K·n_i)`` and memory ``O(m·K)``; the prefixes one by one would cost
        ``O(m²)`` observations.
    """
    obs = _checked(observations, prior)
    probs = _prefix_probs(obs, prior, check_beta(beta), every=True)
    return BeliefBatch(readonly(probs), prior.thetas)
