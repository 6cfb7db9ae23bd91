"""Hypothesis strategies for random lava gridworlds (sizes, lava, start and goal, horizon)."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from csmisspec_theory.worlds.gridworld.world import Gridworld

__all__ = ["gridworlds", "lava_grids", "lava_values"]


def _check_range(name: str, low: Any, high: Any, floor: int) -> None:
    for label, value in ((f"min_{name}", low), (f"max_{name}", high)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise InvalidArgument(f"{label} must be an integer, got {value!r}")
        if value < floor:
            raise InvalidArgument(f"{label} must be >= {floor}, got {value}")
    if low > high:
        raise InvalidArgument(f"min_{name}={low} must not exceed max_{name}={high}")


def lava_values() -> st.SearchStrategy[float]:
    """Lava intensities in ``[0, 1]``: often exactly 0 or 1, sometimes dyadic, else any float.

    Examples:
        >>> from hypothesis import given
        >>> @given(lava_values())
        ... def check(v):
        ...     assert 0.0 <= v <= 1.0
        >>> check()
    """
    return st.one_of(
        st.just(0.0),
        st.just(1.0),
        st.sampled_from([0.25, 0.5, 0.75]),
        st.floats(min_value=0.0, max_value=1.0, allow_nan=False, allow_subnormal=False),
    )


def lava_grids(
    *,
    min_rows: int = 1,
    max_rows: int = 4,
    min_cols: int = 1,
    max_cols: int = 4,
    values: st.SearchStrategy[float] | None = None,
) -> st.SearchStrategy[np.ndarray[Any, np.dtype[np.float64]]]:
    """Lava grids: ``(H, W)`` float arrays with ``min_rows ≤ H ≤ max_rows`` (likewise ``W``).

    Args:
        min_rows: Smallest number of rows, ``≥ 1``.
        max_rows: Largest number of rows.
        min_cols: Smallest number of columns, ``≥ 1``.
        max_cols: Largest number of columns.
        values: Strategy for each cell's lava, values in ``[0, 1]``; default
            :func:`lava_values`.

    Raises:
        hypothesis.errors.InvalidArgument: For sizes that are not integers ``≥ 1`` or an empty
            range.
    """
    _check_range("rows", min_rows, max_rows, 1)
    _check_range("cols", min_cols, max_cols, 1)
    cell = lava_values() if values is None else values
    return st.tuples(st.integers(min_rows, max_rows), st.integers(min_cols, max_cols)).flatmap(
        lambda shape: st.lists(
            cell, min_size=shape[0] * shape[1], max_size=shape[0] * shape[1]
        ).map(lambda cells: np.array(cells, dtype=np.float64).reshape(shape))
    )


def gridworlds(
    *,
    min_rows: int = 1,
    max_rows: int = 4,
    min_cols: int = 1,
    max_cols: int = 4,
    min_horizon: int = 1,
    max_horizon: int = 5,
    lava: st.SearchStrategy[float] | None = None,
    corners: bool = False,
) -> st.SearchStrategy[Gridworld]:
    """Random valid gridworlds (SPEC §3).

    Sizes, lava, horizon and (unless ``corners``) start and goal are drawn; start and goal are
    distinct cells, so grids have at least two cells.

    Args:
        min_rows: Smallest number of rows, ``≥ 1``.
        max_rows: Largest number of rows.
        min_cols: Smallest number of columns, ``≥ 1``.
        max_cols: Largest number of columns.
        min_horizon: Smallest horizon, ``≥ 1``.
        max_horizon: Largest horizon.
        lava: Strategy for each cell's lava in ``[0, 1]``; default :func:`lava_values`.
        corners: Use the paper's default start ``(0, 0)`` and goal ``(H − 1, W − 1)``
            instead of drawing them.

    Raises:
        hypothesis.errors.InvalidArgument: For bad ranges, or sizes that only allow a
            ``1 × 1`` grid (start and goal must differ).

    Examples:
        >>> from hypothesis import given
        >>> @given(gridworlds(max_rows=3, max_cols=3))
        ... def check(world):
        ...     assert world.start != world.goal and 1 <= world.horizon <= 5
        >>> check()
    """
    _check_range("rows", min_rows, max_rows, 1)
    _check_range("cols", min_cols, max_cols, 1)
    _check_range("horizon", min_horizon, max_horizon, 1)
    if max_rows * max_cols < 2:
        raise InvalidArgument(
            f"max_rows={max_rows} and max_cols={max_cols} only allow a 1 x 1 grid, where start "
            "and goal cannot differ"
        )
    if not isinstance(corners, bool):
        raise InvalidArgument(f"corners must be a bool, got {corners!r}")
    return _gridworlds(
        min_rows, max_rows, min_cols, max_cols, min_horizon, max_horizon, lava, corners
    )


@st.composite
def _gridworlds(
    draw: st.DrawFn,
    min_rows: int,
    max_rows: int,
    min_cols: int,
    max_cols: int,
    min_horizon: int,
    max_horizon: int,
    lava: st.SearchStrategy[float] | None,
    corners: bool,
) -> Gridworld:
    n_rows = draw(st.integers(max(min_rows, 2) if max_cols == 1 else min_rows, max_rows))
    n_cols = draw(st.integers(max(min_cols, 2) if n_rows == 1 else min_cols, max_cols))
    grid = draw(
        lava_grids(min_rows=n_rows, max_rows=n_rows, min_cols=n_cols, max_cols=n_cols, values=lava)
    )
    horizon = draw(st.integers(min_horizon, max_horizon))
    if corners:
        return Gridworld(grid, horizon=horizon)
    n_cells = n_rows * n_cols
    start = draw(st.integers(0, n_cells - 1))
    goal = draw(st.integers(0, n_cells - 2))
    goal += goal >= start  # distinct from start by construction, no filtering
    return Gridworld(
        grid,
        horizon=horizon,
        start=divmod(start, n_cols),
        goal=divmod(goal, n_cols),
    )
