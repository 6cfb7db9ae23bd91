"""The compiled backends (issue 15) against the numpy references, and the tie rules.

The planner's DP and rollout, the posterior kernel (bit-identical, ties included), the
correction tube's DPs (the max DP the same numbers, the log-sum-exp within 1e-12 relative to
``max(1, |value|)``), the backend choice (numba whenever it imports), and ``evaluate_pairs``'
mask fast path. The whole property suite also runs with ``CSMISSPEC_DP_BACKEND=numpy`` in CI.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import csmisspec_theory as cs
import csmisspec_theory.core
from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.inference import (
    boltzmann_log_likelihoods,
    default_backend,
    normalise_log_likelihoods,
    posterior_values_batch,
)
from csmisspec_theory.errors import MissingExtraError
from csmisspec_theory.feedback.correction import Tube, log_partition, tube_max, tube_optimum
from csmisspec_theory.feedback.demonstration import evaluate_pairs
from csmisspec_theory.models import BoltzmannRobot
from csmisspec_theory.strategies import gridworlds
from csmisspec_theory.worlds.gridworld import circle_prior, default_theta_star, master_choice_set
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


@needs_numba
@given(gridworlds(max_rows=5, max_cols=5, max_horizon=8), thetas)
def test_the_start_reach_dp_gives_the_tables_the_rollout_reads(
    world: cs.Gridworld, rows: list[tuple[float, float, float]]
) -> None:
    """``reach=True`` (the planner's own calls) skips cells the start cannot reach in time; on
    every cell it keeps (depth ≤ horizon − k in table k, the start in ``value``) it gives the
    whole DP's numbers, and the trajectories and start values are those of the reference."""
    t = np.array(rows)
    ref, fast = GridworldPlanner(world, backend="numpy"), GridworldPlanner(world, backend="numba")
    entry_ref, value_ref = (a.copy() for a in ref.solve(t))
    entry_fast, value_fast = fast.solve(t, reach=True)
    depth = fast._kernel.depth
    for k in range(world.horizon):
        kept = depth <= world.horizon - k
        np.testing.assert_array_equal(entry_fast[k][kept], entry_ref[k][kept])
    start = world.state_index(world.start)
    np.testing.assert_array_equal(value_fast[start], value_ref[start])
    assert fast.trajectories(t) == ref.trajectories(t)
    np.testing.assert_array_equal(fast.values(t), ref.values(t))


@given(gridworlds(max_rows=6, max_cols=6))
def test_the_depth_from_the_start_is_the_king_move_distance(world: cs.Gridworld) -> None:
    """On a grid of king moves (off-grid moves stay put) the fewest moves from the start to a
    cell is the Chebyshev distance, by hand."""
    depth = GridworldPlanner(world, backend="numpy")._kernel.depth
    r0, c0 = world.start
    for s in range(world.n_states):
        r, c = world.cell(s)
        assert depth[s] == max(abs(r - r0), abs(c - c0))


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


# Values that tie exactly, within ARGMAX_TOL (1e-9), one ulp apart, or not at all.
_NEAR_TIES = st.sampled_from([0.0, 1e-10, -1e-10, 1.0, 1.0 + 2**-52, 1.0 - 1e-10, -2.0, 3.5])


@st.composite
def posterior_cases(
    draw: st.DrawFn,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Prior]:
    """A value matrix ``(K, n)``, masks ``(P, n)`` built around chosen columns, and a prior."""
    k, n, p = draw(st.integers(1, 6)), draw(st.integers(1, 6)), draw(st.integers(1, 8))
    finite = st.floats(-30, 30, allow_nan=False, allow_infinity=False)
    values = draw(hnp.arrays(np.float64, (k, n), elements=st.one_of(_NEAR_TIES, finite)))
    chosen = np.array(draw(st.lists(st.integers(0, n - 1), min_size=p, max_size=p)))
    members = draw(hnp.arrays(np.bool_, (p, n)))
    members[np.arange(p), chosen] = True  # every set holds its chosen element, by construction
    weights = draw(hnp.arrays(np.float64, (k,), elements=st.sampled_from([0.0, 0.25, 1.0])))
    weights[draw(st.integers(0, k - 1))] = 1.0  # a positive total
    return values, members, chosen, Prior(np.arange(2.0 * k).reshape(k, 2), weights)


def _both(fn, *args, **kwargs):  # type: ignore[no-untyped-def]
    """``fn`` with the numpy and the numba backend: both results, or both errors' texts."""
    out = []
    for backend in ("numpy", "numba"):
        try:
            out.append(fn(*args, backend=backend, **kwargs))
        except cs.CsMisspecError as exc:
            out.append(f"{type(exc).__name__}: {exc}")
    return out


@needs_numba
@given(posterior_cases(), st.sampled_from([0.0, 0.3, 1.0, 7.0, math.inf]))
def test_compiled_posteriors_are_the_numpy_bits(case, beta: float) -> None:  # type: ignore[no-untyped-def]
    values, members, chosen, prior = case
    ref, fast = _both(posterior_values_batch, values, members, chosen, prior, beta)
    if isinstance(ref, str):  # beta = inf and no parameter explains a case: the same error
        assert fast == ref
        return
    np.testing.assert_array_equal(fast.probs, ref.probs)  # bit for bit, near-ties included
    if math.isfinite(beta):
        x = beta * values
        ll_ref, ll_fast = _both(boltzmann_log_likelihoods, x, members, chosen)
        np.testing.assert_array_equal(ll_fast, ll_ref)
        b_ref, b_fast = _both(normalise_log_likelihoods, ll_ref, prior.weights)
        np.testing.assert_array_equal(b_fast, b_ref)


@needs_numba
def test_values_1e17_apart_tie_in_the_argmax_posterior_with_either_backend() -> None:
    """β = ∞: values 2.2e-16 and 1e-10 below the best are maximisers too (tolerance 1e-9)."""
    values = np.array([[1.0, 1.0 + 2**-52, 1.0 - 1e-10, 0.5], [0.0, 0.0, 0.0, 1.0]])
    members = np.array([[True, True, True, True], [True, False, True, False]])
    prior = Prior([[1.0], [-1.0]])
    ref, fast = _both(posterior_values_batch, values, members, np.array([2, 0]), prior, math.inf)
    np.testing.assert_array_equal(fast.probs, ref.probs)
    np.testing.assert_array_equal(ref.probs, [[1.0, 0.0], [0.5, 0.5]])  # 1/3 · 1, then 1/2 each


@needs_numba
def test_the_robot_model_is_the_seam_of_the_posterior_backend() -> None:
    values = np.array([[0.0, 1.0, 2.0], [0.0, -1.0, 0.5]])
    members, chosen = np.array([[True, True, False], [True, True, True]]), np.array([1, 2])
    prior = Prior([[1.0], [-1.0]])
    beliefs = [
        BoltzmannRobot(1.5, backend=b).beliefs(values, members, chosen, prior).probs
        for b in ("numpy", "numba")
    ]
    np.testing.assert_array_equal(beliefs[0], beliefs[1])
    assert BoltzmannRobot(1.5, backend="numba") == BoltzmannRobot(1.5)


def test_an_unknown_posterior_backend_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(cs.InvalidArgumentError, match="backend"):
        BoltzmannRobot(1.0, backend="fortran")
    prior = Prior([[1.0]])
    with pytest.raises(cs.InvalidArgumentError, match="backend"):
        posterior_values_batch([[0.0]], [[True]], [0], prior, backend="fortran")
    monkeypatch.setenv("CSMISSPEC_DP_BACKEND", "fortran")
    with pytest.raises(cs.InvalidArgumentError, match="backend"):
        posterior_values_batch([[0.0]], [[True]], [0], prior)


def test_without_numba_the_compiled_backend_names_the_extra(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba now fails
    monkeypatch.delitem(sys.modules, "csmisspec_theory.core.compiled", raising=False)
    monkeypatch.delattr(csmisspec_theory.core, "compiled", raising=False)
    with pytest.raises(MissingExtraError, match=r"csmisspec-theory\[compiled\]"):
        posterior_values_batch([[0.0]], [[True]], [0], Prior([[1.0]]), backend="numba")
    monkeypatch.delenv("CSMISSPEC_DP_BACKEND", raising=False)  # the default: numpy, no numba
    assert posterior_values_batch([[0.0]], [[True]], [0], Prior([[1.0]])).probs.tolist() == [[1.0]]


@pytest.mark.parametrize("numba_imports", [pytest.param(True, marks=needs_numba), False])
def test_the_default_backend_is_numba_when_it_imports_and_the_variable_overrides_it(
    monkeypatch: pytest.MonkeyPatch, numba_imports: bool
) -> None:
    if not numba_imports:
        monkeypatch.setitem(sys.modules, "numba", None)  # import numba now fails
    monkeypatch.delenv("CSMISSPEC_DP_BACKEND", raising=False)
    assert default_backend() == ("numba" if numba_imports else "numpy")
    world = cs.Gridworld(np.zeros((2, 2)), horizon=3)
    assert GridworldPlanner(world).backend == default_backend()
    for name in ("numpy", "numba"):
        monkeypatch.setenv("CSMISSPEC_DP_BACKEND", name)
        assert default_backend() == name
    monkeypatch.setenv("CSMISSPEC_DP_BACKEND", "numpy")  # forces the reference
    assert GridworldPlanner(world).backend == "numpy"
    monkeypatch.setenv("CSMISSPEC_DP_BACKEND", "")  # empty: unset
    assert default_backend() == ("numba" if numba_imports else "numpy")


def _centre(world: cs.Gridworld, actions: list[int]) -> cs.Trajectory:
    """The episode that plays ``actions`` from the start, cut at the goal."""
    succ, goal = world.successor_table(), world.state_index(world.goal)
    s, used = world.state_index(world.start), []
    for a in actions[: world.horizon]:
        s = int(succ[s, a])
        used.append(a)
        if s == goal:
            break
    return cs.rollout(world, used)


@needs_numba
@given(
    gridworlds(max_rows=4, max_cols=4, max_horizon=5),
    st.lists(st.integers(0, 7), min_size=5, max_size=5),
    st.integers(0, 3),
    thetas,
    st.one_of(st.floats(0.0, 10.0), st.sampled_from([30.0, 300.0, 1e4])),
)
def test_compiled_tube_dps_equal_the_numpy_ones(
    world: cs.Gridworld,
    actions: list[int],
    radius: int,
    rows: list[tuple[float, float, float]],
    beta: float,
) -> None:
    """Large β makes the linear-space DP fall back to log space: both paths are checked."""
    tube, t = Tube(world, _centre(world, actions), radius), np.array(rows)
    ref, fast = _both(log_partition, tube, t, beta)
    assert np.all(np.abs(fast - ref) <= 1e-12 * np.maximum(1.0, np.abs(ref)))
    best_ref, best_fast = _both(tube_max, tube, t)
    np.testing.assert_array_equal(best_fast, best_ref)  # the max DP: the same numbers
    for row, best in zip(t, best_fast, strict=True):  # its optimum is the traceback's
        assert math.isclose(tube_optimum(tube, row).return_under(row), best, abs_tol=1e-9)


def _paper_tiny() -> tuple[cs.Gridworld, list[cs.Trajectory], np.ndarray, Prior]:
    world = cs.Gridworld(np.array([[0, 0.5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
    prior = circle_prior(36)
    return world, master_choice_set(world, prior), default_theta_star(36), prior


def test_evaluate_pairs_takes_masks_as_is_and_equals_the_index_form() -> None:
    world, master, ts, prior = _paper_tiny()
    n = len(master)
    everything, best = np.ones(n, dtype=bool), int(np.argmax([m.return_under(ts) for m in master]))
    as_masks = evaluate_pairs(world, master, [(everything, everything)], ts, prior)
    as_rows = evaluate_pairs(world, master, [(range(n), list(range(n)))], ts, prior)
    mixed = evaluate_pairs(world, master, [(everything, [best])], ts, prior)
    assert as_masks[0].regret == as_rows[0].regret
    np.testing.assert_array_equal(as_masks[0].belief_r.probs, as_rows[0].belief_r.probs)
    assert str(mixed[0].classification.code) == "A2"


def test_evaluate_pairs_raises_the_first_error_in_pair_order() -> None:
    world, master, ts, prior = _paper_tiny()
    n = len(master)
    empty, full = np.zeros(n, dtype=bool), np.ones(n, dtype=bool)
    with pytest.raises(cs.InvalidArgumentError, match=r"pairs\[0\] robot set is empty"):
        evaluate_pairs(world, master, [(empty, full), (full, "not a set")], ts, prior)
    with pytest.raises(cs.InvalidTypeError, match=r"pairs\[0\] human set"):
        evaluate_pairs(world, master, [(full, "not a set"), (empty, full)], ts, prior)
    with pytest.raises(cs.InvalidArgumentError, match=r"pairs\[1\] human set is empty"):
        evaluate_pairs(world, master, [(full, full), (full, empty), (empty, full)], ts, prior)
    with pytest.raises(cs.InvalidArgumentError, match=r"pairs\[0\] robot set: a membership"):
        evaluate_pairs(world, master, [(np.ones(n + 1, dtype=bool), full)], ts, prior)


def test_the_version_names_the_backend(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("click")
    from click.testing import CliRunner

    from csmisspec_theory.cli import main

    monkeypatch.setenv("CSMISSPEC_DP_BACKEND", "numpy")
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0
    assert result.output.splitlines() == [
        f"csmisspec, version {cs.__version__}",
        "backend: numpy (set by CSMISSPEC_DP_BACKEND)",
    ]
    monkeypatch.setenv("CSMISSPEC_DP_BACKEND", "")
    monkeypatch.setitem(sys.modules, "numba", None)
    output = CliRunner().invoke(main, ["--version"]).output
    assert output.splitlines()[1] == "backend: numpy (the reference; the compiled extra adds numba)"


@needs_numba
def test_by_default_a_small_posterior_runs_in_numpy_and_a_large_batch_in_numba() -> None:
    """A single posterior does not pay numba's start-up; a large batch is compiled."""
    code = (
        "import sys, numpy as np, csmisspec_theory as cs\n"
        "prior = cs.Prior([[1.0], [-1.0]])\n"
        "cs.posterior([[0.0], [1.0]], 1, prior)\n"
        "print('numba' in sys.modules)\n"
        "big = cs.Prior(np.linspace(-1, 1, 256)[:, None])\n"
        "cs.posterior_values_batch(np.zeros((256, 9)), np.ones((40, 9), bool), [0] * 40, big)\n"
        "print('numba' in sys.modules)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "CSMISSPEC_DP_BACKEND"}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    assert done.stdout.split() == ["False", "True"]
