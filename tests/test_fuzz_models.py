"""The fuzz suite of the newer entry points: models, feedback types and sweeps (issue 16).

The same invariant and junk as ``tests/test_fuzz.py`` (whose machinery this module loads): a
call either raises one of the package's errors or is accepted with finite results
(log-probabilities may hold ``±inf``: ``check="log"``). The targets cover the humans and
robots of :mod:`csmisspec_theory.models` (the Boltzmann human, the bias generators, repeated
feedback, the robust robots, the CVaR planner, detection, the expectations), every feedback type
of :mod:`csmisspec_theory.feedback` with its helpers and the registry, and the sweeps
(configuration, bad TOML files, runs that fail, reports on bad folders, the two commands with
bad arguments): a refused call writes nothing, a failed run writes no task file.
"""

from __future__ import annotations

import atexit
import dataclasses
import functools
import importlib.util
import io
import math
import shutil
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory import feedback, models, sweeps
from csmisspec_theory.errors import CsMisspecError
from csmisspec_theory.feedback import comparison, correction, estop, ranking, registry, world_state
from csmisspec_theory.models import biases, cvar, detection, expectation, repeated, robust


def _load_core() -> ModuleType:
    path = Path(__file__).with_name("test_fuzz.py")
    spec = importlib.util.spec_from_file_location("fuzz_core", path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, module)
    spec.loader.exec_module(module)
    return module


core = _load_core()
"""``tests/test_fuzz.py``: the junk, :func:`outcome` and the gridworld baseline."""

JUNK = core.JUNK
outcome = core.outcome
replace_one_by_junk = core.replace_one_by_junk


# --- the valid baselines ------------------------------------------------------------------


@functools.cache
def ctx() -> dict[str, Any]:
    """The gridworld baseline of ``test_fuzz`` plus problems, models and records built on it."""
    c = dict(core.ctx())
    world, prior, master, ts = c["world"], c["prior"], c["master"], c["theta_star"]
    n = len(master)
    problem = cs.demonstration_problem(world, master, prior, ts)
    robot = np.ones((1, n), dtype=bool)
    human = robot.copy()
    step = repeated.FeedbackStep(problem, robot[0], human[0], 0)
    expected = expectation.expected_evaluation(
        problem, robot, human, human_model=models.BoltzmannHuman(1.0),
        robot_model=models.BoltzmannRobot(),
    )  # fmt: skip
    c.update(
        n=n, problem=problem, r=robot, h=human, r0=robot[0], h0=human[0], tv=problem.true_values,
        u=problem.values, step=step, steps=[step, step], expected=expected, xi=master[0],
        tube=correction.Tube(world, master[0], 1), chosen=np.array([0]), thetas=prior.thetas,
        avail=biases.IndependentAvailability(np.full(n, 0.5)), rng=np.random.default_rng(0),
        satisficing=biases.RandomOrderSatisficing(problem.true_values, 0.0),
        observations=[cs.Observation.linear(c["features"], 0, prior)], ll=np.zeros((1, prior.k)),
        probs=c["belief"].probs[None, :], cvar=cvar.CVaRPlanner(c["features"]),
        row_zeros=np.zeros(len(expected.weight)),
    )  # fmt: skip
    assert n == 4, "the targets' literal sizes assume a master set of 4"
    return c


def _bound(key: str, name: str) -> Callable[..., Any]:
    """``ctx()[key].name(...)``: a method of a baseline record as a target."""

    def call(*args: Any, **kwargs: Any) -> Any:
        return getattr(ctx()[key], name)(*args, **kwargs)

    call.__qualname__ = f"{key}.{name}"
    return call


Build = Callable[[dict[str, Any]], tuple[list[Any], dict[str, Any]]]
Target = tuple[Callable[..., Any], Build]


R, _t = core.R, core.target

BH = models.BoltzmannHuman
TV, RM, HM, U, P, RNG = R("tv"), R("r"), R("h"), R("u"), R("prior"), R("rng")
W, M, XI, TS, PB = R("world"), R("master"), R("xi"), R("theta_star"), R("problem")
TH = R("thetas")
_MASKS = (TV, RM, HM)
_BELIEFS = (U, RM, R("chosen"), P)
_EXPECT = {"human_model": BH(1.0), "robot_model": models.BoltzmannRobot()}
_ROBUST = robust.CandidateSetsRobot(np.ones((1, 4), dtype=bool))

