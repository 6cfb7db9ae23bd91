"""Exact mode: every ordered pair of subsets of a small master set (claims C3, C7, C9)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES, MisspecificationClass
from csmisspec_theory.core.masks import MaskClassification, classify_masks
from csmisspec_theory.core.sampling import enumerate_pairs
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.reproduction.setup import WorldSetup, evaluate_setup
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


def _class_means(
    values: FloatArray,
    cls: MaskClassification,
    names: Sequence[str],
    counts: dict[str, int],
    sym_expectation: Callable[[FloatArray, npt.NDArray[np.bool_]], float],
) -> dict[str, float]:
    """Uniform-over-the-class means.

    The swap-closed A3 class is summed pair by pair with its swaps (:func:`math.fsum`), so
    anti-symmetric measures give exactly 0.0 there too.
    """
    out = {}
    for c in names:
        if not counts[c]:
            out[c] = math.nan
        elif c == "A3":
            out[c] = sym_expectation(values, cls.where(c))
        else:
            out[c] = float(np.mean(values[cls.where(c)]))
    return out


def exact_enumeration(setup: WorldSetup, beta: float, n: int) -> ExactSummary:
    """Enumerate every ordered pair of subsets of the first ``n`` master elements (SPEC §4).

    All ``(2ⁿ − 1)²`` pairs are classified; the non-DETECTABLE ones go through the evaluation
    pipeline in one batch, which computes beliefs and plans once per distinct (set, chosen
    element), at most ``n·2ⁿ`` of them.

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
    if not 1 <= n <= min(12, size):
        raise InvalidArgumentError(
            f"exact enumeration needs 1 <= n <= min(12, |C_M| = {size}), got n = {n}"
        )
    sub = setup.head(n)
    robot, human = enumerate_pairs(n)
    cls = classify_masks(sub.values, robot, human, tol=TIE_TOL)
    choice = cls.human_choice
    ok = ~cls.where(M.DETECTABLE)
    batch = evaluate_setup(sub, robot[ok], human[ok], beta, keep_probs=False)
    dh = np.full(len(cls), np.nan)
    reg = np.full(len(cls), np.nan)
    dh[ok] = batch.entropy_change
    reg[ok] = batch.regret
    k = 2**n - 1
    idx = np.arange(len(cls))
    swap_idx = (idx % k) * k + idx // k  # pair (r, h) is at r*k + h; its swap at h*k + r

    def sym_expectation(values: FloatArray, members: npt.NDArray[np.bool_]) -> float:
        sel = np.flatnonzero(members & (idx < swap_idx))
        diag = np.flatnonzero(members & (idx == swap_idx))
        total = members.sum()
        if total == 0:
            return math.nan
        terms = (values[sel] + values[swap_idx[sel]]).tolist() + values[diag].tolist()
        return math.fsum(terms) / float(total)

    a1a2 = cls.where(M.A1) | cls.where(M.A2)
    a3 = cls.where(M.A3)
    sym = a1a2 | a3
    anti = max(
        float(np.max(np.abs(reg[sym] + reg[swap_idx[sym]]), initial=0.0)),
        float(np.max(np.abs(dh[sym] + dh[swap_idx[sym]]), initial=0.0)),
    )
    both_ok = ok & ok[swap_idx]
    violations = int(np.sum(both_ok & (choice != choice[swap_idx])))
    worst = ok & worst_in_robot_set(sub.values, robot, choice)
    single = human.sum(axis=1) == 1
    names = [str(c) for c in (*PAPER_CLASSES, M.EXACT)]
    counts = {c: int(np.sum(cls.where(c))) for c in names}
    return ExactSummary(
        world=setup.name,
        n=n,
        pairs=len(cls),
        counts=counts,
        mean_entropy_change=_class_means(dh, cls, names, counts, sym_expectation),
        mean_regret=_class_means(reg, cls, names, counts, sym_expectation),
        a1a2_expected_regret=sym_expectation(reg, a1a2),
        a1a2_expected_entropy_change=sym_expectation(dh, a1a2),
        a3_expected_regret=sym_expectation(reg, a3),
        a3_expected_entropy_change=sym_expectation(dh, a3),
        max_abs_antisymmetry=anti,
        condition_violations=violations,
        worst_by_class={c: int(np.sum(worst & ~single & cls.where(c))) for c in names},
        worst_singleton_by_class={c: int(np.sum(worst & single & cls.where(c))) for c in names},
        seconds=time.perf_counter() - t0,
    )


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
