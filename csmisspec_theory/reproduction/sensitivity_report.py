"""The sensitivity study's report: each statistic and claim verdict per setting (issue 27).

A *setting* of the study is one ``(setting, k, beta)`` of a sweep's rows (the ``setting``
factor of :mod:`~csmisspec_theory.sweeps.sensitivity`, the prior size ``K`` and ``β``). Each
seed of a setting is a *replicate* of the paper's experiment: four maps (the worlds 0–3 at
that seed) × 6 tuples per class, so N = 24 per class as in the paper. For each setting,
:func:`study_rows` computes

* the paper's statistics of Tables 2–4 on each replicate (so ``max`` is a maximum of 24, as
  the paper's), their mean over the replicates, and for mean, std and max the range over the
  replicates (``… lo``, ``… hi``);
* the claims the rows decide, as point estimates on the rows pooled over replicates: C4
  (median ΔH signs, B3's IQR overlapping every class), C4 under the opposite sign convention,
  C5 (median regret 0 in every class) and C6 (B3's 95th percentile of regret above A3's and
  B2's);
* the distance to the paper (:mod:`~csmisspec_theory.reproduction.distance`) of Tables 2–4,
  per table and overall, and Table 2's under the opposite sign convention.

:func:`write_study` writes ``study.csv`` and ``study.md`` and, with matplotlib, one figure per
headline statistic: the statistic against each varied parameter, the paper's value as a line.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from csmisspec_theory.core.formats import csv_table, markdown_table
from csmisspec_theory.reproduction.config import PAPER
from csmisspec_theory.reproduction.distance import distance_to_paper
from csmisspec_theory.sweeps.sensitivity import Setting, parse_setting

__all__ = [
    "HEADLINE",
    "calibration",
    "dimension",
    "plot_study",
    "read_study",
    "robustness",
    "study_rows",
    "write_study",
]

CLASSES = ("A1", "A2", "A3", "B2", "B3")

HEADLINE: dict[str, tuple[str, str, str]] = {
    "A1 mean ΔH": ("entropy_change", "A1", "mean"),
    "A1 mean regret": ("regret", "A1", "mean"),
    "A1 regret std": ("regret", "A1", "std"),
    "B2 mean regret": ("regret", "B2", "mean"),
    "B3 mean regret": ("regret", "B3", "mean"),
    "B3 max regret (N = 24)": ("regret", "B3", "max"),
}
"""The statistics the figures draw: name → (measure, class, statistic)."""

_PAPER_CLAIMED_SIGN = {"A1": 1.0, "A2": -1.0, "A3": 1.0, "B2": -1.0}
"""The sign of the median ΔH per class in the paper's Fig. 4 (claim C4)."""

_DEFAULTS = {"k": 72, "beta": 1.0}


def _stats(x: Any) -> dict[str, float]:
    x = np.asarray(x, dtype=np.float64)
    if x.size == 0:
        return dict.fromkeys(("mean", "std", "q1", "median", "q3", "p95", "max", "min"), math.nan)
    q1, med, q3, p95 = np.percentile(x, [25, 50, 75, 95])
    return {
        "mean": float(np.mean(x)),
        "std": float(np.std(x, ddof=1)) if x.size > 1 else math.nan,
        "q1": float(q1),
        "median": float(med),
        "q3": float(q3),
        "p95": float(p95),
        "max": float(np.max(x)),
        "min": float(np.min(x)),
    }


def dimension(setting: str, k: int, beta: float) -> tuple[str, str]:
    """Which parameter a study setting varies from the baseline, and its value as text.

    ``("baseline", "")`` for the defaults, ``("joint", …)`` when several differ.

    Examples:
        >>> dimension("blobs=16", 72, 1.0), dimension("blobs=8", 36, 2.0)[0]
        (('blobs', '16'), 'joint')
    """
    s, base = parse_setting(setting), Setting()
    diff: list[tuple[str, str]] = []
    names = {"blobs": "blobs", "radius": "radius", "floor": "floor", "binary": "levels",
             "theta_deg": "theta", "horizon": "horizon", "dense_master": "master"}  # fmt: skip
    for field, name in names.items():
        if getattr(s, field) != getattr(base, field):
            value = getattr(s, field)
            text = (
                {"binary": "binary", "dense_master": "dense"}.get(field) if value is True else None
            )
            if field == "radius":
                text = f"{value[0]:g}-{value[1]:g}"
            diff.append((name, text if text is not None else f"{value:g}"))
    if k != _DEFAULTS["k"]:
        diff.append(("K", str(k)))
    if beta != _DEFAULTS["beta"]:
        diff.append(("β", f"{beta:g}"))
    if not diff:
        return "baseline", ""
    if len(diff) == 1:
        return diff[0]
    return "joint", "; ".join(f"{n}={v}" for n, v in diff)


