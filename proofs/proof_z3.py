"""C7 and C9 with real rewards and a real tolerance, by SMT (z3): the tie-class rule is needed.

Run: ``python -m csmisspec_theory.proofs.proof_z3`` (or ``pytest proofs``). See
``proof_z3.md`` for the statements, the encoding and the bounds. Needs the optional
``z3-solver`` package; without it every check is reported as skipped.
"""

from __future__ import annotations

import itertools
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

try:
    from ._common import Check, check_true, labelled, report, skipped, weak_orderings
except ImportError:  # run as a script: python proofs/proof_z3.py
    # _common is top-level only then; mypy checks the package import above
    from _common import Check, check_true, labelled, report, skipped, weak_orderings  # type: ignore[no-redef, import-not-found]

try:
    import z3
except ImportError:  # pragma: no cover - exercised only where z3-solver is absent
    z3 = None

RESULT = "C9 and C7 hold for real rewards and any tol ≥ 0 with tie classes, fail with per-set tol"
METHOD = "z3 SMT over real values and real tol, all sets of a universe of n ≤ 5 elements"

MAX_UNIVERSE = 5
"""Universe sizes 1..MAX_UNIVERSE are encoded (every pair of subsets, every real valuation)."""

ISSUE_VALUES = (Fraction(0), Fraction(6, 10**10), Fraction(12, 10**10))
"""The issue's counterexample: v(a), v(b), v(z) with tol = 1e-9, C_x = (a, b, z), C_y = (a, b)."""
ISSUE_TOL = Fraction(1, 10**9)


@dataclass(frozen=True)
class Universe:
    """z3 variables for one universe of ``n`` choices listed in master order ``0..n-1``.

    Attributes:
        n: Number of choices.
        x: ``x[i]``: choice i is in C_x.
        y: ``y[i]``: choice i is in C_y.
        v: ``v[i]``: its real value.
        tol: The real tolerance, constrained to ``tol ≥ 0``.
    """

    n: int
    x: tuple[Any, ...]
    y: tuple[Any, ...]
    v: tuple[Any, ...]
    tol: Any

    @classmethod
    def make(cls, n: int) -> Universe:
        """Fresh variables for a universe of ``n`` choices."""
        return cls(
            n,
            tuple(z3.Bool(f"x{i}") for i in range(n)),
            tuple(z3.Bool(f"y{i}") for i in range(n)),
            tuple(z3.Real(f"v{i}") for i in range(n)),
            z3.Real("tol"),
        )

    def union(self, i: int) -> Any:
        """Choice i is in C_x ∪ C_y."""
        return z3.Or(self.x[i], self.y[i])

    def higher(self, j: int, i: int) -> Any:
        """Tie classes (SPEC §2.2 revised) over C_x ∪ C_y: j's class is above i's.

        A gap larger than tol between neighbours of the sorted union lies between v(i) and
        v(j): some union element u has v(i) ≤ v(u) < v(j) and no union element w has
        v(u) < v(w) ≤ v(u) + tol (so u's upper neighbour is more than tol above it).
        """
        n, v = self.n, self.v
        return z3.Or(
            *[
                z3.And(
                    self.union(u),
                    v[i] <= v[u],
                    v[u] < v[j],
                    *[
                        z3.Not(z3.And(self.union(w), v[u] < v[w], v[w] <= v[u] + self.tol))
                        for w in range(n)
                    ],
                )
                for u in range(n)
            ]
        )


Maximiser = Callable[[Universe, Sequence[Any], int], Any]
"""``rule(U, H, i)``: choice i maximises v over the human's set ``H`` (membership literals)."""


def tie_class_rule(u: Universe, human: Sequence[Any], i: int) -> Any:
    """SPEC §2.2 revised: i is in the highest tie class (of the union) present in ``human``."""
    return z3.And(human[i], *[z3.Not(z3.And(human[j], u.higher(j, i))) for j in range(u.n)])


