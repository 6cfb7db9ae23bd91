r"""The paper's findings on the ecosystem's worlds, beside the paper's own (issue 26).

For each world (MiniGrid's and gymnasium's, made tabular by
:mod:`csmisspec_theory.worlds.ecosystem`, and the paper's gridworlds on the same prior, θ* and
seed) this runs, in the paper's setting (optimal human, Boltzmann robot with ``β``):

* the **exact mode**: every ordered pair of non-empty subsets of the first ``n`` master
  elements (``n = min(exact_n, |C_M|)``), classified and evaluated: each class's population,
  not a sample (:func:`~csmisspec_theory.reproduction.exact.exact_enumeration` for the
  expectations that must be exactly 0);
* the **randomized classes**: up to ``per_class`` distinct tuples of each class drawn from the
  whole master set (fewer when the class has fewer; the table says how many);
* the **claims** C1–C9 decided on the exact populations (:data:`ECOSYSTEM_CLAIMS`, one function
  a claim): do zero expected regret under symmetric misspecification, B3's heavy tail and the
  sign pattern of ΔH carry over?

C8 (goal bias) is read as: ``C_H`` = master trajectories that collect the goal, ``C_R`` = the
whole master set.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES
from csmisspec_theory.core.masks import classify_masks, classify_subset_pairs
from csmisspec_theory.core.sampling import IndexPair, sample_tuples
from csmisspec_theory.errors import ImpossibleRequestError, InvalidArgumentError
from csmisspec_theory.feedback.demonstration import evaluate_paper_setting
from csmisspec_theory.reproduction.exact import ExactSummary, exact_enumeration
from csmisspec_theory.validation import TIE_TOL
from csmisspec_theory.worlds.setup import WorldSetup, pair_masks

__all__ = [
    "ECOSYSTEM_CLAIMS",
    "ClassPopulation",
    "WorldFindings",
    "claim_rows",
    "class_rows",
    "world_findings",
]

FloatArray = npt.NDArray[np.float64]
CLASSES = [str(c) for c in PAPER_CLASSES]


@dataclass(frozen=True)
class ClassPopulation:
    """ΔH and regret of every pair of one class in the exact mode (and of the random draws).

    Attributes:
        entropy_change, regret: ``(N,)`` over the class's whole population.
        sampled_entropy_change, sampled_regret: The randomized draws (``(N_s,)``).
    """

    entropy_change: FloatArray
    regret: FloatArray
    sampled_entropy_change: FloatArray
    sampled_regret: FloatArray

    @property
    def size(self) -> int:
        """``N``, the pairs of the class."""
        return int(self.regret.size)


@dataclass(frozen=True, eq=False)
class WorldFindings:
    """One world's exact populations, random draws, exact summary and goal-bias tuple.

    Attributes:
        name: The world's label.
        kind: ``"paper"`` or ``"ecosystem"``.
        master: ``|C_M|``.
        n: Master elements enumerated in the exact mode.
        classes: Per class code, its :class:`ClassPopulation`.
        exact: The exact summary (C3, C7, C9).
        goal_bias: ``(class, ΔH, regret)`` of the goal-bias tuple, or ``None`` when the master
            set has no goal-collecting trajectory or only such.
    """

    name: str
    kind: str
    master: int
    n: int
    classes: dict[str, ClassPopulation]
    exact: ExactSummary
    goal_bias: tuple[str, float, float] | None = field(default=None)


def _population(setup: WorldSetup, n: int, beta: float) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Every non-DETECTABLE pair of subsets of the first ``n`` elements, by class."""
    sub = setup.head(n)
    cls = classify_subset_pairs(sub.values, tol=TIE_TOL)
    k = 2**n - 1
    bits = ((np.arange(1, k + 1)[:, None] >> np.arange(n)) & 1).astype(bool)
    robot = np.repeat(bits, k, axis=0)
    human = np.tile(bits, (k, 1))
    codes = np.array([str(c) for c in cls.classes()])
    keep = np.isin(codes, CLASSES)
    res = evaluate_paper_setting(sub.problem, robot[keep], human[keep], beta, keep_probs=False)
    kept = codes[keep]
    return {c: (res.entropy_change[kept == c], res.regret[kept == c]) for c in CLASSES}


