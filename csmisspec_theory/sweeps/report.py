"""A sweep's report: per-class, per-factor summary tables and box plots from its Parquet dataset.

The tables have the reproduction's shapes (:mod:`csmisspec_theory.reproduction.tables`) and its
statistics (:func:`~csmisspec_theory.core.statistics.summary_stats`: N, mean, sample
std, median, quartiles, min, max): ``classes`` is the reproduction's ``classes.csv`` with the
sweep's factors as scopes (``pooled``, then ``beta=0.5``, ``world=world 0`` …), and
``table2_entropy``, ``table3_regret``, ``table4_regret`` are the paper's Tables 2–4 over the whole
sweep (without the paper's columns: a sweep is not the paper's setting).
"""

from __future__ import annotations

import importlib
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES
from csmisspec_theory.core.formats import csv_table, markdown_table
from csmisspec_theory.core.statistics import summary_stats
from csmisspec_theory.errors import InvalidArgumentError, require
from csmisspec_theory.sweeps.config import FACTORS
from csmisspec_theory.sweeps.storage import DATA, MANIFEST, check_task, read_manifest
from csmisspec_theory.validation import as_path, check_flag, check_size
from csmisspec_theory.worlds.setup import pair_masks

__all__ = ["MAX_MASK_BYTES", "SweepReport", "load_results", "result_masks", "sweep_report"]

BoolArray = npt.NDArray[np.bool_]
CLASS_NAMES = [str(c) for c in PAPER_CLASSES]
STATS = ["n", "mean", "std", "median", "q1", "q3", "min", "max"]
MEASURES = ("entropy_change", "regret", "detection")
_MAX_PANELS = 8

MAX_MASK_BYTES = 2**30
"""The most memory :func:`result_masks` allocates for its two ``(P, n)`` boolean masks (1 GiB,
refused up front beyond: a sweep's rows over a paper world's master set need ``2 · P · n``
bytes, e.g. 10⁵ rows × n = 9 are 1.7 MiB)."""


def _core_schema(table: Any) -> Any:
    """A task file's schema without the ``setting`` column (absent from earlier files)."""
    names = table.schema.names
    return table.schema.remove(names.index("setting")) if "setting" in names else table.schema


def load_results(folder: str | Path) -> Any:
    """A sweep's rows as a pandas DataFrame, in a fixed order (factors, then ``tuple_id``).

    Every task file is verified against its integrity record first (size and SHA-256, see
    :mod:`~csmisspec_theory.sweeps.storage`) and must have the first file's schema, so a
    damaged file, or a Parquet file of another table under a task's name, is refused by name;
    its rows are never mixed in.

    Raises:
        InvalidArgumentError: When ``folder`` holds no sweep, or no finished task yet, or a
            task file that is damaged, unrecorded, unreadable or of another schema (rerun the
            sweep to recompute it).
        MissingExtraError: When pandas or pyarrow is not installed.
    """
    require("pandas", "sweep", "sweep reports")
    require("pyarrow", "sweep", "sweep reports")
    pa = importlib.import_module("pyarrow")
    pq = importlib.import_module("pyarrow.parquet")
    root = as_path(folder, "folder")
    if read_manifest(root) is None:
        raise InvalidArgumentError(f"{str(root)!r} holds no sweep ({MANIFEST} is missing)")
    files = sorted((root / DATA).glob("part-*.parquet"))
    if not files:
        raise InvalidArgumentError(f"{str(root)!r} holds no finished task yet")
    rerun = "rerun the sweep (csmisspec sweep CONFIG) to recompute it"
    tables: list[Any] = []
    for path in files:
        name = f"{DATA}/{path.name}"
        reason = check_task(root, path.name[5:-8])
        if reason is not None:
            raise InvalidArgumentError(
                f"{str(root)!r}: task file {name} is damaged: {reason}; {rerun}"
            )
        try:
            table = pq.read_table(path)
        except (pa.ArrowException, OSError) as exc:
            raise InvalidArgumentError(
                f"{str(root)!r}: task file {name} is not a sweep's Parquet file ({exc}); {rerun}"
            ) from None
        if tables and not _core_schema(table).equals(_core_schema(tables[0])):
            raise InvalidArgumentError(
                f"{str(root)!r}: task file {name} has another schema than "
                f"{DATA}/{files[0].name} (columns {table.column_names[:4]}…); {rerun}"
            )
        tables.append(table)
    # files from before the setting factor (sweep format 2) lack its column: the paper setting
    frame = pa.concat_tables(tables, promote_options="default").to_pandas()
    if "setting" not in frame.columns:
        frame["setting"] = "paper"
    frame["setting"] = frame["setting"].fillna("paper")
    order = [*FACTORS, "tuple_id"]
    missing = [c for c in [*order, *MEASURES] if c not in frame.columns]
    if missing:
        raise InvalidArgumentError(f"{str(root)!r}: the task files lack the columns {missing}")
    return frame.sort_values(order, kind="stable").reset_index(drop=True)


