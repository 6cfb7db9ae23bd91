r"""Boltzmann-rational (RRiC) Bayesian reward inference over a finite prior grid.

Implements the paper's Eq. 1–2 with the conventions of SPEC §2.3–2.4. For a choice set ``C`` with
feature rows :math:`\phi(c)`, parameters :math:`\theta_k` with prior weights :math:`p_k` and
rationality :math:`\beta`:

.. math::

    P(c \mid \theta, C) = \frac{\exp(\beta\,\theta\cdot\phi(c))}
                               {\sum_{c' \in C} \exp(\beta\,\theta\cdot\phi(c'))},
    \qquad
    B(\theta_k \mid c, C) \propto P(c \mid \theta_k, C)\, p_k .

Everything is computed in log space. The kernels sum in a fixed, sequential order over the
elements of a set and over the prior grid, so a posterior is the same to the last bit whether it
is computed alone (:func:`posterior`) or as one row of a batch (:func:`posterior_batch`), and
however the batch is composed or chunked.

Backends: ``"numpy"`` is the reference; ``"numba"`` (the ``compiled`` extra,
:mod:`~csmisspec_theory.core.compiled`) runs the same operations in compiled loops over the
members only and gives the same bits, and is the default whenever numba imports. Pass
``backend=`` or set ``CSMISSPEC_DP_BACKEND`` (``numpy`` forces the reference), the variable that
selects every compiled kernel of the package (:func:`default_backend`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.backends import BACKEND_VARIABLE, BACKENDS, default_backend
from csmisspec_theory.core.beliefs import (
    Belief,
    BeliefBatch,
    Prior,
    linear_rewards,
    row_sum,
)
from csmisspec_theory.errors import (
    ImpossibleObservationError,
    InvalidArgumentError,
    InvalidTypeError,
)
from csmisspec_theory.validation import (
    TIE_TOL,
    as_array,
    check_beta,
    check_index,
    float_array,
    readonly,
)

__all__ = [
    "ARGMAX_TOL",
    "BACKENDS",
    "Observation",
    "argmax_likelihoods",
    "boltzmann_log_likelihoods",
    "default_backend",
    "normalise_argmax_likelihoods",
    "normalise_log_likelihoods",
    "posterior",
    "posterior_batch",
    "posterior_values",
    "posterior_values_batch",
    "scaled_values",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

ARGMAX_TOL = TIE_TOL
"""Values within this of the maximum count as maximisers (``β = +inf``); the package's one tie
tolerance, :data:`csmisspec_theory.validation.TIE_TOL`."""

_CHUNK_BYTES = 2**20  # bytes of the largest (chunk, K, n) temporary of posterior_batch
_SMALL_BATCH = 2**16  # posterior batches below this many values (P·K·n): numpy by default


def _compiled(backend: str | None, work: int | None = None) -> bool:
    """Whether ``backend`` (``None``: :func:`default_backend`) is the compiled one.

    By default a batch of fewer than ``_SMALL_BATCH`` values (``work``) runs in numpy: the
    same bits, without numba's start-up (about 0.4 s a process) for a single posterior.
    """
    small = work is not None and work < _SMALL_BATCH and not os.environ.get(BACKEND_VARIABLE)
    name = ("numpy" if small else default_backend()) if backend is None else backend
    if name not in BACKENDS:
        raise InvalidArgumentError(f"backend must be one of {list(BACKENDS)}, got {name!r}")
    return name == "numba"


@dataclass(frozen=True, eq=False)
class Observation:
    r"""One piece of feedback, reduced to what inference needs (SPEC §6.1).

    An observation is (choice set, chosen element, grounding); for inference the grounding only
    matters through the value matrix ``U[k, c] = E_{ξ∼ψ_θk(c)}[r_θk(ξ)]``: one row per prior
    parameter, one column per element of the choice set. For a θ-independent grounding with
    feature expectations ``Φ`` ``(n, d)``, ``U = Φ θᵀ`` (:meth:`linear`).

    Attributes:
        values: ``U``, shape ``(K, n)``, finite.
        chosen: Column ``0 ≤ chosen < n`` of the chosen element.

    Raises:
        InvalidArgumentError: For a value matrix that is not a finite, non-empty ``(K, n)``
            array, or a chosen column out of range.

    Examples:
        >>> prior = Prior([[1.0], [-1.0]])
        >>> obs = Observation.linear([[0.0], [1.0]], 1, prior)
        >>> obs.values.tolist(), obs.chosen
        ([[0.0, 1.0], [-0.0, -1.0]], 1)
    """

    values: FloatArray
    chosen: int

    def __post_init__(self) -> None:
        u = float_array(self.values, "values", 2)
        if u.shape[0] < 1 or u.shape[1] < 1:
            raise InvalidArgumentError(
                f"values must have shape (K, n) with K, n >= 1, got {u.shape}"
            )
        object.__setattr__(self, "values", readonly(u))
        object.__setattr__(self, "chosen", check_index(self.chosen, u.shape[1]))

    @classmethod
    def linear(cls, features: npt.ArrayLike, chosen: int, prior: Prior) -> Observation:
        """The observation of a θ-independent grounding: ``U = Φ θᵀ`` over the prior's grid."""
        f = float_array(features, "features", 2)
        if f.shape[1] != prior.dim:
            raise InvalidArgumentError(
                f"features have {f.shape[1]} columns but the prior's parameters have dimension "
                f"{prior.dim}"
            )
        return cls(linear_rewards(prior.thetas, f), chosen)


