"""The task verdict, the stopping-continuation check and the contact warnings, on analytical cases."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from baloco.balance import check_balance
from baloco.balance.usage import contact_warnings
from baloco.balance.verdict import FINAL_POSITION_TOLERANCE, check_stop, limit_reasons_of, task_verdict
from baloco.model import ComConstraint, ComLimits, Scenario, parse_scenario
from baloco.trajectory import Discretization, StopRows, Terminal, Trajectory, Verdict
from builders import builtin

MASS = 30.0
G = 9.81


def pad_scenario(contacts: list[dict[str, Any]] | None = None, final: list[float] | None = None) -> Scenario:
    """A 1 m x 1 m pad at the origin (support |x|, |y| <= 0.5), 1 s at dt = 0.1, no friction limit."""
    pad = {"name": "pad", "shape": {"rectangle": [1.0, 1.0]}, "phases": [{"start": 0.0, "position": [0, 0, 0]}]}
    com: dict[str, Any] = {"initial_position": [0.0, 0.0, 0.6], "max_acceleration": 5.0}
    if final is not None:
        com["final_position"] = final
    return parse_scenario(
        {
            "name": "pad",
            "robot": {"mass": MASS},
            "timing": {"dt": 0.1, "duration": 1.0},
            "com": com,
            "contacts": [pad, *(contacts or [])],
        }
    )


def standing(scenario: Scenario, terminal: Terminal | None = None) -> Trajectory:
    """The CoM at rest at its initial position for the whole horizon (finite-difference rows)."""
    k = scenario.num_intervals
    sets = scenario.contact_sets[:k]
    return Trajectory(
        scenario=scenario.name,
        method="hand",
        discretization=Discretization.FINITE_DIFFERENCE,
        mass=scenario.mass,
        gravity=scenario.gravity,
        dt=scenario.dt,
        t=scenario.times,
        com=np.tile(scenario.initial_position, (k + 1, 1)),
        com_velocity=np.zeros((k + 1, 3)),
        com_acceleration=np.zeros((k, 3)),
        contact_points=[s.points for s in sets],
        contact_names=[list(s.names) for s in sets],
        alpha=[np.zeros(s.size) for s in sets],
        verdict=Verdict(terminal=terminal),
    )


def braking(x0: NDArray[np.float64], v0: float, deceleration: float, dt: float, t0: float) -> StopRows:
    """Constant deceleration along x from speed v0 to rest (exact samples of the motion), then a = 0."""
    duration = v0 / deceleration
    n = round(duration / dt)
    t = t0 + np.arange(n + 1) * dt
    tau = t - t0
    x = np.tile(x0, (n + 1, 1))
    x[:, 0] += v0 * tau - deceleration * tau**2 / 2
    v = np.zeros((n + 1, 3))
    v[:, 0] = v0 - deceleration * tau
    a = np.zeros((n + 1, 3))
    a[:-1, 0] = -deceleration
    return StopRows(t, x, v, a)


def moving_end(scenario: Scenario, speed: float) -> Trajectory:
    """``standing`` but with a last velocity row of ``speed`` along x (only the end state matters here)."""
    plan = standing(scenario)
    velocity = plan.com_velocity.copy()
    velocity[-1, 0] = speed
    return plan.with_(com_velocity=velocity)


def test_braking_on_the_pad_is_a_valid_certificate() -> None:
    """Braking from 0.3 m/s at 1 m/s^2 over the pad: the ZMP stays 6 cm from the CoM, inside the pad, so every
    sample is balanced, the motion is exact and it ends at rest: the check accepts it."""
    scenario = pad_scenario()
    plan = moving_end(scenario, 0.3)
    stop = braking(plan.com[-1], 0.3, 1.0, 0.02, float(plan.t[-1]))
    report = check_stop(scenario, plan, stop)
    assert report.problems() == [] and report.valid


def test_braking_past_the_edge_is_rejected() -> None:
    """Braking that carries the CoM 0.6 m forward ends beyond the pad's edge at x = 0.5: its last position is not
    statically balanced (no usable point can hold M g there)."""
    scenario = pad_scenario()
    plan = moving_end(scenario, 0.6)
    stop = braking(plan.com[-1], 0.6, 0.3, 0.05, float(plan.t[-1]))  # travels 0.6^2 / (2 * 0.3) = 0.6 m
    problems = check_stop(scenario, plan, stop).problems()
    assert any("statically balanced" in p for p in problems)


def test_velocities_that_do_not_follow_the_accelerations_are_rejected() -> None:
    """A forged certificate whose velocities drop to zero while every acceleration says a = 0 is rejected."""
    scenario = pad_scenario()
    plan = moving_end(scenario, 0.3)
    stop = braking(plan.com[-1], 0.3, 1.0, 0.02, float(plan.t[-1]))
    forged = StopRows(stop.t, stop.com, stop.com_velocity, np.zeros_like(stop.com_acceleration))
    assert any("velocities and accelerations" in p for p in check_stop(scenario, plan, forged).problems())


def test_a_continuation_ending_in_motion_is_rejected() -> None:
    """A continuation whose last speed is 0.1 m/s is not at rest (contract: at most 1e-3 m/s)."""
    scenario = pad_scenario()
    plan = moving_end(scenario, 0.3)
    stop = braking(plan.com[-1], 0.3, 1.0, 0.02, float(plan.t[-1]))
    cut = StopRows(stop.t[:11], stop.com[:11], stop.com_velocity[:11], stop.com_acceleration[:11])
    assert any("not at rest" in p for p in check_stop(scenario, plan, cut).problems())


def test_standing_plan_with_its_one_sample_stop_is_done() -> None:
    """Standing still over the pad's centre, with a one-sample stop, meets every condition of the task."""
    scenario = pad_scenario(final=[0.0, 0.0, 0.6])
    plan = standing(scenario)
    stop = StopRows(plan.t[-1:], plan.com[-1:], plan.com_velocity[-1:], np.zeros((1, 3)))
    plan = plan.with_verdict(Verdict(terminal=Terminal(True, stop)))
    task = task_verdict(scenario, plan, check_balance(scenario, plan))
    assert task.done and task.reasons == ()


