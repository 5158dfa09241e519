"""Issue 12's four fppsca speed targets for one or more source trees, interleaved in one run.

    python benchmarks/speed12.py [--rounds N] [--quick] SRC [SRC ...]

Each SRC is a ``src`` directory holding a ``baloco`` package (e.g. this tree's and an
exported older commit's). Every round starts one fresh process per tree, in turn, so
that all trees see the same machine load; each process measures, interleaved with IPOPT
head-on (CasADi) in the same process:

- fpp-walk (K = 45), 5 subproblems, ``terminal=False``: whole ``solve`` against IPOPT;
- the long walk of 153 steps (K = 1995): whole ``solve`` against IPOPT (as
  ``baloco.studies.bench.headline.bench_default_calls``), and per subproblem against the 3-step walk (K = 45,
  as ``baloco.studies.bench.timing.bench_scaling``);
- the closed loop (walk, H = 1.6 s, period 0.1 s): median, p99 and largest per period (the studies' one
  percentile, ``baloco.studies.runner.results.median_p99_max``: linear interpolation, never above the largest).

The medians over all rounds are printed per tree. ``--quick`` skips K = 1995.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from typing import Any

from baloco.studies.runner.results import median_p99_max

PROBE = r"""
import json, statistics, sys, time
import numpy as np
from baloco import load_scenario, solve
from baloco.control import mpc
from baloco.studies.bench.baselines import head_on
from baloco.model import long_walk

quick = sys.argv[1] == "1"
out = {}

def timed(call):
    start = time.perf_counter()
    result = call()
    return time.perf_counter() - start, result

def per_subproblem(trajectory):
    return statistics.median(i.seconds for i in trajectory.iterations)

walk = load_scenario("fpp-walk")
ipopt = head_on(walk, "fppsca")
small = long_walk(3, initial_height=0.75)
call = lambda: solve(walk, method="fppsca", terminal=False, max_subproblems=5)
for _ in range(2):
    call(); ipopt.run(); solve(small, method="fppsca", terminal=False, max_subproblems=5)
fpp, ipo, sub = [], [], []
for _ in range(7):
    seconds, _t = timed(call)
    fpp.append(seconds)
    ipo.append(timed(ipopt.run)[0])
    sub.append(per_subproblem(solve(small, method="fppsca", terminal=False, max_subproblems=5)))
out["k45_fppsca"] = fpp
out["k45_ipopt"] = ipo
out["k45_per_subproblem"] = sub
out["k45_objective"] = _t.jerk_plan.objective

scenario = load_scenario("walk")
closed = mpc.run(scenario, mpc.MpcOptions(method="fppsca", horizon=1.6))
out["closed_loop"] = [float(s) for s in closed.solve_seconds]
out["closed_loop_fell"] = bool(closed.fell)

if not quick:
    large = long_walk(153, initial_height=0.75)
    problem = head_on(large, "fppsca")
    seconds, trajectory = timed(lambda: solve(large, method="fppsca", max_subproblems=5))
    out["k1995_fppsca"] = seconds
    out["k1995_objective"] = trajectory.jerk_plan.objective
    out["k1995_ipopt"] = timed(problem.run)[0]
    out["k1995_per_subproblem"] = per_subproblem(solve(large, method="fppsca", terminal=False, max_subproblems=5))
print("RESULT " + json.dumps(out))
"""


def measure(src: str, quick: bool) -> dict[str, Any]:
    env = {**os.environ, "PYTHONPATH": src, "OMP_NUM_THREADS": "1"}
    done = subprocess.run(
        [sys.executable, "-c", PROBE, "1" if quick else "0"], env=env, capture_output=True, text=True, check=True
    )
    line = next(x for x in done.stdout.splitlines() if x.startswith("RESULT "))
    result: dict[str, Any] = json.loads(line[len("RESULT ") :])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="+")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    runs: dict[str, list[dict[str, Any]]] = {src: [] for src in args.sources}
    for n in range(args.rounds):
        for src in args.sources:
            runs[src].append(measure(src, args.quick))
            print(f"round {n + 1} {src} done", file=sys.stderr)
    for src, results in runs.items():
        med = statistics.median
        fpp = med(t for r in results for t in r["k45_fppsca"])
        ipo = med(t for r in results for t in r["k45_ipopt"])
        sub45 = med(t for r in results for t in r["k45_per_subproblem"])
        periods = [t for r in results for t in r["closed_loop"]]
        median_period, p99, largest = median_p99_max(periods)
        print(f"== {src}")
        print(f"K=45 whole solve: fppsca {fpp * 1e3:.2f} ms, IPOPT {ipo * 1e3:.2f} ms, ratio {ipo / fpp:.2f}x")
        print(f"     J2 {results[-1]['k45_objective']:.6f}, per subproblem (3-step walk) {sub45 * 1e3:.3f} ms")
        fell = [r["closed_loop_fell"] for r in results]
        slowest = sorted(
            ((t, n, i) for n, r in enumerate(results) for i, t in enumerate(r["closed_loop"])), reverse=True
        )
        print("     slowest periods (ms, round, period):", [(round(t * 1e3, 1), n, i) for t, n, i in slowest[:4]])
        print(
            f"closed loop: median {median_period * 1e3:.2f} ms, p99 {p99 * 1e3:.2f} ms, "
            f"max {largest * 1e3:.2f} ms over {len(periods)} periods, fell {fell}"
        )
        if not args.quick:
            fpp_l = med(r["k1995_fppsca"] for r in results)
            ipo_l = med(r["k1995_ipopt"] for r in results)
            sub_l = med(r["k1995_per_subproblem"] for r in results)
            print(f"K=1995 whole solve: fppsca {fpp_l:.3f} s, IPOPT {ipo_l:.3f} s, ratio {ipo_l / fpp_l:.2f}x")
            print(
                f"     J2 {results[-1]['k1995_objective']:.5f}, per subproblem {sub_l * 1e3:.1f} ms, "
                f"growth {sub_l / sub45:.1f}x"
            )


if __name__ == "__main__":
    main()
