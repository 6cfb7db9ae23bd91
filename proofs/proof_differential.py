"""The package's classifier and optimal human agree with the Coq definitions the proofs are about.

Run: ``python -m csmisspec_theory.proofs.proof_differential`` (or ``pytest proofs``). See
``proof_differential.md``. The Coq side is ``classify`` and ``hchoice`` of
``proofs/coq/Classification.v`` with the comparison ``ge_tie`` of ``proofs/coq/TieClasses.v``
(SPEC §2.2's tie classes over the union), evaluated by ``vm_compute`` against the build of
`proof_coq.project_build`; the package side is ``csmisspec_theory.core.choices.classify``. Every
case up to the stated sizes is compared: the optimal human's choice, its code, and the code of
every explicit choice from ``C_H``. Without ``coqc`` every check is skipped.
"""

from __future__ import annotations

import itertools
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Protocol

try:
    from . import proof_coq
    from ._common import (
        Check,
        check_true,
        labelled,
        nonempty_subsets,
        report,
        skipped,
        weak_orderings,
    )
except ImportError:  # run as a script: python proofs/proof_differential.py
    # _common is top-level only then; mypy checks the package import above
    import proof_coq  # type: ignore[no-redef, import-not-found]
    from _common import (  # type: ignore[no-redef, import-not-found]
        Check,
        check_true,
        labelled,
        nonempty_subsets,
        report,
        skipped,
        weak_orderings,
    )

RESULT = (
    "The package's classify and optimal human compute the Coq definitions the theorems are about"
)
METHOD = "Coq vm_compute of classify/hchoice/ge_tie vs csmisspec_theory.classify, every case"

CODES: tuple[str, ...] = (
    "DETECTABLE",
    "EXACT",
    "A1",
    "A2",
    "A3",
    "B1",
    "B2",
    "B3",
    "UNCLASSIFIED",
    "INVALID",
)
"""The codes by their number on both sides (``code_nat`` of the generated Coq file)."""

EXACT_SIZES = (1, 2, 3, 4)
"""Universe sizes of the tol = 0 comparison: every weak ordering of the values."""

NEAR_TIE_SIZES = (1, 2, 3)
"""Universe sizes of the tol > 0 comparison: every valuation on `NEAR_TIE_GRID`."""

NEAR_TIE_TOL = Fraction(1)
NEAR_TIE_GRID: tuple[Fraction, ...] = (Fraction(0), Fraction(1, 2), Fraction(3, 2), Fraction(3))
"""Values whose gaps are below (1/2), at (1) and above (3/2, 5/2, 3) ``tol = 1``; 0, 1/2, 3/2 is a
chain (one class though 3/2 apart). Dyadic, so the package's floats are exact."""

PRELUDE = """From Coq Require Import List QArith.
From CsmisspecProofs Require Import Classification TieClasses.
Import ListNotations.
Definition code_nat (c : code) : nat :=
  match c with
  | DETECTABLE => 0 | EXACT => 1 | A D1 => 2 | A D2 => 3 | A D3 => 4
  | B D1 => 5 | B D2 => 6 | B D3 => 7 | UNCLASSIFIED => 8 | INVALID => 9
  end%nat.
Definition run_case (tol : Q) (v : list Q) (R H : list nat) : list nat :=
  let ge := ge_tie (fun i => nth i v 0) tol R H in
  let cl := fun c => code_nat (classify nat Nat.eq_dec ge R H c) in
  match hchoice nat Nat.eq_dec ge R H with
  | Some c => c :: cl c :: map cl H
  | None => (99 :: 99 :: map cl H)%nat
  end.
Definition run (tol : Q) (v : list Q) (subsets : list (list nat)) : list nat :=
  flat_map (fun R => flat_map (fun H => run_case tol v R H) subsets) subsets.
"""
"""The generated file's definitions: per valuation, for each (C_R, C_H) in the order of the
subsets: the optimal human's choice, its code, then the code of each explicit choice of C_H."""


