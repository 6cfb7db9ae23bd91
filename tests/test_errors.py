"""Bad input raises the package's own exceptions, with messages that name what was wrong.

Every error is a :class:`csmisspec_theory.CsMisspecError` and also the builtin a Python user
expects (``ValueError``, ``TypeError``, ``KeyError``) (SPEC §2.2–2.3, STYLE "Errors").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import csmisspec_theory as cs

V = {"a": 0.0, "b": 1.0, "c": 2.0}
PRIOR = cs.Prior([[1.0], [-1.0]])
F2 = [[0.0], [1.0]]


def _classify(robot: Any = ("a", "b"), human: Any = ("b", "c"), reward: Any = V, **kw: Any):
    return lambda: cs.classify(robot, human, reward, **kw)


def _posterior(features: Any = F2, chosen: Any = 0, prior: Any = PRIOR, beta: Any = 1.0):
    return lambda: cs.posterior(features, chosen, prior, beta)


def _batch(
    features: Any = F2,
    members: Any = ((True, True),),
    chosen: Any = (0,),
    prior: Any = PRIOR,
    beta: Any = 1.0,
):
    return lambda: cs.posterior_batch(features, np.asarray(members), chosen, prior, beta)


def _sym(pairs: Any, weights: Any = None):
    return lambda: cs.SymmetricDistribution(pairs, weights)


X, Y = ("a",), ("a", "b")
SYM_OK = [(X, Y), (Y, X)]

IAE, ITE, MRE = cs.InvalidArgumentError, cs.InvalidTypeError, cs.MissingRewardError

CASES: list[tuple[str, Callable[[], object], type[Exception], type[Exception], str]] = [
    # ---- classify: choice sets (SPEC §2.2) -------------------------------------------------
    ("robot duplicate", _classify(robot=["a", "a"]), IAE, ValueError, r"robot.*'a'.*more than"),
    ("human duplicate", _classify(human=["b", "c", "b"]), IAE, ValueError, r"human.*'b'.*more"),
    ("robot empty", _classify(robot=[]), IAE, ValueError, r"robot is empty"),
    ("human empty", _classify(human=()), IAE, ValueError, r"human is empty"),
    ("robot unhashable", _classify(robot=[["a"]]), ITE, TypeError, r"robot.*unhashable"),
    ("human unhashable", _classify(human=["b", {"c": 1}]), ITE, TypeError, r"human.*unhashable"),
    ("robot not iterable", _classify(robot=3), ITE, TypeError, r"robot.*iterable"),
    ("robot is a string", _classify(robot="ab"), ITE, TypeError, r"robot.*string"),
    ("human is a set", _classify(human={"b", "c"}), ITE, TypeError, r"human.*ordered"),
    # ---- classify: rewards -----------------------------------------------------------------
    ("nan reward", _classify(reward={**V, "c": math.nan}), IAE, ValueError, r"'c'.*finite"),
    ("inf reward", _classify(reward={**V, "a": math.inf}), IAE, ValueError, r"'a'.*finite"),
    ("-inf reward", _classify(reward={**V, "b": -math.inf}), IAE, ValueError, r"'b'.*finite"),
    ("np.nan reward", _classify(reward=lambda x: np.float64("nan")), IAE, ValueError, "finite"),
    ("missing reward", _classify(reward={"a": 0.0, "b": 1.0}), MRE, KeyError, r"'c'"),
    ("string reward", _classify(reward={**V, "b": "1"}), ITE, TypeError, r"'b'.*real"),
    ("complex reward", _classify(reward={**V, "a": 1j}), ITE, TypeError, r"'a'.*real"),
    ("None reward", _classify(reward=lambda x: None), ITE, TypeError, r"real number.*None"),
    ("reward not callable", _classify(reward=3.0), ITE, TypeError, r"reward.*mapping"),
    # ---- classify: human_choice and tol ----------------------------------------------------
    ("choice not in C_H", _classify(human_choice="a"), IAE, ValueError, r"'a'.*human"),
    ("choice unhashable", _classify(human_choice=["b"]), ITE, TypeError, r"human_choice.*hash"),
    ("negative tol", _classify(tol=-1e-9), IAE, ValueError, r"tol.*non-negative"),
    ("nan tol", _classify(tol=math.nan), IAE, ValueError, r"tol.*non-negative.*nan"),
    ("string tol", _classify(tol="0.1x"), ITE, TypeError, r"tol.*real"),
    # ---- posterior (SPEC §2.3) -------------------------------------------------------------
    ("negative beta", _posterior(beta=-0.5), IAE, ValueError, r"beta.*-0.5"),
    ("nan beta", _posterior(beta=math.nan), IAE, ValueError, r"beta.*nan"),
    ("-inf beta", _posterior(beta=-math.inf), IAE, ValueError, r"beta"),
    ("string beta", _posterior(beta="fast"), ITE, TypeError, r"beta.*real"),
    ("chosen too big", _posterior(chosen=2), IAE, ValueError, r"chosen.*0\.\.1.*2"),
    ("chosen negative", _posterior(chosen=-1), IAE, ValueError, r"chosen.*-1"),
    ("chosen float", _posterior(chosen=1.0), ITE, TypeError, r"chosen.*integer"),
    ("chosen bool", _posterior(chosen=True), ITE, TypeError, r"chosen.*integer"),
    ("features 1-D", _posterior(features=[0.0, 1.0]), IAE, ValueError, r"features.*2-dim"),
    ("features empty", _posterior(features=np.zeros((0, 1))), IAE, ValueError, r"empty"),
    ("features d mismatch", _posterior(features=[[0.0, 1.0]]), IAE, ValueError, r"column"),
    ("nan features", _posterior(features=[[0.0], [math.nan]]), IAE, ValueError, r"features.*fin"),
    ("inf features", _posterior(features=[[math.inf], [0]]), IAE, ValueError, r"features.*fin"),
    ("text features", _posterior(features=[["x"], ["y"]]), ITE, TypeError, r"features.*real"),
    ("prior not Prior", _posterior(prior=[[1.0]]), ITE, TypeError, r"prior.*Prior"),
    (
        "impossible at beta inf",
        _posterior(chosen=0, prior=cs.Prior([[1.0]]), beta=math.inf),
        cs.ImpossibleObservationError,
        ValueError,
        r"impossible",
    ),
    (
        "beta*reward overflow",
        _posterior(features=[[1e300], [0.0]], prior=cs.Prior([[1.0]]), beta=1e10),
        IAE,
        ValueError,
        r"overflow",
    ),
    # ---- posterior_batch -------------------------------------------------------------------
    ("members shape", _batch(members=[[True, True, True]]), IAE, ValueError, r"members.*shape"),
    ("members not bool", _batch(members=[[1, 1]]), ITE, TypeError, r"members.*boolean"),
    (
        "members empty set",
        _batch(members=[[False, False]]),
        IAE,
        ValueError,
        r"members\[0\].*empty",
    ),
    ("batch chosen shape", _batch(chosen=[0, 1]), IAE, ValueError, r"chosen.*shape"),
    ("batch chosen range", _batch(chosen=[5]), IAE, ValueError, r"chosen\[0\].*5.*0\.\.1"),
    ("batch chosen float", _batch(chosen=[0.5]), ITE, TypeError, r"chosen.*integer"),
    (
        "batch chosen outside set",
        _batch(members=[[True, False]], chosen=[1]),
        IAE,
        ValueError,
        r"chosen\[0\].*not a member",
    ),
    ("batch negative beta", _batch(beta=-1), IAE, ValueError, r"beta"),
    # ---- Prior (SPEC §2.3–2.4) -------------------------------------------------------------
    ("thetas nan", lambda: cs.Prior([[math.nan]]), IAE, ValueError, r"thetas.*finite"),
    ("thetas inf", lambda: cs.Prior([[1.0], [-math.inf]]), IAE, ValueError, r"thetas.*finite"),
    ("thetas 1-D", lambda: cs.Prior([1.0, 2.0]), IAE, ValueError, r"thetas.*2-dim"),
    ("thetas empty", lambda: cs.Prior(np.zeros((0, 2))), IAE, ValueError, r"thetas.*\(K, d\)"),
    ("weights negative", lambda: cs.Prior([[1.0], [2.0]], [1.0, -0.1]), IAE, ValueError, "non-neg"),
    ("weights zero sum", lambda: cs.Prior([[1.0], [2.0]], [0.0, 0.0]), IAE, ValueError, "positive"),
    ("weights nan", lambda: cs.Prior([[1.0], [2.0]], [1.0, math.nan]), IAE, ValueError, "weights"),
    ("weights inf", lambda: cs.Prior([[1.0], [2.0]], [math.inf, 1.0]), IAE, ValueError, "weights"),
    ("weights shape", lambda: cs.Prior([[1.0], [2.0]], [1.0]), IAE, ValueError, r"weights.*\(2,\)"),
    ("circle k = 0", lambda: cs.circle_prior(0), IAE, ValueError, r"k.*at least 1"),
    ("circle k float", lambda: cs.circle_prior(7.5), ITE, TypeError, r"k.*integer"),
    ("circle w_goal nan", lambda: cs.circle_prior(8, math.nan), IAE, ValueError, r"w_goal"),
    ("theta* k = 0", lambda: cs.default_theta_star(0), IAE, ValueError, r"k"),
    # ---- measures --------------------------------------------------------------------------
    ("planner empty", lambda: cs.choice_planner(np.zeros((0, 2))), IAE, ValueError, r"options"),
    ("planner nan", lambda: cs.choice_planner([[math.nan]]), IAE, ValueError, r"options.*finite"),
    ("planner 1-D", lambda: cs.choice_planner([1.0, 2.0]), IAE, ValueError, r"options"),
    # ---- SymmetricDistribution (SPEC §2.6) -------------------------------------------------
    ("sym not symmetric", _sym(SYM_OK, [1.0, 3.0]), IAE, ValueError, r"symmetric"),
    ("sym missing swap", _sym([(X, Y)]), IAE, ValueError, r"symmetric"),
    ("sym empty", _sym([]), IAE, ValueError, r"empty"),
    ("sym repeated pair", _sym([*SYM_OK, (Y, X)]), IAE, ValueError, r"repeats"),
    ("sym negative weight", _sym(SYM_OK, [-1.0, -1.0]), IAE, ValueError, r"non-negative"),
    ("sym nan weight", _sym(SYM_OK, [math.nan, math.nan]), IAE, ValueError, r"finite"),
    ("sym zero total", _sym(SYM_OK, [0.0, 0.0]), IAE, ValueError, r"positive sum"),
    ("sym weights length", _sym(SYM_OK, [1.0]), IAE, ValueError, r"one entry per pair"),
    ("sym not a pair", _sym([(X, Y, X)]), ITE, TypeError, r"pair 0"),
    ("sym empty set", _sym([((), Y), (Y, ())]), IAE, ValueError, r"pair 0, C_x.*empty"),
    ("sym duplicate in set", _sym([(("a", "a"), Y)]), IAE, ValueError, r"pair 0.*more than once"),
    (
        "closure weights length",
        lambda: cs.SymmetricDistribution.closure([(X, Y)], [1.0, 2.0]),
        IAE,
        ValueError,
        r"one entry per pair",
    ),
    (
        "sample bad rng",
        lambda: cs.SymmetricDistribution(SYM_OK).sample(np.random.RandomState(0), 3),
        ITE,
        TypeError,
        r"rng.*Generator",
    ),
    (
        "sample negative size",
        lambda: cs.SymmetricDistribution(SYM_OK).sample(np.random.default_rng(0), -1),
        IAE,
        ValueError,
        r"size.*-1",
    ),
    ("symmetrized not callable", lambda: cs.symmetrized(3), ITE, TypeError, r"sampler.*callable"),
]


@pytest.mark.parametrize(
    ("call", "error", "builtin", "match"),
    [pytest.param(*case[1:], id=case[0]) for case in CASES],
)
def test_bad_input_raises_a_package_error(
    call: Callable[[], object], error: type[Exception], builtin: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match) as info:
        call()
    assert isinstance(info.value, cs.CsMisspecError)
    assert isinstance(info.value, builtin)


def test_every_error_class_derives_from_the_root_and_a_builtin() -> None:
    expected = {
        cs.InvalidArgumentError: ValueError,
        cs.InvalidTypeError: TypeError,
        cs.MissingRewardError: KeyError,
        cs.ImpossibleObservationError: ValueError,
        cs.UndefinedMeasureError: ValueError,
        cs.ImpossibleRequestError: ValueError,
    }
    for cls, builtin in expected.items():
        assert issubclass(cls, cs.CsMisspecError)
        assert issubclass(cls, builtin)


def test_missing_reward_message_is_not_quoted_twice() -> None:
    """``KeyError`` quotes its argument; the package's message reads as written."""
    with pytest.raises(cs.MissingRewardError) as info:
        cs.classify(["a"], ["a", "z"], {"a": 1.0})
    assert str(info.value) == "reward has no value for the choice 'z'"


