"""Anti-symmetry of regret and entropy change under a swap (core of the paper's Theorem 1).

Run: ``python -m csmisspec_theory.proofs.proof_antisymmetry`` (or ``pytest proofs``). See
``proof_antisymmetry.md`` for the statement, the assumptions and the proof.

The identity is *derived* from the Boltzmann definitions, not observed: each orientation of the
swap (side 1: human's set ``C_x``, robot's ``C_y``; side 2: the swap) is built with its own
symbols (β, prior, rewards, parameter grid) and its sets listed in another order, so that the
swap sum is not structurally zero; the derivation then checks that the likelihood is Eq. 1
(normalised, Boltzmann odds), that the posterior is Eq. 2 (an independently written closed
form), and that once both sides describe the same world the swap sum cancels to exactly ``0``.
A broken model (a constant likelihood, a posterior that ignores the prior, an order-dependent
set) fails one of these steps.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from functools import cache

import sympy as sp
from sympy.core.function import AppliedUndef

try:
    from ._common import Check, check_equal, check_true, labelled, report
except ImportError:  # run as a script: python proofs/proof_antisymmetry.py
    # _common is top-level only then; mypy checks the package import above
    from _common import Check, check_equal, check_true, labelled, report  # type: ignore[no-redef, import-not-found]

RESULT = (
    "Regret and entropy change are anti-symmetric under a swap when the human's choice is shared"
)
METHOD = (
    "Boltzmann posteriors (Eq. 1-2) with distinct symbols per orientation (sympy); "
    "derivation steps cancel to exactly 0; exact witness when c differs"
)

K = 3  # prior grid points θ_1..θ_K
D = 2  # feature dimension
SIDES = (1, 2)
"""Side 1 is the tuple ``⟨C_R = C_y, C_H = C_x⟩``, side 2 its swap; each has its own symbols."""
# The universe of choices: c (shared), x1, x2 (only in C_x), y1 (only in C_y), and a second
# shared element s, which serves as "another choice" in the counter-witness.
CHOICES = ("c", "s", "x1", "x2", "y1")
SETS: dict[int, dict[str, tuple[str, ...]]] = {
    1: {"x": ("c", "s", "x1", "x2"), "y": ("c", "s", "y1")},
    2: {"x": ("x2", "c", "x1", "s"), "y": ("y1", "s", "c")},  # the same sets, listed otherwise
}
"""``C_x`` and ``C_y`` as each side lists them: sets, so the order must not matter."""
C_X, C_Y = SETS[1]["x"], SETS[1]["y"]

BETA = {s: sp.Symbol(f"beta{s}", positive=True) for s in SIDES}
PRIOR = {s: sp.symbols(f"p{s}_1:{K + 1}", positive=True) for s in SIDES}
THETA = {
    s: [sp.symbols(f"theta{s}_{k}_1:{D + 1}", real=True) for k in range(1, K + 1)] for s in SIDES
}
REWARD = {
    s: {(k, e): sp.Symbol(f"r{s}_{k}_{e}", real=True) for k in range(K) for e in CHOICES}
    for s in SIDES
}
"""Symbolic reward ``r_{θ_k}(e)`` of choice ``e`` under ``θ_k`` on each side (any reals)."""
WEIGHT = {
    s: {(k, e): sp.Symbol(f"w{s}_{k}_{e}", positive=True) for k in range(K) for e in CHOICES}
    for s in SIDES
}
"""``w = e^{β r}``: the positive symbols the exponentials are rewritten into for `sp.cancel`."""

G = sp.Function("g")
"""An arbitrary function of the robot's mean parameters: plan with ``θ̄`` and score with ``θ*``
(the return ``r_θ*(ξ*(θ̄))`` of SPEC §2.5 is one such function, whatever the planner)."""


def identification() -> dict[sp.Symbol, sp.Symbol]:
    """Side-2 symbols ↦ side-1 symbols: both sides describe the same world."""
    out: dict[sp.Symbol, sp.Symbol] = {BETA[2]: BETA[1]}
    for k in range(K):
        out[PRIOR[2][k]] = PRIOR[1][k]
        for i in range(D):
            out[THETA[2][k][i]] = THETA[1][k][i]
        for e in CHOICES:
            out[REWARD[2][k, e]] = REWARD[1][k, e]
            out[WEIGHT[2][k, e]] = WEIGHT[1][k, e]
    return out


# --------------------------------------------------------------------------------------------
# The model (Eq. 1-2, SPEC §2.5)
# --------------------------------------------------------------------------------------------


def likelihood(side: int, k: int, choice: str, choice_set: Sequence[str]) -> sp.Expr:
    """Eq. 1: ``P(c | θ_k, C) = exp(β r_k(c)) / Σ_{c' ∈ C} exp(β r_k(c'))``."""
    beta, reward = BETA[side], REWARD[side]
    z = sp.Add(*[sp.exp(beta * reward[k, e]) for e in choice_set])
    return sp.exp(beta * reward[k, choice]) / z


def posterior(side: int, choice: str, choice_set: Sequence[str]) -> list[sp.Expr]:
    """Eq. 2: ``B(θ_k | c, C) ∝ P(c | θ_k, C) p_k``, normalised."""
    unnorm = [likelihood(side, k, choice, choice_set) * PRIOR[side][k] for k in range(K)]
    total = sp.Add(*unnorm)
    return [u / total for u in unnorm]


def entropy(belief: Sequence[sp.Expr]) -> sp.Expr:
    """``H(B) = −Σ_k B_k ln B_k`` in nats (every ``B_k`` is positive here)."""
    return -sp.Add(*[b * sp.log(b) for b in belief])


def mean_theta(side: int, belief: Sequence[sp.Expr]) -> list[sp.Expr]:
    """``θ̄ = Σ_k B_k θ_k``."""
    return [sp.Add(*[belief[k] * THETA[side][k][i] for k in range(K)]) for i in range(D)]


def robot_return(side: int, choice_set: Sequence[str], choice: str) -> sp.Expr:
    """``R(C, c)``: the return of acting on the mean of ``B(· | c, C)`` (paper's proof)."""
    return G(*mean_theta(side, posterior(side, choice, choice_set)))


def regret(side: int, human: Sequence[str], robot: Sequence[str], choice: str) -> sp.Expr:
    """``Regret(C_H, C_R) = R(C_H, c_H) − R(C_R, c_H)`` (SPEC §2.5)."""
    return robot_return(side, human, choice) - robot_return(side, robot, choice)


def entropy_change(side: int, human: Sequence[str], robot: Sequence[str], choice: str) -> sp.Expr:
    """``ΔH = H(B_H) − H(B_R)`` (SPEC §2.5)."""
    return entropy(posterior(side, choice, human)) - entropy(posterior(side, choice, robot))


def closed_form(side: int, choice: str, members: frozenset[str]) -> list[sp.Expr]:
    """The Boltzmann posterior written independently, as a function of the *set* ``members``.

    ``B_k = (p_k w_k(c) / Z_k) / Σ_j (p_j w_j(c) / Z_j)`` with ``Z_k = Σ_{e ∈ C} w_k(e)`` and
    ``w = e^{β r}``: what Eq. 1 and Eq. 2 give by hand.
    """
    w, p = WEIGHT[side], PRIOR[side]
    z = [sp.Add(*[w[k, e] for e in sorted(members)]) for k in range(K)]
    terms = [p[k] * w[k, choice] / z[k] for k in range(K)]
    return [t / sp.Add(*terms) for t in terms]


# --------------------------------------------------------------------------------------------
# Rewriting e^{β r} as w, so that sympy's rational-function algebra does the derivation
# --------------------------------------------------------------------------------------------


def _exp_to_weight(arg: sp.Expr) -> sp.Expr:
    """``exp(arg)`` as a product of powers of the ``w`` symbols (``arg`` linear in β r)."""
    out: sp.Expr = sp.Integer(1)
    rest: sp.Expr = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(arg)):
        for side in SIDES:
            hits = [key for key, r in REWARD[side].items() if r in term.free_symbols]
            if len(hits) == 1:
                coeff = sp.cancel(term / (BETA[side] * REWARD[side][hits[0]]))
                if coeff.is_number:
                    out *= WEIGHT[side][hits[0]] ** coeff
                    break
        else:
            rest += term
    return out * sp.exp(rest)