def test_com_limits_the_plan_leaves_make_a_done_plan_not_done() -> None:
    """The standing plan at 0.6 m that meets every condition is not done within limits z <= 0.5 m on every
    sample (named romeo's): one reason, listed last, with every sample's time and the 100 mm excess; within
    z <= 0.7 m it stays done, and limits_reasons_of finds exactly the limits' reason."""
    scenario = pad_scenario(final=[0.0, 0.0, 0.6])
    plan = standing(scenario)
    stop = StopRows(plan.t[-1:], plan.com[-1:], plan.com_velocity[-1:], np.zeros((1, 3)))
    plan = plan.with_verdict(Verdict(terminal=Terminal(True, stop)))

    def ceiling(height: float) -> ComLimits:
        row = ComConstraint(np.array([[0.0, 0.0, 1.0]]), np.array([height]))
        return ComLimits.of([row] * len(plan.com), "romeo")

    task = task_verdict(scenario, plan, check_balance(scenario, plan), ceiling(0.5))
    assert not task.done and len(task.reasons) == 1
    assert task.reasons[0].startswith("the CoM is outside the kinematic limits of romeo at t = 0, ")
    assert "(largest excess 100 mm)" in task.reasons[0]
    assert limit_reasons_of(task, ceiling(0.5)) == list(task.reasons)
    assert task_verdict(scenario, plan, check_balance(scenario, plan), ceiling(0.7)).done


def test_missing_the_final_position_is_a_reason() -> None:
    """A plan that stands still while the scenario asks to end 5 cm ahead misses its final position."""
    scenario = pad_scenario(final=[0.05, 0.0, 0.6])
    plan = standing(scenario)
    stop = StopRows(plan.t[-1:], plan.com[-1:], plan.com_velocity[-1:], np.zeros((1, 3)))
    plan = plan.with_verdict(Verdict(terminal=Terminal(True, stop)))
    task = task_verdict(scenario, plan, check_balance(scenario, plan))
    assert FINAL_POSITION_TOLERANCE < 0.05
    assert not task.done and any("from its final position" in r for r in task.reasons)


def test_no_terminal_block_is_not_done() -> None:
    """Without a stopping continuation the final state's capturability is not established: not done."""
    scenario = pad_scenario(final=[0.0, 0.0, 0.6])
    plan = standing(scenario)
    task = task_verdict(scenario, plan, check_balance(scenario, plan))
    assert not task.done and any("capturability" in r for r in task.reasons)


