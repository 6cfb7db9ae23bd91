"""evaluate_pairs' result: a lazy read-only sequence, and its stacked-mask fast path."""

from __future__ import annotations

import numpy as np
import pytest

import csmisspec_theory as cs
from csmisspec_theory.core.results import PairEvaluations
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.feedback import evaluate_masks, evaluate_pairs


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