MODEL_TARGETS: dict[str, Target] = {
    "BoltzmannHuman": _t(BH, 1.0, 1e-9),
    "BoltzmannHuman.log_probabilities": _t(BH(1.0).log_probabilities, *_MASKS),
    "BoltzmannHuman.probabilities": _t(BH(2.0).probabilities, *_MASKS),
    "BoltzmannHuman.sample": _t(BH(1.0).sample, *_MASKS, RNG),
    "BoltzmannHuman.choose": _t(BH(math.inf).choose, *_MASKS),
    "BoltzmannHuman.sampler": _t(BH(1.0).sampler, RNG),
    "OptimalHuman": _t(models.OptimalHuman, 1e-9),
    "OptimalHuman.choose": _t(models.OptimalHuman().choose, *_MASKS),
    "optimal_human_choices": _t(models.optimal_human_choices, *_MASKS, tol=0.0),
    "GivenChoices": _t(models.GivenChoices, (0,)),
    "GivenChoices.choose": _t(models.GivenChoices((0,)).choose, *_MASKS),
    "goal_termination": _t(biases.goal_termination, M),
    "limited_attention": _t(biases.limited_attention, M, 2, "alive", most=True),
    "satisficing": _t(biases.satisficing, TV, 0.0, [0, 1, 2, 3]),
    "RandomOrderSatisficing": _t(biases.RandomOrderSatisficing, TV, 0.0),
    "RandomOrderSatisficing.sample": _t(_bound("satisficing", "sample"), RNG),
    "RandomOrderSatisficing.log_prob": _t(_bound("satisficing", "log_prob"), R("h0")),
    "IndependentAvailability": _t(biases.IndependentAvailability, [0.5, 1.0]),
    "IndependentAvailability.sample": _t(_bound("avail", "sample"), RNG),
    "IndependentAvailability.log_prob": _t(_bound("avail", "log_prob"), R("h0")),
    "generator_robot": _t(biases.generator_robot, R("avail"), R("n"), 1.0),
    "myopic_trajectories": _t(biases.myopic_trajectories, W, P, 2),
    "myopia": _t(biases.myopia, W, M, P, 2),
    "FeedbackStep": _t(repeated.FeedbackStep, PB, R("r0"), R("h0"), 0),
    "sequence_beliefs": _t(repeated.sequence_beliefs, R("steps"), P, 1.0),
    "sequence_measures": _t(repeated.sequence_measures, R("steps"), P, 1.0),
    "expected_next_mass": _t(repeated.expected_next_mass, R("steps"), PB, R("h0"), P, 0, 1.0),
    "CandidateSetsRobot": _t(robust.CandidateSetsRobot, RM, [1.0], 1.0),
    "CandidateSetsRobot.log_likelihoods": _t(_ROBUST.log_likelihoods, U, [0]),
    "CandidateSetsRobot.beliefs": _t(_ROBUST.beliefs, *_BELIEFS),
    "AvailabilityRobot": _t(robust.AvailabilityRobot, 0.5, 1.0),
    "AvailabilityRobot.log_likelihoods": _t(
        robust.AvailabilityRobot(0.5).log_likelihoods, U, RM, [0]
    ),
    "AvailabilityRobot.beliefs": _t(robust.AvailabilityRobot(0.5).beliefs, *_BELIEFS),
    "MarginalAvailabilityRobot": _t(robust.MarginalAvailabilityRobot, (0.5, 1.0), (1.0, 2.0), 1.0),
    "MarginalAvailabilityRobot.beliefs": _t(robust.MarginalAvailabilityRobot().beliefs, *_BELIEFS),
    "candidate_log_likelihoods": _t(robust.candidate_log_likelihoods, U, RM, [1.0], [0], 1.0),
    "availability_log_likelihoods": _t(robust.availability_log_likelihoods, U, RM, [0], 0.5, 1.0),
    "robust_posterior": _t(robust.robust_posterior, R("ll"), P),
    "CVaRPlanner": _t(cvar.CVaRPlanner, R("features"), alpha=0.5, lam=0.5, plans=None),
    "CVaRPlanner.plan_beliefs": _t(_bound("cvar", "plan_beliefs"), R("probs"), TH),
    "cvar": _t(cvar.cvar, [[0.0], [10.0]], [[0.2, 0.8]], 0.3),
    "robust_objective": _t(cvar.robust_objective, [[0.0], [10.0]], [[0.2, 0.8]], 0.3, 0.5),
    "auc": _t(detection.auc, [3.0, 2.0], [1.0, 2.0]),
    "log_evidence": _t(detection.log_evidence, R("ll"), P),
    "log_bayes_factor": _t(detection.log_bayes_factor, R("ll"), R("ll"), P),
    "rank_check": _t(detection.rank_check, U, RM, [0], P, 1.0),
    "observation_log_likelihoods": _t(
        detection.observation_log_likelihoods, R("observations"), 1.0
    ),
    "detection_probability": _t(expectation.detection_probability, PB, RM, HM, BH(1.0)),
    "expected_evaluation": _t(
        expectation.expected_evaluation, PB, RM, HM, **_EXPECT, tol=1e-9, keep_probs=False
    ),
    "monte_carlo_evaluation": _t(
        expectation.monte_carlo_evaluation, PB, RM, HM, **_EXPECT, rng=RNG, samples=4
    ),
    "ExpectedEvaluation.expect": _t(_bound("expected", "expect"), R("row_zeros")),
    "ExpectedEvaluation.class_probability": _t(_bound("expected", "class_probability"), "A1"),
}
"""The public entry points of :mod:`csmisspec_theory.models`, each from a valid call."""

