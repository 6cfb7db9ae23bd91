"""Identities and limits of the Boltzmann (RRiC) likelihood, Eq. 1-2 of the paper.

Run: ``python -m csmisspec_theory.proofs.proof_boltzmann`` (or ``pytest proofs``). See
``proof_boltzmann.md`` for the statements, the assumptions and the proofs.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import sympy as sp

try:
    from ._common import Check, check_equal, check_nonnegative, check_true, labelled, report
except ImportError:  # run as a script: python proofs/proof_boltzmann.py
    # _common is top-level only then; mypy checks the package import above
    from _common import (  # type: ignore[no-redef, import-not-found]
        Check,
        check_equal,
        check_nonnegative,
        check_true,
        labelled,
        report,
    )

RESULT = (
    "Boltzmann likelihood: shift invariance, log-odds β(r₁−r₂), β→0 uniform, β→∞ argmax, copies"
)
METHOD = "sympy expand/cancel/expand_log to exactly 0, sympy limits, non-negative-coefficient proof"

BETA = sp.Symbol("beta", positive=True)
SIZES = range(2, 6)


def rewards(m: int) -> tuple[sp.Symbol, ...]:
    """Real reward symbols ``r_1..r_m``."""
    symbols: tuple[sp.Symbol, ...] = sp.symbols(f"r1:{m + 1}", real=True)
    return symbols


def boltzmann(values: Sequence[sp.Expr], i: int, beta: sp.Expr = BETA) -> sp.Expr:
    """Eq. 1: ``P(c_i | C) = exp(β r_i) / Σ_j exp(β r_j)``."""
    return sp.exp(beta * values[i]) / sp.Add(*[sp.exp(beta * v) for v in values])


def check_shift_invariance() -> Check:
    """Adding a constant k to every reward leaves every P(c_i | C) unchanged (m = 2..5)."""
    k = sp.Symbol("k", real=True)
    residuals = []
    for m in SIZES:
        r = rewards(m)
        shifted = [v + k for v in r]
        for i in range(m):
            diff = sp.expand(boltzmann(shifted, i), power_exp=True) - boltzmann(r, i)
            residuals.append(sp.cancel(diff))
    return check_true(
        "P(c | θ, C) is invariant under r ↦ r + k for every reward (m = 2..5)",
        "sympy expand(power_exp) + cancel to exactly 0",
        all(res == 0 for res in residuals),
        f"{len(residuals)} residuals, all zero: {all(res == 0 for res in residuals)}",
    )


def check_posterior_shift_invariance() -> Check:
    """Eq. 2 is invariant when each θ_k's rewards over C are shifted by their own constant a_k."""
    K, m = 3, 3
    r = [[sp.Symbol(f"r_{k}_{j}", real=True) for j in range(m)] for k in range(K)]
    a = sp.symbols(f"a1:{K + 1}", real=True)
    p = sp.symbols(f"p1:{K + 1}", positive=True)

    def post(values: list[list[sp.Expr]]) -> list[sp.Expr]:
        un = [sp.expand(boltzmann(values[k], 0), power_exp=True) * p[k] for k in range(K)]
        return [u / sp.Add(*un) for u in un]

    shifted = [[v + a[k] for v in r[k]] for k in range(K)]
    residuals = [sp.cancel(s - o) for s, o in zip(post(shifted), post(r), strict=True)]
    return check_true(
        "B(θ_k | c, C) is invariant under per-θ shifts r_k ↦ r_k + a_k (K = 3, |C| = 3)",
        "sympy expand(power_exp) + cancel to exactly 0",
        all(res == 0 for res in residuals),
        f"residuals: {residuals}",
    )


def check_log_odds() -> Check:
    """The log-odds ln P(c_i)/P(c_j) = β(r_i − r_j) in every set (m = 2..5), hence IIA."""
    residuals = []
    for m in SIZES:
        r = rewards(m)
        ratio = sp.powsimp(sp.cancel(boltzmann(r, 0) / boltzmann(r, 1)))
        log_odds = sp.expand_log(sp.log(ratio))
        residuals.append(sp.expand(log_odds - BETA * (r[0] - r[1])))
    return check_true(
        "ln P(c₁|C)/P(c₂|C) = β(r₁ − r₂), whatever else C contains (m = 2..5)",
        "sympy cancel + powsimp + expand_log, residual expanded to exactly 0",
        all(res == 0 for res in residuals),
        f"residuals for m = 2..5: {residuals}",
    )


def check_two_choice_logistic() -> Check:
    """For two choices, P(c₁) = 1 / (1 + exp(−β(r₁ − r₂))), the logistic of the scaled gap."""
    r1, r2 = rewards(2)
    logistic = 1 / (1 + sp.exp(-BETA * (r1 - r2)))
    return check_equal(
        "two choices: P(c₁|C) = σ(β(r₁ − r₂))",
        sp.expand(boltzmann([r1, r2], 0), power_exp=True),
        sp.expand(logistic, power_exp=True),
        sp.cancel,
        method="sympy expand(power_exp) + cancel",
    )


def check_beta_zero_limit() -> Check:
    """β → 0: P(c_i | C) → 1/|C| for symbolic rewards (m = 2..4)."""
    bad = []
    for m in range(2, 5):
        r = rewards(m)
        for i in range(m):
            lim = sp.limit(boltzmann(r, i), BETA, 0, "+")
            if lim != sp.Rational(1, m):
                bad.append((m, i, lim))
    return check_true(
        "β → 0⁺: P(c | θ, C) → 1/|C| (uniform), symbolic rewards, |C| = 2..4",
        "sympy limit",
        not bad,
        f"limits differing from 1/|C|: {bad}",
    )


