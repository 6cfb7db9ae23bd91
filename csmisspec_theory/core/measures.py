r"""The paper's measures of a misspecified inference: entropy change and regret (Section 4.3).

For a tuple ``⟨C_R, C_H⟩`` and the human's choice ``c_H``, let ``B_H = B(· | c_H, C_H)`` (the
correct belief) and ``B_R = B(· | c_H, C_R)`` (the misspecified one):

* entropy change ``ΔH = H(B_H) − H(B_R)``: positive when misspecification makes the robot
  overconfident;
* regret ``r_θ*(ξ*(θ̄_H)) − r_θ*(ξ*(θ̄_R))``: the true return lost by planning with the
  misspecified mean parameters instead of the correct ones. It can be negative.

Both are *anti-symmetric* in the two beliefs, the property behind the paper's Theorem 1: swapping
the beliefs negates the value exactly (in floating point too, since ``a − b = −(b − a)``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Belief, linear_rewards
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import TIE_TOL, float_array

__all__ = [
    "BeliefPlanner",
    "ChoicePlanner",
    "PlanFunction",
    "Planner",
    "belief_plan_returns",
    "choice_planner",
    "entropy_change",
    "plan_returns",
    "regret",
    "true_return",
]

FloatArray = npt.NDArray[np.float64]

PlanFunction = Callable[[FloatArray], npt.ArrayLike]
"""A plan function: maps parameters ``θ`` (shape ``(d,)``) to the feature vector ``φ(ξ*(θ))`` of
the plan that is optimal for ``θ``."""


@runtime_checkable
class Planner(Protocol):
    """A world's planner, batched over parameters (step 4 of the evaluation pipeline)."""

    def plan(self, thetas: FloatArray) -> tuple[Sequence[Any], FloatArray]:
        """One optimal plan per parameter row of ``thetas`` ``(M, d)``, and its features.

        Returns:
            ``(plans, features)``: ``M`` plan objects and their feature vectors ``(M, d)``;
            the true return of a plan is ``θ*·φ(plan)``.
        """
        ...


@runtime_checkable
class BeliefPlanner(Protocol):
    """A planner that plans from whole beliefs, not only their means (e.g. risk-averse CVaR).

    When a problem's planner has this method, the pipeline calls it with the beliefs instead of
    calling :meth:`Planner.plan` with their mean parameters.
    """

    def plan_beliefs(
        self, probs: FloatArray, thetas: FloatArray
    ) -> tuple[Sequence[Any], FloatArray]:
        """One plan per belief row of ``probs`` ``(Q, K)`` over the grid ``thetas`` ``(K, d)``."""
        ...


def plan_returns(
    planner: Planner, thetas: npt.ArrayLike, theta_star: npt.ArrayLike
) -> tuple[list[Any], npt.NDArray[np.intp], FloatArray]:
    """Plan for every parameter row and score each plan with the true parameters.

    The planner is called once, on the distinct rows (``numpy.unique``); the result does not
    depend on how the rows repeat.

    Args:
        planner: The world's planner.
        thetas: Parameters, ``(M, d)`` (usually beliefs' means).
        theta_star: The true parameters ``(d,)``.

    Returns:
        ``(plans, index, returns)``: the plans of the distinct rows, each row's index into them
        ``(M,)``, and each row's true return ``θ*·φ(plan)`` ``(M,)``.

    Examples:
        >>> plans, index, returns = plan_returns(
        ...     ChoicePlanner([[0.0], [1.0]]), [[1.0], [-1.0], [1.0]], [1.0])
        >>> plans, index.tolist(), returns.tolist()
        ([0, 1], [1, 0, 1], [1.0, 0.0, 1.0])
    """
    t = float_array(thetas, "thetas", 2)
    star = float_array(theta_star, "theta_star", 1)
    if t.shape[0] == 0:
        return [], np.zeros(0, dtype=np.intp), np.zeros(0)
    distinct, inverse = np.unique(t, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1).astype(np.intp)
    plans, plan_features = planner.plan(distinct)
    returns = linear_rewards(star[None, :], np.asarray(plan_features))[0]
    return list(plans), inverse, returns[inverse]


def entropy_change(belief_h: Belief, belief_r: Belief) -> float:
    """Entropy change ``ΔH = H(B_H) − H(B_R)`` in nats.

    Args:
        belief_h: The correctly specified belief ``B_H``.
        belief_r: The misspecified belief ``B_R``.

    Returns:
        ``ΔH``; positive means the misspecified robot is more confident (overconfident).

    Examples:
        >>> from csmisspec_theory.core.inference import Prior, posterior
        >>> prior = Prior([[1.0], [-1.0]])
        >>> b_h = posterior([[0.0], [1.0]], 1, prior)
        >>> entropy_change(b_h, b_h)
        0.0

    Raises:
        InvalidTypeError: If either argument is not a :class:`Belief`.
    """
    if not isinstance(belief_h, Belief) or not isinstance(belief_r, Belief):
        raise InvalidTypeError(
            "belief_h and belief_r must be Belief objects, got "
            f"{type(belief_h).__name__} and {type(belief_r).__name__}"
        )
    return belief_h.entropy() - belief_r.entropy()