def rational(expr: sp.Expr) -> sp.Expr:
    """``expr`` with every ``e^{β r}`` rewritten as its ``w`` symbol (exactly the same value)."""
    return sp.sympify(expr).replace(sp.exp, _exp_to_weight)


def _canonical_g(expr: sp.Expr) -> sp.Expr:
    """Bring every ``g(θ̄)`` argument to a canonical rational function (cancel in ``w``)."""
    return expr.replace(
        lambda e: isinstance(e, AppliedUndef) and e.func == G,
        lambda e: G(*[sp.cancel(rational(a)) for a in e.args]),
    )


def vanishes(expr: sp.Expr) -> bool:
    """Whether the rational function ``expr`` (in the ``w``, prior and θ symbols) is exactly 0.

    First an exact evaluation at a fixed rational point: a non-zero value proves ``expr ≠ 0``
    at once (a broken model then fails fast); otherwise `sp.cancel` decides it exactly.
    """
    symbols = sorted(expr.free_symbols, key=str)
    point = {x: sp.Rational(2 * i + 3, i + 2) for i, x in enumerate(symbols)}
    value = expr.xreplace(point)  # a pole gives zoo/nan, not a Rational: then cancel decides
    if value.is_Rational and value != 0:
        return False
    return bool(sp.cancel(expr) == 0)