LOG_SPACE = {
    "BoltzmannHuman.log_probabilities", "RandomOrderSatisficing.log_prob",
    "IndependentAvailability.log_prob", "CandidateSetsRobot.log_likelihoods",
    "AvailabilityRobot.log_likelihoods", "candidate_log_likelihoods",
    "availability_log_likelihoods", "log_evidence", "log_bayes_factor", "log_partition",
}  # fmt: skip
"""Targets whose results are log-probabilities (``-inf``: impossible; ``+inf``: a log BF)."""

INFINITE_VALUES = {"SweepConfig", "parse_config", "load_config", "plan_tasks"}
"""Targets whose results may hold ``+inf`` as a documented value (``β_H = inf``: the optimal
human, the sweep's default), checked like :data:`LOG_SPACE`: only NaN is refused."""

_FT = {"name": "comparison", "choice_set": "c", "grounding": "g", "misspecification": "m"}
_GR = world_state.GroundedRobot(np.zeros((8, 4)))

FEEDBACK_TARGETS: dict[str, Target] = {
    "stay_put": _t(comparison.stay_put, W),
    "comparison_problem": _t(comparison.comparison_problem, W, M, P, TS),
    "inattention_masks": _t(comparison.inattention_masks, 3, [0, 1, 2], [2]),
    "unshown_masks": _t(comparison.unshown_masks, 3, [0, 1], [2]),
    "evaluate_comparisons": _t(comparison.evaluate_comparisons, PB, RM, HM, 1.0, human_model=None),
    "optimal_rankings": _t(ranking.optimal_rankings, PB, RM, HM, 2),
    "evaluate_rankings": _t(ranking.evaluate_rankings, PB, RM, HM, 2, 1.0, rankings=None),
    "check_episode": _t(estop.check_episode, W, XI, "trajectory"),
    "estop_choices": _t(estop.estop_choices, W, XI),
    "estop_problem": _t(estop.estop_problem, W, XI, P, TS),
    "estop_masks": _t(estop.estop_masks, 3, [0, 1], no_stop=True),
    "delay_masks": _t(estop.delay_masks, 3, 1, robot_assumes_delay=False),
    "Tube": _t(correction.Tube, W, XI, 1),
    "Tube.contains": _t(_bound("tube", "contains"), XI),
    "log_partition": _t(correction.log_partition, R("tube"), TH, 1.0),
    "tube_max": _t(correction.tube_max, R("tube"), TH),
    "tube_optimum": _t(correction.tube_optimum, R("tube"), TS),
    "pred_table": _t(correction.pred_table, W),
    "classify_corrections": _t(correction.classify_corrections, W, XI, [(1, 0)], TS, tol=1e-9),
    "evaluate_corrections": _t(correction.evaluate_corrections, W, XI, [(1, 0)], P, TS, 1.0),
    "reachable_cells": _t(world_state.reachable_cells, W, 3),
    "cell_values": _t(world_state.cell_values, W, 3, TH),
    "GroundedRobot": _t(world_state.GroundedRobot, U, 1.0),
    "GroundedRobot.beliefs": _t(_GR.beliefs, *_BELIEFS),
    "evaluate_world_state": _t(world_state.evaluate_world_state, W, P, TS, t_robot=3, t_human=2),
    "FeedbackType": _t(lambda **kw: registry.FeedbackType(**kw), **_FT, module="m"),
    "register_feedback": _t(registry.register_feedback, feedback.FEEDBACK_TYPES["comparison"]),
}
"""The public entry points of :mod:`csmisspec_theory.feedback`, each from a valid call."""

