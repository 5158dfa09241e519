"""Benchmarks: speed and scaling of both methods, against the paper and against IPOPT head-on.

:func:`run_bench` (``baloco bench [--out DIR] [--quick]``) writes into DIR:

- ``bench.md``: the tables and the targets, met or not, with numbers;
- ``bench.json`` (``baloco-bench/1``, keys in docs/benchmarks.md);
- ``scaling.png``: time per subproblem and per solve against K, log-log, fitted slopes;
- ``comparison.png``: each method against IPOPT head-on, to balanced and to convergence.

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
from pathlib import Path
from typing import Any

import numpy as np

from ..balance import TOLERANCE_RATIO
from ..exceptions import BalocoError
from ..methods import solve
from ..model import Scenario, builtin_names, load_scenario
from ..trajectory import Trajectory
from .longwalk import long_walk, samples

FORMAT = "baloco-bench/1"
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


def fppsca_available() -> str | None:
    """``None`` when ``baloco.solve(..., method="fppsca")`` works, else why not."""
    try:
        from ..methods import fppsca  # noqa: F401
    except Exception as exc:  # any import failure means the method is not there yet
        return f"not available ({type(exc).__name__}: {exc})"
    return None


def casadi_available() -> str | None:
    """``None`` when the IPOPT baselines can run, else why not."""
    try:
        import casadi  # noqa: F401
    except ImportError:
        return "not available (install the bench extra: pip install -e .[bench])"
    return None


def timed(call: Callable[[], Any], warmup: int, repeats: int) -> tuple[list[float], Any]:
    """Wall times of ``repeats`` calls after ``warmup`` untimed ones, and the last result."""
    result = None
    for _ in range(warmup):
        result = call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - start)
    return times, result


def interleaved(calls: list[Callable[[], Any]], warmup: int, repeats: int) -> tuple[list[list[float]], list[Any]]:
    """Like :func:`timed` for several calls, taking turns so that all see the same machine load."""
    results: list[Any] = [None] * len(calls)
    for _ in range(warmup):
        results = [call() for call in calls]
    times: list[list[float]] = [[] for _ in calls]
    for _ in range(repeats):
        for n, call in enumerate(calls):
            start = time.perf_counter()
            results[n] = call()
            times[n].append(time.perf_counter() - start)
    return times, results


def summary(times: list[float]) -> dict[str, float]:
    """Median, quartiles and extremes of ``times`` [s]."""
    q = np.quantile(times, [0.25, 0.5, 0.75])
    return {"median": float(q[1]), "q1": float(q[0]), "q3": float(q[2]), "min": min(times), "max": max(times)}


def _per_subproblem(trajectory: Trajectory) -> float:
    return statistics.median(i.seconds for i in trajectory.iterations) if trajectory.iterations else float("nan")


def subproblems_to_balanced(scenario: Scenario, method: str, limit: int) -> int | None:
    """Fewest subproblems after which ``method`` returns a balanced trajectory (``None`` within ``limit``)."""
    count = "subproblems" if method == "aqp" else "max_subproblems"  # fppsca: at most k, stopping on convergence
    for k in range(1, limit + 1):
        if solve(scenario, method=method, **{count: k}).is_balanced:
            return k
    return None


def _label(method: str, options: dict[str, Any]) -> str:
    count = options.get("subproblems", options.get("max_subproblems"))
    return f"{method}:{count}" if count is not None else method


def bench_scenarios(budget: Budget, progress: Callable[[str], None]) -> list[dict[str, Any]]:
    """One row per built-in scenario and method setting."""
    rows: list[dict[str, Any]] = []
    fpp_missing = fppsca_available()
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
            if method == "fppsca" and fpp_missing:
                row["status"] = fpp_missing
                rows.append(row)
                continue
            progress(f"bench: {name} {label}")
            first = solve(scenario, method=method, **options)
            slow = first.solve_seconds > 0.05
            times, trajectory = timed(
                partial(solve, scenario, method=method, **options),
                budget.warmup if not slow else 1,
                budget.slow_repeats if slow else budget.repeats,
            )
            solve_times = [trajectory.solve_seconds]
            limit = len(first.iterations) if method == "aqp" else FPPSCA_SUBPROBLEMS
            row.update(
                status=trajectory.status.value,
                repeats=len(times),
                wall=summary(times),
                method_seconds=float(np.median(solve_times)),
                subproblems=len(trajectory.iterations),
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
    fpp_missing = fppsca_available()
    for name, method in cases:
        row: dict[str, Any] = {"scenario": name, "method": method, "problem": 8 if method == "aqp" else 13}
        if missing or (method == "fppsca" and fpp_missing):
            row["status"] = missing or fpp_missing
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
            partial(solve, scenario, method=method, **converged_options),
            partial(solve, scenario, method=method, **balanced_options),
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
            target_objective = 1.01 * (converged.jerk_plan.objective if converged.jerk_plan else float("nan"))
        to_match = to_balanced
        if target_objective is not None:
            to_match = _run_at(problem, target_objective, ipopt_reps)
        row.update(
            status="ok",
            method_to_balanced_seconds=statistics.median(method_balanced),
            method_subproblems_to_balanced=k,
            method_converged_seconds=statistics.median(method_converged),
            method_converged_setting=_label(method, converged_options),
            method_objective=converged.jerk_plan.objective
            if converged.jerk_plan is not None
            else converged.iterations[-1].objective,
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
    fpp_missing = fppsca_available()
    plans: dict[str, tuple[int, ...]] = {"aqp": LONG_STEPS_QUICK if quick else LONG_STEPS_FULL}
    if not fpp_missing:
        plans["fppsca"] = LONG_STEPS_QUICK[:2] if quick else FPPSCA_STEPS_FULL
    for method, steps_list in plans.items():
        points = []
        for steps in steps_list:
            scenario = long_walk(steps, initial_height=0.6 if method == "aqp" else 0.75)
            progress(f"bench: scaling {method} K={scenario.num_intervals}")
            options: dict[str, Any] = {"max_subproblems": FPPSCA_SUBPROBLEMS} if method == "fppsca" else {}
            large = scenario.num_intervals > 500 or method == "fppsca"
            # Past K = 500 the smaller walks have warmed every code path up; a solve there takes seconds.
            times, trajectory = timed(
                partial(solve, scenario, method=method, **options),
                0 if scenario.num_intervals > 500 else 1,
                budget.large_repeats if large else budget.repeats // 4 + 1,
            )
            points.append(
                {
                    "steps": steps,
                    "K": scenario.num_intervals,
                    "wall_seconds": statistics.median(times),
                    "method_seconds": trajectory.solve_seconds,
                    "subproblems": len(trajectory.iterations),
                    "per_subproblem_seconds": _per_subproblem(trajectory),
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
    if fpp_missing:
        out["fppsca"] = {"status": fpp_missing}
    return out


_MEMORY_PROBE = """
import json, resource, sys, tracemalloc
import baloco
from baloco.longwalk import long_walk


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
trajectory = baloco.solve(scenario, method=method, **options)
current, peak = tracemalloc.get_traced_memory()
print(json.dumps({"K": scenario.num_intervals, "status": trajectory.status.value,
                  "peak_rss_mb": high_water_mb(), "rss_before_solve_mb": before,
                  "tracemalloc_peak_mb": peak / 2**20}))
