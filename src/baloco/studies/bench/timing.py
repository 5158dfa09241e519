"""Benchmark measurements: speed and scaling of both methods, against the paper and against IPOPT head-on.

Every time is a median over repeats after warm-up, all measured in one run on
this machine; ratios compare numbers from that same run.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from ...balance import TOLERANCE_RATIO
from ...methods import solve
from ...model import Scenario, builtin_names, load_scenario
from ...model.generators.long_walk import long_walk, samples
from ...trajectory import Trajectory
from ..runner.results import cpu_name

PAPER_HARDWARE = "2.4 GHz Intel Core i7-4700MQ, RobOptim + IPOPT (paper, Section 3.3)"

# The paper's wall times [s] (Section 3.3): aqp after 2 subproblems, 6 for walk-hand's second figure.
PAPER_SECONDS: dict[tuple[str, str], float] = {
    ("walk", "aqp:2"): 0.095,
    ("walk-hand", "aqp:2"): 0.096,
    ("walk-hand", "aqp:6"): 0.412,
    ("jump", "aqp:2"): 0.176,
}

FPPSCA_SUBPROBLEMS = 5  # the paper's count (Section 4.3)

LONG_STEPS_FULL = (3, 6, 10, 20, 40, 80, 153)  # K = 45 ... 1995

LONG_STEPS_QUICK = (3, 6, 10)

FPPSCA_STEPS_FULL = (3, 10, 40, 153)


@dataclass(frozen=True)
class Budget:
    """How many solves to time: warm-up runs, then repeats (more for cheap solves)."""

    warmup: int
    repeats: int
    slow_repeats: int  # for solves over ~50 ms
    large_repeats: int  # for the long walks


FULL = Budget(warmup=3, repeats=41, slow_repeats=11, large_repeats=3)

QUICK = Budget(warmup=1, repeats=5, slow_repeats=2, large_repeats=1)


def casadi_available() -> str | None:
    """``None`` when the IPOPT baselines can run, else why not."""
    try:
        import casadi  # noqa: F401
    except ImportError:
        return "not available (install the bench extra: pip install -e .[bench])"
    return None


def timed(call: Callable[[], Any], warmup: int, repeats: int) -> tuple[list[float], list[Any]]:
    """Wall times of ``repeats`` calls after ``warmup`` untimed ones, and the timed calls' results."""
    for _ in range(warmup):
        call()
    times, results = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        results.append(call())
        times.append(time.perf_counter() - start)
    return times, results


def interleaved(
    calls: list[Callable[[], Any]],
    warmup: int,
    repeats: int,
    cpu: list[list[float]] | None = None,
    block: int = 1,
) -> tuple[list[list[float]], list[Any]]:
    """Like :func:`timed` for several calls, taking turns so that all see the same machine load; with ``cpu``
    (one empty list per call) each call's CPU time too (``time.process_time``: what a preemption by a
    neighbour does not count) [s]. Each turn runs a call ``block`` times in a row (the last turn fewer), all
    timed: a call of a millisecond made right after another solver's finds its code and data evicted from the
    caches, and blocks time each call in its own steady state, as a user calling it repeatedly sees it (the
    first call of each block is the cold one)."""
    results: list[Any] = [None] * len(calls)
    for _ in range(warmup):
        results = [call() for call in calls]
    times: list[list[float]] = [[] for _ in calls]
    for done in range(0, repeats, block):
        for n, call in enumerate(calls):
            for _ in range(min(block, repeats - done)):
                # the CPU clock is a system call, where a loaded machine may preempt: read it outside the wall clock
                start_cpu = time.process_time() if cpu is not None else 0.0
                start = time.perf_counter()
                results[n] = call()
                times[n].append(time.perf_counter() - start)
                if cpu is not None:
                    cpu[n].append(time.process_time() - start_cpu)
    return times, results


def summary(times: list[float]) -> dict[str, float]:
    """Median, quartiles and extremes of ``times`` [s]."""
    q = np.quantile(times, [0.25, 0.5, 0.75])
    return {"median": float(q[1]), "q1": float(q[0]), "q3": float(q[2]), "min": min(times), "max": max(times)}


