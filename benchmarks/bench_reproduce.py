"""End-to-end time of ``csmisspec reproduce`` in a fresh process, at every SIMD level of the CPU.

Run: .venv/bin/python benchmarks/bench_reproduce.py [--quick]
Each run is a new interpreter (start-up and imports counted). First three runs with everything
the CPU offers: the paper configuration alone (6 tuples per class and world, no large run, no
exact mode), the default run (adds the 10,000-tuples-per-class large run and exact mode n = 8),
and the default run with exact mode n = 10 (about a million ordered pairs per world); then the
default run with the numpy backend (``CSMISSPEC_DP_BACKEND=numpy``); then the default run again
at each lower level of numpy's SIMD dispatch that the machine has (``NPY_DISABLE_CPU_FEATURES``
set in the child to the features above that level), so a speed that holds only on one CPU
family shows. ``--quick``: the default run only, at each level. The targets: the default run
(10,000 tuples per class) in ≤ 10 s on a 2-core machine at every level (issue 24) and ≤ 300 MB peak
memory (issue 15). Prints the wall time, the child's CPU time (user + system: about what the wall
time is on an idle machine), the peak resident memory of the child process, the backend and the
per-stage timings that the run records in ``metadata.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from csmisspec_theory.simd import baseline_features, dispatched_features, lower_levels

RUNS = {
    "paper configuration (6 per class, figures)": ["--samples", "0", "--exact-n", "0"],
    "default (adds the 10,000-per-class large run, exact n = 8)": [],
    "default with exact n = 10": ["--exact-n", "10"],
}
DEFAULT = "default (adds the 10,000-per-class large run, exact n = 8)"


def simd_levels() -> list[tuple[str, str]]:
    """``(level, NPY_DISABLE_CPU_FEATURES)`` from the best the CPU has down to numpy's baseline.

    The machine's own level first (nothing disabled), then
    :func:`csmisspec_theory.simd.lower_levels`, each named by the level it leaves on top.
    """
    have = dispatched_features()
    names = [*have[::-1], (baseline_features() or ["baseline"])[-1]]  # best first
    return [(names[0], ""), *zip(names[1:], lower_levels(), strict=True)]


def run(
    command: list[str], args: list[str], env: dict[str, str]
) -> tuple[float, float, dict[str, object]]:
    """Wall time, CPU time (user + system) and ``metadata.json`` of one reproduction."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "results"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        done = subprocess.run([*command, "reproduce", "--out", str(out), *args],
                              capture_output=True, text=True, env=env)  # fmt: skip
        if done.returncode:
            sys.exit(f"reproduce failed:\n{done.stderr}")
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        meta: dict[str, object] = json.loads((out / "metadata.json").read_text())
    return wall, cpu, meta


def report(label: str, wall: float, cpu: float, meta: dict[str, object]) -> None:
    # ru_maxrss of the children: the largest peak among the runs so far (KiB on Linux), so the
    # runs go from the smallest to the largest.
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    stages = meta["timings_seconds"]
    assert isinstance(stages, dict)
    detail = ", ".join(f"{name} {sec:.2f}" for name, sec in stages.items() if name != "total")
    backend = meta.get("backend", "?")
    print(
        f"{label}: {wall:.2f} s wall in a fresh process ({cpu:.2f} s CPU, about the wall"
        f" time on an idle machine), peak memory {peak:.0f} MB, backend {backend}"
    )
    print(f"    stages (s): {detail}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the default run at each level only")
    args = parser.parse_args()
    exe = shutil.which("csmisspec", path=str(Path(sys.executable).parent))
    command = [exe] if exe else [sys.executable, "-m", "csmisspec_theory.cli"]
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    levels = simd_levels()
    print(f"numpy {np.__version__}; SIMD levels of this CPU: {', '.join(n for n, _ in levels)}")
    if not args.quick:
        for label, extra in RUNS.items():
            report(f"{label} [{levels[0][0]}]", *run(command, extra, env))
        numpy_env = {**env, "CSMISSPEC_DP_BACKEND": "numpy"}
        report(f"{DEFAULT} [{levels[0][0]}]", *run(command, [], numpy_env))
    for name, disabled in levels[1:] if not args.quick else levels:
        level_env = {**env, "NPY_DISABLE_CPU_FEATURES": disabled} if disabled else env
        report(f"{DEFAULT} [{name}]", *run(command, [], level_env))


if __name__ == "__main__":
    main()
