"""Fuzz report: thousands of bad inputs across the public API and a hundred CLI runs (issue 16).

Run from the repository root (it reuses the targets and the junk of ``tests/test_fuzz.py``)::

    .venv/bin/python scripts/fuzz_report.py                # 6,000 calls, 100 CLI runs
    .venv/bin/python scripts/fuzz_report.py --calls 20000 --cli 300 --seed 1

Each API call takes a valid call of a public function and replaces one argument by generated
junk (wrong types, NaN, ``±inf``, huge and tiny numbers, strings, complex numbers, empty,
duplicated, ragged and mis-shaped arrays...). Each CLI run calls ``python -m csmisspec_theory``
with generated bad options in a fresh temporary folder. The report counts:

* raw exceptions: a call that raised anything but a ``CsMisspecError``, or a CLI run that printed
  a traceback or died of a signal;
* non-finite results: an accepted call whose result holds NaN or an infinity;
* hangs: a call or a run past 10 s;
* leftover files: anything a failed CLI run left in its folder (staging folders included).

It exits 0 when all four counts are zero, 1 otherwise (the acceptance of issue 16).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from types import FrameType, ModuleType

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parent.parent
HANG_SECONDS = 10


def _fuzz_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("fuzz_targets", ROOT / "tests" / "test_fuzz.py")
    if spec is None or spec.loader is None:
        raise SystemExit("tests/test_fuzz.py not found: run from a checkout of the repository")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class _HangError(Exception):
    pass


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise _HangError


def _fuzz_target(fuzz: ModuleType, name: str, n: int, counts: Counter[str]) -> None:
    """``n`` mutated calls of the target ``name``, counted into ``counts``."""
    fn, build = fuzz.TARGETS[name]
    check = name not in fuzz.PASS_THROUGH

    @settings(max_examples=n, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=st.data())
    def one(data: st.DataObject) -> None:
        args, kwargs = build(fuzz._ctx())
        slots = [("arg", i) for i in range(len(args))] + [("kw", k) for k in kwargs]
        kind, key = data.draw(st.sampled_from(slots))
        junk = data.draw(fuzz._JUNK)
        if kind == "arg":
            args[int(key)] = junk
        else:
            kwargs[str(key)] = junk
        counts["calls"] += 1
        signal.alarm(HANG_SECONDS)
        try:
            fuzz._outcome(fn, *args, check=check, **kwargs)
        except _HangError:
            counts["hangs"] += 1
            print(f"  hang: {name} with {kind} {key} = {junk!r:.80}")
        except AssertionError as exc:
            kind_of = "non-finite" if "non-finite" in str(exc) else "raw exceptions"
            counts[kind_of] += 1
            if counts[kind_of] <= 20:
                print(f"  {kind_of}: {str(exc).splitlines()[0][:200]}")
        else:
            counts["package errors or finite"] += 1
        finally:
            signal.alarm(0)

    one()


def api_calls(n_calls: int, seed: int) -> Counter[str]:
    """Run ``n_calls`` mutated calls spread over every target; count the outcomes."""
    fuzz = _fuzz_module()
    counts: Counter[str] = Counter()
    names = sorted(fuzz.TARGETS)
    per_target = max(1, n_calls // len(names))
    signal.signal(signal.SIGALRM, _alarm)
    for name in names:
        with np.errstate(all="ignore"):
            _fuzz_target(fuzz, name, per_target, counts)
    return counts


_BAD_VALUES = [
    "",
    "-1",
    "0",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "abc",
    "1.5",
    "1000000000",
    "99999999999999999999",
    "é",
    "\x7f",
    "--",
    "None",
]
_OPTIONS = {
    "reproduce": [
        "--seed",
        "--k",
        "--w-goal",
        "--theta-star-index",
        "--beta",
        "--tuples-per-class",
        "--samples",
        "--a2-mode",
        "--a3-mode",
        "--exact-n",
        "--bootstrap",
        "--out",
    ],
    "demo": ["--beta", "--bogus"],
    "experiment": ["--bogus", "nonexistent_script"],
    "sweep": ["/nonexistent.toml", "--bogus"],
    "sweep-report": ["/nonexistent", "--bogus"],
}


def cli_runs(n_runs: int, seed: int) -> Counter[str]:
    """Run the CLI ``n_runs`` times with bad options, each in a fresh folder."""
    rng = np.random.default_rng(seed)
    counts: Counter[str] = Counter()
    commands = sorted(_OPTIONS)
    env = {**os.environ, "MPLBACKEND": "Agg"}
    for i in range(n_runs):
        command = commands[i % len(commands)]
        option = str(rng.choice(_OPTIONS[command]))
        value = str(rng.choice(_BAD_VALUES))
        args = (
            [command, option]
            if option.startswith("/") or not option.startswith("-")
            else [
                command,
                option,
                value,
            ]
        )
        if command == "reproduce":
            args += ["--smoke", "--no-figures"]
            if option != "--out":
                args += ["--out", "out"]
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            try:
                done = subprocess.run(
                    [sys.executable, "-m", "csmisspec_theory", *args],
                    cwd=tmp,
                    capture_output=True,
                    text=True,
                    timeout=HANG_SECONDS * 6 if command == "reproduce" else HANG_SECONDS,
                    env=env,
                    check=False,
                )
            except subprocess.TimeoutExpired:
                counts["hangs"] += 1
                print(f"  hang: {' '.join(args)}")
                continue
            counts["runs"] += 1
            took = time.perf_counter() - start
            if took > HANG_SECONDS and command != "reproduce":
                counts["hangs"] += 1
            if "Traceback" in done.stderr or done.returncode < 0:
                counts["raw exceptions"] += 1
                print(f"  raw: {' '.join(args)} -> {done.stderr.strip().splitlines()[-1:]}")
            left = sorted(
                p.name for p in Path(tmp).iterdir() if done.returncode != 0 or ".partial" in p.name
            )
            if left:
                counts["leftover files"] += 1
                print(f"  leftover after {' '.join(args)} (exit {done.returncode}): {left}")
    return counts


def main(argv: list[str] | None = None) -> int:
    """Run the API calls and the CLI runs; print the counts; 0 when all are zero."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=6000, help="API calls (default 6000)")
    parser.add_argument("--cli", type=int, default=100, help="CLI runs (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the CLI option draws")
    ns = parser.parse_args(argv)
    t0 = time.perf_counter()
    api = api_calls(ns.calls, ns.seed)
    cli = cli_runs(ns.cli, ns.seed)
    print(f"\nAPI calls: {api['calls']:,} ({time.perf_counter() - t0:.0f} s so far)")
    for key in ("raw exceptions", "non-finite", "hangs"):
        print(f"  {key}: {api[key]}")
    print(f"CLI runs: {cli['runs'] + cli['hangs']}")
    for key in ("raw exceptions", "hangs", "leftover files"):
        print(f"  {key}: {cli[key]}")
    bad = sum(api[k] for k in ("raw exceptions", "non-finite", "hangs")) + sum(
        cli[k] for k in ("raw exceptions", "hangs", "leftover files")
    )
    print("PASS" if bad == 0 else f"FAIL: {bad} problems")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
