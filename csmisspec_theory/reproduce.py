"""Reproduce the paper: every table, figure and claim C1–C9, ours beside the paper's (SPEC §4).

:func:`reproduce` runs

* the **paper run**: 4 worlds × ``tuples_per_class`` tuples of each class (the paper's
  N = 24 per class), which gives Tables 2–4 and the box plots;
* a **large run**: ``samples`` tuples per class spread over the worlds, which decides the
  statistical claims C4–C6 with bootstrap confidence intervals;
* **goal bias** in the fifth world (claim C8);
* the **exact mode**: every ordered pair of subsets of the first ``exact_n`` master elements of
  each world, for the exact symmetric-mixture expectations (C3, C9) and the worst case (C7);

and writes CSV and Markdown tables, ``claims.md``/``claims.json``, figures and
``metadata.json`` into the output folder. All files are written to a temporary folder first and
moved into place at the end, so an interrupted run leaves no half-written output. The same
configuration gives byte-identical CSV and Markdown files.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from csmisspec_theory.choices import PAPER_CLASSES, MisspecificationClass
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.experiment import (
    ExactSummary,
    RandomizedRun,
    WorldSetup,
    evaluate_setup,
    exact_enumeration,
    goal_bias_tuple,
    run_randomized,
    setup_world,
    theta_star_at,
)
from csmisspec_theory.gridworld.evaluation import EvaluationBatch
from csmisspec_theory.inference import (
    Prior,
    circle_prior,
)
from csmisspec_theory.sampling import sample_tuples
from csmisspec_theory.symmetry import SymmetricDistribution

__all__ = ["PAPER", "ReproductionConfig", "ReproductionResult", "reproduce"]

FloatArray = npt.NDArray[np.float64]
M = MisspecificationClass
CLASS_NAMES = [str(c) for c in PAPER_CLASSES]

PAPER: dict[str, Any] = {
    "table2_entropy": {
        "A1": {"mean": 0.256, "std": 0.2265, "q1": 0.1153, "q3": 0.4153},
        "A2": {"mean": -0.256, "std": 0.2265, "q1": -0.4153, "q3": -0.1153},
    },
    # Printed with Q1 and Q3 swapped (Q1 > Q3 is impossible); shown here in the right order.
    "table3_regret": {
        "A1": {"mean": 0.04, "std": 0.4906, "q1": 0.0, "q3": 0.1664},
        "A2": {"mean": -0.04, "std": 0.4906, "q1": -0.1664, "q3": 0.0},
    },
    "table4_regret": {
        "A3": {"mean": -0.001, "std": 0.5964, "max": 1.1689, "min": -1.1058},
        "B2": {"mean": 0.228, "std": 0.6395, "max": 1.6358, "min": -0.9973},
        "B3": {"mean": 2.059, "std": 6.3767, "max": 24.7252, "min": -0.9973},
    },
    "goal_bias": {"entropy_change": -0.614, "regret": 0.666},
}
"""The paper's reported numbers (SPEC §4)."""


