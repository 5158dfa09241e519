"""A method's default call and the method alone against IPOPT head-on on the same problem, in turns, in one
process; for aqp the capturability certificate too (its share of the default call).

usage: python benchmarks/head_on.py [STEPS [REPEATS [METHOD [BLOCK]]]]   (default: 3 5 fppsca 5; 3 steps: the paper's
walk, K = 45 (fpp-walk for fppsca, walk for aqp); else long_walk(STEPS), K = 6 + 13 STEPS, starting at 0.75 m
(fppsca) or 0.6 m (aqp) as the bench's; BLOCK calls of each in a row per turn, as the bench's headline at K = 45,
1 for one-by-one turns, where each call follows another solver's with cold caches)

Prints each call's median and minimum wall time and its median CPU time (``time.process_time``: on a shared
machine a process gets a fraction of a core, and the wall times of the two solvers grow differently with the
load), and IPOPT's over each, after one warm-up round, with IPOPT's status and iterations (a run stopped at its
iteration cap is timed to the cap). Needs the bench extra (CasADi).
"""

from __future__ import annotations

import statistics
import sys
from collections.abc import Callable
from functools import partial
from typing import Any

from baloco import solve
from baloco.methods import get, prepare
from baloco.methods.terminal import terminal
from baloco.model import load_scenario, long_walk
from baloco.studies.bench.baselines import head_on
from baloco.studies.bench.headline import HEAD_ON_BLOCK
from baloco.studies.bench.timing import interleaved


def main() -> None:
    """Print the medians [ms] and the ratios."""
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    method = sys.argv[3] if len(sys.argv) > 3 else "fppsca"
    block = int(sys.argv[4]) if len(sys.argv) > 4 else HEAD_ON_BLOCK
    paper, height = ("walk", 0.6) if method == "aqp" else ("fpp-walk", 0.75)
    scenario = load_scenario(paper) if steps == 3 else long_walk(steps, initial_height=height)
    prepare(method)
    ipopt = "IPOPT head-on"
    calls: dict[str, Callable[[], Any]] = {
        "default call": partial(solve, scenario, method=method),
        "method alone": partial(solve, scenario, method=method, terminal=False),
        "certificate": partial(terminal, scenario, get(method).plan(scenario)),
        ipopt: head_on(scenario, method).solve,  # IPOPT's solve alone, not the judging of its answer
    }
    cpu: list[list[float]] = [[] for _ in calls]
    times, results = interleaved(list(calls.values()), 1, repeats, cpu, block)
    wall = dict(zip(calls, times, strict=True))
    last = dict(zip(calls, results, strict=True))
    cpu_of = dict(zip(calls, cpu, strict=True))
    _, _, iterations, status = last[ipopt]
    print(
        f"{method}, K = {scenario.num_intervals}, {repeats} repeats in blocks of {block}; "
        f"IPOPT {status}, {iterations} iterations"
    )
    for part in calls:
        print(
            f"{part:14s} wall median {statistics.median(wall[part]) * 1e3:9.3f} ms  min {min(wall[part]) * 1e3:9.3f} ms"
            f"  CPU median {statistics.median(cpu_of[part]) * 1e3:9.3f} ms  min {min(cpu_of[part]) * 1e3:9.3f} ms"
        )
    for part in ("default call", "method alone"):
        print(
            f"IPOPT / {part}: wall medians {statistics.median(wall[ipopt]) / statistics.median(wall[part]):.2f}x, "
            f"minima {min(wall[ipopt]) / min(wall[part]):.2f}x, CPU medians "
            f"{statistics.median(cpu_of[ipopt]) / statistics.median(cpu_of[part]):.2f}x, CPU minima "
            f"{min(cpu_of[ipopt]) / min(cpu_of[part]):.2f}x"
        )
    share = [statistics.median(cpu_of["certificate"]) / statistics.median(cpu_of["default call"])]
    share.append(min(wall["certificate"]) / min(wall["default call"]))
    print(f"certificate / default call: CPU medians {100 * share[0]:.1f} %, wall minima {100 * share[1]:.1f} %")


if __name__ == "__main__":
    main()
