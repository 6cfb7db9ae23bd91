"""Machine-checked proofs of the mathematics behind the paper's results (SPEC §1, issue 5).

Each ``proof_*`` module states one result, checks it exactly (targeted sympy simplification to
exactly zero, non-negative-coefficient certificates, sympy limits, SAT, or exhaustive
enumeration of finite models) and documents it in the Markdown file of the same stem. Run one
with ``python -m csmisspec_theory.proofs.proof_antisymmetry``, all of them with `run_all`
(what ``csmisspec verify`` calls) or with ``pytest proofs``.

Parts 1-5 are standalone: they do not import the package's implementation, so that they check
the definitions, not the code. Part 6 (``proof_small_worlds``) builds tiny worlds with the
package and certifies the theorem on them exactly, cross-checking the package's numbers.
Part 7 (``proof_z3``) checks C7 and C9 with real rewards and a real tolerance by SMT (and its
encoding against the package's tie rule), part 8 (``proof_coq``) proves Theorem 1,
anti-symmetry, B1, SPEC §2.2's tie classes, C7, C9, the composed C3/C9 zero and the Boltzmann
bound in Coq for every finite size, each statement pinned, and part 9 (``proof_differential``)
compares the package's classifier with the Coq definitions on every case up to stated sizes;
each is skipped (not failed) when z3 or coqc is not installed.

Every `Check` carries an ``evidence`` label saying how far it goes: "proved for all sizes",
"checked exhaustively within <bounds>", "instance certificate" or "skipped"; `report` counts
them.
"""

from __future__ import annotations

import importlib
from collections import Counter
from dataclasses import dataclass
from types import ModuleType

from ._common import EVIDENCE_KINDS, Check, evidence_kind

__all__ = [
    "EVIDENCE_KINDS",
    "MODULES",
    "Check",
    "ModuleReport",
    "Report",
    "report",
    "run_all",
    "run_detailed",
]

MODULES: list[str] = [
    "proof_antisymmetry",
    "proof_zero_expectation",
    "proof_boltzmann",
    "proof_b1_empty",
    "proof_worst_case",
    "proof_small_worlds",
    "proof_z3",
    "proof_coq",
    "proof_differential",
]
"""The proof modules, in the order `run_all` runs them."""


def _load(name: str) -> ModuleType:
    return importlib.import_module(f"{__name__}.{name}")


def _run_module(name: str) -> tuple[str, str, list[Check]]:
    """``(RESULT, METHOD, checks)`` of one module; an import or run error is one failed check."""
    try:
        module = _load(name)
    except Exception as exc:  # an import error is a FAILED module, not a crash of the run
        message = (str(exc).strip().splitlines() or [""])[0]
        failed = Check(
            f"{name} could not be imported",
            "import",
            False,
            f"{type(exc).__name__}: {message}",
            "instance certificate (import failed)",
        )
        return name, "import failed", [failed]
    try:
        checks = list(module.verify())
    except Exception as exc:  # a verify() that raises outside its checks
        message = (str(exc).strip().splitlines() or [""])[0]
        checks = [
            Check(
                f"{name}.verify() raised",
                "verify",
                False,
                f"{type(exc).__name__}: {message}",
                "instance certificate (verify raised)",
            )
        ]
    return module.RESULT, module.METHOD, checks


def run_detailed() -> list[tuple[str, str, list[Check]]]:
    """Run every proof module's ``verify()`` and keep each individual check.

    Each `Check` carries its ``evidence`` label ("proved for all sizes (...)", "checked
    exhaustively within ...", "instance certificate ...", "skipped (...)"). A module that
    cannot be imported, or whose ``verify()`` raises, gives one failed check instead of an
    exception.

    Returns:
        One ``(RESULT, METHOD, checks)`` triple per module of `MODULES`, in that order.
    """
    return [_run_module(name) for name in MODULES]


