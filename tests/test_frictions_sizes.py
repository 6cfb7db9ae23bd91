"""Sizes with a stated limit, and the DP's exact early stop (issue 16).

The DP stops once a value table repeats; the test compares every table with an independent,
deliberately naive recursion that runs the full horizon (no early stop, a Python loop over
actions), bit for bit, for both backends, so the rollout and its tie rule see the same numbers.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.symmetry import MAX_SAMPLE_SIZE
from csmisspec_theory.worlds.gridworld.prior import MAX_PRIOR_POINTS
from csmisspec_theory.worlds.gridworld.world import MAX_CELLS, MAX_HORIZON

BACKENDS = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") else [])


def _full_recursion(
    world: cs.Gridworld, thetas: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """``entry[k]`` for ``k = 0 … horizon − 1`` by the textbook recursion, every step."""
    succ = world.successor_table()
    goal = world.state_index(world.goal)
    phi = world.features.reshape(-1, 3)
    reward = np.zeros((phi.shape[0], thetas.shape[0]))
    for j in range(3):  # the same fixed summation order as linear_rewards
        reward = reward + phi[:, j, None] * thetas[None, :, j]
    entry = np.empty((world.horizon, *reward.shape))
    entry[0] = reward
    for k in range(1, world.horizon):
        value = entry[k - 1][succ[:, 0]]
        for a in range(1, succ.shape[1]):
            value = np.maximum(value, entry[k - 1][succ[:, a]])
        entry[k] = reward + value
        entry[k, goal] = reward[goal]
    return entry


@pytest.mark.parametrize("backend", BACKENDS)
@given(
    seed=st.integers(0, 2**32 - 1),
    shape=st.tuples(st.integers(1, 4), st.integers(2, 5)),
    horizon=st.integers(1, 40),
    thetas=st.lists(
        st.tuples(*[st.sampled_from([-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0])] * 3),
        min_size=1,
        max_size=6,
    ),
)
def test_the_early_stop_gives_the_full_recursions_tables_bit_for_bit(
    backend: str, seed: int, shape: tuple[int, int], horizon: int, thetas: list[tuple[float, ...]]
) -> None:
    """Stopping once a table repeats is exact: every table equals the full recursion's."""
    world = cs.seeded_gridworld(seed, shape, horizon=horizon)
    t = np.array(thetas)
    planner = cs.GridworldPlanner(world, backend=backend)
    entry, value = planner.solve(t)
    reference = _full_recursion(world, t)
    assert np.array_equal(entry, reference)
    last = reference[-1]
    succ = world.successor_table()
    v_ref = last[succ[:, 0]]
    for a in range(1, succ.shape[1]):
        v_ref = np.maximum(v_ref, last[succ[:, a]])
    assert np.array_equal(value, v_ref)


def test_the_longest_horizon_on_a_1_by_2_grid_is_one_step() -> None:
    """On a 1 × 2 grid with a positive goal reward the optimum is the one move E (by hand:
    features (lava 0, goal 1, alive 1)); the DP stops after two backups instead of 10⁵."""
    world = cs.Gridworld(np.zeros((1, 2)), horizon=MAX_HORIZON)
    traj = cs.optimal_trajectory(world, [0.0, 1.0, -1.0])
    assert traj.cells == ((0, 0), (0, 1))
    assert traj.features.tolist() == [0.0, 1.0, 1.0]
    assert cs.optimal_values(world, [[0.0, 1.0, -1.0]]).tolist() == [0.0]


@pytest.mark.parametrize(
    ("call", "limit"),
    [
        (lambda: cs.circle_prior(MAX_PRIOR_POINTS + 1), f"{MAX_PRIOR_POINTS:,}"),
        (lambda: cs.circle_prior(2**31), f"{MAX_PRIOR_POINTS:,}"),
        (
            lambda: cs.SymmetricDistribution([(("a",), ("a",))]).sample(
                np.random.default_rng(0), 10**10
            ),
            f"{MAX_SAMPLE_SIZE:,}",
        ),
        (lambda: cs.Gridworld(np.zeros((1000, 1000))), f"{MAX_CELLS:,}"),
        (lambda: cs.Gridworld(np.zeros((1, 2)), horizon=MAX_HORIZON + 1), f"{MAX_HORIZON:,}"),
        (lambda: cs.Gridworld(np.zeros((1, 2)), horizon=10**6), f"{MAX_HORIZON:,}"),
    ],
)
def test_sizes_over_their_limit_are_refused_naming_the_limit(call: object, limit: str) -> None:
    with pytest.raises(cs.InvalidArgumentError, match=limit):
        call()  # type: ignore[operator]


def test_sizes_at_their_limit_are_accepted() -> None:
    """The limits are inclusive: the largest accepted size works (cheap ones only)."""
    assert cs.Gridworld(np.zeros((1, 2)), horizon=MAX_HORIZON).horizon == MAX_HORIZON
    d = cs.SymmetricDistribution([(("a",), ("a",))])
    assert len(d.sample(np.random.default_rng(0), 0)) == 0


def test_generate_lava_shares_the_gridworlds_cell_limit() -> None:
    with pytest.raises(cs.InvalidArgumentError, match=f"{MAX_CELLS:,}"):
        cs.generate_lava((10**20, 1), rng=np.random.default_rng(0))


def test_a_master_set_over_its_planning_limit_is_refused_naming_k_and_the_limit(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Issue 25: K = 200,000 on a paper world planned for 38 s. The estimate (K × horizon ×
    cells at the backend's rate) refuses it before any DP runs."""
    from csmisspec_theory.worlds.gridworld import planning

    def no_dp(*args: object, **kwargs: object) -> None:
        raise AssertionError("the DP ran before the refusal")

    monkeypatch.setattr(planning.GridworldPlanner, "solve", no_dp)
    monkeypatch.setenv("CSMISSPEC_DP_BACKEND", "numpy")  # the numpy rate (numba's is 8x faster)
    world = cs.Gridworld(np.zeros((20, 20)), horizon=35)
    with pytest.raises(cs.InvalidArgumentError, match=r"K = 200,000.*the limit is 12 s"):
        cs.master_choice_set(world, cs.circle_prior(200_000))
    # 200,000 × 35 × 400 cell-updates at 5.7 ns (numpy) ≈ 16 s; a tenth of the work passes the
    # check (and reaches the DP, stubbed out here).
    with pytest.raises(AssertionError, match="the DP ran"):
        cs.master_choice_set(world, cs.circle_prior(20_000))


def test_reproduce_with_a_million_prior_points_is_refused_in_one_line(tmp_path: Path) -> None:
    click = pytest.importorskip("click.testing")
    from csmisspec_theory.cli import main

    out = tmp_path / "out"
    result = click.CliRunner().invoke(
        main, ["reproduce", "--smoke", "--no-figures", "--k", "1000000", "--out", str(out)]
    )
    # refused by the option's range (MAX_REPRODUCE_K), before anything runs: a usage error
    assert result.exit_code == 2, result.output
    assert "1000000 is not in the range 2<=x<=20000" in result.output
    assert "Traceback" not in result.output
    assert not out.exists()


def test_a_reproduction_config_over_the_k_limit_names_k_and_the_limit() -> None:
    from csmisspec_theory.reproduction.config import MAX_REPRODUCE_K

    with pytest.raises(cs.InvalidArgumentError, match=r"K = 1,000,000 .* the limit is K = 20,000"):
        cs.ReproductionConfig(k=10**6)
    assert cs.ReproductionConfig(k=MAX_REPRODUCE_K).k == MAX_REPRODUCE_K
