"""The worst case (paper §6.2, claim C7): c_H worst in C_R only in B3; θ* lost as β → ∞.

Run: ``python -m csmisspec_theory.proofs.proof_worst_case`` (or ``pytest proofs``). See
``proof_worst_case.md`` for the statements, the assumptions and the proofs.
"""

from __future__ import annotations

import itertools
import sys
from collections import Counter
from collections.abc import Callable, Sequence
from functools import cache

import sympy as sp

try:
    from ._common import (
        Check,
        all_tuples,
        check_equal,
        check_nonnegative,
        check_true,
        classify,
        labelled,
        nonempty_subsets,
        optimal_human_choice,
        report,
        weak_orderings,
    )
except ImportError:  # run as a script: python proofs/proof_worst_case.py
    # _common is top-level only then; mypy checks the package import above
    from _common import (  # type: ignore[no-redef, import-not-found]
        Check,
        all_tuples,
        check_equal,
        check_nonnegative,
        check_true,
        classify,
        labelled,
        nonempty_subsets,
        optimal_human_choice,
        report,
        weak_orderings,
    )

RESULT = "c_H strictly worst in C_R (|C_H| ≥ 2) only in B3; then P(c_H|θ*,C_R) < 1/|C_R| → 0"
METHOD = "finite-model enumeration (n ≤ 4), non-negative-coefficient certificates, exact limits"

ENUM_UNIVERSE = 4
LIMIT_UNIVERSE = 3
SIZES = range(2, 6)
BETA = sp.Symbol("beta", positive=True)

# --------------------------------------------------------------------------------------------
# (a) C7 by enumeration
# --------------------------------------------------------------------------------------------


@cache
def _worst_case_codes() -> dict[str, Counter[str]]:
    """Codes of the non-DETECTABLE tuples in which c_H is worst in C_R, by variant."""
    out: dict[str, Counter[str]] = {
        "strict": Counter(),
        "strict, |C_H| ≥ 2": Counter(),
        "strict, |C_H| = 1": Counter(),
        "weak, not best": Counter(),
        "maximiser of C_R": Counter(),
        "weak B2, by route": Counter(),
    }
    for n in range(1, ENUM_UNIVERSE + 1):
        for v, robot, human in all_tuples(n):
            code = classify(robot, human, v)
            if code == "DETECTABLE":
                continue
            c = optimal_human_choice(robot, human, v)
            others = [v[e] for e in robot if e != c]
            if v[c] >= max(v[e] for e in robot):
                out["maximiser of C_R"][code] += 1
            if others and all(v[c] < x for x in others):
                out["strict"][code] += 1
                out["strict, |C_H| ≥ 2" if len(human) >= 2 else "strict, |C_H| = 1"][code] += 1
            if others and all(v[c] <= x for x in others) and any(v[c] < x for x in others):
                out["weak, not best"][code] += 1
                if code == "B2":
                    tie = any(v[e] == v[c] for e in human if e != c)
                    route = "|C_H| = 1" if len(human) == 1 else "tie in C_H" if tie else "neither"
                    out["weak B2, by route"][route] += 1
    return out


def check_c7_strict() -> Check:
    """Strictly worst in C_R (|C_R| ≥ 2) and |C_H| ≥ 2: always B3, and B3 does occur."""
    codes = _worst_case_codes()
    strict2, strict1 = codes["strict, |C_H| ≥ 2"], codes["strict, |C_H| = 1"]
    return check_true(
        "C7: c_H strictly worst in C_R with |C_H| ≥ 2 ⇒ B3 (with |C_H| = 1 also B2)",
        f"enumeration, optimal human, all weak orderings × set pairs, universes 1..{ENUM_UNIVERSE}",
        set(strict2) == {"B3"} and set(strict1) <= {"B2", "B3"},
        f"|C_H| ≥ 2: {dict(strict2)}; |C_H| = 1: {dict(strict1)}",
    )


def check_c7_both_cases() -> Check:
    """Both cases of C7 occur: B3 with |C_H| ≥ 2, and exactly B2 with |C_H| = 1."""
    codes = _worst_case_codes()
    strict2, strict1 = codes["strict, |C_H| ≥ 2"], codes["strict, |C_H| = 1"]
    return check_true(
        "C7, both cases occur: strictly worst c_H gives B3 (|C_H| ≥ 2) and B2 (|C_H| = 1), "
        "and with |C_H| = 1 only B2",
        f"enumeration, universes 1..{ENUM_UNIVERSE}",
        strict2["B3"] > 0 and strict1["B2"] > 0 and set(strict1) == {"B2"},
        f"|C_H| ≥ 2: {dict(strict2)}; |C_H| = 1: {dict(strict1)}",
    )


