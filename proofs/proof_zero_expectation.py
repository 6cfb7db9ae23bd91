"""Zero expected regret under a symmetric D (Theorem 1), and when its condition holds (C9).

Run: ``python -m csmisspec_theory.proofs.proof_zero_expectation`` (or ``pytest proofs``). See
``proof_zero_expectation.md`` for the statements, the assumptions and the proofs.
"""

from __future__ import annotations

import itertools
import sys
from collections import Counter
from collections.abc import Callable, Sequence
from functools import cache
from typing import TypedDict

import sympy as sp
from sympy.logic.boolalg import Boolean

try:
    from ._common import (
        Check,
        check_equal,
        check_true,
        classify,
        labelled,
        nonempty_subsets,
        optimal_human_choice,
        report,
        weak_orderings,
    )
except ImportError:  # run as a script: python proofs/proof_zero_expectation.py
    # _common is top-level only then; mypy checks the package import above
    from _common import (  # type: ignore[no-redef, import-not-found]
        Check,
        check_equal,
        check_true,
        classify,
        labelled,
        nonempty_subsets,
        optimal_human_choice,
        report,
        weak_orderings,
    )

RESULT = "E_D[Regret] = 0 for symmetric D; for an optimal human every swap-closed pair qualifies"
METHOD = "sympy expand to 0 (n=2..6); SAT (n≤4) + enumeration (n≤5); exact RRiC model, β = ln 2"

N_SETS = range(2, 7)
SAT_UNIVERSE = 4
ENUM_UNIVERSE = 5

# --------------------------------------------------------------------------------------------
# (a) Theorem 1 with symbolic weights and symbolic returns
# --------------------------------------------------------------------------------------------


def _symmetric_weights(n: int) -> dict[tuple[int, int], sp.Symbol]:
    """``D_ij = D_ji``: one positive symbol per unordered pair (diagonal included)."""
    w = {}
    for i in range(n):
        for j in range(i, n):
            w[i, j] = w[j, i] = sp.Symbol(f"D_{i}{j}", positive=True)
    return w


def expected_measure(n: int, measure: Callable[[int, int], sp.Expr]) -> sp.Expr:
    """``E_D[m] = Σ_ij D_ij m(i, j) / Σ_ij D_ij`` over a support of ``n`` sets."""
    w = _symmetric_weights(n)
    pairs = list(itertools.product(range(n), repeat=2))
    total = sp.Add(*[w[i, j] for i, j in pairs])
    return sp.Add(*[w[i, j] * measure(i, j) for i, j in pairs]) / total


def check_theorem_symbolic() -> Check:
    """E_D[Regret] expands to exactly 0 for n = 2..6 when the choice c is common to all sets."""
    residuals = []
    for n in N_SETS:
        ret = sp.symbols(f"R_0:{n}", real=True)  # R_i = R(C_i, c): any real numbers

        def regret(i: int, j: int, ret: Sequence[sp.Symbol] = ret) -> sp.Expr:
            return ret[i] - ret[j]  # Regret(C_i, C_j)

        e = expected_measure(n, regret)
        residuals.append(sp.expand(sp.numer(sp.together(e))))
    passed = all(r == 0 for r in residuals)
    return check_true(
        "E_D[Regret] = 0 for symmetric D on n = 2..6 sets (common choice c)",
        "symbolic D_ij = D_ji, symbolic R(C_i, c); numerator expanded to exactly 0",
        passed,
        f"numerators for n = 2..6: {residuals}",
    )


def check_theorem_needs_condition() -> Check:
    """With set-dependent choices c_i the same numerator is a non-zero polynomial (n = 2..6)."""
    nonzero = []
    for n in N_SETS:
        ret = {(i, j): sp.Symbol(f"R_{i}_{j}", real=True) for i in range(n) for j in range(n)}

        def regret(i: int, j: int, ret: dict[tuple[int, int], sp.Symbol] = ret) -> sp.Expr:
            # Regret(C_i, C_j) = R(C_i, c_i) − R(C_j, c_i); R(C_j, c_i) = ret[j, i].
            return ret[i, i] - ret[j, i]

        e = expected_measure(n, regret)
        nonzero.append(sp.expand(sp.numer(sp.together(e))) != 0)
    return check_true(
        "without the condition the expectation is not identically 0 (n = 2..6)",
        "sympy expand: canonical polynomial form is non-zero",
        all(nonzero),
        f"non-zero numerators for n = 2..6: {nonzero}",
    )


