"""evaluate_pairs' result: a lazy read-only sequence; its stacked-mask and index-list fast paths."""

from __future__ import annotations

from unittest import mock

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.masks import index_set_masks
from csmisspec_theory.core.results import PairEvaluations
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.feedback import demonstration, evaluate_masks, evaluate_pairs


@pytest.fixture(scope="module")
def setting():  # type: ignore[no-untyped-def]
    world, prior = cs.paper_gridworlds()[0], cs.circle_prior(24)
    star = cs.default_theta_star(24)
    master = cs.master_choice_set(world, prior)
    values = np.array([t.return_under(star) for t in master])
    rng = np.random.default_rng(3)
    pairs = []
    while len(pairs) < 30:
        human = rng.random(len(master)) < 0.5
        if not human.any():
            continue
        robot = rng.random(len(master)) < 0.5
        robot[np.flatnonzero(human)[np.argmax(values[human])]] = True
        pairs.append((robot, human))
    return world, prior, star, master, pairs


def test_the_sequence_builds_each_object_once_and_indexes_like_a_list(setting) -> None:  # type: ignore[no-untyped-def]
    world, prior, star, master, pairs = setting
    out = evaluate_pairs(world, master, pairs, star, prior)
    assert isinstance(out, PairEvaluations)
    assert len(out) == len(pairs)
    assert out[3] is out[3]  # built on first access, then kept
    assert out[-1] is out[len(pairs) - 1]
    assert out[2:5] == [out[2], out[3], out[4]]
    assert list(out) == [out[p] for p in range(len(pairs))]
    with pytest.raises(IndexError):
        out[len(pairs)]
    np.testing.assert_array_equal(out.batch.regret, [e.regret for e in out])


def test_each_object_is_the_single_pair_evaluation(setting) -> None:  # type: ignore[no-untyped-def]
    world, prior, star, master, pairs = setting
    out = evaluate_pairs(world, master, pairs, star, prior)
    for p in (0, 7, 29):
        robot, human = (np.flatnonzero(side).tolist() for side in pairs[p])
        one = cs.evaluate_pair(
            world, [master[i] for i in robot], [master[i] for i in human], star, prior
        )
        assert out[p].regret == one.regret
        assert out[p].entropy_change == one.entropy_change
        assert out[p].classification.code is one.classification.code


def test_stacked_masks_and_parsed_sets_give_the_same_numbers(setting) -> None:  # type: ignore[no-untyped-def]
    world, prior, star, master, pairs = setting
    fast = evaluate_pairs(world, master, pairs, star, prior)
    # One pair as index lists forces the per-pair parse for the whole batch.
    mixed = [(np.flatnonzero(pairs[0][0]).tolist(), pairs[0][1]), *pairs[1:]]
    slow = evaluate_pairs(world, master, mixed, star, prior)
    np.testing.assert_array_equal(fast.batch.regret, slow.batch.regret)
    np.testing.assert_array_equal(fast.batch.entropy_change, slow.batch.entropy_change)


def test_the_fast_path_keeps_the_parse_errors(setting) -> None:  # type: ignore[no-untyped-def]
    world, prior, star, master, pairs = setting
    empty = (np.zeros(len(master), dtype=bool), pairs[0][1])
    with pytest.raises(InvalidArgumentError, match=r"pairs\[1\] robot set is empty"):
        evaluate_pairs(world, master, [pairs[0], empty], star, prior)
    stacked = np.array(pairs[:2])  # an array of pairs is not a sequence of (robot, human)
    with pytest.raises(InvalidTypeError, match=r"pairs\[0\]"):
        evaluate_pairs(world, master, list(stacked), star, prior)


def test_objects_need_the_kept_beliefs(setting) -> None:  # type: ignore[no-untyped-def]
    world, prior, star, master, pairs = setting
    robot = np.array([r for r, _ in pairs])
    human = np.array([h for _, h in pairs])
    batch = evaluate_masks(world, master, robot, human, star, prior, keep_probs=False)
    with pytest.raises(InvalidArgumentError, match="keep_probs=False"):
        batch.objects(master)


def _tiny():  # type: ignore[no-untyped-def]
    world = cs.Gridworld(np.array([[0, 0.5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
    prior = cs.circle_prior(36)
    return world, prior, cs.default_theta_star(36), cs.master_choice_set(world, prior)


TINY = _tiny()
N = len(TINY[3])


def valid_sides(n: int = N) -> st.SearchStrategy[object]:
    """A valid set of master indices in any accepted form (a mask, a list, a tuple, a range…)."""
    members = st.sets(st.integers(0, n - 1), min_size=1)
    return st.one_of(
        members.map(sorted),
        members.map(lambda m: tuple(sorted(m, reverse=True))),
        members.map(frozenset),
        members.map(lambda m: [np.int64(i) for i in m]),
        st.integers(1, n).map(range),
        members.map(lambda m: np.isin(np.arange(n), list(m))),
    )


def any_sides(n: int = N) -> st.SearchStrategy[object]:
    """Mostly valid sides (3 in 4), and each way a side can be wrong."""
    wrong = st.one_of(
        st.just([]),
        st.just([1, 1]),
        st.just([n]),
        st.just(np.zeros(n, dtype=bool)),
        st.just(np.ones(n + 1, dtype=bool)),
        st.lists(st.integers(-2, n + 1), min_size=1, max_size=4),  # out of range, repeated
        st.just([0, True]),
        st.just([0.0]),
        st.just("01"),
        st.just(7),
        st.just([2**70]),
        st.just(np.array([0, 1])),
    )
    return st.integers(0, 3).flatmap(lambda k: wrong if k == 0 else valid_sides(n))


def _outcome(pairs: list[object]) -> object:
    """What evaluate_pairs does with ``pairs``: its arrays, or the error's type and message."""
    world, prior, star, master = TINY
    try:
        out = evaluate_pairs(world, master, pairs, star, prior)
    except Exception as error:  # the error itself is the outcome compared
        return type(error), str(error)
    batch = out.batch if len(out) else None
    if batch is None:
        return []
    return [
        batch.regret.tolist(),
        batch.entropy_change.tolist(),
        batch.classification.code.tolist(),
    ]


@given(
    st.lists(
        st.tuples(any_sides(), any_sides()).flatmap(
            lambda pair: st.sampled_from([pair, list(pair)])
        ),
        max_size=5,
    )
)
def test_index_lists_parsed_at_once_give_todays_results_and_first_error(pairs) -> None:  # type: ignore[no-untyped-def]
    """The vectorised parse changes nothing: the same numbers, or the same first error."""
    fast = _outcome(pairs)
    with mock.patch.object(demonstration, "index_set_masks", return_value=None):
        reference = _outcome(pairs)  # every side parsed one by one, in order
    assert fast == reference


@given(st.lists(valid_sides(), min_size=1, max_size=8))
def test_index_set_masks_are_the_members(sets) -> None:  # type: ignore[no-untyped-def]
    masks = index_set_masks(sets, N)
    assert masks is not None
    for mask, side in zip(masks, sets, strict=True):
        members = np.flatnonzero(side) if isinstance(side, np.ndarray) else [int(i) for i in side]
        assert mask.tolist() == [c in set(members) for c in range(N)]


@pytest.mark.parametrize(
    "bad", [[0, 0], [N], [-1], [True], [0.0], "0", np.array([0]), np.ones(N + 1, dtype=bool)]
)
def test_index_set_masks_leave_every_invalid_side_to_the_careful_parse(bad: object) -> None:
    assert index_set_masks([[0], bad], N) is None
