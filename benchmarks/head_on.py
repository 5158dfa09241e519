"""fppsca's default call and the method alone against IPOPT head-on on the same problem, in turns, in one process.

usage: python benchmarks/head_on.py [STEPS [REPEATS]]   (default: 3 5; 3 steps: fpp-walk, K = 45; else
long_walk(STEPS), K = 6 + 13 STEPS, starting at 0.75 m as the bench's)

Prints each call's median and minimum wall time and its median CPU time (``time.process_time``: on a shared
machine a process gets a fraction of a core, and the wall times of the two solvers grow differently with the
load), and IPOPT's over each, after one warm-up round. Needs the bench extra (CasADi).
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from functools import partial
from typing import Any

from baloco import solve
from baloco.methods import prepare
from baloco.model import load_scenario, long_walk
from baloco.studies.bench.baselines import head_on


def main() -> None:
    """Print the medians [ms] and the ratios."""
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    scenario = load_scenario("fpp-walk") if steps == 3 else long_walk(steps, initial_height=0.75)
    prepare("fppsca")
    calls: dict[str, Callable[[], Any]] = {
        "default call": partial(solve, scenario, method="fppsca"),
        "method alone": partial(solve, scenario, method="fppsca", terminal=False),
        "IPOPT head-on": head_on(scenario, "fppsca").run,
    }
    wall: dict[str, list[float]] = {part: [] for part in calls}
    cpu: dict[str, list[float]] = {part: [] for part in calls}
    for round_ in range(repeats + 1):  # the first round warms up
        for part, call in calls.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            call()
            if round_:
                wall[part].append(time.perf_counter() - start)
                cpu[part].append(time.process_time() - start_cpu)
    print(f"K = {scenario.num_intervals}, {repeats} repeats")
    for part in calls:
        print(
            f"{part:14s} wall median {statistics.median(wall[part]) * 1e3:9.2f} ms  min {min(wall[part]) * 1e3:9.2f} ms"
            f"  CPU median {statistics.median(cpu[part]) * 1e3:9.2f} ms"
        )
    ipopt = "IPOPT head-on"
    for part in ("default call", "method alone"):
        print(
            f"IPOPT / {part}: wall medians {statistics.median(wall[ipopt]) / statistics.median(wall[part]):.2f}x, "
            f"minima {min(wall[ipopt]) / min(wall[part]):.2f}x, CPU medians "
            f"{statistics.median(cpu[ipopt]) / statistics.median(cpu[part]):.2f}x"
        )


if __name__ == "__main__":
    main()
