"""The vectorised sampler draws from the sequential sampler's distribution (SPEC §4).

The distribution of one draw of the module docstring's procedure is computed exactly by
enumerating its steps (union size, union, the maximiser or runner-up picked, the group of every
other element) on small master sets with ties; draws of either method are then compared with it
by a chi-square statistic. Seeds are fixed, so the test is deterministic; the bound is about
seven standard deviations of the statistic above its mean, so only a wrong distribution fails.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter

import numpy as np
import pytest

from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.sampling import (
    MAX_SEQUENTIAL_TUPLES,
    MAX_TUPLES,
    _draw_batch,
    _draw_one,
    sample_tuples,
)
from csmisspec_theory.errors import InvalidArgumentError

GROUPS = {"1": ("I", "H"), "2": ("I", "R"), "3": ("I", "R", "H")}
NEEDS = {"1": ("H",), "2": ("R",), "3": ("R", "H")}
Outcome = tuple[tuple[int, ...], tuple[int, ...]] | None


def exact_distribution(code: str, v: list[float], tol: float = 1e-9) -> dict[Outcome, float]:
    """P(outcome) of one draw, by enumerating every branch of the procedure."""
    n = len(v)
    lo = 3 if code == "B3" else 2
    dist: Counter[Outcome] = Counter()
    for u in range(lo, n + 1):
        p_union = 1.0 / (n - lo + 1) / math.comb(n, u)
        for union in itertools.combinations(range(n), u):
            top = max(v[i] for i in union)
            maxers = [i for i in union if v[i] >= top - tol]
            if code[0] == "A":
                branches = [(x, [], 1.0 / len(maxers)) for x in maxers]
            else:
                rest = [i for i in union if i not in maxers]
                if not rest:
                    dist[None] += p_union
                    continue
                second = max(v[i] for i in rest)
                cand = [i for i in rest if v[i] >= second - tol]
                branches = [(y, maxers, 1.0 / len(cand)) for y in cand]
            for pick, robot_only, p_pick in branches:
                others = [i for i in union if i != pick and i not in robot_only]
                allowed = GROUPS[code[1]]
                for labels in itertools.product(allowed, repeat=len(others)):
                    p = p_union * p_pick / len(allowed) ** len(others)
                    group = dict(zip(others, labels, strict=True))
                    group[pick] = "I"
                    group.update(dict.fromkeys(robot_only, "R"))
                    if any(g not in group.values() for g in NEEDS[code[1]]):
                        dist[None] += p
                        continue
                    robot = tuple(sorted(i for i, g in group.items() if g in "IR"))
                    human = tuple(sorted(i for i, g in group.items() if g in "IH"))
                    dist[(robot, human)] += p
    return dict(dist)


def chi_square(counts: Counter[Outcome], probs: dict[Outcome, float]) -> tuple[float, int]:
    total = sum(counts.values())
    assert set(counts) <= set(probs), "a draw the procedure cannot produce"
    stat = sum((counts.get(o, 0) - total * p) ** 2 / (total * p) for o, p in probs.items())
    return stat, len(probs) - 1


CASES = [
    ("A1", [2.0, 1.0, 1.0, 0.0]),
    ("A2", [1.0, 1.0, 0.0]),
    ("A3", [3.0, 2.0, 2.0 + 5e-10, 1.0]),
    ("B2", [2.0, 2.0, 1.0, 0.0]),
    ("B3", [3.0, 2.0, 1.0, 1.0]),
]


@pytest.mark.parametrize(("code", "values"), CASES)
def test_both_methods_draw_the_documented_distribution(code: str, values: list[float]) -> None:
    m = MisspecificationClass(code)
    v = np.array(values)
    probs = exact_distribution(code, values)
    assert math.isclose(sum(probs.values()), 1.0)
    robot, human, kept = _draw_batch(m, v, np.random.default_rng(7), 1e-9, len(values), 60000)
    vectorised: Counter[Outcome] = Counter(
        (tuple(np.flatnonzero(r).tolist()), tuple(np.flatnonzero(h).tolist())) if k else None
        for r, h, k in zip(robot, human, kept, strict=True)
    )
    rng = np.random.default_rng(8)
    sequential: Counter[Outcome] = Counter(
        _draw_one(m, v, rng, 1e-9, len(values)) for _ in range(6000)
    )
    for counts in (vectorised, sequential):
        stat, df = chi_square(counts, probs)
        assert stat < df + 7 * math.sqrt(2 * df), (code, stat, df)


def test_vectorised_draws_are_deterministic_and_distinct() -> None:
    v = [3.0, 2.0, 1.0, 0.5, 0.0]
    a = sample_tuples(v, "A3", 40, np.random.default_rng(1), method="vectorised")
    b = sample_tuples(v, "A3", 40, np.random.default_rng(1), method="vectorised")
    assert a == b
    assert len(set(a)) == 40
    sym = sample_tuples(v, "A3", 40, np.random.default_rng(1), method="vectorised", symmetric=True)
    assert all(sym[i + 1] == (sym[i][1], sym[i][0]) for i in range(0, 40, 2))


def test_a_wrong_distribution_fails_the_check() -> None:
    """The check has power: draws of B2 scored against the A1 distribution fail it."""
    v = [2.0, 2.0, 1.0, 0.0]
    robot, human, kept = _draw_batch(
        MisspecificationClass.B2, np.array(v), np.random.default_rng(7), 1e-9, 4, 20000
    )
    probs = exact_distribution("B2", [2.0, 1.0, 1.0, 0.0])  # another master set's law
    counts: Counter[Outcome] = Counter(
        (tuple(np.flatnonzero(r).tolist()), tuple(np.flatnonzero(h).tolist())) if k else None
        for r, h, k in zip(robot, human, kept, strict=True)
    )
    counts = Counter({o: c for o, c in counts.items() if o in probs})
    stat, df = chi_square(counts, probs)
    assert stat > df + 7 * math.sqrt(2 * df)


def test_unknown_method_is_refused() -> None:
    from csmisspec_theory.errors import InvalidArgumentError

    with pytest.raises(InvalidArgumentError, match="method"):
        sample_tuples([1.0, 0.0], "A1", 1, np.random.default_rng(0), method="fast")  # type: ignore[arg-type]


def test_vectorised_tuples_are_the_members_of_each_drawn_mask() -> None:
    """Each kept row of a batch becomes (sorted members of C_R, sorted members of C_H), read
    here from the masks one row at a time with plain Python."""
    v = np.arange(12.0)
    rng = np.random.default_rng(4)
    robot, human, kept = _draw_batch(MisspecificationClass.A3, v, rng, 1e-9, 12, 300)
    expected = [
        (tuple(i for i in range(12) if robot[p, i]), tuple(i for i in range(12) if human[p, i]))
        for p in range(300)
        if kept[p]
    ]
    distinct = list(dict.fromkeys(expected))
    # sample_tuples draws batches of 2 · size + 16 = 300 rows for size = 142.
    again = sample_tuples(v, "A3", 142, np.random.default_rng(4), method="vectorised")
    k = min(142, len(distinct))
    assert k > 50
    assert again[:k] == distinct[:k]


@pytest.mark.parametrize(
    ("method", "limit"), [("sequential", MAX_SEQUENTIAL_TUPLES), ("vectorised", MAX_TUPLES)]
)
def test_a_size_over_the_methods_limit_is_refused_before_any_work(method: str, limit: int) -> None:
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    with pytest.raises(InvalidArgumentError, match=f"limit of {limit:,} tuples"):
        sample_tuples(np.arange(20.0), "A3", limit + 1, rng, method=method)  # type: ignore[arg-type]
    assert rng.bit_generator.state == state  # nothing was drawn
