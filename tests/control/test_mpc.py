"""Tests of the receding-horizon controller (baloco.mpc)."""

from __future__ import annotations

import json
import re
from typing import Any

import numpy as np
import pytest

from baloco.balance import check_balance
from baloco.cli import main
from baloco.control import mpc
from baloco.control.plant import Disturbances, Push, State
from baloco.methods import METHODS
from baloco.model import Scenario, parse_scenario
from baloco.trajectory import Trajectory
from builders import SHORT, builtin


def short() -> Scenario:
    return parse_scenario(SHORT)


def at_rest(scenario: Scenario, t: float) -> State:
    return State(t, scenario.initial_position, scenario.initial_velocity, scenario.initial_acceleration)


@pytest.mark.parametrize(
    ("start", "horizon"),
    [
        (0.3, 0.5),  # starts mid double support, contains the 0.6 s lift-off, ends mid single support
        (0.7, 0.4),  # starts and ends inside the single-support phase
        (1.2, 0.8),  # contains the 1.3 s touch-down and the 1.9 s lift-off
        (0.6, 0.7),  # starts exactly at a switch, ends exactly at one
        (4.0, 1.6),  # runs past the scenario's end
    ],
)
def test_window_contacts_match_the_scenario(start: float, horizon: float) -> None:
    """Window sample m has the scenario's contact points at start + m dt (past the end: its last sample's)."""
    scenario = builtin("walk-hand")
    window = mpc.cut_window(scenario, start, horizon, at_rest(scenario, start))
    assert window.num_intervals == round(horizon / scenario.dt)
    for m, contacts in enumerate(window.contact_sets):
        t = min(start + m * scenario.dt, scenario.duration)
        expected = scenario.contact_points_at(t)
        assert contacts.names == expected.names, (m, t)
        np.testing.assert_allclose(contacts.points, expected.points)
    for contact in window.contacts:
        for phase in contact.phases:
            assert 0.0 <= phase.start <= window.duration + 1e-9


@pytest.mark.parametrize("start", [0.0, 1.2, 1.8, 2.5, 4.0])
def test_touch_down_delay_makes_a_new_contact_one_period_late(start: float) -> None:
    """With a delay of one period, window sample m >= 1 has the scenario's contacts active both at
    start + m dt and one period before (a touch-down sample lacks the new contact, a lift-off sample
    the lifted one), except at an exchange, where a contact is placed as another lifts: there it has
    the scenario's contacts."""
    scenario = builtin("walk-hand")
    dt = scenario.dt
    window = mpc.cut_window(scenario, start, 1.6, at_rest(scenario, start), touch_down_delay=dt)

    def active(contacts: Any) -> set[tuple[str, tuple[float, ...]]]:
        return {(name, tuple(np.round(point, 9))) for name, point in zip(contacts.names, contacts.points, strict=True)}

    for m, contacts in enumerate(window.contact_sets[1:], start=1):
        t = start + m * dt
        now, before = (
            active(scenario.continued_contact_points_at(t)),
            active(scenario.continued_contact_points_at(t - dt)),
        )
        expected = now if before - now else now & before
        assert active(contacts) == expected, (m, t)


def test_window_margin_shrinks_feet() -> None:
    """A support margin moves every foot corner that far inwards along both foot axes."""
    scenario = builtin("walk")
    plain = mpc.cut_window(scenario, 0.0, 0.4, at_rest(scenario, 0.0))
    shrunk = mpc.cut_window(scenario, 0.0, 0.4, at_rest(scenario, 0.0), support_margin=0.01)
    delta = np.abs(plain.contact_sets[0].points - shrunk.contact_sets[0].points)
    np.testing.assert_allclose(delta[:, :2], 0.01, atol=1e-12)


def test_window_reference_and_end() -> None:
    """The window's reference is the scenario's target at t + tau, breakpoints kept; its end is the target at t + H."""
    data = dict(
        SHORT,
        reference={
            "waypoints": [
                {"t": 0.0, "position": [0.14, 0, 0.6]},
                {"t": 0.75, "position": [0.2, 0, 0.55]},
                {"t": 1.6, "position": [0.27, 0, 0.6]},
            ]
        },
    )
    scenario = parse_scenario(data)
    window = mpc.cut_window(scenario, 0.5, 0.8, at_rest(scenario, 0.5))
    assert window.reference is not None
    for tau in np.linspace(0.0, 0.8, 33):
        np.testing.assert_allclose(window.reference.at(tau), scenario.reference.at(0.5 + tau), atol=1e-12)  # type: ignore[union-attr]
    np.testing.assert_allclose(window.final_position, scenario.reference.at(1.3))  # type: ignore[union-attr]
    plain = short()
    line = mpc.cut_window(plain, 0.4, 0.8, at_rest(plain, 0.4))
    x0, xf = plain.initial_position, plain.final_position
    assert xf is not None
    np.testing.assert_allclose(line.final_position, x0 + (1.2 / 1.6) * (xf - x0))
    past = mpc.cut_window(plain, 1.2, 0.8, at_rest(plain, 1.2))
    np.testing.assert_allclose(past.final_position, xf)