# --------------------------------------------------------------------------------------------
# The derivation
# --------------------------------------------------------------------------------------------


def _sets() -> list[tuple[int, str, tuple[str, ...]]]:
    return [(s, name, SETS[s][name]) for s in SIDES for name in ("x", "y")]


@cache
def eq1_steps() -> tuple[bool, str]:
    """Eq. 1 on every set of both sides: a distribution over C, with Boltzmann odds."""
    bad = []
    for side, name, members in _sets():
        for k in range(K):
            total = sp.Add(*[likelihood(side, k, c, members) for c in members])
            if not vanishes(rational(total) - 1):
                bad.append(f"side {side}, C_{name}, θ_{k + 1}: Σ_c P(c) ≠ 1")
            for a in members:
                for b in members:
                    odds = likelihood(side, k, a, members) / likelihood(side, k, b, members)
                    expected = WEIGHT[side][k, a] / WEIGHT[side][k, b]
                    if not vanishes(rational(odds) - expected):
                        bad.append(f"side {side}, C_{name}, θ_{k + 1}: odds {a}:{b} ≠ e^(βΔr)")
    return not bad, "; ".join(bad[:3]) or "Σ_c P(c|θ,C) = 1 and P(a)/P(b) = e^{β(r_a − r_b)}"


@cache
def eq2_steps() -> tuple[bool, str]:
    """Eq. 2 on every (set, choice) used: the posterior equals the hand-derived closed form."""
    bad = []
    for side, name, members in _sets():
        for choice in members:
            got = posterior(side, choice, members)
            want = closed_form(side, choice, frozenset(members))
            for k in range(K):
                if not vanishes(rational(got[k]) - want[k]):
                    bad.append(f"side {side}, C_{name}, c = {choice}, θ_{k + 1}")
    return not bad, (
        "B(θ_k|c,C) = (p_k w_kc/Z_k)/Σ_j(p_j w_jc/Z_j)"
        if not bad
        else "posterior ≠ closed form at " + "; ".join(bad[:3])
    )