def test_errors_are_raised_before_any_work_for_beta_zero() -> None:
    """β = 0 returns the prior, but bad input is still rejected, never silently accepted."""
    with pytest.raises(cs.InvalidArgumentError, match="chosen"):
        cs.posterior(F2, 7, PRIOR, 0.0)
    with pytest.raises(cs.InvalidArgumentError, match="finite"):
        cs.posterior([[math.nan], [0.0]], 0, PRIOR, 0.0)


def test_zero_tol_and_zero_beta_are_allowed() -> None:
    assert cs.classify(["a"], ["a"], V, tol=0).code is cs.MisspecificationClass.EXACT
    assert cs.posterior(F2, 1, PRIOR, 0).probs.tolist() == [0.5, 0.5]


@pytest.mark.parametrize("beta", ["2", True, None, [1.0]])
def test_beta_must_be_a_real_number_not_a_string_or_bool(beta: object) -> None:
    prior = cs.Prior([[1.0], [-1.0]])
    with pytest.raises(cs.InvalidTypeError, match="beta"):
        cs.posterior([[0.0], [1.0]], 0, prior, beta)  # type: ignore[arg-type]


@pytest.mark.parametrize("tol", ["0.1", False])
def test_tol_must_be_a_real_number_not_a_string_or_bool(tol: object) -> None:
    with pytest.raises(cs.InvalidTypeError, match="tol"):
        cs.classify(["a"], ["a", "b"], {"a": 1.0, "b": 0.0}, tol=tol)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("probs", "thetas", "match"),
    [
        ([0.5, 0.6], [[1.0], [2.0]], "sum to one"),
        ([1.5, -0.5], [[1.0], [2.0]], "non-negative"),
        ([0.5, 0.5], [[1.0], [2.0], [3.0]], "rows"),
        ([float("nan"), 1.0], [[1.0], [2.0]], "finite"),
    ],
)
def test_belief_is_validated_on_construction(probs, thetas, match) -> None:
    with pytest.raises(cs.InvalidArgumentError, match=match):
        cs.Belief(probs, thetas)


