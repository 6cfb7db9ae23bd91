"""Coq proofs for every finite size, each theorem's statement pinned.

Theorem 1, anti-symmetry, B1, totality, SPEC §2.2's tie classes, C9, C7, the composed C3/C9
zero and the Boltzmann bound.

Run: ``python -m csmisspec_theory.proofs.proof_coq`` (or ``pytest proofs``). See
``proof_coq.md`` for the statements, the assumptions and how they relate to the sympy
modules and the property tests.
The files of ``proofs/coq/_CoqProject`` are compiled with ``coqc`` in order, in one temporary
directory (no build artefact is written into the repository), after checking that no source
holds ``Admitted``, ``admit``, ``Axiom`` (or ``Parameter``, ``Conjecture``, ``Abort``); ``Print
Assumptions`` of every listed theorem must name only the standard library's axioms of the real
numbers, and ``Statements.v`` (compiled last) pins the statement of every listed theorem with
``Check (name : statement)``, so a weakened statement FAILS even when its proof compiles.
Without ``coqc`` on ``PATH`` (or ``$COQC``) every check is reported as skipped.
"""

from __future__ import annotations

import atexit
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

RESULT = (
    "Theorem 1 (finite and countable support), anti-symmetry, B1 empty, totality, SPEC §2.2 tie "
    "classes, C9, C7, C3/C9 and P(c_H) ≤ 1/|C_R|, all sizes"
)
METHOD = (
    "Coq (coqc) proofs over lists of any length; no Admitted/Axiom, stdlib axioms only; "
    "statements pinned in proofs/coq/Statements.v"
)

