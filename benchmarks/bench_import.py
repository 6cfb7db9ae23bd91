"""Cold import time of ``import csmisspec_theory`` and the size of a core install (issue 10).

Each timing is a fresh interpreter (``python -c``) that measures its own ``import`` with
``time.perf_counter`` (and its CPU time, ``time.process_time``: steadier on a shared
machine); the figures printed are the median and the best of the runs, beside
``import numpy`` alone (the floor: the package needs it), and the package's cost over numpy's
(target: at most 150 ms; issue 24). It also names any heavy library (networkx, matplotlib, …)
that the import loaded: there should be none. The size is the ``site-packages`` of a fresh virtual
environment holding the core wheel and its dependencies (numpy, networkx) only, pip and
setuptools excluded.

Usage: ``python benchmarks/bench_import.py [--runs N] [--size]`` (``--size`` builds the wheel
and a throwaway venv: about a minute).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def import_ms(module: str, python: str, runs: int) -> tuple[list[float], list[float]]:
    """The wall and CPU times of ``import module`` in ``runs`` fresh interpreters (ms)."""
    code = (
        "import time; t, c = time.perf_counter(), time.process_time(); import "
        + module
        + "; print((time.perf_counter() - t) * 1000, (time.process_time() - c) * 1000)"
    )
    walls, cpus = [], []
    for _ in range(runs):
        out = subprocess.run([python, "-c", code], capture_output=True, text=True, check=True)
        wall, cpu = out.stdout.split()
        walls.append(float(wall))
        cpus.append(float(cpu))
    return walls, cpus


HEAVY = (
    "networkx",
    "matplotlib",
    "sympy",
    "hypothesis",
    "click",
    "rich",
    "pandas",
    "dask",
    "numba",
)


def heavy_loaded(python: str) -> list[str]:
    """The heavy libraries in ``sys.modules`` after ``import csmisspec_theory``."""
    code = f"import sys, csmisspec_theory; print(*[m for m in {HEAVY!r} if m in sys.modules])"
    done = subprocess.run([python, "-c", code], capture_output=True, text=True, check=True)
    return done.stdout.split()


def core_install_mb() -> tuple[float, list[str]]:
    with tempfile.TemporaryDirectory() as tmp:
        venv = Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet"]
        subprocess.run([*pip, str(ROOT)], check=True)
        site = next((venv / "lib").glob("python*/site-packages"))
        skip = ("pip", "setuptools", "pkg_resources", "_distutils_hack", "distutils-precedence")
        size = sum(
            f.stat().st_size
            for f in site.rglob("*")
            if f.is_file() and not f.relative_to(site).parts[0].startswith(skip)
        )
        tops = sorted({p.name for p in site.iterdir() if not p.name.startswith(skip)})
        return size / 2**20, tops


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument("--size", action="store_true", help="also measure a core install's size")
    args = parser.parse_args()
    python = sys.executable
    numpy_ms, numpy_cpu = import_ms("numpy", python, args.runs)
    package_ms, package_cpu = import_ms("csmisspec_theory", python, args.runs)
    median = statistics.median
    for name, ms, cpu in (
        ("numpy", numpy_ms, numpy_cpu),
        ("csmisspec_theory", package_ms, package_cpu),
    ):
        print(
            f"import {name + ':':18} {median(ms):6.1f} ms median, {min(ms):6.1f} ms best, "
            f"{median(cpu):6.1f} ms CPU ({args.runs} fresh processes)"
        )
    over, best = median(package_ms) - median(numpy_ms), min(package_ms) - min(numpy_ms)
    over_cpu = median(package_cpu) - median(numpy_cpu)
    print(
        f"over numpy's own:        {over:6.1f} ms median, {best:6.1f} ms best, {over_cpu:6.1f} ms "
        "CPU (target: ≤ 150 ms; on a shared machine the CPU time is the steadier figure)"
    )
    print("heavy libraries loaded: ", ", ".join(heavy_loaded(python)) or "none")
    if args.size:
        mb, tops = core_install_mb()
        print(f"core install: {mb:.0f} MB of site-packages (target: under 120 MB)")
        print("  holds:", ", ".join(tops))


if __name__ == "__main__":
    main()
