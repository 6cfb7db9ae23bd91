"""Figures of the reproduction (matplotlib, Agg): worlds, box plots, choice sets and beliefs.

Nothing in the package imports this module except :func:`csmisspec_theory.reproduction.reproduce`
when figures are requested, so ``import csmisspec_theory`` does not pay for matplotlib.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from csmisspec_theory.errors import require

require("matplotlib", "figures", "the figures")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402

from csmisspec_theory.core.beliefs import Prior  # noqa: E402
from csmisspec_theory.core.choices import PAPER_CLASSES  # noqa: E402
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError  # noqa: E402
from csmisspec_theory.validation import check_index, float_array  # noqa: E402

if TYPE_CHECKING:
    from csmisspec_theory.reproduction.run import FigureData

if TYPE_CHECKING:
    from csmisspec_theory.reproduction.run import FigureData

__all__ = [
    "FIGURES",
    "plot_belief",
    "plot_boxes",
    "plot_trajectories",
    "plot_world",
    "write_figures",
]

FIGURES = (
    "fig_worlds.png",
    "fig_entropy_box.png",
    "fig_regret_box.png",
    "fig_b2_b3_examples.png",
    "fig_goal_bias.png",
)
"""The figure files :func:`write_figures` writes."""

_CLASSES = [str(c) for c in PAPER_CLASSES]
_DPI = 110


def plot_world(ax: Any, world: Any, title: str = "") -> None:
    """Draw a gridworld's lava (red), start (S) and goal (G) on ``ax``."""
    ax.imshow(world.lava, cmap="Reds", vmin=0.0, vmax=1.0, origin="upper")
    for cell, label in ((world.start, "S"), (world.goal, "G")):
        ax.text(cell[1], cell[0], label, ha="center", va="center", fontsize=8, weight="bold")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def plot_trajectories(
    ax: Any,
    world: Any,
    trajectories: Sequence[Any],
    *,
    colors: Sequence[str] | None = None,
    title: str = "",
    width: float = 1.6,
) -> None:
    """Draw trajectories (cell paths) over the world's lava, each end cell marked with a dot.

    A trajectory that never leaves its cell (staying at the start) is drawn as a ring.
    """
    plot_world(ax, world, title)
    palette = plt.get_cmap("viridis")
    for i, traj in enumerate(trajectories):
        cells = np.array(traj.cells)
        color = colors[i] if colors is not None else palette(i / max(1, len(trajectories) - 1))
        jitter = 0.12 * (i - (len(trajectories) - 1) / 2) / max(1, len(trajectories))
        ax.plot(cells[:, 1] + jitter, cells[:, 0] + jitter, color=color, lw=width, alpha=0.9)
        end = (cells[-1, 1] + jitter, cells[-1, 0] + jitter)
        if (cells == cells[0]).all():  # it never moves: a ring around its cell
            ax.plot(*end, "o", mfc="none", mec=color, ms=14, mew=2.2)
        else:
            ax.plot(*end, "o", color=color, ms=2.5 * width)