def true_return(theta_star: npt.ArrayLike, plan_features: npt.ArrayLike) -> float:
    """The return ``θ*·φ`` of a plan with feature vector ``φ`` (fixed summation order).

    Examples:
        >>> true_return([1.0, -2.0], [3.0, 1.0])
        1.0
    """
    t = float_array(theta_star, "theta_star", 1).reshape(1, -1)
    f = float_array(plan_features, "plan_features", 1).reshape(1, -1)
    return float(linear_rewards(t, f)[0, 0])


def regret(
    belief_h: Belief,
    belief_r: Belief,
    theta_star: npt.ArrayLike,
    planner: Planner | PlanFunction,
) -> float:
    """Regret of planning with the misspecified belief instead of the correct one.

    ``θ*·φ(ξ*(θ̄_H)) − θ*·φ(ξ*(θ̄_R))`` where ``θ̄`` is a belief's mean (paper, Section 4.3).

    Args:
        belief_h: The correctly specified belief ``B_H``.
        belief_r: The misspecified belief ``B_R``.
        theta_star: The true parameters ``θ*``, shape ``(d,)``.
        planner: A :class:`Planner` (e.g. :class:`ChoicePlanner`, or a world's planner), or a
            plain function from mean parameters to the features of the optimal plan, e.g.
            ``lambda th: optimal_trajectory(world, th).features``.

    Returns:
        The regret; negative when misspecification happens to help.

    Examples:
        >>> from csmisspec_theory.core.inference import Prior, posterior
        >>> prior = Prior([[1.0], [-1.0]])
        >>> options = [[0.0], [1.0]]
        >>> b = posterior(options, 1, prior)
        >>> regret(b, b, [1.0], choice_planner(options))
        0.0
    """
    if not isinstance(belief_h, Belief) or not isinstance(belief_r, Belief):
        raise InvalidTypeError("belief_h and belief_r must be Belief objects")
    if isinstance(planner, Planner):
        _, _, returns = plan_returns(
            planner, np.stack([belief_h.mean(), belief_r.mean()]), theta_star
        )
        return float(returns[0]) - float(returns[1])
    if not callable(planner):
        raise InvalidTypeError(f"planner must be a Planner or a callable, got {planner!r}")
    ret_h = true_return(theta_star, planner(belief_h.mean()))
    ret_r = true_return(theta_star, planner(belief_r.mean()))
    return ret_h - ret_r


class ChoicePlanner:
    """A planner over a finite set of options with feature rows ``options`` ``(n, d)``.

    For each parameter it picks the first option whose reward ``θ·φ`` is within ``1e-9`` of the
    best, the same tie rule as the gridworld planner. It is a :class:`Planner` (batched
    :meth:`plan`) and a :data:`PlanFunction` (call it with one ``θ``).

    Raises:
        InvalidArgumentError: If ``options`` is not a non-empty ``(n, d)`` array of finite
            values.

    Examples:
        >>> plan = ChoicePlanner([[0.0, 1.0], [1.0, 0.0]])
        >>> plan(np.array([2.0, 1.0])).tolist()
        [1.0, 0.0]
    """

    def __init__(self, options: npt.ArrayLike) -> None:
        opts = float_array(options, "options", 2).copy()
        if opts.shape[0] == 0:
            raise InvalidArgumentError(
                f"options must be a non-empty (n, d) array of finite values, got shape {opts.shape}"
            )
        opts.setflags(write=False)
        self.options = opts

    def plan(self, thetas: FloatArray) -> tuple[list[int], FloatArray]:
        """The chosen option of each row of ``thetas`` ``(M, d)``: its index and its features."""
        values = linear_rewards(float_array(thetas, "thetas", 2), self.options)
        best = np.argmax(values >= values.max(axis=1, keepdims=True) - TIE_TOL, axis=1)
        return [int(b) for b in best], self.options[best].copy()

    def __call__(self, theta: FloatArray) -> FloatArray:
        """The features of the option chosen for one parameter vector ``theta`` ``(d,)``."""
        _, feats = self.plan(float_array(theta, "theta", 1).reshape(1, -1))
        chosen: FloatArray = feats[0]
        return chosen


def belief_plan_returns(
    planner: BeliefPlanner, probs: npt.ArrayLike, thetas: npt.ArrayLike, theta_star: npt.ArrayLike
) -> tuple[list[Any], npt.NDArray[np.intp], FloatArray]:
    """Like :func:`plan_returns`, for a planner of whole beliefs ``probs`` ``(Q, K)``.

    The planner is called once, on the distinct belief rows.
    """
    p = float_array(probs, "probs", 2)
    star = float_array(theta_star, "theta_star", 1)
    if p.shape[0] == 0:
        return [], np.zeros(0, dtype=np.intp), np.zeros(0)
    distinct, inverse = np.unique(p, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1).astype(np.intp)
    plans, plan_features = planner.plan_beliefs(distinct, float_array(thetas, "thetas", 2))
    returns = linear_rewards(star[None, :], np.asarray(plan_features))[0]
    return list(plans), inverse, returns[inverse]


def choice_planner(options: npt.ArrayLike) -> ChoicePlanner:
    """A :class:`ChoicePlanner` over ``options`` ``(n, d)`` (kept for existing callers).

    Examples:
        >>> plan = choice_planner([[0.0, 1.0], [1.0, 0.0]])
        >>> plan(np.array([2.0, 1.0])).tolist()
        [1.0, 0.0]
    """
    return ChoicePlanner(options)
