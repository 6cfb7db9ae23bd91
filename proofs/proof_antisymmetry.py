"""Anti-symmetry of regret and entropy change under a swap (core of the paper's Theorem 1).

Run: ``python -m csmisspec_theory.proofs.proof_antisymmetry`` (or ``pytest proofs``). See
``proof_antisymmetry.md`` for the statement, the assumptions and the proof.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import sympy as sp

try:
    from ._common import Check, check_equal, check_true, labelled, report
except ImportError:  # run as a script: python proofs/proof_antisymmetry.py
    from _common import Check, check_equal, check_true, labelled, report  # type: ignore[no-redef]

RESULT = "Regret, entropy change and every f(C_x,c) − f(C_y,c) are anti-symmetric under a swap"
METHOD = "symbolic Boltzmann posteriors (sympy), expand to exactly 0; exact witness when c differs"

K = 3  # prior grid points θ_1..θ_K
D = 2  # feature dimension
BETA = sp.Symbol("beta", positive=True)
PRIOR = sp.symbols(f"p1:{K + 1}", positive=True)
THETA = [sp.symbols(f"theta{k}_1:{D + 1}", real=True) for k in range(1, K + 1)]
# The universe of choices: c (shared), x1, x2 (only in C_x), y1 (only in C_y), and a second
# shared element s, which serves as "another choice" in the counter-witness.
CHOICES = ("c", "s", "x1", "x2", "y1")
C_X = ("c", "s", "x1", "x2")
C_Y = ("c", "s", "y1")
REWARD = {(k, e): sp.Symbol(f"r_{k}_{e}", real=True) for k in range(K) for e in CHOICES}
"""Symbolic reward ``r_{θ_k}(e)`` of choice ``e`` under ``θ_k`` (any real numbers)."""

G = sp.Function("g")
"""An arbitrary function of the robot's mean parameters: plan with ``θ̄`` and score with ``θ*``
(the return ``r_θ*(ξ*(θ̄))`` of SPEC §2.5 is one such function, whatever the planner)."""


def likelihood(k: int, choice: str, choice_set: Sequence[str]) -> sp.Expr:
    """Eq. 1: ``P(c | θ_k, C) = exp(β r_k(c)) / Σ_{c' ∈ C} exp(β r_k(c'))``."""
    z = sp.Add(*[sp.exp(BETA * REWARD[k, e]) for e in choice_set])
    return sp.exp(BETA * REWARD[k, choice]) / z


def posterior(choice: str, choice_set: Sequence[str]) -> list[sp.Expr]:
    """Eq. 2: ``B(θ_k | c, C) ∝ P(c | θ_k, C) p_k``, normalised."""
    unnorm = [likelihood(k, choice, choice_set) * PRIOR[k] for k in range(K)]
    total = sp.Add(*unnorm)
    return [u / total for u in unnorm]


def entropy(belief: Sequence[sp.Expr]) -> sp.Expr:
    """``H(B) = −Σ_k B_k ln B_k`` in nats (every ``B_k`` is positive here)."""
    return -sp.Add(*[b * sp.log(b) for b in belief])


def mean_theta(belief: Sequence[sp.Expr]) -> list[sp.Expr]:
    """``θ̄ = Σ_k B_k θ_k``."""
    return [sp.Add(*[belief[k] * THETA[k][i] for k in range(K)]) for i in range(D)]


def robot_return(choice_set: Sequence[str], choice: str) -> sp.Expr:
    """``R(C, c)``: the return of acting on the mean of ``B(· | c, C)`` (paper's proof)."""
    return G(*mean_theta(posterior(choice, choice_set)))


def regret(human: Sequence[str], robot: Sequence[str], choice: str) -> sp.Expr:
    """``Regret(C_H, C_R) = R(C_H, c_H) − R(C_R, c_H)`` (SPEC §2.5)."""
    return robot_return(human, choice) - robot_return(robot, choice)


def entropy_change(human: Sequence[str], robot: Sequence[str], choice: str) -> sp.Expr:
    """``ΔH = H(B_H) − H(B_R)`` (SPEC §2.5)."""
    return entropy(posterior(choice, human)) - entropy(posterior(choice, robot))


def check_regret() -> Check:
    """Regret(C_x, C_y) + Regret(C_y, C_x) = 0 when the human picks c from both sets."""
    total = regret(C_X, C_Y, "c") + regret(C_Y, C_X, "c")
    return check_equal(
        "Regret(C_x,C_y) = −Regret(C_y,C_x) for the same choice c", total, 0, sp.expand
    )


def check_entropy() -> Check:
    """ΔH(C_x, C_y) + ΔH(C_y, C_x) = 0 when the human picks c from both sets."""
    total = entropy_change(C_X, C_Y, "c") + entropy_change(C_Y, C_X, "c")
    return check_equal("ΔH(C_x,C_y) = −ΔH(C_y,C_x) for the same choice c", total, 0, sp.expand)


def check_generic_measure() -> Check:
    """Any m(C_x, C_y) = f(C_x, c) − f(C_y, c) is anti-symmetric (f an undefined function)."""
    f = sp.Function("f")
    cx, cy, c = sp.symbols("C_x C_y c")
    m = sp.Lambda((cx, cy), f(cx, c) - f(cy, c))
    return check_equal(
        "every measure f(C_x,c) − f(C_y,c) is anti-symmetric", m(cx, cy) + m(cy, cx), 0, sp.expand
    )


def witness_values() -> dict[sp.Symbol, sp.Expr]:
    """An exact instance: β = ln 2 (so every exp is a power of 2), integer rewards and θ's."""
    values: dict[sp.Symbol, sp.Expr] = {BETA: sp.log(2)}
    rewards = {"c": (2, 0, 1), "s": (0, 2, 1), "x1": (1, 1, 0), "x2": (0, 0, 2), "y1": (1, 0, 0)}
    for k in range(K):
        values[PRIOR[k]] = sp.Rational(1, K)
        for e in CHOICES:
            values[REWARD[k, e]] = sp.Integer(rewards[e][k])
    thetas = [(1, 0), (0, 1), (-1, 1)]
    for k in range(K):
        for i in range(D):
            values[THETA[k][i]] = sp.Integer(thetas[k][i])
    return values


def check_condition_needed() -> Check:
    """Without the condition (c from C_x, s from C_y) the sum has an exactly non-zero instance."""
    total = regret(C_X, C_Y, "c") + regret(C_Y, C_X, "s")
    symbolic_residual = sp.expand(total)
    # Score with g(θ̄) = θ̄_1: a linear stand-in for "return of the plan"; exact rationals.
    a, b = sp.symbols("a b")
    concrete = total.replace(G, sp.Lambda((a, b), a)).subs(witness_values())
    value = sp.cancel(sp.powsimp(concrete))
    passed = symbolic_residual != 0 and value.is_Rational and value != 0
    return check_true(
        "the condition is needed: different choices break anti-symmetry",
        "exact witness (β = ln 2, integer rewards, g(θ̄) = θ̄_1)",
        bool(passed),
        f"Regret(C_x,C_y; c) + Regret(C_y,C_x; s) = {value} ≠ 0",
    )


EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (
        check_regret,
        "checked exhaustively within K = 3, d = 2, |C_x| = 4, |C_y| = 3 (symbolic, any g)",
    ),
    (
        check_entropy,
        "checked exhaustively within K = 3, |C_x| = 4, |C_y| = 3 (symbolic values)",
    ),
    (
        check_generic_measure,
        "proved for all sizes (sympy: C_x, C_y, c are symbols and f is an undefined function)",
    ),
    (check_condition_needed, "instance certificate (one exact witness, β = ln 2)"),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; a check that raises is reported as failed."""
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def test_regret_antisymmetric() -> None:
    check = check_regret()
    assert check.passed, check.detail


def test_entropy_change_antisymmetric() -> None:
    check = check_entropy()
    assert check.passed, check.detail


def test_generic_measure_antisymmetric() -> None:
    check = check_generic_measure()
    assert check.passed, check.detail


def test_condition_needed() -> None:
    check = check_condition_needed()
    assert check.passed, check.detail


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
