"""Every break listed in issue 17 makes ``csmisspec verify`` print FAILED and exit non-zero.

Each break is planted on a *copy*: the ``proofs/`` folder is copied to a temporary directory,
one file of the copy is edited (or the package's tie rule is replaced by an edited copy of its
source), the copy is installed as ``csmisspec_theory.proofs`` for the duration of the test, and
the real ``csmisspec verify`` command runs on it (restricted, through the copy's ``MODULES``, to
the modules the break concerns, to keep the suite fast). The originals are never touched; the
unbroken copy passes, so each failure is the break's doing.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import re
import shutil
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import pytest
from click.testing import CliRunner, Result
from csmisspec_theory.proofs._common import labelled

import csmisspec_theory
from csmisspec_theory.cli import main

PACKAGE = "csmisspec_theory.proofs"
SOURCE = Path(importlib.import_module(PACKAGE).__file__ or "").resolve().parent


@dataclass(frozen=True)
class Edit:
    """Replace ``old`` (which must occur exactly once) by ``new`` in ``file`` of the copy."""

    file: str
    old: str
    new: str


def planted_copy(root: Path, edits: Sequence[Edit], modules: Sequence[str]) -> Path:
    """A copy of ``proofs/`` under ``root`` with ``edits`` applied and ``MODULES = modules``."""
    copy = root / "proofs_copy"
    shutil.copytree(SOURCE, copy, ignore=shutil.ignore_patterns("__pycache__", "*.vo*", "*.glob"))
    init = copy / "__init__.py"
    text = init.read_text()
    start = text.index("MODULES: list[str] = [")
    end = text.index("\n]", start) + 2
    init.write_text(text[:start] + f"MODULES: list[str] = {list(modules)!r}" + text[end:])
    for edit in edits:
        path = copy / edit.file
        text = path.read_text()
        assert text.count(edit.old) == 1, f"{edit.file}: {edit.old!r} must occur exactly once"
        path.write_text(text.replace(edit.old, edit.new))
    return copy


@contextmanager
def installed(copy: Path) -> Iterator[ModuleType]:
    """Install ``copy`` as ``csmisspec_theory.proofs`` (and its submodules), then restore."""
    saved = {k: v for k, v in sys.modules.items() if k == PACKAGE or k.startswith(PACKAGE + ".")}
    saved_attr = getattr(csmisspec_theory, "proofs", None)
    for key in saved:
        del sys.modules[key]
    spec = importlib.util.spec_from_file_location(
        PACKAGE, copy / "__init__.py", submodule_search_locations=[str(copy)]
    )
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[PACKAGE] = module
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        for key in [k for k in sys.modules if k == PACKAGE or k.startswith(PACKAGE + ".")]:
            del sys.modules[key]
        sys.modules.update(saved)
        if saved_attr is not None:
            csmisspec_theory.proofs = saved_attr


def run_verify(copy: Path) -> Result:
    """``csmisspec verify`` on the installed copy (wide console, so nothing is truncated)."""
    with installed(copy):
        return CliRunner().invoke(main, ["verify"], env={"COLUMNS": "400"})


def failed_checks(result: Result) -> list[str]:
    """The ``module: check`` names after the ``Error:`` line ``verify`` ends with (joined by
    "; ", so a name that contains "; " comes back in pieces: count with `n_failed`)."""
    lines = [line for line in result.output.splitlines() if line.startswith("Error: ")]
    if not lines:
        return []
    _, _, names = lines[-1].partition("failed or were skipped: ")
    return names.split("; ")


def n_failed(result: Result) -> int:
    """How many checks ``verify`` reports as failed (its ``Error: N of M checks`` line)."""
    match = re.search(r"^Error: (\d+) of \d+ checks failed", result.output, re.MULTILINE)
    return int(match.group(1)) if match else 0


def assert_fails(result: Result, *expected: str) -> None:
    """``verify`` printed FAILED, exited non-zero without a traceback, naming ``expected``."""
    assert result.exception is None or isinstance(result.exception, SystemExit), result.output
    assert result.exit_code == 1, result.output
    assert "FAILED" in result.output
    assert "Traceback" not in result.output
    failed = failed_checks(result)
    for name in expected:
        assert any(name in f for f in failed), (name, failed)


# --------------------------------------------------------------------------------------------
# The unbroken copy passes (so every failure below is the planted break's doing)
# --------------------------------------------------------------------------------------------


def test_unbroken_copy_passes(tmp_path: Path) -> None:
    result = run_verify(planted_copy(tmp_path, [], ["proof_antisymmetry", "proof_worst_case"]))
    assert result.exit_code == 0, result.output
    assert "FAILED" not in result.output
    assert "checks passed, none failed" in result.output


# --------------------------------------------------------------------------------------------
# proof_antisymmetry: a broken Boltzmann model fails the derivation
# --------------------------------------------------------------------------------------------

ANTI = "proof_antisymmetry.py"


BOTH = ("Regret(C_x,C_y) = −Regret(C_y,C_x)", "ΔH(C_x,C_y) = −ΔH(C_y,C_x)")


@pytest.mark.parametrize(
    ("edit", "step", "failing"),
    [
        pytest.param(
            Edit(ANTI, "return sp.exp(beta * reward[k, choice]) / z", "return sp.Integer(7)"),
            "(1) Eq. 1: side",
            BOTH,
            id="likelihood-of-7",
        ),
        pytest.param(
            Edit(
                ANTI,
                "unnorm = [likelihood(side, k, choice, choice_set) * PRIOR[side][k] for k",
                "unnorm = [likelihood(side, k, choice, choice_set) for k",
            ),
            "(2) Eq. 2: posterior ≠ closed form",
            BOTH,
            id="posterior-ignores-prior",
        ),
        pytest.param(
            Edit(
                ANTI,
                "return G(*mean_theta(side, posterior(side, choice, choice_set)))",
                "return G(*mean_theta(side, posterior(side, choice, choice_set[:-1])))",
            ),
            "(4) same world: residual = ",
            BOTH[:1],  # ΔH does not use the return R(C, c), so only regret breaks
            id="set-read-as-a-list",
        ),
    ],
)
def test_broken_model_fails_antisymmetry(
    tmp_path: Path, edit: Edit, step: str, failing: tuple[str, ...]
) -> None:
    copy = planted_copy(tmp_path, [edit], ["proof_antisymmetry"])
    result = run_verify(copy)
    assert_fails(result, *failing)
    with installed(copy) as planted:
        module = importlib.import_module(f"{planted.__name__}.proof_antisymmetry")
        regret = module.check_regret()
    assert not regret.passed
    assert step in regret.detail, regret.detail


# --------------------------------------------------------------------------------------------
# The breaks
# --------------------------------------------------------------------------------------------

WORST_HUMAN = [
    Edit(
        "_common.py",
        "best = max(_value(v, c) for c in human)",
        "best = min(_value(v, c) for c in human)",
    ),
    Edit(
        "_common.py",
        "maximisers = [c for c in human if _value(v, c) >= best]",
        "maximisers = [c for c in human if _value(v, c) <= best]",
    ),
]


def test_human_who_picks_the_worst(tmp_path: Path) -> None:
    copy = planted_copy(
        tmp_path, WORST_HUMAN, ["proof_worst_case", "proof_b1_empty", "proof_zero_expectation"]
    )
    assert_fails(
        run_verify(copy),
        "proof_worst_case: C7: c_H strictly worst",
        "proof_zero_expectation: swap table",
    )


def test_claim_p_decreases_when_c_h_is_best(tmp_path: Path) -> None:
    """The β-certificate of "P decreases" with c_H *best* (gaps −d_j) must not pass."""
    edits = [
        Edit(
            "proof_worst_case.py",
            "prob = 1 / (1 + sp.Add(*[sp.exp(BETA * g) for g in d]))",
            "prob = 1 / (1 + sp.Add(*[sp.exp(-BETA * g) for g in d]))",
        ),
        Edit(
            "proof_worst_case.py",
            "{sp.exp(BETA * g): xi for g, xi in zip(d, x, strict=True)}",
            "{sp.exp(-BETA * g): xi for g, xi in zip(d, x, strict=True)}",
        ),
    ]
    copy = planted_copy(tmp_path, edits, ["proof_worst_case"])
    result = run_verify(copy)
    assert_fails(result, "strictly decreases in β")
    assert n_failed(result) == 1


def test_proofs_tie_rule_disabled(tmp_path: Path) -> None:
    """The transcription's prefer-in-C_R rule dropped: the C9 swap certificates must fail."""
    edit = Edit("_common.py", "return (in_robot or maximisers)[0]", "return maximisers[0]")
    copy = planted_copy(tmp_path, [edit], ["proof_zero_expectation"])
    assert_fails(run_verify(copy), "swap table: A1↔A2")


