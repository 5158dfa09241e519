"""A method's default call and the method alone against IPOPT head-on on the same problem, in turns, in one
process; for aqp the capturability certificate too (its share of the default call).

usage: python benchmarks/head_on.py [STEPS [REPEATS [METHOD]]]   (default: 3 5 fppsca; 3 steps: the paper's walk,
K = 45 (fpp-walk for fppsca, walk for aqp); else long_walk(STEPS), K = 6 + 13 STEPS, starting at 0.75 m (fppsca)
or 0.6 m (aqp) as the bench's)

Prints each call's median and minimum wall time and its median CPU time (``time.process_time``: on a shared
machine a process gets a fraction of a core, and the wall times of the two solvers grow differently with the
load), and IPOPT's over each, after one warm-up round, with IPOPT's status and iterations (a run stopped at its
iteration cap is timed to the cap). Needs the bench extra (CasADi).
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from functools import partial
from typing import Any

from baloco import solve
from baloco.methods import get, prepare
from baloco.methods.terminal import terminal
from baloco.model import load_scenario, long_walk
from baloco.studies.bench.baselines import head_on


def main() -> None:
    """Print the medians [ms] and the ratios."""
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    method = sys.argv[3] if len(sys.argv) > 3 else "fppsca"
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
    wall: dict[str, list[float]] = {part: [] for part in calls}
    cpu: dict[str, list[float]] = {part: [] for part in calls}
    last: dict[str, Any] = {}
    for round_ in range(repeats + 1):  # the first round warms up
        for part, call in calls.items():
            start_cpu = time.process_time()  # a system call, where a loaded machine may preempt: outside the wall
            start = time.perf_counter()
            last[part] = call()
            seconds = time.perf_counter() - start
            if round_:
                wall[part].append(seconds)
                cpu[part].append(time.process_time() - start_cpu)
    _, _, iterations, status = last[ipopt]
    print(f"{method}, K = {scenario.num_intervals}, {repeats} repeats; IPOPT {status}, {iterations} iterations")
    for part in calls:
        print(
            f"{part:14s} wall median {statistics.median(wall[part]) * 1e3:9.3f} ms  min {min(wall[part]) * 1e3:9.3f} ms"
            f"  CPU median {statistics.median(cpu[part]) * 1e3:9.3f} ms  min {min(cpu[part]) * 1e3:9.3f} ms"
        )
    for part in ("default call", "method alone"):
        print(
            f"IPOPT / {part}: wall medians {statistics.median(wall[ipopt]) / statistics.median(wall[part]):.2f}x, "
            f"minima {min(wall[ipopt]) / min(wall[part]):.2f}x, CPU medians "
            f"{statistics.median(cpu[ipopt]) / statistics.median(cpu[part]):.2f}x, CPU minima "
            f"{min(cpu[ipopt]) / min(cpu[part]):.2f}x"
        )
    share = [statistics.median(cpu["certificate"]) / statistics.median(cpu["default call"])]
    share.append(min(wall["certificate"]) / min(wall["default call"]))
    print(f"certificate / default call: CPU medians {100 * share[0]:.1f} %, wall minima {100 * share[1]:.1f} %")


if __name__ == "__main__":
    main()