COQ_DIR = Path(__file__).resolve().parent / "coq"
TIMEOUT_SECONDS = 600
STATEMENTS = "Statements.v"
"""The file of pinned statements: ``Check (name : statement).`` for every theorem of `GROUPS`."""
LOGICAL_ROOT = "CsmisspecProofs"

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
        "Theorem 1, countable support: Σ_n w f over an enumerated swap-closed support is 0 "
        "when Σ_n |w f| converges",
        "Countable.v",
        ("theorem1_countable",),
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
        "C9 for any transitive total class comparison shared by a tuple and its swap",
        "Classification.v",
        ("c9_shared_choice", "c9_exact_Q", "c9_tie_classes"),
    ),
    Group(
        "C7 for any class comparison: c_H strictly worst in C_R ⇒ B3 (|C_H| ≥ 2), B2 (C_H = [c_H])",
        "Classification.v",
        ("c7_strictly_worst_is_B3", "c7_optimal_human", "c7_singleton_is_B2"),
    ),
    Group(
        "SPEC §2.2 tie classes (sorted values, a gap > tol starts a class): order-free, "
        "monotone, strict at tol = 0",
        "TieClasses.v",
        ("tie_class_perm", "ge_tie_swap", "tie_class_mono", "tie_class_strict_0"),
    ),
    Group(
        "C9 and C7 for SPEC §2.2's tie classes: same choice both ways (any tol); value-strictly "
        "worst c_H ⇒ B3 / B2 (tol = 0)",
        "TieClasses.v",
        ("c9_spec_tie_classes", "c7_spec_tol0", "c7_singleton_spec_tol0"),
    ),
    Group(
        "C3/C9: the optimal human (tie classes, any tol) on a swap-closed non-DETECTABLE support "
        "has zero expected regret and ΔH",
        "Composed.v",
        ("c3_c9_zero",),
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


def project_files(coq_dir: Path = COQ_DIR) -> tuple[str, ...]:
    """The ``.v`` files listed in ``_CoqProject`` (of ``coq_dir``), in compile order."""
    lines = (coq_dir / "_CoqProject").read_text(encoding="utf-8").splitlines()
    return tuple(line.strip() for line in lines if line.strip().endswith(".v"))


def pinned_statements(coq_dir: Path = COQ_DIR) -> dict[str, tuple[int, int]]:
    """The theorems ``Statements.v`` pins: name -> (first line, last line) of its ``Check``."""
    lines = (coq_dir / STATEMENTS).read_text(encoding="utf-8").splitlines()
    out: dict[str, tuple[int, int]] = {}
    start: tuple[str, int] | None = None
    for number, line in enumerate(lines, 1):
        match = re.match(r"Check \((\w+)$", line)
        if match:
            start = (match.group(1), number)
        if start is not None and line.rstrip().endswith(")."):
            out[start[0]] = (start[1], number)
            start = None
    return out


@dataclass(frozen=True)
class Build:
    """The project compiled in one temporary directory (kept until the process exits).

    Attributes:
        directory: Where the ``.vo`` files are (``-Q <directory> CsmisspecProofs``).
        runs: The outcome of each development file, by file name.
        statements: For every theorem of `GROUPS`: ``""`` when its pinned statement holds,
            else why not (no pinned statement, a different type, not checked).
        coqc: The ``coqc`` executable used.
    """

    directory: Path
    runs: dict[str, CoqRun]
    statements: dict[str, str]
    coqc: str

    def run(self, name: str, source: str) -> subprocess.CompletedProcess[str]:
        """Compile an extra file ``name`` (with ``source``) against the built development."""
        (self.directory / name).write_text(source, encoding="utf-8")
        return _coqc(self.coqc, self.directory, name)


def _coqc(exe: str, directory: Path, name: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [exe, "-q", "-Q", ".", LOGICAL_ROOT, name],
        cwd=directory,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_SECONDS,
        check=False,
    )


def _error_line(output: str) -> int | None:
    match = re.search(r'File "\./[^"]+", line (\d+)', output)
    return int(match.group(1)) if match else None


def _last_lines(output: str) -> str:
    return " ".join(output.strip().splitlines()[-6:])


def check_statements(exe: str, directory: Path, coq_dir: Path = COQ_DIR) -> dict[str, str]:
    """Compile ``Statements.v`` against the build; each theorem's pinned statement, judged.

    A failing ``Check`` is blanked out (line numbers kept) and the file recompiled, so every
    mismatch is found, not only the first.

    Returns:
        For each theorem of `GROUPS`: ``""`` if ``Check (name : pinned statement)`` passes,
        else the reason.
    """
    wanted = [t for g in GROUPS for t in g.theorems]
    pinned = pinned_statements(coq_dir)
    verdict = {t: "no pinned statement in Statements.v" for t in wanted if t not in pinned}
    lines = (coq_dir / STATEMENTS).read_text(encoding="utf-8").splitlines()
    forbidden = forbidden_vernacular("\n".join(lines))
    if forbidden:
        return {t: f"forbidden in Statements.v: {sorted(set(forbidden))}" for t in wanted}
    for _ in range(len(pinned) + 1):
        (directory / STATEMENTS).write_text("\n".join(lines) + "\n", encoding="utf-8")
        proc = _coqc(exe, directory, STATEMENTS)
        if proc.returncode == 0:
            break
        output = proc.stdout + proc.stderr
        line = _error_line(output)
        culprit = next((t for t, (a, b) in pinned.items() if line and a <= line <= b), None)
        if culprit is None:
            for t in pinned:
                verdict.setdefault(t, f"not checked: Statements.v failed: {_last_lines(output)}")
            break
        first, last = pinned[culprit]
        verdict[culprit] = (
            f"compiled statement differs from the pinned one (Statements.v lines {first}-{last})"
        )
        lines[first - 1 : last] = [""] * (last - first + 1)
    return {t: verdict.get(t, "") for t in wanted}


def build_project(coq_dir: Path = COQ_DIR, *, coqc: str | None = None) -> Build:
    """Compile every file of ``coq_dir/_CoqProject`` in order, then check the pinned statements.

    Each development file gets ``Print Assumptions`` for its theorems of `GROUPS` (a missing
    theorem is a compile error). The temporary directory is removed when the process exits.

    Raises:
        FileNotFoundError: If no ``coqc`` is available.
    """
    exe = coqc or coqc_path()
    if exe is None:
        raise FileNotFoundError("coqc not found (install Coq, e.g. apt-get install -y coq)")
    directory = Path(tempfile.mkdtemp(prefix="csmisspec-coq-"))
    atexit.register(shutil.rmtree, directory, True)
    runs: dict[str, CoqRun] = {}
    for file in project_files(coq_dir):
        if file == STATEMENTS:
            continue
        source = (coq_dir / file).read_text(encoding="utf-8")
        theorems = [t for g in GROUPS if g.file == file for t in g.theorems]
        epilogue = "".join(f"\nPrint Assumptions {name}." for name in theorems)
        (directory / file).write_text(source + "\n" + epilogue + "\n", encoding="utf-8")
        start = time.perf_counter()
        try:
            proc = _coqc(exe, directory, file)
        except subprocess.TimeoutExpired:
            message = f"timeout {TIMEOUT_SECONDS}s"
            runs[file] = CoqRun(file, False, TIMEOUT_SECONDS, (), frozenset(), message)
            continue
        seconds = time.perf_counter() - start
        forbidden = forbidden_vernacular(source)
        output = proc.stdout + proc.stderr
        ok = proc.returncode == 0 and not forbidden
        message = "" if proc.returncode == 0 else _last_lines(output)
        runs[file] = CoqRun(file, ok, seconds, forbidden, parse_axioms(proc.stdout), message)
    statements = check_statements(exe, directory, coq_dir)
    return Build(directory, runs, statements, exe)


@cache
def project_build() -> Build:
    """The development of `COQ_DIR`, built once per process (see `build_project`)."""
    return build_project(COQ_DIR)


def check_group(group: Group) -> Check:
    """Judge the group's theorems: compiled, standard axioms only, statements as pinned."""
    method = f"coqc {group.file}: " + ", ".join(group.theorems)
    coqc = coqc_path()
    if coqc is None:
        return skipped(group.name, method, "coqc not found on PATH; apt-get install -y coq")
    build = project_build()
    run = build.runs[group.file]
    bad_axioms = sorted(run.nonstandard_axioms)
    wrong = {t: build.statements[t] for t in group.theorems if build.statements[t]}
    passed = run.ok and not bad_axioms and not wrong
    axioms = "none (closed)" if not run.axioms else ", ".join(sorted(run.axioms))
    detail = f"Coq {coq_version(coqc)}, {run.seconds:.1f} s for {group.file}; axioms: {axioms}"
    if wrong:
        detail += "; statement FAILED: " + ", ".join(f"{t} ({why})" for t, why in wrong.items())
    else:
        detail += f"; {len(group.theorems)}/{len(group.theorems)} statements as pinned"
    if run.forbidden:
        detail += f"; forbidden in source: {sorted(set(run.forbidden))}"
    if bad_axioms:
        detail += f"; non-standard axioms: {bad_axioms}"
    if run.message:
        detail += f"; coqc: {run.message}"
    return Check(group.name, method, passed, detail, evidence(group, coqc))


def evidence(group: Group, coqc: str | None = None) -> str:
    """The evidence label of a group's check."""
    version = f"Coq {coq_version(coqc)}, " if coqc else "Coq, "
    return f"proved for all sizes ({version}proofs/coq/{group.file}, statements pinned)"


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
                    evidence(group),
                )
            )
    return out


def test_project_lists_every_file() -> None:
    files = set(project_files())
    assert files == {g.file for g in GROUPS} | {STATEMENTS} == {p.name for p in COQ_DIR.glob("*.v")}
    assert project_files()[-1] == STATEMENTS


def test_every_reported_theorem_has_a_pinned_statement() -> None:
    assert set(pinned_statements()) == {t for g in GROUPS for t in g.theorems}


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
