"""Choice-set misspecification across feedback types in the paper's four worlds (SPEC §6.2).

For each world and feedback type, draws random misspecification scenarios of that type (the
same seeds for every type), classifies them (Table 1, unchanged) and evaluates ΔH and regret
through the pipeline; reports per type and class the share of tuples and the median and tail
(p95, max) of ΔH and regret. Writes a "class × feedback type" table (Markdown and CSV), the
per-tuple rows (CSV) and a figure to ``--out``.

    csmisspec experiment feedback-types [--tuples 24] [--seed 0] [--worlds 0 1 2 3]
        [--out results/feedback_types] [--no-figure] [--smoke]

Scenarios per type (tuples are ``⟨C_R, C_H⟩``):

* demonstration (the paper-setting baseline): independent random subsets of the master set
  (each trajectory in with probability ½, resampled when empty);
* comparison: a query ``Q`` of 2-3 master trajectories; inattention (``C_H ⊊ Q``) or an unshown
  option (``C_H = Q ∪ {stay put or another master trajectory}``), half each;
* ranking (top 2): as comparison with ``|Q| = 3-4`` and ``|C_H| ≥ 2``;
* e-stop: ``ξ_R`` optimal for a random prior parameter, a reaction delay ``d`` in ``1..T`` on
  the human's side or, half the time, assumed by the robot;
* correction: the same ``ξ_R``, radii ``k_R ≠ k_H`` in ``0..3``;
* world state: ``T_H`` in ``1..35``, ``T_R = T_H ± (1..5)`` (kept in ``1..35``).
"""

from __future__ import annotations

import argparse
import csv
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.errors import InvalidArgumentError, UndefinedMeasureError, require
from csmisspec_theory.feedback import FEEDBACK_TYPES, evaluate_masks
from csmisspec_theory.feedback.comparison import (
    comparison_problem,
    evaluate_comparisons,
    inattention_masks,
    stay_put,
    unshown_masks,
)
from csmisspec_theory.feedback.correction import evaluate_corrections
from csmisspec_theory.feedback.estop import delay_masks, estop_problem
from csmisspec_theory.feedback.ranking import evaluate_rankings
from csmisspec_theory.feedback.world_state import evaluate_world_state
from csmisspec_theory.reproduction import nonnegative_int, script_parser, write_table
from csmisspec_theory.worlds.gridworld import (
    PAPER_SEEDS,
    Gridworld,
    Trajectory,
    circle_prior,
    master_choice_set,
    optimal_trajectory,
    paper_gridworlds,
    theta_star_at,
)

SMOKE = {"k": 12, "tuples": 2, "worlds": (0,), "figure": False}  # the --smoke preset
CLASSES = ("EXACT", "A1", "A2", "A3", "B2", "B3", "DETECTABLE")
Row = tuple[str, str, str, float, float]  # (type, world, class, ΔH, regret)
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Config:
    """Typed configuration (seed, K, β, θ*, tuples per type and world, worlds, output)."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)
    tuples: int = 24
    worlds: tuple[int, ...] = (0, 1, 2, 3)
    out: str = "results/feedback_types"
    figure: bool = True

    def __post_init__(self) -> None:
        if not self.worlds or any(not 0 <= i < len(PAPER_SEEDS) for i in self.worlds):
            raise InvalidArgumentError(f"worlds must be indices 0 to {len(PAPER_SEEDS) - 1}")
        if self.tuples < 1:
            raise InvalidArgumentError(f"tuples must be >= 1, got {self.tuples}")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the scenario seed (0)")
    p.add_argument("--tuples", type=nonnegative_int, help="tuples per type and world (24)")
    p.add_argument("--worlds", type=nonnegative_int, nargs="*", help="paper worlds (0 1 2 3)")
    p.add_argument("--out", help="output folder (results/feedback_types)")
    p.add_argument(
        "--no-figure",
        dest="figure",
        action="store_const",
        const=False,
        default=None,
        help="skip the figure",
    )
    return p


@dataclass(frozen=True)
class World:
    """One paper world with its master set and the experiment's prior, θ* and β."""

    name: str
    world: Gridworld
    master: list[Trajectory]
    prior: Prior
    theta_star: np.ndarray
    beta: float


