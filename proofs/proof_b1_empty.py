r"""Class B1 is empty: C_R ⊊ C_H leaves nothing in C_R \ C_H to hold the optimum.

Run: ``python -m csmisspec_theory.proofs.proof_b1_empty`` (or ``pytest proofs``). See
``proof_b1_empty.md`` for the statement, the assumptions and the proof.
"""

from __future__ import annotations

import itertools
import sys
from collections import Counter
from collections.abc import Callable

import sympy as sp

try:
    from ._common import Check, all_tuples, check_true, classify, labelled, report, skipped
except ImportError:  # run as a script: python proofs/proof_b1_empty.py
    # _common is top-level only then; mypy checks the package import above
    from _common import Check, all_tuples, check_true, classify, labelled, report, skipped  # type: ignore[no-redef, import-not-found]

RESULT = "B1 is empty: no tuple with C_R ⊊ C_H has its optimum only in C_R \\ C_H"
METHOD = (
    "sympy SAT (propositional), Venn-region patterns, finite models n ≤ 4, Coq b1_empty (all sizes)"
)

SAT_UNIVERSE = 6
ENUM_UNIVERSE = 4
REGIONS = ("R∩H", "R\\H", "H\\R")


def check_sat() -> Check:
    r"""Propositional: strict subset ∧ optimum attained in C_R \ C_H is unsatisfiable (n ≤ 6)."""
    results, controls = [], []
    for n in range(1, SAT_UNIVERSE + 1):
        r = sp.symbols(f"r0:{n}")  # element i ∈ C_R
        h = sp.symbols(f"h0:{n}")  # element i ∈ C_H
        o = sp.symbols(f"o0:{n}")  # element i attains v*
        strict_subset = sp.And(
            *[sp.Implies(r[i], h[i]) for i in range(n)],
            sp.Or(*[sp.And(h[i], sp.Not(r[i])) for i in range(n)]),
        )
        robot_only = sp.Or(*[sp.And(o[i], r[i], sp.Not(h[i])) for i in range(n)])
        results.append(sp.satisfiable(sp.And(strict_subset, robot_only)) is False)
        strict_superset = sp.And(
            *[sp.Implies(h[i], r[i]) for i in range(n)],
            sp.Or(*[sp.And(r[i], sp.Not(h[i])) for i in range(n)]),
        )
        controls.append(bool(sp.satisfiable(sp.And(strict_superset, robot_only))))
    return check_true(
        "C_R ⊊ C_H ∧ (some element of C_R \\ C_H attains v*) is unsatisfiable",
        f"sympy satisfiable over universes 1..{SAT_UNIVERSE}; control: B2 (C_R ⊋ C_H) satisfiable",
        all(results) and all(controls[1:]),
        f"unsatisfiable: {results}; superset control satisfiable: {controls}",
    )


def _region_relation(occupied: dict[str, bool]) -> str:
    """The SPEC §2.2 relation, from which Venn regions are non-empty."""
    both, robot_only, human_only = (occupied[k] for k in REGIONS)
    if not robot_only and not human_only:
        return "EQUAL"
    if not robot_only:
        return "SUBSET"
    if not human_only:
        return "SUPERSET"
    return "INTERSECTING" if both else "DISJOINT"


def _region_location(attains: dict[str, bool]) -> str:
    """The SPEC §2.2 location, from which Venn regions contain an element attaining v*."""
    if attains["R∩H"]:
        return "BOTH"
    if attains["R\\H"]:
        return "ROBOT_ONLY"
    return "HUMAN_ONLY"


def check_venn_regions() -> Check:
    """All region patterns (any universe): SUBSET never occurs with ROBOT_ONLY."""
    seen: Counter[tuple[str, str]] = Counter()
    for occ in itertools.product([False, True], repeat=3):
        occupied = dict(zip(REGIONS, occ, strict=True))
        if not (occupied["R∩H"] or occupied["R\\H"]) or not (occupied["R∩H"] or occupied["H\\R"]):
            continue  # C_R and C_H are non-empty
        for att in itertools.product([False, True], repeat=3):
            attains = dict(zip(REGIONS, att, strict=True))
            if not any(att) or any(a and not o for a, o in zip(att, occ, strict=True)):
                continue  # v* is attained somewhere, and only in occupied regions
            seen[_region_relation(occupied), _region_location(attains)] += 1
    combos = sorted(seen)
    return check_true(
        "every set configuration: relation SUBSET never meets location ROBOT_ONLY",
        "enumeration of Venn-region occupancy × optimum location (covers every universe)",
        ("SUBSET", "ROBOT_ONLY") not in seen and ("SUPERSET", "ROBOT_ONLY") in seen,
        f"(relation, location) pairs that occur: {combos}",
    )


def check_finite_models() -> Check:
    """Finite models: no B1 for the optimal human nor for any explicit c_H ∈ C_H (n ≤ 4)."""
    codes: Counter[str] = Counter()
    explicit: Counter[str] = Counter()
    tuples = 0
    for _n in range(1, ENUM_UNIVERSE + 1):
        for v, robot, human in all_tuples(_n):
            tuples += 1
            codes[classify(robot, human, v)] += 1
            if set(robot) < set(human):
                for c in human:
                    explicit[classify(robot, human, v, human_choice=c)] += 1
    return check_true(
        "no tuple is B1, optimal human or any explicit choice from C_H",
        f"naive SPEC §2.2 classifier, all weak orderings × set pairs, universes 1..{ENUM_UNIVERSE}",
        "B1" not in codes and "B1" not in explicit and "A1" in codes,
        f"{tuples} tuples, codes {dict(sorted(codes.items()))}; C_R ⊊ C_H with every explicit "
        f"c_H: {dict(sorted(explicit.items()))}",
    )


COQ_EVIDENCE = "proved for all sizes (Coq, proofs/coq/Classification.v b1_empty, statement pinned)"


def check_coq() -> Check:
    """Every size: Coq's ``b1_empty`` (classify R H c ≠ B D1 for all lists), as pinned."""
    try:
        from . import proof_coq
    except ImportError:  # run as a script
        import proof_coq  # type: ignore[no-redef, import-not-found]

    name = "every size: Coq's b1_empty, classify R H c ≠ B1 for all R, H, c"
    if proof_coq.coqc_path() is None:
        return skipped(name, "coqc", "coqc not found on PATH; apt-get install -y coq")
    build = proof_coq.project_build()
    run = build.runs["Classification.v"]
    statement = build.statements["b1_empty"]
    return check_true(
        name,
        "coqc Classification.v, Print Assumptions, Check against Statements.v",
        run.ok and not run.nonstandard_axioms and not statement,
        f"compiled: {run.ok}; axioms: {sorted(run.axioms) or 'none'}; "
        f"statement: {statement or 'as pinned'}",
    )


EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (check_sat, "checked exhaustively within universes of n ≤ 6 elements (propositional SAT)"),
    (
        check_venn_regions,
        "checked exhaustively within the 2³ × 2³ Venn-region patterns (occupancy × optimum "
        "location; that every tuple has one is argued in the .md, and proved by check_coq)",
    ),
    (check_coq, COQ_EVIDENCE),
    (
        check_finite_models,
        "checked exhaustively within universes of n ≤ 4 elements (all weak orderings × set pairs)",
    ),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; a check that raises is reported as failed."""
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def test_sat() -> None:
    check = check_sat()
    assert check.passed, check.detail


def test_venn_regions() -> None:
    check = check_venn_regions()
    assert check.passed, check.detail


def test_finite_models() -> None:
    check = check_finite_models()
    assert check.passed, check.detail


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
