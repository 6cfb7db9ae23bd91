"""Run a sweep: tasks over the grid, on dask.distributed, into a resumable Parquet dataset.

A *task* is one chunk of one cell: ``count`` tuples of the cell's class, drawn and evaluated in
one batched call (:func:`compute_task`: one :func:`~csmisspec_theory.core.sampling.sample_tuples`
and one :func:`~csmisspec_theory.feedback.demonstration.evaluate_paper_setting`, so every
tuple goes through :func:`~csmisspec_theory.core.pipeline.evaluate`).

**Determinism.** A task's generator is ``numpy.random.SeedSequence`` keyed by the factors that
decide its draw (world, class, K, seed) and its chunk index; nothing else (not the worker, not
the order, not the rest of the grid) enters, so the rows do not depend on the worker count, the
order tasks finish or which other cells the grid holds. β and β_H do not enter the key: cells
that differ only in them evaluate the *same* tuples (common random numbers). Tuples are
distinct within a task; two tasks of a cell are independent draws and may share a tuple.

**Storage.** ``FOLDER/sweep.json`` holds the config's identity and hash; ``FOLDER/data/`` holds
one Parquet file per task, ``part-<task key>.parquet``, written by the client to a temporary file
and moved into place with ``os.replace`` (atomic); ``FOLDER/records/<task key>.json`` records
what the file must be (rows, columns, size, SHA-256), written before the move. A rerun verifies
every file against its record, recomputes the damaged ones (truncated, emptied, corrupted,
replaced, unrecorded: each named with its reason) and the missing ones, and as each task has one
file a row is never duplicated. The workers only compute and return arrays: they need no access
to the folder.

**One client a folder.** A run holds the folder's lock (``FOLDER/.sweep.lock``, ``flock``) from
before the manifest is read to its end; a second client on the same folder is refused at once
with an error naming the holder. The lock dies with its process (even ``kill -9``).

**Failures.** A worker that dies mid-task loses the task; the scheduler reruns it on another
worker (dask's ``distributed.scheduler.allowed-failures``), so it costs a retry, not data. A
client that dies loses at most the tasks in flight; rerunning finishes the sweep.
"""

from __future__ import annotations

import contextlib
import gc
import importlib
import logging
import os
import socket
import sys
import time
from collections.abc import Generator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TextIO

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, require
from csmisspec_theory.sweeps.config import SweepConfig
from csmisspec_theory.sweeps.storage import (
    DATA,
    check_folder,
    lock_folder,
    mark_recorded,
    prepare_folder,
    read_manifest,
    scan_tasks,
    write_task,
)
from csmisspec_theory.sweeps.tasks import TaskSpec, compute_task, plan_tasks
from csmisspec_theory.validation import check_instance, check_method, check_real

__all__ = ["SweepRun", "run_sweep"]

FloatArray = npt.NDArray[np.float64]
Columns = dict[str, npt.NDArray[Any]]
Progress = Literal["auto", "bar", "lines", "none"]

_PREFIX = "csmisspec-sweep-"