def posterior(features: npt.ArrayLike, chosen: int, prior: Prior, beta: float = 1.0) -> Belief:
    r"""The RRiC posterior ``B(θ | c, C)`` after one choice (paper, Eq. 2).

    Args:
        features: Feature rows of the choice set ``C``, shape ``(n, d)``, one row per element
            (the grounding is the identity). Rows with equal features are distinct elements.
        chosen: Index ``0 ≤ chosen < n`` of the chosen element.
        prior: The prior over parameters (dimension ``d``).
        beta: Rationality ``β ≥ 0``. ``0`` returns the prior; ``math.inf`` is the argmax limit:
            ``P(c | θ, C) = 1/m`` when ``c`` is one of the ``m`` maximisers of ``θ·φ`` in ``C``
            (within ``1e-9``), else 0.

    Returns:
        The posterior :class:`Belief`.

    Raises:
        InvalidArgumentError: For an empty set, an index out of range, mismatched shapes,
            non-finite features, or a negative or NaN ``beta``.
        ImpossibleObservationError: With ``beta = inf``, when no parameter with prior mass makes
            the chosen element a maximiser.

    Examples:
        Two options, the second chosen, a prior over "likes feature" and "dislikes feature":

        >>> prior = Prior([[1.0], [-1.0]])
        >>> b = posterior([[0.0], [1.0]], chosen=1, prior=prior, beta=1.0)
        >>> b.probs.round(4).tolist()
        [0.7311, 0.2689]
    """
    f = float_array(features, "features", 2)
    n = f.shape[0]
    if n == 0:
        raise InvalidArgumentError("features is empty; a choice set needs at least one element")
    idx = check_index(chosen, n)
    batch = posterior_batch(f, np.ones((1, n), dtype=bool), np.array([idx]), prior, beta)
    return batch[0]


def posterior_values(values: npt.ArrayLike, chosen: int, prior: Prior, beta: float = 1.0) -> Belief:
    r"""The RRiC posterior from a value matrix ``U`` ``(K, n)`` (paper, Eq. 2; SPEC §6.1).

    ``posterior(Φ, c, prior, β)`` is ``posterior_values(Φ θᵀ, c, prior, β)`` to the last bit;
    this form also serves θ-dependent groundings (world state), where ``U`` is not ``Φ θᵀ``.

    Examples:
        >>> prior = Prior([[1.0], [-1.0]])
        >>> posterior_values([[0.0, 1.0], [0.0, -1.0]], 1, prior).probs.round(4).tolist()
        [0.7311, 0.2689]
    """
    from csmisspec_theory.core.sequential import posterior_sequence  # builds on this module

    obs = Observation(float_array(values, "values", 2), chosen)
    return posterior_sequence([obs], prior, beta)


