"""The A1–B3 classifier (SPEC §2.2, paper Section 3 and Table 1).

The classifier is checked three ways:

* against a naive transcription of SPEC §2.2 written here from the SPEC text (``_oracle``),
  exhaustively over every ordered pair of non-empty subsets of master sets of size ≤ 4, with
  every weak ordering of the rewards, with and without an explicit human choice, with and
  without a tolerance, and with hypothesis over larger universes and arbitrary set orders;
* against the defining conditions of each code (``_assert_definition``);
* on pairs constructed from the definition of each class (hypothesis), the swap laws and the
  paper's worst-case claim C7.
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Hashable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs

MC = cs.MisspecificationClass
REL = cs.Relation
LOC = cs.Location


# --------------------------------------------------------------------------------------------
# An independent transcription of SPEC §2.2 (deliberately naive: lists and loops).
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Expected:
    code: str
    relation: str
    optimum: str
    best: Hashable
    human_choice: Hashable


def _oracle(
    robot: Sequence[Hashable],
    human: Sequence[Hashable],
    v: Mapping[Hashable, float],
    human_choice: Hashable | None = None,
    tol: float = 0.0,
) -> Expected:
    """SPEC §2.2, read literally."""
    robot, human = list(robot), list(human)
    in_r = lambda x: x in robot  # noqa: E731
    in_h = lambda x: x in human  # noqa: E731

    # The relation.
    r_in_h = all(in_h(x) for x in robot)
    h_in_r = all(in_r(x) for x in human)
    if r_in_h and h_in_r:
        rel = "EQUAL"
    elif r_in_h:
        rel = "SUBSET"
    elif h_in_r:
        rel = "SUPERSET"
    elif any(in_h(x) for x in robot):
        rel = "INTERSECTING"
    else:
        rel = "DISJOINT"

    # v* over the union. Tie classes (SPEC §2.2, revised): sort the union's values; a gap
    # larger than tol between neighbours starts a new class. "x attains v*" means x is in the
    # highest class; "x maximises v over C_H" means x is in the highest class present in C_H.
    union = list(dict.fromkeys(robot + human))
    max(v[x] for x in union)
    ranked = sorted(union, key=lambda x: -v[x])
    level = {ranked[0]: 0}
    for above, below in itertools.pairwise(ranked):
        level[below] = level[above] + (1 if v[above] - v[below] > tol else 0)

    def attains(x: Hashable) -> bool:
        return level[x] == 0

    # The human's choice: a maximiser over C_H, preferring one in C_R, then the first in the
    # order of C_H.
    if human_choice is None:
        top_level = min(level[x] for x in human)
        maximisers = [x for x in human if level[x] == top_level]
        preferred = [x for x in maximisers if in_r(x)]
        c_h = preferred[0] if preferred else maximisers[0]
    else:
        c_h = human_choice

    # Where the optimum lies, and one optimal element, in the order of C_R then C_H.
    order: list[Hashable] = []
    for x in robot + human:
        if x not in order:
            order.append(x)
    regions = [
        ("BOTH", [x for x in order if in_r(x) and in_h(x)]),
        ("ROBOT_ONLY", [x for x in order if in_r(x) and not in_h(x)]),
        ("HUMAN_ONLY", [x for x in order if in_h(x) and not in_r(x)]),
    ]
    optimum, best = None, None
    for where, region in regions:
        hits = [x for x in region if attains(x)]
        if hits:
            optimum, best = where, hits[0]
            break
    assert optimum is not None

    # The code (Table 1).
    if not in_r(c_h):
        code = "DETECTABLE"
    elif rel == "EQUAL":
        code = "EXACT"
    elif optimum == "BOTH":
        code = "A" + {"SUBSET": "1", "SUPERSET": "2", "INTERSECTING": "3"}[rel]
    elif optimum == "ROBOT_ONLY":
        code = "B" + {"SUBSET": "1", "SUPERSET": "2", "INTERSECTING": "3"}[rel]
    else:
        code = "UNCLASSIFIED"
    return Expected(code, rel, optimum, best, c_h)


def _assert_matches_oracle(
    robot: Sequence[Hashable],
    human: Sequence[Hashable],
    v: Mapping[Hashable, float],
    human_choice: Hashable | None = None,
    tol: float = 0.0,
) -> cs.Classification:
    got = cs.classify(robot, human, v, human_choice=human_choice, tol=tol)
    want = _oracle(robot, human, v, human_choice, tol)
    context = (robot, human, dict(v), human_choice, tol)
    assert str(got.code) == want.code, context
    assert str(got.relation) == want.relation, context
    assert str(got.optimum) == want.optimum, context
    assert got.best == want.best, context
    assert got.human_choice == want.human_choice, context
    assert got.detectable == (want.code == "DETECTABLE"), context
    return got


def _intersecting(R: set, H: set) -> bool:
    return bool(R & H) and not R <= H and not H <= R


def _assert_definition(
    c: cs.Classification,
    robot: Sequence[Hashable],
    human: Sequence[Hashable],
    v: Mapping[Hashable, float],
    tol: float,
    explicit: bool,
) -> None:
    """The defining conditions of the code that ``c`` carries (SPEC §2.2, Table 1)."""
    R, H = set(robot), set(human)
    v_star = max(v[x] for x in R | H)
    # Tie classes (SPEC §2.2): chains of gaps within tol from the top are one class.
    levels = sorted({v[x] for x in R | H}, reverse=True)
    cut = next((b for a, b in itertools.pairwise(levels) if a - b > tol), -float("inf"))
    attained = {x for x in R | H if v[x] > cut}
    in_both = bool(attained & (R & H))
    in_robot_only = bool(attained & (R - H))
    c_h = c.human_choice
    top_h = max(v[x] for x in H)
    assert c_h in H
    if not explicit:
        between = [v[x] for x in R | H if v[c_h] <= v[x] <= top_h]
        chain = sorted(set(between), reverse=True)
        assert all(a - b <= tol for a, b in itertools.pairwise(chain)), "c_H maximises over C_H"
    assert c.v_star == v_star
    assert c.best in attained
    assert c.code.name != "B1"

    code = c.code
    if code is MC.DETECTABLE:
        assert c_h not in R
        return
    assert c_h in R
    if code is MC.EXACT:
        assert R == H
    elif code is MC.A1:
        assert R < H
        assert in_both
    elif code is MC.A2:
        assert R > H
        assert in_both
    elif code is MC.A3:
        assert _intersecting(R, H)
        assert in_both
    elif code is MC.B2:
        assert R > H
        assert not in_both
        assert in_robot_only
    elif code is MC.B3:
        assert _intersecting(R, H)
        assert not in_both
        assert in_robot_only
    elif code is MC.UNCLASSIFIED:
        assert explicit, "an optimal human never produces UNCLASSIFIED"
        assert R != H
        assert not in_both
        assert not in_robot_only
        assert v[c_h] < top_h - tol, "UNCLASSIFIED needs a sub-optimal explicit choice"
    else:  # pragma: no cover
        raise AssertionError(code)


# --------------------------------------------------------------------------------------------
# Enumeration helpers.
# --------------------------------------------------------------------------------------------


def _subsets(master: Sequence[Hashable]) -> list[tuple[Hashable, ...]]:
    """Every non-empty subset, in master order."""
    return [
        tuple(x for x, keep in zip(master, mask, strict=True) if keep)
        for mask in itertools.product([False, True], repeat=len(master))
        if any(mask)
    ]


def _weak_orderings(n: int) -> Iterator[tuple[int, ...]]:
    """Every weak ordering of n items, as integer ranks onto {0, …, k−1} (Fubini numbers)."""
    for ranks in itertools.product(range(n), repeat=n):
        if set(ranks) == set(range(max(ranks) + 1)):
            yield ranks


def test_weak_orderings_are_counted_by_the_fubini_numbers() -> None:
    assert [sum(1 for _ in _weak_orderings(n)) for n in range(1, 5)] == [1, 3, 13, 75]


MASTERS = [tuple("abcd"[:n]) for n in range(1, 5)]


def _all_cases(tol: float = 0.0, scale: float = 1.0) -> Iterator[tuple]:
    for master in MASTERS:
        subsets = _subsets(master)
        for ranks in _weak_orderings(len(master)):
            v = {x: scale * r for x, r in zip(master, ranks, strict=True)}
            for robot, human in itertools.product(subsets, repeat=2):
                yield robot, human, v


# --------------------------------------------------------------------------------------------
# Exhaustive agreement with the oracle and with the definitions.
# --------------------------------------------------------------------------------------------


def test_exhaustive_weak_orderings_optimal_human() -> None:
    """Every pair over master sets of size ≤ 4, every weak ordering of integer rewards."""
    seen = set()
    for robot, human, v in _all_cases():
        c = _assert_matches_oracle(robot, human, v)
        _assert_definition(c, robot, human, v, tol=0.0, explicit=False)
        assert c.code is not MC.UNCLASSIFIED
        seen.add(c.code)
    assert seen == set(MC) - {MC.UNCLASSIFIED}


def test_exhaustive_random_distinct_rewards() -> None:
    """Every pair over master sets of size ≤ 4, random real rewards (fixed seeds)."""
    rng = random.Random(20200101)
    for master in MASTERS:
        subsets = _subsets(master)
        for _ in range(6):
            v = {x: rng.uniform(-5.0, 5.0) for x in master}
            for robot, human in itertools.product(subsets, repeat=2):
                c = _assert_matches_oracle(robot, human, v)
                _assert_definition(c, robot, human, v, tol=0.0, explicit=False)


def test_exhaustive_explicit_human_choice() -> None:
    """Every pair, every weak ordering, every element of ``C_H`` as the explicit choice."""
    seen = set()
    for robot, human, v in _all_cases():
        for choice in human:
            c = _assert_matches_oracle(robot, human, v, human_choice=choice)
            _assert_definition(c, robot, human, v, tol=0.0, explicit=True)
            seen.add(c.code)
    assert MC.UNCLASSIFIED in seen
    assert seen == set(MC)


@pytest.mark.parametrize("tol", [1.0, 2.0])
def test_exhaustive_with_tolerance(tol: float) -> None:
    """A positive tolerance merges rewards that differ by at most ``tol``."""
    for robot, human, v in _all_cases(scale=1.0):
        c = _assert_matches_oracle(robot, human, v, tol=tol)
        _assert_definition(c, robot, human, v, tol=tol, explicit=False)
        assert c.code is not MC.UNCLASSIFIED
        c = _assert_matches_oracle(robot, human, v, human_choice=human[-1], tol=tol)
        _assert_definition(c, robot, human, v, tol=tol, explicit=True)


def test_b1_never_occurs() -> None:
    """``C_R ⊊ C_H`` leaves ``C_R \\ C_H`` empty: the optimum is never ROBOT_ONLY there."""
    assert "B1" not in MC.__members__
    for robot, human, v in _all_cases():
        for choice in (None, *human):
            c = cs.classify(robot, human, v, human_choice=choice)
            if c.relation is REL.SUBSET:
                assert c.optimum is not LOC.ROBOT_ONLY
                assert c.code in (MC.A1, MC.DETECTABLE, MC.UNCLASSIFIED)


def test_unclassified_only_with_an_explicit_suboptimal_choice() -> None:
    for robot, human, v in _all_cases():
        assert cs.classify(robot, human, v).code is not MC.UNCLASSIFIED
        top = max(v[x] for x in human)
        for choice in human:
            if cs.classify(robot, human, v, human_choice=choice).code is MC.UNCLASSIFIED:
                assert v[choice] < top


# --------------------------------------------------------------------------------------------
# Hand-derived examples.
# --------------------------------------------------------------------------------------------


def test_supermarket_example_is_b2() -> None:
    c = cs.classify(["flashy", "cheap"], ["flashy"], {"flashy": 1.0, "cheap": 3.0})
    assert (c.code, c.relation, c.optimum) == (MC.B2, REL.SUPERSET, LOC.ROBOT_ONLY)
    assert (c.best, c.human_choice) == ("cheap", "flashy")
    assert not c.detectable


@pytest.mark.parametrize(
    ("robot", "human", "code"),
    [
        ("ab", "abc", MC.A1),  # C_R ⊊ C_H, c* = b in both
        ("abc", "ab", MC.A2),
        ("bc", "ab", MC.A3),  # c* = b in both, neither contains the other
        ("ab", "ab", MC.EXACT),
        ("bcd", "bc", MC.B2),  # c* = d only in C_R
        ("bd", "bc", MC.B3),
        ("a", "bc", MC.DETECTABLE),  # disjoint
        ("ab", "abcd", MC.DETECTABLE),  # optimum d only in C_H, optimal human picks it
    ],
)
def test_hand_classified_pairs(robot: str, human: str, code: MC) -> None:
    v = {"a": 0.0, "b": 1.0, "c": 0.5, "d": 2.0}
    c = cs.classify(list(robot), list(human), v)
    assert c.code is code
    assert str(c.code) == code.value


def test_unclassified_hand_example() -> None:
    """Optimum only in ``C_H \\ C_R``, the human explicitly picks a worse element of ``C_R``."""
    c = cs.classify(["a"], ["a", "b"], {"a": 0.0, "b": 1.0}, human_choice="a")
    assert c.code is MC.UNCLASSIFIED
    assert (c.optimum, c.best, c.human_choice) == (LOC.HUMAN_ONLY, "b", "a")


def test_tie_prefers_a_choice_also_in_the_robot_set() -> None:
    """Tied maximisers: the optimal human picks one in ``C_R``, even if later in ``C_H``."""
    v = {"x": 1.0, "y": 1.0}
    c = cs.classify(["y"], ["x", "y"], v)
    assert (c.human_choice, c.code) == ("y", MC.A1)
    c = cs.classify(["z"], ["x", "y"], {**v, "z": 0.0})
    assert (c.human_choice, c.code) == ("x", MC.DETECTABLE)


def test_best_follows_robot_order_then_human_order() -> None:
    v = {"p": 1.0, "q": 1.0, "r": 1.0}
    assert cs.classify(["q", "p"], ["p", "q"], v).best == "q"
    assert cs.classify(["r", "q"], ["p", "q"], v).best == "q"  # BOTH before ROBOT_ONLY
    assert cs.classify(["r"], ["q", "p"], v).best == "r"  # ROBOT_ONLY
    assert cs.classify(["s"], ["q", "p"], {**v, "s": 0.0}).best == "q"  # HUMAN_ONLY


def test_tolerance_turns_near_ties_into_ties() -> None:
    v = {"a": 1.0, "b": 1.0 + 1e-10}
    assert cs.classify(["a"], ["a", "b"], v).code is MC.DETECTABLE
    c = cs.classify(["a"], ["a", "b"], v, tol=1e-9)
    assert (c.code, c.human_choice, c.optimum) == (MC.A1, "a", LOC.BOTH)


def test_callable_reward_equals_mapping() -> None:
    v = {"a": 0.0, "b": 2.0, "c": 1.0}
    assert cs.classify(["a", "b"], ["b", "c"], v) == cs.classify(
        ["a", "b"], ["b", "c"], v.__getitem__
    )


def test_accepts_iterables_and_numpy_scalar_rewards() -> None:
    import numpy as np

    v = {1: np.float64(0.5), 2: np.int64(3), 3: np.float32(1.0)}
    c = cs.classify(iter([1, 2]), (x for x in [2, 3]), v)
    assert (c.code, c.human_choice) == (MC.A3, 2)


# --------------------------------------------------------------------------------------------
# Hypothesis: larger universes, arbitrary orders, against the oracle.
# --------------------------------------------------------------------------------------------


@st.composite
def pair_cases(draw: st.DrawFn) -> tuple:
    n = draw(st.integers(1, 7))
    universe = list(range(n))
    rewards = draw(
        st.one_of(
            st.lists(st.integers(-3, 3), min_size=n, max_size=n),
            st.lists(
                st.floats(-10, 10, allow_nan=False, allow_infinity=False),
                min_size=n,
                max_size=n,
            ),
        )
    )
    v = {x: float(r) for x, r in zip(universe, rewards, strict=True)}
    robot = draw(st.lists(st.sampled_from(universe), min_size=1, unique=True))
    human = draw(st.lists(st.sampled_from(universe), min_size=1, unique=True))
    tol = draw(st.sampled_from([0.0, 0.0, 1e-9, 0.5, 1.0, 2.5]))
    choice = draw(st.one_of(st.none(), st.sampled_from(human)))
    return robot, human, v, choice, tol


@given(pair_cases())
def test_matches_oracle_on_random_pairs(case: tuple) -> None:
    robot, human, v, choice, tol = case
    c = _assert_matches_oracle(robot, human, v, human_choice=choice, tol=tol)
    _assert_definition(c, robot, human, v, tol, explicit=choice is not None)


@given(pair_cases())
def test_classification_depends_on_sets_only_for_distinct_rewards(case: tuple) -> None:
    """With distinct rewards and tol = 0 nothing ties, so the order of the sets is irrelevant."""
    robot, human, v, _, _ = case
    v = {x: float(i) for i, x in enumerate(sorted(v, key=lambda x: (v[x], x)))}
    a = cs.classify(robot, human, v)
    b = cs.classify(list(reversed(robot)), list(reversed(human)), v)
    assert a == b


# --------------------------------------------------------------------------------------------
# Pairs built from the definition of each class (STYLE: construct, do not filter).
# --------------------------------------------------------------------------------------------


@st.composite
def constructed(draw: st.DrawFn, code: MC) -> tuple[list[int], list[int], dict[int, float]]:
    """A pair of class ``code`` built from Table 1, with an optimal human and distinct v."""
    # Element 0 is c*; rewards of others are distinct and below it. Element 1 (when needed) is
    # the best element of C_R ∩ C_H below c* (the human's choice in the B classes).
    n_shared = draw(st.integers(0, 3))
    n_r_only = draw(st.integers(0, 3))
    n_h_only = draw(st.integers(0, 3))
    ids = iter(range(1, 100))
    star = 0
    if code.name.startswith("A"):
        shared = [star] + [next(ids) for _ in range(n_shared)]
        r_only = [next(ids) for _ in range(n_r_only)]
        h_only = [next(ids) for _ in range(n_h_only)]
    else:
        shared = [next(ids) for _ in range(n_shared + 1)]
        r_only = [star] + [next(ids) for _ in range(n_r_only)]
        h_only = [next(ids) for _ in range(n_h_only)]
    digit = code.name[1]
    if digit == "1":
        r_only = []
        h_only = h_only or [next(ids)]
    elif digit == "2":
        h_only = []
        r_only = r_only or [next(ids)]
    else:
        r_only = r_only or [next(ids)]
        h_only = h_only or [next(ids)]
    elements = shared + r_only + h_only
    # Distinct rewards below c* = 10; in the B classes the human's pick (the best shared
    # element) must beat every human-only element.
    values = draw(st.permutations(list(range(len(elements) - 1))))
    v = {star: 10.0}
    others = [x for x in elements if x != star]
    for x, r in zip(others, values, strict=True):
        v[x] = float(r)
    if code.name.startswith("B"):
        # The human's pick: a shared element given the best value in C_H.
        pick = draw(st.sampled_from(shared))
        top = max(shared + h_only, key=v.__getitem__)
        v[pick], v[top] = v[top], v[pick]
    robot = draw(st.permutations(shared + r_only))
    human = draw(st.permutations(shared + h_only))
    return list(robot), list(human), v


@pytest.mark.parametrize("code", [MC.A1, MC.A2, MC.A3, MC.B2, MC.B3])
@given(data=st.data())
def test_constructed_pairs_get_their_class(code: MC, data: st.DataObject) -> None:
    robot, human, v = data.draw(constructed(code))
    c = cs.classify(robot, human, v)
    assert c.code is code
    assert c.best == 0
    assert c.human_choice in set(robot) & set(human)


# --------------------------------------------------------------------------------------------
# Swap laws (SPEC §2.6): A1 ↔ A2, A3 → A3, B2 and B3 → DETECTABLE, for an optimal human.
# --------------------------------------------------------------------------------------------

SWAP_LAW = {
    MC.A1: {MC.A2},
    MC.A2: {MC.A1},
    MC.A3: {MC.A3},
    MC.B2: {MC.DETECTABLE},
    MC.B3: {MC.DETECTABLE},
    MC.EXACT: {MC.EXACT},
}


def _assert_swap_law(robot: Sequence, human: Sequence, v: Mapping, tol: float = 0.0) -> None:
    c = cs.classify(robot, human, v, tol=tol)
    if c.code in SWAP_LAW:
        swapped = cs.classify(human, robot, v, tol=tol)
        assert swapped.code in SWAP_LAW[c.code], (robot, human, dict(v), tol, c, swapped)


@pytest.mark.parametrize("tol", [0.0, 1.0])
def test_swap_laws_exhaustive(tol: float) -> None:
    for robot, human, v in _all_cases():
        _assert_swap_law(robot, human, v, tol)


@given(pair_cases())
def test_swap_laws_random(case: tuple) -> None:
    robot, human, v, _, tol = case
    _assert_swap_law(robot, human, v, tol)


@pytest.mark.parametrize("code", [MC.A1, MC.A2, MC.A3, MC.B2, MC.B3])
@given(data=st.data())
def test_swap_laws_on_constructed_pairs(code: MC, data: st.DataObject) -> None:
    robot, human, v = data.draw(constructed(code))
    swapped = cs.classify(human, robot, v)
    assert swapped.code in SWAP_LAW[code]


def test_a_swaps_keep_the_human_choice_with_distinct_rewards() -> None:
    """A1 ↔ A2 and A3 → A3 keep ``c_H = c*``, so Theorem 1's condition holds for the pair."""
    for robot, human, v in _all_cases():
        if len(set(v.values())) != len(v):
            continue
        c = cs.classify(robot, human, v)
        if c.code in (MC.A1, MC.A2, MC.A3):
            assert cs.classify(human, robot, v).human_choice == c.human_choice == c.best


