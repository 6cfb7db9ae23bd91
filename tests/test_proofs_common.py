"""The proof helpers can fail: each rejects a false claim (so a PASS means something)."""

from __future__ import annotations

import sympy as sp
from csmisspec_theory.proofs._common import (
    check_equal,
    check_nonnegative,
    classify,
    nonempty_subsets,
    optimal_human_choice,
    weak_orderings,
)


def test_check_equal_rejects_nonzero_residual() -> None:
    x = sp.Symbol("x", positive=True)
    assert check_equal("true", (x**2 - 1) / (x - 1), x + 1).passed
    assert not check_equal("false", (x**2 - 1) / (x - 1), x).passed


def test_certificate_rejects_indefinite_and_zero() -> None:
    u, w = sp.symbols("u w", positive=True)
    assert check_nonnegative("ok", u * w / (u + w) ** 2, [u, w], strict=True).passed
    assert not check_nonnegative("indefinite", u - w, [u, w]).passed
    assert not check_nonnegative("zero is not > 0", u - u, [u], strict=True).passed


def test_finite_model_sizes() -> None:
    assert [len(weak_orderings(n)) for n in range(1, 6)] == [1, 3, 13, 75, 541]
    assert len(nonempty_subsets(5)) == 31


def test_naive_classifier_examples() -> None:
    v = {"a": 3, "b": 2, "c": 1, "d": 0}
    assert classify(("a", "b"), ("a", "b", "c"), v) == "A1"
    assert classify(("a", "b", "c"), ("a", "b"), v) == "A2"
    assert classify(("a", "b", "d"), ("a", "c"), v) == "A3"
    assert classify(("a", "b", "c"), ("b", "c"), v) == "B2"
    assert classify(("a", "c"), ("c", "d"), v) == "B3"
    assert classify(("a", "c"), ("b", "c"), v) == "DETECTABLE"
    assert classify(("a", "c", "d"), ("c", "b", "d"), {**v, "b": 2}) == "DETECTABLE"
    assert classify(("b", "c"), ("a", "b", "c"), v, human_choice="c") == "UNCLASSIFIED"
    assert classify(("a", "b"), ("b", "a"), v) == "EXACT"
    tied = {"a": 1, "b": 1}
    assert optimal_human_choice(("b",), ("a", "b"), tied) == "b"  # prefers one in C_R
    assert optimal_human_choice(("a", "b"), ("b", "a"), tied) == "b"  # then C_H's order
