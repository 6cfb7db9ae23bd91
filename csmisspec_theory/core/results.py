"""The pipeline's results: aligned arrays for many tuples, and one tuple as an object."""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, overload

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Belief, BeliefBatch
from csmisspec_theory.core.choices import (
    LOCATIONS,
    RELATIONS,
    Classification,
    MisspecificationClass,
)
from csmisspec_theory.core.masks import MaskClassification
from csmisspec_theory.errors import InvalidArgumentError, require

__all__ = ["EvaluationBatch", "PairEvaluation", "PairEvaluations"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class EvaluationBatch:
    r"""The evaluation of many tuples of one master set, as aligned arrays (one row a tuple).

    Attributes:
        classification: Codes, relations, optima, best elements and human choices.
        robot: ``C_R`` membership masks, shape ``(P, n)``.
        human: ``C_H`` membership masks, shape ``(P, n)``.
        entropy_h: ``H(B_H)`` in nats, ``(P,)``.
        entropy_r: ``H(B_R)``, ``(P,)``.
        entropy_change: ``ΔH = H(B_H) − H(B_R)``, ``(P,)``.
        mean_h: ``θ̄_H``, ``(P, d)``.
        mean_r: ``θ̄_R``, ``(P, d)``.
        return_h: ``θ*·φ(ξ*(θ̄_H))``, ``(P,)``.
        return_r: ``θ*·φ(ξ*(θ̄_R))``, ``(P,)``.
        regret: ``return_h − return_r``, ``(P,)``.
        plans: The optimal plans of the distinct mean parameters.
        plan_h: Index into ``plans`` of ``ξ*(θ̄_H)``, ``(P,)``.
        plan_r: Index into ``plans`` of ``ξ*(θ̄_R)``, ``(P,)``.
        probs_h: ``B_H``, ``(P, K)`` (``(0, K)`` when not kept).
        probs_r: ``B_R``, ``(P, K)`` (likewise).
        thetas: The prior's grid, ``(K, d)``.
    """

    classification: MaskClassification
    robot: BoolArray
    human: BoolArray
    entropy_h: FloatArray
    entropy_r: FloatArray
    entropy_change: FloatArray
    mean_h: FloatArray
    mean_r: FloatArray
    return_h: FloatArray
    return_r: FloatArray
    regret: FloatArray
    plans: list[Any]
    plan_h: IntArray
    plan_r: IntArray
    probs_h: FloatArray
    probs_r: FloatArray
    thetas: FloatArray

    def __len__(self) -> int:
        return int(self.regret.shape[0])

    @property
    def code(self) -> npt.NDArray[np.int8]:
        """Integer class codes, ``(P,)`` (see :meth:`where`)."""
        return self.classification.code

    def where(self, cls: MisspecificationClass | str) -> BoolArray:
        """Boolean mask of the tuples of class ``cls``, ``(P,)``."""
        return self.classification.where(cls)

    @property
    def human_choice(self) -> IntArray:
        """Master index of each tuple's human choice ``c_H``, ``(P,)``."""
        return self.classification.human_choice

    def to_frame(self) -> Any:
        """The batch as a :class:`pandas.DataFrame`, one row a tuple (needs the ``sweep`` extra).

        Columns: ``code``, ``relation``, ``optimum`` (strings: ``"A1"``, ``"SUBSET"``...),
        ``robot`` and ``human`` (tuples of master indices), ``human_choice`` and ``best``
        (master indices), ``entropy_h``, ``entropy_r``, ``entropy_change``, ``return_h``,
        ``return_r``, ``regret``, ``plan_h`` and ``plan_r`` (indices into :attr:`plans`), and
        ``mean_h_0 … mean_h_{d−1}``, ``mean_r_0 …`` (the beliefs' means). The numbers are the
        batch's own (no copy is rounded).

        Returns:
            A ``pandas.DataFrame``, with a default ``RangeIndex`` in tuple order (typed
            ``Any``: pandas is optional and untyped here).

        Raises:
            MissingExtraError: If pandas is not installed
                (``pip install 'csmisspec-theory[tables]'``).

        Examples:
            >>> from csmisspec_theory import ChoiceProblem, evaluate, OptimalHuman, BoltzmannRobot
            >>> from csmisspec_theory import Prior, choice_planner
            >>> prior, options = Prior([[1.0], [-1.0]]), [[0.0], [1.0]]
            >>> problem = ChoiceProblem(
            ...     values=[[0.0, 1.0], [0.0, -1.0]], true_values=[0.0, 1.0], prior=prior,
            ...     theta_star=[1.0], planner=choice_planner(options))
            >>> batch = evaluate(problem, [[True, True]], [[True, True]],
            ...     human_model=OptimalHuman(), robot_model=BoltzmannRobot(1.0))
            >>> frame = batch.to_frame()  # doctest: +SKIP
            >>> frame.loc[0, "code"], frame.loc[0, "robot"]  # doctest: +SKIP
            ('EXACT', (0, 1))
        """
        require("pandas", "tables", "EvaluationBatch.to_frame")
        pd = importlib.import_module("pandas")

        cls = self.classification
        columns: dict[str, Any] = {
            "code": [str(c) for c in cls.classes()],
            "relation": [str(RELATIONS[int(r)]) for r in cls.relation],
            "optimum": [str(LOCATIONS[int(o)]) for o in cls.optimum],
            "robot": [tuple(np.flatnonzero(row).tolist()) for row in self.robot],
            "human": [tuple(np.flatnonzero(row).tolist()) for row in self.human],
            "human_choice": np.asarray(cls.human_choice, dtype=np.int64),
            "best": np.asarray(cls.best, dtype=np.int64),
            "entropy_h": self.entropy_h,
            "entropy_r": self.entropy_r,
            "entropy_change": self.entropy_change,
            "return_h": self.return_h,
            "return_r": self.return_r,
            "regret": self.regret,
            "plan_h": np.asarray(self.plan_h, dtype=np.int64),
            "plan_r": np.asarray(self.plan_r, dtype=np.int64),
        }
        for side, means in (("h", self.mean_h), ("r", self.mean_r)):
            for j in range(means.shape[1]):
                columns[f"mean_{side}_{j}"] = means[:, j]
        return pd.DataFrame(columns)

    def objects(self, master: Sequence[Any]) -> PairEvaluations:
        """One :class:`PairEvaluation` per tuple, as a sequence that builds each on first use.

        Needs the kept beliefs (``keep_probs=True``). See :class:`PairEvaluations`.
        """
        return PairEvaluations(self, master)


class PairEvaluations(Sequence["PairEvaluation"]):
    """The per-tuple :class:`PairEvaluation` objects of a batch, a read-only sequence.

    Indexing, iterating and slicing give the objects in tuple order; each is built from the
    batch's arrays the first time it is asked for and kept, so evaluating many tuples costs no
    per-tuple Python work until the tuples are looked at one by one. The arrays themselves are
    :attr:`batch`.

    Args:
        batch: The evaluation, with its beliefs kept.
        master: The master set's elements (for the classifications' members).

    Raises:
        InvalidArgumentError: When the batch did not keep its beliefs.
    """

    def __init__(self, batch: EvaluationBatch, master: Sequence[Any]) -> None:
        if batch.probs_h.shape[0] != len(batch):
            raise InvalidArgumentError("the beliefs were not kept (keep_probs=False)")
        self.batch = batch
        self._master = list(master)
        self._built: list[PairEvaluation | None] = [None] * len(batch)
        self._beliefs = (BeliefBatch(batch.probs_h, batch.thetas),
                         BeliefBatch(batch.probs_r, batch.thetas))  # fmt: skip

    def __len__(self) -> int:
        return len(self._built)

    @overload
    def __getitem__(self, index: int) -> PairEvaluation: ...

    @overload
    def __getitem__(self, index: slice) -> list[PairEvaluation]: ...

    def __getitem__(self, index: int | slice) -> PairEvaluation | list[PairEvaluation]:
        if isinstance(index, slice):
            return [self[p] for p in range(*index.indices(len(self)))]
        p = range(len(self))[index]  # IndexError for out of range, negatives counted back
        built = self._built[p]
        if built is None:
            built = self._built[p] = self._build(p)
        return built

    def __repr__(self) -> str:
        return f"PairEvaluations({len(self)} tuples)"

    def _build(self, p: int) -> PairEvaluation:
        b = self.batch
        cls = b.classification.classification(p, self._master)
        ret_h, ret_r = float(b.return_h[p]), float(b.return_r[p])
        return PairEvaluation(
            entropy_change=float(b.entropy_change[p]),
            regret=ret_h - ret_r,
            classification=cls,
            belief_h=self._beliefs[0][p],
            belief_r=self._beliefs[1][p],
            human_choice=cls.human_choice,
            human_choice_index=int(b.classification.human_choice[p]),
            mean_h=b.mean_h[p],
            mean_r=b.mean_r[p],
            plan_h=b.plans[int(b.plan_h[p])],
            plan_r=b.plans[int(b.plan_r[p])],
            return_h=ret_h,
            return_r=ret_r,
        )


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
        human_choice: ``c_H``, the human's choice.
        human_choice_index: The row of ``c_H`` in the master list.
        mean_h: ``θ̄_H``, the mean of ``B_H``, shape ``(d,)``.
        mean_r: ``θ̄_R``, shape ``(d,)``.
        plan_h: ``ξ*(θ̄_H)``, the optimal plan for ``θ̄_H``.
        plan_r: ``ξ*(θ̄_R)``.
        return_h: ``θ*·φ(plan_h)``.
        return_r: ``θ*·φ(plan_r)``.
    """

    entropy_change: float
    regret: float
    classification: Classification[Any]
    belief_h: Belief
    belief_r: Belief
    human_choice: Any
    human_choice_index: int
    mean_h: FloatArray
    mean_r: FloatArray
    plan_h: Any
    plan_r: Any
    return_h: float
    return_r: float

    def __repr__(self) -> str:
        return (
            f"PairEvaluation(class={self.classification.code}, "
            f"entropy_change={self.entropy_change:.6g}, regret={self.regret:.6g})"
        )