@dataclass(frozen=True)
class ReproductionConfig:
    """Configuration of a reproduction run.

    Attributes:
        seed: Seed of the one random generator of the run.
        k: Prior grid size ``K`` (points on the circle).
        w_goal: The prior's fixed goal weight.
        theta_star_index: Index of ``θ*`` in the prior; ``None``: nearest 225° (SPEC §2.4).
        beta: Rationality ``β``.
        tuples_per_class: Tuples of each class per world in the paper run (paper: 6).
        samples: Tuples of each class in the large run, spread evenly over the worlds (≥ 1000
            decides C4–C6); 0 skips the large run.
        a2_mode: ``"mirror"``: A2 tuples are the swaps of the A1 tuples (the paper's
            setting); ``"independent"``: drawn on their own.
        a3_mode: How the A3 tuples of the tables and of C4–C6 are drawn: ``"independent"``
            (default) or ``"symmetric"`` (swap-closed halves, which forces a zero median
            ΔH and mean regret). Claim C9 always uses its own swap-closed A3 draw.
        exact_n: Master elements enumerated in the exact mode (≤ 12; capped by each master
            set's size); 0 skips it.
        bootstrap: Bootstrap resamples for confidence intervals.
        figures: Whether to draw the figures.
    """

    seed: int = 0
    k: int = 72
    w_goal: float = 2.0
    theta_star_index: int | None = None
    beta: float = 1.0
    tuples_per_class: int = 6
    samples: int = 1000
    a2_mode: Literal["mirror", "independent"] = "mirror"
    a3_mode: Literal["independent", "symmetric"] = "independent"
    exact_n: int = 8
    bootstrap: int = 2000
    figures: bool = True

    def __post_init__(self) -> None:
        def whole(name: str, lo: int, hi: int | None = None) -> None:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise InvalidArgumentError(f"{name} must be an integer, got {value!r}")
            if value < lo or (hi is not None and value > hi):
                bound = f"between {lo} and {hi}" if hi is not None else f"at least {lo}"
                raise InvalidArgumentError(f"{name} must be {bound}, got {value}")

        whole("seed", 0)
        whole("k", 2)
        whole("tuples_per_class", 1)
        whole("samples", 0)
        whole("exact_n", 0, 12)
        whole("bootstrap", 100)
        if self.theta_star_index is not None:
            whole("theta_star_index", 0, self.k - 1)
        if not (math.isfinite(self.beta) or self.beta == math.inf) or not self.beta >= 0:
            raise InvalidArgumentError(f"beta must be >= 0 (or inf), got {self.beta!r}")
        if not math.isfinite(self.w_goal):
            raise InvalidArgumentError(f"w_goal must be finite, got {self.w_goal!r}")
        if self.a2_mode not in ("mirror", "independent"):
            raise InvalidArgumentError(
                f"a2_mode must be 'mirror' or 'independent', got {self.a2_mode!r}"
            )
        if self.a3_mode not in ("independent", "symmetric"):
            raise InvalidArgumentError(
                f"a3_mode must be 'independent' or 'symmetric', got {self.a3_mode!r}"
            )
        if self.a3_mode == "symmetric" and self.tuples_per_class % 2:
            raise InvalidArgumentError(
                "a3_mode='symmetric' draws A3 tuples with their swaps, so tuples_per_class "
                f"must be even, got {self.tuples_per_class}"
            )

    @classmethod
    def smoke(cls, seed: int = 0) -> ReproductionConfig:
        """A seconds-long configuration that exercises every output (for tests and CI)."""
        return cls(seed=seed, k=24, samples=40, exact_n=6, bootstrap=200)


@dataclass
class ReproductionResult:
    """What :func:`reproduce` computed (the files hold the same numbers).

    Attributes:
        config: The configuration.
        claims: Claim id → decision record (``holds``, ``statistic``, ``n``, ``detail`` …).
        files: Names of the files written, relative to the output folder.
        timings: Seconds per stage.
    """

    config: ReproductionConfig
    claims: dict[str, dict[str, Any]]
    files: list[str]
    timings: dict[str, float] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# statistics


def _stats(x: FloatArray) -> dict[str, float]:
    """N, mean, sample std (ddof 1), median, quartiles (linear interpolation), min, max."""
    if x.size == 0:
        return dict.fromkeys(("n", "mean", "std", "median", "q1", "q3", "min", "max"), math.nan)
    q1, med, q3 = np.percentile(x, [25, 50, 75])
    return {
        "n": float(x.size),
        "mean": float(np.mean(x)),
        "std": float(np.std(x, ddof=1)) if x.size > 1 else math.nan,
        "median": float(med),
        "q1": float(q1),
        "q3": float(q3),
        "min": float(np.min(x)),
        "max": float(np.max(x)),
    }


def _bootstrap(
    x: FloatArray, stat: Callable[[FloatArray], FloatArray], rng: np.random.Generator, n: int
) -> tuple[float, float]:
    """Percentile bootstrap 95% interval of ``stat`` (vectorised over resamples, axis 1)."""
    idx = rng.integers(0, x.size, size=(n, x.size))
    values = stat(x[idx])
    lo, hi = np.percentile(values, [2.5, 97.5])
    return float(lo), float(hi)


def _median_rows(a: FloatArray) -> FloatArray:
    out: FloatArray = np.median(a, axis=1)
    return out


def _p95_rows(a: FloatArray) -> FloatArray:
    out: FloatArray = np.percentile(a, 95, axis=1)
    return out


# --------------------------------------------------------------------------------------------
# formatting


def _num(x: float | np.floating[Any]) -> str:
    """Exact, deterministic text for a float in CSV files."""
    if isinstance(x, float) and math.isnan(x):
        return "nan"
    return repr(float(x)) if isinstance(x, float | np.floating) else str(x)


def _fmt(x: Any, digits: int = 4) -> str:
    if isinstance(x, bool) or x is None:
        return {True: "yes", False: "**no**", None: "n/a"}[x]
    if isinstance(x, int | np.integer):
        return str(int(x))
    if isinstance(x, float | np.floating):
        if math.isnan(x):
            return "—"
        if x == 0:
            return "0"
        return f"{x:.{digits}f}" if abs(x) >= 10 ** (-digits) else f"{x:.2e}"
    return str(x)


