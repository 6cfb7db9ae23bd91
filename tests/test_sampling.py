"""Class-conditional samplers and the vectorised classifier (SPEC §4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.masks import classify_masks
from csmisspec_theory.core.sampling import (
    enumerate_pairs,
    sample_class_tuples,
    sample_tuples,
    swap,
)

CLASSES = ["A1", "A2", "A3", "B2", "B3"]
values_st = st.lists(st.integers(-3, 3).map(float), min_size=3, max_size=9)


def _masks(pairs: list[tuple[tuple[int, ...], tuple[int, ...]]], n: int):
    r = np.zeros((len(pairs), n), dtype=bool)
    h = np.zeros_like(r)
    for i, (a, b) in enumerate(pairs):
        r[i, list(a)] = True
        h[i, list(b)] = True
    return r, h


@pytest.mark.parametrize("method", ["sequential", "vectorised"])
@pytest.mark.parametrize("code", CLASSES)
@given(values=values_st, seed=st.integers(0, 2**32 - 1))
def test_every_sampled_tuple_has_the_class(
    code: str, method: str, values: list[float], seed: int
) -> None:
    """Each tuple, built from the class's definition, is classified as that class."""
    rng = np.random.default_rng(seed)
    try:
        pairs = sample_tuples(values, code, 3, rng, method=method)  # type: ignore[arg-type]
    except cs.ImpossibleRequestError:
        return
    assert len(pairs) == len(set(pairs)) == 3
    reward = dict(enumerate(values))
    for robot, human in pairs:
        assert list(robot) == sorted(robot)
        assert list(human) == sorted(human)
        result = cs.classify(robot, human, reward, tol=1e-9)
        assert str(result.code) == code
        assert result.human_choice in robot


def test_mirror_mode_gives_exact_swaps() -> None:
    values = np.arange(8, dtype=float)[::-1]
    out = sample_class_tuples(values, np.random.default_rng(3), per_class=6, a2="mirror")
    assert out[cs.MisspecificationClass.A2] == [swap(p) for p in out[cs.MisspecificationClass.A1]]
    for code, pairs in out.items():
        for r, h in pairs:
            assert cs.classify(r, h, dict(enumerate(values)), tol=1e-9).code is code


def test_independent_a2_and_symmetric_a3() -> None:
    values = np.array([0.5, 2.0, 1.0, -1.0, 3.0, 0.0, 1.5])
    out = sample_class_tuples(
        values, np.random.default_rng(5), per_class=6, a2="independent", a3="symmetric"
    )
    a3 = out[cs.MisspecificationClass.A3]
    assert len(a3) == len(set(a3)) == 6
    assert {swap(p) for p in a3} == set(a3)
    for r, h in out[cs.MisspecificationClass.A2]:
        assert set(r) > set(h)


def test_same_seed_same_tuples() -> None:
    values = np.linspace(0, 1, 9)
    a = sample_class_tuples(values, np.random.default_rng(11), per_class=5)
    b = sample_class_tuples(values, np.random.default_rng(11), per_class=5)
    assert a == b


@pytest.mark.parametrize(
    ("values", "code", "size", "match"),
    [
        ([1.0, 2.0], "B3", 1, "at least 3"),
        ([1.0, 1.0, 1.0], "B2", 1, "same reward"),
        ([1.0, 2.0], "A1", 5, "distinct A1 tuples"),
        ([1.0], "A1", 1, "at least 2"),
    ],
)
def test_impossible_requests_say_why(values, code, size, match) -> None:
    with pytest.raises(cs.ImpossibleRequestError, match=match):
        sample_tuples(values, code, size, np.random.default_rng(0))


def test_bad_arguments() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(cs.InvalidArgumentError, match="B1"):
        sample_tuples([1.0, 2.0], "B1", 1, rng)
    with pytest.raises(cs.InvalidArgumentError, match="EXACT"):
        sample_tuples([1.0, 2.0], "EXACT", 1, rng)
    with pytest.raises(cs.InvalidArgumentError, match="even"):
        sample_tuples([1.0, 2.0, 3.0], "A3", 3, rng, symmetric=True)
    with pytest.raises(cs.InvalidArgumentError, match="finite"):
        sample_tuples([1.0, float("nan")], "A1", 1, rng)
    with pytest.raises(cs.InvalidArgumentError, match="mirror"):
        sample_class_tuples([1.0, 2.0, 3.0], rng, classes=["A2"])


@given(st.lists(st.integers(-2, 2).map(float), min_size=1, max_size=4))
def test_vectorised_classifier_matches_classify_on_every_pair(values: list[float]) -> None:
    """Exhaustively over all ordered pairs of non-empty subsets, with ties."""
    n = len(values)
    robot, human = enumerate_pairs(n)
    assert robot.shape == ((2**n - 1) ** 2, n)
    out = classify_masks(values, robot, human, tol=1e-9)
    reward = dict(enumerate(values))
    for i in range(robot.shape[0]):
        r = tuple(int(j) for j in np.flatnonzero(robot[i]))
        h = tuple(int(j) for j in np.flatnonzero(human[i]))
        result = cs.classify(r, h, reward, tol=1e-9)
        assert out.classification(i, range(n)) == result


def test_enumerate_pairs_bounds() -> None:
    with pytest.raises(cs.InvalidArgumentError):
        enumerate_pairs(13)
    r, h = enumerate_pairs(2)
    assert {(tuple(a), tuple(b)) for a, b in zip(r, h, strict=True)} == {
        (a, b)
        for a in [(True, False), (False, True), (True, True)]
        for b in [(True, False), (False, True), (True, True)]
    }