# --------------------------------------------------------------------------------------------
# (b) C9 by SAT: for an optimal human, both orientations non-DETECTABLE ⇒ the same choice
# --------------------------------------------------------------------------------------------


class _Tseitin:
    """A tiny Tseitin encoder, so that sympy's DPLL sees a CNF of linear size."""

    def __init__(self) -> None:
        self.clauses: list[Boolean] = []
        self._count = itertools.count()

    def _fresh(self) -> sp.Symbol:
        return sp.Symbol(f"_t{next(self._count)}")

    def and_(self, *xs: Boolean) -> sp.Symbol:
        t = self._fresh()
        self.clauses.extend(sp.Or(sp.Not(t), x) for x in xs)
        self.clauses.append(sp.Or(t, *[sp.Not(x) for x in xs]))
        return t

    def or_(self, *xs: Boolean) -> sp.Symbol:
        t = self._fresh()
        self.clauses.extend(sp.Or(t, sp.Not(x)) for x in xs)
        self.clauses.append(sp.Or(sp.Not(t), *xs))
        return t


def _c9_formula(n: int, *, human_order_y: Sequence[int] | None = None) -> tuple[Boolean, Boolean]:
    """Encode C9 over a universe of ``n`` elements and every weak ordering of rewards.

    Variables: ``x_i``/``y_i`` (element i is in C_x/C_y) and ``g_i_j`` (v(i) ≥ v(j)) with the
    axioms of a total preorder. ``pick(H, R)_i`` says the optimal human of SPEC §2.2, holding H
    with the robot assuming R, chooses i.

    Args:
        n: Universe size.
        human_order_y: The order in which C_y is listed when it is the human's set; default
            master order ``0..n-1``. A different order drops the master-order convention.

    Returns:
        ``(premises, same)``: premises = axioms ∧ both sets non-empty ∧ both orientations
        non-DETECTABLE; same = the two choices coincide.
    """
    enc = _Tseitin()
    x = sp.symbols(f"x0:{n}")
    y = sp.symbols(f"y0:{n}")
    ge = {(i, j): sp.Symbol(f"g{i}_{j}") for i in range(n) for j in range(n)}
    for i in range(n):
        enc.clauses.append(ge[i, i])
        for j in range(n):
            enc.clauses.append(sp.Or(ge[i, j], ge[j, i]))
            for k in range(n):
                enc.clauses.append(sp.Or(sp.Not(ge[i, j]), sp.Not(ge[j, k]), ge[i, k]))

    def picks(
        human: Sequence[sp.Symbol], robot: Sequence[sp.Symbol], order: Sequence[int]
    ) -> dict[int, sp.Symbol]:
        maxi = {
            i: enc.and_(human[i], *[enc.or_(sp.Not(human[j]), ge[i, j]) for j in range(n)])
            for i in range(n)
        }
        max_in_robot = {i: enc.and_(maxi[i], robot[i]) for i in range(n)}
        any_in_robot = enc.or_(*max_in_robot.values())
        out = {}
        for pos, i in enumerate(order):
            before = order[:pos]
            first_in_robot = enc.and_(max_in_robot[i], *[sp.Not(max_in_robot[k]) for k in before])
            first = enc.and_(maxi[i], *[sp.Not(maxi[k]) for k in before])
            out[i] = enc.or_(
                enc.and_(any_in_robot, first_in_robot), enc.and_(sp.Not(any_in_robot), first)
            )
        return out

    master = list(range(n))
    pick_xy = picks(x, y, master)  # C_x is the human's set, C_y the robot's
    pick_yx = picks(y, x, list(human_order_y) if human_order_y is not None else master)
    both_nondetectable = enc.and_(
        enc.or_(*[enc.and_(pick_xy[i], y[i]) for i in range(n)]),
        enc.or_(*[enc.and_(pick_yx[i], x[i]) for i in range(n)]),
    )
    same = enc.or_(*[enc.and_(pick_xy[i], pick_yx[i]) for i in range(n)])
    premises = sp.And(*enc.clauses, sp.Or(*x), sp.Or(*y), both_nondetectable)
    return premises, same