def _sampled(
    setup: WorldSetup, beta: float, rng: np.random.Generator, per_class: dict[str, int]
) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Random distinct tuples of each class over the whole master set, evaluated.

    The paper's sampler (:func:`~csmisspec_theory.core.sampling.sample_tuples`) draws as many
    as asked; when it cannot find that many distinct tuples (a tiny master set, whose class may
    hold tuples its draws rarely reach) the request shrinks by one until it can.
    """
    out = {}
    for c in CLASSES:
        pairs: list[IndexPair] = []
        for count in range(per_class[c], 0, -1):
            try:
                pairs = sample_tuples(setup.values, c, count, rng, tol=TIE_TOL)
                break
            except ImpossibleRequestError:
                continue
        if not pairs:
            out[c] = (np.zeros(0), np.zeros(0))
            continue
        r, h = pair_masks(pairs, len(setup.master))
        res = evaluate_paper_setting(setup.problem, r, h, beta, keep_probs=False)
        out[c] = (res.entropy_change, res.regret)
    return out


def _goal_bias(setup: WorldSetup, beta: float) -> tuple[str, float, float] | None:
    """C8: ``C_H`` = the goal-collecting master trajectories, ``C_R`` = the master set."""
    goal = np.array([t.features[1] > 0 for t in setup.master])
    if not goal.any() or goal.all():
        return None
    robot, human = np.ones((1, goal.size), dtype=bool), goal[None, :]
    code = str(classify_masks(setup.values, robot, human, tol=TIE_TOL).classes()[0])
    if code not in CLASSES:
        return (code, math.nan, math.nan)
    res = evaluate_paper_setting(setup.problem, robot, human, beta, keep_probs=False)
    return (code, float(res.entropy_change[0]), float(res.regret[0]))


def world_findings(
    setup: WorldSetup,
    kind: str,
    *,
    beta: float,
    exact_n: int,
    per_class: int,
    rng: np.random.Generator,
) -> WorldFindings:
    """The exact mode, the randomized classes and the goal-bias tuple of one world.

    Args:
        setup: The world's set-up (:func:`~csmisspec_theory.worlds.setup.setup_world`).
        kind: ``"paper"`` or ``"ecosystem"`` (a label for the tables).
        beta: The robot's (and the reference posterior's) rationality.
        exact_n: Most master elements enumerated (``1 … 12``).
        per_class: Most random tuples drawn per class.
        rng: The generator of the random draws.

    Raises:
        InvalidArgumentError: For ``exact_n`` outside ``1 … 12`` or a negative ``per_class``.
    """
    if not 1 <= exact_n <= 12:
        raise InvalidArgumentError(f"exact_n must be between 1 and 12, got {exact_n}")
    if per_class < 0:
        raise InvalidArgumentError(f"per_class must be at least 0, got {per_class}")
    n = min(exact_n, len(setup.master))
    pop = _population(setup, n, beta)
    whole = pop if n == len(setup.master) else None
    # How many distinct tuples each class has over the whole master set: known exactly when the
    # exact mode covered it; otherwise per_class is asked for (the sampler shrinks it if need be).
    avail = {c: whole[c][0].size if whole is not None else per_class for c in CLASSES}
    drawn = _sampled(setup, beta, rng, {c: min(per_class, avail[c]) for c in CLASSES})
    classes = {c: ClassPopulation(*pop[c], *drawn[c]) for c in CLASSES}
    exact = exact_enumeration(setup, beta, n)
    return WorldFindings(setup.name, kind, len(setup.master), n, classes, exact,
                         _goal_bias(setup, beta))  # fmt: skip


# --------------------------------------------------------------------------------------------
# The claims, one function each (registered once; the tables iterate the registry)

Verdict = tuple[str, str]  # ("holds" | "fails" | "n/a", what was measured)

ECOSYSTEM_CLAIMS: dict[str, Callable[[WorldFindings], Verdict]] = {}
"""Claim id → its decision on one world's findings, in report order."""


def _claim(cid: str) -> Callable[[Callable[[WorldFindings], Verdict]], Callable[..., Verdict]]:
    def add(func: Callable[[WorldFindings], Verdict]) -> Callable[[WorldFindings], Verdict]:
        ECOSYSTEM_CLAIMS[cid] = func
        return func

    return add


def _verdict(ok: bool) -> str:
    return "holds" if ok else "fails"


def _mirror(w: WorldFindings, attr: str) -> Verdict:
    a1, a2 = getattr(w.classes["A1"], attr), getattr(w.classes["A2"], attr)
    if not a1.size:
        return ("n/a", "no A1 pair")
    ok = a1.size == a2.size and bool(np.array_equal(np.sort(a1), np.sort(-a2)))
    return (_verdict(ok), f"{a1.size} A1 and {a2.size} A2 pairs")


@_claim("C1")
def _c1(w: WorldFindings) -> Verdict:
    """A1 and A2 entropy changes mirror each other exactly."""
    return _mirror(w, "entropy_change")


@_claim("C2")
def _c2(w: WorldFindings) -> Verdict:
    """A1 and A2 regrets mirror each other exactly."""
    return _mirror(w, "regret")


@_claim("C3")
def _c3(w: WorldFindings) -> Verdict:
    """Expected regret over the symmetric A1 ∪ A2 mixture is exactly 0."""
    e = w.exact.a1a2_expected_regret
    if math.isnan(e):
        return ("n/a", "no A1 pair")
    return (_verdict(e == 0.0), f"E[regret] = {e!r}")


def _median(w: WorldFindings, c: str, attr: str) -> float:
    x = getattr(w.classes[c], attr)
    return float(np.median(x)) if x.size else math.nan


