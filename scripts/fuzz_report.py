"""Fuzz report: thousands of bad inputs across the public API and a hundred CLI runs (issue 16).

Run from the repository root (it reuses the targets and the junk of ``tests/test_fuzz.py`` and
``tests/test_fuzz_models.py``)::

    .venv/bin/python scripts/fuzz_report.py                # 20,000 calls, 100 CLI runs
    .venv/bin/python scripts/fuzz_report.py --calls 20000 --cli 300 --seed 1
    .venv/bin/python scripts/fuzz_report.py --only rank --cli 0   # some targets only

Each API call takes a valid call of a public function (the core API, the models, the feedback
types, the sweeps) and replaces one argument by generated junk (wrong types, NaN, ``±inf``,
huge and tiny numbers, strings, complex numbers, empty, duplicated, ragged and mis-shaped
arrays, bad paths...). Each CLI run calls ``python -m csmisspec_theory`` in a fresh temporary
folder with generated bad options, a bad sweep config file or a folder that is not a finished
sweep. The report counts:

* raw exceptions: a call that raised anything but a ``CsMisspecError``, or a CLI run that printed
  a traceback or died of a signal;
* non-finite results: an accepted call whose result holds NaN or an infinity (log-probabilities
  may hold ``±inf``);
* hangs: a call or a run past 10 s;
* leftover files: anything new a failed CLI run left in its folder (staging folders included).

Escapes in targets marked ``XFAIL`` in ``tests/test_fuzz_models.py`` (known, in files outside
the fuzzed work, each with a reproducer) are counted apart as *known escapes*. It exits 0 when
the four counts are zero, 1 otherwise (the acceptance of issue 16).
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from types import FrameType, ModuleType

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parent.parent
HANG_SECONDS = 10


@functools.cache
def _load(name: str) -> ModuleType:
    path = ROOT / "tests" / name
    spec = importlib.util.spec_from_file_location(path.stem, path)
    if spec is None or spec.loader is None or not path.exists():
        raise SystemExit(f"tests/{name} not found: run from a checkout of the repository")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _suites() -> list[ModuleType]:
    """The fuzz suites: the core API (``test_fuzz``) and the newer entry points."""
    return [_load("test_fuzz.py"), _load("test_fuzz_models.py")]


class _HangError(BaseException):
    """A call past ``HANG_SECONDS`` (a ``BaseException``: no ``except Exception`` hides it)."""


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise _HangError


def _fuzz_target(fuzz: ModuleType, name: str, n: int, counts: Counter[str]) -> None:
    """``n`` mutated calls of the target ``name`` of the suite ``fuzz``, counted into ``counts``."""
    fn, build = fuzz.TARGETS[name]
    check = fuzz.check_of(name) if hasattr(fuzz, "check_of") else name not in fuzz.PASS_THROUGH

    @settings(max_examples=n, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(data=st.data())
    def one(data: st.DataObject) -> None:
        args, kwargs = build(fuzz.ctx())
        which, junk = fuzz.replace_one_by_junk(data, args, kwargs)
        counts["calls"] += 1
        signal.alarm(HANG_SECONDS)
        try:
            fuzz.outcome(fn, *args, check=check, **kwargs)
        except _HangError:
            counts["hangs"] += 1
            print(f"  hang: {name} with {which} = {junk!r:.80}")
        except AssertionError as exc:
            kind_of = "non-finite" if "non-finite" in str(exc) else "raw exceptions"
            if name in getattr(fuzz, "XFAIL", {}):
                kind_of = "known escapes"  # reported, in a file outside the fuzzed work
            counts[kind_of] += 1
            counts[f"{kind_of} in {name}"] += 1
            if counts[f"{kind_of} in {name}"] <= 2:  # the first two of each target
                call, _, what = " ".join(str(exc).split()).partition(" raised a raw ")
                print(f"  {kind_of} in {name}: {(what or call)[:200]}\n    call: {call[:300]}")
        else:
            counts["package errors or finite"] += 1
        finally:
            signal.alarm(0)

    one()


def api_calls(n_calls: int, only: str | None = None) -> Counter[str]:
    """Run ``n_calls`` mutated calls spread over every target; count the outcomes.

    ``only``: run the targets whose name contains this text (all when ``None``).
    """
    counts: Counter[str] = Counter()
    targets = [
        (suite, name)
        for suite in _suites()
        for name in sorted(suite.TARGETS)
        if only is None or only in name
    ]
    per_target = max(1, n_calls // max(1, len(targets)))
    signal.signal(signal.SIGALRM, _alarm)
    for suite, name in targets:
        with np.errstate(all="ignore"):
            _fuzz_target(suite, name, per_target, counts)
    counts["targets"] = len(targets)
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
    "sweep": [],  # bad files and options: _cli_case
    "sweep-report": [],  # bad folders: _cli_case
}


def _cli_case(
    command: str, rng: np.random.Generator, sweeps: ModuleType
) -> tuple[list[str], Callable[[Path], object]]:
    """The arguments of one bad CLI run of ``command`` and what to put in its folder first.

    ``sweep`` gets a bad config file or a valid one with a bad option; ``sweep-report`` a
    folder that is not a finished sweep (the cases of ``tests/test_fuzz_models.py``).
    """
    if command == "sweep":
        if rng.random() < 0.5:
            name = str(rng.choice(sorted(sweeps.BAD_TOML)))
            return ["sweep", "sweep.toml", "--workers", "0"], lambda tmp: (
                tmp / "sweep.toml"
            ).write_bytes(sweeps.BAD_TOML[name])
        option = str(rng.choice(sorted(sweeps.SWEEP_CLI_BAD)))
        value = str(rng.choice(sweeps.SWEEP_CLI_BAD[option]))
        extra = [] if option in ("--workers", "--scheduler") else ["--workers", "0"]
        return ["sweep", "sweep.toml", option, value, *extra], lambda tmp: (
            tmp / "sweep.toml"
        ).write_text(sweeps.OK_TOML)
    if command == "sweep-report":
        kind = str(rng.choice(sweeps.BAD_FOLDERS))

        def folder(tmp: Path) -> None:
            sweeps.bad_folder(kind, tmp)

        return ["sweep-report", "sweep", "--no-figures"], folder
    option = str(rng.choice(_OPTIONS[command]))
    value = str(rng.choice(_BAD_VALUES))
    args = [command, option] if not option.startswith("-") else [command, option, value]
    if command == "reproduce":
        args += ["--smoke", "--no-figures"]
        if option != "--out":
            args += ["--out", "out"]
    return args, lambda tmp: None


def cli_runs(n_runs: int, seed: int) -> Counter[str]:
    """Run the CLI ``n_runs`` times with bad options or files, each in a fresh folder.

    A failed run must leave its folder as it found it (nothing new, no staging folder).
    """
    rng = np.random.default_rng(seed)
    sweeps = _load("test_fuzz_models.py")
    counts: Counter[str] = Counter()
    commands = sorted(_OPTIONS)
    env = {**os.environ, "MPLBACKEND": "Agg"}
    for i in range(n_runs):
        command = commands[i % len(commands)]
        args, setup = _cli_case(command, rng, sweeps)
        with tempfile.TemporaryDirectory() as tmp:
            setup(Path(tmp))
            before = set(Path(tmp).rglob("*"))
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
            counts[f"runs of {command}"] += 1
            took = time.perf_counter() - start
            if took > HANG_SECONDS and command != "reproduce":
                counts["hangs"] += 1
            if "Traceback" in done.stderr or done.returncode < 0:
                counts["raw exceptions"] += 1
                print(f"  raw: {' '.join(args)} -> {done.stderr.strip().splitlines()[-1:]}")
            after = set(Path(tmp).rglob("*"))
            left = sorted(
                str(p.relative_to(tmp))
                for p in after
                if (done.returncode != 0 and p not in before) or ".partial" in p.name
            )
            if left:
                counts["leftover files"] += 1
                print(f"  leftover after {' '.join(args)} (exit {done.returncode}): {left}")
    return counts


def main(argv: list[str] | None = None) -> int:
    """Run the API calls and the CLI runs; print the counts; 0 when all are zero."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000, help="API calls (default 20000)")
    parser.add_argument("--cli", type=int, default=100, help="CLI runs (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the CLI option draws")
    parser.add_argument("--only", help="fuzz only the API targets whose name holds this text")
    ns = parser.parse_args(argv)
    t0 = time.perf_counter()
    api = api_calls(ns.calls, ns.only)
    cli = cli_runs(ns.cli, ns.seed)
    print(
        f"\nAPI calls: {api['calls']:,} over {api['targets']} targets "
        f"({time.perf_counter() - t0:.0f} s so far)"
    )
    for key in ("raw exceptions", "non-finite", "hangs"):
        print(f"  {key}: {api[key]}")
    if api["known escapes"]:
        known = sorted(k.removeprefix("known escapes in ") for k in api if k.startswith("known "))
        print(f"  known escapes, outside the fuzzed files (xfail): {api['known escapes']} in "
              f"{', '.join(k for k in known if k != 'known escapes')}")  # fmt: skip
    by_command = ", ".join(
        f"{k.removeprefix('runs of ')} {v}"
        for k, v in sorted(cli.items())
        if k.startswith("runs of")
    )
    print(f"CLI runs: {cli['runs'] + cli['hangs']} ({by_command})")
    for key in ("raw exceptions", "hangs", "leftover files"):
        print(f"  {key}: {cli[key]}")
    bad = sum(api[k] for k in ("raw exceptions", "non-finite", "hangs")) + sum(
        cli[k] for k in ("raw exceptions", "hangs", "leftover files")
    )
    print("PASS" if bad == 0 else f"FAIL: {bad} problems")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
