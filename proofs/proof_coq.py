"""Coq proofs for every finite size: Theorem 1, anti-symmetry, B1, totality, C9, C7, Boltzmann.

Run: ``python -m csmisspec_theory.proofs.proof_coq`` (or ``pytest proofs``). See
``proof_coq.md`` for the statements, the assumptions and how they relate to the sympy
modules and the property tests.
Each ``.v`` file of ``proofs/coq/`` is compiled with ``coqc`` in a temporary directory (no build
artefact is written into the repository), after checking that its source holds no
``Admitted``, ``admit``, ``Axiom`` (or ``Parameter``, ``Conjecture``, ``Abort``); ``Print
Assumptions`` of every listed theorem must name only the standard library's axioms of the real
numbers. Without ``coqc`` on ``PATH`` (or ``$COQC``) every check is reported as skipped.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

try:
    from ._common import Check, report, skipped
except ImportError:  # run as a script: python proofs/proof_coq.py
    # _common is top-level only then; mypy checks the package import above
    from _common import Check, report, skipped  # type: ignore[no-redef, import-not-found]

RESULT = "Theorem 1, anti-symmetry, B1 empty, totality, C9, C7 and P(c_H) ≤ 1/|C_R|, all sizes"
METHOD = "Coq (coqc) proofs over lists of any length; no Admitted/Axiom, stdlib axioms only"

COQ_DIR = Path(__file__).resolve().parent / "coq"
TIMEOUT_SECONDS = 600

STDLIB_AXIOMS = frozenset(
    {
        # The classical axioms on which the standard library's real numbers rest (Coq 8.16+).
        "ClassicalDedekindReals.sig_forall_dec",
        "ClassicalDedekindReals.sig_not_dec",
        "FunctionalExtensionality.functional_extensionality_dep",
        "Classical_Prop.classic",
    }
)
"""Axioms a proof may depend on: those of ``Coq.Reals`` (listed by ``Print Assumptions``)."""

FORBIDDEN = re.compile(r"\b(Admitted|admit|Axiom|Axioms|Parameter|Parameters|Conjecture|Abort)\b")
"""Vernacular that would let a file compile without a complete proof."""


@dataclass(frozen=True)
class Group:
    """A group of Coq theorems establishing one claim.

    Attributes:
        name: The claim, in one line.
        file: The ``.v`` file under ``proofs/coq/``.
        theorems: The theorems (``Print Assumptions`` is run on each).
    """

    name: str
    file: str
    theorems: tuple[str, ...]


GROUPS: tuple[Group, ...] = (
    Group(
        "Theorem 1: Σ w(x,y) f(x,y) = 0 on a swap-closed support, symmetric w, shared choice",
        "Theorem1.v",
        ("theorem1_weighted_sum_zero", "theorem1_expectation_zero"),
    ),
    Group(
        "regret and ΔH are anti-symmetric when c_H is shared (abstract belief, plan, ret, H)",
        "Theorem1.v",
        (
            "regret_antisymmetric",
            "entropy_change_antisymmetric",
            "expected_regret_zero",
            "expected_entropy_change_zero",
        ),
    ),
    Group(
        "B1 is empty; non-DETECTABLE codes are A1..A3, B2, B3, EXACT, UNCLASSIFIED",
        "Classification.v",
        ("b1_empty", "classify_total", "optimal_never_unclassified"),
    ),
    Group(
        "C9: optimal human, tie classes, master order: both orientations non-DETECTABLE ⇒ same c_H",
        "Classification.v",
        ("c9_shared_choice", "c9_exact_Q", "c9_tie_classes"),
    ),
    Group(
        "C7: c_H strictly worst in C_R (|C_R| ≥ 2) and |C_H| ≥ 2 ⇒ B3",
        "Classification.v",
        ("c7_strictly_worst_is_B3", "c7_optimal_human"),
    ),
    Group(
        "Boltzmann: c_H worst in C_R, β ≥ 0 ⇒ P(c_H|θ,C_R) ≤ 1/|C_R| (strict if strictly worst)",
        "Boltzmann.v",
        ("boltzmann_worst_at_most_uniform", "boltzmann_strictly_worst_below_uniform"),
    ),
)
"""The claims, in the order `verify` reports them."""


@dataclass(frozen=True)
class CoqRun:
    """The outcome of compiling one ``.v`` file.

    Attributes:
        file: The file compiled.
        ok: ``coqc`` exited with status 0 and the source scan found nothing forbidden.
        seconds: Wall-clock compile time.
        forbidden: Forbidden vernacular found in the source (comments removed).
        axioms: Axioms named by ``Print Assumptions`` of the requested theorems.
        message: The last lines of ``coqc``'s output when it failed, else ``""``.
    """

    file: str
    ok: bool
    seconds: float
    forbidden: tuple[str, ...]
    axioms: frozenset[str]
    message: str

    @property
    def nonstandard_axioms(self) -> frozenset[str]:
        """Axioms outside `STDLIB_AXIOMS`."""
        return self.axioms - STDLIB_AXIOMS


def coqc_path() -> str | None:
    """The ``coqc`` executable: ``$COQC`` if set, else ``coqc`` on ``PATH``, else ``None``."""
    candidate = os.environ.get("COQC") or "coqc"
    return shutil.which(candidate)


@cache
def coq_version(coqc: str) -> str:
    """The version line of ``coqc --version`` (e.g. ``8.16.1``)."""
    out = subprocess.run([coqc, "--version"], capture_output=True, text=True, check=False)
    match = re.search(r"version (\S+)", out.stdout)
    return match.group(1) if match else out.stdout.strip()


def strip_comments(source: str) -> str:
    """Remove (nested) Coq comments ``(* ... *)`` and the contents of string literals."""
    out, depth, i, in_string = [], 0, 0, False
    while i < len(source):
        two = source[i : i + 2]
        if in_string:
            if source[i] == '"':
                in_string = False
            i += 1
        elif two == "(*":
            depth, i = depth + 1, i + 2
        elif two == "*)" and depth:
            depth, i = depth - 1, i + 2
        elif depth:
            i += 1
        else:
            if source[i] == '"':
                in_string = True
            out.append(source[i])
            i += 1
    return "".join(out)


def forbidden_vernacular(source: str) -> tuple[str, ...]:
    """Forbidden words (`FORBIDDEN`) in ``source`` outside comments and strings."""
    return tuple(m.group(1) for m in FORBIDDEN.finditer(strip_comments(source)))


def parse_axioms(output: str) -> frozenset[str]:
    """Axiom names from ``Print Assumptions`` output (the lines under each ``Axioms:``)."""
    names: set[str] = set()
    in_block = False
    for line in output.splitlines():
        if line.startswith("Axioms:"):
            in_block = True
        elif line.startswith("Closed under the global context"):
            in_block = False
        elif in_block and line and not line[0].isspace():
            names.add(line.split(" ", 1)[0].strip())
    return frozenset(names)


def compile_file(path: Path, theorems: Sequence[str] = (), *, coqc: str | None = None) -> CoqRun:
    """Compile ``path`` with ``coqc`` in a fresh temporary directory.

    ``Print Assumptions`` is appended for every name in ``theorems`` (so a missing theorem is a
    compile error). Nothing is written next to ``path``.

    Args:
        path: A ``.v`` file.
        theorems: Theorems whose assumptions are collected.
        coqc: The ``coqc`` executable (default `coqc_path`).

    Returns:
        The outcome; ``ok`` is false if the source holds forbidden vernacular, ``coqc`` fails or
        times out.

    Raises:
        FileNotFoundError: If no ``coqc`` is available.
    """
    exe = coqc or coqc_path()
    if exe is None:
        raise FileNotFoundError("coqc not found (install Coq, e.g. apt-get install -y coq)")
    source = path.read_text(encoding="utf-8")
    forbidden = forbidden_vernacular(source)
    epilogue = "".join(f"\nPrint Assumptions {name}." for name in theorems)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="csmisspec-coq-") as tmp:
        target = Path(tmp) / path.name
        target.write_text(source + "\n" + epilogue + "\n", encoding="utf-8")
        try:
            proc = subprocess.run(
                [exe, "-q", target.name],
                cwd=tmp,
                capture_output=True,
                text=True,
                timeout=TIMEOUT_SECONDS,
                check=False,
            )
        except subprocess.TimeoutExpired:
            seconds = time.perf_counter() - start
            return CoqRun(
                path.name, False, seconds, forbidden, frozenset(), f"timeout {TIMEOUT_SECONDS}s"
            )
    seconds = time.perf_counter() - start
    output = proc.stdout + proc.stderr
    ok = proc.returncode == 0 and not forbidden
    message = "" if proc.returncode == 0 else " ".join(output.strip().splitlines()[-6:])
    return CoqRun(path.name, ok, seconds, forbidden, parse_axioms(proc.stdout), message)


@cache
def _compiled(file: str) -> CoqRun:
    theorems = tuple(t for g in GROUPS if g.file == file for t in g.theorems)
    return compile_file(COQ_DIR / file, theorems)


def project_files() -> tuple[str, ...]:
    """The ``.v`` files listed in ``proofs/coq/_CoqProject``, in order."""
    lines = (COQ_DIR / "_CoqProject").read_text(encoding="utf-8").splitlines()
    return tuple(line.strip() for line in lines if line.strip().endswith(".v"))


def check_group(group: Group) -> Check:
    """Compile the group's file (once per file) and judge its theorems."""
    method = f"coqc {group.file}: " + ", ".join(group.theorems)
    coqc = coqc_path()
    if coqc is None:
        return skipped(group.name, method, "coqc not found on PATH; apt-get install -y coq")
    run = _compiled(group.file)
    bad_axioms = sorted(run.nonstandard_axioms)
    passed = run.ok and not bad_axioms
    axioms = "none (closed)" if not run.axioms else ", ".join(sorted(run.axioms))
    detail = f"Coq {coq_version(coqc)}, {run.seconds:.1f} s for {group.file}; axioms: {axioms}"
    if run.forbidden:
        detail += f"; forbidden in source: {sorted(set(run.forbidden))}"
    if bad_axioms:
        detail += f"; non-standard axioms: {bad_axioms}"
    if run.message:
        detail += f"; coqc: {run.message}"
    return Check(
        group.name,
        method,
        passed,
        detail,
        f"proved for all sizes (Coq {coq_version(coqc)}, proofs/coq/{group.file})",
    )


def verify() -> list[Check]:
    """Run every check of this module (one per group); skipped when coqc is absent."""
    out = []
    for group in GROUPS:
        try:
            out.append(check_group(group))
        except Exception as exc:  # a broken run is a FAILED check, not a crash
            message = (str(exc).strip().splitlines() or [""])[0]
            out.append(
                Check(
                    group.name,
                    f"coqc {group.file}",
                    False,
                    f"raised {type(exc).__name__}: {message}",
                    f"proved for all sizes (Coq, proofs/coq/{group.file})",
                )
            )
    return out


def test_project_lists_every_file() -> None:
    assert set(project_files()) == {g.file for g in GROUPS} == {p.name for p in COQ_DIR.glob("*.v")}


def test_sources_are_complete() -> None:
    for path in COQ_DIR.glob("*.v"):
        assert not forbidden_vernacular(path.read_text(encoding="utf-8")), path.name


def test_coq_proofs() -> None:
    import pytest

    if coqc_path() is None:
        pytest.skip("coqc not installed")
    for check in verify():
        assert check.passed, f"{check.name}: {check.detail}"


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