def test_window_initial_state_is_the_measurement() -> None:
    """The window starts from the measured position, velocity and acceleration."""
    scenario = short()
    state = State(0.5, np.array([0.2, -0.03, 0.61]), np.array([0.1, -0.2, 0.0]), np.array([0.3, 0.0, -0.1]))
    window = mpc.cut_window(scenario, 0.5, 0.6, state)
    np.testing.assert_array_equal(window.initial_position, state.position)
    np.testing.assert_array_equal(window.initial_velocity, state.velocity)
    np.testing.assert_array_equal(window.initial_acceleration, state.acceleration)


def test_free_start_window_leaves_the_acceleration_free() -> None:
    """With free_start the window's initial acceleration is None, and an fppsca plan of it is judged without a_0."""
    scenario = short()
    state = at_rest(scenario, 0.0)
    window = mpc.cut_window(scenario, 0.0, 0.8, state, free_start=True)
    assert window.initial_acceleration is None
    np.testing.assert_array_equal(window.initial_position, state.position)
    plan = mpc.solve(window, method="fppsca")
    assert check_balance(window, plan).balanced


def test_shift_advances_by_one_sample() -> None:
    """shift(rows)[i] = rows[i + 1], the last row repeated."""
    rows = np.arange(15.0).reshape(5, 3)
    shifted = mpc.shift(rows)
    np.testing.assert_array_equal(shifted[:-1], rows[1:])
    np.testing.assert_array_equal(shifted[-1], rows[-1])


def test_warm_start_of_a_jerk_plan_is_the_same_motion() -> None:
    """Integrating the shifted fppsca jerks from the plan's state at t_1 reproduces its samples t_2..t_K."""
    scenario = short()
    window = mpc.cut_window(scenario, 0.0, 0.8, at_rest(scenario, 0.0))
    plan = mpc.solve(window, method="fppsca")
    warm = METHODS["fppsca"].warm_start(plan)
    jerk = warm.initial_guess
    assert jerk is not None and warm.previous_acceleration is not None
    np.testing.assert_array_equal(warm.previous_acceleration, plan.com_acceleration[1])
    dt = plan.dt
    x, v, a = plan.com[1].copy(), plan.com_velocity[1].copy(), plan.com_acceleration[1].copy()
    for i in range(len(jerk) - 1):
        x, v, a = x + v * dt + a * dt**2 / 2 + jerk[i] * dt**3 / 6, v + a * dt + jerk[i] * dt**2 / 2, a + jerk[i] * dt
        np.testing.assert_allclose(x, plan.com[i + 2], atol=1e-9)


def test_warm_start_of_aqp_is_the_shifted_com() -> None:
    """aqp is warm-started with the previous CoM rows shifted by one period."""
    scenario = short()
    plan = mpc.solve(mpc.cut_window(scenario, 0.0, 0.8, at_rest(scenario, 0.0)), method="aqp")
    guess = METHODS["aqp"].warm_start(plan).initial_guess
    assert guess is not None
    np.testing.assert_array_equal(guess, mpc.shift(plan.com))


def test_undisturbed_closed_loop_walks_balanced() -> None:
    """Undisturbed, the closed loop reaches the end without falling, with consistent, balanced rows."""
    scenario = short()
    closed = mpc.run(scenario, mpc.MpcOptions(horizon=0.8))
    assert not closed.fell
    trajectory = closed.trajectory()
    report = check_balance(scenario, trajectory)
    assert report.kinematic_error < 1e-9
    assert report.balanced
    assert np.linalg.norm(closed.true_com[-1] - np.array([0.27, 0.0, 0.6])) < 0.02
    block = trajectory.details.closed_loop
    assert block is not None
    assert len(block.solve_seconds) == len(block.subproblems) == scenario.num_intervals
    # documented rows: velocity rows are the plant's true velocities at the samples
    np.testing.assert_allclose(trajectory.com_velocity, closed.true_velocity, atol=1e-12)