def check_b2_only_via_ties() -> Check:
    """Weakly worst, not best, B2: only with |C_H| = 1 or a tie of c_H inside C_H (both occur)."""
    routes = _worst_case_codes()["weak B2, by route"]
    return check_true(
        "B2 (c_H weakly worst, not best in C_R) only via a tie inside C_H or |C_H| = 1, "
        "and both routes occur",
        f"enumeration, universes 1..{ENUM_UNIVERSE}",
        routes["neither"] == 0 and routes["tie in C_H"] > 0 and routes["|C_H| = 1"] > 0,
        f"B2 tuples by route: {dict(routes)}",
    )


def check_c7_weak() -> Check:
    """Weakly worst but not best in C_R: B2 or B3 only (B2 through ties inside C_H or |C_H| = 1)."""
    codes = _worst_case_codes()
    weak, best = codes["weak, not best"], codes["maximiser of C_R"]
    return check_true(
        "c_H minimises but does not maximise C_R ⇒ B2 or B3; in A1/A2/A3/EXACT it maximises C_R",
        f"enumeration, universes 1..{ENUM_UNIVERSE}",
        set(weak) <= {"B2", "B3"} and set(best) == {"A1", "A2", "A3", "EXACT"},
        f"weakly worst, not best: {dict(weak)}; c_H maximises C_R: {dict(best)}",
    )


# --------------------------------------------------------------------------------------------
# (b) Finite-β inequalities (symbolic certificates)
# --------------------------------------------------------------------------------------------


def check_at_most_uniform() -> Check:
    """Strictly worst: P(c_H | θ*, C_R) < 1/|C_R| (u_H = 1 by shift invariance, u_j = 1 + s_j)."""
    ok, details = True, []
    for n in SIZES:
        s = sp.symbols(f"s1:{n}", positive=True)
        prob = 1 / (1 + sp.Add(*[1 + x for x in s]))
        res = check_nonnegative("bound", sp.Rational(1, n) - prob, s, strict=True)
        ok = ok and res.passed
        details.append(f"n={n}: {res.passed}")
    return check_true(
        "c_H strictly worst in C_R ⇒ P(c_H | θ*, C_R) < 1/|C_R| for every β > 0",
        "strict non-negative-coefficient certificate of 1/n − P, n = |C_R| = 2..5",
        ok,
        "; ".join(details),
    )


def check_exponential_bound() -> Check:
    """P(c_H | θ*, C_R) ≤ 1/(1 + (n−1) e^{βδ}), δ the smallest gap, and the bound → 0."""
    ok, details = True, []
    delta = sp.Symbol("delta", positive=True)
    t = sp.Symbol("T", positive=True)  # T = exp(β δ)
    for n in SIZES:
        s = sp.symbols(f"s1:{n}", positive=True)  # u_j / u_H = T + s_j ≥ T
        prob = 1 / (1 + sp.Add(*[t + x for x in s]))
        bound = 1 / (1 + (n - 1) * t)
        res = check_nonnegative("bound", bound - prob, [t, *s])
        lim = sp.limit(1 / (1 + (n - 1) * sp.exp(BETA * delta)), BETA, sp.oo)
        ok = ok and res.passed and lim == 0
        details.append(f"n={n}: bound {res.passed}, limit {lim}")
    return check_true(
        "P(c_H | θ*, C_R) ≤ 1/(1 + (|C_R|−1) e^{βδ}) → 0 as β → ∞ (δ = smallest gap > 0)",
        "non-negative-coefficient certificate (T = e^{βδ}) + sympy limit, |C_R| = 2..5",
        ok,
        "; ".join(details),
    )


def check_decreasing_in_beta() -> Check:
    """Strictly worst: dP(c_H | θ*, C_R)/dβ < 0 for every β > 0."""
    ok, details = True, []
    for n in SIZES:
        d = sp.symbols(f"d1:{n}", positive=True)  # gaps r_j − r_H > 0
        x = sp.symbols(f"x1:{n}", positive=True)  # x_j = exp(β d_j)
        prob = 1 / (1 + sp.Add(*[sp.exp(BETA * g) for g in d]))
        deriv = sp.diff(prob, BETA).xreplace(
            {sp.exp(BETA * g): xi for g, xi in zip(d, x, strict=True)}
        )
        res = check_nonnegative("decreasing", -deriv, [*d, *x], strict=True)
        ok = ok and res.passed and not deriv.has(BETA)
        details.append(f"n={n}: {res.passed}")
    return check_true(
        "c_H strictly worst in C_R ⇒ P(c_H | θ*, C_R) strictly decreases in β",
        "sympy diff, exp(βd_j) ↦ x_j, strict non-negative-coefficient certificate of −dP/dβ",
        ok,
        "; ".join(details),
    )


