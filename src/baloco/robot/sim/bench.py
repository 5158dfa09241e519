"""Speed of the simulation (for ``baloco bench``): the engine and the whole-body controller on the robot-fitted
walks, as simulated time over processor time."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ...methods import METHODS, solve
from ...model import load_scenario
from ..execute import execute
from ..limits import planner_limits
from ..models import load_robot
from .run import SimOptions, simulate

SIM_SCENARIOS = ("walk-romeo", "walk-hand-romeo")


@dataclass(frozen=True)
class SimTiming:
    """One simulated run's speed and outcome."""

    scenario: str
    method: str
    simulated: float  # [s] of simulated time (to the plan's end and the standing period, or the fall)
    real_time_factor: float  # simulated time over the processor time of the run
    survived: bool
    fall_time: float | None


def bench_simulation(
    scenarios: Sequence[str] = SIM_SCENARIOS, methods: Sequence[str] | None = None, robot: str = "romeo"
) -> list[SimTiming]:
    """Plan each scenario with each method (default: every registered one) within the robot's limits, execute
    it with the IK, and simulate it."""
    model = load_robot(robot)
    rows = []
    for name in scenarios:
        scenario = load_scenario(name)
        for method in sorted(METHODS) if methods is None else methods:
            trajectory = solve(scenario, method=method, limits=planner_limits(scenario, model))
            whole = execute(scenario, trajectory, model)
            sim = simulate(scenario, trajectory, model, whole.q, SimOptions())
            simulated = float(sim.t[-1] - sim.t[0]) if len(sim.t) else 0.0
            rows.append(SimTiming(name, method, simulated, sim.metrics.real_time_factor, sim.survived, sim.fall_time))
    return rows
