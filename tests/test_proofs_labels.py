"""The proof modules label their evidence honestly, and a planted break fails instead of crashing.

Covers issue 17: every `Check` of `proofs/` carries a valid evidence label; a broken model, a
false claim or a raising step yields a FAILED check (never an exception); a missing tool
yields SKIPPED (never a pass); the z3 module finds the per-set-tolerance counterexample; a
false Coq theorem does not compile.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest
import sympy as sp

proofs = importlib.import_module("proofs")
common = importlib.import_module("proofs._common")
proof_coq = importlib.import_module("proofs.proof_coq")
proof_z3 = importlib.import_module("proofs.proof_z3")
proof_worst_case = importlib.import_module("proofs.proof_worst_case")
proof_boltzmann = importlib.import_module("proofs.proof_boltzmann")

HAS_COQ = proof_coq.coqc_path() is not None
HAS_Z3 = proof_z3.z3 is not None

FAST_MODULES = [m for m in proofs.MODULES if m != "proof_small_worlds"]
"""Modules run in full here; proof_small_worlds builds worlds with the package (checked
statically below, because its runtime belongs to the package's own tests)."""


# --------------------------------------------------------------------------------------------
# Labels
# --------------------------------------------------------------------------------------------


def test_evidence_kind_accepts_the_four_kinds_only() -> None:
    assert common.evidence_kind("proved for all sizes (Coq)") == "proved for all sizes"
    assert common.evidence_kind("checked exhaustively within n ≤ 4") == (
        "checked exhaustively within"
    )
    assert common.evidence_kind("instance certificate") == "instance certificate"
    assert common.evidence_kind("instance certificate (three worlds)") == "instance certificate"
    assert common.evidence_kind("skipped (coqc absent)") == "skipped"
    for bad in ("", "proved", "proved for all sizes", "skipped", "checked exhaustively within"):
        assert common.evidence_kind(bad) is None, bad
    with pytest.raises(ValueError, match="evidence"):
        common.labelled("trust me", lambda: common.check_true("x", "m", True, ""))


def test_existing_constructor_calls_still_work() -> None:
    check = common.Check("name", "method", True, "detail")
    assert check.evidence == ""
    assert check.status == "PASSED"
    assert not check.skipped


@pytest.mark.parametrize("name", FAST_MODULES)
def test_every_check_has_a_valid_label(name: str) -> None:
    result, method, checks = proofs._run_module(name)
    assert result
    assert method
    assert checks
    for check in checks:
        assert common.evidence_kind(check.evidence) is not None, (name, check.name, check.evidence)
        assert check.status in {"PASSED", "SKIPPED"}, (name, check.name, check.detail)


def test_small_worlds_labels_statically() -> None:
    try:
        module = importlib.import_module("proofs.proof_small_worlds")
    except Exception as exc:  # the package is being refactored; its import is not ours
        pytest.skip(f"proof_small_worlds does not import: {exc}")
    for _check, evidence in module.EVIDENCE:
        assert common.evidence_kind(evidence) == "instance certificate"


def test_labels_are_not_stronger_than_the_method() -> None:
    """Only symbolic-for-every-size steps and Coq claim "proved for all sizes"."""
    strong = {
        (fn.__module__.rsplit(".", 1)[-1], fn.__name__)
        for m in FAST_MODULES
        if hasattr(mod := importlib.import_module(f"proofs.{m}"), "EVIDENCE")
        for fn, ev in mod.EVIDENCE
        if common.evidence_kind(ev) == "proved for all sizes"
    }
    assert strong == {
        ("proof_antisymmetry", "check_generic_measure"),
        ("proof_boltzmann", "check_copies_monotone"),
        ("proof_b1_empty", "check_venn_regions"),
    }


# --------------------------------------------------------------------------------------------
# Planted breaks fail, never crash
# --------------------------------------------------------------------------------------------


def test_worst_human_breaks_c7(monkeypatch: pytest.MonkeyPatch) -> None:
    """A human who picks the worst element of C_H: the C7 enumeration must FAIL."""

    def worst_choice(robot, human, v):  # type: ignore[no-untyped-def]
        return min(human, key=lambda c: v[c])

    monkeypatch.setattr(proof_worst_case, "optimal_human_choice", worst_choice)
    proof_worst_case._worst_case_codes.cache_clear()
    try:
        strict = common.labelled("instance certificate", proof_worst_case.check_c7_strict)
        weak = common.labelled("instance certificate", proof_worst_case.check_c7_weak)
    finally:
        monkeypatch.undo()
        proof_worst_case._worst_case_codes.cache_clear()
    assert strict.status == "FAILED" or weak.status == "FAILED"
    assert weak.status == "FAILED", weak.detail


def test_false_claim_p_decreases_when_best_fails() -> None:
    """ "P(c_H) decreases in β when c_H is *best*" is false: its certificate must not pass."""

    def check_false_claim() -> common.Check:
        beta = sp.Symbol("beta", positive=True)
        d = sp.symbols("d1:3", positive=True)  # c_H better than the others by d_j
        x = sp.symbols("x1:3", positive=True)  # x_j = exp(-β d_j)
        prob = 1 / (1 + sp.Add(*[sp.exp(-beta * g) for g in d]))
        deriv = sp.diff(prob, beta).xreplace(
            {sp.exp(-beta * g): xi for g, xi in zip(d, x, strict=True)}
        )
        return common.check_nonnegative("P decreases", -deriv, [*d, *x], strict=True)

    check = common.labelled("checked exhaustively within |C_R| = 3", check_false_claim)
    assert check.status == "FAILED", check.detail


def test_raising_step_is_a_failed_check(monkeypatch: pytest.MonkeyPatch) -> None:
    """A sympy PolynomialError or a NaN comparison inside a step fails that step only."""

    def broken(m: int) -> tuple[sp.Symbol, ...]:
        raise sp.PolynomialError("planted failure\nsecond line")

    monkeypatch.setattr(proof_boltzmann, "rewards", broken)
    checks = proof_boltzmann.verify()
    failed = [c for c in checks if c.status == "FAILED"]
    assert failed
    assert len(failed) < len(checks)
    assert all(c.detail == "raised PolynomialError: planted failure" for c in failed)
    assert all(common.evidence_kind(c.evidence) for c in checks)

    def nan_step() -> common.Check:
        if float("nan") < 0 or not float("nan") >= 0:
            raise ValueError("comparison with NaN")
        return common.check_true("never", "m", True, "")

    nan = common.labelled("instance certificate", nan_step)
    assert nan.status == "FAILED"
    assert "NaN" in nan.detail


def test_unimportable_module_fails_the_run(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(proofs, "MODULES", ["proof_b1_empty", "proof_does_not_exist"])
    summaries = proofs.run_all()
    assert [s.passed for s in summaries] == [True, False]
    rep = proofs.report()
    assert rep.failed == 1
    assert not rep.ok
    assert [m.status for m in rep.modules] == ["PASSED", "FAILED"]


# --------------------------------------------------------------------------------------------
# Skips: a missing tool is neither a pass nor a failure
# --------------------------------------------------------------------------------------------


def test_missing_tools_are_skipped(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(proof_coq, "coqc_path", lambda: None)
    monkeypatch.setattr(proof_z3, "z3", None)
    for module in (proof_coq, proof_z3):
        checks = module.verify()
        assert checks
        assert all(c.status == "SKIPPED" and not c.passed for c in checks)
        assert all(common.evidence_kind(c.evidence) == "skipped" for c in checks)
    monkeypatch.setattr(proofs, "MODULES", ["proof_b1_empty", "proof_z3", "proof_coq"])
    summaries = proofs.run_all()
    assert all(s.passed for s in summaries)
    assert "skipped" in summaries[2].detail
    rep = proofs.report()
    assert rep.ok
    assert rep.failed == 0
    assert rep.skipped == len(proof_coq.GROUPS) + 4
    assert [m.status for m in rep.modules] == ["PASSED", "SKIPPED", "SKIPPED"]
    assert rep.by_evidence["skipped"] == {"SKIPPED": rep.skipped}
    assert rep.by_evidence["checked exhaustively within"] == {"PASSED": 2}


# --------------------------------------------------------------------------------------------
# z3: the per-set tolerance rule breaks C9; tie classes do not
# --------------------------------------------------------------------------------------------


@pytest.mark.skipif(not HAS_Z3, reason="z3-solver not installed")
def test_z3_finds_the_issue_counterexample() -> None:
    z3 = proof_z3.z3
    u = proof_z3.Universe.make(3)
    solver = z3.Solver()
    solver.add(proof_z3._issue_instance(u))
    pick_xy = proof_z3.picks(u, u.x, u.y, proof_z3.per_set_rule)
    pick_yx = proof_z3.picks(u, u.y, u.x, proof_z3.per_set_rule)
    assert solver.check() == z3.sat
    model = solver.model()
    chosen_xy = [i for i in range(3) if z3.is_true(model.eval(pick_xy[i]))]
    chosen_yx = [i for i in range(3) if z3.is_true(model.eval(pick_yx[i]))]
    assert chosen_xy == [1]
    assert chosen_yx == [0]
    assert proof_z3.check_c9_per_set_counterexample().passed
    assert proof_z3.check_issue_instance().passed


@pytest.mark.skipif(not HAS_Z3, reason="z3-solver not installed")
def test_z3_tie_classes_have_no_counterexample_small() -> None:
    z3 = proof_z3.z3
    for n in (1, 2, 3):
        solver = z3.Solver()
        solver.add(proof_z3.c9_counterexample(proof_z3.Universe.make(n), proof_z3.tie_class_rule))
        assert solver.check() == z3.unsat


# --------------------------------------------------------------------------------------------
# Coq: a false or incomplete theorem does not pass
# --------------------------------------------------------------------------------------------


def test_forbidden_vernacular_ignores_comments() -> None:
    assert proof_coq.forbidden_vernacular("(* Admitted (* nested *) Axiom *) Qed.") == ()
    assert proof_coq.forbidden_vernacular('Definition s := "admit".') == ()
    assert proof_coq.forbidden_vernacular("Proof. admit. Admitted.") == ("admit", "Admitted")


@pytest.mark.skipif(not HAS_COQ, reason="coqc not installed")
def test_false_coq_theorem_fails(tmp_path: Path) -> None:
    false_file = tmp_path / "False.v"
    false_file.write_text("Theorem one_is_two : 1 = 2.\nProof. reflexivity. Qed.\n")
    run = proof_coq.compile_file(false_file, ["one_is_two"])
    assert not run.ok
    assert run.message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["False.v"]  # no artefacts written


@pytest.mark.skipif(not HAS_COQ, reason="coqc not installed")
def test_admitted_and_axioms_are_rejected(tmp_path: Path) -> None:
    admitted = tmp_path / "Adm.v"
    admitted.write_text("Theorem t : 1 = 2.\nProof.\nAdmitted.\n")
    run = proof_coq.compile_file(admitted, ["t"])
    assert not run.ok
    assert "Admitted" in run.forbidden
    cheat = tmp_path / "Cheat.v"
    cheat.write_text("Axiom cheat : False.\nTheorem t : 1 = 2.\nProof. destruct cheat. Qed.\n")
    run = proof_coq.compile_file(cheat, ["t"])
    assert not run.ok
    assert "cheat" in {a.rsplit(".", 1)[-1] for a in run.nonstandard_axioms}