@pytest.mark.slow
def test_closed_loop_recovers_where_open_loop_falls() -> None:
    """A 6 N s sideways push is survived in closed loop but not by the replayed full-horizon plan."""
    scenario = short()
    disturbances = Disturbances(pushes=(Push(0.3, np.array([0.0, 6.0, 0.0])),))
    closed = mpc.run(scenario, mpc.MpcOptions(horizon=0.8, settle=0.5), disturbances)
    plan = mpc.full_plan(scenario)
    assert not mpc.replay(scenario, plan, settle=0.5).fell
    assert not closed.fell
    assert mpc.replay(scenario, plan, disturbances, settle=0.5).fell


def test_cli_mpc_writes_the_closed_loop_and_a_fall_exits_3(tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    """`baloco mpc` writes a trajectory file with the closed_loop block after a fall, exits 3 (not done)
    and prints the fall's criterion with its numbers as the task's reason."""
    path = tmp_path / "short.yaml"
    path.write_text(__import__("json").dumps(SHORT), encoding="utf-8")
    out = tmp_path / "cl.json"
    assert main(["mpc", str(path), "--horizon", "0.8", "--push", "0.3:0,80,0", "--out", str(out)]) == 3
    printed = capsys.readouterr().out
    assert "task: NOT done" in printed
    assert re.search(r"the robot fell at t = [\d.]+ s \(uncatchable: .* [\d.]+ mm outside .* [\d.]+ m/s", printed)
    assert not json.loads(out.read_text(encoding="utf-8"))["task"]["done"]
    block = json.loads(out.read_text(encoding="utf-8"))["closed_loop"]
    assert block["fell"] is True and block["fall_time"] is not None
    assert block["pushes"] == [{"time": 0.3, "impulse": [0.0, 80.0, 0.0]}]
    for key in ("solve_seconds", "subproblems", "commanded_acceleration", "realized_acceleration"):
        assert len(block[key]) == 16
    loaded = Trajectory.load(out).details.closed_loop
    assert loaded is not None and loaded.fell and loaded.pushes[0].time == 0.3
    assert len(loaded.commanded_acceleration) == 16


def test_cli_mpc_bad_push(tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    """A malformed --push exits with status 2 and a clear message."""
    assert main(["mpc", "walk", "--push", "1.0:0,30", "--out", str(tmp_path / "x.json")]) == 2
    assert "T:IX,IY,IZ" in capsys.readouterr().err


@pytest.mark.slow
def test_fppsca_commands_are_realised_only_with_the_touch_down_delay() -> None:
    """Undisturbed on walk, the plant realises every fppsca command (largest shortfall of its NNLS below
    1e-9 m/s^2) with the touch-down delay; without it the jerk plan ramps, in the period before a foot
    lands, towards an acceleration that needs that foot (shortfall above 0.1 m/s^2)."""
    scenario = builtin("walk")

    def largest_shortfall(delay: bool) -> float:
        closed = mpc.run(scenario, mpc.MpcOptions(method="fppsca", touch_down_delay=delay))
        return max(period.record.shortfall for period in closed.periods)

    assert largest_shortfall(True) < 1e-9
    assert largest_shortfall(False) > 0.1


@pytest.mark.slow
def test_fppsca_commands_are_realised_where_the_hand_replaces_a_foot() -> None:
    """Undisturbed on walk-hand, where the hand is placed as the right foot lifts (1.9 s) and lifts as
    it lands (2.6 s), the plant realises every fppsca command (largest shortfall below 1e-9 m/s^2): the
    period before such an exchange holds a_0 instead of ramping to an a_1 that needs the new contact."""
    closed = mpc.run(builtin("walk-hand"), mpc.MpcOptions(method="fppsca"))
    held = [period.plan is not None and mpc.makes_contact(period.plan.window) for period in closed.periods]
    assert sum(held) == 2
    assert max(period.record.shortfall for period in closed.periods) < 1e-9


@pytest.mark.slow
def test_fppsca_catches_a_push_before_touch_down_that_aqp_catches() -> None:
    """walk, 3.75 N s to the right at t = 2.25 s on the left foot, 0.35 s before the right foot lands
    (the push map's no-hand single-right cell): aqp's closed loop catches it, and so does fppsca's."""
    disturbances = Disturbances(pushes=(Push(2.25, np.array([0.0, -3.75, 0.0])),), noise=0.0005)
    for method in ("aqp", "fppsca"):
        options = mpc.MpcOptions(method=method, settle=1.0).for_sensor(0.0005)
        closed = mpc.run(builtin("walk"), options, disturbances)
        assert not closed.fell, (method, closed.fall_reason)
