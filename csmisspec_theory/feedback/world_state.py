r"""The state of the world: the robot sees only where the human ended up (SPEC §6.2).

The human acted for ``T`` moves from the start (Shah et al. 2019); the robot observes only the
final cell ``s``. The choice set is every cell where an episode of ``T`` moves can end: a
non-goal cell reached by exactly ``T`` moves that never enter the goal, and the goal if it can be
entered at any step ``≤ T``; cells are listed in row-major order (:func:`reachable_cells`). The
grounding depends on θ: the value of ``s`` is the best return of such an episode ending at ``s``
(:func:`cell_values`, a max-plus DP batched over θ), so ``U`` is ``K × n`` and not ``Φ θᵀ``.

Misspecification: the robot assumes ``T_R ≠ T_H`` moves. That changes both the set (cells
reachable in ``T_R`` moves) and the grounding (best returns over ``T_R`` moves), so the robot's
model carries its own value matrix (:class:`GroundedRobot`) while the problem holds the true
one: the human's values on ``C_H`` and, on cells only the robot considers, the values those
options have under the robot's horizon. The classifier is unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch, Prior, linear_rewards
from csmisspec_theory.core.inference import posterior_values_batch
from csmisspec_theory.core.pipeline import ChoiceProblem, evaluate
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.feedback.demonstration import EVALUATION_TOL
from csmisspec_theory.feedback.registry import FeedbackType, register_feedback
from csmisspec_theory.models import BoltzmannRobot, OptimalHuman
from csmisspec_theory.validation import (
    as_int,
    check_beta,
    check_instance,
    check_pair_masks,
    check_size,
    float_array,
    index_array,
)
from csmisspec_theory.worlds.gridworld import Cell, Gridworld, planner_for
from csmisspec_theory.worlds.gridworld.world import check_thetas

__all__ = [
    "MAX_MOVES",
    "WORLD_STATE",
    "GroundedRobot",
    "cell_values",
    "evaluate_world_state",
    "reachable_cells",
    "world_state_problem",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

MAX_MOVES = 100_000
"""The most moves ``T`` of a world-state episode: the DP costs ``O(T · S · K)`` (five array
passes a move)."""


def _moves(world: object, moves: object, name: str = "moves") -> tuple[Gridworld, int]:
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    what = "moves" if name == "moves" else f"{name}: moves"
    t = as_int(moves, name)
    if t < 1:
        raise InvalidArgumentError(f"{what} must be an integer >= 1, got {t}")
    return world, check_size(t, what, limit=MAX_MOVES)


def _best(world: Gridworld, moves: int, thetas: FloatArray) -> FloatArray:
    """``(M, S)`` best return of a ``moves``-move episode ending at each cell (``−inf``: none).

    One step is ``best'(s) = max over the predecessors p of s of best(p), plus θ·φ(s)``. On the
    grid the predecessors of ``s`` are its eight neighbours, and ``s`` itself when it lies on
    the border (a move off the grid stays in place), so the maximum is taken over shifted
    views of the ``(H, W, M)`` table (a 3 × 3 neighbourhood without its centre, as a row pass
    and a column pass): the same numbers as the maximum over the predecessor list, exactly.
    """
    rows, cols = world.shape
    m = thetas.shape[0]
    reward = linear_rewards(thetas, world.features.reshape(-1, 3)).T.reshape(rows, cols, m)
    (sr, sc), (gr, gc) = world.start, world.goal
    border = np.ones((rows, cols), dtype=bool)
    border[1:-1, 1:-1] = False
    alive = np.full((rows + 2, cols + 2, m), -np.inf)  # padded with a frame of -inf
    alive[sr + 1, sc + 1] = 0.0
    at_goal = np.full(m, -np.inf)
    for t in range(1, moves + 1):
        # After t moves only the box of Chebyshev radius t around the start can be reached;
        # every cell outside it stays -inf, as the full table's would.
        r0, r1 = max(0, sr - t), min(rows - 1, sr + t)
        c0, c1 = max(0, sc - t), min(cols - 1, sc + t)
        a = alive[r0 : r1 + 3, c0 : c1 + 3]  # the box with a one-cell frame
        side = np.maximum(a[:, :-2], a[:, 2:])  # the left and right neighbours
        row3 = np.maximum(side, a[:, 1:-1])  # left, centre and right
        nxt = np.maximum(row3[:-2], row3[2:])  # the rows above and below
        np.maximum(nxt, side[1:-1], out=nxt)  # left and right on the same row
        edge = border[r0 : r1 + 1, c0 : c1 + 1]
        nxt[edge] = np.maximum(nxt[edge], a[1:-1, 1:-1][edge])  # a border cell's self-loop
        np.add(nxt, reward[r0 : r1 + 1, c0 : c1 + 1], out=nxt)
        if r0 <= gr <= r1 and c0 <= gc <= c1:
            at_goal = np.maximum(at_goal, nxt[gr - r0, gc - c0])
            nxt[gr - r0, gc - c0] = -np.inf  # an episode that entered the goal has ended
        alive[r0 + 1 : r1 + 2, c0 + 1 : c1 + 2] = nxt
    best = alive[1:-1, 1:-1].reshape(rows * cols, m).T.copy()
    best[:, world.state_index(world.goal)] = at_goal
    return best


def reachable_cells(world: Gridworld, moves: int) -> list[Cell]:
    """The cells where an episode of ``moves`` moves can end, in row-major order.

    Raises:
        InvalidArgumentError: For ``moves`` outside ``1..MAX_MOVES``.
        InvalidTypeError: For a world that is not a :class:`Gridworld`.

    Examples:
        >>> import numpy as np
        >>> reachable_cells(Gridworld(np.zeros((2, 3))), 1)
        [(0, 0), (0, 1), (1, 0), (1, 1)]
    """
    w, t = _moves(world, moves)
    best = _best(w, t, np.zeros((1, 3)))[0]
    return [w.cell(int(s)) for s in np.flatnonzero(np.isfinite(best))]


def cell_values(world: Gridworld, moves: int, thetas: npt.ArrayLike) -> FloatArray:
    """The θ-dependent grounding ``U`` ``(M, n)`` over the cells of :func:`reachable_cells`.

    ``U[k, i]`` is the best return under ``θ_k`` of an episode of ``moves`` moves ending at the
    ``i``-th reachable cell.

    Raises:
        InvalidArgumentError: For ``moves`` outside ``1..MAX_MOVES`` or bad ``thetas``
            ``(M, 3)``.
    """
    w, t = _moves(world, moves)
    th = check_thetas(thetas, "thetas")
    best = _best(w, t, th)
    reachable = np.isfinite(best[0] if th.shape[0] else _best(w, t, np.zeros((1, 3)))[0])
    out: FloatArray = best[:, reachable]  # (0, n) for no parameters
    return out


@dataclass(frozen=True, eq=False)
class GroundedRobot:
    """A Boltzmann robot with its own value matrix (its own grounding of each master element).

    The pipeline's robot model for a grounding misspecification: its beliefs use ``values``
    ``(K, n)`` over the master set instead of the problem's true ``U``.

    Attributes:
        values: The robot's ``U`` ``(K, n)``; only its columns in ``C_R`` are read.
        beta: Rationality ``β``.
    """

    values: FloatArray
    beta: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", float_array(self.values, "values", 2))
        object.__setattr__(self, "beta", check_beta(self.beta))

    def beliefs(
        self, values: FloatArray, members: BoolArray, chosen: IntArray, prior: Prior
    ) -> BeliefBatch:
        """Boltzmann posteriors over the robot's own values (``values`` is ignored)."""
        check_instance(prior, Prior, "prior")
        values = float_array(values, "values", 2)
        if self.values.shape != values.shape:
            raise InvalidArgumentError(
                f"the robot's values have shape {self.values.shape}, the problem's {values.shape}"
            )
        r, _ = check_pair_masks(members, members, values.shape[1])
        c = index_array(chosen, "chosen", values.shape[1])
        return posterior_values_batch(self.values, r, c, prior, self.beta)


