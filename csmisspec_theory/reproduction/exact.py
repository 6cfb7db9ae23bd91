"""Exact mode: every ordered pair of subsets of a small master set (claims C3, C7, C9)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES, MisspecificationClass
from csmisspec_theory.core.masks import SUBSET_PAIRS_MAX_N, classify_subset_pairs
from csmisspec_theory.core.pipeline import case_measures
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.models import BoltzmannRobot
from csmisspec_theory.reproduction.setup import WorldSetup
from csmisspec_theory.validation import TIE_TOL

__all__ = ["ExactSummary", "exact_enumeration", "worst_in_robot_set"]

FloatArray = npt.NDArray[np.float64]
M = MisspecificationClass


@dataclass(frozen=True)
class ExactSummary:
    """Exact statistics over every ordered pair of subsets of the first ``n`` master elements.

    Attributes:
        world: The world's name.
        n: How many master elements were enumerated.
        pairs: How many ordered pairs of non-empty subsets, ``(2ⁿ − 1)²``.
        counts: Pairs of each class.
        mean_entropy_change, mean_regret: Uniform-over-the-class means, per class.
        a1a2_expected_regret, a1a2_expected_entropy_change: Expectation under the uniform
            (symmetric) distribution on A1 ∪ A2 pairs (Theorem 1, claim C3).
        a3_expected_regret, a3_expected_entropy_change: The same on A3 pairs (claim C9).
        max_abs_antisymmetry: Largest ``|f(x, y) + f(y, x)|`` over the A1, A2 and A3 pairs, for
            regret and entropy change alike (0.0 when exactly anti-symmetric).
        condition_violations: Pairs whose two orientations are both non-DETECTABLE but whose
            human choices differ (the theorem's condition; claim C9 says 0).
        worst_by_class: Per class, the pairs with ``|C_H| ≥ 2`` whose human choice is strictly
            the worst element of ``C_R`` (``|C_R| ≥ 2``; claim C7 says only B3).
        worst_singleton_by_class: The same for ``|C_H| = 1`` (B2 can occur there: the paper's
            argument needs ``|C_H| > 1``).
        seconds: Wall time.
    """

    world: str
    n: int
    pairs: int
    counts: dict[str, int]
    mean_entropy_change: dict[str, float]
    mean_regret: dict[str, float]
    a1a2_expected_regret: float
    a1a2_expected_entropy_change: float
    a3_expected_regret: float
    a3_expected_entropy_change: float
    max_abs_antisymmetry: float
    condition_violations: int
    worst_by_class: dict[str, int]
    worst_singleton_by_class: dict[str, int]
    seconds: float


def exact_enumeration(setup: WorldSetup, beta: float, n: int) -> ExactSummary:
    """Enumerate every ordered pair of subsets of the first ``n`` master elements (SPEC §4).

    All ``(2ⁿ − 1)²`` pairs are classified bit by bit
    (:func:`~csmisspec_theory.core.masks.classify_subset_pairs`, the optimal human at
    ``tol = 1e-9``), and the measures are assembled from per-case tables: the belief, entropy
    and plan of each distinct (set, chosen element) case, at most ``n·2ⁿ⁻¹`` of them, computed
    once by the evaluation pipeline (:func:`~csmisspec_theory.core.pipeline.case_measures`, the
    Boltzmann robot with ``beta``). A pair's ``ΔH`` and regret are then a difference of two
    table entries, the very numbers :func:`~csmisspec_theory.reproduction.setup.evaluate_setup`
    gives for it. A pair and its swap sit at transposed places of the ``(2ⁿ − 1)²`` layout.

    Raises:
        InvalidArgumentError: For ``n`` outside ``1 … min(12, |C_M|)``.

    Examples:
        >>> import csmisspec_theory as cs
        >>> from csmisspec_theory.reproduction import setup_world
        >>> world, prior = cs.paper_gridworlds()[0], cs.circle_prior()
        >>> s = setup_world("w", world, prior, cs.default_theta_star())
        >>> ex = exact_enumeration(s, 1.0, 3)
        >>> ex.pairs, ex.a1a2_expected_regret, ex.condition_violations
        (49, 0.0, 0)
    """
    t0 = time.perf_counter()
    size = len(setup.master)
    if not 1 <= n <= min(SUBSET_PAIRS_MAX_N, size):
        raise InvalidArgumentError(
            f"exact enumeration needs 1 <= n <= min(12, |C_M| = {size}), got n = {n}"
        )
    sub = setup.head(n)
    k = 2**n - 1
    cls = classify_subset_pairs(sub.values, tol=TIE_TOL)
    code = cls.code.reshape(k, k)
    choice = cls.human_choice.reshape(k, k)
    names = [str(c) for c in (*PAPER_CLASSES, M.EXACT)]
    where = {c: code == M(c).int_code for c in names}
    ok = code != M.DETECTABLE.int_code
    dh, reg, worst = _pair_measures(sub, beta, choice, ok)
    dh_sym, reg_sym = _Swapped(dh, where), _Swapped(reg, where)
    codes = np.arange(1, k + 1)
    single = np.broadcast_to(((codes & (codes - 1)) == 0)[None, :], (k, k))  # |C_H| = 1
    counts = {c: int(np.count_nonzero(where[c])) for c in names}
    return ExactSummary(
        world=setup.name,
        n=n,
        pairs=len(cls),
        counts=counts,
        mean_entropy_change=_class_means(dh_sym, where, counts),
        mean_regret=_class_means(reg_sym, where, counts),
        a1a2_expected_regret=reg_sym.mean("A1", "A2"),
        a1a2_expected_entropy_change=dh_sym.mean("A1", "A2"),
        a3_expected_regret=reg_sym.mean("A3"),
        a3_expected_entropy_change=dh_sym.mean("A3"),
        max_abs_antisymmetry=max(reg_sym.max_abs_sum(), dh_sym.max_abs_sum()),
        condition_violations=int(np.count_nonzero(ok & ok.T & (choice != choice.T))),
        worst_by_class={c: int(np.count_nonzero(worst & ~single & where[c])) for c in names},
        worst_singleton_by_class={
            c: int(np.count_nonzero(worst & single & where[c])) for c in names
        },
        seconds=time.perf_counter() - t0,
    )


def _pair_measures(
    sub: WorldSetup, beta: float, choice: npt.NDArray[np.intp], ok: npt.NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """``ΔH``, regret (NaN where DETECTABLE) and claim C7's worst-choice flag of every pair.

    All three come from per-case tables indexed by (set, chosen element): the case's entropy
    and plan return, and whether the chosen element is strictly the worst of a robot set of at
    least two (:func:`worst_in_robot_set`). Rows are processed in blocks that stay in cache.
    """
    n = sub.problem.size
    k = 2**n - 1
    bits = ((np.arange(1, k + 1)[:, None] >> np.arange(n)) & 1).astype(bool)
    case_set, case_chosen = np.nonzero(bits)  # row-major: set by set, members in order
    case_at = np.zeros(k * n, dtype=np.intp)  # case of (set row s, element e) at s·n + e
    case_at[case_set * n + case_chosen] = np.arange(case_set.size)
    ent, ret = case_measures(
        sub.problem, bits[case_set], case_chosen, robot_model=BoltzmannRobot(beta)
    )
    worst_case = np.zeros(k * n, dtype=bool)
    worst_case[case_set * n + case_chosen] = worst_in_robot_set(
        sub.values, bits[case_set], case_chosen
    )
    dh, reg = np.empty((k, k)), np.empty((k, k))
    worst = np.empty((k, k), dtype=bool)
    human_rows = np.arange(k)[None, :] * n
    step = max(1, 2**18 // k)
    for lo in range(0, k, step):
        span = slice(lo, min(lo + step, k))
        pick = choice[span]
        robot_at = np.arange(span.start, span.stop)[:, None] * n + pick
        human_case = case_at[human_rows + pick]
        robot_case = case_at[robot_at]  # a DETECTABLE pair's is junk, masked below
        keep = ok[span]
        dh[span] = np.where(keep, ent[human_case] - ent[robot_case], np.nan)
        reg[span] = np.where(keep, ret[human_case] - ret[robot_case], np.nan)
        worst[span] = keep & worst_case[robot_at]
    return dh, reg, worst


class _Swapped:
    """A measure over the ``[r, h]`` layout with each pair's sum with its swap (the transpose)."""

    def __init__(self, values: FloatArray, where: dict[str, npt.NDArray[np.bool_]]) -> None:
        self.values = values
        self.sums = values + values.T
        self.where = where
        self._means: dict[tuple[str, ...], float] = {}

    def mean(self, *classes: str) -> float:
        """Mean over the swap-closed union of ``classes``, summed with the swaps exactly.

        Each pair above the diagonal is added to its swap first and the terms are summed with
        :func:`math.fsum`, so an anti-symmetric measure gives exactly 0.0.
        """
        if classes not in self._means:
            members = self.where[classes[0]]
            for c in classes[1:]:
                members = members | self.where[c]
            total = int(np.count_nonzero(members))
            if total == 0:
                self._means[classes] = math.nan
            else:
                above = self.sums[np.triu(members, 1)]
                diagonal = np.diagonal(self.values)[np.diagonal(members)]
                terms = np.concatenate([above, diagonal])
                exact = math.fsum(terms[terms != 0.0].tolist())
                self._means[classes] = exact / float(total)
        return self._means[classes]

    def max_abs_sum(self) -> float:
        """Largest ``|f(x, y) + f(y, x)|`` over the A1, A2 and A3 pairs."""
        sym = self.where["A1"] | self.where["A2"] | self.where["A3"]
        return float(np.max(np.abs(self.sums[sym]), initial=0.0))


def _class_means(
    measure: _Swapped, where: dict[str, npt.NDArray[np.bool_]], counts: dict[str, int]
) -> dict[str, float]:
    """Uniform-over-the-class means; the swap-closed A3 class summed with its swaps (exact)."""
    out = {}
    for c, members in where.items():
        if not counts[c]:
            out[c] = math.nan
        elif c == "A3":
            out[c] = measure.mean(c)
        else:
            out[c] = float(np.mean(measure.values[members]))
    return out


def worst_in_robot_set(
    values: FloatArray, robot: npt.NDArray[np.bool_], choice: npt.NDArray[np.intp]
) -> npt.NDArray[np.bool_]:
    """Whether ``c_H`` is strictly the worst element of ``C_R``, per tuple (claim C7).

    Strictly: by more than the tie tolerance, with ``|C_R| ≥ 2``.

    Examples:
        >>> worst_in_robot_set(np.array([0.0, 1.0]), np.array([[True, True]]), np.array([0]))
        array([ True])
    """
    v = np.broadcast_to(values, robot.shape)
    others = np.where(robot, v, np.inf)
    others[np.arange(robot.shape[0]), choice] = np.inf
    flags: npt.NDArray[np.bool_] = (robot.sum(axis=1) >= 2) & (
        values[choice] < others.min(axis=1) - TIE_TOL
    )
    return flags