def plot_belief(
    ax: Any,
    probs: npt.ArrayLike,
    prior: Prior,
    theta_star: npt.ArrayLike,
    title: str = "",
    *,
    dims: tuple[int, int] | None = None,
    names: Sequence[str] | None = None,
) -> None:
    """Draw a belief over any prior's grid: the paper's circle, or a heat-map of a 2-D slice.

    The paper's prior (``d = 3`` with its points on the unit circle of ``(w_lava, w_alive)`` and
    one ``w_goal``) is drawn as in Figs. 6–8: the circle, each point's opacity ∝ probability.
    Any other prior is drawn as a heat-map over two parameter dimensions ``dims``: the belief
    is marginalised onto the distinct ``(θ_i, θ_j)`` values (summing over the other
    dimensions), each cell coloured by its probability and cells with no grid point left blank.
    A one-dimensional prior is drawn as a stem plot of probability against ``θ``. ``θ*`` is
    marked with a cross.

    Args:
        ax: A matplotlib axes.
        probs: The belief's probabilities, one per prior point, shape ``(K,)``.
        prior: The prior whose grid the belief is over.
        theta_star: The true parameters, shape ``(d,)``.
        title: The axes' title, if any.
        dims: The two dimensions of the slice; default ``(0, 2)`` for ``d = 3`` (the paper's
            ``w_lava`` and ``w_alive``), else ``(0, 1)``.
        names: A label per dimension; default ``w_lava, w_goal, w_alive`` for ``d = 3``, else
            ``θ_0, θ_1, …``.

    Raises:
        InvalidTypeError: For a prior that is not a :class:`Prior` or non-numeric input.
        InvalidArgumentError: For probabilities or ``θ*`` of the wrong shape, or bad ``dims``.
    """
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    th = prior.thetas
    k, d = th.shape
    p = float_array(probs, "probs", 1)
    if p.shape != (k,):
        raise InvalidArgumentError(
            f"probs must have one entry per prior point ({k}), got {p.shape}"
        )
    star = float_array(theta_star, "theta_star", 1)
    if star.shape != (d,):
        raise InvalidArgumentError(f"theta_star must have shape ({d},), got {star.shape}")
    labels = (
        list(names)
        if names is not None
        else (["w_lava", "w_goal", "w_alive"] if d == 3 else [f"θ_{i}" for i in range(d)])
    )
    if len(labels) != d:
        raise InvalidArgumentError(f"names must name the {d} dimensions, got {len(labels)}")
    if d == 3 and dims in (None, (0, 2)) and _on_circle(th):
        _plot_circle(ax, p, th, star)
    elif d == 1:
        ax.vlines(th[:, 0], 0.0, p, color=(0.85, 0.65, 0.13))
        ax.plot(th[:, 0], p, "o", color=(0.85, 0.65, 0.13), ms=3)
        ax.axvline(star[0], color="k", lw=0.8, ls="--", label="θ*")
        ax.set_xlabel(labels[0], fontsize=8)
        ax.set_ylabel("probability", fontsize=8)
    else:
        i, j = _slice_dims(dims, d)
        xs, x_at = np.unique(th[:, i], return_inverse=True)
        ys, y_at = np.unique(th[:, j], return_inverse=True)
        heat = np.zeros((ys.size, xs.size))
        np.add.at(heat, (y_at, x_at), p)
        seen = np.zeros_like(heat, dtype=bool)
        seen[y_at, x_at] = True
        mesh = ax.pcolormesh(
            _edges(xs), _edges(ys), np.ma.masked_array(heat, ~seen), cmap="YlOrBr", shading="flat"
        )
        ax.figure.colorbar(mesh, ax=ax, label="probability")
        ax.scatter([star[i]], [star[j]], marker="x", color="k", s=40, label="θ*")
        ax.set_xlabel(labels[i], fontsize=8)
        ax.set_ylabel(labels[j], fontsize=8)
    ax.tick_params(labelsize=7)
    if title:
        ax.set_title(title, fontsize=9)


def _on_circle(th: npt.NDArray[np.float64]) -> bool:
    """Whether a 3-d grid is the paper's: unit circle in (w_lava, w_alive), one w_goal."""
    radius = th[:, 0] ** 2 + th[:, 2] ** 2
    return bool(np.allclose(radius, 1.0, atol=1e-9) and np.ptp(th[:, 1]) == 0.0)


def _slice_dims(dims: tuple[int, int] | None, d: int) -> tuple[int, int]:
    if dims is None:
        return (0, 2) if d == 3 else (0, 1)
    if not isinstance(dims, tuple | list) or len(dims) != 2:
        raise InvalidTypeError(f"dims must be a pair of dimension indices, got {dims!r}")
    i, j = check_index(dims[0], d, "dims[0]"), check_index(dims[1], d, "dims[1]")
    if i == j:
        raise InvalidArgumentError(f"dims must be two different dimensions, got {dims!r}")
    return i, j


