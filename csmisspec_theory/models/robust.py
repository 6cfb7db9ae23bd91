r"""Choice-set-robust robot models: the robot doubts its assumed set (SPEC §6.4).

The paper's robot takes ``C_R`` as the human's choice set. A robust robot puts a distribution
``P(C)`` over the human's set and uses the mixture likelihood

.. math::

    P(c \mid \theta) = \sum_C P(C)\, P(c \mid \theta, C),
    \qquad
    P(c \mid \theta, C) = \frac{e^{\beta r_\theta(c)}}{\sum_{c' \in C} e^{\beta r_\theta(c')}}
    \;[c \in C].

Three forms, each a :class:`~csmisspec_theory.core.pipeline.RobotModel`:

* :class:`CandidateSetsRobot`: an explicit list of candidate sets with weights (exact sum).
* :class:`AvailabilityRobot`: independent availability: each element ``j`` of ``C_R`` is in the
  human's set with probability ``p_j``. The ``2^{|C_R|-1}`` subsets are summed exactly by the
  one-dimensional integral

  .. math::

      P(i \mid \theta) = p_i \int_0^\infty e^{-s}
          \prod_{j \ne i} \bigl(1 - p_j + p_j e^{-s\, e^{\beta (r_j - r_i)}}\bigr)\, ds

  (write ``w_i / Σ_S w_j = ∫ w_i e^{-t Σ_S w_j} dt`` and take the expectation over the
  independent indicators). An empty set yields no observation, so ``Σ_i P(i | θ) = 1 − Π_j
  (1 − p_j)``, a constant in ``θ``.
* :class:`MarginalAvailabilityRobot`: a grid prior over a common ``p``, marginalised.

**How the integral is computed** (:func:`availability_log_likelihoods`). Elements present with
certainty (``p_j = 1``, the chosen one included) merge into the exponential kernel: with
``A = Σ_{p_j = 1} w_j / w_i`` and ``t = A s``,

.. math::

    P(i \mid \theta) = \frac{p_i}{A} \int_0^\infty e^{-t}
        \prod_{0 < p_j < 1} \bigl(1 - p_j + p_j e^{-b_j t}\bigr)\, dt,
    \qquad b_j = w_j \big/ \textstyle\sum_{p_l = 1} w_l ,

so ``log(p_i / A)`` is the ordinary log-likelihood of ``i`` in the certain subset (``p ≡ 1``
gives the paper's posterior bit for bit) and the remaining integral ``J ∈ (0, 1]`` is computed
to a relative accuracy of about ``1e-13`` by
:func:`~csmisspec_theory.models.availability_integral.log_availability_integral` (log-space
integrand in ``u = log t``, rigorous tails, panels pruned by a bound, adaptive Gauss–Kronrod).
**Contract:** every log-likelihood within ``1e-9`` absolute, so every probability within a
relative ``1e-9``, for every accepted input (gaps of thousands of nats, ``p`` from ``1e-12`` to
``1 − 1e-12``, ``β`` up to its limit); the tests check it against enumeration of all subsets
and against mpmath at 50 digits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch, Prior
from csmisspec_theory.core.inference import (
    boltzmann_log_likelihoods,
    normalise_log_likelihoods,
    scaled_values,
)
from csmisspec_theory.errors import (
    ImpossibleObservationError,
    InvalidArgumentError,
    InvalidTypeError,
)
from csmisspec_theory.models.availability_integral import log_availability_integral
from csmisspec_theory.validation import (
    as_array,
    bool_mask,
    check_beta,
    check_instance,
    check_real,
    float_array,
    index_array,
    log_array,
    readonly,
)

__all__ = [
    "AvailabilityRobot",
    "CandidateSetsRobot",
    "MarginalAvailabilityRobot",
    "availability_log_likelihoods",
    "candidate_log_likelihoods",
    "robust_posterior",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


def _finite_beta(beta: object, who: str) -> float:
    b = check_beta(beta)
    if math.isinf(b):
        raise InvalidArgumentError(f"{who} needs a finite beta, got inf")
    return b


def _cases(members: npt.ArrayLike, chosen: npt.ArrayLike, n: int) -> tuple[BoolArray, IntArray]:
    """Validate ``(P, n)`` masks and ``(P,)`` chosen master indices inside them."""
    m = bool_mask(members, "members", (None, n))
    c = index_array(chosen, "chosen", n)
    if c.shape != (m.shape[0],):
        raise InvalidArgumentError(f"chosen must be ({m.shape[0]},) integer indices")
    if not np.all(m[np.arange(c.size), c]):
        bad = int(np.flatnonzero(~m[np.arange(c.size), c])[0])
        raise InvalidArgumentError(f"chosen[{bad}] = {c[bad]} is not a member of set {bad}")
    return m, c


def _values_for(values: npt.ArrayLike, prior: Prior) -> FloatArray:
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    u = float_array(values, "values", 2)
    if u.shape[0] != prior.k:
        raise InvalidArgumentError(
            f"values must have K = {prior.k} rows (one per prior parameter), got {u.shape}"
        )
    return u


def _log_weights(weights: npt.ArrayLike, count: int, name: str) -> FloatArray:
    w = float_array(weights, name, 1)
    if w.shape != (count,):
        raise InvalidArgumentError(f"{name} must have shape ({count},), got {w.shape}")
    if np.any(w < 0) or not w.sum() > 0:
        raise InvalidArgumentError(f"{name} must be non-negative with a positive sum")
    w = w / math.fsum(w.tolist())
    with np.errstate(divide="ignore"):
        out: FloatArray = np.log(w)
    return out


def _logsumexp_rows(terms: FloatArray) -> FloatArray:
    """``log Σ_m exp(terms[m])`` over axis 0, with ``-inf`` for an all ``-inf`` column."""
    top = terms.max(axis=0)
    safe = np.where(np.isfinite(top), top, 0.0)
    with np.errstate(under="ignore", divide="ignore"):
        total = np.exp(terms - safe).sum(axis=0)
        out: FloatArray = safe + np.log(total)
    return np.where(np.isfinite(top), out, -np.inf)


def candidate_log_likelihoods(
    values: npt.ArrayLike,
    sets: npt.ArrayLike,
    weights: npt.ArrayLike,
    chosen: npt.ArrayLike,
    beta: float = 1.0,
) -> FloatArray:
    r"""``log Σ_C P(C) P(c_p | θ_k, C)`` for explicit candidate sets, ``(P, K)``.

    Args:
        values: Master value matrix ``U`` ``(K, n)``.
        sets: Candidate sets as membership masks ``(M, n)``, each non-empty.
        weights: ``P(C)`` ``(M,)``, non-negative (normalised here).
        chosen: Chosen master indices ``(P,)``.
        beta: Finite rationality ``β ≥ 0``.

    Returns:
        Log-likelihoods ``(P, K)``; ``-inf`` where no candidate with weight holds the choice.

    Raises:
        InvalidArgumentError: For masks of the wrong shape, an empty candidate, bad weights,
            chosen indices out of range or a bad ``beta``.

    Examples:
        >>> U = [[0.0, 1.0, 2.0]]
        >>> ll = candidate_log_likelihoods(U, [[1, 1, 0], [1, 1, 1]], [0.5, 0.5], [1], 0.0)
        >>> round(float(np.exp(ll[0, 0])), 6)  # (1/2 + 1/3) / 2
        0.416667
    """
    u = float_array(values, "values", 2)
    n = u.shape[1]
    s = bool_mask(sets, "sets", (None, n), allow_01=True)
    if s.shape[0] == 0:
        raise InvalidArgumentError(f"sets must have shape (M, {n}) with M >= 1, got {s.shape}")
    if not np.all(s.any(axis=1)):
        raise InvalidArgumentError("every candidate set must be non-empty")
    logw = _log_weights(weights, s.shape[0], "weights")
    c = index_array(chosen, "chosen", n)
    x = scaled_values(u, _finite_beta(beta, "candidate_log_likelihoods"))
    parts = []
    for m in range(s.shape[0]):
        inside = s[m, c]  # (P,)
        masks = np.repeat(s[m][None, :], c.size, axis=0)
        masks[~inside] = True  # placeholder set for cases outside: their term is -inf below
        ll = boltzmann_log_likelihoods(x, masks, c)
        ll[~inside] = -np.inf
        parts.append(ll + logw[m])
    return _logsumexp_rows(np.stack(parts))


def _probabilities(p: object, name: str = "p") -> float | FloatArray:
    """A probability in ``[0, 1]`` or a vector of them."""
    if as_array(p, name).ndim == 0:
        x = check_real(p, name)
        if not 0.0 <= x <= 1.0:
            raise InvalidArgumentError(f"{name} must hold probabilities in [0, 1], got {p!r}")
        return x
    arr = float_array(p, name, 1)
    if np.any((arr < 0) | (arr > 1)):
        raise InvalidArgumentError(f"{name} must hold probabilities in [0, 1], got {p!r:.80}")
    return arr


def _availability(p: npt.ArrayLike | float, n: int) -> FloatArray:
    arr = _probabilities(p)
    if isinstance(arr, float):
        return np.full(n, arr)
    if arr.shape != (n,):
        raise InvalidArgumentError(
            f"p must be a probability or an (n = {n},) array of probabilities in [0, 1]"
        )
    return arr


def availability_log_likelihoods(
    values: npt.ArrayLike,
    members: npt.ArrayLike,
    chosen: npt.ArrayLike,
    p: npt.ArrayLike | float,
    beta: float = 1.0,
) -> FloatArray:
    r"""``log P(c_p | θ_k)`` under independent availability within ``C_R``, ``(P, K)``.

    Each element ``j`` of the set ``members[p]`` is available with probability ``p_j``
    independently; the human picks from the available ones (Boltzmann, ``β``). The integral of
    the module docstring, vectorised over ``θ``.

    Args:
        values: Master value matrix ``U`` ``(K, n)``.
        members: The assumed sets ``C_R`` ``(P, n)``, boolean.
        chosen: Chosen master indices ``(P,)``, inside their sets.
        p: Availability, a probability or ``(n,)`` over the master elements.
        beta: Finite rationality ``β ≥ 0``.

    Returns:
        Log-likelihoods ``(P, K)`` (``-inf`` where ``p`` of the choice is 0).

    Raises:
        InvalidArgumentError: For bad shapes, probabilities outside ``[0, 1]``, a chosen element
            outside its set, or ``β = inf`` (not supported: use :class:`CandidateSetsRobot`).

    Examples:
        Two options of equal value, the other present with probability 1/2:
        ``P = 1/2 · 1 + 1/2 · 1/2 = 3/4``.

        >>> ll = availability_log_likelihoods([[0.0, 0.0]], [[True, True]], [0], [1.0, 0.5])
        >>> round(float(np.exp(ll[0, 0])), 12)
        0.75
    """
    u = float_array(values, "values", 2)
    n = u.shape[1]
    m, c = _cases(members, chosen, n)
    x = scaled_values(u, _finite_beta(beta, "independent availability"))
    pa = _availability(p, n)
    rows = np.arange(c.size)
    one_hot = np.zeros_like(m)
    one_hot[rows, c] = True
    certain = (m & (pa[None, :] == 1.0)) | one_hot  # the chosen element is present
    uncertain = m & (pa[None, :] > 0.0) & (pa[None, :] < 1.0) & ~one_hot
    with np.errstate(divide="ignore"):
        log_pi = np.log(pa[c])  # (P,)
    base = boltzmann_log_likelihoods(x, certain, c)  # log(w_i / Σ_certain w) = log(1 / A), (P, K)
    out = base + log_pi[:, None]
    for r in np.flatnonzero(uncertain.any(axis=1)):
        out[r] += _log_tail_integral(x, certain[r], uncertain[r], pa)
    return out


def _log_tail_integral(
    x: FloatArray, certain: BoolArray, uncertain: BoolArray, pa: FloatArray
) -> FloatArray:
    """``log J`` ``(K,)`` of one case: ``J = ∫ e^{-t} Π_j (q_j + p_j e^{-b_j t}) dt``."""
    xc = x[:, certain]
    top = xc.max(axis=1, keepdims=True)
    lse = top[:, 0] + np.log(np.exp(xc - top).sum(axis=1))  # (K,)
    return log_availability_integral(x[:, uncertain] - lse[:, None], pa[uncertain])


def robust_posterior(loglik: npt.ArrayLike, prior: Prior) -> BeliefBatch:
    """Beliefs from log-likelihoods ``(P, K)``: ``B_k ∝ p_k exp(loglik_k)`` in log space.

    Raises:
        ImpossibleObservationError: For a row whose likelihood is zero under every parameter
            with prior mass.

    Examples:
        >>> b = robust_posterior([[0.0, np.log(3.0)]], Prior([[0.0], [1.0]]))
        >>> b.probs.tolist()
        [[0.25, 0.75]]
    """
    check_instance(prior, Prior, "prior")
    ll = log_array(loglik, "loglik", 2)
    if ll.shape[1] != prior.k:
        raise InvalidArgumentError(f"loglik must be a (P, {prior.k}) array of log-likelihoods")
    possible = np.isfinite(ll) & (prior.weights[None, :] > 0)
    if not np.all(possible.any(axis=1)):
        bad = int(np.flatnonzero(~possible.any(axis=1))[0])
        raise ImpossibleObservationError(
            f"case {bad}: the observation has zero likelihood under every parameter with prior "
            "mass (the chosen element is in no candidate set with weight)"
        )
    return BeliefBatch(readonly(normalise_log_likelihoods(ll, prior.weights)), prior.thetas)


def _robot_posterior(loglik: FloatArray, prior: Prior, beta: float) -> BeliefBatch:
    """:func:`robust_posterior`, and the prior itself at ``β = 0``.

    At ``β = 0`` every ``P(c | θ, C)`` is free of ``θ``, so any mixture likelihood is constant
    in ``θ`` and the posterior is the prior exactly; returning it (after the impossibility
    check) gives :class:`~csmisspec_theory.models.robots.BoltzmannRobot`'s bits, which
    returns the prior at ``β = 0`` too, instead of a renormalised copy ``1e-16`` away.
    """
    beliefs = robust_posterior(loglik, prior)
    if beta != 0.0:
        return beliefs
    probs = np.broadcast_to(prior.weights, beliefs.probs.shape).copy()
    return BeliefBatch(readonly(probs), prior.thetas)


@dataclass(frozen=True, eq=False)
class CandidateSetsRobot:
    r"""A robot with an explicit distribution over the human's choice set (SPEC §6.4).

    ``P(c | θ) = Σ_C P(C) P(c | θ, C)`` over fixed candidate sets of the master set; the
    pipeline's ``members`` (the assumed set) is not used: the candidates replace it. A list
    holding only ``C_R`` gives :class:`~csmisspec_theory.models.robots.BoltzmannRobot`'s
    posterior bit for bit. Pass the correctly specified model as ``reference_model``.

    Attributes:
        sets: Candidate masks over the master set ``(M, n)``.
        weights: ``P(C)`` ``(M,)`` (uniform when ``None``).
        beta: Finite rationality ``β ≥ 0``.

    Examples:
        >>> robot = CandidateSetsRobot([[True, True, False], [True, True, True]])
        >>> b = robot.beliefs(np.array([[0.0, 1.0, 2.0], [0.0, -1.0, -2.0]]),
        ...                   np.ones((1, 3), bool), np.array([1]), Prior([[1.0], [-1.0]]))
        >>> b.probs.round(4).tolist()
        [[0.6551, 0.3449]]

        By hand: ``(e/(1+e) + e/(1+e+e²)) / 2 = 0.4879`` under ``θ = 1`` and ``0.2568`` under
        ``θ = −1``.
    """

    sets: npt.ArrayLike
    weights: npt.ArrayLike | None = None
    beta: float = 1.0

    def __post_init__(self) -> None:
        s = bool_mask(self.sets, "sets", (None, None))
        if s.shape[0] == 0 or not np.all(s.any(axis=1)):
            raise InvalidArgumentError(
                "sets must be a non-empty (M, n) boolean array of non-empty membership masks"
            )
        w = np.full(s.shape[0], 1.0) if self.weights is None else self.weights
        _log_weights(w, s.shape[0], "weights")
        sets = s.copy()
        sets.setflags(write=False)
        object.__setattr__(self, "sets", sets)
        object.__setattr__(self, "weights", readonly(float_array(w, "weights", 1).copy()))
        object.__setattr__(self, "beta", _finite_beta(self.beta, "CandidateSetsRobot"))

    def log_likelihoods(self, values: npt.ArrayLike, chosen: npt.ArrayLike) -> FloatArray:
        """``log P(c_p | θ_k)`` ``(P, K)`` (:func:`candidate_log_likelihoods`)."""
        assert self.weights is not None  # set in __post_init__
        return candidate_log_likelihoods(values, self.sets, self.weights, chosen, self.beta)

    def beliefs(
        self, values: FloatArray, members: BoolArray, chosen: IntArray, prior: Prior
    ) -> BeliefBatch:
        """The robust posteriors of the cases (``members`` is not used)."""
        u = _values_for(values, prior)
        if np.asarray(self.sets).shape[1] != u.shape[1]:
            raise InvalidArgumentError(
                f"the candidate sets cover {np.asarray(self.sets).shape[1]} master elements, "
                f"values has {u.shape[1]}"
            )
        return _robot_posterior(self.log_likelihoods(u, chosen), prior, self.beta)


@dataclass(frozen=True, eq=False)
class AvailabilityRobot:
    r"""A robot that believes each element of ``C_R`` is available with probability ``p_j``.

    The likelihood is :func:`availability_log_likelihoods` (exact, by the integral of SPEC
    §6.4); ``p ≡ 1`` is the paper's robot bit for bit.

    Attributes:
        p: Availability: a probability for every element, or ``(n,)`` over the master set.
        beta: Finite rationality ``β ≥ 0``.

    Examples:
        >>> robot = AvailabilityRobot(0.5)
        >>> b = robot.beliefs(np.array([[0.0, 1.0], [0.0, -1.0]]), np.ones((1, 2), bool),
        ...                   np.array([0]), Prior([[1.0], [-1.0]]))
        >>> b.probs.round(4).tolist()
        [[0.423, 0.577]]

        By hand: ``P(0 | θ) = ½ (½ + ½ / (1 + e^{±1}))``, i.e. 0.31724 and 0.43276.
    """

    p: npt.ArrayLike | float = 0.9
    beta: float = 1.0

    def __post_init__(self) -> None:
        arr = _probabilities(self.p)
        b = _finite_beta(self.beta, "AvailabilityRobot")
        object.__setattr__(self, "p", arr if isinstance(arr, float) else readonly(arr.copy()))
        object.__setattr__(self, "beta", b)

    def log_likelihoods(
        self, values: npt.ArrayLike, members: npt.ArrayLike, chosen: npt.ArrayLike
    ) -> FloatArray:
        """``log P(c_p | θ_k)`` ``(P, K)`` (:func:`availability_log_likelihoods`)."""
        return availability_log_likelihoods(values, members, chosen, self.p, self.beta)

    def beliefs(
        self, values: FloatArray, members: BoolArray, chosen: IntArray, prior: Prior
    ) -> BeliefBatch:
        """The robust posteriors of the cases."""
        u = _values_for(values, prior)
        return _robot_posterior(self.log_likelihoods(u, members, chosen), prior, self.beta)


@dataclass(frozen=True, eq=False)
class MarginalAvailabilityRobot:
    r"""Independent availability with a common ``p`` drawn from a grid prior, marginalised.

    ``P(c | θ) = Σ_g π_g P_{p_g}(c | θ)`` (log-sum-exp over the grid).

    Attributes:
        grid: Availability values ``p_g`` in ``[0, 1]``, ``(G,)``.
        weights: Prior weights ``π_g`` ``(G,)`` (uniform when ``None``).
        beta: Finite rationality ``β ≥ 0``.

    Examples:
        >>> robot = MarginalAvailabilityRobot((0.5, 1.0))
        >>> ll = robot.log_likelihoods([[0.0, 0.0]], [[True, True]], [0])
        >>> round(float(np.exp(ll[0, 0])), 12)  # (3/4 · 1/2 + 1/2) / 2, with p_i = p too
        0.4375
    """

    grid: Sequence[float] = (0.5, 0.7, 0.9, 1.0)
    weights: Sequence[float] | None = None
    beta: float = 1.0

    def __post_init__(self) -> None:
        g = float_array(self.grid, "grid", 1)
        if g.size == 0 or np.any((g < 0) | (g > 1)):
            raise InvalidArgumentError(f"grid must hold probabilities in [0, 1], got {self.grid}")
        w = np.full(g.size, 1.0) if self.weights is None else self.weights
        _log_weights(w, g.size, "weights")
        b = _finite_beta(self.beta, "MarginalAvailabilityRobot")
        object.__setattr__(self, "grid", tuple(float(v) for v in g))
        object.__setattr__(self, "weights", tuple(float(v) for v in np.asarray(w, float)))
        object.__setattr__(self, "beta", b)

    def log_likelihoods(
        self, values: npt.ArrayLike, members: npt.ArrayLike, chosen: npt.ArrayLike
    ) -> FloatArray:
        """``log Σ_g π_g P_{p_g}(c_p | θ_k)`` ``(P, K)``."""
        assert self.weights is not None  # set in __post_init__
        logw = _log_weights(self.weights, len(self.grid), "weights")
        parts = [
            availability_log_likelihoods(values, members, chosen, p, self.beta) + lw
            for p, lw in zip(self.grid, logw, strict=True)
        ]
        return _logsumexp_rows(np.stack(parts))

    def beliefs(
        self, values: FloatArray, members: BoolArray, chosen: IntArray, prior: Prior
    ) -> BeliefBatch:
        """The robust posteriors of the cases."""
        u = _values_for(values, prior)
        return _robot_posterior(self.log_likelihoods(u, members, chosen), prior, self.beta)
