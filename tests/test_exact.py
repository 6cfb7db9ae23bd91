"""Exact mode at scale: the bitwise classifier and per-case tables against the direct pipeline.

The exact mode classifies all ``(2ⁿ − 1)²`` pairs with integer bit operations and assembles
their measures from per-(set, chosen) tables; these tests pin it, number for number, to the
definitions it replaces: :func:`classify_masks` over :func:`enumerate_pairs`, and the
evaluation pipeline run on every pair.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.masks import classify_masks, classify_subset_pairs
from csmisspec_theory.core.pipeline import case_measures
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.models import BoltzmannRobot
from csmisspec_theory.reproduction.exact import exact_enumeration, worst_in_robot_set
from csmisspec_theory.reproduction.setup import WorldSetup, evaluate_setup, setup_world

FIELDS = ("code", "human_choice", "relation", "optimum", "best", "v_star")

# Rewards on a coarse lattice plus offsets below, at and above the tie tolerance: exact ties,
# ties within tol and chains of near-ties all occur.
tied_values = st.lists(
    st.tuples(st.integers(0, 3), st.sampled_from([0.0, 1e-10, 0.5e-9, 2e-9])).map(
        lambda p: p[0] + p[1]
    ),
    min_size=1,
    max_size=6,
)


@given(values=tied_values, tol=st.sampled_from([0.0, 1e-9]))
def test_bitwise_classification_is_classify_masks_over_every_pair(
    values: list[float], tol: float
) -> None:
    n = len(values)
    fast = classify_subset_pairs(values, tol=tol)
    slow = classify_masks(values, *cs.enumerate_pairs(n), tol=tol)
    for name in FIELDS:
        a, b = getattr(fast, name), getattr(slow, name)
        assert a.dtype == b.dtype
        np.testing.assert_array_equal(a, b, err_msg=name)


def test_bitwise_classification_by_hand() -> None:
    """Two options, 1.0 and 0.0; codes 1 = {0}, 2 = {1}, 3 = {0, 1} (pair (r, h) row-major)."""
    got = [str(c) for c in classify_subset_pairs([1.0, 0.0]).classes()]
    # ({0},{1}), ({1},{0}), ({1},{0,1}): the human's pick is not in C_R: DETECTABLE.
    # ({0},{0,1}): c = 0, C_R ⊂ C_H: A1; ({0,1},{0}): its swap, A2.
    # ({0,1},{1}): c = 1 ∈ C_R, C_H ⊂ C_R, the optimum 0 only in C_R: B2.
    assert got == ["EXACT", "DETECTABLE", "A1", "DETECTABLE", "EXACT", "DETECTABLE", "A2", "B2",
                   "EXACT"]  # fmt: skip


@pytest.mark.parametrize("n", [0, 13])
def test_bitwise_classification_refuses_sizes_outside_1_to_12(n: int) -> None:
    with pytest.raises(InvalidArgumentError, match="1 to 12"):
        classify_subset_pairs(np.zeros(n))


@pytest.fixture(scope="module")
def small_setup() -> WorldSetup:
    prior = cs.circle_prior(24)
    return setup_world("w", cs.paper_gridworlds()[2], prior, cs.default_theta_star(24))


@pytest.mark.parametrize("beta", [1.0, 0.25, math.inf])
def test_case_tables_give_the_pipelines_numbers_bit_for_bit(
    small_setup: WorldSetup, beta: float
) -> None:
    sub = small_setup.head(5)
    robot, human = cs.enumerate_pairs(5)
    cls = classify_masks(sub.values, robot, human, tol=1e-9)
    ok = ~cls.where("DETECTABLE")
    batch = evaluate_setup(sub, robot[ok], human[ok], beta, keep_probs=False)
    choice = cls.human_choice[ok]
    ent_h, ret_h = case_measures(sub.problem, human[ok], choice, robot_model=BoltzmannRobot(beta))
    ent_r, ret_r = case_measures(sub.problem, robot[ok], choice, robot_model=BoltzmannRobot(beta))
    np.testing.assert_array_equal(ent_h - ent_r, batch.entropy_change)
    np.testing.assert_array_equal(ret_h - ret_r, batch.regret)


def test_case_measures_refuses_a_choice_outside_its_set(small_setup: WorldSetup) -> None:
    sub = small_setup.head(3)
    with pytest.raises(InvalidArgumentError, match="member of its set"):
        case_measures(sub.problem, [[True, False, False]], [2], robot_model=BoltzmannRobot())


def _reference_summary(setup: WorldSetup, beta: float, n: int) -> dict[str, object]:
    """The exact mode's statistics the direct way: every pair through the pipeline."""
    sub = setup.head(n)
    robot, human = cs.enumerate_pairs(n)
    cls = classify_masks(sub.values, robot, human, tol=1e-9)
    ok = ~cls.where("DETECTABLE")
    batch = evaluate_setup(sub, robot[ok], human[ok], beta, keep_probs=False)
    dh = np.full(len(cls), np.nan)
    reg = np.full(len(cls), np.nan)
    dh[ok], reg[ok] = batch.entropy_change, batch.regret
    k = 2**n - 1
    idx = np.arange(len(cls))
    swap = (idx % k) * k + idx // k

    def swap_mean(values: np.ndarray, members: np.ndarray) -> float:
        if not members.any():
            return math.nan
        sel = np.flatnonzero(members & (idx < swap))
        diag = np.flatnonzero(members & (idx == swap))
        terms = (values[sel] + values[swap[sel]]).tolist() + values[diag].tolist()
        return math.fsum(terms) / float(members.sum())

    names = ["A1", "A2", "A3", "B2", "B3", "EXACT"]
    counts = {c: int(cls.where(c).sum()) for c in names}

    def means(values: np.ndarray) -> dict[str, float]:
        return {
            c: math.nan
            if not counts[c]
            else swap_mean(values, cls.where(c))
            if c == "A3"
            else float(np.mean(values[cls.where(c)]))
            for c in names
        }

    a1a2 = cls.where("A1") | cls.where("A2")
    a3 = cls.where("A3")
    sym = a1a2 | a3
    worst = ok & worst_in_robot_set(sub.values, robot, cls.human_choice)
    single = human.sum(axis=1) == 1
    return {
        "pairs": len(cls),
        "counts": counts,
        "mean_entropy_change": means(dh),
        "mean_regret": means(reg),
        "a1a2_expected_regret": swap_mean(reg, a1a2),
        "a1a2_expected_entropy_change": swap_mean(dh, a1a2),
        "a3_expected_regret": swap_mean(reg, a3),
        "a3_expected_entropy_change": swap_mean(dh, a3),
        "max_abs_antisymmetry": max(
            float(np.max(np.abs(reg[sym] + reg[swap[sym]]), initial=0.0)),
            float(np.max(np.abs(dh[sym] + dh[swap[sym]]), initial=0.0)),
        ),
        "condition_violations": int(
            np.sum(ok & ok[swap] & (cls.human_choice != cls.human_choice[swap]))
        ),
        "worst_by_class": {c: int(np.sum(worst & ~single & cls.where(c))) for c in names},
        "worst_singleton_by_class": {c: int(np.sum(worst & single & cls.where(c))) for c in names},
    }


@pytest.mark.parametrize(("world", "beta", "n"), [(0, 1.0, 5), (2, math.inf, 5), (3, 0.5, 6)])
def test_exact_mode_equals_the_pipeline_on_every_pair(world: int, beta: float, n: int) -> None:
    prior = cs.circle_prior(24)
    setup = setup_world("w", cs.paper_gridworlds()[world], prior, cs.default_theta_star(24))
    summary = exact_enumeration(setup, beta, n)
    for name, expected in _reference_summary(setup, beta, n).items():
        got = getattr(summary, name)
        # NaN (a class with no pairs) equals NaN here; every other number bit for bit.
        assert repr(got) == repr(expected), name
