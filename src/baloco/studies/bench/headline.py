"""The headline: what a user calls, against IPOPT head-on, the closed loop's worst period, and start-up.

- the default ``baloco.solve`` call (certificate and contact warnings included) and the method alone
  (``terminal=False``) beside it, interleaved with IPOPT head-on on the same problem, at K = 45 (the paper's
  walks) and K = 1995 (a long walk), for both methods;
- the capturability certificate alone (its search and its check), to give its share of the default call;
- the closed loop's per-period time (median, p99 by linear interpolation, max; the first period included)
  for both methods on the undisturbed walk, each in a fresh interpreter (its kernels loaded and its controller's
  first windows warmed up before the first period, :func:`baloco.control.controller.warm_up`, the time that takes
  reported apart);
- start-up as whole processes: ``import baloco`` (``-X importtime``), ``baloco --help`` and ``baloco solve
  walk`` (its plan written to a temporary folder), each a fresh interpreter.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ... import solve
from ...methods import get
from ...methods.terminal import terminal
from ...model import Scenario, load_scenario, long_walk
from .timing import FPPSCA_SUBPROBLEMS, Budget, casadi_available, interleaved

LARGE_STEPS_FULL = 153  # K = 1995
LARGE_STEPS_QUICK = 10  # K = 136: the same code path, seconds instead of minutes
CLOSED_LOOP = ("walk", 1.6)  # scenario and horizon H [s] of the period-time target (dt = the scenario's 0.1 s)
PROCESS_REPEATS = 3
# Calls per turn at K = 45: a call of a millisecond timed right after IPOPT's finds its code and data evicted
# from the caches and costs about twice its steady-state time; in blocks each solver is timed as a user calling
# it repeatedly sees it (the first call of each block is the cold one), and the turns still share the load.
HEAD_ON_BLOCK = 5


def _problems(quick: bool) -> list[tuple[str, str, Callable[[], Scenario]]]:
    """Each problem's method, name and a maker of new scenario objects of it."""
    steps = LARGE_STEPS_QUICK if quick else LARGE_STEPS_FULL
    return [
        ("aqp", "walk", partial(load_scenario, "walk")),
        ("aqp", f"long walk {steps}", partial(long_walk, steps, initial_height=0.6)),
        ("fppsca", "fpp-walk", partial(load_scenario, "fpp-walk")),
        ("fppsca", f"long walk {steps}", partial(long_walk, steps, initial_height=0.75)),
    ]


class FirstCalls:
    """The default call, each time on a scenario object not solved before (made ahead, outside the timing): what
    derives from a scenario alone and is kept on its object (contact sets, the transcription's structure) is
    computed in every call, as in a user's first solve of a scenario."""

    def __init__(self, make: Callable[[], Scenario], method: str, calls: int) -> None:
        self.method = method
        self.scenarios = [make() for _ in range(calls)]

    def __call__(self) -> Any:
        return solve(self.scenarios.pop(), method=self.method)


