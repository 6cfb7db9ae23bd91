"""The lava gridworld of the paper (Section 4.1): cells, features, actions and the state graph."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import MAX_MAGNITUDE, as_int, check_size, float_array

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "FEATURE_NAMES",
    "MAX_CELLS",
    "MAX_HORIZON",
    "Cell",
    "Gridworld",
    "action_index",
    "as_cell",
    "check_thetas",
    "validate_lava",
]

Cell = tuple[int, int]
"""A grid cell ``(row, col)``; row 0 is the top row."""

ACTION_NAMES: tuple[str, ...] = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")
"""The eight actions, in the order that breaks ties (SPEC §3)."""

ACTIONS: tuple[tuple[int, int], ...] = (
    (-1, 0),
    (-1, +1),
    (0, +1),
    (+1, +1),
    (+1, 0),
    (+1, -1),
    (0, -1),
    (-1, -1),
)
"""``(Δrow, Δcol)`` of each action, index-aligned with :data:`ACTION_NAMES`."""

FEATURE_NAMES: tuple[str, ...] = ("lava", "goal", "alive")
"""Names of the state features ``φ(s) = (lava(s), goal(s), 1)``.

They match the parameters ``θ = (w_lava, w_goal, w_alive)``, in that order.
"""


def as_cell(value: object, name: str, shape: tuple[int, int]) -> Cell:
    """Validate a ``(row, col)`` pair inside a grid of ``shape``."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 2:
        raise InvalidTypeError(f"{name} must be a (row, col) pair of integers, got {value!r}")
    row = as_int(value[0], f"{name}[0] (row)")
    col = as_int(value[1], f"{name}[1] (col)")
    n_rows, n_cols = shape
    if not (0 <= row < n_rows and 0 <= col < n_cols):
        raise InvalidArgumentError(
            f"{name} must lie inside the {n_rows} x {n_cols} grid "
            f"(0 <= row < {n_rows}, 0 <= col < {n_cols}), got {(row, col)!r}"
        )
    return (row, col)


MAX_CELLS = 40_000
"""The most cells a :class:`Gridworld` may have (200 × 200). Its state graph (networkx, the one
definition of the dynamics), successor table and DP tables grow with the cells: 200 × 200
builds in about 3 s on one core, 500 × 500 in about 25 s."""

MAX_HORIZON = 100_000
"""The longest horizon a :class:`Gridworld` accepts (as world state's ``MAX_MOVES``).

The DP stops early once its values are stationary, but when they never are (a positive living
reward) it runs ``horizon`` backups, each a few numpy calls, and a trajectory that never
reaches the goal has ``horizon`` moves: at 10⁵ that is about 5 s of work even on a 1 × 2 grid
(measured on 2 cores), at 10⁶ it was 110 s, so longer horizons are refused when the world is
built."""


def validate_lava(lava: object, name: str = "lava") -> npt.NDArray[np.float64]:
    """Return ``lava`` as a read-only ``(H, W)`` float64 copy, or raise a clear error.

    Args:
        lava: A 2-D array-like of real numbers, all finite and in ``[0, 1]``.
        name: The argument name used in error messages.

    Returns:
        A new, read-only ``float64`` array of shape ``(H, W)``.

    Raises:
        InvalidTypeError: When ``lava`` is not numeric (strings, objects, complex numbers).
        InvalidArgumentError: When it is not 2-D, is empty, or holds NaN, infinite or
            out-of-range values.
    """
    try:
        raw = np.asarray(lava)
    except (TypeError, ValueError) as exc:  # ragged nested lists
        raise InvalidArgumentError(
            f"{name} must be a rectangular 2-D array of numbers in [0, 1], got {lava!r}: {exc}"
        ) from None
    if raw.dtype == np.bool_ or not (
        np.issubdtype(raw.dtype, np.integer) or np.issubdtype(raw.dtype, np.floating)
    ):
        raise InvalidTypeError(
            f"{name} must be a real numeric array (integer or float), got dtype {raw.dtype}"
        )
    if raw.ndim != 2:
        raise InvalidArgumentError(
            f"{name} must be 2-D with shape (H, W), got {raw.ndim}-D shape {raw.shape}"
        )
    if raw.size == 0:
        raise InvalidArgumentError(f"{name} must have at least one cell, got shape {raw.shape}")
    arr = np.array(raw, dtype=np.float64)
    bad = ~np.isfinite(arr)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise InvalidArgumentError(
            f"{name} must be finite, got {arr[where]!r} at cell {where} "
            f"({int(bad.sum())} non-finite cell(s))"
        )
    out = (arr < 0.0) | (arr > 1.0)
    if out.any():
        where = tuple(int(i) for i in np.argwhere(out)[0])
        raise InvalidArgumentError(
            f"{name} must lie in [0, 1], got {arr[where]!r} at cell {where} "
            f"({int(out.sum())} cell(s) out of range)"
        )
    arr += 0.0  # turn any -0.0 into +0.0 so feature sums never depend on the sign of zero
    arr.setflags(write=False)
    return arr