class _Reporter:
    """A rich progress bar on a terminal, else one line every ``every`` seconds."""

    def __init__(self, total: int, done: int, mode: Progress, stream: TextIO, every: float):
        self.total, self.done, self.stream, self.every = total, done, stream, every
        self.t0 = self.last = time.monotonic()
        self.first = done
        if mode == "auto":
            mode = "bar" if stream.isatty() else "lines"
        self.mode = mode
        self._bar: Any = None
        if mode == "bar":
            from rich.console import Console
            from rich.progress import Progress as RichProgress

            self._bar = RichProgress(console=Console(file=stream), transient=False)
            self._bar.start()
            self._task = self._bar.add_task("sweep", total=total, completed=done)

    def line(self) -> str:
        elapsed = time.monotonic() - self.t0
        rate = (self.done - self.first) / elapsed if elapsed > 0 else 0.0
        pct = 100.0 * self.done / self.total if self.total else 100.0
        left = f", ~{(self.total - self.done) / rate:.0f} s left" if rate > 0 else ""
        return f"sweep: {self.done}/{self.total} tasks ({pct:.0f}%), {elapsed:.1f} s elapsed{left}"

    def advance(self) -> None:
        self.done += 1
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done)
        elif self.mode == "lines" and time.monotonic() - self.last >= self.every:
            self.last = time.monotonic()
            print(self.line(), file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
        elif self.mode == "lines":
            print(self.line(), file=self.stream, flush=True)


# --------------------------------------------------------------------------------------------
# the run


@dataclass(frozen=True)
class SweepRun:
    """What one call of :func:`run_sweep` did.

    Attributes:
        folder: The results folder.
        total: Tasks in the sweep.
        skipped: Tasks already done before this call (their files exist and match their
            records).
        computed: Tasks computed and written by this call (the damaged ones first).
        remaining: Tasks still missing after this call (non-zero after a ``max_tasks`` stop).
        rows: Rows written by this call.
        seconds: Wall time of the computation (after the folder is checked and a local
            cluster, if one is started, is up).
        damaged: The tasks whose files failed verification when this call started, as
            ``(key, reason)`` pairs in plan order: they were recomputed (unless ``max_tasks``
            stopped the call first; then they count in ``remaining``).
    """

    folder: Path
    total: int
    skipped: int
    computed: int
    remaining: int
    rows: int
    seconds: float
    damaged: tuple[tuple[str, str], ...] = ()

    @property
    def complete(self) -> bool:
        """Whether every task of the sweep has its file."""
        return self.remaining == 0


_SHOWN = 5


def damage_lines(damaged: tuple[tuple[str, str], ...]) -> list[str]:
    """Lines naming the damaged task files and why (the first few, then a count)."""
    if not damaged:
        return []
    lines = [f"sweep: {len(damaged)} task file(s) failed verification and are recomputed:"]
    lines += [f"  {DATA}/part-{key}.parquet: {why}" for key, why in damaged[:_SHOWN]]
    if len(damaged) > _SHOWN:
        lines.append(f"  … and {len(damaged) - _SHOWN} more")
    return lines


def _in_process(todo: list[TaskSpec]) -> Generator[tuple[TaskSpec, Columns], None, None]:
    for spec in todo:
        yield spec, compute_task(spec)


def _on_client(
    client: Any, todo: list[TaskSpec]
) -> Generator[tuple[TaskSpec, Columns], None, None]:
    """Submit through a bounded window (a few tasks per thread in flight) and yield results."""
    as_completed = importlib.import_module("distributed").as_completed
    nthreads = max(1, sum(client.nthreads().values()))
    window = max(4, 3 * nthreads)
    queue = iter(todo)
    by_key: dict[str, TaskSpec] = {}
    futures: dict[str, Any] = {}

    def submit() -> Any | None:
        spec = next(queue, None)
        if spec is None:
            return None
        by_key[spec.key] = spec
        fut = client.submit(compute_task, spec, key=f"{_PREFIX}{spec.key}", pure=False)
        futures[spec.key] = fut
        return fut

    first = [f for f in (submit() for _ in range(window)) if f is not None]
    pending = as_completed(first)
    try:
        for fut in pending:
            cols = fut.result()  # a task's own error is raised here, as itself
            key = str(fut.key).removeprefix(_PREFIX)
            spec = by_key.pop(key)
            futures.pop(key)
            nxt = submit()
            if nxt is not None:
                pending.add(nxt)
            fut.release()
            yield spec, cols
    finally:  # stopped early (an error, or the caller stopped iterating): drop the rest
        if futures:
            client.cancel(list(futures.values()))


def run_sweep(
    config: SweepConfig,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    client: Any = None,
    max_tasks: int | None = None,
    progress: Progress = "auto",
    stream: TextIO | None = None,
    report_every: float = 10.0,
) -> SweepRun:
    """Run (or resume) a sweep, writing one Parquet file per task into ``config.folder``.

    Args:
        config: The sweep.
        scheduler: A dask scheduler's address (``tcp://host:8786``): run on that cluster.
        workers: With no scheduler: ``0`` runs every task in this process, one after another
            (no dask); ``n ≥ 1`` starts a local cluster of ``n`` single-threaded worker
            processes; ``None`` sizes the local cluster to the machine (one worker a core).
        client: An existing ``distributed.Client`` to run on (overrides the two above).
        max_tasks: Compute at most this many of the missing tasks, then stop (the rest is done
            by a later call).
        progress: ``"auto"`` (a bar on a terminal, else lines), ``"bar"``, ``"lines"``,
            ``"none"``.
        stream: Where progress goes (standard error by default).
        report_every: Seconds between progress lines.

    Returns:
        What was skipped, computed and is left.

    Raises:
        InvalidArgumentError: For a folder holding another sweep, or in use by another client
            (its lock is held), bad options, or a lava file that cannot be read (nothing is
            written); or a folder that cannot be written (read-only, full, over the file-size
            limit: the message names the folder).
        InvalidTypeError: For a ``config`` that is not a :class:`SweepConfig`, a ``stream``
            without ``write``, or a ``client`` that is not a ``distributed.Client``.
        MissingExtraError: When pyarrow, or distributed for a cluster run, is not installed.

    Every argument is checked before the folder is touched, so a refused call writes nothing.
    A run that fails later keeps its manifest and finished tasks (rerun to resume); a folder
    whose run finished no task yet may be taken by another config.

    Examples:
        >>> import tempfile
        >>> from csmisspec_theory.sweeps import SweepConfig, run_sweep
        >>> with tempfile.TemporaryDirectory() as d:
        ...     c = SweepConfig(worlds=(0,), classes=("A1", "B3"), ks=(8,), tuples=5,
        ...                     output=d + "/out")
        ...     first = run_sweep(c, workers=0, progress="none")
        ...     again = run_sweep(c, workers=0, progress="none")
        >>> (first.computed, first.rows), (again.skipped, again.computed)
        ((2, 10), (2, 0))
    """
    require("pyarrow", "sweep", "sweeps")
    check_instance(config, SweepConfig, "config")
    if not isinstance(progress, str) or progress not in ("auto", "bar", "lines", "none"):
        raise InvalidArgumentError(
            f"progress must be 'auto', 'bar', 'lines' or 'none', got {progress!r}"
        )
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 0):  # fmt: skip
        raise InvalidArgumentError(f"workers must be an integer ≥ 0, got {workers!r}")
    if max_tasks is not None and (isinstance(max_tasks, bool) or not isinstance(max_tasks, int)
                                  or max_tasks < 0):  # fmt: skip
        raise InvalidArgumentError(f"max_tasks must be an integer ≥ 0, got {max_tasks!r}")
    if scheduler is not None and workers is not None:
        raise InvalidArgumentError("give a scheduler address or a worker count, not both")
    if scheduler is not None and not isinstance(scheduler, str):
        raise InvalidTypeError(f"scheduler must be an address string, got {scheduler!r:.60}")
    if stream is not None:
        check_method(stream, "stream", "write", "flush")
    report_every = check_real(report_every, "report_every", low=0.0, allow_inf=True)
    distributed_run = client is not None or scheduler is not None or workers != 0
    if distributed_run:
        require("distributed", "sweep", "sweeps")
    if client is not None:
        check_instance(client, importlib.import_module("distributed").Client, "client")
    tasks = plan_tasks(config)
    with contextlib.ExitStack() as stack:
        # A given client or scheduler is connected first: a bad address touches no folder.
        remote = None
        if client is not None or scheduler is not None:
            remote = stack.enter_context(_client(client, scheduler, workers))
        check_folder(config)  # refuses a folder untouched
        stack.enter_context(lock_folder(config.folder))
        folder = prepare_folder(config, tasks)
        return _run(config, tasks, folder, stack, remote, workers, max_tasks,
                    progress, stream, report_every)  # fmt: skip