def posterior_batch(
    features: npt.ArrayLike,
    members: npt.ArrayLike,
    chosen: npt.ArrayLike | Sequence[int],
    prior: Prior,
    beta: float = 1.0,
    *,
    backend: str | None = None,
) -> BeliefBatch:
    r"""Posteriors for many (choice set, chosen element) cases over one feature matrix.

    Each case ``p`` is a subset of the rows of a shared feature matrix (the master set), given
    by a membership mask, and the chosen row. Row ``p`` of the result equals
    ``posterior(features[members[p]], position of chosen[p] in that subset, prior, beta)`` to
    the last bit, whatever the other rows are. It is :func:`posterior_values_batch` on the
    value matrix ``U = Φ θᵀ``.

    Args:
        features: Master feature matrix, shape ``(n, d)``.
        members: Membership masks, shape ``(P, n)``, boolean; row ``p`` is the set ``C_p``.
        chosen: Chosen row indices into ``features``, shape ``(P,)``; ``members[p, chosen[p]]``
            must be true.
        prior: The prior (dimension ``d``).
        beta: Rationality, as in :func:`posterior`.
        backend: A name in :data:`BACKENDS`; ``None``: :func:`default_backend` (numpy for a
            batch of fewer than 65,536 values unless the environment variable names numba).
            It changes the speed, never a bit of the result.

    Returns:
        A :class:`BeliefBatch` with ``.probs`` of shape ``(P, K)``.

    Raises:
        InvalidArgumentError: For mismatched shapes, an empty set, a chosen row outside its set,
            non-finite features, a bad ``beta``, ``β·reward`` beyond the float range, or an
            unknown backend.
        MissingExtraError: For ``backend="numba"`` without numba.
        ImpossibleObservationError: With ``beta = inf``, for a case no parameter can explain.

    Notes:
        Memory is bounded by processing the cases in chunks; time is ``O(P·K·n)``.

    Examples:
        >>> prior = Prior([[1.0], [-1.0]])
        >>> F = [[0.0], [1.0], [2.0]]
        >>> masks = [[True, True, False], [True, True, True]]
        >>> b = posterior_batch(F, masks, [1, 1], prior)
        >>> b.probs.round(4).tolist()
        [[0.7311, 0.2689], [0.5, 0.5]]
    """
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    f = float_array(features, "features", 2)
    if f.shape[1] != prior.dim:
        raise InvalidArgumentError(
            f"features have {f.shape[1]} columns but the prior's parameters have dimension "
            f"{prior.dim}"
        )
    return posterior_values_batch(
        linear_rewards(prior.thetas, f), members, chosen, prior, beta, backend=backend
    )


