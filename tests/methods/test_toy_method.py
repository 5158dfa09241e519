"""A third method registered from outside the package is planned, controlled and run from the CLI like the others.

The toy plans the straight line from the initial to the final position (aqp's first guess, as finite
differences): a method of one line, so that every verdict it gets is the library's, never its own.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import baloco
from baloco.balance import check_balance
from baloco.cli import EXIT_NOT_BALANCED, EXIT_OK, main
from baloco.control import mpc
from baloco.control.plant import State
from baloco.exceptions import OptionError, UnsupportedError
from baloco.methods import METHODS, Formulation, Method, WarmStart, prepare, registered
from baloco.methods.aqp import AqpProblem, build
from baloco.model import ComLimits, Scenario, parse_scenario
from baloco.trajectory import Discretization, Iteration, SolverHistory, Termination, Trajectory
from builders import SHORT, foot, scenario_data

SWAY = scenario_data(  # both feet down, the CoM 2 cm sideways over 1 s: the straight line is balanced
    [foot("left_foot", (0.0, 0.1, 0.0)), foot("right_foot", (0.0, -0.1, 0.0))],
    name="sway",
    duration=1.0,
    initial_position=(0.0, 0.0, 0.6),
    final_position=(0.0, 0.02, 0.6),
)


@dataclass(frozen=True)
class ToyOptions:
    """The toy's options: only the progress callback every method takes."""

    progress: Callable[[Iteration], None] | None = None


def toy_build(scenario: Scenario, limits: ComLimits | None) -> AqpProblem:
    """aqp's arrays (the toy ignores limits and refuses regions, as it declares)."""
    if scenario.has_regions:
        raise UnsupportedError("toy", "contact regions", "it plans fixed contacts only")
    return build(scenario, limits)


def toy_run(problem: AqpProblem, options: ToyOptions, warm: WarmStart) -> Trajectory:
    """The straight line from x0 to xf (the fixed tail pinned), not judged."""
    line = problem.scenario.straight_line(problem.scenario.times)
    assert line is not None
    line[0] = problem.x0
    line[len(line) - len(problem.tail) :] = problem.tail
    record = Iteration(0.0, 0.0, 0.0, "line")
    if options.progress is not None:
        options.progress(record)
    return Trajectory.planned(
        problem.scenario,
        "toy",
        Discretization.FINITE_DIFFERENCE,
        com=line,
        com_velocity=np.vstack([problem.v0, np.diff(line, axis=0) / problem.dt]),
        com_acceleration=problem.accelerations(line),
        alpha=[np.zeros(s.size) for s in problem.scenario.contact_sets[: problem.num_rows]],
        solver=SolverHistory((record,), Termination.CONVERGED),
    )


TOY: Method[ToyOptions, AqpProblem] = Method(
    "toy", ToyOptions, toy_build, toy_run, "the straight line", formulation=Formulation.ACCELERATION
)


@pytest.fixture
def toy() -> Iterator[Method[ToyOptions, AqpProblem]]:
    """The toy, registered for one test."""
    with registered(TOY) as method:
        yield method
    assert "toy" not in METHODS


@pytest.mark.parametrize("data", [SWAY, SHORT], ids=["sway", "short-step"])
def test_the_toy_s_plan_gets_the_independent_check_s_verdict(toy: Method[ToyOptions, AqpProblem], data: dict) -> None:
    """baloco.solve with the toy returns its line with the status check_balance gives the same rows (balanced on
    the sway, not on the step, whose line leaves the stance foot), and a capturability certificate."""
    scenario = parse_scenario(data)
    plan = baloco.solve(scenario, method="toy")
    assert plan.method == "toy" and plan.terminal is not None
    report = check_balance(scenario, plan)
    assert plan.is_balanced == report.balanced
    assert plan.is_balanced == (data is SWAY)
    assert plan.task is not None and plan.task.done == (data is SWAY)


