"""Sweep throughput on dask.distributed: 1 and 2 workers against the single-process kernel.

Run: .venv/bin/python benchmarks/bench_sweep.py [--tuples-per-task 4000] [--worlds 4] [--repeat 2]

Prints evaluations (tuples drawn and evaluated) per second of

* the single-process batched kernel: :func:`csmisspec_theory.sweeps.compute_task` over the same
  tasks in a loop, no dask, no files;
* the in-process sweep (``workers=0``: the kernel plus the Parquet writes);
* a local cluster of 1 and of 2 single-threaded worker processes (cluster start-up and the
  workers' warm-up, imports and world setups, excluded: a long sweep pays them once),

with efficiency = speed-up over the kernel / workers, and the scheduling overhead per task
(a sweep of one-tuple tasks on one worker: wall time per task minus the kernel's own time).
The numbers depend on the machine and on whatever else runs on it: print them beside a note
of the load (``os.getloadavg``).
"""

from __future__ import annotations

import os

# One BLAS thread in this process, as dask gives its workers: the kernel is single-threaded too.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import importlib  # noqa: E402
import logging  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from csmisspec_theory.sweeps import (  # noqa: E402
    SweepConfig,
    TaskSpec,
    compute_task,
    plan_tasks,
    run_sweep,
)


def config(out: Path, tuples_per_task: int, worlds: int) -> SweepConfig:
    """One task per cell: the first ``worlds`` paper worlds × classes A1 A3 B2 B3."""
    return SweepConfig(
        worlds=tuple(range(worlds)),
        classes=("A1", "A3", "B2", "B3"),
        betas=(1.0,),
        ks=(72,),
        tuples=tuples_per_task,
        tuples_per_task=tuples_per_task,
        output=str(out),
    )


def warm(specs: list[TaskSpec]) -> None:
    """Run one-tuple versions of the tasks (on a worker: builds its caches)."""
    for s in specs:
        compute_task(s)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tuples-per-task", type=int, default=4000)
    p.add_argument("--worlds", type=int, default=4, choices=[1, 2, 3, 4], help="4 tasks each")
    p.add_argument("--repeat", type=int, default=2, help="runs of each line (the best is shown)")
    args = p.parse_args()
    distributed = importlib.import_module("distributed")
    Client, LocalCluster = distributed.Client, distributed.LocalCluster

    tmp = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    cfg = config(tmp / "k", args.tuples_per_task, args.worlds)
    specs = plan_tasks(cfg)
    n_evals = sum(s.count for s in specs)
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
          "(a shared machine: other jobs may run at the same time)")  # fmt: skip
    print(f"{len(specs)} tasks of {args.tuples_per_task} tuples, K = 72, {n_evals} evaluations")

    best = float("inf")
    for _ in range(args.repeat + 1):  # the first round also builds the world setups (cached)
        per_task = []
        t = time.perf_counter()
        for s in specs:
            t1 = time.perf_counter()
            compute_task(s)
            per_task.append(time.perf_counter() - t1)
        best = min(best, time.perf_counter() - t)
    kernel = n_evals / best
    print(f"task duration: {min(per_task):.2f}-{max(per_task):.2f} s; best of {args.repeat} "
          "runs for each line")  # fmt: skip
    print(f"{'run':28} {'evals/s':>10} {'speed-up':>9} {'efficiency':>10}")
    print(f"{'single-process kernel':28} {kernel:10.0f} {1.0:9.2f} {1.0:10.2f}")
    r = max(
        run.rows / run.seconds
        for run in (
            run_sweep(config(tmp / f"ip{i}", args.tuples_per_task, args.worlds), workers=0,
                      progress="none")
            for i in range(args.repeat)
        )
    )  # fmt: skip
    print(f"{'in-process sweep (0 workers)':28} {r:10.0f} {r / kernel:9.2f} {r / kernel:10.2f}")
    overhead_line = ""
    for n in (1, 2):
        with (
            LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                         dashboard_address=None, silence_logs=logging.ERROR) as lc,
            Client(lc) as client,
        ):  # fmt: skip
            # Warm every worker (imports, world setups) as a long sweep's first tasks would.
            client.run(warm, [dataclasses.replace(s, count=1) for s in specs])
            rate = max(
                run.rows / run.seconds
                for run in (
                    run_sweep(config(tmp / f"w{n}-{i}", args.tuples_per_task, args.worlds),
                              client=client, progress="none")
                    for i in range(args.repeat)
                )
            )  # fmt: skip
            label = f"local cluster, {n} worker{'s' if n > 1 else ''}"
            print(f"{label:28} {rate:10.0f} {rate / kernel:9.2f} {rate / kernel / n:10.2f}")
            if n == 1:
                tiny = SweepConfig(worlds=(0,), classes=("A3",), ks=(72,), tuples=200,
                                   tuples_per_task=1, output=str(tmp / "tiny"))  # fmt: skip
                tiny_specs = plan_tasks(tiny)
                t = time.perf_counter()
                for s in tiny_specs:
                    compute_task(s)
                kernel_per_task = (time.perf_counter() - t) / len(tiny_specs)
                run = run_sweep(tiny, client=client, progress="none")
                overhead = run.seconds / run.computed - kernel_per_task
                overhead_line = (
                    f"scheduling overhead per task (200 one-tuple tasks, 1 worker, Parquet "
                    f"write included): {1e3 * overhead:.1f} ms (kernel {1e3 * kernel_per_task:.1f}"
                    " ms a task)"
                )
    print(overhead_line)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
