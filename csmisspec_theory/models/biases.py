r"""Bias models as choice-set generators: where the human's ``C_H`` comes from (SPEC §6.3).

Each bias is a function of the world and the master set that returns the human's set as a
boolean mask over the master elements (in master order, SPEC §3), or, where it is random, a
distribution over such masks with ``sample(rng)`` and ``log_prob(mask)`` (so that a robust robot
can marginalise over it, SPEC §6.4):

* :func:`goal_termination`: the paper's goal bias (Section 4.4): the trajectories that end at
  the goal;
* :func:`myopic_trajectories` / :func:`myopia`: the human plans with a horizon ``h < T`` and
  replans every move (receding horizon), so ``C_H`` is its myopic trajectories, generally outside
  the robot's master set;
* :func:`limited_attention`: the ``m`` most salient options by a named feature;
* :func:`satisficing`: options in order until the first whose value reaches a threshold;
  :class:`RandomOrderSatisficing` is the same over a uniformly random order (a distribution);
* :class:`IndependentAvailability`: each option present with probability ``p_i``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.models.robust import CandidateSetsRobot
from csmisspec_theory.validation import (
    TIE_TOL,
    as_indices,
    as_int,
    as_sequence,
    bool_mask,
    check_flag,
    check_instance,
    check_method,
    check_real,
    check_rng,
    check_size,
    float_array,
)
from csmisspec_theory.worlds.gridworld import Gridworld, Trajectory, planner_for, rollout

__all__ = [
    "FEATURES",
    "IndependentAvailability",
    "RandomOrderSatisficing",
    "generator_robot",
    "goal_termination",
    "limited_attention",
    "myopia",
    "myopic_trajectories",
    "satisficing",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

FEATURES = ("lava", "goal", "alive")
"""The named gridworld features, in the order of ``φ`` (SPEC §2.4)."""


def _trajectories(master: Sequence[Trajectory]) -> list[Trajectory]:
    items = list(as_sequence(master, "master"))
    if not items:
        raise InvalidArgumentError("master is empty; a choice set needs at least one element")
    for i, t in enumerate(items):
        if not isinstance(t, Trajectory):
            raise InvalidTypeError(f"master[{i}] must be a Trajectory, got {type(t).__name__}")
    return items


def _mask(mask: npt.ArrayLike, n: int, name: str = "mask") -> BoolArray:
    return bool_mask(mask, name, (n,))


def goal_termination(master: Sequence[Trajectory]) -> BoolArray:
    """The goal bias (paper, Section 4.4): ``C_H`` = the master trajectories that end at the goal.

    Raises:
        InvalidArgumentError: When no master trajectory ends at the goal.

    Examples:
        >>> import csmisspec_theory as cs
        >>> w = cs.Gridworld(np.zeros((1, 3)), horizon=2)
        >>> goal_termination([cs.rollout(w, ["E", "E"]), cs.rollout(w, ["N", "N"])]).tolist()
        [True, False]
    """
    items = _trajectories(master)
    out = np.array([t.ends_at_goal for t in items], dtype=bool)
    if not out.any():
        raise InvalidArgumentError("no master-set trajectory ends at the goal; goal bias needs one")
    return out


def _feature_index(feature: str | int) -> int:
    if isinstance(feature, str):
        if feature not in FEATURES:
            raise InvalidArgumentError(f"feature must be one of {FEATURES}, got {feature!r}")
        return FEATURES.index(feature)
    j = as_int(feature, "feature")
    if not 0 <= j < len(FEATURES):
        raise InvalidArgumentError(f"feature index must be 0 to 2, got {j}")
    return j


def limited_attention(
    master: Sequence[Trajectory], m: int, feature: str | int, *, most: bool = True
) -> BoolArray:
    """Limited attention: ``C_H`` = the ``m`` options most salient by one feature.

    Salience is the feature count ``φ_f(ξ)`` (e.g. ``"alive"``: the longest trajectories,
    ``"lava"``: the lava-heaviest); ``most=False`` takes the ``m`` least salient instead. Ties
    are broken by master order (a stable sort).

    Args:
        master: The master trajectories.
        m: How many options the human attends to, ``1 ≤ m``; more than ``n`` means all.
        feature: ``"lava"``, ``"goal"``, ``"alive"`` or its index.
        most: Largest feature counts first (``True``) or smallest first.

    Raises:
        InvalidArgumentError: For ``m < 1`` or an unknown feature.

    Examples:
        >>> import csmisspec_theory as cs
        >>> w = cs.Gridworld(np.zeros((1, 3)), horizon=3)
        >>> ts = [cs.rollout(w, list(a)) for a in ("EE", "NNN", "WEE")]
        >>> limited_attention(ts, 2, "alive").tolist()
        [False, True, True]
    """
    items = _trajectories(master)
    k = as_int(m, "m")
    if k < 1:
        raise InvalidArgumentError(f"m must be at least 1, got {k}")
    j = _feature_index(feature)
    f = np.array([t.features[j] for t in items])
    order = np.argsort(-f if check_flag(most, "most") else f, kind="stable")
    out = np.zeros(len(items), dtype=bool)
    out[order[:k]] = True
    return out


def satisficing(
    values: npt.ArrayLike, threshold: float, order: Sequence[int] | None = None
) -> BoolArray:
    """Satisficing: the options the human looks at, in ``order``, until one reaches ``threshold``.

    ``C_H`` is the prefix of ``order`` up to and including the first option whose value is at
    least ``threshold`` (within the tie tolerance ``1e-9``); when none does, every option.

    Args:
        values: The options' true values ``(n,)``.
        threshold: The aspiration level.
        order: A permutation of ``0..n-1`` (master order when ``None``).

    Raises:
        InvalidArgumentError: For non-finite values or threshold, or an order that is not a
            permutation.

    Examples:
        >>> satisficing([1.0, 3.0, 5.0, 4.0], 4.0).tolist()
        [True, True, True, False]
        >>> satisficing([1.0, 3.0, 5.0, 4.0], 4.0, order=[3, 2, 1, 0]).tolist()
        [False, False, False, True]
    """
    v = float_array(values, "values", 1)
    t = check_real(threshold, "threshold")
    seq = _permutation(order, v.size)
    out = np.zeros(v.size, dtype=bool)
    for i in seq:
        out[i] = True
        if v[i] >= t - TIE_TOL:
            break
    return out


def _permutation(order: Sequence[int] | None, n: int) -> list[int]:
    if order is None:
        return list(range(n))
    seq = as_indices(order, "order")
    if sorted(seq) != list(range(n)):
        raise InvalidArgumentError(f"order must be a permutation of 0..{n - 1}, got {list(order)}")
    return seq


@dataclass(frozen=True, eq=False)
class RandomOrderSatisficing:
    r"""Satisficing over a uniformly random order: a distribution over ``C_H`` masks.

    With ``A`` the options that reach the threshold: when ``A`` is empty ``C_H`` is every
    option; otherwise ``C_H = T ∪ {x}`` with ``x ∈ A`` and ``T`` a set of options outside ``A``
    (those seen before ``x``), with probability ``|T|! / (n (n−1) ⋯ (n−|T|))``.

    Attributes:
        values: The options' true values ``(n,)``.
        threshold: The aspiration level.

    Examples:
        >>> d = RandomOrderSatisficing(np.array([0.0, 5.0]), 4.0)
        >>> round(math.exp(d.log_prob(np.array([True, True]))), 6)
        0.5
    """

    values: FloatArray
    threshold: float

    def __post_init__(self) -> None:
        v = float_array(self.values, "values", 1)
        if v.size == 0:
            raise InvalidArgumentError("values is empty")
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "threshold", check_real(self.threshold, "threshold"))

    @property
    def accepting(self) -> BoolArray:
        """The options that reach the threshold, ``(n,)``."""
        out: BoolArray = self.values >= self.threshold - TIE_TOL
        return out

    def sample(self, rng: np.random.Generator) -> BoolArray:
        """One ``C_H``: satisficing over ``rng.permutation(n)``."""
        g = check_rng(rng)
        order = [int(i) for i in g.permutation(self.values.size)]
        return satisficing(self.values, self.threshold, order)

    def log_prob(self, mask: npt.ArrayLike) -> float:
        """``log P(C_H = mask)`` (``-inf`` for a set the bias never produces)."""
        n = self.values.size
        m = _mask(mask, n)
        a = self.accepting
        if not a.any():
            return 0.0 if bool(m.all()) else -math.inf
        hits = int((m & a).sum())
        if hits != 1:
            return -math.inf
        t = int((m & ~a).sum())
        return math.lgamma(t + 1) - sum(math.log(n - i) for i in range(t + 1))


@dataclass(frozen=True, eq=False)
class IndependentAvailability:
    r"""Independent availability: option ``i`` is in ``C_H`` with probability ``p_i``.

    ``P(C) = Π_{i∈C} p_i Π_{i∉C} (1 − p_i)`` over all ``2^n`` subsets, the empty one included
    (an empty set yields no observation, SPEC §6.4).

    Attributes:
        p: Availability probabilities ``(n,)`` in ``[0, 1]``.

    Raises:
        InvalidArgumentError: For probabilities outside ``[0, 1]`` or non-finite.

    Examples:
        >>> d = IndependentAvailability(np.array([0.5, 1.0]))
        >>> round(math.exp(d.log_prob(np.array([False, True]))), 6)
        0.5
    """

    p: FloatArray

    def __post_init__(self) -> None:
        p = float_array(self.p, "p", 1)
        if p.size == 0 or bool(((p < 0) | (p > 1)).any()):
            raise InvalidArgumentError(f"p must be a non-empty vector in [0, 1], got {p}")
        p.setflags(write=False)
        object.__setattr__(self, "p", p)

    def sample(self, rng: np.random.Generator) -> BoolArray:
        """One ``C_H`` (possibly empty): ``rng.random(n) < p``."""
        out: BoolArray = check_rng(rng).random(self.p.size) < self.p
        return out

    def log_prob(self, mask: npt.ArrayLike) -> float:
        """``log P(C_H = mask)``."""
        m = _mask(mask, self.p.size)
        q = np.where(m, self.p, 1.0 - self.p)
        if bool((q == 0).any()):
            return -math.inf
        return float(np.log(q).sum())


def generator_robot(
    generator: RandomOrderSatisficing | IndependentAvailability, n: int, beta: float = 1.0
) -> CandidateSetsRobot:
    """The robust robot whose ``P(C)`` is a random bias generator's distribution (SPEC §6.4).

    Every non-empty subset of the ``n`` master elements with positive probability under
    ``generator.log_prob`` becomes a candidate set of a
    :class:`~csmisspec_theory.models.robust.CandidateSetsRobot`, weighted by its probability
    (an empty set yields no observation: it only rescales the likelihood, which the posterior
    ignores). Exact enumeration, ``n ≤ 16``.

    Raises:
        InvalidArgumentError: For ``n`` outside ``1 … 16`` or a generator that gives every
            non-empty subset probability 0.

    Examples:
        >>> robot = generator_robot(IndependentAvailability(np.array([1.0, 0.5])), 2)
        >>> robot.sets.tolist(), np.round(robot.weights, 3).tolist()
        ([[True, False], [True, True]], [1.0, 1.0])
    """
    check_method(generator, "generator", "log_prob")
    size = check_size(n, "n", limit=16)
    codes = np.arange(1, 2**size, dtype=np.int64)
    masks = ((codes[:, None] >> np.arange(size)) & 1).astype(bool)
    log_p = np.array([check_real(generator.log_prob(m), "generator.log_prob(mask)",
                                 allow_inf=True, high=0.0) for m in masks])  # fmt: skip
    keep = np.isfinite(log_p)
    if not keep.any():
        raise InvalidArgumentError("the generator gives every non-empty set probability 0")
    return CandidateSetsRobot(masks[keep], np.exp(log_p[keep] - float(log_p[keep].max())), beta)


def myopic_trajectories(world: Gridworld, prior: Prior, h: int) -> list[Trajectory]:
    """The human's trajectories when it plans ``h`` moves ahead and replans after every move.

    For each prior parameter ``θ``: from the current cell ``s`` with ``T − t`` moves left, the
    human takes the first move of the optimal plan of the world started at ``s`` with horizon
    ``min(h, T − t)`` (the package's exact DP and tie rule); the episode ends at the goal or
    after ``T`` moves. The results are de-duplicated by feature count as the master set is, in
    prior order. ``h ≥ T`` gives the master set's trajectories.

    Raises:
        InvalidArgumentError: For ``h < 1`` or a prior of the wrong dimension.
    """
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    k = as_int(h, "h")
    if k < 1:
        raise InvalidArgumentError(f"h must be at least 1, got {k}")
    check_instance(prior, Prior, "prior")
    if prior.dim != 3:
        raise InvalidArgumentError(f"prior parameters must have dimension 3, got {prior.dim}")
    thetas = prior.thetas
    m = thetas.shape[0]
    here = [world.start] * m
    moves: list[list[int]] = [[] for _ in range(m)]
    done = np.zeros(m, dtype=bool)
    for t in range(world.horizon):
        todo = [int(i) for i in np.flatnonzero(~done)]
        if not todo:
            break
        groups: dict[tuple[int, int], list[int]] = {}
        for i in todo:  # grouped before anyone moves: each θ moves once per step
            groups.setdefault(here[i], []).append(i)
        for cell, rows in groups.items():
            local = Gridworld(world.lava, horizon=min(k, world.horizon - t), start=cell,
                              goal=world.goal)  # fmt: skip
            plans = planner_for(local).trajectories(thetas[rows])
            for i, plan in zip(rows, plans, strict=True):
                moves[i].append(plan.actions[0])
                here[i] = plan.cells[1]
                done[i] = here[i] == world.goal
    kept: list[Trajectory] = []
    for seq in moves:
        traj = rollout(world, seq)
        if not any(np.abs(o.features - traj.features).max() <= TIE_TOL for o in kept):
            kept.append(traj)
    return kept


def myopia(
    world: Gridworld, master: Sequence[Trajectory], prior: Prior, h: int
) -> tuple[list[Trajectory], BoolArray, BoolArray]:
    """The myopia tuple: a master list extended by the myopic trajectories, and its masks.

    Returns:
        ``(elements, robot, human)``: ``elements`` is ``master`` followed by the myopic
        trajectories not already in it (by feature count); ``robot`` marks the original master
        set (the robot assumes a full-horizon planner), ``human`` the myopic trajectories.
    """
    items = _trajectories(master)
    myopic = myopic_trajectories(world, prior, h)
    elements = list(items)
    human_idx = []
    for traj in myopic:
        same = [i for i, o in enumerate(elements)
                if np.abs(o.features - traj.features).max() <= TIE_TOL]  # fmt: skip
        if same:
            human_idx.append(same[0])
        else:
            elements.append(traj)
            human_idx.append(len(elements) - 1)
    robot = np.zeros(len(elements), dtype=bool)
    robot[: len(items)] = True
    human = np.zeros(len(elements), dtype=bool)
    human[human_idx] = True
    return elements, robot, human