@_claim("C4")
def _c4(w: WorldFindings) -> Verdict:
    """Median ΔH: A1, A3 > 0; A2, B2 < 0; B3's IQR overlaps every class's.

    The reproduction's reading; the opposite-sign reading ``ΔH = H(B_R) − H(B_H)`` is reported
    beside it. Over an exact population A3 is swap-closed, so its ΔH is symmetric about 0 and
    its median is exactly 0: the A3 part cannot hold there.
    """
    present = [c for c in CLASSES if w.classes[c].size]
    med = {c: _median(w, c, "entropy_change") for c in present}
    text = ", ".join(f"{c} {m:+.3g}" for c, m in med.items())
    want = {"A1": 1.0, "A3": 1.0, "A2": -1.0, "B2": -1.0}
    ours = all(np.sign(med[c]) == s for c, s in want.items() if c in med)
    opposite = all(np.sign(med[c]) == -s for c, s in want.items() if c in med)
    iqr = {c: np.percentile(w.classes[c].entropy_change, [25, 75]) for c in present}
    overlap = "B3" not in iqr or all(
        iqr["B3"][0] <= iqr[c][1] and iqr[c][0] <= iqr["B3"][1] for c in iqr if c != "B3"
    )
    return (_verdict(ours and overlap), f"medians {text}; B3 overlaps all: {overlap}; "
            f"opposite-sign reading holds: {opposite}")  # fmt: skip


@_claim("C5")
def _c5(w: WorldFindings) -> Verdict:
    """Every class has median regret 0."""
    med = {c: _median(w, c, "regret") for c in CLASSES if w.classes[c].size}
    bad = {c: m for c, m in med.items() if m != 0.0}
    return (_verdict(not bad), "all 0" if not bad else f"non-zero: {bad}")


@_claim("C6")
def _c6(w: WorldFindings) -> Verdict:
    """B3's regret has a heavier right tail (95th percentile) than A3's and B2's."""
    tail = {
        c: float(np.percentile(w.classes[c].regret, 95))
        for c in ("A3", "B2", "B3")
        if w.classes[c].size
    }
    if "B3" not in tail:
        return ("n/a", "no B3 pair")
    text = ", ".join(f"{c} {v:.3g}" for c, v in tail.items())
    return (_verdict(all(tail["B3"] > v for c, v in tail.items() if c != "B3")),
            f"95th percentile of regret: {text}")  # fmt: skip


@_claim("C7")
def _c7(w: WorldFindings) -> Verdict:
    """With ``|C_H| ≥ 2`` the human's choice is the worst of ``C_R`` only in B3."""
    worst = {c: v for c, v in w.exact.worst_by_class.items() if v}
    return (_verdict(set(worst) <= {"B3"}), f"worst-choice pairs {worst or 'none'}")


@_claim("C8")
def _c8(w: WorldFindings) -> Verdict:
    """Goal bias gives B2 with ΔH < 0 and regret > 0."""
    if w.goal_bias is None:
        return ("n/a", "no goal-bias tuple (every or no master trajectory collects the goal)")
    code, dh, reg = w.goal_bias
    ok = code == "B2" and dh < 0 < reg
    opposite = code == "B2" and -dh < 0 < reg
    return (_verdict(ok), f"{code}, ΔH {dh:+.3g}, regret {reg:+.3g}; "
            f"opposite-sign reading holds: {opposite}")  # fmt: skip


@_claim("C9")
def _c9(w: WorldFindings) -> Verdict:
    """The symmetric A3 mixture has exactly 0 expected regret; no condition violation."""
    e, v = w.exact.a3_expected_regret, w.exact.condition_violations
    if math.isnan(e):
        return ("n/a", "no A3 pair")
    return (_verdict(e == 0.0 and v == 0), f"E[regret | A3] = {e!r}, violations {v}")


def class_rows(findings: Sequence[WorldFindings]) -> list[dict[str, object]]:
    """One row per world and class: population and draws, median ΔH and regret, the tail."""
    rows = []
    for w in findings:
        for c in CLASSES:
            p = w.classes[c]
            rows.append({
                "world": w.name, "kind": w.kind, "master": w.master, "n": w.n, "class": c,
                "pairs": p.size,
                "median_entropy_change": _median(w, c, "entropy_change"),
                "median_regret": _median(w, c, "regret"),
                "mean_regret": float(p.regret.mean()) if p.size else math.nan,
                "max_regret": float(p.regret.max()) if p.size else math.nan,
                "p_regret_gt_1": float((p.regret > 1).mean()) if p.size else math.nan,
                "sampled": int(p.sampled_regret.size),
                "sampled_mean_regret": (
                    float(p.sampled_regret.mean()) if p.sampled_regret.size else math.nan
                ),
            })  # fmt: skip
    return rows


def claim_rows(findings: Sequence[WorldFindings]) -> list[dict[str, object]]:
    """One row per world and claim: the verdict and what was measured."""
    return [
        {"world": w.name, "kind": w.kind, "claim": cid, "verdict": v, "measured": text}
        for w in findings
        for cid, decide in ECOSYSTEM_CLAIMS.items()
        for v, text in [decide(w)]
    ]