def check_correct_set_at_least_uniform() -> Check:
    """Optimal human: P(c_H | θ*, C_H) ≥ 1/|C_H| (u_H = 1, u_j = 1/(1 + q_j) ≤ 1)."""
    ok, details = True, []
    for m in SIZES:
        q = sp.symbols(f"q1:{m}", positive=True)
        prob = 1 / (1 + sp.Add(*[1 / (1 + x) for x in q]))
        res = check_nonnegative("bound", prob - sp.Rational(1, m), q)
        ok = ok and res.passed
        details.append(f"m={m}: {res.passed}")
    return check_true(
        "c_H maximises θ* over C_H ⇒ P(c_H | θ*, C_H) ≥ 1/|C_H| (ties: equality)",
        "non-negative-coefficient certificate of P − 1/m, m = |C_H| = 2..5 (q_j = 0 by continuity)",
        ok,
        "; ".join(details),
    )


# --------------------------------------------------------------------------------------------
# (c) β → ∞: the misspecified belief drops θ*, the correct one keeps it
# --------------------------------------------------------------------------------------------

# θ_0 = θ*, θ_1, θ_2; uniform prior. Choices h (= c_H), x, y, z; C_R = (h, x, y), C_H = (h, z).
EXAMPLE_REWARDS: tuple[dict[str, int], ...] = (
    {"h": 0, "x": 1, "y": 2, "z": -1},  # θ*: h is strictly worst in C_R, best in C_H
    {"h": 2, "x": 0, "y": 1, "z": 0},  # θ_1: h best in both
    {"h": 1, "x": 1, "y": 0, "z": 2},  # θ_2: h tied best in C_R, not best in C_H
)
EXAMPLE_ROBOT = ("h", "x", "y")
EXAMPLE_HUMAN = ("h", "z")


def _posterior_t(choice: str, choice_set: Sequence[str], t: sp.Symbol) -> list[sp.Expr]:
    """Eq. 2 with uniform prior and exp(β r) = t^r (t = e^β → ∞ as β → ∞)."""
    lik = [t ** rew[choice] / sp.Add(*[t ** rew[e] for e in choice_set]) for rew in EXAMPLE_REWARDS]
    total = sp.Add(*lik)
    return [sp.cancel(x / total) for x in lik]


def check_example_limits() -> Check:
    """B3 example: B_R(θ*) → 0 and B_R(θ_1) → 2/3 while B_H(θ*) → 1/2, exact limits."""
    t = sp.Symbol("t", positive=True)
    v = EXAMPLE_REWARDS[0]
    code = classify(EXAMPLE_ROBOT, EXAMPLE_HUMAN, v)
    c_h = optimal_human_choice(EXAMPLE_ROBOT, EXAMPLE_HUMAN, v)
    b_r = [sp.limit(x, t, sp.oo) for x in _posterior_t(c_h, EXAMPLE_ROBOT, t)]
    b_h = [sp.limit(x, t, sp.oo) for x in _posterior_t(c_h, EXAMPLE_HUMAN, t)]
    expected_r = [0, sp.Rational(2, 3), sp.Rational(1, 3)]
    expected_h = [sp.Rational(1, 2), sp.Rational(1, 2), 0]
    at_one = _posterior_t(c_h, EXAMPLE_ROBOT, t)[0].subs(t, sp.E)  # β = 1
    normalised = check_equal("sums to 1", sp.Add(*_posterior_t(c_h, EXAMPLE_ROBOT, t)), 1)
    return check_true(
        "β → ∞ in a B3 example: B(θ* | c_H, C_R) → 0 while B(θ* | c_H, C_H) → 1/2",
        "exact rational functions of t = e^β, sympy limit t → ∞",
        code == "B3"
        and c_h == "h"
        and b_r == expected_r
        and b_h == expected_h
        and normalised.passed,
        f"code {code}; B_R → {b_r}, B_H → {b_h}; at β = 1, B_R(θ*) = {at_one}",
    )


def _argmax_likelihood(v: Sequence[int], choice: int, choice_set: Sequence[int]) -> sp.Rational:
    """β = ∞ (SPEC §2.3): 1/m on the m maximisers of v in the set, else 0."""
    top = max(v[e] for e in choice_set)
    maximisers = [e for e in choice_set if v[e] == top]
    return sp.Rational(1, len(maximisers)) if choice in maximisers else sp.Integer(0)


