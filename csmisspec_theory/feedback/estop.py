r"""E-stops: the human may stop the robot's trajectory after any move (SPEC §6.2).

The robot executes ``ξ_R = (s_0, …, s_T)``. The choices are "stop after ``t`` moves",
``t = 0 … T−1``, and "no stop"; stopping ends the episode, so "stop after ``t``" is grounded as
the prefix ``(s_0, …, s_t)`` with features ``Σ_{i=1..t} φ(s_i)`` (summed in the same order as
a trajectory's, so the prefix of ``T − 1`` moves plus ``φ(s_T)`` is "no stop" to the last bit).
Master element ``t`` is the stop after ``t`` moves and element ``T`` is "no stop" (``ξ_R``).

Misspecification (:func:`delay_masks`): a human who reacts only after a delay ``d``
(``C_H`` = stops ``t ≥ d`` and no stop) against a robot that assumes any ``t``, and the reverse.
The **off-switch** is the e-stop restricted to ``{stop after 0, no stop}``:
``estop_masks(T, [0])``; it needs nothing of its own.
"""

from __future__ import annotations

from collections.abc import Iterable, Set

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.pipeline import ChoiceProblem
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.feedback.demonstration import demonstration_problem
from csmisspec_theory.feedback.registry import FeedbackType, register_feedback
from csmisspec_theory.validation import as_indices, as_int, check_flag, check_size
from csmisspec_theory.worlds.gridworld import Gridworld, Trajectory, rollout
from csmisspec_theory.worlds.gridworld.world import MAX_HORIZON

__all__ = [
    "ESTOP",
    "check_episode",
    "delay_masks",
    "estop_choices",
    "estop_masks",
    "estop_problem",
]

BoolArray = npt.NDArray[np.bool_]


def check_episode(world: Gridworld, trajectory: object, name: str = "trajectory") -> Trajectory:
    """``trajectory`` itself when it is an episode of ``world`` (SPEC §3), else a clear error.

    Raises:
        InvalidTypeError: When ``world`` or ``trajectory`` has the wrong type.
        InvalidArgumentError: When ``trajectory`` is not an episode of ``world`` (another
            start, a move the dynamics do not allow, moves after the goal, a wrong length or
            features that are not its cells').
    """
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    if not isinstance(trajectory, Trajectory):
        raise InvalidTypeError(f"{name} must be a Trajectory, got {type(trajectory).__name__}")
    try:
        replay = rollout(world, trajectory.actions)
    except InvalidArgumentError as exc:
        raise InvalidArgumentError(f"{name} is not an episode of this world: {exc}") from None
    if replay != trajectory or replay.features.tobytes() != trajectory.features.tobytes():
        raise InvalidArgumentError(
            f"{name} is not an episode of this world: its cells or features differ from the "
            f"world's for its actions {trajectory.action_names}"
        )
    return trajectory


def estop_choices(world: Gridworld, robot_trajectory: Trajectory) -> list[Trajectory]:
    """The ``T + 1`` choices of an e-stop, grounded: the prefixes of ``t < T`` moves, then ``ξ_R``.

    Raises:
        InvalidArgumentError: When ``robot_trajectory`` is not an episode of ``world``.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import rollout
        >>> world = Gridworld(np.zeros((3, 3)), horizon=4)
        >>> [c.cells for c in estop_choices(world, rollout(world, ["SE", "SE"]))]
        [((0, 0),), ((0, 0), (1, 1)), ((0, 0), (1, 1), (2, 2))]
    """
    xi = check_episode(world, robot_trajectory, "robot_trajectory")
    feats = world.features.reshape(-1, 3)
    states = [world.state_index(c) for c in xi.cells]
    acc = np.zeros(3, dtype=np.float64)
    out = []
    for t in range(xi.length):
        out.append(Trajectory(xi.cells[: t + 1], xi.actions[:t], acc, ends_at_goal=False))
        acc = acc + feats[states[t + 1]]  # the order of trajectory_from_states
    return [*out, xi]