def per_set_rule(u: Universe, human: Sequence[Any], i: int) -> Any:
    """The old rule: ``v(i) ≥ max_{human} v − tol`` (tolerance against each set's own maximum)."""
    return z3.And(human[i], *[z3.Implies(human[j], u.v[i] >= u.v[j] - u.tol) for j in range(u.n)])


def picks(u: Universe, human: Sequence[Any], robot: Sequence[Any], rule: Maximiser) -> list[Any]:
    """``picks[i]``: the optimal human (SPEC §2.2) holding ``human`` picks i, robot set ``robot``.

    A maximiser; among maximisers one also in the robot's set; then the first in master order.
    """
    maxi = [rule(u, human, i) for i in range(u.n)]
    in_robot = [z3.And(maxi[i], robot[i]) for i in range(u.n)]
    any_in_robot = z3.Or(*in_robot)
    out = []
    for i in range(u.n):
        first_in_robot = z3.And(in_robot[i], *[z3.Not(in_robot[k]) for k in range(i)])
        first = z3.And(maxi[i], *[z3.Not(maxi[k]) for k in range(i)])
        out.append(z3.If(any_in_robot, first_in_robot, first))
    return out


def c9_counterexample(u: Universe, rule: Maximiser, *, differ: bool = True) -> Any:
    """Both sets non-empty, both orientations non-DETECTABLE, and the two choices differ.

    With ``differ=False`` the last conjunct is dropped: the premises alone (a vacuity control).
    """
    pick_xy = picks(u, u.x, u.y, rule)  # ⟨C_R = C_y, C_H = C_x⟩
    pick_yx = picks(u, u.y, u.x, rule)  # ⟨C_R = C_x, C_H = C_y⟩
    n = u.n
    return z3.And(
        u.tol >= 0,
        z3.Or(*u.x),
        z3.Or(*u.y),
        z3.Or(*[z3.And(pick_xy[i], u.y[i]) for i in range(n)]),
        z3.Or(*[z3.And(pick_yx[i], u.x[i]) for i in range(n)]),
        z3.Not(z3.Or(*[z3.And(pick_xy[i], pick_yx[i]) for i in range(n)]))
        if differ
        else z3.BoolVal(True),
    )


def _count_at_least_two(members: Sequence[Any]) -> Any:
    n = len(members)
    return z3.Or(
        *[z3.And(members[i], members[j]) for i in range(n) for j in range(i + 1, n)],
        z3.BoolVal(False),
    )


def attains(u: Universe, i: int) -> Any:
    """Choice i attains v*: it is in the union's highest tie class."""
    return z3.And(u.union(i), *[z3.Not(z3.And(u.union(j), u.higher(j, i))) for j in range(u.n)])


def is_b3(u: Universe, robot: Sequence[Any], human: Sequence[Any]) -> Any:
    r"""Letter B, digit 3: INTERSECTING, optimum in C_R \ C_H and not in C_R ∩ C_H."""
    n = u.n
    top = [attains(u, i) for i in range(n)]
    r_sub_h = z3.And(*[z3.Implies(robot[i], human[i]) for i in range(n)])
    h_sub_r = z3.And(*[z3.Implies(human[i], robot[i]) for i in range(n)])
    meet = z3.Or(*[z3.And(robot[i], human[i]) for i in range(n)])
    intersecting = z3.And(z3.Not(r_sub_h), z3.Not(h_sub_r), meet)
    both = z3.Or(*[z3.And(top[i], robot[i], human[i]) for i in range(n)])
    robot_only = z3.And(
        z3.Not(both), z3.Or(*[z3.And(top[i], robot[i], z3.Not(human[i])) for i in range(n)])
    )
    return z3.And(intersecting, robot_only)