def _cell(x: Any) -> str:
    """A Markdown table cell: formatted, with ``|`` escaped."""
    return _fmt(x).replace("|", "\\|")


def _markdown(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join(" --- " for _ in headers) + "|"]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _csv_text(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(headers)
    for row in rows:
        writer.writerow([_num(v) if isinstance(v, float | np.floating) else v for v in row])
    return buf.getvalue()


@contextmanager
def _staging(out: Path) -> Iterator[Path]:
    """A temporary folder beside ``out`` whose files are moved into ``out`` on success only."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        yield tmp
        out.mkdir(parents=True, exist_ok=True)
        for f in sorted(tmp.iterdir()):
            os.replace(f, out / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# --------------------------------------------------------------------------------------------
# the run


def _per_sample_rows(run_name: str, run: RandomizedRun) -> tuple[list[str], list[list[Any]]]:
    headers = [
        "run", "world", "tuple_id", "class", "size_r", "size_h", "entropy_change", "regret",
        "human_choice", "robot", "human",
        "mean_h_lava", "mean_h_goal", "mean_h_alive", "mean_r_lava", "mean_r_goal", "mean_r_alive",
    ]  # fmt: skip
    rows: list[list[Any]] = []
    for setup, res, labels in zip(run.setups, run.results, run.labels, strict=True):
        counter: dict[str, int] = {}
        for i, lab in enumerate(labels):
            name = str(lab)
            tid = counter.get(name, 0)
            counter[name] = tid + 1
            rows.append(
                [
                    run_name,
                    setup.name,
                    tid,
                    name,
                    int(res.robot[i].sum()),
                    int(res.human[i].sum()),
                    float(res.entropy_change[i]),
                    float(res.regret[i]),
                    int(res.human_choice[i]),
                    " ".join(str(j) for j in np.flatnonzero(res.robot[i])),
                    " ".join(str(j) for j in np.flatnonzero(res.human[i])),
                    *[float(v) for v in res.mean_h[i]],
                    *[float(v) for v in res.mean_r[i]],
                ]
            )
    return headers, rows


def _pooled(run: RandomizedRun, attr: str, code: str) -> FloatArray:
    parts = [getattr(r, attr)[r.codes == code] for r in run.results]
    return np.concatenate(parts) if parts else np.zeros(0)


def _worst_flags(setup: WorldSetup, res: EvaluationBatch) -> npt.NDArray[np.bool_]:
    """Whether ``c_H`` is strictly the worst element of ``C_R`` (with ``|C_R| ≥ 2``)."""
    v = np.broadcast_to(setup.values, res.robot.shape)
    others = np.where(res.robot, v, np.inf)
    rows = np.arange(res.robot.shape[0])
    others[rows, res.human_choice] = np.inf
    chosen = setup.values[res.human_choice]
    flags: npt.NDArray[np.bool_] = (res.robot.sum(axis=1) >= 2) & (
        chosen < others.min(axis=1) - 1e-9
    )
    return flags


def reproduce(
    config: ReproductionConfig,
    out: str | os.PathLike[str],
    *,
    progress: bool = False,
    worlds: Sequence[Any] | None = None,
    goal_world: Any | None = None,
) -> ReproductionResult:
    """Run the whole reproduction and write its outputs into ``out``.

    Args:
        config: The configuration.
        out: Output folder (created; existing files of the same names are replaced).
        progress: Show a progress bar on the terminal.
        worlds: The randomised-experiment worlds; the paper's four by default.
        goal_world: The goal-bias world; the package's fifth world by default.

    Returns:
        The :class:`ReproductionResult`.
    """
    from rich.progress import Progress

    from csmisspec_theory.gridworld import goal_bias_gridworld, paper_gridworlds

    timings: dict[str, float] = {}
    t_all = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    prior = circle_prior(config.k, config.w_goal)
    theta_star = theta_star_at(prior, config.theta_star_index)
    world_list = list(paper_gridworlds() if worlds is None else worlds)
    gworld = goal_bias_gridworld() if goal_world is None else goal_world
    n_worlds = len(world_list)
    large_per_world = math.ceil(config.samples / n_worlds) if config.samples else 0
    if config.a3_mode == "symmetric" and large_per_world % 2:
        large_per_world += 1
    stages = 6 + (1 if config.figures else 0)

    with Progress(disable=not progress, transient=True) as bar, _staging(Path(out)) as tmp:
        task = bar.add_task("reproducing the paper", total=stages)

        def step(name: str, t0: float) -> None:
            timings[name] = time.perf_counter() - t0
            bar.advance(task)

        t0 = time.perf_counter()
        setups = [setup_world(f"world {i}", w, prior, theta_star) for i, w in enumerate(world_list)]
        goal_setup = setup_world("goal bias", gworld, prior, theta_star)
        step("master sets", t0)

        t0 = time.perf_counter()
        paper = run_randomized(
            setups,
            prior,
            config.beta,
            rng,
            per_class=config.tuples_per_class,
            a2=config.a2_mode,
            a3=config.a3_mode,
        )
        # Claim C9's own A3 tuples, in swap-closed halves (never used by the tables).
        c9_pairs = [
            sample_tuples(
                s.values, M.A3, 2 * math.ceil(config.tuples_per_class / 2), rng, symmetric=True
            )
            for s in setups
        ]
        step("paper run", t0)

        t0 = time.perf_counter()
        large = (
            run_randomized(
                setups,
                prior,
                config.beta,
                rng,
                per_class=large_per_world,
                a2=config.a2_mode,
                a3=config.a3_mode,
                keep_probs=False,
            )
            if large_per_world
            else None
        )
        step("large run", t0)

        t0 = time.perf_counter()
        g_robot, g_human = goal_bias_tuple(goal_setup)
        goal = evaluate_setup(goal_setup, g_robot, g_human, prior, config.beta)
        step("goal bias", t0)

        t0 = time.perf_counter()
        exact = [
            exact_enumeration(s, prior, config.beta, min(config.exact_n, len(s.master)))
            for s in setups
            if config.exact_n
        ]
        step("exact enumeration", t0)

        t0 = time.perf_counter()
        files: dict[str, str] = {}
        h, rows = _per_sample_rows("paper", paper)
        files["samples.csv"] = _csv_text(h, rows)
        if large is not None:
            h, rows = _per_sample_rows("large", large)
            files["samples_large.csv"] = _csv_text(h, rows)
        claims = _claims(config, paper, large, goal, exact, c9_pairs, prior, rng)
        files.update(_tables(config, paper, large, goal, exact))
        files["claims.md"] = _claims_markdown(claims)
        files["claims.json"] = (
            json.dumps(_json_safe(claims), indent=2, sort_keys=True, allow_nan=False) + "\n"
        )
        files["summary.md"] = _summary_markdown(config, files, claims)
        for name, text in files.items():
            (tmp / name).write_text(text, encoding="utf-8")
        step("tables and claims", t0)

        if config.figures:
            t0 = time.perf_counter()
            from csmisspec_theory import plotting

            plotting.write_figures(
                tmp, paper, large, goal_setup, goal, prior, theta_star, config.beta
            )
            step("figures", t0)

        timings["total"] = time.perf_counter() - t_all
        meta = _metadata(config, theta_star, setups, goal_setup, timings)
        (tmp / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
        written = sorted(p.name for p in tmp.iterdir())
    return ReproductionResult(config, claims, written, timings)


def _metadata(
    config: ReproductionConfig,
    theta_star: FloatArray,
    setups: Sequence[WorldSetup],
    goal_setup: WorldSetup,
    timings: dict[str, float],
) -> dict[str, Any]:
    from csmisspec_theory import __version__

    return {
        "package": "csmisspec-theory",
        "version": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "config": asdict(config),
        "theta_star": theta_star.tolist(),
        "worlds": [
            {
                "name": s.name,
                "shape": list(s.world.shape),
                "horizon": s.world.horizon,
                "start": list(s.world.start),
                "goal": list(s.world.goal),
                "master_set_size": len(s.master),
            }
            for s in [*setups, goal_setup]
        ],
        "timings_seconds": {k: round(v, 4) for k, v in timings.items()},
    }


# --------------------------------------------------------------------------------------------
# tables


def _tables(
    config: ReproductionConfig,
    paper: RandomizedRun,
    large: RandomizedRun | None,
    goal: EvaluationBatch,
    exact: Sequence[ExactSummary],
) -> dict[str, str]:
    files: dict[str, str] = {}

    def side_by_side(key: str, attr: str, codes: Sequence[str], stats: Sequence[str]) -> None:
        headers = ["class"] + [f"{s} (ours)" for s in stats] + [f"{s} (paper)" for s in stats]
        rows = []
        for c in codes:
            ours = _stats(_pooled(paper, attr, c))
            rows.append([c, *[ours[s] for s in stats], *[PAPER[key][c][s] for s in stats]])
        files[f"{key}.csv"] = _csv_text(headers, rows)
        files[f"{key}.md"] = _markdown(headers, rows)

    side_by_side("table2_entropy", "entropy_change", ["A1", "A2"], ["mean", "std", "q1", "q3"])
    side_by_side("table3_regret", "regret", ["A1", "A2"], ["mean", "std", "q1", "q3"])
    side_by_side("table4_regret", "regret", ["A3", "B2", "B3"], ["mean", "std", "max", "min"])

    stat_names = ["n", "mean", "std", "median", "q1", "q3", "min", "max"]
    headers = ["run", "scope", "measure", "class", *stat_names]
    rows: list[list[Any]] = []
    for run_name, run in (("paper", paper), ("large", large)):
        if run is None:
            continue
        for attr in ("entropy_change", "regret"):
            for c in CLASS_NAMES:
                rows.append([run_name, "pooled", attr, c, *_stats(_pooled(run, attr, c)).values()])
                for setup, res in zip(run.setups, run.results, strict=True):
                    st = _stats(getattr(res, attr)[res.codes == c])
                    rows.append([run_name, setup.name, attr, c, *st.values()])
                # The paper's formula (Section 4.3): the j-th tuple of each world averaged over
                # the worlds (the j-th tuples of different worlds are unrelated draws).
                per_world = [getattr(r, attr)[r.codes == c] for r in run.results]
                m = min(len(p) for p in per_world)
                avg = np.mean(np.stack([p[:m] for p in per_world]), axis=0)
                rows.append(
                    [run_name, "world-averaged (paper's formula)", attr, c, *_stats(avg).values()]
                )
    files["classes.csv"] = _csv_text(headers, rows)
    files["classes.md"] = _markdown(headers, rows)

    g_headers = ["quantity", "ours", "paper"]
    g_rows = [
        ["class", str(goal.codes[0]), "B2"],
        ["entropy change", float(goal.entropy_change[0]), PAPER["goal_bias"]["entropy_change"]],
        ["regret", float(goal.regret[0]), PAPER["goal_bias"]["regret"]],
        ["|C_R|", int(goal.robot[0].sum()), "—"],
        ["|C_H|", int(goal.human[0].sum()), "—"],
    ]
    files["goal_bias.csv"] = _csv_text(g_headers, g_rows)
    files["goal_bias.md"] = _markdown(g_headers, g_rows)

    if exact:
        e_headers = [
            "world", "n", "pairs", "class", "count", "mean entropy change", "mean regret",
            "c_H worst in C_R",
        ]  # fmt: skip
        e_rows = []
        for ex in exact:
            for c in [*CLASS_NAMES, "EXACT"]:
                e_rows.append(
                    [ex.world, ex.n, ex.pairs, c, ex.counts[c], ex.mean_entropy_change[c],
                     ex.mean_regret[c], ex.worst_by_class[c]]
                )  # fmt: skip
        files["exact.csv"] = _csv_text(e_headers, e_rows)
        files["exact.md"] = _markdown(e_headers, e_rows)
    return files


# --------------------------------------------------------------------------------------------
# claims


def _claims(
    config: ReproductionConfig,
    paper: RandomizedRun,
    large: RandomizedRun | None,
    goal: EvaluationBatch,
    exact: Sequence[ExactSummary],
    c9_pairs: Sequence[Sequence[tuple[tuple[int, ...], tuple[int, ...]]]],
    prior: Prior,
    rng: np.random.Generator,
) -> dict[str, dict[str, Any]]:
    claims: dict[str, dict[str, Any]] = {}
    runs = [("paper", paper)] + ([("large", large)] if large is not None else [])
    mirror = config.a2_mode == "mirror"

    for cid, attr, what in (("C1", "entropy_change", "entropy change"), ("C2", "regret", "regret")):
        if mirror:
            gap = max(
                float(np.max(np.abs(_pooled(r, attr, "A1") + _pooled(r, attr, "A2")), initial=0))
                for _, r in runs
            )
            n = sum(_pooled(r, attr, "A1").size for _, r in runs)
            claims[cid] = {
                "claim": f"A1 and A2 {what} distributions are exact mirror images",
                "kind": "exact",
                "statistic": "max over paired tuples |A1 + A2 (its swap)|",
                "value": gap,
                "n": n,
                "holds": gap == 0.0,
            }
        else:
            a1 = np.sort(_pooled(paper, attr, "A1"))
            a2 = np.sort(-_pooled(paper, attr, "A2"))
            gap = float(np.max(np.abs(a1 - a2))) if a1.size == a2.size else math.nan
            claims[cid] = {
                "claim": f"A1 and A2 {what} distributions are exact mirror images",
                "kind": "exact (needs a2_mode='mirror'; independent A2 is only mirrored in law)",
                "statistic": "max |sorted A1 − sorted(−A2)|",
                "value": gap,
                "n": int(a1.size),
                "holds": None,
            }

    # C3: expected regret over the symmetric A1 ∪ A2 mixture (sampled tuples and their swaps).
    sym_values: list[float] = []
    for setup, pairs in zip(paper.setups, paper.pairs, strict=True):
        a1_pairs = pairs[M.A1]
        swaps = [(h, r) for r, h in a1_pairs]
        table = _lookup_regrets(setup, [*a1_pairs, *swaps], prior, config.beta)
        mixture = SymmetricDistribution.closure(a1_pairs)
        sym_values.append(mixture.expectation(_lookup(table)))
    exact_a1a2 = [e.a1a2_expected_regret for e in exact if not math.isnan(e.a1a2_expected_regret)]
    claims["C3"] = {
        "claim": "expected regret over the symmetric A1 ∪ A2 mixture is exactly 0 (Theorem 1)",
        "kind": "exact",
        "statistic": "E_D[regret], D = uniform on the sampled A1 tuples and their swaps, per "
        "world; and D = uniform on all A1 ∪ A2 pairs of the first n master elements (exact mode)",
        "value": {"sampled": sym_values, "exact": exact_a1a2},
        "n": {
            "sampled_a1_tuples_and_swaps": sum(2 * len(p[M.A1]) for p in paper.pairs),
            "exact_a1_a2_pairs": sum(e.counts["A1"] + e.counts["A2"] for e in exact),
        },
        "holds": all(v == 0.0 for v in [*sym_values, *exact_a1a2]),
    }

    big = large if large is not None else paper
    n_boot = config.bootstrap
    medians: dict[str, Any] = {}
    for c in CLASS_NAMES:
        x = _pooled(big, "entropy_change", c)
        lo, hi = _bootstrap(x, _median_rows, rng, n_boot)
        st = _stats(x)
        medians[c] = {"median": st["median"], "ci95": [lo, hi], "q1": st["q1"], "q3": st["q3"]}
    pos = all(medians[c]["ci95"][0] > 0 for c in ("A1", "A3"))
    neg = all(medians[c]["ci95"][1] < 0 for c in ("A2", "B2"))
    b3 = medians["B3"]
    overlap = all(
        b3["q1"] <= medians[c]["q3"] and medians[c]["q1"] <= b3["q3"]
        for c in CLASS_NAMES
        if c != "B3"
    )
    claims["C4"] = {
        "claim": "A1 and A3 have positive median ΔH; A2 and B2 negative; B3's IQR overlaps all",
        "kind": "statistical",
        "statistic": "median ΔH per class with a 95% percentile-bootstrap interval "
        f"({n_boot} resamples); IQR overlap of B3 with each class",
        "value": medians,
        "n": {c: int(_pooled(big, "entropy_change", c).size) for c in CLASS_NAMES},
        "parts": {"A1, A3 positive": pos, "A2, B2 negative": neg, "B3 overlaps all": overlap},
        "holds": pos and neg and overlap,
        # Diagnostic, not the claim: would the signs hold with ΔH = H(B_R) − H(B_H)?
        "with_opposite_sign_convention": {
            "A1, A3 negative": all(medians[c]["ci95"][1] < 0 for c in ("A1", "A3")),
            "A2, B2 positive": all(medians[c]["ci95"][0] > 0 for c in ("A2", "B2")),
        },
    }

    reg_medians = {}
    for c in CLASS_NAMES:
        x = _pooled(big, "regret", c)
        lo, hi = _bootstrap(x, _median_rows, rng, n_boot)
        reg_medians[c] = {
            "median": _stats(x)["median"],
            "ci95": [lo, hi],
            "fraction_zero": float(np.mean(x == 0)) if x.size else math.nan,
        }
    claims["C5"] = {
        "claim": "every class has median regret 0",
        "kind": "statistical",
        "statistic": "median regret per class, 95% bootstrap interval, fraction exactly 0",
        "value": reg_medians,
        "n": {c: int(_pooled(big, "regret", c).size) for c in CLASS_NAMES},
        "holds": all(v["median"] == 0.0 for v in reg_medians.values()),
    }

    tail: dict[str, Any] = {}
    for c in ("A3", "B2", "B3"):
        x = _pooled(big, "regret", c)
        st = _stats(x)
        tail[c] = {"p95": float(np.percentile(x, 95)), "mean": st["mean"], "max": st["max"]}
    diffs = {}
    xb3 = _pooled(big, "regret", "B3")
    for c in ("A3", "B2"):
        xc = _pooled(big, "regret", c)
        idx_b = rng.integers(0, xb3.size, size=(n_boot, xb3.size))
        idx_c = rng.integers(0, xc.size, size=(n_boot, xc.size))
        d = np.percentile(xb3[idx_b], 95, axis=1) - np.percentile(xc[idx_c], 95, axis=1)
        lo, hi = np.percentile(d, [2.5, 97.5])
        diffs[f"B3 − {c}"] = [float(lo), float(hi)]
    claims["C6"] = {
        "claim": "B3 regret has a far heavier right tail than A3 and B2",
        "kind": "statistical",
        "statistic": "95th percentile of regret; 95% bootstrap interval of the difference "
        "B3 − other",
        "value": {"tails": tail, "difference_ci95": diffs},
        "n": {c: int(_pooled(big, "regret", c).size) for c in ("A3", "B2", "B3")},
        "holds": all(v[0] > 0 for v in diffs.values()),
    }

    # The paper's argument (Section 6.2) for B2 needs |C_H| > 1: with C_H = {c_H}, every other
    # element of C_R may be better. So C7 is checked with that proviso, and the singleton-C_H
    # cases are counted apart.
    worst = dict.fromkeys(CLASS_NAMES, 0)
    worst_singleton = dict.fromkeys(CLASS_NAMES, 0)
    for _, run in runs:
        for setup, res in zip(run.setups, run.results, strict=True):
            flags = _worst_flags(setup, res)
            single = res.human.sum(axis=1) == 1
            for c in CLASS_NAMES:
                worst[c] += int(np.sum(flags & ~single & (res.codes == c)))
                worst_singleton[c] += int(np.sum(flags & single & (res.codes == c)))
    for e in exact:
        for c in CLASS_NAMES:
            worst[c] += e.worst_by_class[c]
            worst_singleton[c] += e.worst_singleton_by_class[c]
    claims["C7"] = {
        "claim": "the human's choice can be the worst element of C_R only in B3 (for |C_H| ≥ 2, "
        "the paper's proviso)",
        "kind": "structural",
        "statistic": "tuples (sampled and exhaustively enumerated) whose c_H is strictly the "
        "worst of C_R (|C_R| ≥ 2), per class, for |C_H| ≥ 2; and apart, for |C_H| = 1",
        "value": {"human set of 2 or more": worst, "human set of 1": worst_singleton},
        "n": sum(r.codes.size for _, run in runs for r in run.results)
        + sum(sum(e.counts.values()) for e in exact),
        "holds": worst["B3"] > 0 and all(worst[c] == 0 for c in CLASS_NAMES[:4]),
    }

    code, dh, rg = str(goal.codes[0]), float(goal.entropy_change[0]), float(goal.regret[0])
    claims["C8"] = {
        "claim": "goal bias gives class B2 with ΔH < 0 and regret > 0",
        "kind": "exact",
        "statistic": "class, ΔH and regret of the goal-bias tuple",
        "value": {"class": code, "entropy_change": dh, "regret": rg},
        "paper": PAPER["goal_bias"],
        "parts": {"class B2": code == "B2", "ΔH < 0": dh < 0, "regret > 0": rg > 0},
        "n": 1,
        "holds": code == "B2" and dh < 0 and rg > 0,
        # Diagnostic, not the claim: the same reading of the paper's sign as for C4.
        "with_opposite_sign_convention": {
            "class B2, ΔH < 0, regret > 0": code == "B2" and -dh < 0 and rg > 0
        },
        "note": "the package's fifth world (the default) was selected for this outcome among "
        "generator worlds that meet SPEC §3's requirements, and the outcome is rare among them "
        "(`experiments/goal_bias_worlds.py` counts them; see the documentation's Reproduction "
        "page)",
    }

    a3_sampled: list[float] = []
    for setup, a3_pairs in zip(paper.setups, c9_pairs, strict=True):
        table = _lookup_regrets(setup, a3_pairs, prior, config.beta)
        a3_sampled.append(SymmetricDistribution(a3_pairs).expectation(_lookup(table)))
    violations = sum(e.condition_violations for e in exact)
    # A world whose first n master elements admit no A3 pair has nothing to decide (NaN).
    exact_a3 = [e.a3_expected_regret for e in exact if not math.isnan(e.a3_expected_regret)]
    claims["C9"] = {
        "claim": "for an optimal human, every pair whose two orientations are both "
        "non-DETECTABLE meets the theorem's condition, so a symmetric A3 mixture has exactly 0 "
        "expected regret",
        "kind": "exact",
        "statistic": "pairs violating the condition (exact mode); E_D[regret] for D uniform on "
        "the swap-closed sampled A3 tuples and on all A3 pairs (exact mode)",
        "value": {"violations": violations, "sampled": a3_sampled, "exact": exact_a3},
        "n": {
            "exact_pairs": sum(e.pairs for e in exact),
            "exact_a3_pairs": sum(e.counts["A3"] for e in exact),
            "sampled_a3_tuples": sum(len(p) for p in c9_pairs),
        },
        "holds": violations == 0 and all(v == 0.0 for v in [*a3_sampled, *exact_a3]),
    }
    return claims


def _json_safe(x: Any) -> Any:
    """Plain JSON values: NaN and infinities become null (strict JSON has no NaN)."""
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    if isinstance(x, float | np.floating):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _lookup(
    table: dict[tuple[tuple[Any, ...], tuple[Any, ...]], float],
) -> Callable[[tuple[Any, ...], tuple[Any, ...]], float]:
    def f(x: tuple[Any, ...], y: tuple[Any, ...]) -> float:
        return table[(x, y)]

    return f


def _lookup_regrets(
    setup: WorldSetup,
    pairs: Sequence[tuple[tuple[int, ...], tuple[int, ...]]],
    prior: Prior,
    beta: float,
) -> dict[tuple[tuple[Any, ...], tuple[Any, ...]], float]:
    """Regret of each index pair, keyed by the pair."""
    n = len(setup.master)
    r = np.zeros((len(pairs), n), dtype=bool)
    h = np.zeros((len(pairs), n), dtype=bool)
    for i, (a, b) in enumerate(pairs):
        r[i, list(a)] = True
        h[i, list(b)] = True
    res = evaluate_setup(setup, r, h, prior, beta, keep_probs=False)
    return {(tuple(a), tuple(b)): float(res.regret[i]) for i, (a, b) in enumerate(pairs)}


def _claims_markdown(claims: dict[str, dict[str, Any]]) -> str:
    lines = [
        "# Claims C1–C9: status\n",
        "| id | claim | kind | holds | n |",
        "| --- | --- | --- | --- | --- |",
    ]
    for cid, c in claims.items():
        n = (
            c["n"]
            if not isinstance(c["n"], dict)
            else ", ".join(f"{k}: {v}" for k, v in c["n"].items())
        )
        lines.append(
            f"| {cid} | {_cell(c['claim'])} | {c['kind']} | {_fmt(c['holds'])} | {_cell(n)} |"
        )
    lines.append("")
    for cid, c in claims.items():
        lines.append(f"## {cid}: {c['claim']}\n")
        lines.append(f"*Statistic:* {c['statistic']}.\n")
        lines.append(f"*Holds:* {_fmt(c['holds'])}.\n")
        lines.append("```json\n" + json.dumps(_json_safe(c["value"]), indent=2) + "\n```\n")
        if "parts" in c:
            lines.append(
                "*Parts:* " + "; ".join(f"{k}: {_fmt(v)}" for k, v in c["parts"].items()) + "\n"
            )
        if "note" in c:
            lines.append(f"*Note:* {c['note']}.\n")
        if "with_opposite_sign_convention" in c:
            flipped = c["with_opposite_sign_convention"]
            lines.append(
                "*Diagnostic (not the claim):* with the opposite sign convention "
                "ΔH = H(B_R) − H(B_H): "
                + "; ".join(f"{k}: {_fmt(v)}" for k, v in flipped.items())
                + "\n"
            )
    return "\n".join(lines)


def _summary_markdown(
    config: ReproductionConfig, files: dict[str, str], claims: dict[str, dict[str, Any]]
) -> str:
    held = sum(1 for c in claims.values() if c["holds"] is True)
    parts = [
        "# Reproduction of *Choice Set Misspecification in Reward Inference*\n",
        f"Configuration: seed {config.seed}, K = {config.k}, β = {config.beta}, "
        f"{config.tuples_per_class} tuples per class and world (paper run), "
        f"{config.samples} tuples per class (large run), A2 mode {config.a2_mode}, "
        f"A3 mode {config.a3_mode}, exact mode n = {config.exact_n}.\n",
        f"Claims that hold: {held} of {len(claims)} (see `claims.md`).\n",
        "## Table 2: entropy change, A1 and A2 (paper run, pooled over worlds)\n",
        files["table2_entropy.md"],
        "## Table 3: regret, A1 and A2 (paper run; the paper's Q1/Q3, printed swapped, are "
        "shown in order)\n",
        files["table3_regret.md"],
        "## Table 4: regret, A3, B2 and B3 (paper run)\n",
        files["table4_regret.md"],
        "## Goal bias (fifth world)\n",
        files["goal_bias.md"],
    ]
    if "exact.md" in files:
        parts += ["## Exact mode: every pair of subsets of the first n master elements\n"]
        parts += [files["exact.md"]]
    parts += ["## Claims\n", files["claims.md"].split("\n\n## ")[0].split("\n", 1)[1]]
    return "\n".join(parts)
