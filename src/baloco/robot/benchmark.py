"""Timing of the per-sample whole-body IK on the robot-fitted scenarios (for ``baloco bench``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..methods import METHODS, solve
from ..model import load_scenario
from .execute import execute
from .limits import planner_limits
from .models import scenario_robot

FITTED_SCENARIOS = ("walk-romeo", "walk-hand-romeo", "stairs-romeo", "jump-romeo")
IK_BUDGET = 5e-3  # [s] per sample, the target of issue 10


@dataclass(frozen=True)
class IkTiming:
    """IK time of one plan's execution, over its samples after the first (which starts from the reference
    posture, not warm): processor time (the IK's own cost), and the worst wall time (with other processes)."""

    scenario: str
    method: str
    executable: bool
    median: float  # [s] processor time per sample
    p95: float  # [s] processor time
    p99: float  # [s] processor time
    worst: float  # [s] processor time
    worst_wall: float  # [s] wall time
    iterations: float  # mean IK iterations per sample


def bench_ik(
    scenarios: Sequence[str] = FITTED_SCENARIOS, methods: Sequence[str] | None = None, robot: str = "romeo"
) -> list[IkTiming]:
    """Plan each scenario with each method (default: every registered one) within ``robot``'s kinematic limits,
    execute it, and time the IK per sample; the robot's contact frames are the scenario's when it names ``robot``
    (:func:`baloco.robot.models.scenario_robot`), as ``baloco solve`` and ``baloco execute`` take them."""
    rows: list[IkTiming] = []
    for name in scenarios:
        scenario = load_scenario(name)
        model = scenario_robot(scenario, robot)
        for method in sorted(METHODS) if methods is None else methods:
            trajectory = solve(scenario, method=method, limits=planner_limits(scenario, model))
            whole = execute(scenario, trajectory, model)
            assert whole.ik_cpu_seconds is not None and whole.ik_seconds is not None
            assert whole.iterations is not None
            seconds = whole.ik_cpu_seconds[1:]
            rows.append(
                IkTiming(
                    name,
                    method,
                    whole.executable,
                    float(np.median(seconds)),
                    float(np.percentile(seconds, 95)),
                    float(np.percentile(seconds, 99)),
                    float(np.max(seconds)),
                    float(np.max(whole.ik_seconds[1:])),
                    float(np.mean(whole.iterations[1:])),
                )
            )
    return rows


def ik_table(rows: Sequence[IkTiming]) -> str:
    """A Markdown table of :func:`bench_ik`'s rows."""
    lines = [
        "| scenario | method | executable | CPU median [ms/sample] | CPU p95 [ms] | CPU p99 [ms] | CPU worst [ms] "
        "| wall worst [ms] | iterations/sample |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.scenario} | {r.method} | {'yes' if r.executable else 'no'} | {r.median * 1e3:.2f} | "
            f"{r.p95 * 1e3:.2f} | {r.p99 * 1e3:.2f} | {r.worst * 1e3:.2f} | {r.worst_wall * 1e3:.2f} | "
            f"{r.iterations:.1f} |"
        )
    return "\n".join(lines)
