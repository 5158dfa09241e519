"""The issue-12 speed measurements of fppsca: IPOPT head-on at K ~ 2000, and the closed loop's period time.

Both in the same run as the rest of ``baloco bench`` (:mod:`.timing`); the
K = 45 head-on ratio is :func:`baloco.studies.bench.timing.bench_baselines`'.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from ...control import mpc
from ...methods import solve
from ...methods.fppsca import FppscaOptions, FppscaSolver, build
from ...model import load_scenario, long_walk
from .timing import FPPSCA_SUBPROBLEMS, Budget, casadi_available, interleaved

LARGE_STEPS_FULL = 153  # K = 1995
LARGE_STEPS_QUICK = 10  # K = 136: the same code path, seconds instead of minutes
CLOSED_LOOP = ("walk", 1.6)  # scenario and horizon H [s] of the period-time target (dt = the scenario's 0.1 s)


def bench_large_headon(budget: Budget, progress: Callable[[str], None], quick: bool) -> dict[str, Any]:
    """fppsca (5 subproblems) against IPOPT head-on on problem (13) of a long walk, interleaved."""
    steps = LARGE_STEPS_QUICK if quick else LARGE_STEPS_FULL
    scenario = long_walk(steps, initial_height=0.75)
    row: dict[str, Any] = {"steps": steps, "K": scenario.num_intervals}
    missing = casadi_available()
    if missing:
        return {**row, "status": missing}
    from .baselines import IPOPT_OPTIONS, head_on

    progress(f"bench: fppsca vs IPOPT head-on at K={scenario.num_intervals}")
    problem = head_on(scenario, "fppsca")
    calls: list[Callable[[], Any]] = [
        partial(solve, scenario, method="fppsca", max_subproblems=FPPSCA_SUBPROBLEMS),
        problem.run,
    ]
    times, results = interleaved(calls, 0 if not quick else 1, budget.large_repeats)
    method, ipopt = results
    row.update(
        status="ok",
        method_seconds=statistics.median(times[0]),
        method_subproblems=len(method.solver.iterations),
        method_status=method.status.value,
        method_objective=method.details.jerk_plan.objective if method.details.jerk_plan else None,
        ipopt_seconds=statistics.median(times[1]),
        ipopt_iterations=ipopt.iterations,
        ipopt_status=ipopt.status,
        ipopt_objective=ipopt.objective,
        ipopt_options={**IPOPT_OPTIONS, "ipopt.max_iter": "default of HeadOn.run"},
        repeats=len(times[0]),
    )
    row["ratio"] = row["ipopt_seconds"] / row["method_seconds"]
    return row


def bench_closed_loop(progress: Callable[[str], None]) -> dict[str, Any]:
    """Solve time per control period of fppsca in closed loop (undisturbed walk, H = 1.6 s, dt = 0.1 s)."""
    name, horizon = CLOSED_LOOP
    scenario = load_scenario(name)
    progress(f"bench: fppsca closed loop on {name}, H = {horizon} s")
    closed = mpc.run(scenario, mpc.MpcOptions(method="fppsca", horizon=horizon))
    seconds = closed.solve_seconds
    return {
        "scenario": name,
        "horizon": horizon,
        "control_period": scenario.dt,
        "periods": len(seconds),
        "fell": closed.fell,
        "median_seconds": float(np.median(seconds)),
        "p99_seconds": float(np.percentile(seconds, 99)),
        "max_seconds": float(np.max(seconds)),
        "subproblems_median": float(np.median(closed.subproblems)),
        "solver": "ipm (default)",
    }


def bench_iterations(quick: bool) -> list[dict[str, Any]]:
    """Interior-point iterations per subproblem SOCP of each backend, on fpp-walk (K = 45) and the long walk."""
    steps = LARGE_STEPS_QUICK if quick else LARGE_STEPS_FULL
    rows = []
    for name, scenario in (("fpp-walk", load_scenario("fpp-walk")), (f"long walk {steps}", long_walk(steps, 0.75))):
        for backend in ("ipm", "clarabel"):
            options = FppscaOptions(max_subproblems=FPPSCA_SUBPROBLEMS, solver=backend)
            solver = FppscaSolver(build(scenario), options)
            solver.run()
            counts = solver.solver_iterations
            rows.append(
                {
                    "scenario": name,
                    "K": scenario.num_intervals,
                    "solver": backend,
                    "iterations": counts,
                    "median": float(np.median(counts)) if counts else None,
                }
            )
    return rows


def bench_fppsca(budget: Budget, progress: Callable[[str], None], quick: bool) -> dict[str, Any]:
    """The issue-12 measurements: head-on at large K, the closed loop, the SOCP solvers' iterations."""
    progress("bench: fppsca interior-point iterations per subproblem")
    return {
        "large_headon": bench_large_headon(budget, progress, quick),
        "closed_loop": bench_closed_loop(progress),
        "solver_iterations": bench_iterations(quick),
    }