def _edges(centres: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Cell edges around sorted distinct centres (midpoints; a unit cell for one centre)."""
    if centres.size == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    mid = (centres[1:] + centres[:-1]) / 2.0
    return np.concatenate([[2 * centres[0] - mid[0]], mid, [2 * centres[-1] - mid[-1]]])


def _plot_circle(
    ax: Any, p: npt.NDArray[np.float64], th: npt.NDArray[np.float64], star: npt.NDArray[np.float64]
) -> None:
    """The paper's Figs. 6–8: the (w_lava, w_alive) circle, opacity ∝ probability."""
    peak = float(p.max()) if p.size and p.max() > 0 else 1.0
    ax.plot(np.cos(np.linspace(0, 2 * np.pi, 200)), np.sin(np.linspace(0, 2 * np.pi, 200)),
            color="0.85", lw=0.8)  # fmt: skip
    colors = np.zeros((th.shape[0], 4))
    colors[:, :3] = (0.85, 0.65, 0.13)
    colors[:, 3] = np.clip(p / peak, 0.03, 1.0)
    ax.scatter(th[:, 0], th[:, 2], s=36, c=colors, edgecolors="none")
    ax.scatter([star[0]], [star[2]], marker="x", color="k", s=40, label="θ*")
    ax.axhline(0, color="0.9", lw=0.5)
    ax.axvline(0, color="0.9", lw=0.5)
    ax.set_xlabel("w_lava", fontsize=8)
    ax.set_ylabel("w_alive", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlim(-1.2, 1.2)
    ax.set_ylim(-1.2, 1.2)


def plot_boxes(
    ax: Any, data: dict[str, npt.NDArray[np.float64]], *, whiskers: str, ylabel: str
) -> None:
    """Box plots per class with the paper's conventions.

    ``whiskers="range"`` (Fig. 4: whiskers span the range, median line blue) or ``"iqr"``
    (Fig. 5: whiskers at the most distant points within 1.5 IQR, outliers omitted, mean line
    green).
    """
    labels = [c for c in _CLASSES if c in data and data[c].size]
    values = [data[c] for c in labels]
    if whiskers == "range":
        ax.boxplot(values, whis=(0, 100), medianprops={"color": "tab:blue"}, showfliers=False)
    else:
        ax.boxplot(
            values,
            whis=1.5,
            showfliers=False,
            showmeans=True,
            meanline=True,
            meanprops={"color": "tab:green", "linestyle": "-"},
            medianprops={"color": "tab:orange"},
        )
    ax.set_xticks(range(1, len(labels) + 1), labels)
    ax.axhline(0, color="0.7", lw=0.6, zorder=0)
    ax.set_ylabel(ylabel)


def _pooled(run: Any, attr: str) -> dict[str, npt.NDArray[np.float64]]:
    return {c: run.pooled(attr, c) for c in _CLASSES}


def write_figures(out: Path, data: FigureData) -> list[str]:
    """Write every figure of the reproduction into ``out`` (names in :data:`FIGURES`).

    Everything drawn is computed by the run
    (:class:`~csmisspec_theory.reproduction.run.FigureData`): the B2/B3 example (paper's
    Figs. 3, 6–8) is the B3 tuple ``⟨C_R3, C_H⟩`` of largest regret and its B2 counterpart
    ``⟨C_R3 ∪ C_H, C_H⟩``.
    """
    written = [_worlds_figure(out, data)]
    written += _box_figures(out, data)
    written.append(_example_figure(out, data))
    written.append(_goal_bias_figure(out, data))
    return written


def _worlds_figure(out: Path, data: FigureData) -> str:
    setups, goal_setup = data.paper.setups, data.goal_setup
    fig, axes = plt.subplots(1, len(setups) + 1, figsize=(2.6 * (len(setups) + 1), 2.9))
    for ax, s in zip(axes, setups, strict=False):
        plot_world(ax, s.world, f"{s.name} (|C_M| = {len(s.master)})")
    plot_world(axes[-1], goal_setup.world, f"goal bias (|C_M| = {len(goal_setup.master)})")
    fig.suptitle("Gridworlds: lava in red (paper's Fig. 2, our seeded maps)", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "fig_worlds.png")


def _box_figures(out: Path, data: FigureData) -> list[str]:
    paper, large = data.paper, data.large
    written = []
    for attr, name, whiskers, label in (
        ("entropy_change", "fig_entropy_box.png", "range", "entropy change ΔH (nats)"),
        ("regret", "fig_regret_box.png", "iqr", "regret"),
    ):
        runs = [(f"paper run (N = {_pooled(paper, attr)['A1'].size} per class)", paper)]
        if large is not None:
            runs.append((f"large run (N = {_pooled(large, attr)['A1'].size} per class)", large))
        fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 3.8), squeeze=False)
        for ax, (title, run) in zip(axes[0], runs, strict=True):
            plot_boxes(ax, _pooled(run, attr), whiskers=whiskers, ylabel=label)
            ax.set_title(title, fontsize=9)
        note = (
            "whiskers: range; blue: median (paper's Fig. 4)"
            if whiskers == "range"
            else "whiskers: 1.5 IQR, outliers omitted; green: mean (paper's Fig. 5)"
        )
        fig.suptitle(note, fontsize=9)
        fig.tight_layout()
        written.append(_save(fig, out / name))
    return written