def test_acceleration_above_the_bound_is_a_reason() -> None:
    """A row with |a_x| = 12 m/s^2 against max_acceleration 5 m/s^2 is reported with its time."""
    scenario = pad_scenario(final=[0.0, 0.0, 0.6])
    plan = standing(scenario)
    acceleration = plan.com_acceleration.copy()
    acceleration[3, 0] = 12.0
    task = task_verdict(scenario, plan.with_(com_acceleration=acceleration), check_balance(scenario, plan))
    assert any("exceeds max_acceleration" in r and "t = 0.3" in r for r in task.reasons)


@pytest.mark.parametrize(
    ("hand", "expected"),
    [
        ({"position": [0.3, 0.0, 0.72], "normal": [0, 0, 1]}, "normal points away"),  # a table top above the CoM
        ({"position": [0.6, 0.0, 0.9], "normal": [1, 0, 0]}, "normal points away"),  # into the wall: sign error
        ({"position": [0.6, 0.0, 0.9], "normal": [-1, 0, 0], "friction": 0.1}, "never contains the CoM"),
    ],
)
def test_unusable_hands_are_named(hand: dict[str, Any], expected: str) -> None:
    """A hand above the CoM on a table top, a wall normal with the wrong sign, and a wall too slippery for the CoM's
    direction (|tangential| / normal distance = 0.3 / 0.6 = 0.5 > mu = 0.1) are each named with their phase."""
    contact = {
        "name": "right_hand",
        "shape": {"point": True},
        "normal": hand["normal"],
        "phases": [{"start": 0.2, "end": 0.8, "position": hand["position"]}],
    }
    if "friction" in hand:
        contact["friction"] = hand["friction"]
    scenario = pad_scenario([contact], final=[0.0, 0.0, 0.6])
    plan = standing(scenario)
    warnings = contact_warnings(scenario, [plan.com])
    assert [(w.contact, w.phase) for w in warnings] == [("right_hand", 0)]
    assert expected in warnings[0].reason and "0.2 s" in str(warnings[0])


def test_a_usable_hand_is_not_named() -> None:
    """A hand on a wall 0.6 m ahead, facing the CoM (normal -x, no friction limit), is usable: no warning."""
    contact = {
        "name": "right_hand",
        "shape": {"point": True},
        "normal": [-1, 0, 0],
        "phases": [{"start": 0.2, "end": 0.8, "position": [0.6, 0.0, 0.9]}],
    }
    scenario = pad_scenario([contact], final=[0.0, 0.0, 0.6])
    assert contact_warnings(scenario, [standing(scenario).com]) == []


def _in_cone_by_lp(points: NDArray[np.float64], com: NDArray[np.float64], demand: NDArray[np.float64]) -> bool:
    """Whether demand = sum_j alpha_j (c_j - x), alpha >= 0, holds within 1e-3 |demand| (an LP, not NNLS)."""
    from scipy.optimize import linprog

    if len(points) == 0:
        return False
    generators = (points - com).T  # (3, n)
    slack = 1e-3 * float(np.linalg.norm(demand))
    n = generators.shape[1]
    # |G alpha - demand|_inf <= slack / sqrt(3)  (inside the 2-norm ball of radius slack)
    a_ub = np.vstack([generators, -generators])
    b_ub = np.concatenate([demand + slack / np.sqrt(3), -demand + slack / np.sqrt(3)])
    result = linprog(np.zeros(n), A_ub=a_ub, b_ub=b_ub, bounds=[(0, None)] * n, method="highs")
    return bool(result.status == 0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["walk", "walk-hand", "stairs", "jump"])
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_builtin_stops_are_balanced_by_an_independent_lp(name: str, method: str) -> None:
    """Each built-in plan's stopping continuation starts at the plan's final state, has every sample's M (g - a) in
    the cone of the last sample's usable points (an LP, not the check's NNLS), follows the trapezoidal rule within
    2 mm, respects max_acceleration and ends at rest (|v| <= 1e-3 m/s) with a statically balanced position."""
    import baloco
    from baloco.balance import usable_mask

    scenario = builtin(name)
    plan = baloco.solve(scenario, method=method)
    assert plan.terminal is not None and plan.terminal.capturable and plan.terminal.stop is not None
    stop = plan.terminal.stop
    contacts = scenario.contact_sets[-1]
    np.testing.assert_allclose(stop.com[0], plan.com[-1], atol=1e-9)
    np.testing.assert_allclose(stop.com_velocity[0], plan.com_velocity[-1], atol=1e-9)
    steps = np.diff(stop.t)[:, None]
    trapezoid = stop.com[:-1] + (stop.com_velocity[:-1] + stop.com_velocity[1:]) * steps / 2
    assert np.max(np.linalg.norm(stop.com[1:] - trapezoid, axis=1)) <= 2e-3
    assert np.max(np.abs(stop.com_acceleration)) <= scenario.max_acceleration * (1 + 1e-6)
    assert np.linalg.norm(stop.com_velocity[-1]) <= 1e-3
    rows = [(x, a) for x, a in zip(stop.com, stop.com_acceleration, strict=True)] + [(stop.com[-1], np.zeros(3))]
    for x, a in rows:
        usable = usable_mask(contacts.points, contacts.normals, contacts.friction, x)
        demand = scenario.mass * (scenario.gravity - a)
        assert _in_cone_by_lp(contacts.points[usable], x, demand)
    assert plan.task is not None and plan.task.done