def _summary_evidence(checks: list[Check]) -> str:
    """The label of the module's weakest evidence (skips only count if nothing else ran)."""
    rank = {kind: i for i, kind in enumerate(EVIDENCE_KINDS)}
    ran = [c for c in checks if not c.skipped] or checks
    labelled_checks = [c for c in ran if evidence_kind(c.evidence) is not None]
    if not labelled_checks:
        return ""
    weakest = max(labelled_checks, key=lambda c: rank[evidence_kind(c.evidence) or "skipped"])
    return weakest.evidence


def run_all() -> list[Check]:
    """Import and run each proof module's ``verify()``; one summary `Check` per module.

    The summary's ``name`` is the module's ``RESULT``, its ``method`` the module's ``METHOD``,
    ``evidence`` the label of its weakest check,
    ``passed`` is true when no check of the module *failed* (skipped checks, e.g. Coq or z3
    not installed, are not failures; they are counted in ``detail``), and ``detail`` counts
    the checks and names the failed and skipped ones. This is the table ``csmisspec verify``
    prints (result, method, status); use `run_detailed` or `report` for the individual checks
    and their evidence.

    Returns:
        One summary per module of `MODULES`, in that order.
    """
    summaries = []
    for result, method, checks in run_detailed():
        failed = [c.name for c in checks if c.status == "FAILED"]
        skipped = [c.name for c in checks if c.status == "SKIPPED"]
        passed = len(checks) - len(failed) - len(skipped)
        detail = f"{passed}/{len(checks)} checks passed"
        if failed:
            detail += "; failed: " + "; ".join(failed)
        if skipped:
            detail += f"; {len(skipped)} skipped: " + "; ".join(skipped)
        summaries.append(Check(result, method, not failed, detail, _summary_evidence(checks)))
    return summaries


@dataclass(frozen=True)
class ModuleReport:
    """One proof module in `report`.

    Attributes:
        module: The module name (an entry of `MODULES`).
        result: Its ``RESULT``.
        method: Its ``METHOD``.
        status: ``"PASSED"`` (no check failed, none skipped), ``"FAILED"`` (some check failed)
            or ``"SKIPPED"`` (none failed, some skipped).
        checks: ``(name, evidence, status)`` of each check, ``status`` as in ``Check.status``.
    """

    module: str
    result: str
    method: str
    status: str
    checks: tuple[tuple[str, str, str], ...]


@dataclass(frozen=True)
class Report:
    """What ``csmisspec verify`` prints: per-module rows and counts per evidence kind.

    Attributes:
        modules: One `ModuleReport` per module of `MODULES`, in order.
        by_evidence: For each of `EVIDENCE_KINDS` (and ``"unlabelled"`` if any), the number of
            checks of that kind, split by status: ``{kind: {"PASSED": n, ...}}``.
        failed: Total number of failed checks (a skip is not a failure).
        skipped: Total number of skipped checks.
    """

    modules: tuple[ModuleReport, ...]
    by_evidence: dict[str, dict[str, int]]
    failed: int
    skipped: int

    @property
    def ok(self) -> bool:
        """True when no check failed (skipped checks do not count against it)."""
        return self.failed == 0


def report() -> Report:
    """Run every proof module and summarise it by module and by evidence kind.

    Returns:
        The `Report`: one row per module with each check's name, evidence label and status,
        and the number of checks per evidence kind and status.
    """
    rows = []
    by_evidence: dict[str, Counter[str]] = {kind: Counter() for kind in EVIDENCE_KINDS}
    failed = skipped = 0
    for name, (result, method, checks) in zip(MODULES, run_detailed(), strict=True):
        statuses = [c.status for c in checks]
        failed += statuses.count("FAILED")
        skipped += statuses.count("SKIPPED")
        if "FAILED" in statuses:
            status = "FAILED"
        elif "SKIPPED" in statuses:
            status = "SKIPPED"
        else:
            status = "PASSED"
        for c in checks:
            by_evidence.setdefault(evidence_kind(c.evidence) or "unlabelled", Counter())[
                c.status
            ] += 1
        rows.append(
            ModuleReport(
                name,
                result,
                method,
                status,
                tuple((c.name, c.evidence, c.status) for c in checks),
            )
        )
    counts = {kind: dict(counter) for kind, counter in by_evidence.items()}
    return Report(tuple(rows), counts, failed, skipped)