XFAIL: dict[str, str] = {}
"""Targets with a known escape (an xfail with its reason, counted apart by fuzz_report.py).
None now: the escapes found in ``feedback/correction.py`` are fixed (:data:`ESCAPES`)."""

ESCAPES: dict[str, Callable[[dict[str, Any]], Any]] = {
    "pred_table(None)": lambda c: correction.pred_table(None),
    "classify_corrections(pairs=None)": lambda c: correction.classify_corrections(
        c["world"], c["xi"], None, c["theta_star"]
    ),
    "classify_corrections(pairs=[3])": lambda c: correction.classify_corrections(
        c["world"], c["xi"], [3], c["theta_star"]
    ),
    "classify_corrections(tol=None)": lambda c: correction.classify_corrections(
        c["world"], c["xi"], [(1, 0)], c["theta_star"], tol=None
    ),
    "log_partition(beta=6e307)": lambda c: correction.log_partition(c["tube"], c["thetas"], 6e307),
    "evaluate_corrections(beta=6e307)": lambda c: correction.evaluate_corrections(
        c["world"], c["xi"], [(1, 0)], c["prior"], c["theta_star"], 6e307
    ),
}
"""Minimal reproducers of the escapes this suite found in ``feedback/correction.py``, now fixed:
each must be one of the package's errors (a regression test)."""


# --- sweeps -------------------------------------------------------------------------------

_CONFIG = {"worlds": (0,), "classes": ("A1",), "ks": (8,), "tuples": 2, "tuples_per_task": 2}


def _parse_field(table: str, key: str) -> Callable[[Any], Any]:
    """Parse a config whose ``[table] key`` is the argument; plan its tasks (no run)."""

    def call(value: Any) -> tuple[str, int]:
        data: dict[str, Any] = {"grid": {"world": [0], "k": [8]}, "sweep": {"tuples": 2}}
        data[table][key] = value
        config = sweeps.parse_config(data, base=Path(tempfile.gettempdir()))
        return config.config_hash, len(sweeps.plan_tasks(config))

    call.__qualname__ = f"parse_config[{table}.{key}]"
    return call