def result_masks(rows: Any, n: int) -> tuple[BoolArray, BoolArray]:
    """The ``(C_R, C_H)`` masks ``(P, n)`` of result rows, to evaluate the same tuples again.

    They are read from the rows' ``robot`` and ``human`` columns (master indices,
    space-separated).

    Args:
        rows: :func:`load_results`' frame, a part of it, or any mapping with those two columns.
        n: The size of the world's master set.

    Raises:
        InvalidArgumentError: When a column is missing, an index is not in ``0 … n − 1``, or
            the masks would need more than :data:`MAX_MASK_BYTES` (checked before allocating).

    Examples:
        >>> r, h = result_masks({"robot": ["0 2"], "human": ["1 2"]}, 3)
        >>> r.tolist(), h.tolist()
        ([[True, False, True]], [[False, True, True]])
    """
    size = check_size(n, "n", low=1, limit=10**6)
    robot, human = (_indices(rows, side, size) for side in ("robot", "human"))
    if len(robot) != len(human):
        raise InvalidArgumentError(
            f"rows hold {len(robot)} robot sets and {len(human)} human sets; give one of each a row"
        )
    need = 2 * len(robot) * size  # two boolean masks (P, n), one byte an entry
    if need > MAX_MASK_BYTES:
        raise InvalidArgumentError(
            f"result_masks: {len(robot):,} rows × n = {size:,} need ~{need / 2**30:,.1f} GiB of "
            f"masks; the limit is {MAX_MASK_BYTES / 2**30:.0f} GiB (MAX_MASK_BYTES): give fewer "
            "rows at a time, or n = the world's master-set size"
        )
    return pair_masks(list(zip(robot, human, strict=True)), size)


def _indices(rows: Any, side: str, size: int) -> list[tuple[int, ...]]:
    """The master indices of each row's set in column ``side``, checked against ``size``."""
    try:
        values = rows[side]
        if isinstance(values, str | bytes):
            raise TypeError
        column = list(values)
    except (KeyError, IndexError, TypeError, ValueError):
        raise InvalidArgumentError(
            f"rows must hold a {side!r} column (a results frame or a mapping of columns), "
            f"got {type(rows).__name__}"
        ) from None
    out = []
    for i, text in enumerate(column):
        try:
            members = tuple(int(x) for x in str(text).split())
        except ValueError:
            raise InvalidArgumentError(f"{side}[{i}] is not a list of indices: {text!r}") from None
        if any(not 0 <= m < size for m in members):
            raise InvalidArgumentError(
                f"{side}[{i}] = {text!r} has an index outside 0 … {size - 1}"
            )
        out.append(members)
    return out


@dataclass(frozen=True, eq=False)
class SweepReport:
    """A sweep's summary.

    Attributes:
        tables: Name → pandas DataFrame (``classes``, ``table2_entropy``, ``table3_regret``,
            ``table4_regret``).
        rows: How many rows the dataset holds.
        complete: Whether every task of the sweep is done.
        files: The files written (names inside the report folder), empty when none were.
    """

    tables: dict[str, Any]
    rows: int
    complete: bool
    files: list[str]


def _summary(frame: Any) -> Any:
    pd = importlib.import_module("pandas")
    records: list[dict[str, Any]] = []
    scopes: list[tuple[str, str, Any]] = [("all", "pooled", frame)]
    for name in FACTORS:
        levels = sorted(frame[name].unique())
        if len(levels) > 1:
            scopes += [(name, str(lv), frame[frame[name] == lv]) for lv in levels]
    for factor, level, part in scopes:
        for measure in MEASURES:
            for c in CLASS_NAMES:
                x = part.loc[part["class"] == c, measure].to_numpy(dtype=np.float64)
                if x.size == 0 and c not in set(frame["class"]):
                    continue
                st = summary_stats(x)
                records.append(
                    {"factor": factor, "level": level, "measure": measure, "class": c, **st}
                )
    return pd.DataFrame.from_records(records, columns=["factor", "level", "measure", "class",
                                                       *STATS])  # fmt: skip