def _example_figure(out: Path, data: FigureData) -> str:
    prior, theta_star = data.prior, data.theta_star
    w, i3, b2 = data.example_world, data.example_b3, data.example_b2
    setup, res = data.paper.setups[w], data.paper.results[w]
    master = setup.master

    def members(mask: npt.NDArray[np.bool_]) -> list[Any]:
        return [master[j] for j in np.flatnonzero(mask)]

    fig, axes = plt.subplots(2, 3, figsize=(9.6, 6.6))
    plot_trajectories(axes[0, 0], setup.world, members(res.human[i3]), title="C_H (B3 tuple)")
    plot_trajectories(
        axes[0, 1], setup.world, [master[res.human_choice[i3]]], colors=["k"], title="c_H"
    )
    plot_trajectories(axes[0, 2], setup.world, members(b2.robot[0]), title="C_R2 = C_R3 ∪ C_H (B2)")
    plot_belief(axes[1, 0], res.probs_h[i3], prior, theta_star, "P(θ | c_H, C_H) (correct)")
    plot_belief(axes[1, 1], b2.probs_r[0], prior, theta_star, "P(θ | c_H, C_R2) (B2)")
    plot_belief(axes[1, 2], res.probs_r[i3], prior, theta_star, "P(θ | c_H, C_R3) (B3)")
    fig.suptitle(
        f"{setup.name}: B2 regret {b2.regret[0]:.3f}, B3 regret {res.regret[i3]:.3f} "
        "(paper's Figs. 3, 6–8)",
        fontsize=10,
    )
    fig.tight_layout()
    return _save(fig, out / "fig_b2_b3_examples.png")


def _goal_bias_figure(out: Path, data: FigureData) -> str:
    goal_setup, goal, prior, theta_star = data.goal_setup, data.goal, data.prior, data.theta_star
    gm = goal_setup.master
    only_robot = [t for t in gm if not t.ends_at_goal]
    fig, axes = plt.subplots(1, 5, figsize=(15.5, 3.4))
    plot_trajectories(axes[0], goal_setup.world, [t for t in gm if t.ends_at_goal], title="C_H")
    plot_trajectories(
        axes[1],
        goal_setup.world,
        [*[t for t in gm if t.ends_at_goal], *only_robot],
        colors=["0.4"] * (len(gm) - len(only_robot)) + ["tab:blue"] * len(only_robot),
        title="C_R (robot only: blue)",
    )
    plot_trajectories(
        axes[2], goal_setup.world, [gm[goal.human_choice[0]]], colors=["k"], title="feedback c_H"
    )
    plot_belief(axes[3], goal.probs_h[0], prior, theta_star, "P(θ | c_H, C_H) (correct)")
    plot_belief(axes[4], goal.probs_r[0], prior, theta_star, "P(θ | c_H, C_R) (robot's)")
    fig.suptitle(
        f"Goal bias: {goal.classification.classes()[0]}, ΔH = {goal.entropy_change[0]:.3f}, "
        f"regret = {goal.regret[0]:.3f} (paper's Figs. 9–10: −0.614, 0.666)",
        fontsize=10,
    )
    fig.tight_layout()
    return _save(fig, out / "fig_goal_bias.png")


def _save(fig: Any, path: Path) -> str:
    fig.savefig(path, dpi=_DPI, metadata={"Software": None})
    plt.close(fig)
    return path.name