def test_the_toy_refuses_what_it_does_not_declare(toy: Method[ToyOptions, AqpProblem]) -> None:
    """A method without force limits is refused on a scenario with max_force (UnsupportedError naming it)."""
    limited = json.loads(json.dumps(SWAY))
    limited["contacts"][0]["max_force"] = 300.0
    with pytest.raises(UnsupportedError, match="toy"):
        baloco.solve(parse_scenario(limited), method="toy")


def test_the_controller_plans_windows_with_the_toy(toy: Method[ToyOptions, AqpProblem]) -> None:
    """The controller plans each window with the registered toy, read from its registration only: an
    acceleration method gets no free start (the window keeps the measured a_0), each window plan's status is
    the independent check's, its command holds a_0; the closed loop of the sway stands and its rows are judged."""
    scenario = parse_scenario(SWAY)
    controller = mpc.Controller(scenario, mpc.MpcOptions(method="toy", horizon=0.8))
    state = State(0.0, scenario.initial_position, scenario.initial_velocity, np.zeros(3))
    for _ in range(3):
        window = controller.plan(state)
        assert window.trajectory is not None and window.trajectory.method == "toy"
        assert window.window.initial_acceleration is not None
        assert window.balanced == check_balance(window.window, window.trajectory).balanced
        np.testing.assert_array_equal(window.command(0.5 * scenario.dt), window.trajectory.com_acceleration[0])
        end = window.trajectory
        state = State(state.time + scenario.dt, end.com[1], end.com_velocity[1], end.com_acceleration[0])
    closed = mpc.run(scenario, mpc.MpcOptions(method="toy", horizon=0.8))
    assert not closed.fell
    rows = closed.trajectory()
    assert rows.is_balanced == check_balance(scenario, rows).balanced


def test_the_cli_solves_and_runs_the_toy(toy: Method[ToyOptions, AqpProblem], tmp_path: Path) -> None:
    """`baloco solve X --method toy` writes the toy's plan with the check's verdict and exits 0 when the task is
    done (3 when not); `baloco mpc X --method toy` writes a closed loop planned by it."""
    for data, status in ((SWAY, EXIT_OK), (SHORT, EXIT_NOT_BALANCED)):
        path = tmp_path / f"{data['name']}.json"
        path.write_text(json.dumps(data), encoding="utf-8")
        out = tmp_path / f"{data['name']}-toy.json"
        assert main(["solve", str(path), "--method", "toy", "--quiet", "--out", str(out)]) == status
        written = Trajectory.load(out)
        assert written.method == "toy"
        assert written.is_balanced == check_balance(parse_scenario(data), written).balanced
    closed = tmp_path / "sway-mpc.json"
    sway = tmp_path / "sway.json"
    assert main(["mpc", str(sway), "--method", "toy", "--horizon", "0.8", "--quiet", "--out", str(closed)]) == EXIT_OK
    assert json.loads(closed.read_text(encoding="utf-8"))["closed_loop"]["method"] == "toy"


def test_kernels_load_once_before_any_clock() -> None:
    """A method's kernels are loaded once per process, before its first run (so outside every timed solve and
    every controller period), and a process's first controller of it then plans its warm-up windows before any
    period (a second one none); a second prepare takes no time and an unknown method is refused."""
    calls: list[str] = []

    def kernels() -> None:
        calls.append("kernels")

    def counted_run(problem: AqpProblem, options: ToyOptions, warm: WarmStart) -> Trajectory:
        calls.append("run")
        return toy_run(problem, options, warm)

    method = dataclasses.replace(TOY, name="toy-kernels", run=counted_run, kernels=kernels)
    with registered(method):
        mpc.Controller(parse_scenario(SWAY), mpc.MpcOptions(method="toy-kernels"))
        warm_up = ["run"] * mpc.WARM_UP_PERIODS
        assert calls == ["kernels", *warm_up]
        mpc.Controller(parse_scenario(SWAY), mpc.MpcOptions(method="toy-kernels"))
        baloco.solve(parse_scenario(SWAY), method="toy-kernels")
        baloco.solve(parse_scenario(SWAY), method="toy-kernels")
        assert calls == ["kernels", *warm_up, "run", "run"]
        assert prepare("toy-kernels") == 0.0
    with pytest.raises(OptionError):
        prepare("toy-kernels")