def c7_counterexample(u: Universe, *, negate: bool = True) -> Any:
    r"""Tie classes; C_R = x, C_H = y; c_H strictly worst in C_R, |C_R|, |C_H| ≥ 2, yet not B3.

    "Strictly worst": every other element of C_R is in a strictly higher tie class. B3 means
    INTERSECTING (neither set contains the other, intersection non-empty) and the optimum
    (the highest class of the union) attained in C_R \ C_H but not in C_R ∩ C_H. With
    ``negate=False`` the premises are asked together with B3 (a vacuity control).
    """
    n, robot, human = u.n, u.x, u.y
    pick = picks(u, human, robot, tie_class_rule)
    premises = []
    for c in range(n):
        strictly_worst = z3.And(
            *[z3.Implies(z3.And(robot[r], z3.BoolVal(r != c)), u.higher(r, c)) for r in range(n)]
        )
        premises.append(z3.And(pick[c], robot[c], strictly_worst))
    return z3.And(
        u.tol >= 0,
        _count_at_least_two(robot),
        _count_at_least_two(human),
        z3.Or(*premises),
        z3.Not(is_b3(u, robot, human)) if negate else is_b3(u, robot, human),
    )


def _solve(formula: Any) -> tuple[Any, Any]:
    solver = z3.Solver()
    solver.add(formula)
    answer = solver.check()
    return answer, solver.model() if answer == z3.sat else None


def _describe(u: Universe, model: Any) -> str:
    def members(lits: Sequence[Any]) -> list[int]:
        return [i for i in range(u.n) if z3.is_true(model.eval(lits[i], model_completion=True))]

    values = [str(model.eval(v, model_completion=True)) for v in u.v]
    tol = model.eval(u.tol, model_completion=True)
    return f"C_x = {members(u.x)}, C_y = {members(u.y)}, v = {values}, tol = {tol}"


def check_c9_tie_classes() -> Check:
    """C9 with tie classes: no counterexample for any real values and tol ≥ 0 (n ≤ 5)."""
    answers, controls = [], []
    for n in range(1, MAX_UNIVERSE + 1):
        answer, _ = _solve(c9_counterexample(Universe.make(n), tie_class_rule))
        control, _ = _solve(c9_counterexample(Universe.make(n), tie_class_rule, differ=False))
        answers.append(str(answer))
        controls.append(str(control))
    return check_true(
        "C9 with tie classes over C_R ∪ C_H: both orientations non-DETECTABLE ⇒ same choice",
        f"z3: premises ∧ choices differ, real values and real tol ≥ 0, n = 1..{MAX_UNIVERSE}",
        all(a == "unsat" for a in answers) and all(c == "sat" for c in controls),
        f"z3 answers for n = 1..{MAX_UNIVERSE}: {answers}; premises alone: {controls}",
    )


def check_c9_per_set_counterexample() -> Check:
    """With the old per-set tolerance z3 finds a C9 counterexample (n = 3)."""
    u = Universe.make(3)
    answer, model = _solve(c9_counterexample(u, per_set_rule))
    shown = _describe(u, model) if model is not None else "none"
    return check_true(
        "the old rule (v ≥ max over C_H − tol) breaks C9: z3 finds a counterexample",
        "z3 model of premises ∧ choices differ under the per-set rule, n = 3",
        answer == z3.sat,
        f"z3: {answer}; model: {shown}",
    )


def _issue_instance(u: Universe) -> Any:
    # a, b, z = 0, 1, 2 in master order; C_x = (a, b, z), C_y = (a, b).
    def q(f: Fraction) -> Any:
        return z3.Q(f.numerator, f.denominator)

    return z3.And(
        u.x[0],
        u.x[1],
        u.x[2],
        u.y[0],
        u.y[1],
        z3.Not(u.y[2]),
        *[u.v[i] == q(ISSUE_VALUES[i]) for i in range(3)],
        u.tol == q(ISSUE_TOL),
    )