"""


def bench_memory(progress: Callable[[str], None], quick: bool) -> list[dict[str, Any]]:
    """Peak memory of a long-walk solve, each in a fresh interpreter (ru_maxrss, and tracemalloc's peak)."""
    steps = 10 if quick else 153
    rows = []
    methods = ["aqp"] if fppsca_available() else ["aqp", "fppsca"]
    for method in methods:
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
    if fppsca_available():
        rows.append({"method": "fppsca", "K": samples(steps), "status": fppsca_available()})
    return rows


def machine() -> dict[str, Any]:
    """Where the numbers come from."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import clarabel
    from scipy import __version__ as scipy_version

    return {
        "cpu": cpu,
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


# -- targets -----------------------------------------------------------------------------------


def targets(data: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets, each with its measured value and whether it is met."""
    out: list[dict[str, Any]] = []

    def add(name: str, value: float | None, threshold: float, higher_is_better: bool, detail: str) -> None:
        met = None if value is None else (value >= threshold if higher_is_better else value <= threshold)
        out.append({"target": name, "value": value, "threshold": threshold, "met": met, "detail": detail})

    base = {(r["scenario"], r["method"]): r for r in data["baselines"]}
    walk = base.get(("walk", "aqp"), {})
    add(
        "aqp on walk to balanced, speed-up over IPOPT head-on (8) to balanced",
        walk.get("ratio_to_balanced"),
        50.0,
        True,
        _times(walk, "ipopt_to_balanced_seconds", "method_to_balanced_seconds"),
    )
    two: dict[str, Any] = next(
        (r for r in data["scenarios"] if r["scenario"] == "walk" and r["setting"] == "aqp:2"), {}
    )
    value = two.get("wall", {}).get("median")
    add(
        "aqp, 2 subproblems, on walk: wall time [ms]",
        None if value is None else value * 1e3,
        2.0,
        False,
        "full baloco.solve call (transcription, 2 subproblems, independent balance check)"
        + (f"; method alone {two['method_seconds'] * 1e3:.2f} ms" if "method_seconds" in two else ""),
    )
    fpp = base.get(("fpp-walk", "fppsca"), {})
    add(
        "fppsca on fpp-walk, 5 subproblems, speed-up over IPOPT head-on (13) to convergence",
        fpp.get("ratio_converged"),
        5.0,
        True,
        _times(fpp, "ipopt_converged_seconds", "method_converged_seconds") if fpp else "not available",
    )
    for method, limit in (("aqp", 50.0), ("fppsca", 80.0)):
        scaling = data["scaling"].get(method, {})
        ratio = scaling.get("per_subproblem_ratio")
        k_range = scaling.get("K_range", [None, None])
        add(
            f"{method}: time per subproblem at K={k_range[1]} / at K={k_range[0]}",
            ratio,
            limit,
            False,
            f"fitted slope {scaling['slopes']['per_subproblem_seconds']:.2f}" if "slopes" in scaling else "n/a",
        )
    for row in data["memory"]:
        value = row.get("peak_rss_mb")
        add(
            f"{row['method']}: peak memory of a K={row['K']} solve [MB]",
            value,
            300.0,
            False,
            f"peak RSS (VmHWM) of a fresh interpreter, {row['rss_before_solve_mb']:.0f} MB of it before the solve; "
            f"tracemalloc peak {row['tracemalloc_peak_mb']:.1f} MB"
            if value is not None
            else str(row.get("status")),
        )
    return out


def _times(row: dict[str, Any], slow: str, fast: str) -> str:
    if row.get(slow) is None or row.get(fast) is None:
        return str(row.get("status", "n/a"))
    return f"IPOPT {row[slow] * 1e3:.1f} ms vs {row[fast] * 1e3:.2f} ms"


# -- report ------------------------------------------------------------------------------------


def _ms(value: float | None, digits: int = 2) -> str:
    return "-" if value is None or not np.isfinite(value) else f"{value * 1e3:.{digits}f}"


def _fmt(value: Any, spec: str = ".3g") -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return format(value, spec) if np.isfinite(value) else "-"
    return str(value)


def markdown(data: dict[str, Any]) -> str:
    """bench.md."""
    m = data["machine"]
    lines = [
        "# baloco benchmarks",
        "",
        f"Run {data['date']} ({'quick' if data['quick'] else 'full'}) on {m['cpu']}, {m['cpus']} CPUs "
        f"(shared; load average {', '.join(f'{x:.2f}' for x in m['load_average'] or [])}), Python {m['python']}, "
        f"numpy {m['numpy']}, scipy {m['scipy']}, clarabel {m['clarabel']}, CasADi {m['casadi'] or '-'}.",
        f"Medians after {data['budget']['warmup']} warm-up runs; wall time of the whole `baloco.solve` call "
        "(transcription, subproblems, independent balance check). The paper's column is other hardware: "
        f"{PAPER_HARDWARE}.",
        "",
        "## Targets",
        "",
        "| target | measured | threshold | met | detail |",
        "|---|---|---|---|---|",
    ]
    for t in data["targets"]:
        met = {True: "met", False: "**not met**", None: "n/a"}[t["met"]]
        lines.append(f"| {t['target']} | {_fmt(t['value'])} | {t['threshold']:g} | {met} | {t['detail']} |")
    lines += [
        "",
        "## Built-in scenarios",
        "",
        "| scenario | K | method | status | repeats | wall median [ms] | IQR [ms] | min-max [ms] | "
        "subproblems | per subproblem [ms] | subproblems to balanced | max residual [N] | "
        "paper, other hardware [ms] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["scenarios"]:
        if "wall" not in r:
            lines.append(f"| {r['scenario']} | {r['K']} | {r['setting']} | {r['status']} |" + " - |" * 9)
            continue
        w = r["wall"]
        lines.append(
            f"| {r['scenario']} | {r['K']} | {r['setting']} | {r['status']} | {r['repeats']} | {_ms(w['median'])} | "
            f"{_ms(w['q1'])}-{_ms(w['q3'])} | {_ms(w['min'])}-{_ms(w['max'])} | {r['subproblems']} | "
            f"{_ms(r['per_subproblem_seconds'], 3)} | {_fmt(r['subproblems_to_balanced'])} | "
            f"{_fmt(r['max_residual'])} | {_ms(r['paper_seconds'], 0)} |"
        )
    lines += [
        "",
        "## Against IPOPT head-on (same problem, same first guess, same run)",
        "",
        "| scenario | method vs problem | method to balanced [ms] | IPOPT to balanced [ms] (iterations) | ratio | "
        "method converged [ms] | IPOPT converged [ms] (iterations, status) | ratio | IPOPT setup [ms] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["baselines"]:
        if r.get("status") != "ok":
            lines.append(f"| {r['scenario']} | {r['method']} vs ({r['problem']}) | {r['status']} |" + " - |" * 6)
            continue
        lines.append(
            f"| {r['scenario']} | {r['method']} vs ({r['problem']}) | {_ms(r['method_to_balanced_seconds'])} "
            f"({r['method_subproblems_to_balanced']} subproblems) | {_ms(r['ipopt_to_balanced_seconds'], 1)} "
            f"({_fmt(r['ipopt_to_balanced_iterations'])}) | {_fmt(r['ratio_to_balanced'], '.1f')} | "
            f"{_ms(r['method_converged_seconds'])} ({r['method_converged_setting']}) | "
            f"{_ms(r['ipopt_converged_seconds'], 1)} ({r['ipopt_converged_iterations']}, {r['ipopt_status']}) | "
            f"{_fmt(r['ratio_converged'], '.1f')} | {_ms(r['ipopt_setup_seconds'], 0)} |"
        )
    for r in data["baselines"]:
        if r.get("status") == "ok" and r.get("target_objective") is not None:
            lines += [
                "",
                f"Problem (13) on {r['scenario']}: the first iterate (zero jerk: standing still) is already balanced, "
                f"so 'to balanced' is trivial there. IPOPT reaches a balanced iterate with J2 within 1 % of "
                f"fppsca's ({r['method_objective']:.4g}) after {_fmt(r['ipopt_to_match_iterations'])} iterations, "
                f"{_ms(r['ipopt_to_match_seconds'], 1)} ms: ratio {_fmt(r['ratio_to_match'], '.2f')} against "
                f"fppsca's {FPPSCA_SUBPROBLEMS} subproblems. IPOPT's converged J2: {r['ipopt_objective']:.4g}.",
            ]
    lines += ["", "## Scaling on long walks (`baloco.longwalk`)", ""]
    lines += [
        "| method | steps | K | subproblems | status | per subproblem [ms] | solve [ms] |",
        "|---|---|---|---|---|---|---|",
    ]
    for method, block in data["scaling"].items():
        for p in block.get("points", []):
            lines.append(
                f"| {method} | {p['steps']} | {p['K']} | {p['subproblems']} | {p['status']} | "
                f"{_ms(p['per_subproblem_seconds'], 3)} | {_ms(p['wall_seconds'], 1)} |"
            )
    lines.append("")
    for method, block in data["scaling"].items():
        if "slopes" in block:
            s = block["slopes"]
            lines.append(
                f"- {method}: fitted log-log slope {_fmt(s['per_subproblem_seconds'], '.2f')} per subproblem, "
                f"{_fmt(s['wall_seconds'], '.2f')} per solve; per-subproblem time grows "
                f"{block['per_subproblem_ratio']:.1f}x from K={block['K_range'][0]} to K={block['K_range'][1]}."
            )
        else:
            lines.append(f"- {method}: {block.get('status')}")
    lines += [
        "",
        "## Peak memory",
        "",
        "| method | K | status | peak RSS [MB] | RSS before the solve [MB] | tracemalloc peak [MB] |",
        "|---|---|---|---|---|---|",
    ]
    for r in data["memory"]:
        lines.append(
            f"| {r['method']} | {r['K']} | {r.get('status')} | {_fmt(r.get('peak_rss_mb'), '.1f')} | "
            f"{_fmt(r.get('rss_before_solve_mb'), '.1f')} | {_fmt(r.get('tracemalloc_peak_mb'), '.1f')} |"
        )
    lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in data["figures"]), ""]
    return "\n".join(lines)


def figures(data: dict[str, Any], out: Path) -> list[str]:
    """scaling.png and comparison.png."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    names = []
    figure = Figure(figsize=(9, 4), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(1, 2)
    for ax, key, title in zip(
        axes, ("per_subproblem_seconds", "wall_seconds"), ("time per subproblem", "time per solve"), strict=True
    ):
        for method, block in data["scaling"].items():
            points = block.get("points", [])
            if not points:
                continue
            k = np.array([p["K"] for p in points], dtype=float)
            y = np.array([p[key] for p in points], dtype=float)
            slope = block["slopes"][key]
            ax.loglog(k, y, "o-", label=f"{method} (slope {slope:.2f})" if slope is not None else method)
            if slope is not None:
                fit = np.polyfit(np.log(k), np.log(y), 1)
                ax.loglog(k, np.exp(np.polyval(fit, np.log(k))), ":", color="grey")
        ax.set_xlabel("K (samples)")
        ax.set_ylabel("seconds")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    figure.savefig(out / "scaling.png", dpi=110)
    names.append("scaling.png")

    figure = Figure(figsize=(8, 4), layout="constrained")
    FigureCanvasAgg(figure)
    ax = figure.subplots()
    rows = [r for r in data["baselines"] if r.get("status") == "ok"]
    labels = [f"{r['scenario']}\n{r['method']} vs ({r['problem']})" for r in rows]
    x = np.arange(len(rows))
    series = [
        ("method to balanced", "method_to_balanced_seconds"),
        ("IPOPT to balanced", "ipopt_to_balanced_seconds"),
        ("method converged", "method_converged_seconds"),
        ("IPOPT converged", "ipopt_converged_seconds"),
    ]
    for n, (label, key) in enumerate(series):
        values = [r[key] if r.get(key) is not None else np.nan for r in rows]
        ax.bar(x + (n - 1.5) * 0.2, values, 0.2, label=label)
    ax.set_xticks(x, labels)
    ax.set_yscale("log")
    ax.set_ylabel("seconds (median)")
    ax.legend(fontsize="small")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    figure.savefig(out / "comparison.png", dpi=110)
    names.append("comparison.png")
    return names


def run_bench(out: str | Path = "bench", quick: bool = False, progress: Callable[[str], None] | None = None) -> Path:
    """Run the benchmarks and write bench.md, bench.json and the figures into ``out``; returns bench.md's path.

    Raises:
        BalocoError: when ``out`` cannot be written.
    """
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BalocoError(f"cannot create the output folder {folder}: {exc}") from None
    say = progress or (lambda _text: None)
    budget = QUICK if quick else FULL
    data: dict[str, Any] = {
        "format": FORMAT,
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
        "quick": quick,
        "machine": machine(),
        "paper_hardware": PAPER_HARDWARE,
        "budget": {
            "warmup": budget.warmup,
            "repeats": budget.repeats,
            "slow_repeats": budget.slow_repeats,
            "large_repeats": budget.large_repeats,
        },
    }
    data["scenarios"] = bench_scenarios(budget, say)
    data["baselines"] = bench_baselines(budget, say, quick)
    data["scaling"] = bench_scaling(budget, say, quick)
    data["memory"] = bench_memory(say, quick)
    data["targets"] = targets(data)
    data["figures"] = figures(data, folder)
    (folder / "bench.json").write_text(json.dumps(_clean(data), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    report = folder / "bench.md"
    report.write_text(markdown(data), encoding="utf-8")
    return report


def _clean(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, float | np.floating):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value