def check_c9_sat() -> Check:
    """UNSAT: premises ∧ ¬same for universes 1..SAT_UNIVERSE (and premises ∧ same is SAT)."""
    unsat, vacuous = [], []
    for n in range(1, SAT_UNIVERSE + 1):
        premises, same = _c9_formula(n)
        unsat.append(sp.satisfiable(sp.And(premises, sp.Not(same))) is False)
        vacuous.append(sp.satisfiable(sp.And(premises, same)) is False)
    return check_true(
        "C9 (SAT): both orientations non-DETECTABLE ⇒ the optimal human picks the same element",
        f"Tseitin CNF over all sets and weak orderings, sympy DPLL, universes 1..{SAT_UNIVERSE}",
        all(unsat) and not any(vacuous),
        f"premises ∧ choices differ unsatisfiable: {unsat}; premises satisfiable: "
        f"{[not v for v in vacuous]}",
    )


def check_c9_sat_order_needed() -> Check:
    """SAT finds a counterexample when C_y is listed in reverse order as the human's set."""
    n = 2
    premises, same = _c9_formula(n, human_order_y=[1, 0])
    model = sp.satisfiable(sp.And(premises, sp.Not(same)))
    shown = {}
    if model:
        shown = {str(k): bool(v) for k, v in model.items() if not str(k).startswith("_t")}
    return check_true(
        "C9 needs the master-order convention (SAT finds a counterexample without it)",
        "same encoding with C_y's tie order reversed; sympy DPLL returns a model",
        bool(model),
        f"model: {dict(sorted(shown.items()))}",
    )


# --------------------------------------------------------------------------------------------
# (c) C9 by exhaustive enumeration, with the code table
# --------------------------------------------------------------------------------------------


class _Enumeration(TypedDict):
    """What `_enumeration` counts and collects."""

    pairs: int
    violations: list[tuple[object, ...]]
    codes: Counter[str]
    swap_map: Counter[tuple[str, str]]


@cache
def _enumeration(n_max: int) -> _Enumeration:
    """Enumerate all weak orderings and ordered pairs of subsets of universes 1..n_max."""
    violations: list[tuple[object, ...]] = []
    swap_closed_codes: Counter[str] = Counter()
    swap_map: Counter[tuple[str, str]] = Counter()
    pairs = 0
    for n in range(1, n_max + 1):
        subsets = nonempty_subsets(n)
        for v in weak_orderings(n):
            for cx, cy in itertools.combinations_with_replacement(subsets, 2):
                pairs += 1
                # orientation ⟨C_R = cy, C_H = cx⟩ and its swap ⟨C_R = cx, C_H = cy⟩
                code_xy, code_yx = classify(cy, cx, v), classify(cx, cy, v)
                swap_map[code_xy, code_yx] += 1
                if cx != cy:
                    swap_map[code_yx, code_xy] += 1
                if "DETECTABLE" in (code_xy, code_yx):
                    continue
                swap_closed_codes.update({code_xy, code_yx})
                if optimal_human_choice(cy, cx, v) != optimal_human_choice(cx, cy, v):
                    violations.append((n, v, cx, cy))
    return {
        "pairs": pairs,
        "violations": violations,
        "codes": swap_closed_codes,
        "swap_map": swap_map,
    }