def check_issue_instance() -> Check:
    """The issue's values 0, 6e-10, 1.2e-9, tol 1e-9: old rule breaks C9, tie classes do not."""
    u = Universe.make(3)
    old, _ = _solve(z3.And(_issue_instance(u), c9_counterexample(u, per_set_rule)))
    new, _ = _solve(z3.And(_issue_instance(u), c9_counterexample(u, tie_class_rule)))
    return check_true(
        "issue instance (0, 6e-10, 1.2e-9; tol 1e-9; C_x = (a,b,z), C_y = (a,b))",
        "z3 with the values fixed exactly (rationals): per-set rule sat, tie-class rule unsat",
        old == z3.sat and new == z3.unsat,
        f"per-set rule: {old} (choices differ); tie classes: {new}",
    )


def check_c7_tie_classes() -> Check:
    """C7 with tie classes: strictly worst in C_R with |C_R|, |C_H| ≥ 2 ⇒ B3 (n ≤ 5)."""
    answers, controls = [], []
    for n in range(2, MAX_UNIVERSE + 1):
        answer, _ = _solve(c7_counterexample(Universe.make(n)))
        control, _ = _solve(c7_counterexample(Universe.make(n), negate=False))
        answers.append(str(answer))
        controls.append(str(control))
    # n = 2 cannot hold |C_R|, |C_H| ≥ 2 with C_R ≠ C_H, so its control is unsat; n ≥ 3 is sat.
    return check_true(
        "C7 with tie classes: c_H strictly worst in C_R, |C_R| ≥ 2, |C_H| ≥ 2 ⇒ B3",
        f"z3: premises ∧ not B3, real values and real tol ≥ 0, n = 2..{MAX_UNIVERSE}",
        all(a == "unsat" for a in answers) and all(c == "sat" for c in controls[1:]),
        f"z3 answers for n = 2..{MAX_UNIVERSE}: {answers}; premises ∧ B3: {controls}",
    )


ENCODING_SIZES = (1, 2, 3)
"""Universe sizes on which the encoding is evaluated against the package (every set pair)."""
ENCODING_TOL = Fraction(1)
ENCODING_GRID = (Fraction(0), Fraction(1, 2), Fraction(3, 2), Fraction(3))
"""Values with gaps below, at and above ``tol = 1`` and a chain (0, 1/2, 3/2); dyadic, so exact."""


def encoding_terms(u: Universe) -> list[Any]:
    """The encoding's judgements for C_R = x, C_H = y, in a fixed order.

    ``higher(j, i)`` for every ``(j, i)``, the optimal human's ``picks``, ``attains`` for every
    choice, and "the code is B3".
    """
    n = u.n
    pick = picks(u, u.y, u.x, tie_class_rule)
    inside = z3.Or(*[z3.And(pick[i], u.x[i]) for i in range(n)])
    return [
        *[u.higher(j, i) for j in range(n) for i in range(n)],
        *pick,
        *[attains(u, i) for i in range(n)],
        z3.And(inside, is_b3(u, u.x, u.y)),
    ]


def package_terms(
    n: int, robot: Sequence[int], human: Sequence[int], v: Sequence[Fraction], tol: Fraction
) -> tuple[list[bool], list[bool]]:
    """The package's answers to `encoding_terms`, and which of them are compared.

    ``higher(j, i)`` is compared only for ``i, j`` in the union (elsewhere the encoding leaves it
    unconstrained); the package's tie classes (`tie_classes`) and `classify` give the rest.
    """
    from csmisspec_theory.core.choices import classify, tie_classes

    union = sorted(set(robot) | set(human))
    level = dict(zip(union, tie_classes([float(v[c]) for c in union], float(tol)), strict=True))
    result = classify(robot, human, {i: float(x) for i, x in enumerate(v)}, tol=float(tol))
    higher = [j in level and i in level and level[j] < level[i] for j in range(n) for i in range(n)]
    compared = [j in level and i in level for j in range(n) for i in range(n)]
    answers = [
        *higher,
        *[i == result.human_choice for i in range(n)],
        *[level.get(i) == 0 for i in range(n)],
        str(result.code) == "B3",
    ]
    return answers, compared + [True] * (2 * n + 1)


