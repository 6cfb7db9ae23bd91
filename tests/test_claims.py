"""Each claim's verdict on constructed data where it must hold and where it must fail (issue 10).

The claims are decided from a run's arrays; here the arrays are built by hand (synthetic batches
over a toy master set of four options), so every verdict is checked against data whose answer
is known. The statistics behind the tables (sample std, quartiles, bootstrap intervals) are
checked against independent computations with the standard library.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
from collections.abc import Sequence

import numpy as np
import pytest

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.masks import MaskClassification
from csmisspec_theory.core.measures import ChoicePlanner
from csmisspec_theory.core.pipeline import ChoiceProblem
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.statistics import (
    bootstrap_interval,
    median_rows,
    summary_stats,
)
from csmisspec_theory.reproduction.claims import CLAIMS, ClaimInputs, decide_claims
from csmisspec_theory.reproduction.config import ReproductionConfig
from csmisspec_theory.reproduction.exact import ExactSummary
from csmisspec_theory.reproduction.runs import RandomizedRun
from csmisspec_theory.reproduction.setup import WorldSetup

M = MisspecificationClass
FEATURES = np.array([[0.0], [1.0], [2.0], [3.0]])  # true values 0, 1, 2, 3 under θ* = 1
PRIOR = Prior([[1.0], [-1.0], [0.5]])
A1_PAIR = ((1, 3), (0, 1, 3))  # C_R ⊊ C_H, the best option 3 in both
A3_PAIRS = [((1, 3), (2, 3)), ((2, 3), (1, 3))]  # intersecting, best in both: a swap-closed pair


def _setup() -> WorldSetup:
    problem = ChoiceProblem.linear(FEATURES, PRIOR, [1.0], ChoicePlanner(FEATURES))
    return WorldSetup("toy", None, list(range(4)), problem)  # type: ignore[arg-type]


def _batch(
    codes: Sequence[M],
    dh: Sequence[float],
    reg: Sequence[float],
    robot: Sequence[Sequence[int]] | None = None,
    human: Sequence[Sequence[int]] | None = None,
    choice: Sequence[int] | None = None,
) -> EvaluationBatch:
    """A synthetic evaluation: the given classes and measures; sets default to ({0, 1}, {0})."""
    p = len(codes)
    r = np.zeros((p, 4), dtype=bool)
    h = np.zeros((p, 4), dtype=bool)
    for i in range(p):
        r[i, list(robot[i]) if robot else [0, 1]] = True
        h[i, list(human[i]) if human else [0]] = True
    c = np.array(choice if choice else [0] * p, dtype=np.intp)
    cls = MaskClassification(
        code=np.array([m.int_code for m in codes], dtype=np.int8),
        human_choice=c,
        relation=np.zeros(p, dtype=np.int8),
        optimum=np.zeros(p, dtype=np.int8),
        best=c,
        v_star=np.zeros(p),
    )
    z = np.zeros(p)
    zz = np.zeros((p, 1))
    return EvaluationBatch(
        cls, r, h, z, z, np.asarray(dh, float), zz, zz, z, z, np.asarray(reg, float),
        [], c, c, np.zeros((0, 3)), np.zeros((0, 3)), PRIOR.thetas,
    )  # fmt: skip


def _run(per_class: dict[M, tuple[list[float], list[float]]]) -> RandomizedRun:
    codes = [m for m, (dh, _) in per_class.items() for _ in dh]
    dh = [x for d, _ in per_class.values() for x in d]
    reg = [x for _, r in per_class.values() for x in r]
    res = _batch(codes, dh, reg)
    pairs = {m: [] for m in per_class} | {M.A1: [A1_PAIR]}
    return RandomizedRun([_setup()], [pairs], [res], [codes])


def _exact(**changes: object) -> ExactSummary:
    names = ["A1", "A2", "A3", "B2", "B3", "EXACT"]
    base = ExactSummary(
        world="toy", n=4, pairs=225, counts=dict.fromkeys(names, 1),
        mean_entropy_change=dict.fromkeys(names, 0.0), mean_regret=dict.fromkeys(names, 0.0),
        a1a2_expected_regret=0.0, a1a2_expected_entropy_change=0.0, a3_expected_regret=0.0,
        a3_expected_entropy_change=0.0, max_abs_antisymmetry=0.0, condition_violations=0,
        worst_by_class=dict.fromkeys(names, 0), worst_singleton_by_class=dict.fromkeys(names, 0),
        seconds=0.0,
    )  # fmt: skip
    return dataclasses.replace(base, **changes)  # type: ignore[arg-type]


def _holding() -> dict[M, tuple[list[float], list[float]]]:
    """Data on which C1, C2, C4, C5 and C6 hold."""
    rng = np.random.default_rng(5)
    a1 = list(rng.uniform(0.5, 1.0, 40))
    a1_regret = [0.0] * 30 + list(rng.uniform(-0.5, 0.5, 10))
    return {
        M.A1: (a1, a1_regret),
        M.A2: ([-x for x in a1], [-x for x in a1_regret]),
        M.A3: (list(rng.uniform(0.5, 1.0, 40)), [0.0] * 36 + [0.2] * 4),
        M.B2: (list(rng.uniform(-1.0, -0.5, 40)), [0.0] * 36 + [0.3] * 4),
        M.B3: (list(np.linspace(-1.5, 1.5, 40)), [0.0] * 30 + [20.0] * 10),
    }


def _inputs(
    data: dict[M, tuple[list[float], list[float]]],
    *,
    exact: Sequence[ExactSummary] = (),
    goal: EvaluationBatch | None = None,
) -> ClaimInputs:
    goal = goal if goal is not None else _batch([M.B2], [-0.2], [0.5], [[0, 1]], [[0]])
    config = ReproductionConfig(bootstrap=400, samples=0)
    return ClaimInputs(
        config, _run(data), None, goal, list(exact), [A3_PAIRS], np.random.default_rng(0)
    )


def _verdicts(inputs: ClaimInputs) -> dict[str, bool | None]:
    return {c.id: c.holds for c in decide_claims(inputs)}


def test_the_registry_holds_the_nine_claims_in_order() -> None:
    assert list(CLAIMS) == [f"C{i}" for i in range(1, 10)]


def test_every_claim_holds_on_data_built_to_make_it_hold() -> None:
    verdicts = _verdicts(_inputs(_holding(), exact=[_exact(worst_by_class={
        "A1": 0, "A2": 0, "A3": 0, "B2": 0, "B3": 3, "EXACT": 0})]))  # fmt: skip
    assert verdicts == dict.fromkeys(CLAIMS, True)


def test_c1_and_c2_fail_when_one_a2_value_is_not_the_mirror() -> None:
    data = _holding()
    dh, reg = data[M.A2]
    data[M.A2] = ([*dh[:-1], dh[-1] + 1e-12], [*reg[:-1], reg[-1] + 1e-3])
    verdicts = _verdicts(_inputs(data))
    assert verdicts["C1"] is False
    assert verdicts["C2"] is False


def test_c1_is_undecided_for_independent_a2() -> None:
    inputs = dataclasses.replace(
        _inputs(_holding()), config=ReproductionConfig(a2_mode="independent", bootstrap=400)
    )
    assert _verdicts(inputs)["C1"] is None


def test_c3_and_c9_fail_on_a_nonzero_exact_expectation_or_a_violation() -> None:
    assert _verdicts(_inputs(_holding(), exact=[_exact(a1a2_expected_regret=1e-17)]))["C3"] is False
    assert _verdicts(_inputs(_holding(), exact=[_exact(a3_expected_regret=-0.25)]))["C9"] is False
    assert _verdicts(_inputs(_holding(), exact=[_exact(condition_violations=1)]))["C9"] is False


def test_c3_and_c9_decide_on_real_symmetric_mixtures() -> None:
    """With real tuples of the toy domain, the sampled symmetric expectations are exactly 0."""
    _setup()
    inputs = _inputs(_holding())
    claims = {c.id: c for c in decide_claims(inputs)}
    assert claims["C3"].value["sampled"] == [0.0]
    assert claims["C9"].value["sampled"] == [0.0]


def test_c4_tests_the_lower_confidence_bound_of_a_positive_median() -> None:
    """A1's median ΔH is positive but its 95% interval reaches below 0: "positive" must fail.

    (A verdict that read the upper bound would pass this data.)
    """
    data = _holding()
    data[M.A1] = ([-1.0] * 18 + [0.05] * 5 + [1.0] * 18, [*data[M.A1][1][:41], 0.0])
    data[M.A2] = ([-x for x in data[M.A1][0]], [-x for x in data[M.A1][1]])
    claim = next(c for c in decide_claims(_inputs(data)) if c.id == "C4")
    lo, hi = claim.value["A1"]["ci95"]
    assert claim.value["A1"]["median"] > 0
    assert lo < 0 < hi
    assert claim.parts is not None
    assert claim.parts["A1, A3 positive"] is False
    assert claim.holds is False


def test_c4_fails_when_b3_does_not_overlap_a_class() -> None:
    data = _holding()
    data[M.B3] = (list(np.linspace(5.0, 6.0, 40)), data[M.B3][1])
    claim = next(c for c in decide_claims(_inputs(data)) if c.id == "C4")
    assert claim.parts is not None
    assert claim.parts["B3 overlaps all"] is False
    assert claim.holds is False


def test_c5_fails_when_a_median_regret_is_not_zero() -> None:
    data = _holding()
    data[M.B2] = (data[M.B2][0], [0.4] * 40)
    assert _verdicts(_inputs(data))["C5"] is False


def test_c6_fails_when_b3s_tail_is_no_heavier() -> None:
    data = _holding()
    data[M.B3] = (data[M.B3][0], data[M.B2][1])
    assert _verdicts(_inputs(data))["C6"] is False


def _c7(*tuples: tuple[M, list[int]]) -> bool | None:
    """C7 with extra tuples whose c_H (option 0, value 0) is the worst of C_R = {0, 1, 2}."""
    codes = [code for code, _ in tuples]
    extra = _batch(codes, [0.0] * len(codes), [0.0] * len(codes), [[0, 1, 2]] * len(codes),
                   [human for _, human in tuples], [0] * len(codes))  # fmt: skip
    inputs = _inputs(_holding())
    run = inputs.paper  # a second world holding the extra tuples
    run = dataclasses.replace(
        run,
        setups=[*run.setups, _setup()],
        pairs=[*run.pairs, {M.A1: [A1_PAIR]}],
        results=[*run.results, extra],
        labels=[*run.labels, codes],
    )
    inputs = dataclasses.replace(inputs, paper=run, c9_pairs=[A3_PAIRS, A3_PAIRS])
    return next(c for c in decide_claims(inputs) if c.id == "C7").holds


def test_c7_holds_when_only_b3_has_the_worst_choice() -> None:
    assert _c7((M.B3, [0, 3])) is True


def test_c7_needs_a_b3_case() -> None:
    assert _c7() is False


@pytest.mark.parametrize(
    "extra",
    [
        # A1 and A2 come together (the mirror claims pair them); the other has |C_H| = 1
        [(M.A1, [0, 1]), (M.A2, [0])],
        [(M.A1, [0]), (M.A2, [0, 1])],
        [(M.A3, [0, 1])],
        [(M.B2, [0, 1])],
    ],
    ids=["A1", "A2", "A3", "B2"],
)
def test_c7_fails_when_another_class_with_two_human_options_has_the_worst_choice(
    extra: list[tuple[M, list[int]]],
) -> None:
    assert _c7((M.B3, [0, 3]), *extra) is False


def test_c7_counts_a_singleton_human_set_in_b2_apart_the_papers_proviso() -> None:
    assert _c7((M.B3, [0, 3]), (M.B2, [0])) is True


def test_c8_needs_class_b2_negative_entropy_change_and_positive_regret() -> None:
    ok = _batch([M.B2], [-0.2], [0.5])
    assert _verdicts(_inputs(_holding(), goal=ok))["C8"] is True
    for bad in (_batch([M.B3], [-0.2], [0.5]), _batch([M.B2], [0.2], [0.5]),
                _batch([M.B2], [-0.2], [0.0])):  # fmt: skip
        assert _verdicts(_inputs(_holding(), goal=bad))["C8"] is False


def test_why_names_the_failing_parts() -> None:
    data = _holding()
    data[M.B3] = (list(np.linspace(5.0, 6.0, 40)), data[M.B3][1])
    claim = next(c for c in decide_claims(_inputs(data)) if c.id == "C4")
    assert claim.why == "fails: B3 overlaps all"


# --------------------------------------------------------------------------------------------
# statistics, against the standard library


@pytest.mark.parametrize("n", [2, 3, 7, 24, 101])
def test_summary_stats_match_the_standard_library(n: int) -> None:
    x = np.random.default_rng(n).normal(size=n)
    st = summary_stats(x)
    values = x.tolist()
    assert st["n"] == n
    assert st["mean"] == pytest.approx(statistics.fmean(values), abs=1e-12)
    assert st["std"] == pytest.approx(statistics.stdev(values), abs=1e-12)  # sample: ddof 1
    assert st["median"] == pytest.approx(statistics.median(values), abs=1e-12)
    q1, _, q3 = statistics.quantiles(values, n=4, method="inclusive")
    assert (st["q1"], st["q3"]) == (pytest.approx(q1, abs=1e-12), pytest.approx(q3, abs=1e-12))
    assert (st["min"], st["max"]) == (min(values), max(values))


def test_summary_stats_of_nothing_and_of_one_value() -> None:
    assert all(math.isnan(v) for v in summary_stats(np.zeros(0)).values())
    one = summary_stats(np.array([2.5]))
    assert one["mean"] == one["median"] == one["q1"] == one["q3"] == 2.5
    assert math.isnan(one["std"])


def _inclusive_percentile(values: list[float], p: float) -> float:
    """Linear interpolation between order statistics at rank p/100·(n − 1) (by hand)."""
    s = sorted(values)
    rank = p / 100 * (len(s) - 1)
    lo = math.floor(rank)
    hi = min(lo + 1, len(s) - 1)
    return s[lo] + (s[hi] - s[lo]) * (rank - lo)


def test_bootstrap_interval_is_the_2_5_to_97_5_percentile_of_resampled_medians() -> None:
    x = np.random.default_rng(3).exponential(size=31)
    got = bootstrap_interval(x, median_rows, np.random.default_rng(11), 500)
    rng = np.random.default_rng(11)
    draws = rng.integers(0, x.size, size=(500, x.size))  # the same resamples, then by hand
    medians = [statistics.median(x[row].tolist()) for row in draws]
    want = (_inclusive_percentile(medians, 2.5), _inclusive_percentile(medians, 97.5))
    assert got == (pytest.approx(want[0], abs=1e-12), pytest.approx(want[1], abs=1e-12))
    narrow = (_inclusive_percentile(medians, 5), _inclusive_percentile(medians, 95))
    assert got != narrow
