"""The package's own fuzz suite over the public API (issue 16).

The invariant, for every public function or class exercised here: a call either raises one of
the package's errors (:class:`csmisspec_theory.errors.CsMisspecError`, never a raw builtin,
numpy or decoding exception), or it is accepted and every number in its result is finite.

Each target starts from a valid call (which must be accepted, with finite results) and the
fuzzer replaces one argument by junk: wrong types, NaN, ``±inf``, huge and tiny numbers,
integers too large for a float, strings, complex numbers, ``None``, empty, duplicated, ragged
and mis-shaped arrays, sets and mappings, the legacy ``RandomState``, numpy scalars where ints
are expected, 2-D arrays where a key is expected and flags given as arrays or strings. The
issues' samples are pinned as examples; bad files (binary, Latin-1, directories, a link to
``/dev/zero``, a byte-order mark) are in ``tests/test_fuzz_files.py``. The default
hypothesis profile keeps the suite fast; ``--hypothesis-profile=thorough`` soaks it (2,000
mutations a target).
"""

from __future__ import annotations

import atexit
import dataclasses
import functools
import math
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory import validation
from csmisspec_theory.errors import CsMisspecError

# --- junk ---------------------------------------------------------------------------------

_SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.sampled_from([0, 1, -1, 2, 3, 7, 10**20, 2**63, 10**400, -(10**400)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 1e-300, 1e101]),
    st.complex_numbers(max_magnitude=10.0),
    st.text(max_size=4),
    st.binary(max_size=4),
    st.sampled_from(["", "1.5", "SE", "a", "nan", "inf"]),
)


def _arrays() -> st.SearchStrategy[Any]:
    shapes = st.sampled_from([(0,), (1,), (3,), (0, 3), (2, 3), (3, 2), (1, 1), (2, 2, 2), ()])
    dtypes = st.sampled_from([np.float64, np.int64, np.bool_, np.complex128, np.str_, object])
    fill = st.sampled_from([0.0, 1.0, -1.0, math.nan, math.inf, 1e308, 1e101])

    @st.composite
    def build(draw: st.DrawFn) -> Any:
        shape, dtype, value = draw(shapes), draw(dtypes), draw(fill)
        if dtype is np.str_:
            return np.full(shape, "x")
        if dtype is object:
            return np.full(shape, None, dtype=object)
        with np.errstate(invalid="ignore", over="ignore"):
            return np.full(shape, value).astype(dtype) if dtype is not np.bool_ else np.ones(shape)
        # (unreachable)

    return build()


JUNK: st.SearchStrategy[Any] = st.one_of(
    _SCALARS,
    _arrays(),
    st.lists(_SCALARS, max_size=3),
    st.lists(st.lists(_SCALARS, max_size=3), max_size=3),
    st.sampled_from(
        [
            [],
            (),
            {},
            set(),
            {1, 2},
            {"a": 1},
            [[1.0, 2.0], [3.0]],  # ragged
            [[1.0, 2.0, 3.0]] * 2,  # duplicated rows
            ["a", "a"],  # duplicated choices
            [["a"]],
            [[]],
            object(),
            np.random.RandomState(0),
            np.float64(math.nan),
            np.int64(-5),
            Path("/nonexistent/x.csv"),
            lambda *a: None,
        ]
    ),
    # Kinds that found issue 25's last raw exceptions: numpy scalars where ints (or a
    # sequence) are expected, 2-D arrays where a key is expected, flags as arrays or strings.
    st.sampled_from(
        [
            np.int64(-1),
            np.int64(0),
            np.int64(2**62),
            np.uint64(2**63),
            np.int32(3),
            np.float32(1.5),
            np.float64(2.0),
            np.bool_(True),
            np.zeros((2, 2)),
            np.zeros((2, 2), dtype=np.int64),
            np.array([]),
            np.array([True]),
            np.array("A1"),
            "no",
            "yes",
            "False",
            2**64,
        ]
    ),
)


# --- results must be finite ---------------------------------------------------------------