ISSUE_SCENARIOS = ["table-edge", "table-top", "side-step-wall", "ramp-step"]


@pytest.mark.slow
@pytest.mark.parametrize("name", ISSUE_SCENARIOS)
def test_both_methods_read_the_issue_scenarios_alike(name: str) -> None:
    """aqp and fppsca reach the same task verdict on the table edge, the table top (hands above the CoM, which
    neither method may force the CoM towards), a side step with a hand on a wall and a step onto a 10 degree ramp;
    the unusable table-top hands are named in both verdicts' warnings."""
    from pathlib import Path

    import baloco

    scenario = baloco.load_scenario(Path(__file__).parents[2] / "examples" / "scenarios" / f"{name}.yaml")
    verdicts = [baloco.solve(scenario, method=m).task for m in ("aqp", "fppsca")]
    assert all(v is not None for v in verdicts)
    assert verdicts[0].done == verdicts[1].done  # type: ignore[union-attr]
    if name == "table-top":
        for task in verdicts:
            assert {w.split("'")[1] for w in task.warnings} == {"left_hand", "right_hand"}  # type: ignore[union-attr]


@pytest.mark.slow
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_required_final_velocity_and_acceleration_are_met(method: str) -> None:
    """With com.final_velocity = 0 and com.final_acceleration = 0 required, both methods end at rest: the last
    velocity row, recomputed from the positions (aqp: (x_K - x_{K-1}) / dt) or integrated from the accelerations
    (fppsca: the trapezoidal rule of a piecewise-linear a), is zero, and so is the last acceleration row."""
    import dataclasses

    import baloco

    scenario = dataclasses.replace(builtin("walk"), final_velocity=np.zeros(3), final_acceleration=np.zeros(3))
    plan = baloco.solve(scenario, method=method, terminal=False)
    if method == "aqp":
        last_velocity = (plan.com[-1] - plan.com[-2]) / plan.dt
    else:
        a = plan.com_acceleration
        last_velocity = scenario.initial_velocity + plan.dt * (a[0] / 2 + a[1:-1].sum(axis=0) + a[-1] / 2)
    np.testing.assert_allclose(last_velocity, 0.0, atol=1e-6)
    np.testing.assert_allclose(plan.com_acceleration[-1], 0.0, atol=1e-6)
    assert plan.is_balanced


@pytest.mark.slow
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_the_wide_table_edge_is_not_done_with_either_method(method: str) -> None:
    """The table edge with the hands 0.2 m either side of the CoM's path (the shipped example has them at 0.1 m):
    at the final CoM the hands leave their friction cones and the feet alone cannot hold the CoM past the toe
    edge, so no rest position exists: the plan is not done with either method, whatever its residuals."""
    from pathlib import Path

    import baloco

    scenario = baloco.load_scenario(Path(__file__).parents[2] / "examples" / "scenarios" / "table-edge.yaml")
    for name, y in (("left_hand", 0.2), ("right_hand", -0.2)):
        scenario = scenario.move_phase(name, 0, position=[0.35, y, 0.7])
    plan = baloco.solve(scenario, method=method)
    assert plan.task is not None and not plan.task.done
    assert any(reason.startswith("the final state is not capturable") for reason in plan.task.reasons)