def check_infinite_beta_enumeration() -> Check:
    """β = ∞, K = 2 (θ*, θ'): c_H not a maximiser of θ* in C_R ⇒ B_R(θ*) = 0 (or impossible)."""
    prior = (sp.Rational(1, 2), sp.Rational(1, 2))
    stats: Counter[str] = Counter()
    bad: list[tuple[object, ...]] = []
    for n in range(1, LIMIT_UNIVERSE + 1):
        orders = weak_orderings(n)
        subsets = nonempty_subsets(n)
        for v_star, v_other in itertools.product(orders, repeat=2):
            for robot, human in itertools.product(subsets, repeat=2):
                code = classify(robot, human, v_star)
                if code == "DETECTABLE":
                    continue
                c = optimal_human_choice(robot, human, v_star)
                lik_r = [_argmax_likelihood(w, c, robot) for w in (v_star, v_other)]
                lik_h = [_argmax_likelihood(w, c, human) for w in (v_star, v_other)]
                z_r = sum(p * x for p, x in zip(prior, lik_r, strict=True))
                z_h = sum(p * x for p, x in zip(prior, lik_h, strict=True))
                b_h_star = prior[0] * lik_h[0] / z_h  # z_h > 0: c maximises θ* over C_H
                if b_h_star <= 0:
                    bad.append(("B_H(θ*) = 0", v_star, v_other, robot, human))
                worst = v_star[c] < min((v_star[e] for e in robot if e != c), default=v_star[c])
                not_max = v_star[c] < max(v_star[e] for e in robot)
                if worst and not not_max:
                    bad.append(("worst but maximiser", v_star, robot))
                if not_max:
                    stats[f"{code}: θ* not maximised"] += 1
                    if z_r == 0:
                        stats["observation impossible"] += 1
                    elif prior[0] * lik_r[0] / z_r != 0:
                        bad.append(("B_R(θ*) > 0", v_star, v_other, robot, human))
                elif code.startswith("B"):
                    bad.append(("B class with c_H maximising C_R", v_star, robot, human))
    return check_true(
        "β = ∞: in every B tuple (in particular c_H strictly worst) B_R(θ*) = 0, B_H(θ*) > 0",
        f"exact enumeration, argmax likelihood, K = 2, weak-ordering pairs, n ≤ {LIMIT_UNIVERSE}",
        not bad and bool(stats),
        f"{dict(sorted(stats.items()))}; violations: {bad[:3]}",
    )


EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (
        check_c7_strict,
        "checked exhaustively within universes of n ≤ 4 elements (all weak orderings × set pairs)",
    ),
    (
        check_c7_both_cases,
        "checked exhaustively within universes of n ≤ 4 elements (all weak orderings × set pairs)",
    ),
    (
        check_c7_weak,
        "checked exhaustively within universes of n ≤ 4 elements (all weak orderings × set pairs)",
    ),
    (
        check_b2_only_via_ties,
        "checked exhaustively within universes of n ≤ 4 elements (all weak orderings × set pairs)",
    ),
    (check_at_most_uniform, "checked exhaustively within |C_R| = 2..5 (symbolic β-certificates)"),
    (check_exponential_bound, "checked exhaustively within |C_R| = 2..5 (symbolic β-certificates)"),
    (
        check_decreasing_in_beta,
        "checked exhaustively within |C_R| = 2..5 (symbolic β-certificates)",
    ),
    (
        check_correct_set_at_least_uniform,
        "checked exhaustively within |C_H| = 2..5 (symbolic β-certificates)",
    ),
    (check_example_limits, "instance certificate (one B3 example, β → ∞)"),
    (
        check_infinite_beta_enumeration,
        "checked exhaustively within universes of n ≤ 3 elements, K = 2, β = ∞",
    ),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; a check that raises is reported as failed."""
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def test_c7_strict() -> None:
    check = check_c7_strict()
    assert check.passed, check.detail


def test_c7_both_cases() -> None:
    check = check_c7_both_cases()
    assert check.passed, check.detail


def test_b2_only_via_ties() -> None:
    check = check_b2_only_via_ties()
    assert check.passed, check.detail


def test_c7_weak() -> None:
    check = check_c7_weak()
    assert check.passed, check.detail


def test_at_most_uniform() -> None:
    check = check_at_most_uniform()
    assert check.passed, check.detail


def test_exponential_bound() -> None:
    check = check_exponential_bound()
    assert check.passed, check.detail


def test_decreasing_in_beta() -> None:
    check = check_decreasing_in_beta()
    assert check.passed, check.detail


def test_correct_set_at_least_uniform() -> None:
    check = check_correct_set_at_least_uniform()
    assert check.passed, check.detail


def test_example_limits() -> None:
    check = check_example_limits()
    assert check.passed, check.detail


def test_infinite_beta_enumeration() -> None:
    check = check_infinite_beta_enumeration()
    assert check.passed, check.detail


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
