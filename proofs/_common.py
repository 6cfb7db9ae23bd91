"""Shared pieces of the proof modules: `Check`, exact checks, reporting, a naive classifier.

The classifier is a standalone transcription of the SPEC §2.2 rules.

The transcription is deliberately independent of the package's classifier: it is written from
the SPEC's wording, with Python sets and lists and exact (integer or rational) rewards, so that
the proofs and the package form two oracles for the same definitions.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass, replace
from functools import cache
from typing import Any, Protocol, TypeVar

import sympy as sp

__all__ = [
    "EVIDENCE_KINDS",
    "Check",
    "check_equal",
    "check_nonnegative",
    "check_true",
    "classify",
    "evidence_kind",
    "labelled",
    "location",
    "nonempty_subsets",
    "nonnegative_certificate",
    "optimal_human_choice",
    "relation",
    "report",
    "skipped",
    "weak_orderings",
]


EVIDENCE_KINDS: tuple[str, ...] = (
    "proved for all sizes",
    "checked exhaustively within",
    "instance certificate",
    "skipped",
)
"""The kinds of evidence a `Check` can carry, strongest first (see `evidence_kind`).

* ``"proved for all sizes (<how>)"``: a proof that covers every finite size (a Coq theorem, or
  a symbolic identity whose symbols stand for whole sets);
* ``"checked exhaustively within <bounds>"``: every case (or every value, symbolically) up to
  the stated sizes;