def check_c9_enumeration() -> Check:
    """Enumeration: both orientations non-DETECTABLE ⇒ the same choice (universes 1..5)."""
    result = _enumeration(ENUM_UNIVERSE)
    violations = result["violations"]
    return check_true(
        "C9 (enumeration): both orientations non-DETECTABLE ⇒ c_H(C_x, C_y) = c_H(C_y, C_x)",
        f"all weak orderings × unordered pairs of subsets, universes 1..{ENUM_UNIVERSE}",
        not violations,
        f"{result['pairs']} unordered pairs checked, violations: {violations[:3]}",
    )


def check_swap_closed_codes() -> Check:
    """The codes in swap-closed (both orientations non-DETECTABLE) pairs are A1, A2, A3, EXACT."""
    codes = _enumeration(ENUM_UNIVERSE)["codes"]
    return check_true(
        "codes that occur in swap-closed supports are exactly A1, A2, A3, EXACT",
        f"enumeration, universes 1..{ENUM_UNIVERSE}",
        set(codes) == {"A1", "A2", "A3", "EXACT"},
        f"code counts: {dict(sorted(codes.items()))}",
    )


def check_swap_map() -> Check:
    """Swap table: A1↔A2, A3↔A3, EXACT↔EXACT, and B2, B3 always swap to DETECTABLE."""
    swap_map = _enumeration(ENUM_UNIVERSE)["swap_map"]
    images: dict[str, set[str]] = {}
    for (a, b), _count in swap_map.items():
        images.setdefault(a, set()).add(b)
    expected = {
        "A1": {"A2"},
        "A2": {"A1"},
        "A3": {"A3"},
        "EXACT": {"EXACT"},
        "B2": {"DETECTABLE"},
        "B3": {"DETECTABLE"},
    }
    passed = all(images.get(k) == v for k, v in expected.items()) and set(images) <= {
        *expected,
        "DETECTABLE",
    }
    return check_true(
        "swap table: A1↔A2, A3↔A3, EXACT↔EXACT; B2 and B3 swap to DETECTABLE",
        f"enumeration, universes 1..{ENUM_UNIVERSE}",
        passed,
        f"code → codes of its swap: { {k: sorted(v) for k, v in sorted(images.items())} }",
    )


def check_enumeration_order_needed() -> Check:
    """Sets listed in different orders: both orientations non-DETECTABLE, different picks."""
    n = 3
    found = []
    for v in weak_orderings(n):
        for cx, cy in itertools.product(nonempty_subsets(n), repeat=2):
            for px, py in itertools.product(itertools.permutations(cx), itertools.permutations(cy)):
                if classify(py, px, v) == "DETECTABLE" or classify(px, py, v) == "DETECTABLE":
                    continue
                if optimal_human_choice(py, px, v) != optimal_human_choice(px, py, v):
                    found.append((v, px, py, classify(py, px, v), classify(px, py, v)))
    codes = sorted({f[3] for f in found} | {f[4] for f in found})
    shown = next((f for f in found if f[3] != "EXACT"), found[0]) if found else None
    return check_true(
        "without the master-order convention the condition fails",
        "enumeration over all orderings of the sets, universe of 3",
        bool(found),
        f"{len(found)} counterexamples, codes {codes}; e.g. (v, C_x, C_y, codes): {shown}",
    )


# --------------------------------------------------------------------------------------------
# (d) An exact RRiC model: zero expectation over swap-closed supports, and counterexamples
# --------------------------------------------------------------------------------------------

BETA = sp.log(2)
"""β = ln 2 makes every likelihood ``exp(β θ·φ) = 2^{θ·φ}`` rational for integer θ, φ."""

THETAS: tuple[tuple[int, int], ...] = (
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
)
PRIOR: tuple[sp.Rational, ...] = tuple(sp.Rational(1, len(THETAS)) for _ in THETAS)
THETA_STAR = 4
"""θ* = (1, 1)."""
FEATURES: dict[str, tuple[int, int]] = {
    "a": (2, 0),
    "b": (0, 2),
    "c": (-2, 3),
    "d": (0, 0),
    "e": (1, -2),
}
"""The master set (choice → integer feature vector); a and b tie under θ*, values 2, 2, 1, 0, −1."""
MASTER: tuple[str, ...] = tuple(FEATURES)