ARGMAX_CASES: tuple[tuple[int, ...], ...] = ((1, 0), (2, 2, 1, 0), (3, -1, 3, 3), (0, 0, 0), (5, 1))


def check_beta_infinity_limit() -> Check:
    """β → ∞: P(c_i | C) → 1/m on the m maximisers and 0 elsewhere."""
    bad: list[tuple[object, ...]] = []
    for case in ARGMAX_CASES:
        values = [sp.Integer(v) for v in case]
        top = max(case)
        m = case.count(top)
        for i, v in enumerate(case):
            expected = sp.Rational(1, m) if v == top else sp.Integer(0)
            lim = sp.limit(boltzmann(values, i), BETA, sp.oo)
            if lim != expected:
                bad.append((case, i, lim))
    # Symbolic gaps: rewards r, r, r − d, r − d − e with d, e positive. The likelihood is first
    # rewritten (exactly, checked) as 1 / Σ_j exp(β (r_j − r_i)) with every exponent's sign
    # known; sympy's limit of the raw quotient with independent gaps is unreliable (see the .md).
    r = sp.Symbol("r", real=True)
    d, e = sp.symbols("d e", positive=True)
    values = [r, r, r - d, r - d - e]
    expected = [sp.Rational(1, 2), sp.Rational(1, 2), 0, 0]
    for i in range(4):
        normalised = 1 / sp.Add(*[sp.exp(sp.expand(BETA * (v - values[i]))) for v in values])
        raw = sp.expand(boltzmann(values, i), power_exp=True)
        same = sp.cancel(raw - sp.expand(normalised, power_exp=True)) == 0
        lim = sp.limit(normalised, BETA, sp.oo)
        if not same or lim != expected[i]:
            bad.append(("symbolic", i, same, lim))
    return check_true(
        "β → ∞: P(c | θ, C) → 1/m on the m maximisers, 0 elsewhere (ties included)",
        f"sympy limit on {len(ARGMAX_CASES)} exact cases and on symbolic gaps (r, r, r−d, r−d−e)",
        not bad,
        f"limits differing from the argmax indicator: {bad}",
    )


def check_copy_lowers_chosen() -> Check:
    """Adding a copy of an unchosen option c' lowers P(c): exact difference, strictly negative."""
    details, ok = [], True
    for m in SIZES:
        u = sp.symbols(f"u1:{m + 1}", positive=True)  # u_j = exp(β r_j) > 0
        z = sp.Add(*u)
        before = u[0] / z
        after = u[0] / (z + u[1])  # c' = c_2 counted twice (SPEC §2.3: rows count separately)
        diff = after - before
        identity = check_equal("identity", diff, -u[0] * u[1] / (z * (z + u[1])), sp.cancel)
        negative = check_nonnegative("negative", -diff, u, strict=True)
        ok = ok and identity.passed and negative.passed
        details.append(f"m={m}: identity {identity.passed}, < 0 certified {negative.passed}")
    return check_true(
        "a copy of an unchosen option lowers the chosen probability: Δ = −u_c u_c'/(Z(Z+u_c')) < 0",
        "sympy cancel to exactly 0 + strict non-negative-coefficient certificate (m = 2..5)",
        ok,
        "; ".join(details),
    )


def check_copies_monotone() -> Check:
    """With k copies of c', P(c) = u_c / (Z + k u_c') strictly decreases in k (derivative < 0)."""
    u_c, u_o, rest = sp.symbols("u_c u_o rest", positive=True)
    k = sp.Symbol("k", positive=True)  # k = 0 too, by continuity of the rational function
    prob = u_c / (u_c + u_o + rest + k * u_o)
    deriv = sp.diff(prob, k)
    return check_nonnegative(
        "P(c) strictly decreases in the number k of copies of an unchosen option",
        -deriv,
        [u_c, u_o, rest, k],
        strict=True,
        method="sympy diff + strict non-negative-coefficient certificate",
    )


EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (check_shift_invariance, "checked exhaustively within |C| = 2..5 (symbolic rewards, β, shift)"),
    (
        check_posterior_shift_invariance,
        "checked exhaustively within K = 3, |C| = 3 (symbolic rewards, shifts, prior)",
    ),
    (check_log_odds, "checked exhaustively within |C| = 2..5 (symbolic rewards and β)"),
    (check_two_choice_logistic, "checked exhaustively within |C| = 2 (symbolic rewards and β)"),
    (
        check_beta_zero_limit,
        "checked exhaustively within |C| = 2..4 (symbolic rewards, sympy limit)",
    ),
    (
        check_beta_infinity_limit,
        "instance certificate (5 exact reward vectors and one symbolic gap pattern)",
    ),
    (
        check_copy_lowers_chosen,
        "checked exhaustively within |C| = 2..5 (symbolic positive weights)",
    ),
    (
        check_copies_monotone,
        "proved for all sizes (the rest of C is one positive symbol, k a positive real)",
    ),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; a check that raises is reported as failed."""
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def test_shift_invariance() -> None:
    check = check_shift_invariance()
    assert check.passed, check.detail


def test_posterior_shift_invariance() -> None:
    check = check_posterior_shift_invariance()
    assert check.passed, check.detail


def test_log_odds() -> None:
    check = check_log_odds()
    assert check.passed, check.detail


def test_two_choice_logistic() -> None:
    check = check_two_choice_logistic()
    assert check.passed, check.detail


def test_beta_zero_limit() -> None:
    check = check_beta_zero_limit()
    assert check.passed, check.detail


def test_beta_infinity_limit() -> None:
    check = check_beta_infinity_limit()
    assert check.passed, check.detail


def test_copy_lowers_chosen() -> None:
    check = check_copy_lowers_chosen()
    assert check.passed, check.detail


def test_copies_monotone() -> None:
    check = check_copies_monotone()
    assert check.passed, check.detail


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
