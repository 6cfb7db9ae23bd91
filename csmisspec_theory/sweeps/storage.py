"""A sweep's storage: the manifest, task files with integrity records, the folder's lock.

A folder holds ``sweep.json`` (the manifest: the config's identity and hash), ``data/`` (one
Parquet file per task, ``part-<key>.parquet``), ``records/`` (one JSON record per task file:
its row count, columns, size and SHA-256, written *before* the file is moved into place) and
``.sweep.lock`` (held by the one client writing into the folder).

A task counts as done only when its file's bytes match its record: a file truncated, emptied,
bit-flipped, replaced (by random bytes or a Parquet table of another schema) or without a
record is *damaged*, and a resumed run recomputes it (:func:`scan_tasks`); a report refuses it
by name (:func:`check_task`).
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import importlib
import importlib.util
import json
import os
import shutil
import socket
import uuid
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.sweeps.config import FACTORS, SweepConfig
from csmisspec_theory.sweeps.tasks import Columns, TaskSpec
from csmisspec_theory.validation import as_path, check_instance
from csmisspec_theory.version import __version__

__all__ = [
    "DATA",
    "LOCK",
    "MANIFEST",
    "RECORDS",
    "check_folder",
    "check_task",
    "done_tasks",
    "lock_folder",
    "mark_recorded",
    "prepare_folder",
    "read_manifest",
    "scan_tasks",
    "write_task",
]

FloatArray = npt.NDArray[np.float64]

MANIFEST = "sweep.json"
"""The file holding a sweep folder's config identity and hash."""

DATA = "data"
"""The folder of a sweep's Parquet files, one per task."""

RECORDS = "records"
"""The folder of the task files' integrity records (``<key>.json``: rows, columns, size,
SHA-256)."""

LOCK = ".sweep.lock"
"""The lock file a running client holds (``flock``), naming its process."""

_CHUNK = 1 << 20


def _task_file(folder: Path, key: str) -> Path:
    return folder / DATA / f"part-{key}.parquet"


def _record_file(folder: Path, key: str) -> Path:
    return folder / RECORDS / f"{key}.json"


def _part_keys(folder: Path) -> list[str]:
    data = folder / DATA
    if not data.is_dir():
        return []
    return sorted(p.name[5:-8] for p in data.glob("part-*.parquet"))


def write_error(folder: Path, exc: OSError) -> InvalidArgumentError:
    """The package's error for a failed write into the sweep ``folder`` (named, not a temp file)."""
    # The system's words for the errno (pyarrow's own message may name its temporary file).
    reason = os.strerror(exc.errno) if exc.errno else (exc.strerror or str(exc))
    hint = ""
    if exc.errno == errno.EFBIG:
        hint = (
            " (a file would exceed the file-size limit, `ulimit -f`: raise it, or lower "
            "sweep.tuples_per_task for smaller task files)"
        )
    elif exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        hint = " (the folder is not writable: choose another output folder)"
    elif exc.errno == errno.ENOSPC:
        hint = " (the disk is full)"
    return InvalidArgumentError(
        f"cannot write the sweep's results into {str(folder)!r}: {reason}{hint}"
    )


def _hash_file(path: Path) -> tuple[int, str]:
    digest = hashlib.sha256()
    size = 0
    with path.open("rb") as fh:
        while block := fh.read(_CHUNK):
            digest.update(block)
            size += len(block)
    return size, digest.hexdigest()