class Runner(Protocol):
    """Compiles an extra Coq file against a build (`proof_coq.Build.run`)."""

    def run(self, name: str, source: str) -> object:
        """Compile ``source`` as ``name`` next to the build; the completed process."""
        ...


@dataclass(frozen=True)
class Setting:
    """One comparison: a tolerance and the valuations of each universe size.

    Attributes:
        tol: The tie tolerance.
        valuations: For each universe size ``n``, the reward vectors ``v`` (``v[i]`` of choice i).
    """

    tol: Fraction
    valuations: dict[int, tuple[tuple[Fraction, ...], ...]]

    def cases(self) -> int:
        """How many classifications are compared (optimal human and every explicit choice)."""
        total = 0
        for n, values in self.valuations.items():
            subsets = nonempty_subsets(n)
            total += len(values) * len(subsets) * sum(1 + len(h) for h in subsets)
        return total


def exact_setting() -> Setting:
    """At tol = 0, every weak ordering of ``n`` ∈ `EXACT_SIZES` values."""
    return Setting(
        Fraction(0),
        {n: tuple(tuple(Fraction(x) for x in v) for v in weak_orderings(n)) for n in EXACT_SIZES},
    )


def near_tie_setting() -> Setting:
    """At tol = 1, every valuation on `NEAR_TIE_GRID` of ``n`` ∈ `NEAR_TIE_SIZES` choices."""
    return Setting(
        NEAR_TIE_TOL,
        {n: tuple(itertools.product(NEAR_TIE_GRID, repeat=n)) for n in NEAR_TIE_SIZES},
    )