def _paper_table(frame: Any, measure: str, codes: list[str], stats: list[str]) -> Any:
    pd = importlib.import_module("pandas")
    rows = []
    present = set(frame["class"])
    for c in [c for c in codes if c in present]:
        st = summary_stats(frame.loc[frame["class"] == c, measure].to_numpy(dtype=np.float64))
        rows.append({"class": c, **{s: st[s] for s in stats}})
    return pd.DataFrame.from_records(rows, columns=["class", *stats])


def _figures(frame: Any, out: Path) -> list[str]:
    from csmisspec_theory.plotting import plot_boxes

    plt = importlib.import_module("matplotlib.pyplot")

    written = []
    varying = [n for n in FACTORS if n != "class" and frame[n].nunique() > 1]
    for measure, whiskers, label in (
        ("entropy_change", "range", "entropy change ΔH (nats)"),
        ("regret", "iqr", "regret"),
    ):
        panels: list[tuple[str, Any]] = [("pooled", frame)]
        for name in varying:
            panels += [(f"{name} = {lv}", frame[frame[name] == lv])
                       for lv in sorted(frame[name].unique())]  # fmt: skip
        panels = panels[:_MAX_PANELS]
        fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6), squeeze=False)
        for ax, (title, part) in zip(axes[0], panels, strict=True):
            data = {
                c: part.loc[part["class"] == c, measure].to_numpy(dtype=np.float64)
                for c in CLASS_NAMES
            }
            plot_boxes(ax, data, whiskers=whiskers, ylabel=label)
            ax.set_title(f"{title} (N = {len(part)})", fontsize=9)
        fig.tight_layout()
        name = f"fig_{'entropy' if measure == 'entropy_change' else 'regret'}_box.png"
        fig.savefig(out / name, dpi=120, metadata={"Software": None})
        plt.close(fig)
        written.append(name)
    return written


def _write(tables: dict[str, Any], frame: Any, dest: Path, *, figures: bool) -> list[str]:
    """Write the tables (and figures) into ``dest``; a failure removes a ``dest`` it created."""
    created = not dest.exists()
    files: list[str] = []
    try:
        dest.mkdir(parents=True, exist_ok=True)
        for name, table in tables.items():
            headers = [str(c) for c in table.columns]
            rows = table.to_numpy().tolist()
            (dest / f"{name}.csv").write_text(csv_table(headers, rows), encoding="utf-8")
            (dest / f"{name}.md").write_text(markdown_table(headers, rows), encoding="utf-8")
            files += [f"{name}.csv", f"{name}.md"]
        if figures:
            files += _figures(frame, dest)
    except BaseException:
        if created:
            shutil.rmtree(dest, ignore_errors=True)
        raise
    return files


def sweep_report(
    folder: str | Path, *, out: str | Path | None = None, write: bool = True, figures: bool = True
) -> SweepReport:
    """Summarise a sweep: per-class, per-factor tables (CSV and Markdown) and box plots.

    Args:
        folder: The sweep's results folder.
        out: Where to write the report (``FOLDER/report`` by default).
        write: Whether to write files at all (``False``: only return the tables).
        figures: Whether to draw the box plots (needs the ``figures`` extra).

    Returns:
        The tables, the row count, whether the sweep is complete, the files written.

    Raises:
        InvalidArgumentError: When ``folder`` holds no sweep or no finished task, or ``out``
            is a file.
        MissingExtraError: When pandas/pyarrow (or matplotlib, for figures) is missing.

    A report that fails while writing removes the folder it created.
    """
    root = as_path(folder, "folder")
    dest = as_path(out, "out") if out is not None else root / "report"
    write, figures = check_flag(write, "write"), check_flag(figures, "figures")
    if write and dest.exists() and not dest.is_dir():
        raise InvalidArgumentError(f"out {str(dest)!r} exists and is not a folder")
    if write and figures:
        require("matplotlib", "figures", "sweep report figures")
    frame = load_results(root)
    manifest = read_manifest(root)
    assert manifest is not None  # load_results checked it
    tables = {
        "classes": _summary(frame),
        "table2_entropy": _paper_table(frame, "entropy_change", ["A1", "A2"],
                                       ["mean", "std", "q1", "q3"]),
        "table3_regret": _paper_table(frame, "regret", ["A1", "A2"], ["mean", "std", "q1", "q3"]),
        "table4_regret": _paper_table(frame, "regret", ["A3", "B2", "B3"],
                                      ["mean", "std", "max", "min"]),
    }  # fmt: skip
    files = _write(tables, frame, dest, figures=figures) if write else []
    complete = len(frame) == int(manifest.get("rows", -1))
    return SweepReport(tables, len(frame), complete, files)