def estop_problem(
    world: Gridworld, robot_trajectory: Trajectory, prior: Prior, theta_star: npt.ArrayLike
) -> ChoiceProblem:
    """The pipeline's problem of an e-stop of ``robot_trajectory`` (the world's DP plans).

    Raises:
        InvalidArgumentError: When ``robot_trajectory`` is not an episode of ``world``, or for a
            bad prior or ``theta_star``.
    """
    return demonstration_problem(world, estop_choices(world, robot_trajectory), prior, theta_star)


def _time(t: object, horizon: int, name: str, *, no_stop: bool) -> int:
    tt = as_int(t, name)
    top = horizon if no_stop else horizon - 1
    if not 0 <= tt <= top:
        raise InvalidArgumentError(f"{name} must be in 0..{top} for T = {horizon}, got {tt}")
    return tt


def _length(length: object) -> int:
    """``T``: the moves of the robot's trajectory, ``1 ≤ T ≤`` the horizon limit."""
    n = as_int(length, "length")
    if n < 1:
        raise InvalidArgumentError(f"length must be >= 1 (moves of ξ_R), got {n}")
    return check_size(n, "length (moves of ξ_R)", limit=MAX_HORIZON)


def estop_masks(length: int, stops: Iterable[int], *, no_stop: bool = True) -> BoolArray:
    """The ``(1, T + 1)`` mask of the choices "stop after ``t``" for ``t`` in ``stops``.

    Args:
        length: ``T``, the number of moves of the robot's trajectory (``≥ 1``).
        stops: Stop times, each in ``0..T−1``.
        no_stop: Include "no stop" (element ``T``).

    Raises:
        InvalidArgumentError: For ``T`` outside ``1..MAX_HORIZON`` (a trajectory's moves), a
            stop time out of range, or an empty set.
        InvalidTypeError: For a ``stops`` that is not a collection of integers.

    Examples:
        >>> estop_masks(3, [0]).tolist()  # the off-switch: stop now or let it run
        [[True, False, False, True]]
    """
    n = _length(length)
    mask = np.zeros((1, n + 1), dtype=bool)
    for t in as_indices(list(stops) if isinstance(stops, Set) else stops, "stops"):
        mask[0, _time(t, n, "stop time t", no_stop=False)] = True
    mask[0, n] = check_flag(no_stop, "no_stop")
    if not mask.any():
        raise InvalidArgumentError("the e-stop choice set is empty")
    return mask


def delay_masks(
    length: int, delay: int, *, robot_assumes_delay: bool = False
) -> tuple[BoolArray, BoolArray]:
    """``(C_R, C_H)`` of a reaction delay ``d``: stops ``t ≥ d`` and no stop, against all.

    By default the human has the delay and the robot assumes any ``t`` (``C_H ⊆ C_R``); with
    ``robot_assumes_delay`` it is the reverse (the swap).

    Raises:
        InvalidArgumentError: For ``d`` outside ``0..T`` (``d = T``: only "no stop" is left).

    Examples:
        >>> r, h = delay_masks(3, 2)
        >>> r.tolist(), h.tolist()
        ([[True, True, True, True]], [[False, False, True, True]])
    """
    n = _length(length)
    d = _time(delay, n, "delay d", no_stop=True)
    every = np.ones((1, n + 1), dtype=bool)
    late = every.copy()
    late[0, :d] = False  # stops t < d are too early for the human; "no stop" stays
    swap = check_flag(robot_assumes_delay, "robot_assumes_delay")
    return (late, every) if swap else (every, late)


ESTOP = register_feedback(
    FeedbackType(
        name="estop",
        choice_set="stop the robot's trajectory after t moves (t = 0…T−1) or not at all; the "
        "off-switch is its t = 0 case",
        grounding="the prefix of t moves (features of the cells entered so far); no stop is ξ_R",
        misspecification="a human who reacts only after a delay d (stops t ≥ d) against a robot "
        "that assumes any t, or the reverse",
        module=__name__,
    )
)
"""E-stops, registered in :data:`~csmisspec_theory.feedback.FEEDBACK_TYPES`."""
