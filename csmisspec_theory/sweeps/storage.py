"""A sweep's storage: the manifest, one Parquet file per task, atomic writes, resumption."""

from __future__ import annotations

import importlib
import json
import os
import shutil
import uuid
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.sweeps.config import FACTORS, SweepConfig
from csmisspec_theory.sweeps.tasks import Columns, TaskSpec
from csmisspec_theory.validation import as_path, check_instance
from csmisspec_theory.version import __version__

__all__ = ["DATA", "MANIFEST", "done_tasks", "prepare_folder", "read_manifest", "write_task"]

FloatArray = npt.NDArray[np.float64]

MANIFEST = "sweep.json"
"""The file holding a sweep folder's config identity and hash."""

DATA = "data"
"""The folder of a sweep's Parquet files, one per task."""


def _task_file(folder: Path, key: str) -> Path:
    return folder / DATA / f"part-{key}.parquet"


def done_tasks(folder: Path) -> set[str]:
    """The keys of the tasks whose Parquet file exists in ``folder`` (complete by construction)."""
    data = as_path(folder, "folder") / DATA
    if not data.is_dir():
        return set()
    return {p.name[5:-8] for p in data.glob("part-*.parquet")}


def read_manifest(folder: Path) -> dict[str, Any] | None:
    """The folder's manifest (config identity and hash), or ``None`` when there is none.

    Raises:
        InvalidArgumentError: When the manifest exists but is not a sweep's.
    """
    path = as_path(folder, "folder") / MANIFEST
    if not path.exists():
        return None
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InvalidArgumentError(f"{path} is unreadable; not a sweep folder") from None
    if not isinstance(manifest, dict) or "config_hash" not in manifest:
        raise InvalidArgumentError(f"{path} is not a sweep manifest")
    return manifest


def _write_atomic(path: Path, write: Any) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _no_result(folder: Path) -> bool:
    """Whether ``folder`` holds a manifest and nothing else (an empty or stale data folder)."""
    data = folder / DATA
    others = {p.name for p in folder.iterdir()} - {MANIFEST, DATA}
    return not others and (not data.exists() or (data.is_dir() and not any(
        not p.name.endswith(".tmp") for p in data.iterdir())))  # fmt: skip


def _clear_empty_sweep(folder: Path) -> None:
    """Remove the manifest and the data folder of a sweep that finished no task."""
    (folder / MANIFEST).unlink()
    if (folder / DATA).is_dir():
        shutil.rmtree(folder / DATA)


def prepare_folder(config: SweepConfig, tasks: list[TaskSpec]) -> Path:
    """Check the results folder, then create it and its manifest if new.

    Every check runs before anything is written, so a refused folder is left untouched. A
    folder holding only the manifest of a sweep that finished no task holds no results:
    another config may take it (the manifest is replaced), so a failed first run does not
    block its folder.

    Returns:
        The folder.

    Raises:
        InvalidArgumentError: When the folder holds a different sweep's results (its stored
            config hash differs and a task of it is done), or files that are not a sweep's, or
            is not a folder.
    """
    check_instance(config, SweepConfig, "config")
    folder = config.folder
    digest = config.config_hash
    if folder.exists() and not folder.is_dir():
        raise InvalidArgumentError(f"output {str(folder)!r} exists and is not a folder")
    manifest = read_manifest(folder) if folder.exists() else None
    if manifest is not None and manifest["config_hash"] != digest and _no_result(folder):
        manifest = None  # another sweep's folder with no result yet: take it over
        _clear_empty_sweep(folder)
    if manifest is not None and manifest["config_hash"] != digest:
        raise InvalidArgumentError(
            f"output {str(folder)!r} holds a different sweep's results (config hash "
            f"{str(manifest['config_hash'])[:12]}…, this config {digest[:12]}…); "
            "choose another output folder"
        )
    if manifest is None and folder.exists() and any(folder.iterdir()):
        raise InvalidArgumentError(
            f"output {str(folder)!r} is not empty and holds no sweep; choose another folder"
        )
    (folder / DATA).mkdir(parents=True, exist_ok=True)
    if manifest is None:
        record = {
            "config_hash": digest,
            "config": config.identity(),
            "factors": list(FACTORS),
            "tasks": len(tasks),
            "rows": config.cells * config.tuples,
            "version": __version__,
        }
        _write_atomic(
            folder / MANIFEST,
            lambda p: p.write_text(
                json.dumps(record, indent=2, allow_nan=False) + "\n", encoding="utf-8"
            ),
        )
    for stale in (folder / DATA).glob(".*.tmp"):  # a client killed mid-write
        stale.unlink()
    return folder


def write_task(folder: Path, spec: TaskSpec, cols: Columns) -> int:
    """Write one task's rows as its Parquet file, atomically; return the number of rows."""
    pa = importlib.import_module("pyarrow")
    pq = importlib.import_module("pyarrow.parquet")
    table = pa.table({name: pa.array(v) for name, v in cols.items()})
    _write_atomic(_task_file(folder, spec.key), lambda p: pq.write_table(table, p))
    return int(table.num_rows)


# --------------------------------------------------------------------------------------------
# progress