def _per_subproblem(trajectory: Trajectory) -> float:
    iterations = trajectory.solver.iterations
    return statistics.median(i.seconds for i in iterations) if iterations else float("nan")


def subproblems_to_balanced(scenario: Scenario, method: str, limit: int) -> int | None:
    """Fewest subproblems after which ``method`` returns a balanced trajectory (``None`` within ``limit``)."""
    count = "subproblems" if method == "aqp" else "max_subproblems"  # fppsca: at most k, stopping on convergence
    for k in range(1, limit + 1):
        options: dict[str, Any] = {count: k}
        if solve(scenario, method=method, terminal=False, **options).is_balanced:
            return k
    return None


def _label(method: str, options: dict[str, Any]) -> str:
    count = options.get("subproblems", options.get("max_subproblems"))
    return f"{method}:{count}" if count is not None else method


def bench_scenarios(budget: Budget, progress: Callable[[str], None]) -> list[dict[str, Any]]:
    """One row per built-in scenario and method setting."""
    rows: list[dict[str, Any]] = []
    for name in builtin_names():
        scenario = load_scenario(name)
        settings: list[tuple[str, dict[str, Any]]] = []
        if scenario.final_position is not None:
            settings += [("aqp", {}), ("aqp", {"subproblems": 2})]
            if name == "walk-hand":
                settings.append(("aqp", {"subproblems": 6}))
        if scenario.reference is not None:
            settings.append(("fppsca", {"max_subproblems": FPPSCA_SUBPROBLEMS}))
        for method, options in settings:
            label = _label(method, options)
            row: dict[str, Any] = {
                "scenario": name,
                "method": method,
                "setting": label,
                "options": options,
                "K": scenario.num_intervals,
                "paper_seconds": PAPER_SECONDS.get((name, label)),
            }
            progress(f"bench: {name} {label}")
            first = solve(scenario, method=method, terminal=False, **options)
            slow = first.solver.seconds > 0.05
            times, results = timed(
                partial(solve, scenario, method=method, terminal=False, **options),
                budget.warmup if not slow else 1,
                budget.slow_repeats if slow else budget.repeats,
            )
            trajectory = results[-1]
            solve_times = [trajectory.solver.seconds]
            limit = len(first.solver.iterations) if method == "aqp" else FPPSCA_SUBPROBLEMS
            row.update(
                status=trajectory.status.value,
                repeats=len(times),
                wall=summary(times),
                method_seconds=float(np.median(solve_times)),
                subproblems=len(trajectory.solver.iterations),
                per_subproblem_seconds=_per_subproblem(trajectory),
                subproblems_to_balanced=subproblems_to_balanced(scenario, method, max(limit, 1))
                if not {"subproblems", "max_subproblems"} & set(options)
                else None,
                max_residual=trajectory.max_residual,
                tolerance=TOLERANCE_RATIO * scenario.mass * float(np.linalg.norm(scenario.gravity)),
            )
            rows.append(row)
    return rows


