r"""The one evaluation pipeline of the package (SPEC §6.1; paper, Sections 4.1 and 4.3).

A tuple ``⟨C_R, C_H⟩`` over a master set of choices is evaluated by one chain:

1. the **human model** picks ``c_H`` from ``C_H`` (for instance
   :class:`~csmisspec_theory.models.humans.OptimalHuman`, SPEC §2.2's optimal human);
2. the tuple is **classified** (:func:`~csmisspec_theory.core.choices.classify_masks`);
3. the **robot model** infers ``B_R = B(· | c_H, C_R)`` and the reference model
   ``B_H = B(· | c_H, C_H)`` (for instance :class:`~csmisspec_theory.models.robots.BoltzmannRobot`,
   the paper's Eq. 2);
4. the **planner** (supplied by the world) maps each belief's mean parameters to a plan (a
   :class:`~csmisspec_theory.core.measures.BeliefPlanner` gets the whole belief instead);
5. the **measures**: ``ΔH = H(B_H) − H(B_R)`` and regret ``θ*·φ(ξ*(θ̄_H)) − θ*·φ(ξ*(θ̄_R))``.

A :class:`ChoiceProblem` holds what a feedback type contributes: the value matrix ``U`` of the
master elements over the prior grid, their true values under ``θ*`` and the world's planner.
Everything is batched over tuples; a single tuple is a batch of one, so both forms share one code
path. Models and planners are values passed in (any object with the protocol's method), never
subclasses of a base; the implementations live in :mod:`csmisspec_theory.models` and the worlds,
above this layer.

Posteriors and plans depend only on (set, chosen element), so a tuple and its swap are computed
by exactly the same arithmetic and their measures negate each other to the last bit (the
anti-symmetry behind Theorem 1).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch, Prior, linear_rewards
from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.masks import MaskClassification, classify_masks
from csmisspec_theory.core.measures import (
    BeliefPlanner,
    Planner,
    belief_plan_returns,
    plan_returns,
)
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.validation import (
    TIE_TOL,
    as_sequence,
    check_flag,
    check_method,
    check_pair_masks,
    check_tol,
    float_array,
    readonly,
)

__all__ = [
    "ChoiceProblem",
    "HumanModel",
    "Planner",
    "RobotModel",
    "case_measures",
    "evaluate",
    "measure",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


class HumanModel(Protocol):
    """How the human picks feedback from ``C_H`` (step 1 of the pipeline)."""

    def choose(self, values: FloatArray, robot: BoolArray, human: BoolArray) -> IntArray:
        """The master index of the human's choice in each tuple.

        Args:
            values: True values ``v`` of the master elements, ``(n,)``.
            robot: ``C_R`` masks, ``(P, n)``.
            human: ``C_H`` masks, ``(P, n)``.

        Returns:
            ``(P,)`` master indices, each inside its ``C_H``.
        """
        ...


class RobotModel(Protocol):
    """How a belief is inferred from a choice out of an assumed set (step 3)."""

    def beliefs(
        self, values: FloatArray, members: BoolArray, chosen: IntArray, prior: Prior
    ) -> BeliefBatch:
        """Beliefs for ``(set, chosen)`` cases over the master value matrix ``U`` ``(K, n)``."""
        ...


@dataclass(frozen=True, eq=False)
class ChoiceProblem:
    r"""A master set of one feedback type in one world, ready for :func:`evaluate`.

    Attributes:
        values: ``U`` ``(K, n)``: the value of each master element under each prior parameter
            (for a θ-independent grounding, ``Φ θᵀ``).
        true_values: ``v`` ``(n,)``: each element's value under ``θ*`` (the human's reward).
        prior: The prior over parameters.
        theta_star: The true parameters ``θ*`` ``(d,)``, which score the plans.
        planner: The world's planner (a :class:`~csmisspec_theory.core.measures.Planner`, or a
            :class:`~csmisspec_theory.core.measures.BeliefPlanner` that plans from beliefs).
        elements: The master elements themselves (trajectories, …), for per-tuple objects;
            ``None`` when only arrays are wanted.

    Raises:
        InvalidTypeError: For a prior that is not a :class:`Prior`, a planner with neither a
            ``plan`` nor a ``plan_beliefs`` method, or elements that are not an ordered
            collection.
        InvalidArgumentError: For values, true values or ``θ*`` of mismatched shapes or with
            non-finite entries, or elements of another length than the master set.
    """

    values: FloatArray
    true_values: FloatArray
    prior: Prior
    theta_star: FloatArray
    planner: Planner | BeliefPlanner
    elements: Sequence[Any] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.prior, Prior):
            raise InvalidTypeError(f"prior must be a Prior, got {type(self.prior).__name__}")
        if not callable(getattr(self.planner, "plan_beliefs", None)):
            check_method(self.planner, "planner", "plan")
        u = float_array(self.values, "values", 2)
        v = float_array(self.true_values, "true_values", 1)
        t = float_array(self.theta_star, "theta_star", 1)
        if u.shape[0] != self.prior.k or u.shape[1] != v.size or v.size == 0:
            raise InvalidArgumentError(
                f"values must be (K = {self.prior.k}, n) and true_values (n,); got {u.shape} "
                f"and {v.shape}"
            )
        if t.shape != (self.prior.dim,):
            raise InvalidArgumentError(
                f"theta_star must have shape ({self.prior.dim},), got {t.shape}"
            )
        if self.elements is not None:
            elements = as_sequence(self.elements, "elements")
            if len(elements) != v.size:
                raise InvalidArgumentError(
                    f"elements has {len(elements)} entries for {v.size} master values"
                )
            object.__setattr__(self, "elements", elements)
        object.__setattr__(self, "values", readonly(u))
        object.__setattr__(self, "true_values", readonly(v))
        object.__setattr__(self, "theta_star", readonly(t))

    @classmethod
    def linear(
        cls,
        features: npt.ArrayLike,
        prior: Prior,
        theta_star: npt.ArrayLike,
        planner: Planner | BeliefPlanner,
        elements: Sequence[Any] | None = None,
    ) -> ChoiceProblem:
        """The problem of a θ-independent grounding with feature rows ``Φ`` ``(n, d)``."""
        f = float_array(features, "features", 2)
        t = float_array(theta_star, "theta_star", 1)
        if f.shape[1] != prior.dim or t.shape != (prior.dim,):
            raise InvalidArgumentError(
                f"features (n, {prior.dim}) and theta_star ({prior.dim},) must match the "
                f"prior's dimension; got {f.shape} and {t.shape}"
            )
        return cls(
            values=linear_rewards(prior.thetas, f),
            true_values=linear_rewards(t[None, :], f)[0],
            prior=prior,
            theta_star=t,
            planner=planner,
            elements=elements,
        )

    @property
    def size(self) -> int:
        """The number ``n`` of master elements."""
        return int(self.true_values.shape[0])


def evaluate(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    *,
    human_model: HumanModel,
    robot_model: RobotModel,
    reference_model: RobotModel | None = None,
    tol: float = TIE_TOL,
    keep_probs: bool = True,
) -> EvaluationBatch:
    r"""Evaluate tuples ``⟨C_R, C_H⟩`` of a master set: the pipeline of the module docstring.

    Args:
        problem: The master set's values, the prior, ``θ*`` and the planner.
        robot: ``C_R`` masks, boolean ``(P, n)``, sets in master order.
        human: ``C_H`` masks, likewise.
        human_model: Picks ``c_H`` (e.g. ``OptimalHuman()``).
        robot_model: Infers ``B_R`` (e.g. ``BoltzmannRobot(beta)``).
        reference_model: Infers the correctly specified ``B_H``; the robot model by default.
        tol: Tie tolerance of the classification (``1e-9``).
        keep_probs: Keep the ``(P, K)`` beliefs (``False`` saves memory in large runs).

    Returns:
        The :class:`EvaluationBatch`.

    Raises:
        UndefinedMeasureError: When a tuple is DETECTABLE (``c_H ∉ C_R``): ``B_R`` is undefined.
        InvalidArgumentError: For masks of the wrong shape or empty sets.
        InvalidTypeError: For a ``keep_probs`` that is not ``True`` or ``False``, or models
            without the methods the pipeline calls.

    Examples:
        Three options with features ``(quality,)``; the human considered two of them, the
        robot assumes all three (class B2: the best option is only in the robot's set).

        >>> from csmisspec_theory.core.inference import Prior
        >>> from csmisspec_theory.core.measures import ChoicePlanner
        >>> from csmisspec_theory.models import BoltzmannRobot, OptimalHuman
        >>> prior = Prior([[1.0], [-1.0]])
        >>> options = [[0.0], [1.0], [2.0]]
        >>> problem = ChoiceProblem.linear(options, prior, [1.0], ChoicePlanner(options))
        >>> batch = evaluate(problem, [[True, True, True]], [[True, True, False]],
        ...                  human_model=OptimalHuman(), robot_model=BoltzmannRobot())
        >>> str(batch.classification.classes()[0]), int(batch.human_choice[0])
        ('B2', 1)
        >>> round(float(batch.entropy_change[0]), 4), float(batch.regret[0])
        (-0.1109, 2.0)

        The two likelihoods of the choice are equal under ``C_R``, so ``B_R`` is the uniform
        prior (its mean plans the worst option), while ``B_H`` leans to ``θ = +1``.
    """
    if not isinstance(problem, ChoiceProblem):
        raise InvalidTypeError(f"problem must be a ChoiceProblem, got {type(problem).__name__}")
    r, h = check_pair_masks(robot, human, problem.size)
    t = check_tol(tol)
    keep_probs = check_flag(keep_probs, "keep_probs")
    check_method(human_model, "human_model", "choose")
    check_method(robot_model, "robot_model", "beliefs")
    if reference_model is not None:
        check_method(reference_model, "reference_model", "beliefs")
    infer_r = robot_model
    infer_h = infer_r if reference_model is None else reference_model
    classify_own = getattr(human_model, "classification", None)
    if callable(classify_own) and getattr(human_model, "tol", None) == t:
        # The human's choice is the optimal one at this tolerance: one classification gives
        # both (the same function, so the same numbers), instead of choosing, then classifying.
        cls = classify_own(problem.true_values, r, h)
    else:
        choice = np.asarray(human_model.choose(problem.true_values, r, h), dtype=np.intp)
        cls = classify_masks(problem.true_values, r, h, tol=t, human_choice=choice)
    choice = cls.human_choice
    bad = np.flatnonzero(cls.where(MisspecificationClass.DETECTABLE))
    if bad.size:
        raise UndefinedMeasureError(
            f"pairs[{int(bad[0])}] is DETECTABLE: the human's choice is not in the robot's set, "
            "so the robot's belief B_R is undefined and so are entropy change and regret"
        )
    if infer_h == infer_r:
        probs_u, ent_u, means_u, case_of = _beliefs(
            infer_r, problem, np.concatenate([h, r]), np.concatenate([choice, choice])
        )
    else:
        ph, eh, mh, ch = _beliefs(infer_h, problem, h, choice)
        pr, er, mr, cr = _beliefs(infer_r, problem, r, choice)
        probs_u, ent_u, means_u = (np.concatenate(x) for x in ((ph, pr), (eh, er), (mh, mr)))
        case_of = np.concatenate([ch, cr + ph.shape[0]])
    return _assemble(
        problem.planner,
        problem.theta_star,
        problem.prior.thetas,
        cls,
        r,
        h,
        (probs_u, ent_u, means_u, case_of),
        keep_probs=keep_probs,
    )


def case_measures(
    problem: ChoiceProblem,
    members: npt.ArrayLike,
    chosen: npt.ArrayLike,
    *,
    robot_model: RobotModel,
) -> tuple[FloatArray, FloatArray]:
    """Entropy and true return of the belief of each case (set, chosen element), as in steps 3–5.

    :func:`evaluate` computes, for each side of a tuple, the belief ``B(· | c, C)`` of its case
    ``(C, c)``, that belief's entropy and the true return ``θ*·φ`` of the plan for it; a tuple's
    ``ΔH`` is ``entropy[human case] − entropy[robot case]`` and its regret
    ``ret[human case] − ret[robot case]``. This function returns those per-case numbers (the
    same arithmetic, so the same bits), for callers that enumerate far more tuples than
    distinct cases, such as the exact mode over every pair of subsets.

    Args:
        problem: The master set's values, the prior, ``θ*`` and the planner.
        members: The cases' sets, boolean masks ``(Q, n)``.
        chosen: The chosen element of each case, master indices ``(Q,)`` inside its set.
        robot_model: The model that infers each case's belief (as ``evaluate``'s robot model).

    Returns:
        ``(entropies, returns)``, each ``(Q,)``.

    Raises:
        InvalidArgumentError: For masks of the wrong shape, empty sets or a chosen element
            outside its set.

    Examples:
        >>> from csmisspec_theory.core.inference import Prior
        >>> from csmisspec_theory.core.measures import ChoicePlanner
        >>> from csmisspec_theory.models import BoltzmannRobot
        >>> options = [[0.0], [1.0], [2.0]]
        >>> problem = ChoiceProblem.linear(
        ...     options, Prior([[1.0], [-1.0]]), [1.0], ChoicePlanner(options))
        >>> ent, ret = case_measures(problem, [[True, True, True], [True, True, False]], [1, 1],
        ...                          robot_model=BoltzmannRobot())
        >>> round(float(ent[1] - ent[0]), 4), float(ret[1] - ret[0])  # B2 tuple of ``evaluate``
        (-0.1109, 2.0)
    """
    m, _ = check_pair_masks(members, members, problem.size)
    c = np.asarray(chosen)
    if c.shape != (m.shape[0],) or not np.issubdtype(c.dtype, np.integer):
        raise InvalidArgumentError(f"chosen must be {m.shape[0]} integer master indices, got {c!r}")
    c = c.astype(np.intp)
    check_method(robot_model, "robot_model", "beliefs")
    if np.any((c < 0) | (c >= problem.size)) or not m[np.arange(m.shape[0]), c].all():
        raise InvalidArgumentError("every chosen element must be a member of its set")
    probs_u, ent_u, means_u, case_of = _beliefs(robot_model, problem, m, c)
    if isinstance(problem.planner, BeliefPlanner):
        _, _, ret_u = belief_plan_returns(
            problem.planner, probs_u, problem.prior.thetas, problem.theta_star
        )
    else:
        _, _, ret_u = plan_returns(problem.planner, means_u, problem.theta_star)
    return ent_u[case_of], ret_u[case_of]


def measure(
    classification: MaskClassification,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    beliefs_h: BeliefBatch,
    beliefs_r: BeliefBatch,
    planner: Planner | BeliefPlanner,
    theta_star: npt.ArrayLike,
    *,
    keep_probs: bool = True,
) -> EvaluationBatch:
    """Steps 4–5 of the pipeline for beliefs computed elsewhere: plan, score, measure.

    :func:`evaluate` ends with exactly this; a feedback type whose choice sets are implicit (a
    correction tube, whose normaliser is a dynamic programme) classifies its tuples and infers
    ``B_H`` and ``B_R`` its own way and hands them here, so planning, regret and entropy change
    stay one code path.

    Args:
        classification: The tuples' classes (never DETECTABLE).
        robot: ``C_R`` masks ``(P, n)`` when the sets are explicit; any ``(P, n)`` boolean
            array (e.g. ``(P, 0)``) when they are not.
        human: ``C_H`` masks, likewise.
        beliefs_h: ``B_H`` of each tuple, ``P`` rows.
        beliefs_r: ``B_R`` of each tuple, ``P`` rows, over the same grid.
        planner: The world's planner.
        theta_star: The true parameters ``(d,)``.
        keep_probs: Keep the beliefs in the result.

    Returns:
        The :class:`EvaluationBatch`.
    """
    count = len(beliefs_h)
    if len(beliefs_r) != count or len(classification) != count:
        raise InvalidArgumentError(
            f"classification, beliefs_h and beliefs_r must have one row per tuple; got "
            f"{len(classification)}, {count} and {len(beliefs_r)}"
        )
    probs = np.concatenate([beliefs_h.probs, beliefs_r.probs])
    ent = np.concatenate([beliefs_h.entropies(), beliefs_r.entropies()])
    means = np.concatenate([beliefs_h.means(), beliefs_r.means()])
    return _assemble(
        planner,
        float_array(theta_star, "theta_star", 1),
        beliefs_h.thetas,
        classification,
        np.asarray(robot, dtype=bool),
        np.asarray(human, dtype=bool),
        (probs, ent, means, np.arange(2 * count, dtype=np.intp)),
        keep_probs=keep_probs,
    )


def _assemble(
    planner: Planner | BeliefPlanner,
    theta_star: FloatArray,
    thetas: FloatArray,
    cls: MaskClassification,
    r: BoolArray,
    h: BoolArray,
    cases: tuple[FloatArray, FloatArray, FloatArray, IntArray],
    *,
    keep_probs: bool,
) -> EvaluationBatch:
    """Plan for the distinct cases, score with ``θ*`` and lay out the batch (steps 4–5).

    ``cases`` holds the beliefs of the distinct (set, chosen) cases (probabilities, entropies,
    means) and the case of each row: the ``P`` human-side rows, then the ``P`` robot-side rows.
    """
    probs_u, ent_u, means_u, case_of = cases
    count = case_of.shape[0] // 2
    # Plans of the distinct cases only: the same distinct means as over every row.
    if isinstance(planner, BeliefPlanner):
        plans, plan_u, ret_u = belief_plan_returns(planner, probs_u, thetas, theta_star)
    else:
        plans, plan_u, ret_u = plan_returns(planner, means_u, theta_star)
    ent, means, ret, inverse = ent_u[case_of], means_u[case_of], ret_u[case_of], plan_u[case_of]
    if keep_probs:
        probs_all = probs_u[case_of]
        probs_all.setflags(write=False)
        probs_h, probs_r = probs_all[:count], probs_all[count:]
    else:
        probs_h = probs_r = np.zeros((0, thetas.shape[0]))
    return EvaluationBatch(
        classification=cls,
        robot=r,
        human=h,
        entropy_h=ent[:count],
        entropy_r=ent[count:],
        entropy_change=ent[:count] - ent[count:],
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
        thetas=thetas,
    )


def _beliefs(
    model: RobotModel, problem: ChoiceProblem, members: BoolArray, chosen: IntArray
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
    """``(probs, entropies, means)`` of the distinct (set, chosen) cases, and each row's case.

    Rows of a posterior batch do not depend on the other rows, so computing each distinct case
    once changes the cost, never a bit of the result.
    """
    n = problem.size
    cases = np.concatenate([members, chosen[:, None] == np.arange(n)[None, :]], axis=1)
    _, first, case_of = np.unique(_row_keys(cases), return_index=True, return_inverse=True)
    case_of = case_of.reshape(-1)
    unique = model.beliefs(problem.values, members[first], chosen[first], problem.prior)
    return unique.probs, unique.entropies(), unique.means(), case_of.astype(np.intp)


def _row_keys(rows: BoolArray) -> npt.NDArray[Any]:
    """One sortable key per boolean row (packed bits; a ``uint64`` when they fit)."""
    packed = np.packbits(rows, axis=1)
    width = packed.shape[1]
    if width <= 8:
        padded = np.zeros((packed.shape[0], 8), dtype=np.uint8)
        padded[:, :width] = packed
        keys: npt.NDArray[Any] = padded.view(np.uint64).reshape(-1)
        return keys
    return np.ascontiguousarray(packed).view(np.dtype((np.void, width))).reshape(-1)