def _encoding_cases() -> list[tuple[Fraction, int, tuple[Fraction, ...]]]:
    cases = []
    for n in ENCODING_SIZES:
        cases += [(Fraction(0), n, tuple(map(Fraction, w))) for w in weak_orderings(n)]
        cases += [(ENCODING_TOL, n, w) for w in itertools.product(ENCODING_GRID, repeat=n)]
    return cases


def check_encoding_matches_package() -> Check:
    """The z3 encoding of the tie rule says what the package's classifier computes (n ≤ 3)."""
    packed: dict[int, tuple[Universe, Any, int]] = {}
    for n in ENCODING_SIZES:
        u = Universe.make(n)
        terms = encoding_terms(u)
        bits = z3.Sum([z3.If(t, z3.IntVal(2**k), z3.IntVal(0)) for k, t in enumerate(terms)])
        packed[n] = (u, bits, len(terms))
    checked, mismatches = 0, []
    for tol, n, w in _encoding_cases():
        u, bits, width = packed[n]
        subsets = [s for k in range(1, n + 1) for s in itertools.combinations(range(n), k)]
        for robot in subsets:
            for human in subsets:
                pairs = [(u.x[i], z3.BoolVal(i in robot)) for i in range(n)]
                pairs += [(u.y[i], z3.BoolVal(i in human)) for i in range(n)]
                pairs += [(u.v[i], z3.Q(x.numerator, x.denominator)) for i, x in enumerate(w)]
                pairs += [(u.tol, z3.Q(tol.numerator, tol.denominator))]
                value = z3.simplify(z3.substitute(bits, *pairs)).as_long()
                said = [bool(value >> k & 1) for k in range(width)]
                expected, compared = package_terms(n, robot, human, w, tol)
                checked += 1
                if any(c and a != b for a, b, c in zip(said, expected, compared, strict=True)):
                    mismatches.append(
                        f"tol = {tol}, v = {[str(x) for x in w]}, C_R = {robot}, C_H = {human}"
                    )
    return check_true(
        "the z3 encoding (higher, picks, attains, B3) agrees with the package's rule",
        f"z3 substitute/simplify vs tie_classes and classify, n = 1..{max(ENCODING_SIZES)}, "
        f"tol = 0 (weak orderings) and tol = {ENCODING_TOL} (values in {{0, 1/2, 3/2, 3}})",
        not mismatches,
        f"{checked} cases; disagreements: {len(mismatches)}"
        + (f", first: {'; '.join(mismatches[:3])}" if mismatches else ""),
    )


BOUNDS = f"universes of n ≤ {MAX_UNIVERSE} elements (z3, all real values, real tol ≥ 0)"
EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (check_c9_tie_classes, f"checked exhaustively within {BOUNDS}"),
    (check_c9_per_set_counterexample, "instance certificate (z3 model, n = 3)"),
    (check_issue_instance, "instance certificate (the issue's values)"),
    (check_c7_tie_classes, f"checked exhaustively within {BOUNDS}"),
    (
        check_encoding_matches_package,
        "checked exhaustively within universes of n ≤ 3 elements (the encoding vs the package: "
        "every set pair, weak orderings at tol = 0, values in {0, 1/2, 3/2, 3} at tol = 1)",
    ),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; without z3, one skipped check per result."""
    if z3 is None:
        why = "z3-solver is not installed (pip install 'z3-solver>=4.12')"
        return [skipped((fn.__doc__ or "").splitlines()[0], "z3", why) for fn, _ in EVIDENCE]
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def _run(check: Callable[[], Check]) -> None:
    import pytest

    if z3 is None:
        pytest.skip("z3-solver is not installed")
    result = check()
    assert result.passed, result.detail


def test_c9_tie_classes() -> None:
    _run(check_c9_tie_classes)


def test_c9_per_set_counterexample() -> None:
    _run(check_c9_per_set_counterexample)


def test_issue_instance() -> None:
    _run(check_issue_instance)


def test_c7_tie_classes() -> None:
    _run(check_c7_tie_classes)


def test_encoding_matches_package() -> None:
    _run(check_encoding_matches_package)


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
