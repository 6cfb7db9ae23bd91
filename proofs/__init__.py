"""Machine-checked proofs of the mathematics behind the paper's results (SPEC §1, issue 5).

Each ``proof_*`` module states one result, checks it exactly (targeted sympy simplification to
exactly zero, non-negative-coefficient certificates, sympy limits, SAT, or exhaustive
enumeration of finite models) and documents it in the Markdown file of the same stem. Run one
with ``python -m csmisspec_theory.proofs.proof_antisymmetry``, all of them with `run_all`
(what ``csmisspec verify`` calls) or with ``pytest proofs``.

Parts 1-5 are standalone: they do not import the package's implementation, so that they check
the definitions, not the code. Part 6 (``proof_small_worlds``) builds tiny worlds with the
package and certifies the theorem on them exactly, cross-checking the package's numbers.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from ._common import Check

__all__ = ["MODULES", "Check", "run_all", "run_detailed"]

MODULES: list[str] = [
    "proof_antisymmetry",
    "proof_zero_expectation",
    "proof_boltzmann",
    "proof_b1_empty",
    "proof_worst_case",
    "proof_small_worlds",
]
"""The proof modules, in the order `run_all` runs them."""


def _load(name: str) -> ModuleType:
    return importlib.import_module(f"{__name__}.{name}")


def run_detailed() -> list[tuple[str, str, list[Check]]]:
    """Run every proof module's ``verify()`` and keep each individual check.

    Returns:
        One ``(RESULT, METHOD, checks)`` triple per module of `MODULES`, in that order.
    """
    out = []
    for name in MODULES:
        module = _load(name)
        out.append((module.RESULT, module.METHOD, module.verify()))
    return out


def run_all() -> list[Check]:
    """Import and run each proof module's ``verify()``; one summary `Check` per module.

    The summary's ``name`` is the module's ``RESULT``, its ``method`` the module's ``METHOD``,
    ``passed`` is true when every check of the module passed, and ``detail`` counts the checks
    and names the failed ones. This is the table ``csmisspec verify`` prints (result, method,
    status); use `run_detailed` for the individual checks.

    Returns:
        One summary per module of `MODULES`, in that order.
    """
    summaries = []
    for result, method, checks in run_detailed():
        failed = [c.name for c in checks if not c.passed]
        detail = f"{len(checks) - len(failed)}/{len(checks)} checks passed"
        if failed:
            detail += "; failed: " + "; ".join(failed)
        summaries.append(Check(result, method, not failed, detail))
    return summaries