def _swap_sum(measure: Callable[[int, Sequence[str], Sequence[str], str], sp.Expr]) -> sp.Expr:
    """``m(C_x, C_y)`` on side 1 plus ``m(C_y, C_x)`` on side 2, each with its own symbols."""
    return measure(1, SETS[1]["x"], SETS[1]["y"], "c") + measure(2, SETS[2]["y"], SETS[2]["x"], "c")


def derive(
    name: str, measure: Callable[[int, Sequence[str], Sequence[str], str], sp.Expr]
) -> Check:
    """Derive ``m(C_x, C_y) + m(C_y, C_x) = 0`` for a shared choice ``c``, step by step.

    Steps: (1) Eq. 1 holds (`eq1_steps`); (2) Eq. 2 holds (`eq2_steps`); (3) with distinct
    symbols per side the swap sum is *not* identically zero (so the last step is not
    vacuous); (4) identifying the sides' symbols (the same world), rewriting ``e^{β r}`` as
    ``w`` and cancelling every ``g`` argument, the swap sum expands to exactly ``0``.
    """
    eq1, eq1_detail = eq1_steps()
    eq2, eq2_detail = eq2_steps()
    total = _swap_sum(measure)
    nonvacuous = sp.expand(rational(total)) != 0
    same_world = sp.expand(
        _canonical_g(rational(total.xreplace(identification()))), log=True, force=True
    )
    closes = check_equal(name, same_world, 0, sp.expand)
    steps = [
        f"(1) Eq. 1: {eq1_detail}",
        f"(2) Eq. 2: {eq2_detail}",
        f"(3) distinct symbols per side: swap sum {'≠ 0' if nonvacuous else '= 0 (vacuous)'}",
        f"(4) same world: {closes.detail}",
    ]
    return check_true(
        name,
        "Eq. 1-2 derivation, distinct symbols per side, sympy cancel/expand to exactly 0",
        eq1 and eq2 and nonvacuous and closes.passed,
        "; ".join(steps),
    )


def check_regret() -> Check:
    """Regret(C_x, C_y) + Regret(C_y, C_x) = 0 when the human picks c from both sets."""
    return derive("Regret(C_x,C_y) = −Regret(C_y,C_x) for the same choice c", regret)


def check_entropy() -> Check:
    """ΔH(C_x, C_y) + ΔH(C_y, C_x) = 0 when the human picks c from both sets."""
    return derive("ΔH(C_x,C_y) = −ΔH(C_y,C_x) for the same choice c", entropy_change)


def witness_values() -> dict[sp.Symbol, sp.Expr]:
    """An exact instance: β = ln 2 (so every exp is a power of 2), integer rewards and θ's."""
    values: dict[sp.Symbol, sp.Expr] = {BETA[1]: sp.log(2)}
    rewards = {"c": (2, 0, 1), "s": (0, 2, 1), "x1": (1, 1, 0), "x2": (0, 0, 2), "y1": (1, 0, 0)}
    for k in range(K):
        values[PRIOR[1][k]] = sp.Rational(1, K)
        for e in CHOICES:
            values[REWARD[1][k, e]] = sp.Integer(rewards[e][k])
    thetas = [(1, 0), (0, 1), (-1, 1)]
    for k in range(K):
        for i in range(D):
            values[THETA[1][k][i]] = sp.Integer(thetas[k][i])
    return values


def check_condition_needed() -> Check:
    """Without the condition (c from C_x, s from C_y) the sum has an exactly non-zero instance."""
    total = regret(1, C_X, C_Y, "c") + regret(2, SETS[2]["y"], SETS[2]["x"], "s")
    total = total.xreplace(identification())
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
        "checked exhaustively within K = 3, d = 2, |C_x| = 4, |C_y| = 3 "
        "(symbolic, any g, derived from Eq. 1-2)",
    ),
    (
        check_entropy,
        "checked exhaustively within K = 3, |C_x| = 4, |C_y| = 3 "
        "(symbolic values, derived from Eq. 1-2)",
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


def test_condition_needed() -> None:
    check = check_condition_needed()
    assert check.passed, check.detail


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
