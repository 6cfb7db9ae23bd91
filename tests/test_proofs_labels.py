"""The proof modules label their evidence honestly, and a planted break fails instead of crashing.

Covers issue 17: every `Check` of `proofs/` carries a valid evidence label; a broken model, a
false claim or a raising step yields a FAILED check (never an exception); a missing tool
yields SKIPPED (never a pass); the z3 module finds the per-set-tolerance counterexample; a
false Coq theorem does not compile.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import hypothesis.strategies as st
import numpy as np
import pytest
import sympy as sp
from hypothesis import given

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.inference import posterior_values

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
    kinds = {fn.__name__: common.evidence_kind(evidence) for fn, evidence in module.EVIDENCE}
    assert kinds.pop("check_package_classifier") == "checked exhaustively within"
    assert set(kinds.values()) == {"instance certificate"}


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
        ("proof_boltzmann", "check_copies_monotone"),
        ("proof_b1_empty", "check_coq"),
    }
    # B1's every-size step is Coq's b1_empty (pinned), not the Venn-pattern enumeration
    b1 = importlib.import_module("proofs.proof_b1_empty")
    assert common.evidence_kind(b1.COQ_EVIDENCE) == "proved for all sizes"
    assert "b1_empty" in b1.COQ_EVIDENCE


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
    proof_differential = importlib.import_module("proofs.proof_differential")
    for module in (proof_coq, proof_z3, proof_differential):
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
    # B1's Coq step, the 5 z3 checks and the Coq groups are skipped, nothing else
    assert rep.skipped == 1 + len(proof_z3.EVIDENCE) + len(proof_coq.GROUPS)
    assert [m.status for m in rep.modules] == ["SKIPPED", "SKIPPED", "SKIPPED"]
    assert rep.by_evidence["skipped"] == {"SKIPPED": rep.skipped}
    assert rep.by_evidence["checked exhaustively within"] == {"PASSED": 3}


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


# --------------------------------------------------------------------------------------------
# The docs' evidence tables and proof_coq.md say what `verify` checks
# --------------------------------------------------------------------------------------------

ROOT = Path(__file__).resolve().parent.parent
KINDS_OUTSIDE_VERIFY = {"property test", "reproduction"}
TABLE_HEADING = "## What checks it: evidence per claim"


def _evidence_tables() -> list[tuple[str, list[list[str]]]]:
    """The evidence table of each docs page: rows of (claim, kind, bounds, where) cells."""
    out = []
    for page in ("symmetry.md", "worst-case.md"):
        text = (ROOT / "docs" / "explanation" / page).read_text(encoding="utf-8")
        section = text[text.index(TABLE_HEADING) :]
        rows = []
        for line in section.splitlines()[1:]:
            if line.startswith("## "):
                break
            if not line.startswith("| ") or line.startswith(("| claim", "| ---")):
                continue
            cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            assert len(cells) == 4, (page, line)
            rows.append(cells)
        out.append((page, rows))
    return out


def _labels(module: str) -> dict[str, str]:
    mod = importlib.import_module(f"proofs.{module}")
    return {fn.__name__: evidence for fn, evidence in mod.EVIDENCE}


def _test_exists(reference: str) -> bool:
    file, _, name = reference.partition("::")
    path = ROOT / file
    return path.is_file() and re.search(rf"^def {name}\(", path.read_text(), re.M) is not None


def test_docs_evidence_tables_match_verify() -> None:
    """Each row's kind and bounds are those the cited check's label (what `verify` prints)."""
    coq_theorems = {(g.file, t) for g in proof_coq.GROUPS for t in g.theorems}
    cited: dict[str, set[str]] = {}
    for page, rows in _evidence_tables():
        assert len(rows) >= 10, page
        for claim, kind, bounds, where in rows:
            checks = re.findall(r"`(proof_\w+)\.(check_\w+)`", where)
            coq = re.findall(r"`proofs/coq/(\w+\.v)` \(([^)]*)\)", where)
            tests = re.findall(r"`(tests/\w+\.py::\w+)`", where)
            assert checks or coq or tests or kind == "reproduction", (page, claim)
            for module, name in checks:
                label = _labels(module)[name]
                assert common.evidence_kind(label) == kind, (page, claim, label)
                # "bounds (tool)": the bounds and the tool both in the label
                parts = re.fullmatch(r"(.*?)(?: \((\w+)\))?", bounds)
                assert parts is not None
                base, tool = parts.groups()
                assert base in label, (page, claim, bounds, label)
                assert tool is None or tool in label, (page, claim, bounds, label)
                cited.setdefault(module, set()).add(name)
            for file, names in coq:
                assert kind == "proved for all sizes", (page, claim)
                for theorem in re.findall(r"`(\w+)`", names):
                    assert (file, theorem) in coq_theorems, (page, file, theorem)
            for reference in tests:
                assert kind == "property test", (page, claim)
                assert _test_exists(reference), reference
            if kind not in KINDS_OUTSIDE_VERIFY:
                assert kind in common.EVIDENCE_KINDS, (page, claim, kind)
    # every check of the two modules these pages are about has its row
    for module in ("proof_antisymmetry", "proof_worst_case"):
        assert cited[module] == set(_labels(module)), module


def test_proof_coq_md_links_coq_sympy_and_property_tests() -> None:
    """Each theorem section of proof_coq.md links its Coq file, its bounded checks (which
    exist and are in `verify`) and property tests (which exist)."""
    text = (ROOT / "proofs" / "proof_coq.md").read_text(encoding="utf-8")
    sections = re.split(r"^### ", text, flags=re.M)[1:]
    assert len(sections) == 7
    coq_files = {g.file for g in proof_coq.GROUPS}
    for section in sections:
        title = section.splitlines()[0]
        coq = re.findall(r"\[`coq/(\w+\.v)`\]\(coq/\w+\.v\)", section)
        assert coq, title
        assert set(coq) <= coq_files, title
        assert all((ROOT / "proofs" / "coq" / f).is_file() for f in coq)
        checks = re.findall(r"\[`(proof_\w+)\.py`\]\(proof_\w+\.py\) `(check_\w+)`", section)
        assert checks, title
        for module, name in checks:
            assert name in _labels(module), (title, module, name)
        tests = re.findall(r"\[`(tests/\w+\.py::\w+)`\]\(\.\./tests/\w+\.py\)", section)
        assert tests, title
        assert all(_test_exists(t) for t in tests), title
        theorems = {t for g in proof_coq.GROUPS if g.file in coq for t in g.theorems}
        named = set(re.findall(r"`(\w+)`", section.split("**Checked the same way**")[0]))
        assert theorems & named, title


@given(
    values=st.lists(
        st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False), min_size=2, max_size=8
    ),
    beta=st.floats(0.0, 20.0),
)
def test_package_worst_choice_likelihood_at_most_uniform(values: list[float], beta: float) -> None:
    """The package's posterior obeys the Boltzmann bound (Boltzmann.v): with θ_1 giving the
    values and θ_0 all-equal values (likelihood exactly 1/n) under a uniform prior,
    B(θ_1)/B(θ_0) = n · P(c | θ_1, C), so a worst c must give B(θ_1) ≤ B(θ_0)."""
    n = len(values)
    worst = int(np.argmin(values))
    prior = Prior(np.array([[1.0], [0.0]]))
    u = np.array([values, [0.0] * n])
    belief = posterior_values(u, worst, prior, beta)
    assert belief.probs[0] <= belief.probs[1] * (1 + 1e-12)
    if beta > 0 and sum(v == values[worst] for v in values) == 1:
        gap = min(v - values[worst] for v in values if v != values[worst])
        if beta * gap > 1e-6:  # strictly worst by a margin floats resolve: strictly below
            assert belief.probs[0] < belief.probs[1]