def bench_default_calls(budget: Budget, progress: Callable[[str], None], quick: bool) -> list[dict[str, Any]]:
    """The default call and the method alone against IPOPT head-on, one row per problem: wall and CPU times
    (medians and minima) of one run, interleaved at K = 45 in blocks of :data:`HEAD_ON_BLOCK` calls; at a
    large K, where one IPOPT solve takes seconds to minutes (at K = 1995 on problem 8 it runs into its
    iteration cap), IPOPT is solved once, after the method's calls, and its status says whether it converged
    (a ratio against a capped run is against its time to the cap, a lower bound of the speed-up)."""
    missing = casadi_available()
    rows: list[dict[str, Any]] = []
    for method, name, make in _problems(quick):
        scenario = make()
        row: dict[str, Any] = {"method": method, "scenario": name, "K": scenario.num_intervals}
        progress(f"bench: default call of {method} on {name} (K={scenario.num_intervals}) against IPOPT")
        large = scenario.num_intervals > 500
        repeats = budget.large_repeats if large else budget.repeats
        calls: list[Callable[[], Any]] = [
            partial(solve, scenario, method=method),
            partial(solve, scenario, method=method, terminal=False),
            partial(terminal, scenario, get(method).plan(scenario)),
        ]
        if missing is None:
            from .baselines import head_on

            problem = head_on(scenario, method)
            if not large:
                calls.append(problem.solve)  # IPOPT's solve alone: judging its answer is not IPOPT's time
        cpu: list[list[float]] = [[] for _ in calls]
        times, results = interleaved(calls, 1, repeats, cpu, 1 if large else HEAD_ON_BLOCK)
        ipopt = None
        if missing is None and large:  # one solve, its own wall time (the solve call alone) and its CPU time
            once: list[list[float]] = [[]]
            _, runs = interleaved([problem.run], 0, 1, once)
            ipopt = runs[0]
            times.append([ipopt.seconds])
            cpu.append(once[0])
        # apart: a new scenario per call would push the repeated object out of what a method keeps of the last few
        first_cpu: list[list[float]] = [[]]
        first, _ = interleaved([FirstCalls(make, method, repeats + 1)], 1, repeats, first_cpu)
        default, alone = results[:2]
        medians = [statistics.median(t) for t in cpu]
        row.update(
            repeats=repeats,
            default_seconds=statistics.median(times[0]),
            default_min_seconds=min(times[0]),
            default_cpu_seconds=medians[0],
            method_seconds=statistics.median(times[1]),
            method_min_seconds=min(times[1]),
            method_cpu_seconds=medians[1],
            certificate_seconds=statistics.median(times[2]),
            certificate_min_seconds=min(times[2]),
            certificate_cpu_seconds=medians[2],
            # From the minima: on a shared machine a call of a few ms is often preempted; the least time is
            # the call's own cost. The verdict's second check of the certificate reuses the search's report.
            certificate_share=min(times[2]) / min(times[0]),
            certificate_share_cpu=medians[2] / medians[0],
            status=default.status.value,
            task_done=default.task.done,
            capturable=default.terminal.capturable if default.terminal is not None else None,
            subproblems=len(alone.solver.iterations),
            first_call_seconds=statistics.median(first[0]),
            first_call_cpu_seconds=statistics.median(first_cpu[0]),
        )
        if missing is None:
            if ipopt is None:
                ipopt = problem.run()  # its status, iterations and verdict (a solve of its own, not timed here)
            ipopt_seconds = statistics.median(times[3])
            row.update(
                ipopt_repeats=len(times[3]),
                ipopt_seconds=ipopt_seconds,
                ipopt_cpu_seconds=medians[3],
                ipopt_setup_seconds=problem.setup_seconds,
                ipopt_iterations=ipopt.iterations,
                ipopt_status=ipopt.status,
                ipopt_converged=ipopt.status == "Solve_Succeeded",
                ipopt_balanced=ipopt.balanced,
                ipopt_min_seconds=min(times[3]),
                ratio_default=ipopt_seconds / row["default_seconds"],
                ratio_default_cpu=medians[3] / medians[0],
                ratio_method=ipopt_seconds / row["method_seconds"],
                ratio_method_cpu=medians[3] / medians[1],
                ratio_default_minima=min(times[3]) / row["default_min_seconds"],
                # a first solve of a problem against IPOPT's first: its one-off CasADi setup and its solve
                ratio_first_call=(problem.setup_seconds + ipopt_seconds) / row["first_call_seconds"],
            )
        else:
            row["ipopt_status"] = missing
        rows.append(row)
    return rows


CLOSED_LOOP_RUN = """
import json, sys, time
import numpy as np
from baloco.control import mpc
from baloco.control.controller import Controller
from baloco.methods import prepare
from baloco.model import load_scenario
method, name, horizon = sys.argv[1], sys.argv[2], float(sys.argv[3])
load = prepare(method)  # what the controller does before its first period, timed here to report it apart
loop = mpc.start(load_scenario(name), mpc.MpcOptions(method=method, horizon=horizon))
load += loop.controller.load_seconds  # its warm-up, before the first period
planned, wall, cpu = Controller.plan, [], []
def timed_plan(self, state):
    start_cpu = time.process_time()  # a system call, where a loaded machine may preempt: outside the wall clock
    start = time.perf_counter()
    try:
        return planned(self, state)
    finally:
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
Controller.plan = timed_plan
closed = loop.finish()
print(json.dumps({"load_seconds": load, "seconds": list(map(float, closed.solve_seconds)), "period_seconds": wall,
                  "period_cpu_seconds": cpu, "subproblems": list(map(int, closed.subproblems)),
                  "fell": bool(closed.fell)}))
"""