def _subset(rng: np.random.Generator, n: int) -> list[int]:
    while True:
        picked = [i for i in range(n) if rng.random() < 0.5]
        if picked:
            return picked


def _query(
    rng: np.random.Generator, w: World, sizes: tuple[int, int], at_least: int
) -> tuple[list[Trajectory], tuple[BoolArray, BoolArray]]:
    """A comparison scenario over the pool ``master + [stay put]``: (robot, human) masks."""
    pool = [*w.master, stay_put(w.world)]
    n, m = len(pool), len(w.master)
    size = int(rng.integers(sizes[0], sizes[1] + 1))
    shown = sorted(rng.choice(m, size=min(size, m), replace=False).tolist())
    if len(shown) >= max(2, at_least + 1) and rng.random() < 0.5:
        k = int(rng.integers(at_least, len(shown)))
        return pool, inattention_masks(n, shown, rng.choice(shown, size=k, replace=False))
    others = [i for i in range(n) if i not in shown]
    return pool, unshown_masks(n, shown, [others[int(rng.integers(len(others)))]])


def demonstration(rng: np.random.Generator, w: World) -> Row:
    n = len(w.master)
    robot = np.zeros((1, n), dtype=bool)
    human = np.zeros((1, n), dtype=bool)
    robot[0, _subset(rng, n)] = True
    human[0, _subset(rng, n)] = True
    b = evaluate_masks(w.world, w.master, robot, human, w.theta_star, w.prior, w.beta)
    return _row("demonstration", w, b)


def comparison(rng: np.random.Generator, w: World) -> Row:
    pool, (r, h) = _query(rng, w, (2, 3), 1)
    problem = comparison_problem(w.world, pool, w.prior, w.theta_star)
    return _row("comparison", w, evaluate_comparisons(problem, r, h, w.beta))


def ranking(rng: np.random.Generator, w: World) -> Row:
    pool, (r, h) = _query(rng, w, (3, 4), 2)
    problem = comparison_problem(w.world, pool, w.prior, w.theta_star)
    m = min(2, int(h.sum()))
    return _row("ranking", w, evaluate_rankings(problem, r, h, m, w.beta).batch)


def _robot_trajectory(rng: np.random.Generator, w: World) -> Trajectory:
    return optimal_trajectory(w.world, w.prior.thetas[int(rng.integers(w.prior.k))])


def estop(rng: np.random.Generator, w: World) -> Row:
    xi = _robot_trajectory(rng, w)
    d = int(rng.integers(1, xi.length + 1))
    r, h = delay_masks(xi.length, d, robot_assumes_delay=bool(rng.random() < 0.5))
    problem = estop_problem(w.world, xi, w.prior, w.theta_star)
    return _row("estop", w, evaluate_comparisons(problem, r, h, w.beta))


def correction(rng: np.random.Generator, w: World) -> Row:
    xi = _robot_trajectory(rng, w)
    k_r, k_h = (int(x) for x in rng.choice(4, size=2, replace=False))
    out = evaluate_corrections(w.world, xi, [(k_r, k_h)], w.prior, w.theta_star, w.beta)
    return _row("correction", w, out.batch)


def world_state(rng: np.random.Generator, w: World) -> Row:
    t_h = int(rng.integers(1, 36))
    shift = int(rng.choice([-1, 1])) * int(rng.integers(1, 6))
    t_r = t_h + shift if 1 <= t_h + shift <= 35 else t_h - shift
    batch = evaluate_world_state(
        w.world, w.prior, w.theta_star, t_robot=t_r, t_human=t_h, beta=w.beta
    )
    return _row("world_state", w, batch)


def _row(kind: str, w: World, batch: object) -> Row:
    b = batch  # an EvaluationBatch of one tuple
    return (
        kind,
        w.name,
        str(b.classification.classes()[0]),  # type: ignore[attr-defined]
        float(b.entropy_change[0]),  # type: ignore[attr-defined]
        float(b.regret[0]),  # type: ignore[attr-defined]
    )


SCENARIOS: dict[str, Callable[[np.random.Generator, World], Row]] = {
    "demonstration": demonstration,
    "comparison": comparison,
    "ranking": ranking,
    "estop": estop,
    "correction": correction,
    "world_state": world_state,
}