def world_state_problem(
    world: Gridworld,
    prior: Prior,
    theta_star: npt.ArrayLike,
    *,
    t_robot: int,
    t_human: int,
    beta: float = 1.0,
) -> tuple[ChoiceProblem, GroundedRobot, BoolArray, BoolArray]:
    r"""The pipeline's problem of a world-state tuple ``⟨T_R, T_H⟩``, and the robot's model.

    Master elements are the cells reachable in ``T_R`` or ``T_H`` moves (row-major). The
    problem's values are the human's (``T_H``) on ``C_H`` and the robot's (``T_R``) on
    ``C_R \ C_H``; the returned :class:`GroundedRobot` uses ``T_R`` values on ``C_R``.

    Returns:
        ``(problem, robot_model, robot_mask, human_mask)``; masks ``(1, n)``.

    Raises:
        InvalidArgumentError: For ``t_robot`` or ``t_human`` outside ``1..MAX_MOVES``, or a bad
            prior, ``theta_star`` or ``beta``.
    """
    w, t_r = _moves(world, t_robot, "t_robot")
    t_h = _moves(w, t_human, "t_human")[1]
    if not isinstance(prior, Prior) or prior.dim != 3:
        raise InvalidTypeError("prior must be a Prior over (w_lava, w_goal, w_alive)")
    t_star = check_thetas(theta_star, "theta_star", single=True)
    grid = np.vstack([prior.thetas, t_star])
    best_r = _best(w, t_r, grid)
    best_h = best_r if t_h == t_r else _best(w, t_h, grid)
    in_r, in_h = np.isfinite(best_r[0]), np.isfinite(best_h[0])
    cols = np.flatnonzero(in_r | in_h)
    true = np.where(
        in_h[None, cols], best_h[:, cols], np.where(in_r[None, cols], best_r[:, cols], 0)
    )
    robot_values = np.where(in_r[None, cols], best_r[:, cols], 0.0)[:-1]
    problem = ChoiceProblem(
        values=true[:-1],
        true_values=true[-1],
        prior=prior,
        theta_star=t_star[0],
        planner=planner_for(w),
        elements=[w.cell(int(s)) for s in cols],
    )
    return problem, GroundedRobot(robot_values, beta), in_r[None, cols], in_h[None, cols]


