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

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.inference import ARGMAX_TOL, Belief, linear_rewards

__all__ = ["Planner", "choice_planner", "entropy_change", "regret", "true_return"]

Planner = Callable[[npt.NDArray[np.float64]], npt.ArrayLike]
"""A planner: maps parameters ``θ`` (shape ``(d,)``) to the feature vector ``φ(ξ*(θ))`` of the
plan that is optimal for ``θ``."""


def entropy_change(belief_h: Belief, belief_r: Belief) -> float:
    """Entropy change ``ΔH = H(B_H) − H(B_R)`` in nats.

    Args:
        belief_h: The correctly specified belief ``B_H``.
        belief_r: The misspecified belief ``B_R``.

    Returns:
        ``ΔH``; positive means the misspecified robot is more confident (overconfident).

    Examples:
        >>> from csmisspec_theory.inference import Prior, posterior
        >>> prior = Prior([[1.0], [-1.0]])
        >>> b_h = posterior([[0.0], [1.0]], 1, prior)
        >>> entropy_change(b_h, b_h)
        0.0
    """
    return belief_h.entropy() - belief_r.entropy()


def true_return(theta_star: npt.ArrayLike, plan_features: npt.ArrayLike) -> float:
    """The return ``θ*·φ`` of a plan with feature vector ``φ`` (fixed summation order).

    Examples:
        >>> true_return([1.0, -2.0], [3.0, 1.0])
        1.0
    """
    t = np.asarray(theta_star, dtype=np.float64).reshape(1, -1)
    f = np.asarray(plan_features, dtype=np.float64).reshape(1, -1)
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
        raise InvalidArgumentError(
            "theta_star and the plan's features must be finite; got "
            f"{t[0].tolist()} and {f[0].tolist()}"
        )
    return float(linear_rewards(t, f)[0, 0])


def regret(
    belief_h: Belief, belief_r: Belief, theta_star: npt.ArrayLike, planner: Planner
) -> float:
    """Regret of planning with the misspecified belief instead of the correct one.

    ``θ*·φ(ξ*(θ̄_H)) − θ*·φ(ξ*(θ̄_R))`` where ``θ̄`` is a belief's mean (paper, Section 4.3).

    Args:
        belief_h: The correctly specified belief ``B_H``.
        belief_r: The misspecified belief ``B_R``.
        theta_star: The true parameters ``θ*``, shape ``(d,)``.
        planner: Maps mean parameters to the features of the optimal plan; for a finite set of
            options see :func:`choice_planner`; for the gridworld,
            ``lambda th: optimal_trajectory(world, th).features``.

    Returns:
        The regret; negative when misspecification happens to help.

    Examples:
        >>> from csmisspec_theory.inference import Prior, posterior
        >>> prior = Prior([[1.0], [-1.0]])
        >>> options = [[0.0], [1.0]]
        >>> b = posterior(options, 1, prior)
        >>> regret(b, b, [1.0], choice_planner(options))
        0.0
    """
    ret_h = true_return(theta_star, planner(belief_h.mean()))
    ret_r = true_return(theta_star, planner(belief_r.mean()))
    return ret_h - ret_r


def choice_planner(options: npt.ArrayLike) -> Planner:
    """A planner over a finite set of options with feature rows ``options`` ``(n, d)``.

    It returns the features of the first option whose reward ``θ·φ`` is within ``1e-9`` of the
    best, the same tie rule as the gridworld planner.

    Raises:
        InvalidArgumentError: If ``options`` is not a non-empty ``(n, d)`` array of finite
            values.

    Examples:
        >>> plan = choice_planner([[0.0, 1.0], [1.0, 0.0]])
        >>> plan(np.array([2.0, 1.0])).tolist()
        [1.0, 0.0]
    """
    opts = np.asarray(options, dtype=np.float64)
    if opts.ndim != 2 or opts.shape[0] == 0 or not np.all(np.isfinite(opts)):
        raise InvalidArgumentError(
            f"options must be a non-empty (n, d) array of finite values, got shape {opts.shape}"
        )

    def plan(theta: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        values = linear_rewards(np.asarray(theta, dtype=np.float64).reshape(1, -1), opts)[0]
        best = int(np.flatnonzero(values >= values.max() - ARGMAX_TOL)[0])
        chosen: npt.NDArray[np.float64] = opts[best].copy()
        return chosen

    return plan
