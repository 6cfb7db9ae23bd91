"""The sensitivity study (issue 27): how each statistic and claim moves with the worlds.

Runs the sweeps of ``docs/examples/sensitivity.toml`` (the lava generator, θ*, the horizon and
the master set, one at a time and jointly) and ``docs/examples/sensitivity_k_beta.toml`` (K × β)
through the sweep engine (resumable: a rerun skips finished tasks), then writes the study's
report (:mod:`csmisspec_theory.reproduction.sensitivity_report`): ``study.csv`` (every statistic,
verdict and distance per setting), ``study.md`` and ``fig_sensitivity_*.png``.

    python experiments/sensitivity.py [--out results/sensitivity] [--workers N] [--smoke]
        [--no-figures]

``--smoke`` runs ``docs/examples/sensitivity_smoke.toml`` instead (seconds).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import sys
from pathlib import Path

from csmisspec_theory.errors import CsMisspecError
from csmisspec_theory.reproduction.sensitivity_report import study_rows, write_study
from csmisspec_theory.sweeps import load_config, load_results, run_sweep

EXAMPLES = Path(__file__).resolve().parent.parent / "docs" / "examples"
STUDY = ("sensitivity.toml", "sensitivity_k_beta.toml")
SMOKE = ("sensitivity_smoke.toml",)


def main(argv: list[str] | None = None) -> int:
    """Run the study's sweeps and write its report; 0 on success, 2 on a user mistake."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="results/sensitivity", help="the report's folder")
    parser.add_argument("--workers", type=int, help="local worker processes (0: in process)")
    parser.add_argument("--smoke", action="store_true", help="the seconds-long preset")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    args = parser.parse_args(argv)
    out = Path(args.out)
    try:
        pd = importlib.import_module("pandas")  # the sweep extra
        frames = []
        for name in SMOKE if args.smoke else STUDY:
            config = load_config(EXAMPLES / name)
            folder = out / f"sweep-{Path(name).stem}"
            config = dataclasses.replace(config, output=folder.resolve())
            run = run_sweep(config, workers=args.workers, progress="lines", report_every=30.0)
            print(f"{name}: {run.rows} rows in {run.seconds:.1f} s ({run.skipped} tasks reused)")
            frames.append(load_results(folder))
        # the baseline cell (K = 72, β = 1) is in both grids, with the same draws: keep it once
        keys = ["world", "class", "beta", "beta_h", "arm", "k", "seed", "setting", "tuple_id"]
        frame = pd.concat(frames, ignore_index=True).drop_duplicates(keys)
        optimal = frame[(frame["arm"] == "paper") & (frame["beta_h"] == float("inf"))]
        written = write_study(study_rows(optimal), out, figures=not args.no_figures)
    except (CsMisspecError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {', '.join(written)} to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