def bench_baselines(budget: Budget, progress: Callable[[str], None], quick: bool) -> list[dict[str, Any]]:
    """Each method against IPOPT solving its problem head-on, side by side."""
    missing = casadi_available()
    cases = [("walk", "aqp"), ("fpp-walk", "fppsca")]
    if not quick:
        cases[1:1] = [("walk-hand", "aqp"), ("jump", "aqp")]
    rows: list[dict[str, Any]] = []
    for name, method in cases:
        row: dict[str, Any] = {"scenario": name, "method": method, "problem": 8 if method == "aqp" else 13}
        if missing:
            row["status"] = missing
            rows.append(row)
            continue
        from .baselines import head_on

        progress(f"bench: IPOPT head-on problem ({row['problem']}) on {name}")
        scenario = load_scenario(name)
        if method == "aqp":
            converged_options: dict[str, Any] = {}
            k = subproblems_to_balanced(scenario, "aqp", 200) or 200
            balanced_options: dict[str, Any] = {"subproblems": k}
        else:
            converged_options = {"max_subproblems": FPPSCA_SUBPROBLEMS}
            k = subproblems_to_balanced(scenario, "fppsca", FPPSCA_SUBPROBLEMS) or FPPSCA_SUBPROBLEMS
            balanced_options = {"max_subproblems": k}
        problem = head_on(scenario, method)
        first = problem.balanced_stop()
        ipopt_reps = budget.slow_repeats
        # Interleaved, so that the method and IPOPT see the same load of this shared machine.
        calls: list[Callable[[], Any]] = [
            partial(solve, scenario, method=method, terminal=False, **converged_options),
            partial(solve, scenario, method=method, terminal=False, **balanced_options),
            problem.run,
        ]
        if first is not None:
            calls.append(partial(problem.run, first))
        times, results = interleaved(calls, budget.warmup, ipopt_reps)
        method_converged, method_balanced, ipopt_converged = times[:3]
        converged, full = results[0], results[2]
        to_balanced: tuple[float | None, int | None] = (None, None)
        if first is not None:
            to_balanced = (statistics.median(times[3]), first)
        # IPOPT to a solution as good as the method's: balanced, and J2 within 1 % of fppsca's (problem 13).
        target_objective = None
        if method == "fppsca":
            jerk_plan = converged.details.jerk_plan
            target_objective = 1.01 * (jerk_plan.objective if jerk_plan else float("nan"))
        to_match = to_balanced
        if target_objective is not None:
            to_match = _run_at(problem, target_objective, ipopt_reps)
        row.update(
            status="ok",
            method_to_balanced_seconds=statistics.median(method_balanced),
            method_subproblems_to_balanced=k,
            method_converged_seconds=statistics.median(method_converged),
            method_converged_setting=_label(method, converged_options),
            method_objective=converged.details.jerk_plan.objective
            if converged.details.jerk_plan is not None
            else converged.solver.iterations[-1].objective,
            ipopt_setup_seconds=problem.setup_seconds,
            ipopt_converged_seconds=statistics.median(ipopt_converged),
            ipopt_converged_iterations=full.iterations,
            ipopt_status=full.status,
            ipopt_converged_balanced=full.balanced,
            ipopt_objective=full.objective,
            ipopt_first_balanced_iteration=first,
            ipopt_to_balanced_seconds=to_balanced[0],
            ipopt_to_balanced_iterations=to_balanced[1],
            ipopt_to_match_seconds=to_match[0],
            ipopt_to_match_iterations=to_match[1],
            target_objective=target_objective,
        )
        row["ratio_to_balanced"] = _ratio(row["ipopt_to_balanced_seconds"], row["method_to_balanced_seconds"])
        row["ratio_converged"] = _ratio(row["ipopt_converged_seconds"], row["method_converged_seconds"])
        row["ratio_to_match"] = _ratio(row["ipopt_to_match_seconds"], row["method_converged_seconds"])
        rows.append(row)
    return rows


def _run_at(problem: Any, objective_at_most: float, repeats: int) -> tuple[float | None, int | None]:
    """Median time and iterations of the shortest IPOPT solve balanced with objective <= the bound."""
    k = problem.balanced_stop(objective_at_most)
    if k is None:
        return None, None
    times, _ = timed(partial(problem.run, k), 0, repeats)
    return statistics.median(times), k


def _ratio(slow: float | None, fast: float | None) -> float | None:
    if slow is None or fast is None or not fast > 0:
        return None
    return slow / fast