def _dot(theta: Sequence[sp.Expr | int], phi: Sequence[int]) -> sp.Expr:
    return sp.Add(*[sp.sympify(t) * f for t, f in zip(theta, phi, strict=True)])


def _exp_beta(x: sp.Expr) -> sp.Expr:
    """``exp(β x)`` for β = ln 2, written as the exact power ``2^x``."""
    return sp.Integer(2) ** x


@cache
def likelihood(k: int, choice: str, choice_set: tuple[str, ...]) -> sp.Rational:
    """Eq. 1, exactly: ``2^{θ_k·φ(c)} / Σ_{c' ∈ C} 2^{θ_k·φ(c')}``."""
    z = sp.Add(*[_exp_beta(_dot(THETAS[k], FEATURES[e])) for e in choice_set])
    return _exp_beta(_dot(THETAS[k], FEATURES[choice])) / z


@cache
def posterior(choice: str, choice_set: tuple[str, ...]) -> tuple[sp.Rational, ...]:
    """Eq. 2, normalised (rational numbers)."""
    unnorm = [likelihood(k, choice, choice_set) * PRIOR[k] for k in range(len(THETAS))]
    total = sp.Add(*unnorm)
    return tuple(u / total for u in unnorm)


@cache
def robot_return(choice_set: tuple[str, ...], choice: str) -> sp.Rational:
    """``R(C, c)``: plan with ``θ̄`` over the master set (first maximiser), score with ``θ*``."""
    belief = posterior(choice, choice_set)
    mean = [sp.Add(*[b * THETAS[k][i] for k, b in enumerate(belief)]) for i in range(2)]
    values = [_dot(mean, FEATURES[e]) for e in MASTER]
    plan = MASTER[values.index(max(values))]
    return _dot(THETAS[THETA_STAR], FEATURES[plan])


def true_value(choice: str) -> sp.Expr:
    """``v(c) = θ*·φ(c)``."""
    return _dot(THETAS[THETA_STAR], FEATURES[choice])


def entropy(belief: Sequence[sp.Expr]) -> sp.Expr:
    """``H(B)`` in nats with ``0 ln 0 = 0`` (kept as an exact expression in logarithms)."""
    return -sp.Add(*[b * sp.log(b) for b in belief if b != 0])


def _model_pairs() -> list[tuple[tuple[str, ...], tuple[str, ...], str]]:
    """Ordered pairs ``(C_x, C_y)`` of master subsets, both orientations non-DETECTABLE.

    Each set is in master order; the code is that of ``⟨C_R = C_y, C_H = C_x⟩``.
    """
    v = {e: true_value(e) for e in MASTER}
    subsets = [tuple(MASTER[i] for i in s) for s in nonempty_subsets(len(MASTER))]
    out = []
    for cx, cy in itertools.product(subsets, repeat=2):
        code_xy, code_yx = classify(cy, cx, v), classify(cx, cy, v)
        if "DETECTABLE" not in (code_xy, code_yx):
            out.append((cx, cy, code_xy))
    return out


def _regret(human: Sequence[str], robot: Sequence[str]) -> sp.Expr:
    v = {e: true_value(e) for e in MASTER}
    c = optimal_human_choice(robot, human, v)
    return robot_return(human, c) - robot_return(robot, c)


def _entropy_change(human: Sequence[str], robot: Sequence[str]) -> sp.Expr:
    v = {e: true_value(e) for e in MASTER}
    c = optimal_human_choice(robot, human, v)
    return entropy(posterior(c, human)) - entropy(posterior(c, robot))


def _expectation_over(
    pairs: Sequence[tuple[tuple[str, ...], tuple[str, ...], str]],
    measure: Callable[[tuple[str, ...], tuple[str, ...]], sp.Expr],
) -> tuple[sp.Expr, int]:
    """``Σ D(C_x, C_y) m(C_x, C_y)`` with one symbol per unordered pair (so D is symmetric)."""
    terms, nonzero = [], 0
    for cx, cy, _code in pairs:
        key = tuple(sorted((cx, cy)))
        weight = sp.Symbol(f"D[{'|'.join(''.join(s) for s in key)}]", positive=True)
        value = measure(cx, cy)
        nonzero += value != 0
        terms.append(weight * value)
    return sp.Add(*terms), nonzero


