"""The paper's claims C1–C9 as data: one function per claim, registered once (SPEC §4).

Each claim is a function of the run's :class:`ClaimInputs` that returns a frozen :class:`Claim`
(id, statement, kind, statistic, value, n, verdict and, where useful, parts and diagnostics).
:data:`CLAIMS` holds them in order; ``claims.md``, ``claims.json``, the summary, the command line
and the docs iterate it instead of naming each claim. A new claim is one decorated function.

The statistical claims draw their bootstrap resamples from the run's generator, in registry
order, so a run stays a deterministic function of its seed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES, MisspecificationClass
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.sampling import IndexPair, swap
from csmisspec_theory.core.statistics import (
    bootstrap_interval,
    bootstrap_statistics,
    median_rows,
    p95_rows,
    summary_stats,
)
from csmisspec_theory.core.symmetry import SymmetricDistribution
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.reproduction.config import PAPER, ReproductionConfig
from csmisspec_theory.reproduction.exact import ExactSummary, worst_in_robot_set
from csmisspec_theory.reproduction.runs import RandomizedRun
from csmisspec_theory.reproduction.setup import WorldSetup, evaluate_setup, pair_masks

__all__ = ["CLAIMS", "Claim", "ClaimInputs", "decide_claims", "register_claim"]

FloatArray = npt.NDArray[np.float64]
M = MisspecificationClass
CLASS_NAMES = [str(c) for c in PAPER_CLASSES]


@dataclass(frozen=True)
class Claim:
    """A claim's decision on one run.

    Attributes:
        id: ``"C1"`` … ``"C9"``.
        statement: The claim in words.
        kind: ``"exact"``, ``"statistical"`` or ``"structural"`` (with any proviso).
        statistic: What is measured to decide it.
        value: The measured numbers (JSON-able).
        n: How many samples the decision rests on (a number, or counts by part).
        holds: ``True``, ``False``, or ``None`` when the run cannot decide it.
        parts: The verdicts of the claim's parts, when it has several.
        diagnostic: The verdicts under the opposite ΔH sign convention (not the claim).
        paper: The paper's own figures, when it reports them.
        note: A remark a reader must see beside the verdict.
    """

    id: str
    statement: str
    kind: str
    statistic: str
    value: Any
    n: Any
    holds: bool | None
    parts: Mapping[str, bool] | None = None
    diagnostic: Mapping[str, bool] | None = None
    paper: Any = None
    note: str | None = None

    @property
    def why(self) -> str:
        """One line on the verdict: the parts that fail, or why it is undecided."""
        if self.holds is None:
            return f"undecided: {self.kind}"
        if self.parts:
            failed = [k for k, v in self.parts.items() if not v]
            return "holds" if not failed else "fails: " + "; ".join(failed)
        return "holds" if self.holds else f"fails: {self.statistic}"

    def record(self) -> dict[str, Any]:
        """The claim as a ``claims.json`` record.

        Keys ``claim``, ``kind``, ``statistic``, ``value``, ``n``, ``holds``, ``why``, and
        ``parts``, ``paper``, ``note`` and ``with_opposite_sign_convention`` where present.
        """
        out: dict[str, Any] = {
            "claim": self.statement,
            "kind": self.kind,
            "statistic": self.statistic,
            "value": self.value,
            "n": self.n,
            "holds": self.holds,
            "why": self.why,
        }
        if self.parts is not None:
            out["parts"] = dict(self.parts)
        if self.diagnostic is not None:
            out["with_opposite_sign_convention"] = dict(self.diagnostic)
        if self.paper is not None:
            out["paper"] = self.paper
        if self.note is not None:
            out["note"] = self.note
        return out


@dataclass(frozen=True, eq=False)
class ClaimInputs:
    """Everything the claims read from one run.

    Attributes:
        config: The configuration.
        paper: The paper run (24 tuples per class over four worlds, by default).
        large: The large run that decides C4–C6 (``None`` when skipped).
        goal: The goal-bias tuple's evaluation (one row).
        exact: The exact mode's summaries, one per world (empty when skipped).
        c9_pairs: Per world, claim C9's swap-closed A3 tuples.
        rng: The run's generator; the statistical claims draw from it in registry order.
    """

    config: ReproductionConfig
    paper: RandomizedRun
    large: RandomizedRun | None
    goal: EvaluationBatch
    exact: Sequence[ExactSummary]
    c9_pairs: Sequence[Sequence[IndexPair]]
    rng: np.random.Generator

    @property
    def runs(self) -> list[RandomizedRun]:
        """The paper run, then the large run when there is one."""
        return [self.paper] + ([self.large] if self.large is not None else [])

    @property
    def big(self) -> RandomizedRun:
        """The run that decides the statistical claims: the large one when there is one."""
        return self.large if self.large is not None else self.paper


ClaimFunction = Callable[[ClaimInputs], Claim]

CLAIMS: dict[str, ClaimFunction] = {}
"""The claim functions by id, in the order they are decided and reported."""


def register_claim(cid: str) -> Callable[[ClaimFunction], ClaimFunction]:
    """Register a claim function under ``cid`` (a decorator)."""

    def add(func: ClaimFunction) -> ClaimFunction:
        if cid in CLAIMS:
            raise InvalidArgumentError(f"claim {cid} is already registered")
        CLAIMS[cid] = func
        return func

    return add


def decide_claims(
    inputs: ClaimInputs, *, on_claim: Callable[[str], None] | None = None
) -> list[Claim]:
    """Decide every registered claim on one run, in registry order.

    Args:
        inputs: The run's inputs.
        on_claim: Called with each claim's id before it is decided (progress display).
    """
    out = []
    for cid, func in CLAIMS.items():
        if on_claim is not None:
            on_claim(cid)
        out.append(func(inputs))
    return out


# --------------------------------------------------------------------------------------------
# C1, C2: the A1/A2 mirror


def _mirror(cid: str, attr: str, what: str) -> ClaimFunction:
    def decide(d: ClaimInputs) -> Claim:
        statement = f"A1 and A2 {what} distributions are exact mirror images"
        if d.config.a2_mode == "mirror":
            gap = max(
                float(np.max(np.abs(r.pooled(attr, M.A1) + r.pooled(attr, M.A2)), initial=0))
                for r in d.runs
            )
            n = sum(r.pooled(attr, M.A1).size for r in d.runs)
            return Claim(cid, statement, "exact", "max over paired tuples |A1 + A2 (its swap)|",
                         gap, n, gap == 0.0)  # fmt: skip
        a1 = np.sort(d.paper.pooled(attr, M.A1))
        a2 = np.sort(-d.paper.pooled(attr, M.A2))
        gap = float(np.max(np.abs(a1 - a2))) if a1.size == a2.size else math.nan
        return Claim(
            cid,
            statement,
            "exact (needs a2_mode='mirror'; independent A2 is only mirrored in law)",
            "max |sorted A1 − sorted(−A2)|",
            gap,
            int(a1.size),
            None,
        )

    return decide


register_claim("C1")(_mirror("C1", "entropy_change", "entropy change"))
register_claim("C2")(_mirror("C2", "regret", "regret"))


# --------------------------------------------------------------------------------------------
# C3, C9: exact zero expectations


def symmetric_expected_regret(
    setup: WorldSetup, distribution: SymmetricDistribution[int], beta: float
) -> float:
    """``E_D[regret]`` of a symmetric distribution over index pairs, exact by enumeration."""
    pairs = [(tuple(x), tuple(y)) for x, y in distribution.support]
    robot, human = pair_masks(pairs, len(setup.master))
    res = evaluate_setup(setup, robot, human, beta, keep_probs=False)
    table = {pair: float(res.regret[i]) for i, pair in enumerate(pairs)}
    return distribution.expectation(lambda x, y: table[(tuple(x), tuple(y))])


@register_claim("C3")
def claim_c3(d: ClaimInputs) -> Claim:
    """C3: the symmetric A1 ∪ A2 mixture has expected regret exactly 0 (Theorem 1)."""
    sampled = [
        symmetric_expected_regret(setup, SymmetricDistribution.closure(pairs[M.A1]), d.config.beta)
        for setup, pairs in zip(d.paper.setups, d.paper.pairs, strict=True)
    ]
    exact = [e.a1a2_expected_regret for e in d.exact if not math.isnan(e.a1a2_expected_regret)]
    return Claim(
        "C3",
        "expected regret over the symmetric A1 ∪ A2 mixture is exactly 0 (Theorem 1)",
        "exact",
        "E_D[regret], D = uniform on the sampled A1 tuples and their swaps, per world; and D = "
        "uniform on all A1 ∪ A2 pairs of the first n master elements (exact mode)",
        {"sampled": sampled, "exact": exact},
        {
            "sampled_a1_tuples_and_swaps": sum(2 * len(p[M.A1]) for p in d.paper.pairs),
            "exact_a1_a2_pairs": sum(e.counts["A1"] + e.counts["A2"] for e in d.exact),
        },
        all(v == 0.0 for v in [*sampled, *exact]),
    )


# --------------------------------------------------------------------------------------------
# C4–C6: statistical claims on the large run


@register_claim("C4")
def claim_c4(d: ClaimInputs) -> Claim:
    """C4: the signs of the median ΔH per class, and B3's overlap with every class."""
    n_boot = d.config.bootstrap
    medians: dict[str, Any] = {}
    for c in CLASS_NAMES:
        x = d.big.pooled("entropy_change", c)
        lo, hi = bootstrap_interval(x, median_rows, d.rng, n_boot)
        st = summary_stats(x)
        medians[c] = {"median": st["median"], "ci95": [lo, hi], "q1": st["q1"], "q3": st["q3"]}
    pos = all(medians[c]["ci95"][0] > 0 for c in ("A1", "A3"))
    neg = all(medians[c]["ci95"][1] < 0 for c in ("A2", "B2"))
    b3 = medians["B3"]
    overlap = all(
        b3["q1"] <= medians[c]["q3"] and medians[c]["q1"] <= b3["q3"]
        for c in CLASS_NAMES
        if c != "B3"
    )
    return Claim(
        "C4",
        "A1 and A3 have positive median ΔH; A2 and B2 negative; B3's IQR overlaps all",
        "statistical",
        "median ΔH per class with a 95% percentile-bootstrap interval "
        f"({n_boot} resamples); IQR overlap of B3 with each class",
        medians,
        {c: int(d.big.pooled("entropy_change", c).size) for c in CLASS_NAMES},
        pos and neg and overlap,
        parts={"A1, A3 positive": pos, "A2, B2 negative": neg, "B3 overlaps all": overlap},
        # Diagnostic, not the claim: would the signs hold with ΔH = H(B_R) − H(B_H)?
        diagnostic={
            "A1, A3 negative": all(medians[c]["ci95"][1] < 0 for c in ("A1", "A3")),
            "A2, B2 positive": all(medians[c]["ci95"][0] > 0 for c in ("A2", "B2")),
        },
    )