def _run(
    config: SweepConfig,
    tasks: list[TaskSpec],
    folder: Path,
    stack: contextlib.ExitStack,
    remote: Any,
    workers: int | None,
    max_tasks: int | None,
    progress: Progress,
    stream: TextIO | None,
    report_every: float,
) -> SweepRun:
    """The run in a prepared folder, on ``remote`` (a client) or a local cluster or in-process.

    ``stack`` owns the client and the stream of results: leaving it cancels what is in flight,
    then closes a cluster this call started.
    """
    manifest = read_manifest(folder)
    legacy = manifest is not None and manifest.get("integrity") != 1  # before records existed
    done, damaged, adopted = scan_tasks(folder, tasks, adopt=legacy)
    if legacy:
        mark_recorded(folder)
    skipped = len(done)
    todo = [t for t in tasks if t.key in damaged]  # repairs first
    todo += [t for t in tasks if t.key not in done and t.key not in damaged]
    if max_tasks is not None:
        todo = todo[:max_tasks]
    out = stream if stream is not None else sys.stderr
    found = tuple((t.key, damaged[t.key]) for t in tasks if t.key in damaged)
    if progress != "none":
        if adopted:
            print(f"sweep: {len(adopted)} task file(s) of an older version without records "
                  "verified by their rows and recorded", file=out, flush=True)  # fmt: skip
        for line in damage_lines(found):
            print(line, file=out, flush=True)
    computed = rows = 0
    if remote is not None and todo:
        results = _on_client(remote, todo)
    elif workers != 0 and todo:
        results = _on_client(stack.enter_context(_client(None, None, workers)), todo)
    else:
        results = _in_process(todo)
    stack.enter_context(contextlib.closing(results))  # cancels what is in flight on exit
    reporter = _Reporter(len(tasks), skipped, progress, out, report_every)
    t0 = time.perf_counter()  # after a local cluster has started
    try:
        for spec, cols in results:
            rows += write_task(folder, spec, cols)
            computed += 1
            reporter.advance()
    finally:
        reporter.close()
    seconds = time.perf_counter() - t0
    remaining = len(tasks) - skipped - computed
    return SweepRun(folder, len(tasks), skipped, computed, remaining, rows, seconds, found)