@pytest.mark.parametrize("w_goal", ["x", None, True])
def test_circle_prior_w_goal_must_be_real(w_goal: object) -> None:
    with pytest.raises(cs.InvalidTypeError, match="w_goal"):
        cs.circle_prior(4, w_goal)  # type: ignore[arg-type]


def test_sample_tuples_argument_types() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(cs.InvalidTypeError, match="tol"):
        cs.sample_tuples([1.0, 2.0, 3.0], "A1", 1, rng, tol="x")  # type: ignore[arg-type]
    with pytest.raises(cs.InvalidTypeError, match="max_union"):
        cs.sample_tuples([1.0, 2.0, 3.0], "A1", 1, rng, max_union=2.7)  # type: ignore[arg-type]


def test_symmetrized_sampler_must_return_a_pair() -> None:
    with pytest.raises(cs.InvalidTypeError, match="pair"):
        cs.symmetrized(lambda rng: 1)(np.random.default_rng(0))  # type: ignore[arg-type,return-value]


def test_dp_too_large_for_memory_is_a_clear_error() -> None:
    # (horizon + 1) × cells × 8 bytes = 100,001 × 10,000 × 8 ≈ 7.5 GiB, over the 4 GiB limit.
    world = cs.Gridworld(np.zeros((100, 100)), horizon=100_000)
    with pytest.raises(cs.InvalidArgumentError, match="GiB"):
        cs.optimal_trajectory(world, [0.0, 0.0, -1.0])