def check_model_zero_expectation() -> Check:
    """In the exact RRiC model, E_D[Regret] = E_D[ΔH] = 0 on every swap-closed support."""
    pairs = _model_pairs()
    a3 = [p for p in pairs if p[2] == "A3"]
    e_all, nz_all = _expectation_over(pairs, _regret)
    e_a3, nz_a3 = _expectation_over(a3, _regret)
    h_a3, _ = _expectation_over(a3, _entropy_change)
    residuals = [sp.expand(e_all), sp.expand(e_a3), sp.expand(sp.expand_log(h_a3, force=True))]
    codes = sorted({p[2] for p in pairs})
    return check_true(
        "exact RRiC model: E_D[Regret] = 0 on A1∪A2∪A3∪EXACT and on A3 alone (and E_D[ΔH] on A3)",
        "symbolic symmetric weights, exact rational regrets (β = ln 2), expand to exactly 0",
        all(r == 0 for r in residuals) and nz_a3 > 0,
        f"{len(pairs)} ordered pairs (codes {codes}), {nz_all} with non-zero regret; "
        f"{len(a3)} A3 pairs, {nz_a3} with non-zero regret; residuals {residuals}",
    )


def check_model_order_counterexample() -> Check:
    """Sets listed in different orders: a tie broken differently gives non-zero total regret."""
    v = {e: true_value(e) for e in MASTER}
    cx, cy = ("a", "b", "c"), ("b", "a", "d")  # a, b tie under θ*; C_y not in master order
    codes = (classify(cy, cx, v), classify(cx, cy, v))
    picks = (optimal_human_choice(cy, cx, v), optimal_human_choice(cx, cy, v))
    total = _regret(cx, cy) + _regret(cy, cx)
    return check_true(
        "counterexample (ordering convention dropped): Regret(C_x,C_y) + Regret(C_y,C_x) ≠ 0",
        "exact RRiC model, C_x = (a, b, c), C_y = (b, a, d), v(a) = v(b) maximal",
        codes == ("A3", "A3") and picks[0] != picks[1] and total != 0,
        f"codes {codes}, picks {picks}, sum of the two regrets = {total}",
    )


def check_boltzmann_identity() -> Check:
    """Noisy human on ⟨C_x = {a, b}, C_y = {a, b, c}⟩: the swap sum factors through 1 − Z_x/Z_y."""
    u = dict(zip("abc", sp.symbols("u_a u_b u_c", positive=True), strict=True))
    r_x = {e: sp.Symbol(f"R_x_{e}", real=True) for e in "ab"}  # R(C_x, e)
    r_y = {e: sp.Symbol(f"R_y_{e}", real=True) for e in "ab"}  # R(C_y, e)
    z_x, z_y = u["a"] + u["b"], u["a"] + u["b"] + u["c"]
    # C_H = C_x: the human picks e ∈ {a, b} w.p. u_e/Z_x, always inside C_R = C_y.
    # C_H = C_y: she picks c w.p. u_c/Z_y (DETECTABLE: no regret counted), e ∈ {a, b} w.p. u_e/Z_y.
    swap_sum = sp.Add(
        *[u[e] / z_x * (r_x[e] - r_y[e]) + u[e] / z_y * (r_y[e] - r_x[e]) for e in "ab"]
    )
    a1_part = sp.Add(*[u[e] / z_x * (r_x[e] - r_y[e]) for e in "ab"])
    return check_equal(
        "noisy human: swap sum = (u_c / Z_y) · E_{c~P(·|C_x)}[Regret(C_x, C_y)]",
        swap_sum,
        u["c"] / z_y * a1_part,
        sp.cancel,
    )