def assert_finite(result: Any, where: str, depth: int = 0, *, log_space: bool = False) -> None:
    """Every number in ``result`` is finite (recursing through containers and records).

    ``log_space``: the result holds log-probabilities, where ``-inf`` (an impossible event) and
    ``+inf`` (a log Bayes factor against an impossible hypothesis) are documented values; only
    NaN is refused.
    """
    if depth > 4 or result is None or isinstance(result, str | bytes | bool):
        return
    if isinstance(result, int | np.integer):
        return  # integers are finite (a Python int may be too large for a float)
    if isinstance(result, float | np.floating):
        ok = not math.isnan(float(result)) if log_space else math.isfinite(float(result))
        assert ok, f"{where}: non-finite result {result!r}"
        return
    if isinstance(result, np.ndarray):
        if result.dtype.kind in "iuf":
            ok = bool(not np.any(np.isnan(result)) if log_space else np.all(np.isfinite(result)))
            assert ok, f"{where}: non-finite entries in the result"
        return
    deeper = functools.partial(assert_finite, where=where, depth=depth + 1, log_space=log_space)
    if isinstance(result, list | tuple):
        for item in result[:50]:
            deeper(item)
        return
    if isinstance(result, dict):
        for item in list(result.values())[:50]:
            deeper(item)
        return
    if isinstance(result, cs.Prior):
        deeper(np.asarray(result.weights))
        deeper(np.asarray(result.thetas))
        return
    if isinstance(result, cs.Belief | cs.BeliefBatch):
        deeper(np.asarray(result.probs))
        deeper(np.asarray(result.thetas))
        return
    if isinstance(result, cs.Trajectory):
        deeper(np.asarray(result.features))
        return
    if dataclasses.is_dataclass(result) and not isinstance(result, type):
        for f in dataclasses.fields(result):
            if f.name in INFINITE_OK:
                continue  # a documented +inf echoed from the input, not an overflow
            deeper(getattr(result, f.name))


INFINITE_OK = {"beta", "betas", "tol"}
"""Record fields that echo an input where ``+inf`` is a documented value: ``β = ∞`` (the
optimal human) and ``tol = ∞`` (every value ties; ``validation.check_tol``)."""


def outcome(
    fn: Callable[..., Any], *args: Any, check: bool | str = True, **kwargs: Any
) -> BaseException | None:
    """Call ``fn``; return the package error it raised, or ``None`` after checking finiteness.

    Any exception that is not a :class:`CsMisspecError` fails the test (re-raised with the
    call named). ``check=False`` skips the finiteness check, for functions that return the
    caller's own choices untouched (a NaN is a valid hashable choice); ``check="log"`` allows
    the infinities of log-probabilities (see :func:`assert_finite`).
    """
    where = f"{getattr(fn, '__qualname__', fn)}(args={args!r:.200}, kwargs={kwargs!r:.200})"
    try:
        result = fn(*args, **kwargs)
    except CsMisspecError as exc:
        error = exc
    except Exception as exc:
        raise AssertionError(f"{where} raised a raw {type(exc).__name__}: {exc}") from exc
    else:
        if check:
            assert_finite(result, where, log_space=check == "log")
        return None
    assert str(error), f"{where}: the package error has no message"
    return error


# --- the valid baselines ------------------------------------------------------------------