def rows(config: Config) -> Iterator[Row]:
    """Every tuple's row; a DETECTABLE tuple has NaN measures (they are undefined)."""
    prior = circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    paper = paper_gridworlds()
    for i in config.worlds:
        world = paper[i]
        w = World(f"world {i}", world, master_choice_set(world, prior), prior, theta_star,
                  config.beta)  # fmt: skip
        for t, (kind, draw) in enumerate(SCENARIOS.items()):
            assert kind in FEEDBACK_TYPES, kind
            rng = np.random.default_rng(np.random.SeedSequence([config.seed, i, t]))
            for _ in range(config.tuples):
                try:  # every draw happens before the evaluation, so the stream is the same
                    yield draw(rng, w)
                except UndefinedMeasureError:
                    yield (kind, w.name, "DETECTABLE", math.nan, math.nan)


def summary(data: list[Row]) -> list[dict[str, object]]:
    """Per (type, class): N, share of the type's tuples, median, p95 and max of ΔH and regret."""
    out: list[dict[str, object]] = []
    for kind in SCENARIOS:
        mine = [r for r in data if r[0] == kind]
        for code in CLASSES:
            sel = [r for r in mine if r[2] == code]
            if not sel:
                continue
            entry: dict[str, object] = {
                "type": kind,
                "class": code,
                "n": len(sel),
                "share": len(sel) / len(mine),
            }
            for col, name in ((3, "dH"), (4, "regret")):
                v = np.array([r[col] for r in sel])
                ok = v[np.isfinite(v)]
                for stat, f in (("median", np.median), ("p95", _p95), ("max", np.max)):
                    entry[f"{name}_{stat}"] = float(f(ok)) if ok.size else math.nan
            out.append(entry)
    return out


def _p95(v: np.ndarray) -> float:
    return float(np.quantile(v, 0.95))


def markdown(table: list[dict[str, object]]) -> str:
    cols = ["type", "class", "n", "share", "dH_median", "dH_p95", "dH_max",
            "regret_median", "regret_p95", "regret_max"]  # fmt: skip
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for e in table:
        cells = [e[c] if isinstance(e[c], str | int) else f"{e[c]:.4g}" for c in cols]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def figure(data: list[Row], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    kinds = list(SCENARIOS)
    codes = [c for c in CLASSES if c != "DETECTABLE"]
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.8))
    share = np.array(
        [[sum(r[0] == k and r[2] == c for r in data) / max(1, sum(r[0] == k for r in data))
          for c in CLASSES] for k in kinds]
    )  # fmt: skip
    im = axes[0].imshow(share, cmap="viridis", vmin=0, vmax=1)
    axes[0].set_xticks(range(len(CLASSES)), CLASSES, rotation=45)
    axes[0].set_yticks(range(len(kinds)), kinds)
    axes[0].set_title("share of tuples (class × feedback type)")
    fig.colorbar(im, ax=axes[0])
    for ax, col, label in ((axes[1], 3, "ΔH (nats)"), (axes[2], 4, "regret")):
        width = 0.8 / len(kinds)
        for j, kind in enumerate(kinds):
            for c_i, code in enumerate(codes):
                v = [r[col] for r in data if r[0] == kind and r[2] == code]
                if v:
                    at = c_i + (j - (len(kinds) - 1) / 2) * width
                    ax.boxplot([v], positions=[at], widths=width, patch_artist=True,
                               boxprops={"facecolor": f"C{j}"})  # fmt: skip
        ax.set_xticks(range(len(codes)), codes)
        ax.set_ylabel(label)
        ax.axhline(0.0, color="grey", lw=0.5)
    axes[2].legend([Rectangle((0, 0), 1, 1, fc=f"C{j}") for j in range(len(kinds))], kinds,
                   fontsize=7)  # fmt: skip
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(config: Config) -> list[dict[str, object]]:
    if config.figure:  # before any work
        require("matplotlib", "figures", "the figure (or --no-figure)")
    data = list(rows(config))
    table = summary(data)
    out = Path(config.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "tuples.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["type", "world", "class", "entropy_change", "regret"])
        w.writerows([(a, b, c, repr(d), repr(e)) for a, b, c, d, e in data])
    text = markdown(table)
    write_table(out, "summary", table, text)
    if config.figure:
        figure(data, out / "feedback_types.png")
    print(text, end="")
    return table
