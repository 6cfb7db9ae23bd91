"""Sweeps past one machine (SPEC §6.5): a grid of factors on dask.distributed, into Parquet.

* :mod:`~csmisspec_theory.sweeps.config`: :class:`SweepConfig`, read from TOML;
* :mod:`~csmisspec_theory.sweeps.run`: :func:`run_sweep`, tasks, the resumable dataset;
* :mod:`~csmisspec_theory.sweeps.report`: :func:`sweep_report`, tables and figures;
* :mod:`~csmisspec_theory.sweeps.cli`: the ``csmisspec sweep`` and ``sweep-report`` commands.

Importing this package does not import dask, pyarrow or pandas; a run or a report does (the
``sweep`` extra: ``pip install 'csmisspec-theory[sweep]'``).
"""

from csmisspec_theory.sweeps.config import (
    FACTORS,
    PLANNED_FACTORS,
    SweepConfig,
    load_config,
    parse_config,
)
from csmisspec_theory.sweeps.report import SweepReport, load_results, result_masks, sweep_report
from csmisspec_theory.sweeps.run import SweepRun, run_sweep
from csmisspec_theory.sweeps.storage import done_tasks, prepare_folder, read_manifest
from csmisspec_theory.sweeps.tasks import TaskSpec, compute_task, plan_tasks

__all__ = [
    "FACTORS",
    "PLANNED_FACTORS",
    "SweepConfig",
    "SweepReport",
    "SweepRun",
    "TaskSpec",
    "compute_task",
    "done_tasks",
    "load_config",
    "load_results",
    "parse_config",
    "plan_tasks",
    "prepare_folder",
    "read_manifest",
    "result_masks",
    "run_sweep",
    "sweep_report",
]
