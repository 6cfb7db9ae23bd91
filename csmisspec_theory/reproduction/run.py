"""Reproduce the paper: every table, figure and claim C1–C9, ours beside the paper's (SPEC §4).

:func:`reproduce` runs

* the **paper run**: 4 worlds × ``tuples_per_class`` tuples of each class (the paper's
  N = 24 per class), which gives Tables 2–4 and the box plots;
* a **large run**: ``samples`` tuples per class spread over the worlds, which decides the
  statistical claims C4–C6 with bootstrap confidence intervals;
* **goal bias** in the fifth world (claim C8);
* the **exact mode**: every ordered pair of subsets of the first ``exact_n`` master elements of
  each world, for the exact symmetric-mixture expectations (C3, C9) and the worst case (C7);

then decides the registered claims (:data:`~csmisspec_theory.reproduction.claims.CLAIMS`),
computes what the figures show, and writes CSV and Markdown tables, ``claims.md``/``claims.json``,
figures and ``metadata.json`` into the output folder. All files are written to a staging
folder first and moved into place at the end, and one run at a time may write into a folder
(:func:`~csmisspec_theory.reproduction.staging.staged_output`), so an interrupted run leaves no
half-written output. The same configuration gives byte-identical CSV and Markdown files.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.formats import csv_table
from csmisspec_theory.core.inference import default_backend
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.sampling import IndexPair, sample_tuples
from csmisspec_theory.errors import require
from csmisspec_theory.reproduction.claims import CLAIMS, Claim, ClaimInputs, decide_claims
from csmisspec_theory.reproduction.config import ReproductionConfig, ReproductionResult
from csmisspec_theory.reproduction.exact import ExactSummary, exact_enumeration
from csmisspec_theory.reproduction.report import (
    claims_json,
    claims_markdown,
    distance_csv,
    distance_markdown,
    metadata,
    summary_markdown,
    with_distance,
)
from csmisspec_theory.reproduction.runs import RandomizedRun, goal_bias_tuple, run_randomized
from csmisspec_theory.reproduction.setup import WorldSetup, evaluate_setup, setup_world
from csmisspec_theory.reproduction.staging import staged_output
from csmisspec_theory.reproduction.tables import per_sample_rows, run_distance, tables
from csmisspec_theory.worlds.gridworld.prior import circle_prior, theta_star_at

__all__ = ["STAGES", "FigureData", "figure_data", "reproduce"]

M = MisspecificationClass

STAGES = (
    "master sets",
    "paper run",
    "large run",
    "goal bias",
    "exact enumeration",
    "tables and claims",
    "figures",
)
"""The named stages of a run, in order (the progress display and ``metadata.json`` timings)."""


@dataclass(frozen=True, eq=False)
class FigureData:
    """Everything the figures draw, computed by the run (plotting only draws).

    Attributes:
        paper: The paper run.
        large: The large run, or ``None``.
        goal_setup: The goal-bias world.
        goal: The goal-bias tuple's evaluation.
        prior: The prior (for the belief plots).
        theta_star: The true parameters.
        example_world: The world of the B2/B3 example (paper's Figs. 3, 6–8).
        example_b3: Index of the example B3 tuple in that world's paper-run results.
        example_b2: The evaluation of its B2 counterpart ``⟨C_R3 ∪ C_H, C_H⟩``.
    """

    paper: RandomizedRun
    large: RandomizedRun | None
    goal_setup: WorldSetup
    goal: EvaluationBatch
    prior: Prior
    theta_star: npt.NDArray[np.float64]
    example_world: int
    example_b3: int
    example_b2: EvaluationBatch


def _example_b3(run: RandomizedRun) -> tuple[int, int]:
    """The world and index of the B3 tuple with the largest regret (first on ties)."""
    best = (-np.inf, 0, 0)
    for w, res in enumerate(run.results):
        for i in np.flatnonzero(res.where(M.B3)):
            if res.regret[i] > best[0]:
                best = (float(res.regret[i]), w, int(i))
    return best[1], best[2]


def figure_data(
    paper: RandomizedRun,
    large: RandomizedRun | None,
    goal_setup: WorldSetup,
    goal: EvaluationBatch,
    prior: Prior,
    theta_star: npt.NDArray[np.float64],
    beta: float,
) -> FigureData:
    """The figures' data; the B2 example is ``⟨C_R3 ∪ C_H, C_H⟩`` for the largest-regret B3 tuple.

    The same human set and choice with the optimum still only in the robot's set, so the tuple
    is B2.
    """
    w, i3 = _example_b3(paper)
    res = paper.results[w]
    b2 = evaluate_setup(
        paper.setups[w], (res.robot[i3] | res.human[i3])[None, :], res.human[i3][None, :], beta
    )
    # internal invariants: see the docstring
    assert b2.classification.classes()[0] is M.B2
    assert b2.human_choice[0] == res.human_choice[i3]
    return FigureData(paper, large, goal_setup, goal, prior, theta_star, w, i3, b2)


class _LineProgress:
    """The progress display's interface, as one line per finished stage (or nothing)."""

    def __init__(self, echo: Callable[[str], None] | None) -> None:
        self.echo = echo
        self.done = 0
        self.total = 0
        self.current = ""
        self.start = time.perf_counter()

    def add_task(self, description: str, total: int) -> int:
        self.total, self.current = total, description
        return 0

    def update(self, task: int, *, advance: int, description: str) -> None:
        elapsed = time.perf_counter() - self.start
        if advance == 0:  # progress within the running stage, indented under the stage lines
            if self.echo is not None:
                self.echo(f"      {description} ({elapsed:.1f} s)")
            return
        self.done += advance
        if self.echo is not None:
            self.echo(f"[{self.done}/{self.total}] {self.current} done ({elapsed:.1f} s)")
        self.current = description


@contextmanager
def _progress(show: bool | Callable[[str], None]) -> Iterator[Any]:
    """A progress display for ``show`` (see :func:`reproduce`'s ``progress``).

    A rich bar when ``show`` is true (needs the ``cli`` extra), one line per stage through
    ``show`` when it is a function (piped output), nothing when it is false.
    """
    if callable(show) or not show:
        yield _LineProgress(show if callable(show) else None)
        return
    require("rich", "cli", "progress bars")
    from rich.progress import Progress

    with Progress(transient=True) as bar:
        yield bar


@dataclass(frozen=True, eq=False)
class _Runs:
    """What the computing stages of a run produce."""

    setups: list[WorldSetup]
    goal_setup: WorldSetup
    paper: RandomizedRun
    c9_pairs: list[list[IndexPair]]
    large: RandomizedRun | None
    goal: EvaluationBatch
    exact: list[ExactSummary]


def _runs(
    config: ReproductionConfig,
    world_list: Sequence[Any],
    gworld: Any,
    prior: Prior,
    theta_star: npt.NDArray[np.float64],
    rng: np.random.Generator,
    step: Callable[[str], None],
) -> _Runs:
    """The computing stages, in order, each drawing from ``rng`` in turn (determinism)."""
    setups = [setup_world(f"world {i}", w, prior, theta_star) for i, w in enumerate(world_list)]
    goal_setup = setup_world("goal bias", gworld, prior, theta_star)
    step("master sets")

    modes: dict[str, Any] = {"a2": config.a2_mode, "a3": config.a3_mode}
    paper = run_randomized(setups, config.beta, rng, per_class=config.tuples_per_class, **modes)
    # Claim C9's own A3 tuples, in swap-closed halves (never used by the tables).
    c9_pairs = [
        sample_tuples(
            s.values, M.A3, 2 * math.ceil(config.tuples_per_class / 2), rng, symmetric=True
        )
        for s in setups
    ]
    step("paper run")

    large_per_world = math.ceil(config.samples / len(setups)) if config.samples else 0
    if config.a3_mode == "symmetric" and large_per_world % 2:
        large_per_world += 1
    large = (
        run_randomized(
            setups,
            config.beta,
            rng,
            per_class=large_per_world,
            keep_probs=False,
            method="vectorised",
            **modes,
        )
        if large_per_world
        else None
    )
    step("large run")

    g_robot, g_human = goal_bias_tuple(goal_setup)
    goal = evaluate_setup(goal_setup, g_robot, g_human, config.beta)
    step("goal bias")

    exact = [
        exact_enumeration(s, config.beta, min(config.exact_n, len(s.master)))
        for s in setups
        if config.exact_n
    ]
    step("exact enumeration")
    return _Runs(setups, goal_setup, paper, c9_pairs, large, goal, exact)


def _text_files(
    config: ReproductionConfig,
    runs: _Runs,
    rng: np.random.Generator,
    on_claim: Callable[[str], None] | None = None,
) -> tuple[dict[str, str], list[Claim]]:
    """Every text output (name → text) and the decided claims (``on_claim(id)`` before each)."""
    files: dict[str, str] = {}
    h, rows = per_sample_rows("paper", runs.paper)
    files["samples.csv"] = csv_table(h, rows)
    if runs.large is not None:
        h, rows = per_sample_rows("large", runs.large)
        files["samples_large.csv"] = csv_table(h, rows)
    inputs = ClaimInputs(config, runs.paper, runs.large, runs.goal, runs.exact, runs.c9_pairs, rng)
    claims = decide_claims(inputs, on_claim=on_claim)
    files.update(tables(config, runs.paper, runs.large, runs.goal, runs.exact))
    distance = run_distance(runs.paper, runs.goal)
    claims = with_distance(claims, distance)
    files["distance.csv"] = distance_csv(distance)
    files["distance.md"] = distance_markdown(distance)
    files["claims.md"] = claims_markdown(claims)
    files["claims.json"] = claims_json(claims)
    files["summary.md"] = summary_markdown(config, files, claims, distance)
    return files, claims


def reproduce(
    config: ReproductionConfig,
    out: str | os.PathLike[str],
    *,
    progress: bool | Callable[[str], None] = False,
    worlds: Sequence[Any] | None = None,
    goal_world: Any | None = None,
) -> ReproductionResult:
    """Run the whole reproduction and write its outputs into ``out``.

    Args:
        config: The configuration.
        out: Output folder (created; existing files of the same names are replaced).
        progress: ``True``: a progress bar on the terminal (rich); a function: called with one
            line per finished stage (for piped output); ``False``: silent.
        worlds: The randomised-experiment worlds; the paper's four by default.
        goal_world: The goal-bias world; the package's fifth world by default.

    Returns:
        The :class:`~csmisspec_theory.reproduction.config.ReproductionResult`.

    Raises:
        MissingExtraError: If ``config.figures`` and matplotlib is not installed (before any
            work; the message says how to skip the figures).
        ImpossibleRequestError: If another run is writing into ``out`` right now.
    """
    from csmisspec_theory.worlds.gridworld import goal_bias_gridworld, paper_gridworlds

    if config.figures:  # before any work: a missing extra must not cost a run
        require("matplotlib", "figures", "the figures (or skip them: --no-figures, figures=False)")

    timings: dict[str, float] = {}
    t_all = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    prior = circle_prior(config.k, config.w_goal)
    theta_star = theta_star_at(prior, config.theta_star_index)
    world_list = list(paper_gridworlds() if worlds is None else worlds)
    gworld = goal_bias_gridworld() if goal_world is None else goal_world
    stages = [s for s in STAGES if config.figures or s != "figures"]

    with _progress(progress) as bar, staged_output(out) as tmp:
        task = bar.add_task(stages[0], total=len(stages))  # the bar names the running stage
        clock = [time.perf_counter()]

        def step(name: str) -> None:
            now = time.perf_counter()
            timings[name] = now - clock[0]
            clock[0] = now
            following = stages.index(name) + 1
            bar.update(task, advance=1, description=stages[min(following, len(stages) - 1)])

        runs = _runs(config, world_list, gworld, prior, theta_star, rng, step)

        def deciding(cid: str) -> None:  # the claims' bootstraps take most of a run
            number = list(CLAIMS).index(cid) + 1
            text = f"tables and claims: deciding {cid} ({number}/{len(CLAIMS)})"
            bar.update(task, advance=0, description=text)

        files, claims = _text_files(config, runs, rng, deciding)
        for name, text in files.items():
            (tmp / name).write_text(text, encoding="utf-8")
        step("tables and claims")

        if config.figures:
            from csmisspec_theory.plotting import write_figures  # matplotlib: only when used

            data = figure_data(
                runs.paper, runs.large, runs.goal_setup, runs.goal, prior, theta_star, config.beta
            )
            write_figures(tmp, data)
            step("figures")

        timings["total"] = time.perf_counter() - t_all
        meta = metadata(config, theta_star, runs.setups, runs.goal_setup, timings)
        meta["backend"] = default_backend()  # the kernels that ran: numba, or numpy's reference
        text = json.dumps(meta, indent=2, allow_nan=False) + "\n"
        (tmp / "metadata.json").write_text(text, encoding="utf-8")
        written = sorted(p.name for p in tmp.iterdir())
    records = {c.id: c.record() for c in claims}
    return ReproductionResult(config, records, written, timings)