def study_rows(frame: Any) -> list[dict[str, Any]]:
    """One record per study setting of a sweep's rows (see the module's docstring).

    Args:
        frame: A sweep's rows (:func:`~csmisspec_theory.sweeps.report.load_results`), of the
            optimal human and the paper arm.

    Returns:
        Records in the frame's setting order: ``setting``, ``k``, ``beta``, ``dimension``,
        ``value``, ``maps``, the pooled statistics ``<measure>.<class>.<stat>``, the headline
        ranges ``<headline> lo``/``hi`` over maps, the verdicts and the distances.
    """
    records = []
    keys = frame[["setting", "k", "beta"]].drop_duplicates().itertuples(index=False)
    for setting, k, beta in keys:
        part = frame[(frame["setting"] == setting) & (frame["k"] == k) & (frame["beta"] == beta)]
        dim, value = dimension(str(setting), int(k), float(beta))
        rec: dict[str, Any] = {"setting": setting, "k": int(k), "beta": float(beta),
                               "dimension": dim, "value": value,
                               "maps": int(part[["world", "seed"]].drop_duplicates().shape[0]),
                               "tuples": len(part)}  # fmt: skip
        pooled: dict[tuple[str, str], dict[str, float]] = {}
        replicated: dict[tuple[str, str], dict[str, float]] = {}
        replicates = [g for _, g in part.groupby("seed", sort=True)]
        rec["replicates"] = len(replicates)
        for measure in ("entropy_change", "regret"):
            for c in CLASSES:
                pooled[(measure, c)] = _stats(part.loc[part["class"] == c, measure])
                reps = [_stats(g.loc[g["class"] == c, measure]) for g in replicates]
                replicated[(measure, c)] = {s: float(np.mean([r[s] for r in reps]))
                                            for s in reps[0]}  # fmt: skip
                rec.update({f"{measure}.{c}.{s}": v for s, v in replicated[(measure, c)].items()})
                for s in ("mean", "std", "max"):
                    values = [r[s] for r in reps]
                    rec[f"{measure}.{c}.{s} lo"] = float(np.min(values))
                    rec[f"{measure}.{c}.{s} hi"] = float(np.max(values))
        a1 = part.loc[part["class"] == "A1", "regret"].to_numpy(dtype=np.float64)
        nonzero = a1[a1 != 0]
        rec["regret.A1 share nonzero"] = float(nonzero.size / a1.size) if a1.size else math.nan
        rec["regret.A1 median |nonzero|"] = (
            float(np.median(np.abs(nonzero))) if nonzero.size else math.nan
        )
        rec.update(_verdicts(pooled))
        tables = {
            key: {c: replicated[(measure, c)] for c in PAPER[key]}
            for key, measure in (("table2_entropy", "entropy_change"),
                                 ("table3_regret", "regret"), ("table4_regret", "regret"))
        }  # fmt: skip
        d = distance_to_paper(tables, None)
        for key in ("table2_entropy", "table3_regret", "table4_regret"):
            rec[f"rms_z {key}"] = d.table_rms_z(key)
        rec["rms_z all"] = d.rms_z
        rec["rms_z table2 opposite sign"] = d.opposite_sign_rms_z
        records.append(rec)
    return sorted(records, key=_order)


DIMENSIONS = ("baseline", "blobs", "radius", "floor", "levels", "theta", "horizon", "master",
              "K", "β", "joint")  # fmt: skip
"""The study's parameters in report order."""


def _order(rec: dict[str, Any]) -> tuple[int, float, str]:
    """Report order: by parameter, then by value (numerically where the value is a number)."""
    text = str(rec["value"]).split("-")[0]
    try:
        number = float(text)
    except ValueError:
        number = math.inf
    return DIMENSIONS.index(rec["dimension"]), number, str(rec["value"])