# --------------------------------------------------------------------------------------------
# Claim C7 (paper Section 6.2): the human's choice is the worst element of C_R only in B3.
# --------------------------------------------------------------------------------------------


def _worst_of_robot_cases() -> Iterator[tuple]:
    """Optimal human, distinct rewards, ``|C_R| ≥ 2``, ``c_H ∈ C_R`` the worst of ``C_R``."""
    for master in MASTERS:
        subsets = _subsets(master)
        for perm in itertools.permutations(range(len(master))):
            v = {x: float(r) for x, r in zip(master, perm, strict=True)}
            for robot, human in itertools.product(subsets, repeat=2):
                if len(robot) < 2:
                    continue
                c = cs.classify(robot, human, v)
                if c.human_choice in robot and v[c.human_choice] == min(v[x] for x in robot):
                    yield robot, human, v, c


def test_c7_worst_choice_in_robot_set_only_in_b3_when_human_set_has_two_or_more() -> None:
    """Paper §6.2 with the paper's proviso ``|C_H| > 1`` for B2: then only B3 remains."""
    found_b3 = 0
    for _robot, human, _v, c in _worst_of_robot_cases():
        if len(human) >= 2:
            assert c.code is MC.B3
            found_b3 += 1
    assert found_b3 > 0


def test_c7_b3_worst_case_instances_exist() -> None:
    """Constructed: ``C_R = {c_H, c*}``, ``C_H = {c_H, worse}``; ``c_H`` is the worst of C_R."""
    v = {"worse": 0.0, "c_h": 1.0, "star": 2.0}
    c = cs.classify(["c_h", "star"], ["worse", "c_h"], v)
    assert (c.code, c.human_choice) == (MC.B3, "c_h")
    c = cs.classify(["star", "c_h"], ["c_h", "worse"], v)
    assert (c.code, c.human_choice) == (MC.B3, "c_h")


def test_c7_as_spec_states_it_fails_for_singleton_human_sets() -> None:
    """SPEC C7 says "only in B3" without the paper's ``|C_H| > 1``: B2 with ``C_H = {c_H}``.

    ``C_R = {c_H, c*}``, ``C_H = {c_H}``: an optimal human picks ``c_H``, the worst of ``C_R``,
    and the code is B2. Every such case has ``|C_H| = 1``.
    """
    codes = {}
    for _robot, human, _v, c in _worst_of_robot_cases():
        codes.setdefault(c.code, set()).add(len(human))
    assert set(codes) == {MC.B2, MC.B3}
    assert codes[MC.B2] == {1}
    c = cs.classify(["c_h", "star"], ["c_h"], {"c_h": 0.0, "star": 1.0})
    assert (c.code, c.human_choice) == (MC.B2, "c_h")