class Gridworld:
    r"""A deterministic lava gridworld (paper, Section 4.1; SPEC §3).

    The grid has ``H × W`` cells ``(row, col)``, row 0 at the top. Each cell ``s`` has features
    ``φ(s) = (lava(s), goal(s), 1)``. The eight actions (:data:`ACTIONS`, order N, NE, E, SE,
    S, SW, W, NW) move one cell; a move off the grid leaves the robot in place. An episode starts
    at ``start``, earns ``θ·φ(s_t)`` for each cell entered, and ends on entering ``goal`` or
    after ``horizon`` moves.

    Args:
        lava: ``(H, W)`` array of lava intensities, finite and in ``[0, 1]``.
        horizon: Maximum number of moves, an integer in ``1..MAX_HORIZON``. Default 35 (the
            paper's).
        start: Start cell ``(row, col)``. Default ``(0, 0)``, the upper-left corner.
        goal: Goal cell; default ``(H − 1, W − 1)``, the lower-right corner. Must differ
            from ``start``.

    Raises:
        InvalidTypeError: For a non-numeric lava array, a non-integer horizon, or a start or
            goal that is not a pair of integers.
        InvalidArgumentError: For lava that is not 2-D, not finite or outside ``[0, 1]``, more
            than :data:`MAX_CELLS` cells, a horizon outside ``1..MAX_HORIZON``, a start or goal
            outside the grid, or ``start == goal``.

    Examples:
        >>> import numpy as np
        >>> world = Gridworld(np.zeros((2, 3)), horizon=4)
        >>> world.shape, world.start, world.goal
        ((2, 3), (0, 0), (1, 2))
        >>> world.features[1, 2].tolist()
        [0.0, 1.0, 1.0]
        >>> world.graph.edges[(0, 0), (0, 0)]["actions"]
        ('N', 'NE', 'SW', 'W', 'NW')

    Notes:
        The object is immutable: its arrays are read-only and it has no setters. The state
        graph :attr:`graph` is the single source of the dynamics; planning reads its successor
        table from it (:meth:`successor_table`).
    """

    __slots__ = (
        "__weakref__",
        "_features",
        "_goal",
        "_graph",
        "_horizon",
        "_lava",
        "_start",
        "_successors",
    )

    def __init__(
        self,
        lava: npt.ArrayLike,
        *,
        horizon: int = 35,
        start: Cell = (0, 0),
        goal: Cell | None = None,
    ) -> None:
        lava_arr = validate_lava(lava)
        shape = (int(lava_arr.shape[0]), int(lava_arr.shape[1]))
        if lava_arr.size > MAX_CELLS:
            raise InvalidArgumentError(
                f"the grid has {lava_arr.size:,} cells, over the limit of {MAX_CELLS:,} (the "
                "state graph and every DP table grow with the cells); use a smaller grid"
            )
        horizon_int = as_int(horizon, "horizon")
        if horizon_int < 1:
            raise InvalidArgumentError(f"horizon must be an integer >= 1, got {horizon_int}")
        check_size(horizon_int, "horizon", limit=MAX_HORIZON)
        start_cell = as_cell(start, "start", shape)
        goal_cell = (shape[0] - 1, shape[1] - 1) if goal is None else as_cell(goal, "goal", shape)
        if start_cell == goal_cell:
            raise InvalidArgumentError(
                f"start and goal must be different cells, both are {start_cell!r}"
                + (" (the default goal of a 1 x 1 grid is its only cell)" if goal is None else "")
            )
        self._lava = lava_arr
        self._horizon = horizon_int
        self._start = start_cell
        self._goal = goal_cell
        features = np.zeros((*shape, 3), dtype=np.float64)
        features[:, :, 0] = lava_arr
        features[goal_cell[0], goal_cell[1], 1] = 1.0
        features[:, :, 2] = 1.0
        features.setflags(write=False)
        self._features = features
        self._graph: Any = None  # built on first use: networkx is imported only then
        self._successors: npt.NDArray[np.intp] | None = None

    @staticmethod
    def _build_graph(shape: tuple[int, int]) -> Any:
        """Build the state graph: one edge per distinct (cell, successor), labelled by actions."""
        import networkx as nx

        n_rows, n_cols = shape
        graph = nx.DiGraph()
        graph.add_nodes_from((r, c) for r in range(n_rows) for c in range(n_cols))
        for r in range(n_rows):
            for c in range(n_cols):
                labels: dict[Cell, list[str]] = {}
                for name, (dr, dc) in zip(ACTION_NAMES, ACTIONS, strict=True):
                    nr, nc = r + dr, c + dc
                    target = (nr, nc) if 0 <= nr < n_rows and 0 <= nc < n_cols else (r, c)
                    labels.setdefault(target, []).append(name)
                for target, names in labels.items():
                    graph.add_edge((r, c), target, actions=tuple(names))
        return graph

    # -- read-only attributes ------------------------------------------------------------------

    @property
    def lava(self) -> npt.NDArray[np.float64]:
        """``(H, W)`` read-only lava intensities in ``[0, 1]``."""
        return self._lava

    @property
    def features(self) -> npt.NDArray[np.float64]:
        """``(H, W, 3)`` read-only state features ``(lava, goal, alive)``."""
        return self._features

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``: number of rows and columns."""
        return (int(self._lava.shape[0]), int(self._lava.shape[1]))

    @property
    def n_states(self) -> int:
        """Number of cells ``H · W``; cell ``(r, c)`` has state index ``r · W + c``."""
        return int(self._lava.size)

    @property
    def start(self) -> Cell:
        """The start cell ``(row, col)``."""
        return self._start

    @property
    def goal(self) -> Cell:
        """The goal cell ``(row, col)``; entering it ends the episode."""
        return self._goal

    @property
    def horizon(self) -> int:
        """Maximum number of moves in an episode."""
        return self._horizon

    @property
    def graph(self) -> Any:
        """The state graph, a :class:`networkx.DiGraph`.

        Nodes are cells ``(row, col)``; there is one edge per distinct ``(cell, successor)``
        pair, whose attribute ``actions`` is the tuple of action names (in action order) that
        lead there. Border cells have a self-loop shared by every off-grid action. The goal
        keeps its out-edges: termination is the episode's rule, not the graph's.

        Treat it as read-only; the world's planning tables are derived from it once. It is
        built on first access (importing networkx then).
        """
        if self._graph is None:
            self._graph = self._build_graph(self.shape)
        return self._graph

    def state_index(self, cell: Cell) -> int:
        """Return the flat state index ``row · W + col`` of ``cell``.

        Raises:
            InvalidTypeError: When ``cell`` is not a pair of integers.
            InvalidArgumentError: When ``cell`` is outside the grid.
        """
        row, col = as_cell(cell, "cell", self.shape)
        return row * self.shape[1] + col

    def cell(self, index: int) -> Cell:
        """Return the cell ``(row, col)`` of flat state index ``index``.

        Raises:
            InvalidTypeError: When ``index`` is not an integer.
            InvalidArgumentError: When ``index`` is outside ``0 .. H·W − 1``.
        """
        i = as_int(index, "index")
        if not 0 <= i < self.n_states:
            raise InvalidArgumentError(
                f"index must be a state index in 0..{self.n_states - 1}, got {i}"
            )
        row, col = divmod(i, self.shape[1])
        return (row, col)

    def successor_table(self) -> npt.NDArray[np.intp]:
        """Return the ``(S, 8)`` read-only table ``T[s, a]`` of successor state indices.

        It is read from the edges of :attr:`graph` (their ``actions`` attribute), not from
        the action geometry, so the graph is the single definition of the dynamics.
        Computed once and cached.

        Raises:
            InvalidArgumentError: When the graph does not assign every action of every cell
                to exactly one edge (only possible if the graph was mutated).
        """
        if self._successors is None:
            n_cols = self.shape[1]
            index = {name: a for a, name in enumerate(ACTION_NAMES)}
            table = np.full((self.n_states, len(ACTIONS)), -1, dtype=np.intp)
            for (r, c), (tr, tc), names in self.graph.edges(data="actions"):
                s = r * n_cols + c
                for name in names:
                    a = index[name]
                    if table[s, a] != -1:
                        raise InvalidArgumentError(
                            f"graph assigns action {name} of cell {(r, c)} to two edges"
                        )
                    table[s, a] = tr * n_cols + tc
            if (table < 0).any():
                s, a = (int(i) for i in np.argwhere(table < 0)[0])
                raise InvalidArgumentError(
                    f"graph has no edge for action {ACTION_NAMES[a]} of cell {self.cell(s)}"
                )
            table.setflags(write=False)
            self._successors = table
        return self._successors

    def step(self, cell: Cell, action: int | str) -> Cell:
        """Return the cell reached from ``cell`` by ``action`` (an index or a name).

        Raises:
            InvalidArgumentError: For a cell outside the grid or an unknown action.
            InvalidTypeError: For a cell or action of the wrong type.
        """
        a = action_index(action)
        return self.cell(int(self.successor_table()[self.state_index(cell), a]))

    def __repr__(self) -> str:
        h, w = self.shape
        return (
            f"Gridworld(shape=({h}, {w}), start={self._start}, goal={self._goal}, "
            f"horizon={self._horizon}, lava_total={float(self._lava.sum()):.3f})"
        )


def action_index(action: object) -> int:
    """Return the index of an action given as an index ``0..7`` or a name such as ``"NE"``."""
    if isinstance(action, str):
        if action not in ACTION_NAMES:
            raise InvalidArgumentError(f"action must be one of {ACTION_NAMES}, got {action!r}")
        return ACTION_NAMES.index(action)
    a = as_int(action, "action")
    if not 0 <= a < len(ACTIONS):
        raise InvalidArgumentError(f"action index must be in 0..{len(ACTIONS) - 1}, got {a}")
    return a


def check_thetas(
    theta: npt.ArrayLike, name: str, *, single: bool = False
) -> npt.NDArray[np.float64]:
    """Validate gridworld parameters: ``(3,)`` when ``single`` else ``(M, 3)``; returns ``(M, 3)``.

    Raises:
        InvalidTypeError: For non-numeric parameters.
        InvalidArgumentError: For the wrong shape or non-finite values.
    """
    want = "(3,)" if single else "(M, 3)"
    arr = _thetas_array(theta, name, 1 if single else 2, want)
    if (single and arr.shape != (3,)) or (not single and (arr.ndim != 2 or arr.shape[1] != 3)):
        raise InvalidArgumentError(
            f"{name} must have shape {want} (w_lava, w_goal, w_alive), got shape {arr.shape}"
        )
    if arr.size and float(np.max(np.abs(arr))) > MAX_MAGNITUDE:
        raise InvalidArgumentError(
            f"{name} holds a magnitude over {MAX_MAGNITUDE:g}: the DP sums θ·φ over the horizon "
            "and would overflow; rescale the parameters (the optimal trajectory is invariant "
            "to a positive scale)"
        )
    return arr.reshape(-1, 3)


def _thetas_array(theta: npt.ArrayLike, name: str, ndim: int, want: str) -> npt.NDArray[np.float64]:
    try:
        return float_array(theta, name, ndim)
    except InvalidArgumentError as exc:
        if "dimensional" not in str(exc):
            raise
        raise InvalidArgumentError(
            f"{name} must have shape {want} (w_lava, w_goal, w_alive), got shape {np.shape(theta)}"
        ) from None