* ``"instance certificate"`` (optionally ``"(<what>)"``): exact on given examples or worlds;
* ``"skipped (<why>)"``: not run (a tool is missing); neither a pass nor a failure.
"""

_EVIDENCE_PATTERNS: dict[str, re.Pattern[str]] = {
    "proved for all sizes": re.compile(r"proved for all sizes \(.+\)"),
    "checked exhaustively within": re.compile(r"checked exhaustively within \S.*"),
    "instance certificate": re.compile(r"instance certificate( \(.+\))?"),
    "skipped": re.compile(r"skipped \(.+\)"),
}


def evidence_kind(evidence: str) -> str | None:
    """The kind of an evidence label (one of `EVIDENCE_KINDS`), or ``None`` if it is not valid.

    Example:
        >>> evidence_kind("checked exhaustively within n ≤ 4")
        'checked exhaustively within'
        >>> evidence_kind("looks fine") is None
        True
    """
    for kind, pattern in _EVIDENCE_PATTERNS.items():
        if pattern.fullmatch(evidence):
            return kind
    return None


@dataclass(frozen=True)
class Check:
    """The outcome of one machine-checked step of a proof.

    Attributes:
        name: What is established, in one line.
        method: How it is established (e.g. "sympy cancel", "enumeration").
        passed: Whether the check succeeded (``False`` for a skipped check, see ``status``).
        detail: Evidence: the residual expression, the number of cases, a counterexample.
        evidence: How far the result is established, one of the `EVIDENCE_KINDS` with its
            parenthesis or bounds, e.g. ``"checked exhaustively within n ≤ 4"``. Empty means
            unlabelled; `labelled` attaches the label, and every module's ``verify()`` labels
            all of its checks.
    """

    name: str
    method: str
    passed: bool
    detail: str
    evidence: str = ""

    @property
    def skipped(self) -> bool:
        """True when the check was not run (its evidence is ``"skipped (...)"``)."""
        return evidence_kind(self.evidence) == "skipped"

    @property
    def status(self) -> str:
        """``"PASSED"``, ``"FAILED"`` or ``"SKIPPED"``; a skip is neither a pass nor a failure."""
        if self.skipped:
            return "SKIPPED"
        return "PASSED" if self.passed else "FAILED"


def skipped(name: str, method: str, why: str) -> Check:
    """A `Check` that was not run, because ``why`` (e.g. "coqc not found on PATH")."""
    return Check(name, method, False, f"not run: {why}", f"skipped ({why})")


def labelled(evidence: str, check: Callable[[], Check]) -> Check:
    """Run ``check()`` and attach ``evidence``; an exception becomes a FAILED `Check`.

    A proof step that raises (a NaN comparison, a sympy ``PolynomialError``, a broken import)
    is reported as failed, with the exception's one-line message, instead of aborting the
    whole run.

    Args:
        evidence: The evidence label (validated by `evidence_kind`).
        check: A zero-argument function returning a `Check`.

    Returns:
        The check with its ``evidence`` set (an already "skipped" label is kept).

    Raises:
        ValueError: If ``evidence`` is not a valid label (a programming error).
    """
    if evidence_kind(evidence) is None:
        raise ValueError(f"evidence={evidence!r} is not a valid evidence label")
    fallback: str = getattr(check, "__name__", "check")
    name = (check.__doc__ or fallback).strip().splitlines()[0]
    try:
        result = check()
    except Exception as exc:
        message = (str(exc).strip().splitlines() or [""])[0]
        return Check(
            name,
            getattr(check, "__name__", "check"),
            False,
            f"raised {type(exc).__name__}: {message}",
            evidence,
        )
    if result.skipped:
        return result
    return replace(result, evidence=evidence)


# --------------------------------------------------------------------------------------------
# Exact checks
# --------------------------------------------------------------------------------------------


def check_equal(
    name: str,
    expr: sp.Expr,
    expected: sp.Expr | int,
    simplifier: Callable[[sp.Expr], sp.Expr] = sp.cancel,
    *,
    method: str | None = None,
) -> Check:
    """Check that ``simplifier(expr - expected)`` is *structurally* the integer 0.

    Nothing is counted as proved unless the targeted simplification returns exactly ``0``; a
    residual that sympy merely fails to simplify makes the check fail (it never passes silently).

    Args:
        name: What the identity establishes.
        expr: The left-hand side.
        expected: The exact right-hand side.
        simplifier: A targeted simplification (``cancel``, ``expand``, ``together`` ...).
        method: The method label; defaults to ``"sympy <simplifier name>"``.

    Returns:
        The check, with the residual in ``detail``.
    """
    residual = simplifier(sp.sympify(expr) - sp.sympify(expected))
    label = method or f"sympy {getattr(simplifier, '__name__', 'simplification')}"
    passed = residual == sp.Integer(0)
    return Check(name, label, passed, f"residual = {residual}")


def check_true(name: str, method: str, passed: bool, detail: str) -> Check:
    """Wrap a boolean result (an enumeration, a SAT answer) as a `Check`."""
    return Check(name, method, bool(passed), detail)


def nonnegative_certificate(
    expr: sp.Expr, variables: Sequence[sp.Symbol], *, strict: bool = False
) -> tuple[bool, str]:
    """Certify ``expr >= 0`` (``expr > 0`` when ``strict``) wherever every variable is positive.

    The expression is brought to one fraction with `sympy.together`; numerator and denominator
    are expanded into polynomials in ``variables``. If every coefficient of both is a
    non-negative number and the denominator is not the zero polynomial, then on the open
    positive orthant the denominator is strictly positive and the numerator non-negative, so the
    expression is non-negative; with ``strict`` the numerator must also be non-zero, hence
    strictly positive there. The certificate is sufficient, not necessary: ``False`` means "not
    certified", never "negative".

    Args:
        expr: A rational function of ``variables`` (other symbols must not occur).
        variables: The symbols ranging over ``(0, ∞)``.
        strict: Certify strict positivity.

    Returns:
        ``(certified, detail)``.
    """
    num, den = sp.fraction(sp.together(sp.sympify(expr)))
    num_poly = sp.Poly(sp.expand(num), *variables)
    den_poly = sp.Poly(sp.expand(den), *variables)
    coeffs_ok = all(
        c.is_number and c.is_nonnegative for c in (*num_poly.coeffs(), *den_poly.coeffs())
    )
    den_ok = not den_poly.is_zero
    num_ok = not num_poly.is_zero or not strict
    detail = (
        f"numerator: {len(num_poly.terms())} terms, denominator: {len(den_poly.terms())} terms, "
        f"all coefficients >= 0: {coeffs_ok}"
    )
    if strict:
        detail += f", numerator non-zero: {not num_poly.is_zero}"
    return bool(coeffs_ok and den_ok and num_ok), detail


def check_nonnegative(
    name: str,
    expr: sp.Expr,
    variables: Sequence[sp.Symbol],
    *,
    strict: bool = False,
    method: str | None = None,
) -> Check:
    """A `Check` that ``expr >= 0`` (``> 0`` if ``strict``) for positive variables (see above)."""
    ok, detail = nonnegative_certificate(expr, variables, strict=strict)
    return Check(name, method or "together + non-negative-coefficient certificate", ok, detail)


# --------------------------------------------------------------------------------------------
# Reporting
# --------------------------------------------------------------------------------------------


def report(result: str, method: str, checks: Sequence[Check]) -> int:
    """Print what a proof module established and return a process exit code.

    Args:
        result: The module's ``RESULT``.
        method: The module's ``METHOD``.
        checks: The outcome of its ``verify()``.

    Returns:
        ``0`` when no check failed (skipped checks are not failures), ``1`` otherwise.
    """
    print(f"{result}\n  method: {method}")
    for check in checks:
        mark = {"PASSED": "PASS", "FAILED": "FAIL", "SKIPPED": "SKIP"}[check.status]
        print(f"  [{mark}] {check.name}\n         ({check.method}) {check.detail}")
        if check.evidence:
            print(f"         evidence: {check.evidence}")
    failed = [c for c in checks if c.status == "FAILED"]
    n_skipped = sum(c.skipped for c in checks)
    verdict = "ESTABLISHED" if not failed else f"NOT ESTABLISHED ({len(failed)} failed)"
    if n_skipped:
        verdict += f", {n_skipped} skipped"
    print(f"  {len(checks) - len(failed) - n_skipped}/{len(checks)} checks passed: {verdict}")
    return 0 if not failed else 1


# --------------------------------------------------------------------------------------------
# Finite models: universes, subsets, weak orderings
# --------------------------------------------------------------------------------------------


@cache
def nonempty_subsets(n: int) -> tuple[tuple[int, ...], ...]:
    """All non-empty subsets of the universe ``0..n-1``, each listed in master order (ascending)."""
    return tuple(subset for k in range(1, n + 1) for subset in itertools.combinations(range(n), k))


@cache
def weak_orderings(n: int) -> tuple[tuple[int, ...], ...]:
    """All weak orderings (total preorders, i.e. rankings with ties) of ``n`` elements.

    Each is a reward vector ``v`` with values in ``0..k-1`` taking every value in that range
    (k the number of levels), so every pattern of ties and strict preferences occurs exactly
    once. There are Fubini-many: 1, 3, 13, 75, 541 for n = 1..5.
    """
    out = []
    for values in itertools.product(range(n), repeat=n):
        if set(values) == set(range(max(values) + 1)):
            out.append(values)
    return tuple(out)


# --------------------------------------------------------------------------------------------
# Naive transcription of SPEC §2.2 (tol = 0, exact rewards)
# --------------------------------------------------------------------------------------------

_C = TypeVar("_C", bound=Hashable)
_C_contra = TypeVar("_C_contra", contravariant=True)


class RewardValue(Protocol):
    """A reward value (an int, a Fraction, a sympy number): ordered by ``<`` and ``>=``."""

    def __lt__(self, other: Any, /) -> bool: ...

    def __ge__(self, other: Any, /) -> bool: ...


class Reward(Protocol[_C_contra]):
    """A reward ``v``: ``v[c]`` is the value of choice ``c``.

    A mapping from the choices, or a sequence indexed by the universe ``0..n-1``.
    """

    def __getitem__(self, choice: _C_contra, /) -> RewardValue: ...


def _value(v: Reward[_C], c: _C) -> RewardValue:
    return v[c]


def optimal_human_choice(robot: Iterable[_C], human: Sequence[_C], v: Reward[_C]) -> _C:
    """The optimal human's choice of SPEC §2.2.

    A maximiser of ``v`` over ``human``, preferring, among tied maximisers, one also in
    ``robot``, then the first in the order of ``human``.
    """
    robot_set = set(robot)
    best = max(_value(v, c) for c in human)
    maximisers = [c for c in human if _value(v, c) >= best]
    in_robot = [c for c in maximisers if c in robot_set]
    return (in_robot or maximisers)[0]


def relation(robot: Iterable[Hashable], human: Iterable[Hashable]) -> str:
    """SPEC §2.2 relation of ``C_R`` to ``C_H``: EQUAL, SUBSET, SUPERSET, INTERSECTING, DISJOINT."""
    r, h = set(robot), set(human)
    if r == h:
        return "EQUAL"
    if r < h:
        return "SUBSET"
    if r > h:
        return "SUPERSET"
    if r & h:
        return "INTERSECTING"
    return "DISJOINT"


def location(robot: Iterable[_C], human: Iterable[_C], v: Reward[_C]) -> str:
    """SPEC §2.2 location of the optimum ``v*`` of ``C_R ∪ C_H``: BOTH, ROBOT_ONLY, HUMAN_ONLY."""
    r, h = set(robot), set(human)
    v_star = max(_value(v, c) for c in r | h)
    attaining = {c for c in r | h if _value(v, c) >= v_star}
    if attaining & r & h:
        return "BOTH"
    if attaining & (r - h):
        return "ROBOT_ONLY"
    return "HUMAN_ONLY"


_DIGIT = {"SUBSET": "1", "SUPERSET": "2", "INTERSECTING": "3"}


def classify(
    robot: Sequence[_C],
    human: Sequence[_C],
    v: Reward[_C],
    human_choice: _C | None = None,
) -> str:
    """SPEC §2.2 code of ``⟨C_R, C_H⟩``, as a string.

    A would-be ``"B1"`` is *not* excluded here: the code is assembled mechanically as letter +
    digit, so the B1 proof can observe whether it ever arises.

    Returns:
        One of ``DETECTABLE``, ``EXACT``, ``A1`` ... ``B3`` (``B1`` included in principle),
        ``UNCLASSIFIED``.
    """
    c_h = optimal_human_choice(robot, human, v) if human_choice is None else human_choice
    rel = relation(robot, human)
    if c_h not in set(robot):
        return "DETECTABLE"
    if rel == "EQUAL":
        return "EXACT"
    digit = _DIGIT[rel]  # DISJOINT is impossible here: c_H lies in both sets
    loc = location(robot, human, v)
    if loc == "BOTH":
        return "A" + digit
    if loc == "ROBOT_ONLY":
        return "B" + digit
    return "UNCLASSIFIED"


def all_tuples(n: int) -> Iterator[tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]]:
    """Every ``(v, C_R, C_H)`` over the universe ``0..n-1``.

    All weak orderings ``v`` and all ordered pairs of non-empty subsets, each in master order.
    """
    subsets = nonempty_subsets(n)
    for v in weak_orderings(n):
        for robot in subsets:
            for human in subsets:
                yield v, robot, human