def _percentiles(prefix: str, seconds: NDArray[np.float64]) -> dict[str, float]:
    return {
        f"{prefix}first_seconds": float(seconds[0]),
        f"{prefix}median_seconds": float(np.median(seconds)),
        f"{prefix}p99_seconds": float(np.percentile(seconds, 99)),
        f"{prefix}max_seconds": float(np.max(seconds)),
    }


def bench_closed_loops(progress: Callable[[str], None]) -> list[dict[str, Any]]:
    """Time per control period of both methods in closed loop (undisturbed walk, H = 1.6 s, dt = 0.1 s), each
    run in a fresh interpreter (its first period is a fresh process's): the method's solve (``solve_seconds``,
    wall) and the whole period's planning (``Controller.plan``: the window cut, the solve and its verdict), wall
    and CPU."""
    name, horizon = CLOSED_LOOP
    scenario = load_scenario(name)
    rows = []
    for method in ("aqp", "fppsca"):
        progress(f"bench: {method} closed loop on {name}, H = {horizon} s, in a fresh interpreter")
        done = subprocess.run(
            [sys.executable, "-c", CLOSED_LOOP_RUN, method, name, str(horizon)],
            capture_output=True,
            text=True,
            check=True,
            timeout=1800,
        )
        run = json.loads(done.stdout.strip().splitlines()[-1])
        seconds = np.asarray(run["seconds"])
        rows.append(
            {
                "method": method,
                "scenario": name,
                "horizon": horizon,
                "control_period": scenario.dt,
                "periods": len(seconds),
                "fell": run["fell"],
                "load_seconds": run["load_seconds"],
                **_percentiles("", seconds),
                **_percentiles("period_", np.asarray(run["period_seconds"])),
                **_percentiles("period_cpu_", np.asarray(run["period_cpu_seconds"])),
                "subproblems_median": float(np.median(run["subproblems"])),
                "subproblems_max": int(np.max(run["subproblems"])),
            }
        )
    return rows


def _process_seconds(arguments: list[str]) -> tuple[float, int]:
    start = time.perf_counter()
    done = subprocess.run(arguments, capture_output=True, text=True, check=False, timeout=900)
    return time.perf_counter() - start, done.returncode


def import_seconds() -> float:
    """``import baloco``'s cumulative time in a fresh interpreter, read from ``-X importtime`` [s]."""
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", "import baloco"], capture_output=True, text=True, check=True
    )
    last = [line for line in done.stderr.splitlines() if line.rstrip().endswith("| baloco")][-1]
    return int(last.split("|")[1]) * 1e-6


def bench_startup(progress: Callable[[str], None]) -> dict[str, Any]:
    """Start-up as whole processes, medians over fresh interpreters."""
    progress("bench: start-up (import baloco, baloco --help, baloco solve walk)")
    imports = [import_seconds() for _ in range(PROCESS_REPEATS)]
    out: dict[str, Any] = {"import_seconds": statistics.median(imports), "import_min_seconds": min(imports)}
    with tempfile.TemporaryDirectory() as folder:
        plan = str(Path(folder) / "walk-aqp.json")
        for key, arguments in (("help", ["--help"]), ("solve_walk", ["solve", "walk", "--out", plan])):
            runs = [_process_seconds([sys.executable, "-m", "baloco", *arguments]) for _ in range(PROCESS_REPEATS)]
            out[f"{key}_seconds"] = statistics.median(s for s, _ in runs)
            out[f"{key}_exit"] = runs[-1][1]
    return out


def bench_headline(budget: Budget, progress: Callable[[str], None], quick: bool) -> dict[str, Any]:
    """Everything of :mod:`.headline`, in one run."""
    return {
        "default_calls": bench_default_calls(budget, progress, quick),
        "closed_loops": bench_closed_loops(progress),
        "startup": bench_startup(progress),
        "fppsca_subproblems": FPPSCA_SUBPROBLEMS,
    }