def _q(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else f"({x.numerator}#{x.denominator})"


def _nat_list(xs: Sequence[int]) -> str:
    return "[" + "; ".join(f"{x}%nat" for x in xs) + "]"


def coq_source(setting: Setting) -> str:
    """The Coq file that evaluates every case of ``setting`` (one ``Eval`` per valuation)."""
    out = [PRELUDE]
    for n, values in setting.valuations.items():
        subsets = "[" + "; ".join(_nat_list(s) for s in nonempty_subsets(n)) + "]"
        out.append(f"Definition subsets{n} : list (list nat) := {subsets}.")
        for v in values:
            vec = "[" + "; ".join(_q(x) for x in v) + "]"
            out.append(f"Eval vm_compute in (run {_q(setting.tol)} {vec} subsets{n}).")
    return "\n".join(out) + "\n"


def coq_answers(build: Runner, setting: Setting) -> list[list[int]]:
    """Coq's answers: one list of numbers per valuation, in the order of ``setting``.

    Raises:
        RuntimeError: If the generated file does not compile against ``build``.
    """
    proc = build.run("Differential.v", coq_source(setting))
    stdout = str(getattr(proc, "stdout", ""))
    if getattr(proc, "returncode", 1) != 0:
        message = " ".join((stdout + str(getattr(proc, "stderr", ""))).strip().splitlines()[-4:])
        raise RuntimeError(f"Differential.v did not compile: {message}")
    blocks = stdout.split(": list nat")[:-1]
    return [[int(x) for x in re.findall(r"\d+", block.split("=", 1)[-1])] for block in blocks]


def package_answers(setting: Setting) -> Iterator[tuple[str, list[int]]]:
    """The package's answers in the same layout: ``(description, numbers)`` per valuation."""
    from csmisspec_theory.core.choices import classify

    tol = float(setting.tol)
    for n, values in setting.valuations.items():
        subsets = nonempty_subsets(n)
        for v in values:
            reward = {i: float(x) for i, x in enumerate(v)}
            row: list[int] = []
            for robot in subsets:
                for human in subsets:
                    optimal = classify(robot, human, reward, tol=tol)
                    row += [optimal.human_choice, CODES.index(str(optimal.code))]
                    for c in human:
                        explicit = classify(robot, human, reward, human_choice=c, tol=tol)
                        row.append(CODES.index(str(explicit.code)))
            yield f"n = {n}, v = {[str(x) for x in v]}, tol = {setting.tol}", row


def _first_difference(
    n: int, coq: Sequence[int], package: Sequence[int]
) -> tuple[tuple[int, ...], tuple[int, ...], str] | None:
    """The first (C_R, C_H) where the two rows differ, with what each side said."""
    subsets = nonempty_subsets(n)
    at = 0
    for robot in subsets:
        for human in subsets:
            width = 2 + len(human)
            a, b = list(coq[at : at + width]), list(package[at : at + width])
            if a != b:
                return robot, human, f"Coq {_describe(a)} vs package {_describe(b)}"
            at += width
    return None


def _describe(row: Sequence[int]) -> str:
    if len(row) < 2:
        return str(list(row))
    codes = [CODES[c] if c < len(CODES) else str(c) for c in row[1:]]
    return f"(choice {row[0]}, optimal {codes[0]}, explicit {codes[1:]})"


def compare(build: Runner, setting: Setting) -> tuple[bool, str]:
    """Run both sides on every case of ``setting``; ``(agree, detail)``."""
    coq = coq_answers(build, setting)
    rows = list(package_answers(setting))
    sizes = [n for n, values in setting.valuations.items() for _ in values]
    mismatches = []
    if len(coq) != len(rows):
        return False, f"Coq returned {len(coq)} rows for {len(rows)} valuations"
    for n, (label, package), answer in zip(sizes, rows, coq, strict=True):
        if answer != package:
            where = _first_difference(n, answer, package)
            if where is not None:
                robot, human, said = where
                mismatches.append(f"{label}, C_R = {list(robot)}, C_H = {list(human)}: {said}")
            else:
                mismatches.append(f"{label}: rows of different lengths")
    detail = f"{setting.cases()} cases over {len(rows)} valuations"
    if mismatches:
        shown = "; ".join(mismatches[:3])
        return False, f"{detail}; {len(mismatches)} valuations disagree, first: {shown}"
    return True, f"{detail}: all agree"


def _check(name: str, method: str, setting: Callable[[], Setting]) -> Check:
    agree, detail = compare(proof_coq.project_build(), setting())
    return check_true(name, method, agree, detail)


def check_exact() -> Check:
    """At tol = 0, Coq's classify/hchoice and the package agree on every case, n ≤ 4."""
    return _check(
        "tol = 0: Coq's classify/hchoice = the package's code and choice on every case",
        f"vm_compute vs csmisspec_theory.classify, weak orderings, n = 1..{max(EXACT_SIZES)}",
        exact_setting,
    )


def check_near_ties() -> Check:
    """At tol = 1 with chained near-ties, Coq and the package agree on every case, n ≤ 3."""
    grid = ", ".join(str(x) for x in NEAR_TIE_GRID)
    return _check(
        "tol > 0, chained near-ties: Coq's SPEC §2.2 tie classes = the package's on every case",
        f"vm_compute vs csmisspec_theory.classify, values in {{{grid}}}, tol = {NEAR_TIE_TOL}",
        near_tie_setting,
    )


EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (
        check_exact,
        "checked exhaustively within universes of n ≤ 4 elements at tol = 0 "
        f"({exact_setting().cases()} cases: every weak ordering, set pair and choice)",
    ),
    (
        check_near_ties,
        "checked exhaustively within universes of n ≤ 3 elements at tol = 1 "
        f"({near_tie_setting().cases()} cases: values in {{0, 1/2, 3/2, 3}}, every set pair "
        "and choice)",
    ),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; without coqc, one skipped check per result."""
    if proof_coq.coqc_path() is None:
        why = "coqc not found on PATH; apt-get install -y coq"
        return [skipped((fn.__doc__ or "").splitlines()[0], "coqc", why) for fn, _ in EVIDENCE]
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def test_settings_cover_the_stated_cases() -> None:
    assert exact_setting().cases() == 54669
    assert near_tie_setting().cases() == 8856
    assert coq_source(near_tie_setting()).count("Eval vm_compute") == 4 + 16 + 64


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