def evaluate_world_state(
    world: Gridworld,
    prior: Prior,
    theta_star: npt.ArrayLike,
    *,
    t_robot: int,
    t_human: int,
    beta: float = 1.0,
) -> EvaluationBatch:
    r"""Evaluate a world-state tuple through the pipeline: optimal human, the robot's horizon.

    ``B_H`` is the Boltzmann belief over ``C_H`` with the human's grounding; ``B_R`` the one
    over ``C_R`` with the robot's (:class:`GroundedRobot`).

    Raises:
        UndefinedMeasureError: When the human's final cell cannot be reached in ``T_R`` moves.
        InvalidArgumentError: As :func:`world_state_problem`.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import circle_prior, default_theta_star
        >>> world = Gridworld(np.zeros((3, 3)), horizon=4)
        >>> prior, ts = circle_prior(8), default_theta_star(8)
        >>> batch = evaluate_world_state(world, prior, ts, t_robot=3, t_human=3)
        >>> str(batch.classification.classes()[0]), float(batch.regret[0])
        ('EXACT', 0.0)
    """
    problem, robot, r, h = world_state_problem(
        world, prior, theta_star, t_robot=t_robot, t_human=t_human, beta=beta
    )
    return evaluate(
        problem,
        r,
        h,
        human_model=OptimalHuman(EVALUATION_TOL),
        robot_model=robot,
        reference_model=BoltzmannRobot(beta),
        tol=EVALUATION_TOL,
    )


WORLD_STATE = register_feedback(
    FeedbackType(
        name="world_state",
        choice_set="the cells where an episode of T moves from the start can end (row-major)",
        grounding="θ-dependent: a cell's value is the best return of such an episode ending "
        "there (U is K × n, not Φθᵀ)",
        misspecification="the robot assumes T_R ≠ T_H moves: another set of reachable cells "
        "and another grounding",
        module=__name__,
    )
)
"""World state, registered in :data:`~csmisspec_theory.feedback.FEEDBACK_TYPES`."""
