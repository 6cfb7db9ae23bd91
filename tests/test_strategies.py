"""The public hypothesis strategies build what they promise (checked with the classifier).

The strategies construct pairs from each class's definition; the classifier is an independent
implementation of the same definitions, so agreement checks both.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

import csmisspec_theory as cs
from csmisspec_theory.strategies import (
    choice_set_pairs,
    choice_sets,
    feature_matrices,
    priors,
    rewards,
)

BUILDABLE = ["A1", "A2", "A3", "B2", "B3", "EXACT", "DETECTABLE"]


@pytest.mark.parametrize("code", BUILDABLE)
@pytest.mark.parametrize("distinct", [False, True])
@given(data=st.data())
def test_pairs_have_the_requested_code(code: str, distinct: bool, data: st.DataObject) -> None:
    pair = data.draw(choice_set_pairs(code, distinct_rewards=distinct, max_size=5))
    result = cs.classify(pair.robot, pair.human, pair.reward)
    assert str(result.code) == code
    assert str(pair.code) == code
    assert 1 <= len(pair.robot) <= 5
    assert 1 <= len(pair.human) <= 5
    if distinct:
        assert len(set(pair.reward.values())) == len(pair.reward)


@pytest.mark.parametrize("code", BUILDABLE)
@given(data=st.data())
def test_pairs_follow_one_master_order(code: str, data: st.DataObject) -> None:
    pair = data.draw(choice_set_pairs(code))
    position = {c: i for i, c in enumerate(pair.master)}
    for s in (pair.robot, pair.human):
        assert [position[c] for c in s] == sorted(position[c] for c in s)
    assert set(pair.master) == set(pair.robot) | set(pair.human)


@pytest.mark.parametrize(
    ("code", "max_size"), [("A1", 1), ("A3", 1), ("B3", 1), ("B2", 0), ("EXACT", 0)]
)
def test_impossible_requests_raise_invalid_argument(code: str, max_size: int) -> None:
    with pytest.raises(InvalidArgument, match="max_size"):
        choice_set_pairs(code, max_size=max_size)


@pytest.mark.parametrize("code", ["B1", "UNCLASSIFIED", "Z9"])
def test_unbuildable_codes_raise_invalid_argument(code: str) -> None:
    with pytest.raises(InvalidArgument, match="code"):
        choice_set_pairs(code)


@given(choice_sets(min_size=2, max_size=5))
def test_choice_sets_are_valid(choices: list[int]) -> None:
    assert 2 <= len(choices) <= 5
    assert cs.as_choice_set(choices) == tuple(choices)


@given(st.data())
def test_rewards_cover_the_choices(data: st.DataObject) -> None:
    choices = data.draw(choice_sets())
    distinct = data.draw(st.booleans())
    v = data.draw(rewards(choices, distinct=distinct))
    assert list(v) == choices
    assert all(np.isfinite(x) for x in v.values())
    if distinct:
        assert len(set(v.values())) == len(v)


@given(priors(min_k=2, max_k=6, dim=st.integers(1, 3)))
def test_priors_are_normalised(prior: cs.Prior) -> None:
    assert 2 <= prior.k <= 6
    assert np.isclose(prior.weights.sum(), 1.0)
    assert np.all(prior.weights >= 0)


@given(feature_matrices(min_rows=2, max_rows=4, min_dim=3, max_dim=3))
def test_feature_matrices_have_the_requested_shape(f: np.ndarray) -> None:
    assert f.ndim == 2
    assert 2 <= f.shape[0] <= 4
    assert f.shape[1] == 3
    assert np.all(np.isfinite(f))


def test_bad_sizes_raise_invalid_argument() -> None:
    with pytest.raises(InvalidArgument):
        choice_sets(min_size=0)
    with pytest.raises(InvalidArgument):
        priors(min_k=3, max_k=2)
