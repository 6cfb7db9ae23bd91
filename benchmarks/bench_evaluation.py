"""Throughput of evaluate_pairs on a paper world: random non-DETECTABLE tuples, per backend.

Run: .venv/bin/python benchmarks/bench_evaluation.py
Tuples are drawn from the master set of K = 72 (paper setting), K = 720 and K = 7,200 priors,
with C_H a random subset and C_R a random subset that contains the human's choice. Each
backend (``CSMISSPEC_DP_BACKEND``: numpy, the reference, or numba, compiled: the DP and the
posterior kernel) is timed in one run, best of 3, for the object path (``evaluate_pairs``:
masks in, a sequence of one ``PairEvaluation`` per pair out, each built on first access, with
the extra time of looking at every one of them), the same with each side given as a list of
master indices (SPEC §5's form; target with numba: ≥ 150,000 pairs/s for the 20,000 pairs of
≤ 9 elements of K = 72, issue 24) and the array path (``evaluate_masks``).
Then the compiled kernels' first-call time: a fresh process with an empty numba cache
(``NUMBA_CACHE_DIR``), then a second process that loads the cache, and the cache hits and
misses the second one counted (misses 0: nothing compiled). The other benchmarks reuse
:func:`compile_times` for their own kernels.
"""

from __future__ import annotations

import functools
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior, linear_rewards
from csmisspec_theory.core.inference import posterior_values_batch
from csmisspec_theory.errors import MissingExtraError
from csmisspec_theory.feedback import evaluate_masks, evaluate_pairs
from csmisspec_theory.worlds.gridworld import (
    Gridworld,
    Trajectory,
    circle_prior,
    default_theta_star,
    master_choice_set,
    paper_gridworlds,
)

BoolArray = npt.NDArray[np.bool_]

# A child process: the setup runs with the numpy backend (numba not imported); then, timed, the
# import of numba, the first call with the compiled backend (compiling, or loading the cache,
# and numba's own start-up) and a second call; and the numba dispatchers' cache hits and misses.
CHILD = """
import json, os, time
import numpy as np
import csmisspec_theory as cs
os.environ["CSMISSPEC_DP_BACKEND"] = "numpy"  # numba is the default when installed
{setup}
os.environ["CSMISSPEC_DP_BACKEND"] = "numba"
start = time.perf_counter()
import numba
import_seconds = time.perf_counter() - start
start = time.perf_counter()
{call}
first = time.perf_counter() - start
start = time.perf_counter()
{call}
second = time.perf_counter() - start
from numba.core.dispatcher import Dispatcher
from csmisspec_theory.core import compiled as core_kernels
from csmisspec_theory.worlds.gridworld import compiled as grid_kernels
hits = misses = 0
for module in (core_kernels, grid_kernels):
    for value in vars(module).values():
        if isinstance(value, Dispatcher):
            hits += sum(value.stats.cache_hits.values())
            misses += sum(value.stats.cache_misses.values())
print(json.dumps({{"import": import_seconds, "first": first, "second": second,
                  "hits": hits, "misses": misses}}))
"""

EVALUATION_SETUP = """
world, prior = cs.paper_gridworlds()[0], cs.circle_prior()
master, star = cs.master_choice_set(world, prior), cs.default_theta_star()
everything = np.ones((1, len(master)), dtype=bool)
"""
EVALUATION_CALL = "cs.evaluate_masks(world, master, everything, everything, star, prior)"


def compile_times(setup: str, call: str) -> None:
    """Print the first call's time with an empty numba cache and with the cache from a run."""
    try:
        import numba  # noqa: F401
    except ImportError:
        print("compiled kernels: numba is not installed (pip install 'csmisspec-theory[compiled]')")
        return
    code = CHILD.format(setup=setup, call=call)
    env = {k: v for k, v in os.environ.items() if k != "CSMISSPEC_DP_BACKEND"}
    with tempfile.TemporaryDirectory() as cache:
        runs = []
        for _ in range(2):
            out = subprocess.run(
                [sys.executable, "-c", code],
                env={**env, "NUMBA_CACHE_DIR": cache},
                capture_output=True,
                text=True,
                check=True,
            )
            runs.append(json.loads(out.stdout))
        files = sum(len(names) for _, _, names in os.walk(cache))
    fresh, cached = runs
    print(
        f"    import numba {fresh['import']:.2f} s; first call, fresh process, empty cache: "
        f"{fresh['first']:.2f} s (compiling), the call after it {fresh['second'] * 1e3:.1f} ms; "
        f"second process, cache loaded: {cached['first']:.2f} s; {files} cache files; second "
        f"process: {cached['hits']} cache hits, {cached['misses']} misses "
        f"({'cached, nothing compiled' if cached['misses'] == 0 else 'COMPILED AGAIN'})"
    )