@register_claim("C5")
def claim_c5(d: ClaimInputs) -> Claim:
    """C5: every class has median regret 0."""
    medians = {}
    for c in CLASS_NAMES:
        x = d.big.pooled("regret", c)
        lo, hi = bootstrap_interval(x, median_rows, d.rng, d.config.bootstrap)
        medians[c] = {
            "median": summary_stats(x)["median"],
            "ci95": [lo, hi],
            "fraction_zero": float(np.mean(x == 0)) if x.size else math.nan,
        }
    return Claim(
        "C5",
        "every class has median regret 0",
        "statistical",
        "median regret per class, 95% bootstrap interval, fraction exactly 0",
        medians,
        {c: int(d.big.pooled("regret", c).size) for c in CLASS_NAMES},
        all(v["median"] == 0.0 for v in medians.values()),
    )


def p95_difference_interval(
    x: FloatArray, y: FloatArray, rng: np.random.Generator, n_boot: int
) -> list[float]:
    """95% percentile-bootstrap interval of ``p95(x) − p95(y)`` (independent resamples)."""
    diff = bootstrap_statistics(x, p95_rows, rng, n_boot) - bootstrap_statistics(
        y, p95_rows, rng, n_boot
    )
    lo, hi = np.percentile(diff, [2.5, 97.5])
    return [float(lo), float(hi)]


