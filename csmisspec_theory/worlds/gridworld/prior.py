"""The paper's prior over the gridworld's reward parameters and its true parameters (SPEC §2.4).

θ = ``(w_lava, w_goal, w_alive)``: :data:`DEFAULT_K` points on the unit circle of
``(w_lava, w_alive)`` with a fixed goal weight, and ``θ*`` the point nearest 225°.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import MAX_MAGNITUDE, check_real, check_size, is_real

__all__ = [
    "DEFAULT_K",
    "DEFAULT_W_GOAL",
    "circle_prior",
    "default_theta_star",
    "default_theta_star_index",
    "theta_star_at",
]

FloatArray = npt.NDArray[np.float64]

DEFAULT_K = 72
"""Points of the paper's prior circle (SPEC §2.4); the one home of the number."""

MAX_PRIOR_POINTS = 10**6
"""The most points :func:`circle_prior` lays out: every evaluation plans for each point and
keeps a ``K × n`` value matrix, so a million points is already hours of planning."""

DEFAULT_W_GOAL = 2.0
"""The prior's fixed goal weight (paper, Section 4.1)."""


def circle_prior(k: int = DEFAULT_K, w_goal: float = DEFAULT_W_GOAL) -> Prior:
    r"""The paper's prior: ``K`` points on the unit circle of ``(w_lava, w_alive)``.

    Point ``k`` has angle ``φ_k = 2πk/K`` and parameters
    ``θ_k = (cos φ_k, w_goal, sin φ_k)`` in the order ``(w_lava, w_goal, w_alive)``; weights are
    uniform (paper, Section 4.1; SPEC §2.4).

    Args:
        k: The number of grid points, in ``1..MAX_PRIOR_POINTS``.
        w_goal: The fixed goal weight.

    Returns:
        The :class:`Prior`, ``.thetas`` of shape ``(k, 3)``.

    Raises:
        InvalidTypeError: If ``k`` is not an integer or ``w_goal`` not a real number.
        InvalidArgumentError: If ``k`` is outside ``1..MAX_PRIOR_POINTS`` or ``w_goal`` is not
            finite.

    Notes:
        The paper writes "the circle where ``w_lava + w_alive = 1``"; a circle needs
        ``w_lava² + w_alive² = 1``, which is what we use.

    Examples:
        >>> circle_prior(4).thetas.round(12).tolist()
        [[1.0, 2.0, 0.0], [0.0, 2.0, 1.0], [-1.0, 2.0, 0.0], [-0.0, 2.0, -1.0]]
    """
    kk = _check_k(k)
    if not is_real(w_goal):
        raise InvalidTypeError(f"w_goal must be a real number, got {w_goal!r}")
    check_real(w_goal, "w_goal", max_magnitude=MAX_MAGNITUDE)
    phi = 2.0 * np.pi * np.arange(kk) / kk
    thetas = np.stack([np.cos(phi), np.full(kk, float(w_goal)), np.sin(phi)], axis=1)
    return Prior(thetas)


def _check_k(k: object) -> int:
    return check_size(k, "k", limit=MAX_PRIOR_POINTS)


def default_theta_star_index(k: int = DEFAULT_K) -> int:
    """Index of the default true parameters in :func:`circle_prior`: the point nearest 225°.

    ``⌊5K/8 + ½⌋ mod K`` (halves rounded up); 45 for ``K = 72``.

    Examples:
        >>> default_theta_star_index(72)
        45
    """
    kk = _check_k(k)
    return (5 * kk + 4) // 8 % kk


def default_theta_star(k: int = DEFAULT_K, w_goal: float = DEFAULT_W_GOAL) -> FloatArray:
    """The default true parameters ``θ*``: lava and living both costly (SPEC §2.4).

    The grid point of :func:`circle_prior` nearest 225°, ``(−√½, 2, −√½)`` for ``K = 72``.

    Examples:
        >>> default_theta_star().round(6).tolist()
        [-0.707107, 2.0, -0.707107]
    """
    return np.array(circle_prior(k, w_goal).thetas[default_theta_star_index(k)])


def theta_star_at(prior: Prior, index: int | None = None) -> FloatArray:
    """The true parameters ``θ*``: row ``index`` of the prior's grid.

    ``None`` is the default of SPEC §2.4, the point nearest 225° of a circle prior.

    Raises:
        InvalidArgumentError: For an index outside ``0 … K−1``.

    Examples:
        >>> theta_star_at(circle_prior(8), 0).tolist()
        [1.0, 2.0, 0.0]
    """
    k = default_theta_star_index(prior.k) if index is None else index
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 0 <= k < prior.k:
        raise InvalidArgumentError(f"theta_star_index must be in 0..{prior.k - 1}, got {index!r}")
    return np.array(prior.thetas[int(k)])
