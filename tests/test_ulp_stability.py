"""Discrete outcomes stable under rounding noise (issue 22, SPEC §4).

A class, a human's choice, a plan, a master-set de-duplication or a tuple's evaluation must not
change when the floats under it move by a few ulps (what another CPU's SIMD code does to the
last bits), except at the ties the package documents: a gap within a few ulps of a tie
tolerance (``1e-9`` for the tie classes of pair evaluation and the planner's tie rule), where a
rule with a threshold must flip somewhere. Each property perturbs the inputs by up to four ulps
and checks the outcome is the same; where a plan may legitimately change, the test checks by
brute force that a gap sits at the documented boundary.
"""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.choices import tie_classes
from csmisspec_theory.worlds.gridworld import Gridworld, circle_prior, master_choice_set

TOL = 1e-9  # the package's tie tolerance for pair evaluation and planning (SPEC §2.5, §3)
ULPS = 4
# 8 actions (SPEC §3's order)
MOVES = [(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)]


def _nudge(values: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Each value moved by ``steps`` ulps (``|steps| ≤ ULPS``), towards ±inf."""
    out = values.astype(np.float64).copy()
    for _ in range(ULPS):
        up, down = steps > 0, steps < 0
        out[up] = np.nextafter(out[up], np.inf)
        out[down] = np.nextafter(out[down], -np.inf)
        steps = steps - np.sign(steps)
    return out


_STEPS = st.integers(-ULPS, ULPS)


@st.composite
def _tuples(draw: st.DrawFn) -> tuple[list[int], list[int], np.ndarray]:
    """A tuple ⟨C_R, C_H⟩ over n choices whose values lie on levels ≥ 1e-6 apart, with ties
    within 1e-12 inside a level: every gap is far from the tolerance, by construction."""
    n = draw(st.integers(2, 8))
    levels = np.array(draw(st.lists(st.integers(-3, 3), min_size=n, max_size=n)), float)
    jitter = np.array(draw(st.lists(st.integers(0, 2), min_size=n, max_size=n))) * 1e-13
    values = levels * 1e-3 * draw(st.sampled_from([1.0, 37.5, 1e3])) + jitter
    robot = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
    human = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
    return robot, human, values


@given(_tuples(), st.lists(_STEPS, min_size=8, max_size=8))
def test_classification_is_stable_under_ulp_noise(
    case: tuple[list[int], list[int], np.ndarray], steps: list[int]
) -> None:
    robot, human, values = case
    moved = _nudge(values, np.array(steps[: values.size]))
    before = cs.classify(robot, human, dict(enumerate(values.tolist())), tol=TOL)
    after = cs.classify(robot, human, dict(enumerate(moved.tolist())), tol=TOL)
    assert (after.code, after.relation, after.optimum, after.best, after.human_choice) == (
        before.code,
        before.relation,
        before.optimum,
        before.best,
        before.human_choice,
    )
    assert tie_classes(moved, TOL) == tie_classes(values, TOL)


@st.composite
def _worlds(draw: st.DrawFn) -> tuple[Gridworld, np.ndarray]:
    h, w = draw(st.integers(2, 4)), draw(st.integers(2, 4))
    lava = np.array(
        draw(st.lists(st.sampled_from([0.0, 0.1, 0.3, 0.7, 1.0]), min_size=h * w, max_size=h * w))
    ).reshape(h, w)
    horizon = draw(st.integers(1, 5))
    theta = np.array(
        [draw(st.floats(-2, 2)), draw(st.sampled_from([0.0, 1.0, 2.0])), draw(st.floats(-1, 1))]
    )
    return Gridworld(lava, horizon=horizon), theta


def _returns_by_sequence(world: Gridworld, theta: np.ndarray) -> dict[tuple[int, ...], float]:
    """Every action sequence's return by brute force (the episode rule of SPEC §3)."""
    H, W = world.shape
    out = {}
    for seq in itertools.product(range(8), repeat=world.horizon):
        cell, total = world.start, 0.0
        for t, a in enumerate(seq):
            r, c = cell[0] + MOVES[a][0], cell[1] + MOVES[a][1]
            cell = (r, c) if 0 <= r < H and 0 <= c < W else cell
            total += float(theta @ world.features[cell])
            if cell == world.goal:
                out.setdefault(seq[: t + 1], total)
                break
        else:
            out[seq] = total
    return out


def _gap_at_the_boundary(world: Gridworld, theta: np.ndarray, margin: float = 1e-11) -> bool:
    """Whether some action's value gap, at some state and step, lies within ``margin`` of the
    planner's tie tolerance (a documented tie: the first-within-1e-9 rule must flip there)."""
    returns = _returns_by_sequence(world, theta)
    best: dict[tuple[int, ...], float] = {}
    for seq, value in returns.items():
        for k in range(len(seq)):
            best[seq[:k]] = max(best.get(seq[:k], -np.inf), value)
    for prefix in best:
        children = [(*prefix, a) for a in range(8)]
        q = [best.get(c, returns.get(c)) for c in children]
        q = [v for v in q if v is not None]
        top = max(q)
        if any(abs((top - v) - TOL) < margin for v in q):
            return True
    return False


@given(_worlds(), st.lists(_STEPS, min_size=3, max_size=3))
def test_plans_are_stable_under_ulp_noise_of_theta(
    case: tuple[Gridworld, np.ndarray], steps: list[int]
) -> None:
    world, theta = case
    moved = _nudge(theta, np.array(steps))
    plan, plan_moved = cs.optimal_trajectory(world, theta), cs.optimal_trajectory(world, moved)
    assert plan.cells == plan_moved.cells or _gap_at_the_boundary(world, theta)


@given(_worlds(), st.integers(0, 2**32 - 1))
def test_the_master_set_and_a_tuple_evaluation_are_stable_under_ulp_noise_of_the_lava(
    case: tuple[Gridworld, np.ndarray], seed: int
) -> None:
    world, _ = case
    rng = np.random.default_rng(seed)
    steps = rng.integers(-ULPS, ULPS + 1, size=world.lava.shape)
    lava = np.clip(_nudge(world.lava, steps), 0.0, 1.0)
    moved = Gridworld(lava, horizon=world.horizon)
    prior = circle_prior(12)
    master, master_moved = master_choice_set(world, prior), master_choice_set(moved, prior)
    assert [t.cells for t in master] == [t.cells for t in master_moved]
    n = len(master)
    theta_star = cs.default_theta_star(12)
    human = sorted(rng.choice(n, size=rng.integers(1, n + 1), replace=False).tolist())
    values = {i: t.return_under(theta_star) for i, t in enumerate(master)}
    robot = rng.choice(n, size=rng.integers(1, n + 1), replace=False).tolist()
    robot = sorted({*robot, cs.classify(robot, human, values, tol=TOL).human_choice})
    a = cs.evaluate_pairs(world, master, [(robot, human)], theta_star, prior).batch
    b = cs.evaluate_pairs(moved, master_moved, [(robot, human)], theta_star, prior).batch
    for field in ("code", "human_choice", "relation", "optimum", "best"):
        assert (
            getattr(a.classification, field).tolist() == getattr(b.classification, field).tolist()
        )
    np.testing.assert_allclose(b.entropy_change, a.entropy_change, rtol=1e-9, atol=1e-12)