@register_claim("C6")
def claim_c6(d: ClaimInputs) -> Claim:
    """C6: B3's regret tail (95th percentile) is heavier than A3's and B2's."""
    tail: dict[str, Any] = {}
    for c in ("A3", "B2", "B3"):
        x = d.big.pooled("regret", c)
        st = summary_stats(x)
        tail[c] = {"p95": float(np.percentile(x, 95)), "mean": st["mean"], "max": st["max"]}
    xb3 = d.big.pooled("regret", "B3")
    diffs = {
        f"B3 − {c}": p95_difference_interval(xb3, d.big.pooled("regret", c), d.rng,
                                             d.config.bootstrap)
        for c in ("A3", "B2")
    }  # fmt: skip
    return Claim(
        "C6",
        "B3 regret has a far heavier right tail than A3 and B2",
        "statistical",
        "95th percentile of regret; 95% bootstrap interval of the difference B3 − other",
        {"tails": tail, "difference_ci95": diffs},
        {c: int(d.big.pooled("regret", c).size) for c in ("A3", "B2", "B3")},
        all(v[0] > 0 for v in diffs.values()),
        parts={f"heavier than {c}": diffs[f"B3 − {c}"][0] > 0 for c in ("A3", "B2")},
    )


# --------------------------------------------------------------------------------------------
# C7: the worst case; C8: goal bias


