"""End-to-end time of ``csmisspec reproduce`` in a fresh process, figures included.

Run: .venv/bin/python benchmarks/bench_reproduce.py
Three runs, each a new interpreter (start-up and imports counted): the paper configuration
alone (6 tuples per class and world, no large run, no exact mode), the default run (adds the
10,000-tuples-per-class large run and exact mode n = 8), and the default run with exact mode
n = 10 (about a million ordered pairs per world). The targets: the paper configuration end to
end, figures included, in ≤ 10 s; the default run (10,000 tuples per class) in ≤ 10 s and
≤ 300 MB peak memory (issue 15).
Prints the wall time, the peak resident memory of the child process and the per-stage timings
that the run records in ``metadata.json``.
"""

from __future__ import annotations

import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RUNS = {
    "paper configuration (6 per class, figures)": ["--samples", "0", "--exact-n", "0"],
    "default (adds the 10,000-per-class large run, exact n = 8)": [],
    "default with exact n = 10": ["--exact-n", "10"],
}


def main() -> None:
    exe = shutil.which("csmisspec", path=str(Path(sys.executable).parent))
    command = [exe] if exe else [sys.executable, "-m", "csmisspec_theory.cli"]
    for label, args in RUNS.items():
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "results"
            start = time.perf_counter()
            subprocess.run([*command, "reproduce", "--out", str(out), *args], check=True,
                           stdout=subprocess.DEVNULL)  # fmt: skip
            wall = time.perf_counter() - start
            stages = json.loads((out / "metadata.json").read_text())["timings_seconds"]
        # ru_maxrss of the children: the largest peak among the runs so far (KiB on Linux),
        # so the runs go from the smallest to the largest.
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        detail = ", ".join(f"{name} {sec:.2f}" for name, sec in stages.items() if name != "total")
        print(f"{label}: {wall:.2f} s wall in a fresh process, peak memory {peak:.0f} MB")
        print(f"    stages (s): {detail}")


if __name__ == "__main__":
    main()
