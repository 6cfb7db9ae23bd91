"""The ``csmisspec sweep`` and ``csmisspec sweep-report`` commands.

Registered on the main group by ``csmisspec_theory.cli``. Both use the package's one handler of
user mistakes (:func:`~csmisspec_theory.errors.click_user_errors`): a bad config
field, a folder holding another sweep, an unreachable scheduler or a
missing extra, a folder in use by another client or one that cannot be written prints one line
``Error: …`` and exits with status 1; no traceback. ``sweep`` names each damaged task file it
recomputes on standard error (unless ``--progress none``) and counts them in its last line.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import click

from csmisspec_theory.errors import click_user_errors

__all__ = ["sweep", "sweep_report_command"]

F = TypeVar("F", bound=Callable[..., Any])


@click.command("sweep")
@click.argument("config", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--scheduler", metavar="ADDRESS", help="a dask scheduler (tcp://host:8786)")
@click.option(
    "--workers",
    type=click.IntRange(min=0),
    help="local worker processes (default: one a core; 0: run in this process, no dask)",
)
@click.option("--max-tasks", type=click.IntRange(min=0), help="stop after this many tasks")
@click.option(
    "--progress",
    type=click.Choice(["auto", "bar", "lines", "none"]),
    default="auto",
    show_default=True,
    help="a bar on a terminal, else a line every --report-every seconds",
)
@click.option("--report-every", type=click.FloatRange(min=0), default=10.0, show_default=True)
@click_user_errors
def sweep(
    config: Path,
    scheduler: str | None,
    workers: int | None,
    max_tasks: int | None,
    progress: str,
    report_every: float,
) -> None:
    """Run (or resume) the sweep described by the TOML file CONFIG."""
    from csmisspec_theory.sweeps.config import load_config
    from csmisspec_theory.sweeps.run import Progress, run_sweep

    cfg = load_config(config)
    run = run_sweep(
        cfg,
        scheduler=scheduler,
        workers=workers,
        max_tasks=max_tasks,
        progress=cast(Progress, progress),
        report_every=report_every,
    )
    state = "complete" if run.complete else f"{run.remaining} tasks left (rerun to resume)"
    redone = min(len(run.damaged), run.computed)  # the damaged tasks run first
    repaired = f"; {redone} of them redoing damaged files" if run.damaged else ""
    click.echo(
        f"{run.folder}: {run.computed} tasks computed ({run.rows} rows{repaired}), "
        f"{run.skipped} already done, of {run.total}; {state}"
    )


@click.command("sweep-report")
@click.argument("folder", type=click.Path(file_okay=False, path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              help="where to write the report (FOLDER/report)")  # fmt: skip
@click.option("--figures/--no-figures", default=True, show_default=True)
@click_user_errors
def sweep_report_command(folder: Path, out: Path | None, figures: bool) -> None:
    """Summary tables (CSV, Markdown) and box plots per class and factor of a sweep's FOLDER."""
    from csmisspec_theory.sweeps.report import sweep_report

    report = sweep_report(folder, out=out, figures=figures)
    dest = out if out is not None else folder / "report"
    partial = "" if report.complete else " (the sweep is not complete yet)"
    click.echo(f"{report.rows} rows{partial}; wrote {len(report.files)} files to {dest}")
