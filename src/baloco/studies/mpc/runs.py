"""Undisturbed closed-loop runs of the walks: per-period solve time and subproblems, falls, the check, closeness.

Issue 4's "numbers users will ask for": :func:`baloco.control.mpc.run` on
the walks, warm- and cold-started, at each control period asked for, at the
default horizon :data:`~baloco.control.mpc.DEFAULT_HORIZON`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ...balance import check_balance
from ...control import mpc
from ...control.mpc import DEFAULT_HORIZON, MpcOptions
from ...model import Scenario, load_scenario, weight
from ...trajectory import Trajectory
from ..runner.results import Claim, Progress, Results, median_p99_max

SCENARIOS = ("walk", "walk-hand")

# [m] "close to the full plan": the CoM stays within half a foot's width (0.1045 m) of it
CLOSE_TO_PLAN = 0.05


@dataclass(frozen=True)
class ClosedLoopRun:
    """One undisturbed closed-loop run, measured.

    Attributes:
        dt: Control period [s] (the scenario resampled to it).
        scenario: Scenario name.
        method: Planning method of the windows.
        warm_start: Whether windows started from the previous plan shifted.
        solve_seconds: Wall time of each period's solve [s].
        subproblems: Convex subproblems of each period.
        fell: Whether the fall criterion was met.
        fall_time: When [s], ``None`` if never.
        balanced: Verdict of ``check_balance`` on the closed-loop trajectory.
        max_residual: Its largest residual [N].
        max_residual_over_mg: The same / (M|g|).
        plans_balanced: Window plans that passed the check.
        closeness: Largest distance of the plant's CoM to the full-horizon plan [m].
        open_loop_fell: Whether the full plan replayed open loop (no push) fell.
        task_done: Whether the closed loop did the task (:func:`baloco.control.verdict.closed_loop_task`).
    """

    dt: float
    scenario: str
    method: str
    warm_start: bool
    solve_seconds: list[float]
    subproblems: list[int]
    fell: bool
    fall_time: float | None
    balanced: bool
    max_residual: float
    max_residual_over_mg: float
    plans_balanced: int
    closeness: float
    open_loop_fell: bool
    task_done: bool

    @property
    def periods(self) -> int:
        """Control periods run."""
        return len(self.solve_seconds)

    @property
    def solve_ms(self) -> tuple[float, float, float]:
        """Median, 99th percentile (linear interpolation) and largest solve time per period [ms]."""
        median, p99, largest = median_p99_max(self.solve_seconds)
        return 1e3 * median, 1e3 * p99, 1e3 * largest

    @property
    def over_period(self) -> int:
        """Periods whose solve took longer than the control period."""
        return int(np.sum(np.array(self.solve_seconds) > self.dt))

    @property
    def median_subproblems(self) -> float:
        """Median subproblems per period."""
        return float(np.median(self.subproblems))

    @property
    def label(self) -> str:
        """``walk aqp dt 0.1 warm``."""
        return f"{self.scenario} {self.method} dt {self.dt:g} {'warm' if self.warm_start else 'cold'}"


def resampled(scenario: Scenario, dt: float) -> Scenario:
    """``scenario`` with control period ``dt`` (docs/mpc.md: ``dataclasses.replace``)."""
    return scenario if math.isclose(scenario.dt, dt) else replace(scenario, dt=dt)


def measure_run(
    scenario: Scenario, method: str, warm_start: bool, plan: Trajectory, open_loop_fell: bool
) -> ClosedLoopRun:
    """Run ``scenario`` undisturbed in closed loop at the default horizon and measure it."""
    closed = mpc.run(scenario, MpcOptions(method=method, horizon=DEFAULT_HORIZON, warm_start=warm_start))
    trajectory = closed.trajectory()
    report = check_balance(scenario, trajectory)
    return ClosedLoopRun(
        dt=scenario.dt,
        scenario=scenario.name,
        method=method,
        warm_start=warm_start,
        solve_seconds=closed.solve_seconds.tolist(),
        subproblems=closed.subproblems.tolist(),
        fell=closed.fell,
        fall_time=closed.fall_time,
        balanced=report.balanced,
        max_residual=float(report.max_residual),
        max_residual_over_mg=report.max_residual / weight(scenario),
        plans_balanced=sum(1 for p in closed.periods if p.plan is not None and p.plan.balanced),
        closeness=mpc.closeness(closed, plan),
        open_loop_fell=open_loop_fell,
        task_done=trajectory.task is not None and trajectory.task.done,
    )


def undisturbed_runs(
    progress: Progress, methods: Sequence[str], control_periods: Sequence[float]
) -> list[ClosedLoopRun]:
    """Every scenario of :data:`SCENARIOS` x method x control period, warm- and cold-started."""
    runs: list[ClosedLoopRun] = []
    for dt in control_periods:
        for name in SCENARIOS:
            scenario = resampled(load_scenario(name), dt)
            for method in methods:
                plan = mpc.full_plan(scenario, method)
                open_loop_fell = mpc.replay(scenario, plan).fell
                for warm in (True, False):
                    run = measure_run(scenario, method, warm, plan, open_loop_fell)
                    runs.append(run)
                    median, p99, largest = run.solve_ms
                    progress(
                        f"mpc {run.label}: {'fell' if run.fell else 'no fall'}, "
                        f"{'balanced' if run.balanced else 'not balanced'}, solve {median:.1f}/{p99:.1f}/{largest:.1f} "
                        f"ms, {run.median_subproblems:g} subproblems median, {run.closeness * 1e3:.1f} mm from the plan"
                    )
    return runs


def _pairs(runs: Sequence[ClosedLoopRun]) -> list[tuple[ClosedLoopRun, ClosedLoopRun]]:
    """(warm, cold) runs of the same dt, scenario and method."""
    cold = {(r.dt, r.scenario, r.method): r for r in runs if not r.warm_start}
    return [
        (r, cold[(r.dt, r.scenario, r.method)]) for r in runs if r.warm_start and (r.dt, r.scenario, r.method) in cold
    ]


def undisturbed_claims(results: Results, runs: Sequence[ClosedLoopRun]) -> None:
    for dt in dict.fromkeys(r.dt for r in runs):
        at = [r for r in runs if r.dt == dt]
        warm = [r for r in at if r.warm_start]
        expected = {r.scenario: round(load_scenario(r.scenario).duration / dt) for r in at}
        results.claims.append(
            Claim(
                f"MPC-undisturbed:dt={dt:g}",
                "issue 4: with no disturbance the closed loop walks the built-in scenarios to the end without "
                "falling, balanced at every period",
                f"H = {DEFAULT_HORIZON:g} s, control period {dt:g} s: "
                + "; ".join(
                    f"{r.label}: {r.periods}/{expected[r.scenario]} periods, "
                    f"{'**fell** at ' + format(r.fall_time, '.2f') + ' s' if r.fell else 'no fall'}, closed-loop file "
                    f"{'balanced' if r.balanced else 'not balanced'} (check_balance, max residual "
                    f"{r.max_residual:.2g} N, {r.max_residual_over_mg:.2g} M|g|)"
                    for r in at
                ),
                all(not r.fell and r.balanced and r.periods == expected[r.scenario] for r in at),
            )
        )
        results.claims.append(
            Claim(
                f"MPC-close:dt={dt:g}",
                "issue 4: the undisturbed closed loop stays close to the full-horizon plan (say how close)",
                "largest distance between the plant's CoM at the samples and the full-horizon plan of the same "
                "method on the same 1 cm-shrunk feet (mpc.full_plan): "
                + ", ".join(f"{r.label} {r.closeness * 1e3:.1f} mm" for r in at)
                + f" (criterion: warm-started runs, the controller's default, within {CLOSE_TO_PLAN * 1e3:.0f} mm, "
                "half a foot's width)",
                all(r.closeness < CLOSE_TO_PLAN for r in warm),
            )
        )
        pairs = _pairs(at)
        results.claims.append(
            Claim(
                f"MPC-warm-start:dt={dt:g}",
                "issue 4: warm-started from the previous plan shifted by one period, few subproblems per period "
                "suffice (measure how few)",
                "subproblems per period, median (mean, max), warm vs cold start: "
                + "; ".join(
                    f"{w.scenario} {w.method} {w.median_subproblems:g} ({np.mean(w.subproblems):.1f}, "
                    f"{max(w.subproblems)}) vs {c.median_subproblems:g} ({np.mean(c.subproblems):.1f}, "
                    f"{max(c.subproblems)})"
                    for w, c in pairs
                )
                + " (criterion: fewer with warm start, median, in every pair)",
                bool(pairs) and all(w.median_subproblems < c.median_subproblems for w, c in pairs),
            )
        )
        results.claims.append(
            Claim(
                f"MPC-solve-time:dt={dt:g}",
                "issue 4: per-period solve time (median, p99, max) against the control period",
                "warm-started, median / p99 / max [ms]: "
                + "; ".join(
                    "{} {} {:.1f} / {:.1f} / {:.1f}, {} of {} periods over {:g} ms".format(
                        r.scenario, r.method, *r.solve_ms, r.over_period, r.periods, dt * 1e3
                    )
                    for r in warm
                )
                + " (criterion: median below the control period; benchmark on this machine, not a test)",
                all(r.solve_ms[0] < 1e3 * dt for r in warm),
            )
        )


def _fmt_subproblems(run: ClosedLoopRun) -> str:
    return f"{run.median_subproblems:g} ({np.mean(run.subproblems):.1f}, {max(run.subproblems)})"


def runs_table(runs: Sequence[ClosedLoopRun]) -> list[str]:
    lines = [
        "| dt [s] | scenario | method | warm start | solve per period median / p99 / max [ms] | periods over dt | "
        "subproblems per period median (mean, max) | fell | closed-loop file (check_balance) | window plans balanced | "
        "max CoM distance to full plan [mm] | full plan replayed open loop, no push | closed-loop task |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        median, p99, largest = r.solve_ms
        verdict = "balanced" if r.balanced else "not balanced"
        check = f"{verdict} ({r.max_residual:.2g} N, {r.max_residual_over_mg:.2g} M\\|g\\|)"
        cells = [
            f"{r.dt:g}",
            r.scenario,
            r.method,
            "yes" if r.warm_start else "no",
            f"{median:.1f} / {p99:.1f} / {largest:.1f}",
            f"{r.over_period}/{r.periods}",
            _fmt_subproblems(r),
            f"**yes** ({r.fall_time:.2f} s)" if r.fell else "no",
            check,
            f"{r.plans_balanced}/{r.periods}",
            f"{r.closeness * 1e3:.1f}",
            "falls" if r.open_loop_fell else "survives",
            "done" if r.task_done else "**not done**",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines
