"""Transitive ties (SPEC §2.2 revised; issue 17): near-ties inside the tolerance.

Values are built in clusters whose neighbours sit within ``tol`` of each other (chained gaps
such as ``0, 6e-10, 1.2e-9`` at ``tol = 1e-9``, which the old per-set rule split differently in
a tuple and its swap). Over every ordered pair of non-empty subsets of such a master set:

* whenever both orientations of a pair are non-DETECTABLE, the optimal human makes the same
  choice in both (the condition of Theorem 1, claim C9);
* through the evaluation pipeline, regret and ΔH negate exactly under the swap, and the uniform
  symmetric mixtures of the A1 ∪ A2 pairs and of the A3 pairs have expectation exactly 0.0.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.masks import classify_masks
from csmisspec_theory.core.measures import ChoicePlanner

TOL = 1e-9
M = cs.MisspecificationClass


@st.composite
def near_tied_values(draw: st.DrawFn) -> list[float]:
    """3–5 values in 1–3 clusters; inside a cluster consecutive gaps are in [0, TOL]."""
    n = draw(st.integers(3, 5))
    clusters = draw(st.integers(1, 3))
    centres = sorted(draw(st.lists(st.integers(-5, 5), min_size=clusters, max_size=clusters,
                                   unique=True)))  # fmt: skip
    values = []
    for i in range(n):
        centre = float(centres[i % clusters])
        steps = draw(st.lists(st.sampled_from([0.0, 3e-10, 6e-10, 1e-9]), min_size=0,
                              max_size=3))  # fmt: skip
        values.append(centre + sum(steps))
    return draw(st.permutations(values))


def test_the_issue_example_is_one_tie_class() -> None:
    assert cs.tie_classes([0.0, 6e-10, 1.2e-9], tol=TOL) == [0, 0, 0]
    # C_x = (a, b, z), C_y = (a, b): with the classes over the union the human's choice is the
    # same in both orientations (the first of C_H that is also in C_R).
    v = {"a": 0.0, "b": 6e-10, "z": 1.2e-9}
    x, y = ("a", "b", "z"), ("a", "b")
    assert cs.classify(x, y, v, tol=TOL).human_choice == cs.classify(y, x, v, tol=TOL).human_choice


@settings(max_examples=25)
@given(near_tied_values())
def test_swaps_share_the_choice_and_symmetric_mixtures_are_exactly_zero(
    values: list[float],
) -> None:
    n = len(values)
    features = np.array(values)[:, None]
    prior = cs.Prior([[1.0], [-1.0], [0.5]])
    problem = cs.ChoiceProblem.linear(features, prior, [1.0], ChoicePlanner(features))
    robot, human = cs.enumerate_pairs(n)
    cls = classify_masks(problem.true_values, robot, human, tol=TOL)
    k = 2**n - 1
    idx = np.arange(len(cls))
    swap = (idx % k) * k + idx // k
    ok = ~cls.where(M.DETECTABLE)
    both = ok & ok[swap]
    assert np.array_equal(cls.human_choice[both], cls.human_choice[swap][both])

    batch = cs.evaluate(problem, robot[ok], human[ok], human_model=cs.OptimalHuman(TOL),
                        robot_model=cs.BoltzmannRobot(1.0), tol=TOL)  # fmt: skip
    regret = np.full(len(cls), np.nan)
    dh = np.full(len(cls), np.nan)
    regret[ok], dh[ok] = batch.regret, batch.entropy_change
    for members in (cls.where(M.A1) | cls.where(M.A2), cls.where(M.A3)):
        assert np.array_equal(members, members[swap])  # the classes are closed under the swap
        if not members.any():
            continue
        assert np.array_equal(regret[members], -regret[swap][members])
        assert np.array_equal(dh[members], -dh[swap][members])
        pairs = [(tuple(np.flatnonzero(robot[i])), tuple(np.flatnonzero(human[i])))
                 for i in np.flatnonzero(members)]  # fmt: skip
        table = dict(zip(pairs, regret[members].tolist(), strict=True))
        mixture = cs.SymmetricDistribution(pairs)
        assert mixture.expectation(lambda x, y, t=table: t[(tuple(x), tuple(y))]) == 0.0


@given(
    st.lists(st.sampled_from([0.0, 1e-10, 5e-10, 1.0, 2.0, 2.0 + 5e-10, -3.0]), min_size=1,
             max_size=6),
    st.sampled_from([0.0, 1e-9, 0.6]),
    st.data(),
)  # fmt: skip
def test_batched_classification_equals_the_object_classifier(
    values: list[float], tol: float, data: st.DataObject
) -> None:
    """Near-tied or well separated values alike (the batched code has a fast path for the
    latter): every row of classify_masks is classify's answer."""
    n = len(values)
    rows = data.draw(st.lists(st.tuples(st.lists(st.booleans(), min_size=n, max_size=n),
                                        st.lists(st.booleans(), min_size=n, max_size=n)),
                              min_size=1, max_size=5))  # fmt: skip
    rows = [(r, h) for r, h in rows if any(r) and any(h)]
    if not rows:
        return
    robot = np.array([r for r, _ in rows])
    human = np.array([h for _, h in rows])
    batch = classify_masks(values, robot, human, tol=tol)
    reward = dict(enumerate(values))
    for p, (r, h) in enumerate(rows):
        one = cs.classify(np.flatnonzero(r).tolist(), np.flatnonzero(h).tolist(), reward, tol=tol)
        assert batch.classification(p, list(range(n))) == one
