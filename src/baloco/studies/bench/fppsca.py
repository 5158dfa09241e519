"""fppsca's SOCP backends: interior-point iterations per subproblem (its head-on ratios and closed loop are in
:mod:`.headline`)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ...methods.fppsca import FppscaOptions, FppscaSolver, build
from ...model import load_scenario, long_walk
from .headline import LARGE_STEPS_FULL, LARGE_STEPS_QUICK
from .timing import FPPSCA_SUBPROBLEMS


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


def bench_fppsca(progress: Callable[[str], None], quick: bool) -> dict[str, Any]:
    """The SOCP solvers' iterations per subproblem."""
    progress("bench: fppsca interior-point iterations per subproblem")
    return {"solver_iterations": bench_iterations(quick)}