def _verdicts(pooled: dict[tuple[str, str], dict[str, float]]) -> dict[str, Any]:
    """C4 (and its opposite-sign reading), C5, C6 on the pooled statistics (point estimates)."""
    med = {c: pooled[("entropy_change", c)]["median"] for c in CLASSES}
    b3 = pooled[("entropy_change", "B3")]
    overlap = all(
        b3["q1"] <= pooled[("entropy_change", c)]["q3"]
        and pooled[("entropy_change", c)]["q1"] <= b3["q3"]
        for c in CLASSES[:4]
    )
    out: dict[str, Any] = {
        "C4": med["A1"] > 0 and med["A3"] > 0 and med["A2"] < 0 and med["B2"] < 0 and overlap,
        "C4 opposite sign": med["A1"] < 0 and med["A3"] < 0 and med["A2"] > 0 and med["B2"] > 0,
        "C5": all(pooled[("regret", c)]["median"] == 0 for c in CLASSES),
        "C6": pooled[("regret", "B3")]["p95"]
        > max(pooled[("regret", c)]["p95"] for c in ("A3", "B2")),
    }
    for c, sign in _PAPER_CLAIMED_SIGN.items():
        out[f"{c} median ΔH opposite to paper"] = bool(np.sign(med[c]) == -sign)
    return out


def plot_study(records: Sequence[dict[str, Any]], out: Path) -> list[str]:
    """One figure per headline statistic: its value against each varied parameter.

    Each panel is one parameter varied alone (the baseline included); points are the mean
    over replicates, bars the range over replicates, the dashed line the paper's value.
    """
    plt = importlib.import_module("matplotlib.pyplot")
    dims = [d for d in dict.fromkeys(r["dimension"] for r in records)
            if d not in ("baseline", "joint")]  # fmt: skip
    base = [r for r in records if r["dimension"] == "baseline"]
    written = []
    for n, (name, (measure, c, stat)) in enumerate(HEADLINE.items()):
        cols = max(min(len(dims), 5), 2)
        rows = -(-len(dims) // cols) or 1
        fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.6 * rows), squeeze=False)
        key = f"{measure}.{c}.{stat}"
        table = "table3_regret" if c in ("A1", "A2") else "table4_regret"
        paper = PAPER["table2_entropy" if measure == "entropy_change" else table][c][stat]
        for ax, dim in zip(axes.flat, dims, strict=False):
            pts = base[:1] + [r for r in records if r["dimension"] == dim]
            labels = ["base" if r["dimension"] == "baseline" else r["value"] for r in pts]
            y = np.array([r[key] for r in pts])
            lo = np.array([r[f"{key} lo"] for r in pts])
            hi = np.array([r[f"{key} hi"] for r in pts])
            x = np.arange(len(pts))
            ax.errorbar(x, y, yerr=[np.maximum(y - lo, 0), np.maximum(hi - y, 0)], fmt="o",
                        color="C0", ecolor="0.6", capsize=3)  # fmt: skip
            ax.axhline(paper, color="C3", linestyle="--", linewidth=1)
            ax.set_xticks(x, labels, fontsize=7, rotation=30)
            ax.set_title(dim, fontsize=9)
        for ax in list(axes.flat)[len(dims) :]:
            ax.set_visible(False)
        fig.suptitle(f"{name} (dashed: the paper, {paper:g})", fontsize=9)
        fig.tight_layout()
        file = f"sensitivity_{n}.png"
        fig.savefig(out / file, dpi=100, metadata={"Software": None})
        plt.close(fig)
        written.append(file)
    return written


SUMMARY_COLUMNS: dict[str, str] = {
    "dimension": "parameter",
    "value": "value",
    "entropy_change.A1.mean": "A1 mean ΔH",
    "regret.A1.mean": "A1 mean regret",
    "regret.A1.std": "A1 regret std",
    "regret.B2.std": "B2 regret std",
    "regret.B3.max": "B3 max regret",
    "regret.A1 share nonzero": "A1 share regret ≠ 0",
    "regret.A1 median |nonzero|": "A1 median \\|regret ≠ 0\\|",
    "rms_z table2_entropy": "RMS z T2",
    "rms_z table2 opposite sign": "RMS z T2 (opposite sign)",
    "rms_z table3_regret": "RMS z T3",
    "rms_z table4_regret": "RMS z T4",
    "C4": "C4",
    "C4 opposite sign": "C4 (opposite sign)",
    "C5": "C5",
    "C6": "C6",
}
"""The columns of ``study.md`` with their headers (``study.csv`` has every column)."""