def _leaves_nothing(folder: Path, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """``fn(...)``; when it raises, ``folder`` must be as empty as it was."""
    before = sorted(folder.rglob("*"))
    try:
        return fn(*args, **kwargs)
    except Exception:
        after = sorted(folder.rglob("*"))
        assert after == before, f"{fn.__qualname__} failed and left {set(after) - set(before)}"
        raise


def run_in_tmp(config: Any, **kwargs: Any) -> Any:
    """``run_sweep`` in this process into a fresh folder (a ``SweepConfig``'s output moved)."""
    with tempfile.TemporaryDirectory() as tmp:
        if isinstance(config, sweeps.SweepConfig):
            config = dataclasses.replace(config, output=str(Path(tmp) / "out"))
        return _leaves_nothing(Path(tmp), sweeps.run_sweep, config, workers=0, **kwargs)


@functools.cache
def finished_sweep() -> Path:
    """A finished two-row sweep in a temporary folder (kept for the session)."""
    folder = Path(tempfile.mkdtemp(prefix="fuzz-sweep-")) / "out"
    atexit.register(shutil.rmtree, folder.parent, ignore_errors=True)
    config = sweeps.SweepConfig(**_CONFIG, output=str(folder))
    sweeps.run_sweep(config, workers=0, progress="none")
    return folder


def report_in_tmp(folder: Any, **kwargs: Any) -> Any:
    """``sweep_report`` of a sweep, its report written to a fresh folder (figures off)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = kwargs.pop("out", Path(tmp) / "report")
        return _leaves_nothing(Path(tmp), sweeps.sweep_report, folder, out=out, **kwargs)


_PARSE = [("grid", "world", [0]), ("grid", "class", ["A1"]), ("grid", "beta", [1.0, 2.0]),
          ("grid", "k", [8]), ("grid", "seed", [0, 1]), ("sweep", "tuples", 4),
          ("sweep", "tuples_per_task", 2), ("sweep", "output", "out")]  # fmt: skip
SWEEP, CONFIG = R("sweep", finished_sweep), R("config", lambda: sweeps.SweepConfig(**_CONFIG))

SWEEP_TARGETS: dict[str, Target] = {
    "SweepConfig": _t(lambda **kw: sweeps.SweepConfig(**kw), **_CONFIG),
    "parse_config": _t(sweeps.parse_config, {"grid": {"world": [0]}}, base=Path(".")),
    **{f"parse_config[{t}.{k}]": _t(_parse_field(t, k), v) for t, k, v in _PARSE},
    "plan_tasks": _t(sweeps.plan_tasks, CONFIG),
    "run_sweep": _t(
        run_in_tmp,
        CONFIG,
        progress="lines",
        max_tasks=None,
        stream=R("stream", io.StringIO),
        report_every=0.0,
    ),
    "read_manifest": _t(sweeps.read_manifest, SWEEP),
    "done_tasks": _t(sweeps.done_tasks, SWEEP),
    "load_results": _t(sweeps.load_results, SWEEP),
    "result_masks": _t(sweeps.result_masks, {"robot": ["0 1"], "human": ["1"]}, 2),
    "sweep_report": _t(report_in_tmp, SWEEP, write=True, figures=False),
}
"""The public entry points of :mod:`csmisspec_theory.sweeps`, each from a valid call."""

TARGETS: dict[str, Target] = {**MODEL_TARGETS, **FEEDBACK_TARGETS, **SWEEP_TARGETS}
"""Every target of this module (``scripts/fuzz_report.py`` runs them too)."""


def check_of(name: str) -> bool | str:
    """The finiteness check of a target: ``"log"`` (NaN refused, infinities allowed) for
    log-probabilities and documented infinite values, else ``True`` (every number finite)."""
    return "log" if name in LOG_SPACE | INFINITE_VALUES else True


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_the_valid_baseline_is_accepted_with_finite_results(name: str) -> None:
    fn, build = TARGETS[name]
    args, kwargs = build(ctx())
    assert outcome(fn, *args, check=check_of(name), **kwargs) is None


@pytest.mark.parametrize(
    "name",
    [pytest.param(n, marks=pytest.mark.xfail(reason=XFAIL[n], strict=False)) if n in XFAIL
     else n for n in sorted(TARGETS)],
)  # fmt: skip
@given(data=st.data())
def test_one_junk_argument_gives_a_package_error_or_finite_results(
    name: str, data: st.DataObject
) -> None:
    """Replace one argument of a valid call by junk: a package error, or finite results."""
    fn, build = TARGETS[name]
    args, kwargs = build(ctx())
    replace_one_by_junk(data, args, kwargs)
    outcome(fn, *args, check=check_of(name), **kwargs)


@pytest.mark.parametrize("case", sorted(ESCAPES))
def test_the_escapes_found_are_package_errors_now(case: str) -> None:
    with pytest.raises(cs.CsMisspecError):
        ESCAPES[case](ctx())


# --- bad sweep files and folders ------------------------------------------------------------

OK_TOML = '[grid]\nworld = [0]\nclass = ["A1"]\nk = [8]\n[sweep]\ntuples = 2\n'
"""A valid sweep config (two tuples of one cell)."""

BAD_TOML: dict[str, bytes] = {
    "binary": bytes(range(256)), "latin-1": "[grid]\nworld = ['é']\n".encode("latin-1"),
    "not TOML": b"[grid\nworld = 0\n", "NUL": b"[grid]\nworld = [0]\x00\n",
    "grid not a table": b"grid = 5\n", "unknown factor": b"[grid]\ncolour = [1]\n",
    "planned factor": b"[grid]\nhuman = ['boltzmann']\n", "unknown key": b"[sweep]\nspeed = 1\n",
    "world 9": b"[grid]\nworld = [9]\n", "world float": b"[grid]\nworld = [1.5]\n",
    "world empty path": b"[grid]\nworld = ['']\n",
    "world missing file": b"[grid]\nworld = ['missing.csv']\n",
    "world not lava": b"[grid]\nworld = ['sweep.toml']\n", "empty factor": b"[grid]\nbeta = []\n",
    "duplicate class": b"[grid]\nclass = ['A1', 'A1']\n", "beta nan": b"[grid]\nbeta = [nan]\n",
    "beta -inf": b"[grid]\nbeta = [-inf]\n", "beta string": b"[grid]\nbeta = ['1']\n",
    "k 2": b"[grid]\nk = [2]\n", "k huge": b"[grid]\nk = [9223372036854775807]\n",
    "seed -1": b"[grid]\nseed = [-1]\n", "tuples 0": b"[sweep]\ntuples = 0\n",
    "tuples inf": b"[sweep]\ntuples = inf\n",
    "tuples huge": b"[sweep]\ntuples = 9223372036854775807\n",
    "tuples_per_task huge": b"[sweep]\ntuples_per_task = 9223372036854775807\n",
    "output empty": b"[sweep]\noutput = ''\n", "output number": b"[sweep]\noutput = 5\n",
}  # fmt: skip
"""Sweep config files that must each be refused with one of the package's errors."""


def _invoke(args: list[str]) -> Any:
    click = pytest.importorskip("click.testing")
    from csmisspec_theory.cli import main

    result = click.CliRunner().invoke(main, args)
    assert result.exit_code != 0, result.output
    assert isinstance(result.exception, SystemExit), repr(result.exception)
    assert "Traceback" not in result.output
    return result


@pytest.mark.parametrize("name", sorted(BAD_TOML))
def test_bad_sweep_files_are_refused_in_one_line(tmp_path: Path, name: str) -> None:
    """``load_config`` (and planning) gives a package error; ``csmisspec sweep`` one line."""
    path = tmp_path / "sweep.toml"
    path.write_bytes(BAD_TOML[name])
    assert isinstance(outcome(lambda: sweeps.plan_tasks(sweeps.load_config(path))), CsMisspecError)
    assert _invoke(["sweep", str(path), "--workers", "0"]).output.startswith("Error")
    assert sorted(tmp_path.iterdir()) == [path]


def test_a_missing_config_and_a_folder_are_package_errors(tmp_path: Path) -> None:
    assert all(isinstance(outcome(sweeps.load_config, p), CsMisspecError)
               for p in (tmp_path / "missing.toml", tmp_path))  # fmt: skip


BAD_RUNS: dict[str, dict[str, Any]] = {
    "more tuples than the class has": {"tuples": 5000, "tuples_per_task": 5000},
    "a missing lava file": {"worlds": ("missing.csv",)},
    "a lava file that is not one": {"worlds": ("bad.csv",)},
}
"""Configs that construct but fail when run: no task file, and the folder stays usable."""


@pytest.mark.parametrize("name", sorted(BAD_RUNS))
def test_a_failed_first_run_writes_no_task_and_does_not_block_its_folder(
    tmp_path: Path, name: str
) -> None:
    (tmp_path / "bad.csv").write_bytes(b"lava,free\n")
    config = sweeps.SweepConfig(**{**_CONFIG, **BAD_RUNS[name]}, output="out", base=tmp_path)
    assert isinstance(outcome(sweeps.run_sweep, config, workers=0), CsMisspecError)
    assert not list(tmp_path.rglob("*.parquet"))
    assert not list(tmp_path.rglob("*.tmp"))
    good = sweeps.SweepConfig(**_CONFIG, output="out", base=tmp_path)
    assert sweeps.run_sweep(good, workers=0, progress="none").complete


def bad_folder(kind: str, tmp: Path) -> Path:
    """A folder that is not a finished sweep, of the given kind, inside ``tmp``."""
    folder = tmp / "sweep"
    if kind == "missing":
        return folder
    if kind == "a file":
        folder.write_text("x")
        return folder
    folder.mkdir()
    manifest = (finished_sweep() / "sweep.json").read_text()
    writes = {
        "garbage manifest": {"sweep.json": "{not json"},
        "manifest a list": {"sweep.json": "[]"},
        "no task yet": {"sweep.json": manifest},
        "a corrupt task file": {"sweep.json": manifest, "data/part-0.parquet": "PAR1 no"},
        "a task file of another table": {"sweep.json": manifest, "data/part-0.parquet": ""},
    }.get(kind, {})
    for name, text in writes.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(text)
    if kind == "a task file of another table":
        pa, pq = importlib.import_module("pyarrow"), importlib.import_module("pyarrow.parquet")
        pq.write_table(pa.table({"x": [1]}), folder / "data/part-0.parquet")
    return folder


BAD_FOLDERS = ["missing", "a file", "empty", "garbage manifest", "manifest a list", "no task yet",
               "a corrupt task file", "a task file of another table"]  # fmt: skip
"""Kinds of folders :func:`bad_folder` builds; ``sweep-report`` must refuse each."""


@pytest.mark.parametrize("kind", BAD_FOLDERS)
def test_a_report_on_a_bad_folder_is_refused_and_writes_nothing(tmp_path: Path, kind: str) -> None:
    """``sweep_report`` gives a package error, ``csmisspec sweep-report`` one line."""
    folder = bad_folder(kind, tmp_path)
    before = sorted(tmp_path.rglob("*"))
    assert isinstance(outcome(sweeps.sweep_report, folder, figures=False), CsMisspecError)
    _invoke(["sweep-report", str(folder), "--no-figures"])
    assert sorted(tmp_path.rglob("*")) == before


def test_a_report_into_a_file_is_a_package_error(tmp_path: Path) -> None:
    (tmp_path / "out").write_text("x")
    exc = outcome(sweeps.sweep_report, finished_sweep(), out=tmp_path / "out", figures=False)
    assert isinstance(exc, CsMisspecError)


SWEEP_CLI_BAD: dict[str, list[str]] = {
    "--workers": ["-1", "x", "1.5"],
    "--max-tasks": ["-1", "x"],
    "--progress": ["bogus", ""],
    "--report-every": ["nan", "-1", "x"],
    "--scheduler": ["abc", ""],
}
"""Bad options of ``csmisspec sweep`` on a valid config (each refused before any work)."""


@given(option=st.sampled_from(sorted(SWEEP_CLI_BAD)), data=st.data())
def test_sweep_refuses_bad_options_and_leaves_nothing(
    option: str, data: st.DataObject, tmp_path_factory: pytest.TempPathFactory
) -> None:
    folder = tmp_path_factory.mktemp("cli")
    config = folder / "sweep.toml"
    config.write_text(OK_TOML)
    value = data.draw(st.sampled_from(SWEEP_CLI_BAD[option]), label="value")
    extra = [] if option in ("--workers", "--scheduler") else ["--workers", "0"]
    _invoke(["sweep", str(config), option, value, *extra])
    assert sorted(folder.iterdir()) == [config]


def test_myopic_trajectories_move_once_a_step() -> None:
    """Each θ moved twice in a step when its new cell was another θ's (found by fuzzing)."""
    c = ctx()
    trajectories = biases.myopic_trajectories(c["world"], c["prior"], 2)
    assert all(t.length <= c["world"].horizon for t in trajectories)