def posterior_values_batch(
    values: npt.ArrayLike,
    members: npt.ArrayLike,
    chosen: npt.ArrayLike | Sequence[int],
    prior: Prior,
    beta: float = 1.0,
    *,
    backend: str | None = None,
) -> BeliefBatch:
    r"""Posteriors for many (choice set, chosen element) cases over one value matrix.

    The batched kernel of every posterior in the package. Row ``p`` is the posterior of the
    subset ``members[p]`` of the master elements (columns of ``values``) with the chosen column
    ``chosen[p]``; it does not depend on the other rows, to the last bit.

    Args:
        values: Master value matrix ``U``, shape ``(K, n)``: ``U[k, c]`` is the value of element
            ``c`` under parameter ``θ_k`` (SPEC §6.1).
        members: Membership masks, shape ``(P, n)``, boolean.
        chosen: Chosen columns, shape ``(P,)``, each inside its set.
        prior: The prior (``K`` parameters).
        beta: Rationality, as in :func:`posterior`.
        backend: As in :func:`posterior_batch`.

    Returns:
        A :class:`BeliefBatch` with ``.probs`` of shape ``(P, K)``.

    Raises:
        InvalidArgumentError: As :func:`posterior_batch`.
        ImpossibleObservationError: With ``beta = inf``, for a case no parameter can explain.

    Examples:
        >>> prior = Prior([[1.0], [-1.0]])
        >>> U = [[0.0, 1.0], [0.0, -1.0]]
        >>> posterior_values_batch(U, [[True, True]], [1], prior).probs.round(4).tolist()
        [[0.7311, 0.2689]]
    """
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    rewards = float_array(values, "values", 2)
    if rewards.shape[0] != prior.k:
        raise InvalidArgumentError(
            f"values must have K = {prior.k} rows (one per prior parameter), got {rewards.shape}"
        )
    n = rewards.shape[1]
    m, c = _check_cases(members, chosen, n)
    b = check_beta(beta)
    P, K = m.shape[0], prior.k
    name = "numba" if _compiled(backend, P * K * n) else "numpy"
    if b == 0.0:
        probs = np.broadcast_to(prior.weights, (P, K)).copy()
        return BeliefBatch(readonly(probs), prior.thetas)
    x = rewards if math.isinf(b) else scaled_values(rewards, b)
    chunk = max(1, _CHUNK_BYTES // (8 * K * max(n, 1)))
    out = np.empty((P, K), dtype=np.float64)
    for lo in range(0, P, chunk):
        hi = min(P, lo + chunk)
        if math.isinf(b):
            lik = argmax_likelihoods(x, m[lo:hi], c[lo:hi], name)
            out[lo:hi] = normalise_argmax_likelihoods(lik, prior.weights, lo, name)
        else:
            loglik = boltzmann_log_likelihoods(x, m[lo:hi], c[lo:hi], backend=name)
            out[lo:hi] = normalise_log_likelihoods(loglik, prior.weights, backend=name)
    return BeliefBatch(readonly(out), prior.thetas)


def _check_cases(
    members: npt.ArrayLike, chosen: npt.ArrayLike | Sequence[int], n: int
) -> tuple[BoolArray, IntArray]:
    """Validate ``(P, n)`` membership masks and ``(P,)`` chosen columns inside them."""
    m = as_array(members, "members")
    if m.dtype != np.bool_:
        raise InvalidTypeError(f"members must be a boolean array, got dtype {m.dtype}")
    if m.ndim != 2 or m.shape[1] != n:
        raise InvalidArgumentError(f"members must have shape (P, {n}), got {m.shape}")
    try:
        c = np.asarray(chosen)
    except (TypeError, ValueError):
        raise InvalidTypeError("chosen must be an array of integer indices") from None
    if c.ndim != 1 or c.shape[0] != m.shape[0]:
        raise InvalidArgumentError(f"chosen must have shape ({m.shape[0]},), got {c.shape}")
    if c.size and not np.issubdtype(c.dtype, np.integer):
        raise InvalidTypeError(f"chosen must hold integer indices, got dtype {c.dtype}")
    c = c.astype(np.intp)
    if np.any((c < 0) | (c >= n)):
        bad = int(np.flatnonzero((c < 0) | (c >= n))[0])
        raise InvalidArgumentError(f"chosen[{bad}] = {c[bad]} is outside 0..{n - 1}")
    sizes = m.sum(axis=1)
    if np.any(sizes == 0):
        bad = int(np.flatnonzero(sizes == 0)[0])
        raise InvalidArgumentError(f"members[{bad}] is an empty choice set")
    inside = m[np.arange(m.shape[0]), c]
    if not np.all(inside):
        bad = int(np.flatnonzero(~inside)[0])
        raise InvalidArgumentError(f"chosen[{bad}] = {c[bad]} is not a member of set {bad}")
    return m, c


def scaled_values(rewards: FloatArray, beta: float) -> FloatArray:
    """``β · U`` of a value matrix, refusing a product beyond the float range.

    Raises:
        InvalidArgumentError: When ``β · U`` overflows float64.
    """
    try:
        with np.errstate(over="raise", invalid="raise", under="ignore"):
            x = beta * rewards  # (K, n); underflow to 0 (tiny beta) is harmless
    except FloatingPointError:
        raise InvalidArgumentError(
            f"beta * reward overflows float64 (beta={beta}); rescale the rewards or beta"
        ) from None
    if not np.all(np.isfinite(x)):
        raise InvalidArgumentError(
            f"beta * reward overflows float64 (beta={beta}); rescale the rewards or beta"
        )
    return x


def boltzmann_log_likelihoods(
    x: FloatArray, members: BoolArray, chosen: IntArray, *, backend: str | None = None
) -> FloatArray:
    """Log-likelihoods ``log P(c_p | θ_k, C_p)``, ``(P, K)``, from ``x = β·U`` (log-sum-exp).

    The paper's Eq. 1 for cases given as membership masks ``(P, n)`` and chosen columns
    ``(P,)``, in the fixed summation order of every posterior of the package (a robot model
    built on it gives the same bits, with either backend: :func:`posterior_batch`).
    """
    if _compiled(backend):
        from csmisspec_theory.core import compiled

        return compiled.boltzmann_log_likelihoods(x, members, chosen)
    masked = np.where(members[:, None, :], x[None, :, :], -np.inf)  # (p, K, n)
    top = masked.max(axis=2)  # (p, K), finite: every set is non-empty
    with np.errstate(under="ignore"):
        # exp(-inf) = 0 for non-members; underflow to 0 is the intended log-sum-exp behaviour.
        scaled = np.exp(masked - top[:, :, None])
        total = row_sum(scaled)  # in element order: members and masks give the same bits
        loglik: FloatArray = x[:, chosen].T - top - np.log(total)  # (p, K)
    return loglik


def normalise_log_likelihoods(
    loglik: FloatArray, weights: FloatArray, *, backend: str | None = None
) -> FloatArray:
    """Posterior rows ``B_k ∝ p_k exp(loglik_k)`` of log-likelihoods ``(P, K)``, in log space."""
    with np.errstate(under="ignore"):
        with np.errstate(divide="ignore"):
            logw = np.where(weights > 0, np.log(np.where(weights > 0, weights, 1.0)), -np.inf)
        if _compiled(backend):
            from csmisspec_theory.core import compiled

            return compiled.normalise_log_likelihoods(loglik, logw)
        lp = loglik + logw[None, :]
        lp_top = lp.max(axis=1, keepdims=True)
        unnorm = np.exp(lp - lp_top)
        probs: FloatArray = unnorm / row_sum(unnorm)[:, None]
    return probs


def argmax_likelihoods(
    rewards: FloatArray, members: BoolArray, chosen: IntArray, backend: str | None = None
) -> FloatArray:
    """Likelihoods for ``beta = +inf``: ``1/m`` over the ``m`` maximisers, else 0, ``(p, K)``."""
    if _compiled(backend):
        from csmisspec_theory.core import compiled

        return compiled.argmax_likelihoods(rewards, members, chosen, ARGMAX_TOL)
    masked = np.where(members[:, None, :], rewards[None, :, :], -np.inf)  # (p, K, n)
    top = masked.max(axis=2)
    is_max = members[:, None, :] & (rewards[None, :, :] >= top[:, :, None] - ARGMAX_TOL)
    count = is_max.sum(axis=2)  # (p, K) >= 1
    rows = np.arange(members.shape[0])
    chosen_max = is_max[rows, :, chosen]  # (p, K)
    lik: FloatArray = np.where(chosen_max, 1.0 / count, 0.0)
    return lik


def normalise_argmax_likelihoods(
    lik: FloatArray, weights: FloatArray, offset: int, backend: str | None = None
) -> FloatArray:
    """Normalise ``lik · p_k`` per row; a row with no mass is an impossible observation."""
    if _compiled(backend):
        from csmisspec_theory.core import compiled

        probs, total = compiled.normalise_likelihoods(lik, weights)  # the same bits
    else:
        unnorm = lik * weights[None, :]
        total = row_sum(unnorm)
        with np.errstate(under="ignore", divide="ignore", invalid="ignore"):
            probs = unnorm / total[:, None]  # a row of total 0 is refused below
    if np.any(total <= 0):
        bad = offset + int(np.flatnonzero(total <= 0)[0])
        raise ImpossibleObservationError(
            f"case {bad}: with beta = inf the chosen element maximises the reward of no "
            "parameter with prior mass, so the observation is impossible under the model"
        )
    return probs