def check_model_boltzmann_counterexample() -> Check:
    """A Boltzmann-noisy human (β = ln 2) on an A1/A2 pair: non-zero expected regret."""
    cx, cy = ("a", "c"), ("a", "c", "e")

    def human_probs(choice_set: Sequence[str]) -> dict[str, sp.Expr]:
        return {e: likelihood(THETA_STAR, e, choice_set) for e in choice_set}

    px, py = human_probs(cx), human_probs(cy)
    total = sp.Add(
        *[px[e] * (robot_return(cx, e) - robot_return(cy, e)) for e in cx],
        *[py[e] * (robot_return(cy, e) - robot_return(cx, e)) for e in cy if e in cx],
    )
    v = {e: true_value(e) for e in MASTER}
    codes = (classify(cy, cx, v), classify(cx, cy, v))
    return check_true(
        "counterexample (Boltzmann-noisy human): symmetric D on an A1/A2 pair, E[Regret] ≠ 0",
        "exact RRiC model, human Boltzmann with β = ln 2, DETECTABLE draws scored 0",
        total != 0,
        f"C_x = {cx}, C_y = {cy} (optimal-human codes {codes}); "
        f"D-weighted sum of both orientations = {total}",
    )


EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (
        check_theorem_symbolic,
        "checked exhaustively within supports of n = 2..6 sets (symbolic D_ij = D_ji and R_i)",
    ),
    (
        check_theorem_needs_condition,
        "instance certificate (non-zero numerator polynomials, n = 2..6)",
    ),
    (
        check_c9_sat,
        "checked exhaustively within universes of n ≤ 4 (SAT, all weak orderings, tol = 0)",
    ),
    (check_c9_sat_order_needed, "instance certificate (SAT model, n = 2)"),
    (
        check_c9_enumeration,
        "checked exhaustively within universes of n ≤ 5 elements (enumeration, tol = 0)",
    ),
    (
        check_swap_closed_codes,
        "checked exhaustively within universes of n ≤ 5 elements (enumeration, tol = 0)",
    ),
    (
        check_swap_map,
        "checked exhaustively within universes of n ≤ 5 elements (enumeration, tol = 0)",
    ),
    (
        check_enumeration_order_needed,
        "instance certificate (counterexamples found by enumeration, n = 3)",
    ),
    (check_model_zero_expectation, "instance certificate (one exact RRiC model, β = ln 2)"),
    (check_model_order_counterexample, "instance certificate (one exact RRiC model, β = ln 2)"),
    (check_boltzmann_identity, "instance certificate (one exact RRiC model)"),
    (check_model_boltzmann_counterexample, "instance certificate (one exact RRiC model, β = ln 2)"),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; a check that raises is reported as failed."""
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def test_theorem_symbolic() -> None:
    check = check_theorem_symbolic()
    assert check.passed, check.detail


def test_theorem_needs_condition() -> None:
    check = check_theorem_needs_condition()
    assert check.passed, check.detail


def test_c9_sat() -> None:
    check = check_c9_sat()
    assert check.passed, check.detail


def test_c9_sat_order_needed() -> None:
    check = check_c9_sat_order_needed()
    assert check.passed, check.detail


def test_c9_enumeration() -> None:
    check = check_c9_enumeration()
    assert check.passed, check.detail


def test_swap_closed_codes() -> None:
    check = check_swap_closed_codes()
    assert check.passed, check.detail


def test_swap_map() -> None:
    check = check_swap_map()
    assert check.passed, check.detail


def test_enumeration_order_needed() -> None:
    check = check_enumeration_order_needed()
    assert check.passed, check.detail


def test_model_zero_expectation() -> None:
    check = check_model_zero_expectation()
    assert check.passed, check.detail


def test_model_order_counterexample() -> None:
    check = check_model_order_counterexample()
    assert check.passed, check.detail


def test_boltzmann_identity() -> None:
    check = check_boltzmann_identity()
    assert check.passed, check.detail


def test_model_boltzmann_counterexample() -> None:
    check = check_model_boltzmann_counterexample()
    assert check.passed, check.detail


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
