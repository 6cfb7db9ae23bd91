"""The DP backends (issue 15): the numba backend equals the numpy reference, and the tie rule.

The whole property suite also runs with ``CSMISSPEC_DP_BACKEND=numba`` in CI.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.strategies import gridworlds
from csmisspec_theory.worlds.gridworld.planning import GridworldPlanner

thetas = st.lists(
    st.tuples(*[st.floats(-3, 3, allow_nan=False, allow_infinity=False)] * 3),
    min_size=1,
    max_size=6,
)


def _numba_available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


needs_numba = pytest.mark.skipif(not _numba_available(), reason="numba (compiled extra) missing")


@needs_numba
@given(gridworlds(max_rows=5, max_cols=5, max_horizon=6), thetas)
def test_numba_backend_gives_the_numpy_tables_and_trajectories(
    world: cs.Gridworld, rows: list[tuple[float, float, float]]
) -> None:
    t = np.array(rows)
    ref, fast = GridworldPlanner(world, backend="numpy"), GridworldPlanner(world, backend="numba")
    entry_ref, value_ref = (a.copy() for a in ref.solve(t))
    entry_fast, value_fast = fast.solve(t)
    np.testing.assert_array_equal(entry_fast, entry_ref)  # the same operations: the same bits
    np.testing.assert_array_equal(value_fast, value_ref)
    assert fast.trajectories(t) == ref.trajectories(t)


def _near_tie_world() -> cs.Gridworld:
    """Two first moves whose values differ only by float rounding (2.2e-16).

    From (1, 0) to the goal (1, 3) in three moves: NE, E, SE over lava 0.12 and 0.35, or SE, E,
    NE over lava 0.31 and 0.16. Both carry 0.47 of lava, but the backward sums round apart and
    the SE route comes out ahead by one ulp; the middle row is full lava.
    """
    lava = np.ones((3, 4))
    lava[0, 1], lava[0, 2], lava[2, 1], lava[2, 2] = 0.12, 0.35, 0.31, 0.16
    lava[1, 0] = lava[1, 3] = 0.0
    return cs.Gridworld(lava, horizon=3, start=(1, 0), goal=(1, 3))


@pytest.mark.parametrize("backend", ["numpy", pytest.param("numba", marks=needs_numba)])
def test_values_one_ulp_apart_tie_and_the_first_action_wins(backend: str) -> None:
    world = _near_tie_world()
    theta = np.array([[-1.0, 2.0, -1.0]])
    planner = GridworldPlanner(world, backend=backend)
    entry, _ = planner.solve(theta)
    q = entry[2][world.successor_table()[world.state_index((1, 0))], 0]
    ne, se = cs.ACTION_NAMES.index("NE"), cs.ACTION_NAMES.index("SE")
    assert 0 < q[se] - q[ne] < 1e-15  # a strict argmax would take SE
    assert planner.trajectories(theta)[0].action_names == ("NE", "E", "SE")


def test_an_unknown_backend_is_refused() -> None:
    with pytest.raises(cs.InvalidArgumentError, match="backend"):
        GridworldPlanner(cs.Gridworld(np.zeros((2, 2))), backend="fortran")