def test_package_tie_rule_disabled(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The package's prefer-in-C_R rule dropped (on a copy of its source): proof_small_worlds,
    whose certificates cover the package's human and classifier, must fail."""
    masks = importlib.import_module("csmisspec_theory.core.masks")
    source = inspect.getsource(masks.classify_masks)
    assert source.count("pref = cand & r\n") == 1
    namespace = dict(vars(masks))
    exec(
        compile(source.replace("pref = cand & r\n", "pref = cand & False\n"), "<planted>", "exec"),
        namespace,
    )
    planted = namespace["classify_masks"]
    original = masks.classify_masks
    for module in list(sys.modules.values()):
        if getattr(module, "classify_masks", None) is original:
            monkeypatch.setattr(module, "classify_masks", planted)
    copy = planted_copy(tmp_path, [], ["proof_small_worlds"])
    assert_fails(run_verify(copy), "OptimalHuman and classify_masks give the SPEC §2.2 choice")


@pytest.mark.parametrize(
    ("old", "new", "claim"),
    [
        pytest.param(
            'strict2["B3"] > 0 and strict1["B2"] > 0 and set(strict1) == {"B2"}',
            'strict2["B3"] > 0 and strict1["B2"] > 0 and set(strict1) == {"B3"}',
            "C7, both cases occur",
            id="singleton-claimed-B3",
        ),
        pytest.param(
            'strict2["B3"] > 0 and strict1["B2"] > 0 and set(strict1) == {"B2"}',
            'strict2["B3"] > 0 and strict1["B3"] > 0',
            "C7, both cases occur",
            id="both-cases-claimed-B3",
        ),
        pytest.param(
            'routes["neither"] == 0 and routes["tie in C_H"] > 0',
            'routes["neither"] > 0 and routes["tie in C_H"] > 0',
            "B2 (c_H weakly worst, not best in C_R) only via a tie",
            id="B2-without-ties-claimed",
        ),
        pytest.param(
            "tie = any(v[e] == v[c] for e in human if e != c)",
            "tie = False",
            "B2 (c_H weakly worst, not best in C_R) only via a tie",
            id="ties-not-counted",
        ),
    ],
)
def test_side_claims_are_asserted(tmp_path: Path, old: str, new: str, claim: str) -> None:
    """A wrong side claim of proof_worst_case.md ("both cases occur", "B2 only via ties")."""
    copy = planted_copy(tmp_path, [Edit("proof_worst_case.py", old, new)], ["proof_worst_case"])
    result = run_verify(copy)
    assert_fails(result, claim)
    assert n_failed(result) == 1


def test_posterior_formula_wrong_beyond_two_elements(tmp_path: Path) -> None:
    """An exact posterior that is right for |C| ≤ 2 only: the all-sizes certificate catches it
    (the |C| ≤ 2 comparison alone, the only one before issue 17, does not)."""
    edit = Edit(
        "proof_small_worlds.py",
        "zs.append(sp.Poly(sp.Add(*[T ** (e - low) for e in exps]), T, domain=sp.ZZ))",
        "zs.append(sp.Poly(sp.Add(*[T ** (e - low) for e in exps[:2]]), T, domain=sp.ZZ))",
    )
    copy = planted_copy(tmp_path, [edit], ["proof_small_worlds"])
    with installed(copy) as planted:
        module = importlib.import_module(f"{planted.__name__}.proof_small_worlds")
        small = module.check_posterior_forms()
        every = labelled("instance certificate", module.check_posterior_all_sizes)
    assert small.passed, small.detail
    assert every.status == "FAILED", every.detail
    assert "mismatches: none" not in every.detail


# --------------------------------------------------------------------------------------------
# Issue 23: a weakened statement fails even when its proof still compiles
# --------------------------------------------------------------------------------------------

SPEC_C7 = "C9 and C7 for SPEC §2.2's tie classes"
BOLTZMANN = "Boltzmann: c_H worst in C_R"


@pytest.mark.skipif(shutil.which("coqc") is None, reason="coqc not installed")
@pytest.mark.parametrize(
    ("edits", "group", "weakened"),
    [
        pytest.param(
            [
                Edit(
                    "coq/TieClasses.v",
                    "  (v : X -> Q) R H c,\n  hchoice X eq_dec",
                    "  (v : X -> Q) R H c,\n  False -> hchoice X eq_dec",
                ),
                Edit(
                    "coq/TieClasses.v",
                    "  intros X eq_dec v R H c Hc HcR Hr Hw Hh.",
                    "  intros X eq_dec v R H c _ Hc HcR Hr Hw Hh.",
                ),
            ],
            SPEC_C7,
            ["c7_spec_tol0"],
            id="false-premise-C7",
        ),
        pytest.param(
            [
                Edit(
                    "coq/Boltzmann.v",
                    "  P c C <= 1 / INR (length C).\nProof.\n  intros c C Hin Hb Hw.\n",
                    "  P c C <= 1 / INR (length C) \\/ True.\nProof.\n"
                    "  intros c C Hin Hb Hw; left.\n",
                ),
            ],
            BOLTZMANN,
            ["boltzmann_worst_at_most_uniform"],
            id="or-true-conclusion-Boltzmann",
        ),
    ],
)
def test_weakened_statement_fails(
    tmp_path: Path, edits: list[Edit], group: str, weakened: list[str]
) -> None:
    copy = planted_copy(tmp_path, edits, ["proof_coq"])
    with installed(copy) as planted:
        result = CliRunner().invoke(main, ["verify"], env={"COLUMNS": "400"})
        build = importlib.import_module(f"{planted.__name__}.proof_coq").project_build()
    assert_fails(result, f"proof_coq: {group}")
    assert n_failed(result) == 1
    assert all(run.ok for run in build.runs.values())  # the weakened proofs still compile
    assert [t for t, why in build.statements.items() if why] == weakened
    assert all(build.statements[t].startswith("compiled statement differs") for t in weakened)


def test_missing_tools_are_named_in_the_summary(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without coqc and z3 verify passes, but its last line names what was not checked; with
    --require-all it fails."""
    proofs = importlib.import_module(PACKAGE)
    coq = importlib.import_module(f"{PACKAGE}.proof_coq")
    z3_module = importlib.import_module(f"{PACKAGE}.proof_z3")
    monkeypatch.setattr(coq, "coqc_path", lambda: None)
    monkeypatch.setattr(z3_module, "z3", None)
    monkeypatch.setattr(proofs, "MODULES", ["proof_z3", "proof_coq", "proof_differential"])
    result = CliRunner().invoke(main, ["verify"], env={"COLUMNS": "400"})
    assert result.exit_code == 0, result.output
    last = result.output.strip().splitlines()[-1]
    assert last.startswith("0 of 17 checks passed, none failed; not checked: proof_z3 (5 checks")
    for module in ("proof_z3", "proof_coq (10 checks", "proof_differential (2 checks"):
        assert module in last
    assert "coqc not found" in last
    assert "z3-solver is not installed" in last
    assert "skipped (not checked)" in result.output
    strict = CliRunner().invoke(main, ["verify", "--require-all"], env={"COLUMNS": "400"})
    assert strict.exit_code == 1
    assert "17 of 17 checks failed or were skipped" in strict.output