@register_claim("C7")
def claim_c7(d: ClaimInputs) -> Claim:
    """C7: c_H can be strictly the worst of C_R only in B3, for |C_H| ≥ 2.

    The paper's argument (Section 6.2) for B2 needs ``|C_H| > 1``: with ``C_H = {c_H}``, every
    other element of ``C_R`` may be better. So C7 is checked with that proviso, and the
    singleton-``C_H`` cases are counted apart.
    """
    worst = dict.fromkeys(CLASS_NAMES, 0)
    worst_singleton = dict.fromkeys(CLASS_NAMES, 0)
    for run in d.runs:
        for setup, res in zip(run.setups, run.results, strict=True):
            flags = worst_in_robot_set(setup.values, res.robot, res.human_choice)
            single = res.human.sum(axis=1) == 1
            for c in CLASS_NAMES:
                worst[c] += int(np.sum(flags & ~single & res.where(c)))
                worst_singleton[c] += int(np.sum(flags & single & res.where(c)))
    for e in d.exact:
        for c in CLASS_NAMES:
            worst[c] += e.worst_by_class[c]
            worst_singleton[c] += e.worst_singleton_by_class[c]
    return Claim(
        "C7",
        "the human's choice can be the worst element of C_R only in B3 (for |C_H| ≥ 2, the "
        "paper's proviso)",
        "structural",
        "tuples (sampled and exhaustively enumerated) whose c_H is strictly the worst of C_R "
        "(|C_R| ≥ 2), per class, for |C_H| ≥ 2; and apart, for |C_H| = 1",
        {"human set of 2 or more": worst, "human set of 1": worst_singleton},
        sum(len(r) for run in d.runs for r in run.results)
        + sum(sum(e.counts.values()) for e in d.exact),
        worst["B3"] > 0 and all(worst[c] == 0 for c in CLASS_NAMES[:4]),
    )


@register_claim("C8")
def claim_c8(d: ClaimInputs) -> Claim:
    """C8: goal bias gives class B2 with ΔH < 0 and regret > 0."""
    code = str(d.goal.classification.classes()[0])
    dh, rg = float(d.goal.entropy_change[0]), float(d.goal.regret[0])
    return Claim(
        "C8",
        "goal bias gives class B2 with ΔH < 0 and regret > 0",
        "exact",
        "class, ΔH and regret of the goal-bias tuple",
        {"class": code, "entropy_change": dh, "regret": rg},
        1,
        code == "B2" and dh < 0 and rg > 0,
        parts={"class B2": code == "B2", "ΔH < 0": dh < 0, "regret > 0": rg > 0},
        # Diagnostic, not the claim: the same reading of the paper's sign as for C4.
        diagnostic={"class B2, ΔH < 0, regret > 0": code == "B2" and -dh < 0 and rg > 0},
        paper=PAPER["goal_bias"],
        note="the package's fifth world (the default) was selected for this outcome among "
        "generator worlds that meet SPEC §3's requirements, and the outcome is rare among them "
        "(`experiments/goal_bias_worlds.py` counts them; see the documentation's Reproduction "
        "page)",
    )


@register_claim("C9")
def claim_c9(d: ClaimInputs) -> Claim:
    """C9: the theorem's condition holds for every pair non-DETECTABLE both ways (ours)."""
    sampled = [
        symmetric_expected_regret(setup, SymmetricDistribution(list(pairs)), d.config.beta)
        for setup, pairs in zip(d.paper.setups, d.c9_pairs, strict=True)
    ]
    violations = sum(e.condition_violations for e in d.exact)
    # A world whose first n master elements admit no A3 pair has nothing to decide (NaN).
    exact = [e.a3_expected_regret for e in d.exact if not math.isnan(e.a3_expected_regret)]
    return Claim(
        "C9",
        "for an optimal human, every pair whose two orientations are both non-DETECTABLE meets "
        "the theorem's condition, so a symmetric A3 mixture has exactly 0 expected regret",
        "exact",
        "pairs violating the condition (exact mode); E_D[regret] for D uniform on the "
        "swap-closed sampled A3 tuples and on all A3 pairs (exact mode)",
        {"violations": violations, "sampled": sampled, "exact": exact},
        {
            "exact_pairs": sum(e.pairs for e in d.exact),
            "exact_a3_pairs": sum(e.counts["A3"] for e in d.exact),
            "sampled_a3_tuples": sum(len(p) for p in d.c9_pairs),
        },
        violations == 0 and all(v == 0.0 for v in [*sampled, *exact]),
    )


__all__ += ["p95_difference_interval", "swap", "symmetric_expected_regret"]