@functools.cache
def ctx() -> dict[str, Any]:
    world = cs.Gridworld(np.array([[0.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]), horizon=5)
    prior = cs.circle_prior(8)
    master = cs.master_choice_set(world, prior)
    features = np.stack([t.features for t in master])
    belief = cs.posterior(features, 0, prior)
    n = len(master)
    robot = np.zeros((1, n), dtype=bool)
    robot[0, :] = True
    human = robot.copy()
    sd = cs.SymmetricDistribution([(("a",), ("a", "b")), (("a", "b"), ("a",))])
    scratch = Path(tempfile.mkdtemp(prefix="csmisspec-fuzz-"))
    atexit.register(shutil.rmtree, scratch, ignore_errors=True)
    return {
        "lava_path": scratch / "lava.csv",
        "problem": cs.demonstration_problem(world, master, prior, cs.default_theta_star(8)),
        "world": world,
        "prior": prior,
        "master": master,
        "features": features,
        "belief": belief,
        "robot": robot,
        "human": human,
        "theta_star": cs.default_theta_star(8),
        "sd": sd,
        "values": cs.linear_rewards(prior.thetas, features),
    }


def _sampler(rng: np.random.Generator) -> tuple[tuple[str], tuple[str, str]]:
    return ("a",), ("a", "b")


Target = tuple[Callable[..., Any], Callable[[dict[str, Any]], tuple[list[Any], dict[str, Any]]]]


@dataclasses.dataclass(frozen=True)
class R:
    """A baseline value, resolved when a call is built: ``make()``, or else ``ctx()[key]``."""

    key: str
    make: Callable[[], Any] | None = None


def target(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Target:
    """A target: ``fn`` and its valid call (``R`` references resolved from the context)."""

    def build(c: dict[str, Any]) -> tuple[list[Any], dict[str, Any]]:
        def get(v: Any) -> Any:
            if not isinstance(v, R):
                return v
            return v.make() if v.make is not None else c[v.key]

        return [get(a) for a in args], {k: get(v) for k, v in kwargs.items()}

    return fn, build


TARGETS: dict[str, Target] = {
    "relation": (cs.relation, lambda c: ([["a"], ["a", "b"]], {})),
    "classify": (cs.classify, lambda c: ([["a", "b"], ["a"], {"a": 1.0, "b": 2.0}], {"tol": 0.0})),
    "as_choice_set": (cs.as_choice_set, lambda c: ([["a", "b"]], {})),
    "optimal_choice": (
        cs.optimal_choice,
        lambda c: ([["a", "b"], {"a": 1.0, "b": 2.0}], {"prefer": ["a"], "tol": 0.0}),
    ),
    "tie_classes": (cs.tie_classes, lambda c: ([[1.0, 2.0, 2.0]], {"tol": 0.0})),
    "swap": (cs.swap, lambda c: ([((0,), (0, 1))], {})),
    "entropy_change": (cs.entropy_change, lambda c: ([c["belief"], c["belief"]], {})),
    "regret": (
        cs.regret,
        lambda c: (
            [c["belief"], c["belief"], c["theta_star"], cs.choice_planner(c["features"])],
            {},
        ),
    ),
    "true_return": (cs.true_return, lambda c: ([[1.0, -2.0], [3.0, 1.0]], {})),
    "linear_rewards": (cs.linear_rewards, lambda c: ([[[1.0, 2.0]], [[1.0, 1.0]]], {})),
    "Prior": (cs.Prior, lambda c: ([[[1.0, 0.0], [0.0, 1.0]], [1.0, 2.0]], {})),
    "posterior": (cs.posterior, lambda c: ([c["features"], 0, c["prior"], 1.0], {})),
    "posterior_values": (cs.posterior_values, lambda c: ([c["values"], 0, c["prior"], 1.0], {})),
    "SymmetricDistribution": (
        cs.SymmetricDistribution,
        lambda c: ([[(("a",), ("a", "b")), (("a", "b"), ("a",))], [1.0, 1.0]], {}),
    ),
    "SymmetricDistribution.sample": (
        lambda rng, size: ctx()["sd"].sample(rng, size),
        lambda c: ([np.random.default_rng(0), 3], {}),
    ),
    "symmetrized": (
        lambda f, rng: cs.symmetrized(f)(rng),
        lambda c: ([_sampler, np.random.default_rng(0)], {}),
    ),
    "choice_planner": (cs.choice_planner, lambda c: ([[[0.0], [1.0]]], {})),
    "circle_prior": (cs.circle_prior, lambda c: ([8, 2.0], {})),
    "default_theta_star": (cs.default_theta_star, lambda c: ([8, 2.0], {})),
    "Gridworld": (
        cs.Gridworld,
        lambda c: ([np.zeros((2, 3))], {"horizon": 4, "start": (0, 0), "goal": (1, 2)}),
    ),
    "generate_lava": (
        cs.generate_lava,
        lambda c: (
            [(3, 4)],
            {
                "rng": np.random.default_rng(0),
                "n_blobs": 2,
                "radius": (1.0, 2.0),
                "peak": (0.5, 1.0),
                "floor": 0.1,
                "clear": [(0, 0)],
            },
        ),
    ),
    "rollout": (cs.rollout, lambda c: ([c["world"], ["SE", "SE"]], {})),
    "optimal_trajectory": (cs.optimal_trajectory, lambda c: ([c["world"], [0.0, 2.0, -1.0]], {})),
    "optimal_trajectories": (
        cs.optimal_trajectories,
        lambda c: ([c["world"], [[0.0, 2.0, -1.0]]], {"chunk_size": None}),
    ),
    "optimal_values": (cs.optimal_values, lambda c: ([c["world"], [[0.0, 2.0, -1.0]]], {})),
    "master_choice_set": (cs.master_choice_set, lambda c: ([c["world"], c["prior"]], {})),
    "classify_masks": (
        cs.classify_masks,
        lambda c: ([c["values"][0], c["robot"], c["human"]], {"tol": 0.0}),
    ),
    "enumerate_pairs": (cs.enumerate_pairs, lambda c: ([3], {})),
    "sample_tuples": (
        cs.sample_tuples,
        lambda c: ([[0.0, 1.0, 2.0, 3.0], "A1", 1, np.random.default_rng(0)], {}),
    ),
    "seeded_gridworld": (cs.seeded_gridworld, lambda c: ([0, (3, 3)], {"horizon": 5})),
    "sample_class_tuples": (
        cs.sample_class_tuples,
        lambda c: (
            [[0.0, 1.0, 2.0, 3.0], np.random.default_rng(0)],
            {"per_class": 1, "classes": ("A1", "A2"), "a2": "mirror", "a3": "independent"},
        ),
    ),
    "SymmetricDistribution.closure": (
        cs.SymmetricDistribution.closure,
        lambda c: ([[(("a",), ("a", "b"))], [2.0]], {}),
    ),
    "posterior_sequence": (
        cs.posterior_sequence,
        lambda c: ([[cs.Observation.linear(c["features"], 0, c["prior"])], c["prior"], 1.0], {}),
    ),
    "posterior_prefixes": (
        cs.posterior_prefixes,
        lambda c: ([[cs.Observation.linear(c["features"], 0, c["prior"])], c["prior"], 1.0], {}),
    ),
    "evaluate_pair": (
        cs.evaluate_pair,
        lambda c: ([c["world"], c["master"], c["master"], c["theta_star"], c["prior"], 1.0], {}),
    ),
    "evaluate_pairs": (
        cs.evaluate_pairs,
        lambda c: (
            [c["world"], c["master"], [([0, 1], [0, 1])], c["theta_star"], c["prior"], 1.0],
            {"chunk_size": None},
        ),
    ),
    "save_lava": (cs.save_lava, lambda c: ([c["lava_path"], [[0.0, 0.5]]], {})),
    "ChoiceProblem": (
        cs.ChoiceProblem,
        lambda c: (
            [c["values"], c["features"] @ c["theta_star"], c["prior"], c["theta_star"]],
            {"planner": cs.choice_planner(c["features"]), "elements": c["master"]},
        ),
    ),
    "evaluate": (
        cs.evaluate,
        lambda c: (
            [c["problem"], c["robot"], c["human"]],
            {
                "human_model": cs.OptimalHuman(),
                "robot_model": cs.BoltzmannRobot(),
                "tol": 1e-9,
                "keep_probs": False,
            },
        ),
    ),
    "ReproductionConfig": (
        lambda **kw: cs.ReproductionConfig(**kw),
        lambda c: ([], {"seed": 0, "k": 8, "beta": 1.0, "samples": 10}),
    ),
}


PASS_THROUGH = {"as_choice_set", "swap", "optimal_choice", "relation"}
"""Targets that return the caller's choices (any hashable, NaN included) untouched."""


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_the_valid_baseline_is_accepted_with_finite_results(name: str) -> None:
    """Every target's baseline call is valid: it must not be refused."""
    fn, build = TARGETS[name]
    args, kwargs = build(ctx())
    assert outcome(fn, *args, **kwargs) is None


@pytest.mark.parametrize("name", sorted(TARGETS))
@given(data=st.data())
def test_one_junk_argument_gives_a_package_error_or_finite_results(
    name: str, data: st.DataObject
) -> None:
    """Replace one argument of a valid call by junk: a package error, or finite results."""
    fn, build = TARGETS[name]
    args, kwargs = build(ctx())
    replace_one_by_junk(data, args, kwargs)
    outcome(fn, *args, check=name not in PASS_THROUGH, **kwargs)


def replace_one_by_junk(
    data: st.DataObject, args: list[Any], kwargs: dict[str, Any]
) -> tuple[str, Any]:
    """Replace one drawn argument of a call by drawn junk, in place: ``(which, junk)``."""
    slots = [("arg", i) for i in range(len(args))] + [("kw", k) for k in kwargs]
    kind, key = data.draw(st.sampled_from(slots), label="argument")
    junk = data.draw(JUNK, label="junk")
    if kind == "arg":
        args[int(key)] = junk
    else:
        kwargs[str(key)] = junk
    return f"{kind} {key}", junk


# --- the issue's samples: each must be a package error ------------------------------------


def _samples() -> dict[str, Callable[[], Any]]:
    c = ctx()
    rng = np.random.default_rng(0)
    return {
        "relation(1, 2)": lambda: cs.relation(1, 2),
        "swap({})": lambda: cs.swap({}),  # type: ignore[arg-type]
        "swap(())": lambda: cs.swap(()),  # type: ignore[arg-type]
        "entropy_change(None, None)": lambda: cs.entropy_change(None, None),  # type: ignore[arg-type]
        "regret(non-beliefs)": lambda: cs.regret(None, None, [1.0], lambda t: t),  # type: ignore[arg-type]
        "linear_rewards strings": lambda: cs.linear_rewards([["a"]], [[1.0]]),
        "linear_rewards nan": lambda: cs.linear_rewards([[math.nan]], [[1.0]]),
        "Prior 10**400": lambda: cs.Prior([[10**400]]),
        "Prior strings": lambda: cs.Prior([["1.5", "2"]]),
        "classify 10**400": lambda: cs.classify(["a"], ["a"], {"a": 10**400}),
        "SymmetricDistribution(None)": lambda: cs.SymmetricDistribution(None),  # type: ignore[arg-type]
        "rollout None": lambda: cs.rollout(c["world"], None),  # type: ignore[arg-type]
        "rollout 'SE'": lambda: cs.rollout(c["world"], "SE"),
        "ReproductionConfig beta '1'": lambda: cs.ReproductionConfig(beta="1"),  # type: ignore[arg-type]
        "generate_lava floor None": lambda: cs.generate_lava((3, 3), rng=rng, floor=None),  # type: ignore[arg-type]
        "symmetrized RandomState": lambda: cs.symmetrized(_sampler)(np.random.RandomState(0)),  # type: ignore[arg-type]
        "load_lava(None)": lambda: cs.load_lava(None),  # type: ignore[arg-type]
        "optimal_values 1e307": lambda: cs.optimal_values(c["world"], [[0, 0, 1e307]]),
        "posterior complex": lambda: cs.posterior([[1 + 1j], [2.0]], 0, cs.Prior([[1.0]])),
        "circle_prior(2**31)": lambda: cs.circle_prior(2**31),
        "sample 10**10": lambda: c["sd"].sample(rng, 10**10),
        "Gridworld 1000 x 1000": lambda: cs.Gridworld(np.zeros((1000, 1000))),
        # issue 25
        "closure weights 5": lambda: cs.SymmetricDistribution.closure([(("a",), ("a",))], 5),  # type: ignore[arg-type]
        "closure weights 'x'": lambda: cs.SymmetricDistribution.closure([(("a",), ("a",))], "x"),  # type: ignore[arg-type]
        "closure weights 10**400": lambda: cs.SymmetricDistribution.closure(
            [(("a",), ("a",))], [10**400]
        ),
        "optimal_choice prefer 2-D": lambda: cs.optimal_choice(
            ["a"], {"a": 1.0}, prefer=np.zeros((2, 2))
        ),
        "save_lava missing folder": lambda: cs.save_lava("/no/such/dir/x.csv", [[0.0]]),
        "posterior_sequence int64": lambda: cs.posterior_sequence(np.int64(-1), c["prior"]),  # type: ignore[arg-type]
        "evaluate_pair float robot": lambda: cs.evaluate_pair(
            c["world"],
            1.5,
            c["master"],
            c["theta_star"],
            c["prior"],  # type: ignore[arg-type]
        ),
        "evaluate_pairs float master": lambda: cs.evaluate_pairs(
            c["world"],
            1.5,
            [([0], [0])],
            c["theta_star"],
            c["prior"],  # type: ignore[arg-type]
        ),
        "sample_class_tuples classes=True": lambda: cs.sample_class_tuples(
            [0.0, 1.0, 2.0],
            rng,
            classes=True,  # type: ignore[arg-type]
        ),
        "ChoiceProblem elements=5": lambda: cs.ChoiceProblem(
            c["values"],
            c["features"] @ c["theta_star"],
            c["prior"],
            c["theta_star"],
            cs.choice_planner(c["features"]),
            elements=5,  # type: ignore[arg-type]
        ),
        "evaluate keep_probs=[]": lambda: _evaluate(keep_probs=np.array([])),
        "evaluate keep_probs='no'": lambda: _evaluate(keep_probs="no"),
        "sample_class_tuples per_class=10**200": lambda: cs.sample_class_tuples(
            [0.0, 1.0, 2.0], rng, per_class=10**200
        ),
        "GivenChoices(2**63)": lambda: cs.GivenChoices(2**63).choose(
            np.zeros(2), np.ones((1, 2), bool), np.ones((1, 2), bool)
        ),
    }


def _evaluate(**kwargs: Any) -> Any:
    c = ctx()
    return cs.evaluate(
        c["problem"], c["robot"], c["human"], human_model=cs.OptimalHuman(),
        robot_model=cs.BoltzmannRobot(), **kwargs,
    )  # fmt: skip


@pytest.mark.parametrize("sample", sorted(_samples()))
def test_the_issues_samples_are_package_errors(sample: str) -> None:
    """Each bad input of the issue's list is refused with the package's own error."""
    exc = outcome(_samples()[sample])
    assert isinstance(exc, CsMisspecError), f"{sample} was accepted"


# --- the validators themselves ------------------------------------------------------------


@given(junk=JUNK)
def test_float_array_gives_a_finite_real_array_or_a_package_error(junk: Any) -> None:
    """``float_array`` never parses strings or drops imaginary parts; accepted means finite."""
    try:
        arr = validation.float_array(junk, "x", np.ndim(junk) if _has_rank(junk) else 1)
    except CsMisspecError:
        return
    assert arr.dtype == np.float64
    assert np.all(np.isfinite(arr))
    raw = np.asarray(junk)
    assert raw.dtype.kind in "biufO"  # no string and no complex array got through


def _has_rank(value: Any) -> bool:
    try:
        np.ndim(value)
    except (TypeError, ValueError):
        return False
    return True


@given(junk=JUNK)
def test_as_sequence_refuses_strings_sets_and_mappings(junk: Any) -> None:
    try:
        items = validation.as_sequence(junk, "x")
    except CsMisspecError:
        return
    assert isinstance(items, tuple)
    assert not isinstance(junk, str | bytes | set | frozenset | dict)


def test_check_size_states_its_limit() -> None:
    with pytest.raises(cs.InvalidArgumentError, match="over the limit of 10"):
        validation.check_size(11, "n", limit=10)
    with pytest.raises(cs.InvalidTypeError):
        validation.check_size(2.0, "n", limit=10)
    assert validation.check_size(10, "n", limit=10) == 10


# --- the command line ---------------------------------------------------------------------

_CLI_BAD = {
    "--k": ["1000000000", "-1", "1", "abc", "1e400", ""],
    "--beta": ["nan", "-1", "abc", "1e400j", ""],
    "--seed": ["-1", "abc", "1.5"],
    "--w-goal": ["nan", "inf", "abc"],
    "--exact-n": ["13", "-1", "x"],
    "--samples": ["-5", "x"],
    "--bootstrap": ["1", "x"],
    "--a2-mode": ["both", ""],
}


@given(
    option=st.sampled_from(sorted(_CLI_BAD)),
    data=st.data(),
)
def test_reproduce_refuses_bad_options_in_one_line_and_leaves_nothing(
    option: str, data: st.DataObject, tmp_path_factory: pytest.TempPathFactory
) -> None:
    """A bad option value exits non-zero with a one-line error: no traceback, no files."""
    click = pytest.importorskip("click.testing")
    from csmisspec_theory.cli import main

    value = data.draw(st.sampled_from(_CLI_BAD[option]), label="value")
    folder = tmp_path_factory.mktemp("cli")
    out = folder / "out"
    result = click.CliRunner().invoke(
        main, ["reproduce", "--smoke", "--no-figures", "--out", str(out), option, value]
    )
    assert result.exit_code != 0, result.output
    assert isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in result.output
    assert sorted(p.name for p in folder.iterdir()) == []