def bench_scaling(budget: Budget, progress: Callable[[str], None], quick: bool) -> dict[str, Any]:
    """Time per subproblem and per solve on long walks, K from 45 to ~2000, and the fitted log-log slopes."""
    out: dict[str, Any] = {}
    plans: dict[str, tuple[int, ...]] = {
        "aqp": LONG_STEPS_QUICK if quick else LONG_STEPS_FULL,
        "fppsca": LONG_STEPS_QUICK[:2] if quick else FPPSCA_STEPS_FULL,
    }
    for method, steps_list in plans.items():
        points = []
        for steps in steps_list:
            scenario = long_walk(steps, initial_height=0.6 if method == "aqp" else 0.75)
            progress(f"bench: scaling {method} K={scenario.num_intervals}")
            options: dict[str, Any] = {"max_subproblems": FPPSCA_SUBPROBLEMS} if method == "fppsca" else {}
            large = scenario.num_intervals > 500
            # One warm-up solve at every size: the first solve of a large walk also pays for first touching
            # its memory (a K = 1995 fppsca solve allocates some 200 MB), which the later ones reuse.
            times, solved = timed(
                partial(solve, scenario, method=method, terminal=False, **options),
                1,
                budget.large_repeats if large else budget.repeats // 4 + 1,
            )
            trajectory = solved[-1]
            points.append(
                {
                    "steps": steps,
                    "K": scenario.num_intervals,
                    "wall_seconds": statistics.median(times),
                    "method_seconds": trajectory.solver.seconds,
                    "subproblems": len(trajectory.solver.iterations),
                    "per_subproblem_seconds": statistics.median(_per_subproblem(t) for t in solved),
                    "status": trajectory.status.value,
                    "repeats": len(times),
                }
            )
        k = np.array([p["K"] for p in points], dtype=float)
        fits = {}
        for key in ("per_subproblem_seconds", "wall_seconds"):
            y = np.array([p[key] for p in points], dtype=float)
            fits[key] = float(np.polyfit(np.log(k), np.log(y), 1)[0]) if len(k) > 1 else None
        small, large_point = points[0], points[-1]
        out[method] = {
            "points": points,
            "slopes": fits,
            "per_subproblem_ratio": large_point["per_subproblem_seconds"] / small["per_subproblem_seconds"],
            "K_range": [small["K"], large_point["K"]],
        }
    return out


_MEMORY_PROBE = """
import json, resource, sys, tracemalloc
import baloco
from baloco.model import long_walk


def high_water_mb():
    # VmHWM belongs to this process's own address space; ru_maxrss would also count the parent's
    # pages copied before exec.
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


method, steps = sys.argv[1], int(sys.argv[2])
scenario = long_walk(steps, initial_height=0.6 if method == "aqp" else 0.75)
options = {"max_subproblems": 5} if method == "fppsca" else {}
before = high_water_mb()
tracemalloc.start()
trajectory = baloco.solve(scenario, method=method, terminal=False, **options)
current, peak = tracemalloc.get_traced_memory()
print(json.dumps({"K": scenario.num_intervals, "status": trajectory.status.value,
                  "peak_rss_mb": high_water_mb(), "rss_before_solve_mb": before,
                  "tracemalloc_peak_mb": peak / 2**20}))
"""


def bench_memory(progress: Callable[[str], None], quick: bool) -> list[dict[str, Any]]:
    """Peak memory of a long-walk solve, each in a fresh interpreter (ru_maxrss, and tracemalloc's peak)."""
    steps = 10 if quick else 153
    rows = []
    for method in ("aqp", "fppsca"):
        progress(f"bench: peak memory {method} K={samples(steps)}")
        done = subprocess.run(
            [sys.executable, "-c", _MEMORY_PROBE, method, str(steps)],
            capture_output=True,
            text=True,
            check=False,
            timeout=900,
        )
        if done.returncode != 0:
            rows.append({"method": method, "K": samples(steps), "status": f"failed: {done.stderr.strip()[-300:]}"})
            continue
        rows.append({"method": method, **json.loads(done.stdout.strip().splitlines()[-1])})
    return rows


def machine() -> dict[str, Any]:
    """Where the numbers come from."""
    import clarabel
    from scipy import __version__ as scipy_version

    return {
        "cpu": cpu_name(),
        "cpus": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy_version,
        "clarabel": str(getattr(clarabel, "__version__", "?")),
        "casadi": _casadi_version(),
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def _casadi_version() -> str | None:
    try:
        import casadi
    except ImportError:
        return None
    return str(getattr(casadi, "__version__", "?"))