def _unreachable(address: str) -> str | None:
    """Why a TCP scheduler address cannot be reached (``None``: it answers, or is not TCP)."""
    comm = importlib.import_module("distributed.comm")
    try:
        scheme, location = comm.parse_address(address)
        if scheme != "tcp":
            return None
        host, port = comm.parse_host_port(location)
    except (ValueError, TypeError) as exc:
        return f"not a scheduler address ({exc})"
    try:
        with socket.create_connection((host, port), timeout=10):
            return None
    except OSError as exc:
        return exc.strerror or str(exc)


class _client:  # noqa: N801 - a context manager used like a function
    """The distributed client to run on: the given one, a scheduler's, or a local cluster's."""

    def __init__(self, client: Any, scheduler: str | None, workers: int | None) -> None:
        self.given, self.scheduler, self.workers = client, scheduler, workers
        self.owned: list[Any] = []

    def __enter__(self) -> Any:
        if self.given is not None:
            return self.given
        distributed = importlib.import_module("distributed")
        Client, LocalCluster = distributed.Client, distributed.LocalCluster
        if self.scheduler is not None:
            # Reach the address before a Client exists: a Client whose __init__ fails is left to
            # the garbage collector, and its __del__ can then deadlock another Client's start
            # (distributed's LoopRunner lock; seen in the fuzz suite).
            problem = _unreachable(self.scheduler)
            if problem is None:
                try:
                    c = Client(self.scheduler, timeout="10s")
                except (OSError, ValueError) as exc:  # refused after the handshake
                    problem = str(exc)
                else:
                    self.owned.append(c)
                    return c
            gc.collect()  # a half-made Client is closed here, while no other one starts
            raise InvalidArgumentError(
                f"cannot reach the dask scheduler at {self.scheduler!r}: {problem}"
            )
        n = self.workers if self.workers is not None else (os.cpu_count() or 1)
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.CRITICAL,  # a task's error is reported once, by the client
        )
        self.owned.append(cluster)
        c = Client(cluster)
        self.owned.append(c)
        return c

    def __exit__(self, *exc: object) -> None:
        for obj in reversed(self.owned):
            obj.close()
