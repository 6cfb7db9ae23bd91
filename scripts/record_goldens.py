"""Record the reproduction's outputs as the committed goldens of ``tests/test_golden.py``.

Usage: ``.venv/bin/python scripts/record_goldens.py`` (after a change that moves the numbers
on purpose: the commit that runs it says which numbers changed and why). It runs
``reproduce()`` with figures off in the default configuration and the ``--smoke`` preset and
writes every CSV, Markdown and JSON output but ``metadata.json`` into ``tests/goldens/default``
and ``tests/goldens/smoke``; files over 1 MB are stored xz-compressed (``.csv.xz``), which
:func:`csmisspec_theory.reproduction.compare.compare_folders` reads directly.
"""

from __future__ import annotations

import dataclasses
import lzma
import shutil
import sys
import tempfile
from pathlib import Path

from csmisspec_theory import ReproductionConfig, reproduce
from csmisspec_theory.reproduction.compare import COMPARED_SUFFIXES

GOLDENS = Path(__file__).resolve().parent.parent / "tests" / "goldens"
COMPRESS_OVER = 1_000_000


def record(name: str, config: ReproductionConfig) -> None:
    """Run ``config`` with figures off and store its text outputs as ``tests/goldens/NAME``."""
    target = GOLDENS / name
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "results"
        reproduce(dataclasses.replace(config, figures=False), out)
        if target.exists():
            shutil.rmtree(target)
        target.mkdir(parents=True)
        for path in sorted(out.iterdir()):
            if path.suffix not in COMPARED_SUFFIXES or path.name == "metadata.json":
                continue
            data = path.read_bytes()
            if len(data) > COMPRESS_OVER:
                (target / f"{path.name}.xz").write_bytes(lzma.compress(data, preset=9))
            else:
                (target / path.name).write_bytes(data)
    print(f"recorded {target}")


def main() -> int:
    """Record both goldens."""
    record("default", ReproductionConfig())
    record("smoke", ReproductionConfig.smoke())
    return 0


if __name__ == "__main__":
    sys.exit(main())
