"""The package, the Coq definitions and the z3 encoding compute one tie rule (issue 23).

The package's ``classify`` (its optimal human and its code) is compared with Coq's
``classify``/``hchoice`` over SPEC §2.2's tie classes (``TieClasses.v``), by ``vm_compute``, on
every case of `proof_differential` (54,669 at tol = 0 for n ≤ 4, 8,856 with chained near-ties at
tol = 1 for n ≤ 3), and the z3 encoding of `proof_z3` with the package on 3,949 set pairs and
valuations (n ≤ 3). A planted change of the rule in any one of the three places fails.
"""

from __future__ import annotations

import importlib
import inspect
import shutil
import textwrap
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from csmisspec_theory.core import choices

proof_coq = importlib.import_module("proofs.proof_coq")
proof_differential = importlib.import_module("proofs.proof_differential")
proof_z3 = importlib.import_module("proofs.proof_z3")

needs_coq = pytest.mark.skipif(
    proof_coq.coqc_path() is None,
    reason="coqc not installed (apt-get install -y coq); csmisspec verify --require-all fails then",
)
needs_z3 = pytest.mark.skipif(proof_z3.z3 is None, reason="z3-solver not installed")

PACKAGE_GAP = "if values[prev] - values[i] > t:"
COQ_GAP = "Definition gap (tol a b : Q) : bool := negb (Qle_bool (a - b) tol)."
Z3_GAP = "v[w] <= v[u] + self.tol"


def planted(module: ModuleType, function: Callable[..., Any], old: str, new: str) -> Any:
    """``function`` recompiled in ``module``'s namespace with ``old`` replaced by ``new``."""
    source = textwrap.dedent(inspect.getsource(function))
    assert source.count(old) == 1, (function.__name__, old)
    namespace = dict(vars(module))
    exec(compile(source.replace(old, new), f"<planted {function.__name__}>", "exec"), namespace)
    return namespace[function.__name__]


@pytest.fixture
def package_gap_at_least_tol(monkeypatch: pytest.MonkeyPatch) -> None:
    """The package's tie rule with "gap ≥ tol starts a class" instead of "gap > tol"."""
    monkeypatch.setattr(
        choices,
        "tie_classes",
        planted(choices, choices.tie_classes, PACKAGE_GAP, PACKAGE_GAP.replace(">", ">=")),
    )


# --------------------------------------------------------------------------------------------
# Package ↔ Coq
# --------------------------------------------------------------------------------------------


@needs_coq
@pytest.mark.parametrize("check", ["check_exact", "check_near_ties"])
def test_package_computes_the_coq_definitions(check: str) -> None:
    result = getattr(proof_differential, check)()
    assert result.passed, result.detail
    assert "all agree" in result.detail


@needs_coq
@pytest.mark.usefixtures("package_gap_at_least_tol")
def test_planted_package_rule_fails_against_coq() -> None:
    agree, detail = proof_differential.compare(
        proof_coq.project_build(), proof_differential.near_tie_setting()
    )
    assert not agree
    assert "disagree" in detail


class MiniBuild:
    """Classification.v and the definitions of a (planted) TieClasses.v, compiled in ``root``."""

    def __init__(self, root: Path, tie_classes: str) -> None:
        self.root = root
        shutil.copy(proof_coq.COQ_DIR / "Classification.v", root)
        (root / "TieClasses.v").write_text(tie_classes, encoding="utf-8")
        for name in ("Classification.v", "TieClasses.v"):
            proc = self.run(name, (root / name).read_text(encoding="utf-8"))
            assert proc.returncode == 0, proc.stdout + proc.stderr

    def run(self, name: str, source: str) -> Any:
        (self.root / name).write_text(source, encoding="utf-8")
        return proof_coq._coqc(proof_coq.coqc_path(), self.root, name)


def definitions_only(gap: str) -> str:
    """TieClasses.v up to ``ge_tie`` (the definitions, without the proofs), with ``gap``."""
    source = (proof_coq.COQ_DIR / "TieClasses.v").read_text(encoding="utf-8")
    end = source.index("Lemma ge_tie_eq")
    assert source.count(COQ_GAP) == 1
    return source[:end].replace(COQ_GAP, gap)


@needs_coq
def test_planted_coq_rule_fails_against_the_package(tmp_path: Path) -> None:
    """Coq's gap with "≥ tol" (its proofs would no longer compile; the definitions do). A broken
    mini build would raise in `compare` (its file does not compile), not report a disagreement."""
    build = MiniBuild(
        tmp_path,
        definitions_only(COQ_GAP.replace("negb (Qle_bool (a - b) tol)", "Qle_bool tol (a - b)")),
    )
    agree, detail = proof_differential.compare(build, proof_differential.near_tie_setting())
    assert not agree
    assert "disagree" in detail


# --------------------------------------------------------------------------------------------
# Package ↔ z3
# --------------------------------------------------------------------------------------------


@needs_z3
def test_z3_encoding_computes_the_package_rule() -> None:
    result = proof_z3.check_encoding_matches_package()
    assert result.passed, result.detail
    assert result.detail.startswith("3949 cases; disagreements: 0")


@needs_z3
def test_planted_z3_boundary_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    """The encoding's "no neighbour within tol" with ``< tol``: gaps of exactly tol differ."""
    higher = planted(proof_z3, proof_z3.Universe.higher, Z3_GAP, Z3_GAP.replace("<=", "<"))
    monkeypatch.setattr(proof_z3.Universe, "higher", higher)
    result = proof_z3.check_encoding_matches_package()
    assert not result.passed
    assert "tol = 1" in result.detail


@needs_z3
@pytest.mark.usefixtures("package_gap_at_least_tol")
def test_planted_package_rule_fails_against_z3() -> None:
    result = proof_z3.check_encoding_matches_package()
    assert not result.passed
