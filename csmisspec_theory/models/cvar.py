r"""A risk-averse planner over a finite candidate set: mean plus CVaR under the belief (§6.4).

For a belief ``B`` over the grid ``θ_1 … θ_K`` and a candidate ``ξ`` with feature vector
``φ(ξ)``, the return ``r_k = θ_k · φ(ξ)`` is a random variable with ``P(r = r_k) = B_k``. The
planner maximises

.. math::

    \lambda\, \mathbb{E}_B[r] + (1 - \lambda)\, \mathrm{CVaR}_\alpha(r),
    \qquad
    \mathrm{CVaR}_\alpha(r) = \frac{1}{\alpha} \sum_k r_{(k)}
        \min\Bigl(B_{(k)}, \max\bigl(0, \alpha - \textstyle\sum_{l < k} B_{(l)}\bigr)\Bigr),

the mean of the worst ``α``-fraction of the return distribution (returns sorted ascending,
``r_{(1)} ≤ r_{(2)} ≤ …``; the atom at the boundary is split exactly). This is the linear
programme of BROIL (Brown et al. 2020) solved by sorting. ``α = 1`` and ``λ = 1`` are the mean;
ties go to the first candidate within ``1e-9`` of the best.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import linear_rewards
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.validation import (
    MAX_MAGNITUDE,
    TIE_TOL,
    as_sequence,
    check_real,
    float_array,
    readonly,
)

__all__ = ["CVaRPlanner", "cvar", "robust_objective"]

FloatArray = npt.NDArray[np.float64]


def _check_alpha_lam(alpha: object, lam: object) -> tuple[float, float]:
    a = check_real(alpha, "alpha", low=0.0, high=1.0)
    if a == 0.0:
        raise InvalidArgumentError("alpha must be a number in (0, 1], got 0")
    return a, check_real(lam, "lam", low=0.0, high=1.0)


def _returns_and_beliefs(returns: npt.ArrayLike, probs: npt.ArrayLike) -> tuple[
    FloatArray, FloatArray
]:  # fmt: skip
    """Returns ``(K, N)`` and beliefs ``(Q, K)`` on the simplex (every objective: finite)."""
    r = float_array(returns, "returns", 2)
    p = float_array(probs, "probs", 2)
    if p.shape[1] != r.shape[0]:
        raise InvalidArgumentError(
            f"probs (Q, K) and returns (K, N) must share K; got {p.shape} and {r.shape}"
        )
    if np.any((p < 0) | (p > 1)) or np.any(np.abs(p.sum(axis=1) - 1.0) > 1e-6):
        raise InvalidArgumentError("probs must be beliefs: rows of probabilities summing to 1")
    return r, p


def cvar(returns: npt.ArrayLike, probs: npt.ArrayLike, alpha: float) -> FloatArray:
    r"""``CVaR_α`` of discrete return distributions: the mean of the worst ``α``-fraction.

    Args:
        returns: Returns ``(K, N)``: ``returns[k, j]`` is candidate ``j``'s return under ``θ_k``.
        probs: Beliefs ``(Q, K)``, rows summing to one.
        alpha: The tail fraction, in ``(0, 1]``.

    Returns:
        ``(Q, N)``: the CVaR of each candidate under each belief.

    Raises:
        InvalidArgumentError: For mismatched shapes, ``alpha`` outside ``(0, 1]`` or belief
            rows off the simplex (each row in ``[0, 1]``, summing to 1 within ``1e-6``).

    Examples:
        Returns 0 and 10 with probabilities 0.2 and 0.8; the worst 30 % is 0.2 at 0 and 0.1
        at 10: ``(0 + 1) / 0.3``.

        >>> round(float(cvar([[0.0], [10.0]], [[0.2, 0.8]], 0.3)[0, 0]), 12)
        3.333333333333
    """
    a, _ = _check_alpha_lam(alpha, 1.0)
    r, p = _returns_and_beliefs(returns, probs)
    order = np.argsort(r, axis=0, kind="stable")  # (K, N) ascending per candidate
    r_sorted = np.take_along_axis(r, order, axis=0)  # (K, N)
    p_sorted = p[:, order]  # (Q, K, N)
    before = np.cumsum(p_sorted, axis=1) - p_sorted
    # the tail's weights, normalised before they multiply the returns: take ≤ α, so take / α
    # is exact to rounding for every α in (0, 1], subnormal α included (take · r / α is not:
    # α = 5e-324 gave 1.0 for a return of 0.79)
    weights = np.minimum(p_sorted, np.maximum(0.0, a - before)) / a
    out: FloatArray = np.einsum("qkn,kn->qn", weights, r_sorted)
    return out


def robust_objective(
    returns: npt.ArrayLike, probs: npt.ArrayLike, alpha: float, lam: float
) -> FloatArray:
    """``λ E_B[r] + (1 − λ) CVaR_α(r)`` of every candidate under every belief, ``(Q, N)``.

    Examples:
        >>> robust_objective([[0.0], [10.0]], [[0.2, 0.8]], 0.3, 0.5).round(6).tolist()
        [[5.666667]]
    """
    a, lm = _check_alpha_lam(alpha, lam)
    r, p = _returns_and_beliefs(returns, probs)
    mean = p @ r
    if lm == 1.0:
        out: FloatArray = mean
        return out
    return lm * mean + (1.0 - lm) * cvar(r, p, a)


class CVaRPlanner:
    r"""Plan from whole beliefs over a finite candidate set (a :class:`BeliefPlanner`).

    Args:
        features: Candidate feature rows ``(N, d)`` (e.g. the master set's).
        alpha: The CVaR tail fraction, in ``(0, 1]``.
        lam: The weight ``λ ∈ [0, 1]`` of the mean.
        plans: The candidate objects returned as plans (default: their indices).

    Raises:
        InvalidArgumentError: For an empty or non-finite feature matrix, ``alpha`` or ``lam``
            out of range, or a ``plans`` list of the wrong length.

    Examples:
        A safe option (return 1 under both θ) and a gamble (3 or −2):

        >>> planner = CVaRPlanner([[1.0, 1.0], [3.0, -2.0]], alpha=0.5, lam=0.0)
        >>> planner.plan_beliefs(np.array([[0.5, 0.5]]), np.array([[1.0, 0.0], [0.0, 1.0]]))[0]
        [0]
        >>> CVaRPlanner([[1.0, 1.0], [3.0, -2.0]], alpha=1.0, lam=0.0).plan_beliefs(
        ...     np.array([[0.8, 0.2]]), np.array([[1.0, 0.0], [0.0, 1.0]]))[0]
        [1]
    """

    def __init__(
        self,
        features: npt.ArrayLike,
        *,
        alpha: float = 0.25,
        lam: float = 0.5,
        plans: Sequence[Any] | None = None,
    ) -> None:
        f = float_array(features, "features", 2, max_magnitude=MAX_MAGNITUDE)
        if f.shape[0] == 0:
            raise InvalidArgumentError("features is empty; give at least one candidate")
        self.alpha, self.lam = _check_alpha_lam(alpha, lam)
        items = None if plans is None else as_sequence(plans, "plans")
        if items is not None and len(items) != f.shape[0]:
            raise InvalidArgumentError(f"plans has {len(items)} entries for {f.shape[0]} features")
        self.features: FloatArray = readonly(f.copy())
        self.candidates: list[Any] = list(range(f.shape[0])) if items is None else list(items)

    def scores(self, probs: npt.ArrayLike, thetas: npt.ArrayLike) -> FloatArray:
        """The objective of every candidate under every belief ``(Q, N)``."""
        t = float_array(thetas, "thetas", 2, max_magnitude=MAX_MAGNITUDE)
        if t.shape[1] != self.features.shape[1]:
            raise InvalidArgumentError(
                f"thetas have dimension {t.shape[1]}, the candidates {self.features.shape[1]}"
            )
        returns = linear_rewards(t, self.features)  # (K, N)
        return robust_objective(returns, probs, self.alpha, self.lam)

    def plan_beliefs(self, probs: FloatArray, thetas: FloatArray) -> tuple[list[Any], FloatArray]:
        """The best candidate of each belief row of ``probs`` ``(Q, K)`` and its features."""
        s = self.scores(probs, thetas)
        best = np.argmax(s >= s.max(axis=1, keepdims=True) - TIE_TOL, axis=1)
        return [self.candidates[int(b)] for b in best], self.features[best].copy()

    def __repr__(self) -> str:
        return f"CVaRPlanner(N={self.features.shape[0]}, alpha={self.alpha}, lam={self.lam})"
