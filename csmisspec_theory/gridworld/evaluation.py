r"""Evaluation of choice-set tuples ``⟨C_R, C_H⟩`` in a gridworld: SPEC §2.5, paper Section 4.3.

For a tuple of trajectory sets, the optimal human picks ``c_H`` (true reward ``θ*·φ(ξ)``), the
robot infers ``B_H = B(· | c_H, C_H)`` and ``B_R = B(· | c_H, C_R)``, plans with each belief's
mean parameters and is scored by the true reward:

* entropy change ``ΔH = H(B_H) − H(B_R)``;
* regret ``θ*·φ(ξ*(θ̄_H)) − θ*·φ(ξ*(θ̄_R))``.

:func:`evaluate_pairs` evaluates many tuples over one master set in one call: one batched
posterior for all the beliefs and one batched DP for all the distinct mean parameters.
:func:`evaluate_pair` is a batch of one, so the two agree exactly.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.choices import Classification, MaskClassification, classify, classify_masks
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.gridworld.planning import Trajectory, _thetas, optimal_trajectories
from csmisspec_theory.gridworld.world import Gridworld
from csmisspec_theory.inference import (
    Belief,
    Prior,
    linear_rewards,
    posterior_batch,
)

__all__ = [
    "EVALUATION_TOL",
    "EvaluationBatch",
    "PairEvaluation",
    "evaluate_masks",
    "evaluate_pair",
    "evaluate_pairs",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

EVALUATION_TOL = 1e-9
"""Tolerance of the classification in pair evaluation (feature counts are float sums)."""


@dataclass(frozen=True, eq=False)
class PairEvaluation:
    r"""The evaluation of one tuple ``⟨C_R, C_H⟩`` (SPEC §2.5).

    Attributes:
        entropy_change: ``ΔH = H(B_H) − H(B_R)`` in nats; positive means overconfidence.
        regret: ``θ*·φ(plan_h) − θ*·φ(plan_r)``; can be negative.
        classification: The class of the tuple (never DETECTABLE), computed with the true
            reward and ``tol = 1e-9``; its ``human_choice`` is ``c_H``.
        belief_h: ``B_H = B(· | c_H, C_H)``.
        belief_r: ``B_R = B(· | c_H, C_R)``.
        human_choice: ``c_H``, the optimal human's choice.
        human_choice_index: The row of ``c_H`` in the master list of :func:`evaluate_pairs`
            (for :func:`evaluate_pair`: its position in ``robot``).
        mean_h: ``θ̄_H``, the mean of ``B_H``, shape ``(3,)``.
        mean_r: ``θ̄_R``, shape ``(3,)``.
        plan_h: ``ξ*(θ̄_H)``, the optimal trajectory for ``θ̄_H``.
        plan_r: ``ξ*(θ̄_R)``.
        return_h: ``θ*·φ(plan_h)``.
        return_r: ``θ*·φ(plan_r)``.
    """

    entropy_change: float
    regret: float
    classification: Classification[Trajectory]
    belief_h: Belief
    belief_r: Belief
    human_choice: Trajectory
    human_choice_index: int
    mean_h: FloatArray
    mean_r: FloatArray
    plan_h: Trajectory
    plan_r: Trajectory
    return_h: float
    return_r: float

    def __repr__(self) -> str:
        return (
            f"PairEvaluation(class={self.classification.code}, "
            f"entropy_change={self.entropy_change:.6g}, regret={self.regret:.6g})"
        )


def _rows(spec: object, n: int, where: str) -> IntArray:
    """Parse one choice set of a pair: a boolean mask of length ``n`` or distinct row indices.

    Returns the rows in increasing (master) order.
    """
    if isinstance(spec, np.ndarray) and spec.dtype == np.bool_:
        if spec.shape != (n,):
            raise InvalidArgumentError(
                f"{where}: a membership mask must have shape ({n},), got {spec.shape}"
            )
        rows: IntArray = np.flatnonzero(spec).astype(np.intp)
    else:
        if isinstance(spec, str | bytes) or not isinstance(spec, Iterable):
            raise InvalidTypeError(
                f"{where} must be a boolean mask or a sequence of master indices, got {spec!r}"
            )
        items = list(spec)
        for i in items:
            if isinstance(i, bool | np.bool_) or not isinstance(i, numbers.Integral):
                raise InvalidTypeError(
                    f"{where} must hold integer master indices, got {i!r} ({type(i).__name__})"
                )
        rows = np.array(items, dtype=np.intp)
        if rows.size and (rows.min() < 0 or rows.max() >= n):
            bad = int(rows[(rows < 0) | (rows >= n)][0])
            raise InvalidArgumentError(f"{where}: index {bad} is outside the master set 0..{n - 1}")
        rows = np.sort(rows)
        if rows.size > 1 and bool((np.diff(rows) == 0).any()):
            dup = int(rows[1:][np.diff(rows) == 0][0])
            raise InvalidArgumentError(f"{where}: master index {dup} appears more than once")
    if rows.size == 0:
        raise InvalidArgumentError(f"{where} is empty; a choice set needs at least one element")
    return rows


def _check_common(
    world: object, theta_star: npt.ArrayLike, prior: object
) -> tuple[Gridworld, FloatArray, Prior]:
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    if prior.dim != 3:
        raise InvalidArgumentError(
            f"prior parameters must have dimension 3 (w_lava, w_goal, w_alive), got {prior.dim}"
        )
    return world, _thetas(theta_star, "theta_star", single=True)[0], prior


def evaluate_pairs(
    world: Gridworld,
    master: Sequence[Trajectory],
    pairs: Iterable[tuple[Any, Any]],
    theta_star: npt.ArrayLike,
    prior: Prior,
    beta: float = 1.0,
    *,
    chunk_size: int | None = None,
) -> list[PairEvaluation]:
    r"""Evaluate many tuples ``⟨C_R, C_H⟩`` drawn from one master set (SPEC §2.5).

    Each pair is ``(robot, human)``; each side is a boolean membership mask of length
    ``len(master)`` or a collection of distinct master indices. Either way the set is taken
    **in master order** (SPEC §3: choice sets are kept in master-set order, so ties break the
    same way in a tuple and in its swap).

    Args:
        world: The gridworld the trajectories belong to.
        master: The master list of trajectories (usually :func:`master_choice_set`); the
            feature matrix of the posteriors is built from it.
        pairs: The tuples, ``(robot, human)`` each.
        theta_star: The true parameters ``θ*``, shape ``(3,)``.
        prior: The prior over parameters (dimension 3).
        beta: Rationality ``β`` of the Boltzmann model.
        chunk_size: Passed to the batched DP; never changes the results.

    Returns:
        One :class:`PairEvaluation` per pair, in order. Row ``p`` is exactly what
        :func:`evaluate_pair` returns for the same sets (up to ``human_choice_index``), whatever
        the other pairs are.

    Raises:
        InvalidTypeError: For a wrong type of world, prior, master element or set spec.
        InvalidArgumentError: For an empty master or set, an index out of range or repeated, a
            mask of the wrong length, bad ``theta_star`` or ``beta``.
        UndefinedMeasureError: When a tuple is DETECTABLE (``c_H ∉ C_R``): ``B_R`` is
            undefined. The message names the pair.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.inference import circle_prior, default_theta_star
        >>> from csmisspec_theory.gridworld import Gridworld, master_choice_set
        >>> world = Gridworld(np.array([[0, .5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
        >>> prior = circle_prior(36)
        >>> master, ts = master_choice_set(world, prior), default_theta_star(36)
        >>> best = max(range(len(master)), key=lambda i: master[i].return_under(ts))
        >>> everything = range(len(master))
        >>> a1, a2 = evaluate_pairs(world, master, [([best], everything), (everything, [best])],
        ...                         ts, prior)
        >>> str(a1.classification.code), str(a2.classification.code)
        ('A1', 'A2')
        >>> a1.regret == -a2.regret
        True

    Notes:
        Cost: one vectorised classification, one :func:`posterior_batch` over the distinct
        (set, chosen) cases, and one batched DP over the distinct mean parameters
        (:func:`evaluate_masks` is the same computation without the per-pair objects).
    """
    w, t_star, pr = _check_common(world, theta_star, prior)
    items = _master_items(master)
    n = len(items)
    robot_rows: list[IntArray] = []
    human_rows: list[IntArray] = []
    for p, pair in enumerate(pairs):
        if isinstance(pair, str | bytes) or not isinstance(pair, Sequence) or len(pair) != 2:
            raise InvalidTypeError(f"pairs[{p}] must be a (robot, human) pair, got {pair!r}")
        robot_rows.append(_rows(pair[0], n, f"pairs[{p}] robot set"))
        human_rows.append(_rows(pair[1], n, f"pairs[{p}] human set"))
    count = len(robot_rows)
    if count == 0:
        return []
    robot = np.zeros((count, n), dtype=bool)
    human = np.zeros((count, n), dtype=bool)
    for p in range(count):
        robot[p, robot_rows[p]] = True
        human[p, human_rows[p]] = True
    features = np.stack([traj.features for traj in items])
    batch = _evaluate(w, features, robot, human, t_star, pr, beta, chunk_size, keep_probs=True)
    return batch.objects(items)


def _master_items(master: Sequence[Trajectory]) -> list[Trajectory]:
    items = list(master)
    if not items:
        raise InvalidArgumentError("master is empty; it must hold at least one trajectory")
    for i, traj in enumerate(items):
        if not isinstance(traj, Trajectory):
            raise InvalidTypeError(f"master[{i}] must be a Trajectory, got {type(traj).__name__}")
    return items


@dataclass(frozen=True, eq=False)
class EvaluationBatch:
    r"""The evaluation of many tuples of one master set, as aligned arrays (one row a tuple).

    Built by :func:`evaluate_masks`; :func:`evaluate_pairs` wraps the same numbers into one
    :class:`PairEvaluation` per tuple.

    Attributes:
        classification: Codes, relations, optima, best elements and human choices.
        robot: ``C_R`` membership masks, shape ``(P, n)``.
        human: ``C_H`` membership masks, shape ``(P, n)``.
        entropy_h: ``H(B_H)`` in nats, ``(P,)``.
        entropy_r: ``H(B_R)``, ``(P,)``.
        entropy_change: ``ΔH = H(B_H) − H(B_R)``, ``(P,)``.
        mean_h: ``θ̄_H``, ``(P, 3)``.
        mean_r: ``θ̄_R``, ``(P, 3)``.
        return_h: ``θ*·φ(ξ*(θ̄_H))``, ``(P,)``.
        return_r: ``θ*·φ(ξ*(θ̄_R))``, ``(P,)``.
        regret: ``return_h − return_r``, ``(P,)``.
        plans: The distinct optimal trajectories of the mean parameters.
        plan_h: Index into ``plans`` of ``ξ*(θ̄_H)``, ``(P,)``.
        plan_r: Index into ``plans`` of ``ξ*(θ̄_R)``, ``(P,)``.
        probs_h: ``B_H``, ``(P, K)`` (``(0, K)`` when not kept).
        probs_r: ``B_R``, ``(P, K)`` (likewise).
        thetas: The prior's grid, ``(K, 3)``.
    """

    classification: MaskClassification
    robot: npt.NDArray[np.bool_]
    human: npt.NDArray[np.bool_]
    entropy_h: FloatArray
    entropy_r: FloatArray
    entropy_change: FloatArray
    mean_h: FloatArray
    mean_r: FloatArray
    return_h: FloatArray
    return_r: FloatArray
    regret: FloatArray
    plans: list[Trajectory]
    plan_h: IntArray
    plan_r: IntArray
    probs_h: FloatArray
    probs_r: FloatArray
    thetas: FloatArray

    def __len__(self) -> int:
        return int(self.regret.shape[0])

    @property
    def codes(self) -> npt.NDArray[np.str_]:
        """Class names, ``(P,)``."""
        return self.classification.codes

    @property
    def human_choice(self) -> IntArray:
        """Master index of each tuple's human choice ``c_H``, ``(P,)``."""
        return self.classification.human_choice

    def objects(self, master: Sequence[Trajectory]) -> list[PairEvaluation]:
        """One :class:`PairEvaluation` per tuple (needs the kept beliefs)."""
        if self.probs_h.shape[0] != len(self):
            raise InvalidArgumentError("the beliefs were not kept (keep_probs=False)")
        out = []
        for p in range(len(self)):
            cls = self.classification.classification(p, master)
            ret_h, ret_r = float(self.return_h[p]), float(self.return_r[p])
            out.append(
                PairEvaluation(
                    entropy_change=float(self.entropy_change[p]),
                    regret=ret_h - ret_r,
                    classification=cls,
                    belief_h=Belief._trusted(self.probs_h[p], self.thetas),
                    belief_r=Belief._trusted(self.probs_r[p], self.thetas),
                    human_choice=cls.human_choice,
                    human_choice_index=int(self.classification.human_choice[p]),
                    mean_h=self.mean_h[p],
                    mean_r=self.mean_r[p],
                    plan_h=self.plans[int(self.plan_h[p])],
                    plan_r=self.plans[int(self.plan_r[p])],
                    return_h=ret_h,
                    return_r=ret_r,
                )
            )
        return out


def evaluate_masks(
    world: Gridworld,
    master: Sequence[Trajectory],
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    theta_star: npt.ArrayLike,
    prior: Prior,
    beta: float = 1.0,
    *,
    chunk_size: int | None = None,
    keep_probs: bool = True,
) -> EvaluationBatch:
    r"""Evaluate tuples given as membership masks over a master set, as aligned arrays.

    The fast path behind :func:`evaluate_pairs` and the experiments: one vectorised
    classification (:func:`~csmisspec_theory.choices.classify_masks`, ``tol = 1e-9``), one
    :func:`~csmisspec_theory.inference.posterior_batch` over the distinct (set, chosen)
    cases, and one batched DP over the distinct mean parameters. Sets are in master order.

    Args:
        world: The gridworld.
        master: The master list of trajectories.
        robot: ``C_R`` masks, boolean, shape ``(P, len(master))``.
        human: ``C_H`` masks, likewise.
        theta_star: The true parameters ``θ*``, shape ``(3,)``.
        prior: The prior (dimension 3).
        beta: Rationality ``β``.
        chunk_size: Passed to the batched DP; never changes the results.
        keep_probs: Keep the ``(P, K)`` beliefs (set ``False`` to save memory in large runs).

    Returns:
        The :class:`EvaluationBatch`.

    Raises:
        UndefinedMeasureError: When a tuple is DETECTABLE (the message names the first).
        InvalidArgumentError: For masks of the wrong shape or empty sets.
        InvalidTypeError: For a wrong type of world, prior or master element.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.inference import circle_prior, default_theta_star
        >>> from csmisspec_theory.gridworld import Gridworld, master_choice_set
        >>> world = Gridworld(np.array([[0, .5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
        >>> prior, ts = circle_prior(36), default_theta_star(36)
        >>> master = master_choice_set(world, prior)
        >>> everything = np.ones((1, len(master)), dtype=bool)
        >>> batch = evaluate_masks(world, master, everything, everything, ts, prior)
        >>> str(batch.codes[0]), float(batch.regret[0])
        ('EXACT', 0.0)
    """
    w, t_star, pr = _check_common(world, theta_star, prior)
    items = _master_items(master)
    n = len(items)
    r = np.asarray(robot)
    h = np.asarray(human)
    if r.dtype != np.bool_ or h.dtype != np.bool_:
        raise InvalidTypeError("robot and human must be boolean membership masks")
    if r.ndim != 2 or r.shape != h.shape or r.shape[1] != n:
        raise InvalidArgumentError(
            f"robot and human masks must both have shape (P, {n}); got {r.shape} and {h.shape}"
        )
    features = np.stack([traj.features for traj in items])
    return _evaluate(w, features, r, h, t_star, pr, beta, chunk_size, keep_probs=keep_probs)


def _evaluate(
    world: Gridworld,
    features: FloatArray,
    robot: npt.NDArray[np.bool_],
    human: npt.NDArray[np.bool_],
    theta_star: FloatArray,
    prior: Prior,
    beta: float,
    chunk_size: int | None,
    *,
    keep_probs: bool,
    classification: MaskClassification | None = None,
    chosen_h: IntArray | None = None,
) -> EvaluationBatch:
    """The shared computation; ``chosen_h`` overrides the human set's chosen row."""
    values = linear_rewards(theta_star[None, :], features)[0]
    cls = (
        classify_masks(values, robot, human, tol=EVALUATION_TOL)
        if classification is None
        else classification
    )
    bad = np.flatnonzero(cls.codes == "DETECTABLE")
    if bad.size:
        raise UndefinedMeasureError(
            f"pairs[{int(bad[0])}] is DETECTABLE: the human's choice is not in the robot's set, "
            "so the robot's belief B_R is undefined and so are entropy change and regret"
        )
    count, n = robot.shape
    members = np.concatenate([human, robot])
    chosen_human = cls.human_choice if chosen_h is None else chosen_h
    chosen = np.concatenate([chosen_human, cls.human_choice])
    # Identical (set, chosen) cases are computed once: rows of a posterior batch do not depend
    # on the other rows, so this changes the cost, never a bit of the result.
    cases = np.concatenate([members, chosen[:, None] == np.arange(n)[None, :]], axis=1)
    _, first, case_of = np.unique(cases, axis=0, return_index=True, return_inverse=True)
    case_of = case_of.reshape(-1)
    unique = posterior_batch(features, members[first], chosen[first], prior, beta)
    entropies = unique.entropies()[case_of]
    means = unique.means()[case_of]
    distinct, inverse = np.unique(means, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    plans = optimal_trajectories(world, distinct, chunk_size=chunk_size)
    plan_features = np.stack([plan.features for plan in plans])
    returns = linear_rewards(theta_star[None, :], plan_features)[0]
    ret = returns[inverse]
    if keep_probs:
        probs = unique.probs[case_of]
        probs.setflags(write=False)
        probs_h, probs_r = probs[:count], probs[count:]
    else:
        probs_h = probs_r = np.zeros((0, prior.k))
    return EvaluationBatch(
        classification=cls,
        robot=robot,
        human=human,
        entropy_h=entropies[:count],
        entropy_r=entropies[count:],
        entropy_change=entropies[:count] - entropies[count:],
        mean_h=means[:count],
        mean_r=means[count:],
        return_h=ret[:count],
        return_r=ret[count:],
        regret=ret[:count] - ret[count:],
        plans=plans,
        plan_h=inverse[:count].astype(np.intp),
        plan_r=inverse[count:].astype(np.intp),
        probs_h=probs_h,
        probs_r=probs_r,
        thetas=prior.thetas,
    )


def evaluate_pair(
    world: Gridworld,
    robot: Sequence[Trajectory],
    human: Sequence[Trajectory],
    theta_star: npt.ArrayLike,
    prior: Prior,
    beta: float = 1.0,
) -> PairEvaluation:
    r"""Evaluate one tuple ``⟨C_R, C_H⟩`` of trajectory sets (SPEC §2.5).

    The sets are used in the order given (it breaks ties). This is literally
    :func:`evaluate_pairs` on the master list ``robot + human`` with the pair
    ``(range(len(robot)), range(len(robot), len(robot) + len(human)))``.

    Args:
        world: The gridworld.
        robot: The robot's assumed set ``C_R``, distinct trajectories.
        human: The human's real set ``C_H``, distinct trajectories.
        theta_star: The true parameters ``θ*``, shape ``(3,)``.
        prior: The prior over parameters (dimension 3).
        beta: Rationality ``β``.

    Returns:
        The :class:`PairEvaluation`.

    Raises:
        InvalidArgumentError: For an empty set or one holding a trajectory twice, bad
            ``theta_star`` or ``beta``.
        InvalidTypeError: For a wrong type of world, prior or set element.
        UndefinedMeasureError: When the tuple is DETECTABLE.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.inference import circle_prior, default_theta_star
        >>> from csmisspec_theory.gridworld import Gridworld, master_choice_set
        >>> world = Gridworld(np.array([[0, .5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
        >>> prior = circle_prior(36)
        >>> m, ts = master_choice_set(world, prior), default_theta_star(36)
        >>> best = max(m, key=lambda t: t.return_under(ts))
        >>> a1 = evaluate_pair(world, [best], m, ts, prior)
        >>> a2 = evaluate_pair(world, m, [best], ts, prior)
        >>> (str(a1.classification.code), str(a2.classification.code))
        ('A1', 'A2')
        >>> a1.regret == -a2.regret, a1.entropy_change == -a2.entropy_change
        (True, True)
    """
    w, t_star, pr = _check_common(world, theta_star, prior)
    r = list(robot)
    h = list(human)
    for name, items in (("robot", r), ("human", h)):
        if not items:
            raise InvalidArgumentError(f"{name} is empty; a choice set needs at least one element")
        for i, traj in enumerate(items):
            if not isinstance(traj, Trajectory):
                raise InvalidTypeError(
                    f"{name}[{i}] must be a Trajectory, got {type(traj).__name__}"
                )
    # The master list is robot + human (a shared trajectory appears twice: once per set), and
    # the sets keep the order given; the classification is the object classifier's.
    items = r + h
    features = np.stack([traj.features for traj in items])
    values = linear_rewards(t_star[None, :], features)[0]
    reward = {traj: float(v) for traj, v in zip(items, values.tolist(), strict=True)}
    result = classify(r, h, reward, tol=EVALUATION_TOL)
    if result.detectable:
        raise UndefinedMeasureError(
            "the tuple is DETECTABLE: the human's choice is not in the robot's set, so the "
            "robot's belief B_R is undefined and so are entropy change and regret"
        )
    chosen_r = r.index(result.human_choice)
    chosen_h = len(r) + h.index(result.human_choice)
    cls = MaskClassification(
        codes=np.array([str(result.code)]),
        human_choice=np.array([chosen_r], dtype=np.intp),
        relation=np.array([str(result.relation)]),
        optimum=np.array([str(result.optimum)]),
        best=np.array([items.index(result.best)], dtype=np.intp),
        v_star=np.array([result.v_star]),
    )
    robot_mask = np.zeros((1, len(items)), dtype=bool)
    human_mask = np.zeros((1, len(items)), dtype=bool)
    robot_mask[0, : len(r)] = True
    human_mask[0, len(r) :] = True
    batch = _evaluate(
        w,
        features,
        robot_mask,
        human_mask,
        t_star,
        pr,
        beta,
        None,
        keep_probs=True,
        classification=cls,
        chosen_h=np.array([chosen_h], dtype=np.intp),
    )
    return batch.objects(items)[0]