def random_pairs(
    master: list[Trajectory],
    theta_star: npt.NDArray[np.float64],
    count: int,
    rng: np.random.Generator,
) -> list[tuple[BoolArray, BoolArray]]:
    values = np.array([t.return_under(theta_star) for t in master])
    n = len(master)
    pairs: list[tuple[BoolArray, BoolArray]] = []
    while len(pairs) < count:
        human = rng.random(n) < 0.5
        if not human.any():
            continue
        robot = rng.random(n) < 0.5
        robot[np.flatnonzero(human)[np.argmax(values[human])]] = True
        pairs.append((robot, human))
    return pairs


def best_of(fn: Callable[[], object], repeat: int = 3) -> float:
    """The fastest of ``repeat`` runs of ``fn``, in seconds (the other benchmarks reuse it)."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def time_backend(
    world: Gridworld,
    master: list[Trajectory],
    pairs: list[tuple[BoolArray, BoolArray]],
    theta_star: npt.NDArray[np.float64],
    prior: Prior,
) -> str:
    """One line of figures for the backend ``$CSMISSPEC_DP_BACKEND`` selects."""
    try:
        evaluate_pairs(world, master, pairs[:100], theta_star, prior)  # compile or load
    except MissingExtraError:
        return "not installed"
    robot = np.array([r for r, _ in pairs])
    human = np.array([h for _, h in pairs])
    objects = best_of(functools.partial(evaluate_pairs, world, master, pairs, theta_star, prior))
    lists = [(np.flatnonzero(r).tolist(), np.flatnonzero(h).tolist()) for r, h in pairs]
    listed = best_of(functools.partial(evaluate_pairs, world, master, lists, theta_star, prior))
    kept = evaluate_masks(world, master, robot, human, theta_star, prior)
    # The objects are built on first access: the cost of looking at every one of them.
    building = best_of(lambda: list(kept.objects(master)))
    arrays = best_of(
        functools.partial(
            evaluate_masks, world, master, robot, human, theta_star, prior, keep_probs=False
        )
    )
    return (
        f"evaluate_pairs (objects) {len(pairs) / objects:9,.0f} pairs/s ({objects:.3f} s; "
        f"touching every PairEvaluation, built on first access, adds {building:.3f} s); "
        f"with index lists (SPEC §5's form) {len(pairs) / listed:9,.0f} pairs/s; "
        f"evaluate_masks (arrays) {len(pairs) / arrays:9,.0f} pairs/s"
    )


def posterior_line(
    master: list[Trajectory],
    pairs: list[tuple[BoolArray, BoolArray]],
    theta_star: npt.NDArray[np.float64],
    prior: Prior,
) -> str:
    """The posterior kernel alone: ``B_R`` of every pair (its set, the human's best choice)."""
    values = np.array([t.return_under(theta_star) for t in master])
    robot = np.array([r for r, _ in pairs])
    chosen = np.array([np.flatnonzero(h)[np.argmax(values[h])] for _, h in pairs])
    u = linear_rewards(prior.thetas, np.stack([t.features for t in master]))
    parts = []
    for beta in (1.0, math.inf):
        times = {}
        for backend in ("numpy", "numba"):
            run = functools.partial(
                posterior_values_batch, u, robot, chosen, prior, beta, backend=backend
            )
            try:
                run()
            except MissingExtraError:
                continue
            times[backend] = best_of(run) / len(pairs) * 1e6
        parts.append(f"beta = {beta}: " + ", ".join(f"{b} {t:.2f} us" for b, t in times.items()))
    return f"posterior kernel per case (K = {prior.k}): " + "; ".join(parts)


def main() -> None:
    world = paper_gridworlds()[0]
    prior = circle_prior()
    theta_star = default_theta_star()
    for k in (72, 720, 7200):
        master = master_choice_set(world, circle_prior(k))
        pairs = random_pairs(master, theta_star, 20000, np.random.default_rng(0))
        print(f"master of K = {k:5d} ({len(master):2d} trajectories), {len(pairs)} pairs:")
        for backend in ("numpy", "numba"):
            os.environ["CSMISSPEC_DP_BACKEND"] = backend
            print(f"  {backend:5s}: {time_backend(world, master, pairs, theta_star, prior)}")
        os.environ.pop("CSMISSPEC_DP_BACKEND")
        if k == prior.k:  # the master of the prior itself: every human choice is possible
            print(f"  {posterior_line(master, pairs, theta_star, prior)}")
    print("compiled kernels (the DP, the rollout and the posterior kernel, numba):")
    compile_times(EVALUATION_SETUP, EVALUATION_CALL)


if __name__ == "__main__":
    main()