def _cell(x: Any) -> Any:
    """3 decimals for numbers, yes/no for verdicts (plain: a setting's verdict is data)."""
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float) and math.isfinite(x):
        return f"{x:.3f}"
    return x


VERDICTS = ("C4", "C4 opposite sign", "C5", "C6", "A1 median ΔH opposite to paper",
            "A2 median ΔH opposite to paper", "A3 median ΔH opposite to paper",
            "B2 median ΔH opposite to paper")  # fmt: skip
"""The verdict columns whose share of settings :func:`robustness` reports."""


def robustness(records: Sequence[dict[str, Any]]) -> list[list[Any]]:
    """Per verdict: in how many of the settings it holds, and the share."""
    n = len(records)
    return [[v, sum(bool(r[v]) for r in records), n, sum(bool(r[v]) for r in records) / n]
            for v in VERDICTS]  # fmt: skip


FIT = "rms_z table3_regret"
"""The calibration's fitted statistic: Table 3's RMS z (A1/A2 regret: mean, std, quartiles)."""

HELD_OUT = ("rms_z table2_entropy", "rms_z table2 opposite sign", "rms_z table4_regret")
"""The statistics held out of the calibration."""


def calibration(records: Sequence[dict[str, Any]]) -> list[list[Any]]:
    """The calibration's search: the baseline, then the 3 settings closest on :data:`FIT`.

    Each row: dimension, value, the fitted RMS z and the held-out ones (:data:`HELD_OUT`).
    """
    base = [r for r in records if r["dimension"] == "baseline"]
    best = sorted(records, key=lambda r: r[FIT])[:3]
    return [[r["dimension"], r["value"], r[FIT], *[r[h] for h in HELD_OUT]]
            for r in [*base, *best]]  # fmt: skip


def read_study(path: Path) -> list[dict[str, Any]]:
    """The records of a ``study.csv`` (numbers as floats, ``True``/``False`` as booleans).

    The docs draw the study's figures from the committed ``study.csv`` with this and
    :func:`plot_study`, so the figures are regenerated from the numbers, never committed.
    """
    import csv

    def value(text: str) -> Any:
        if text in ("True", "False"):
            return text == "True"
        try:
            return float(text)
        except ValueError:
            return text

    with path.open(newline="", encoding="utf-8") as handle:
        return [{k: (v if k in ("setting", "value", "dimension") else value(v))
                 for k, v in row.items()} for row in csv.DictReader(handle)]  # fmt: skip


def write_study(records: Sequence[dict[str, Any]], out: Path, *, figures: bool = True) -> list[str]:
    """Write ``study.csv``, ``study.md`` (and the figures) into ``out``; the names written.

    ``study.md`` holds the per-setting table, the claims' robustness (:func:`robustness`) and
    the calibration search (:func:`calibration`).
    """
    out.mkdir(parents=True, exist_ok=True)
    headers = list(records[0])
    (out / "study.csv").write_text(
        csv_table(headers, [[r[h] for h in headers] for r in records]), encoding="utf-8"
    )
    shown = [[_cell(r[h]) for h in SUMMARY_COLUMNS] for r in records]
    text = "\n".join([
        f"### Per setting ({len(records)} settings)\n",
        markdown_table(list(SUMMARY_COLUMNS.values()), shown),
        "### Robustness: the share of settings in which each verdict holds\n",
        markdown_table(["verdict", "holds in", "of", "share"],
                       [[_cell(x) for x in row] for row in robustness(records)]),
        f"### Calibration: fitted on {FIT}, held out {', '.join(HELD_OUT)}\n",
        markdown_table(["parameter", "value", FIT, *HELD_OUT],
                       [[_cell(x) for x in row] for row in calibration(records)]),
    ])  # fmt: skip
    (out / "study.md").write_text(text, encoding="utf-8")
    written = ["study.csv", "study.md"]
    if figures:
        written += plot_study(records, out)
    return written