def check_task(folder: str | Path, key: str, rows: int | None = None) -> str | None:
    """Why task ``key``'s file in ``folder`` is not the file that was written, or ``None``.

    Args:
        folder: The sweep's results folder.
        key: The task's key.
        rows: The rows the task must hold (``None``: not checked).

    Returns:
        ``None`` when the file exists and its size and SHA-256 match its record (and the record
        holds ``rows`` rows); else a short reason (``"missing"`` when there is no file).
    """
    root = as_path(folder, "folder")
    part, rec = _task_file(root, key), _record_file(root, key)
    if not part.is_file():
        return "missing"
    try:
        record = json.loads(rec.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return (
            "no record of its write (not written by this sweep, or by a version before "
            "records: run the sweep once to verify and record its files)"
        )
    except (OSError, ValueError):
        return "its record is unreadable"
    if not (isinstance(record, dict) and record.get("task") == key
            and all(isinstance(record.get(f), int) for f in ("rows", "bytes"))
            and isinstance(record.get("sha256"), str)):  # fmt: skip
        return "its record is not a task record"
    size, digest = _hash_file(part)
    if size != record["bytes"]:
        return f"{size} bytes where {record['bytes']} were written (truncated or replaced)"
    if digest != record["sha256"]:
        return "its checksum differs from the one written (corrupted or replaced)"
    if rows is not None and record["rows"] != rows:
        return f"it holds {record['rows']} rows where the task has {rows}"
    return None


def scan_tasks(
    folder: Path, tasks: Iterable[TaskSpec], *, adopt: bool = False
) -> tuple[set[str], dict[str, str], list[str]]:
    """Verify every task file of ``tasks`` present in ``folder`` against its record.

    Args:
        folder: The results folder.
        tasks: The sweep's tasks.
        adopt: Whether a file *without* a record is checked by its content instead (a folder
            written before records existed): readable, the task's row count, its key in every
            row, its ``tuple_id`` range and the factor columns; one that passes gets a record.

    Returns:
        The keys of the tasks done (file as recorded, with the task's row count); the damaged
        ones, key → why (a file exists but is not the one written); the keys adopted.
    """
    done: set[str] = set()
    damaged: dict[str, str] = {}
    adopted: list[str] = []
    present = set(_part_keys(folder))
    for spec in tasks:
        if spec.key not in present:
            continue
        reason = check_task(folder, spec.key, spec.count)
        if adopt and reason is not None and not _record_file(folder, spec.key).exists():
            reason = _adopt(folder, spec)
            if reason is None:
                adopted.append(spec.key)
        if reason is None:
            done.add(spec.key)
        else:
            damaged[spec.key] = reason
    return done, damaged, adopted


def _adopt(folder: Path, spec: TaskSpec) -> str | None:
    """Check an unrecorded (older) task file by its content; record it if sound, else why not."""
    pa = importlib.import_module("pyarrow")
    pq = importlib.import_module("pyarrow.parquet")
    part = _task_file(folder, spec.key)
    try:
        table = pq.read_table(part)
    except (pa.ArrowException, OSError):
        return "an unrecorded file that is not a readable Parquet table"
    names = set(table.column_names)
    # a file from before the setting factor lacks its column (its rows are the paper setting)
    if not {"task", "tuple_id", *FACTORS} - {"setting"} <= names:
        return "an unrecorded file without a task's columns"
    ids = np.asarray(table.column("tuple_id").to_numpy(zero_copy_only=False))
    expected = np.arange(spec.start, spec.start + spec.count)
    if (table.num_rows != spec.count or set(table.column("task").to_pylist()) != {spec.key}
            or not np.array_equal(ids, expected)):  # fmt: skip
        return "an unrecorded file whose rows are not the task's"
    _write_record(folder, spec.key, part, table)
    return None


def mark_recorded(folder: Path) -> None:
    """Note in the manifest that every task file of ``folder`` has a record (from now on)."""
    manifest = read_manifest(folder)
    if manifest is None or manifest.get("integrity") == 1:
        return
    manifest["integrity"] = 1
    text = json.dumps(manifest, indent=2, allow_nan=False) + "\n"
    try:
        _write_atomic(folder / MANIFEST, lambda p: p.write_text(text, encoding="utf-8"))
    except OSError as exc:
        raise write_error(folder, exc) from None


def done_tasks(folder: Path) -> set[str]:
    """The keys of the tasks whose Parquet file in ``folder`` matches its integrity record."""
    root = as_path(folder, "folder")
    return {k for k in _part_keys(root) if check_task(root, k) is None}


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


def _write_atomic(path: Path, write: Callable[[Path], Any]) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


_OWN = {MANIFEST, DATA, RECORDS, LOCK}


def _no_result(folder: Path) -> bool:
    """Whether ``folder`` holds a manifest and no task file (an empty or stale data folder)."""
    data = folder / DATA
    others = {p.name for p in folder.iterdir()} - _OWN
    return not others and (not data.exists() or (data.is_dir() and not any(
        not p.name.endswith(".tmp") for p in data.iterdir())))  # fmt: skip


def _clear_empty_sweep(folder: Path) -> None:
    """Remove the manifest, data and records of a sweep that finished no task."""
    (folder / MANIFEST).unlink()
    for sub in (DATA, RECORDS):
        if (folder / sub).is_dir():
            shutil.rmtree(folder / sub)


def check_folder(config: SweepConfig) -> str:
    """Refuse a results folder that cannot take ``config``'s sweep; write nothing.

    Returns:
        The config's hash when the folder may take the sweep.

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
    if manifest is not None and manifest["config_hash"] != digest and not _no_result(folder):
        raise InvalidArgumentError(
            f"output {str(folder)!r} holds a different sweep's results (config hash "
            f"{str(manifest['config_hash'])[:12]}…, this config {digest[:12]}…); "
            "choose another output folder"
        )
    if manifest is None and folder.exists() and any(p.name != LOCK for p in folder.iterdir()):
        raise InvalidArgumentError(
            f"output {str(folder)!r} is not empty and holds no sweep; choose another folder"
        )
    return digest


@contextlib.contextmanager
def lock_folder(folder: Path) -> Iterator[Path]:
    """Hold ``folder``'s lock (``FOLDER/.sweep.lock``, ``flock``) for the block; create it.

    One client at a time writes into a folder: a second one is refused at once, naming the
    process that holds the lock. The lock is the operating system's, so a client that dies
    (even by ``kill -9``) releases it; the file stays behind, harmless. Without ``fcntl``
    (not a POSIX system), or on a file system that refuses locks, the run goes on unlocked:
    do not start two clients on one folder there.

    Raises:
        InvalidArgumentError: When another client holds the lock, or the folder cannot be
            created or written.
    """
    root = as_path(folder, "folder")
    posix = importlib.util.find_spec("fcntl") is not None
    try:
        root.mkdir(parents=True, exist_ok=True)
        fd = os.open(root / LOCK, os.O_RDWR | os.O_CREAT, 0o644) if posix else -1
    except OSError as exc:
        raise write_error(root, exc) from None
    if not posix:
        yield root
        return
    import fcntl

    try:
        locked = True
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 200, 0).decode("utf-8", "replace").strip() or "unknown"
            raise InvalidArgumentError(
                f"output {str(root)!r} is in use by another sweep client ({holder}); wait for "
                "it to finish or stop it, then rerun (one client writes a folder at a time)"
            ) from None
        except OSError:  # a file system without locks (ENOLCK, EOPNOTSUPP): run unlocked
            locked = False
        with contextlib.suppress(OSError):  # the holder's name is informative only
            if locked:
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()}\n".encode(), 0)
        yield root
    finally:
        os.close(fd)  # releases the lock


def prepare_folder(config: SweepConfig, tasks: list[TaskSpec]) -> Path:
    """Check the results folder, then create it and its manifest if new.

    Every check runs before anything is written, so a refused folder is left untouched. A
    folder holding only the manifest of a sweep that finished no task holds no results:
    another config may take it (the manifest is replaced), so a failed first run does not
    block its folder. :func:`~csmisspec_theory.sweeps.run.run_sweep` calls it holding the
    folder's lock (:func:`lock_folder`).

    Returns:
        The folder.

    Raises:
        InvalidArgumentError: When the folder holds a different sweep's results (its stored
            config hash differs and a task of it is done), or files that are not a sweep's, or
            is not a folder, or cannot be written.
    """
    digest = check_folder(config)
    folder = config.folder
    manifest = read_manifest(folder) if folder.exists() else None
    try:
        if manifest is not None and manifest["config_hash"] != digest:
            manifest = None  # another sweep's folder with no result yet: take it over
            _clear_empty_sweep(folder)
        (folder / DATA).mkdir(parents=True, exist_ok=True)
        (folder / RECORDS).mkdir(exist_ok=True)
        if manifest is None:
            record = {
                "config_hash": digest,
                "config": config.identity(),
                "factors": list(FACTORS),
                "tasks": len(tasks),
                "rows": config.cells * config.tuples,
                "version": __version__,
                "integrity": 1,
            }
            text = json.dumps(record, indent=2, allow_nan=False) + "\n"
            _write_atomic(folder / MANIFEST, lambda p: p.write_text(text, encoding="utf-8"))
        for sub in (DATA, RECORDS):  # a client killed mid-write (the lock is ours)
            for stale in (folder / sub).glob(".*.tmp"):
                stale.unlink()
    except OSError as exc:
        raise write_error(folder, exc) from None
    return folder


def _write_record(folder: Path, key: str, path: Path, table: Any) -> None:
    """Write (atomically) the record of task ``key``'s file, whose bytes are at ``path``."""
    size, digest = _hash_file(path)
    record = {
        "task": key,
        "file": _task_file(folder, key).name,
        "rows": int(table.num_rows),
        "columns": list(table.column_names),
        "bytes": size,
        "sha256": digest,
    }
    text = json.dumps(record, indent=1) + "\n"
    _write_atomic(_record_file(folder, key), lambda p: p.write_text(text, encoding="utf-8"))


def write_task(folder: Path, spec: TaskSpec, cols: Columns) -> int:
    """Write one task's rows as its Parquet file, atomically; return the number of rows.

    The file is written to a temporary name and hashed; its record is written (atomically),
    then the file is moved into place. A client killed in between leaves a record without its
    file (the task is missing) or an old file that does not match the new record (damaged):
    either way a rerun recomputes the task.

    Raises:
        InvalidArgumentError: When the folder cannot be written (naming the folder and why).
    """
    pa = importlib.import_module("pyarrow")
    pq = importlib.import_module("pyarrow.parquet")
    table = pa.table({name: pa.array(v) for name, v in cols.items()})
    part = _task_file(folder, spec.key)
    tmp = part.with_name(f".{part.name}.{uuid.uuid4().hex}.tmp")
    try:
        pq.write_table(table, tmp)
        _write_record(folder, spec.key, tmp, table)
        os.replace(tmp, part)
    except OSError as exc:
        raise write_error(folder, exc) from None
    finally:
        if tmp.exists():
            tmp.unlink()
    return int(table.num_rows)
