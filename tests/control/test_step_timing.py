"""Step timing adaptation: the next step made earlier, in the scenario, the file, the check and the closed loop."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco import Trajectory, check_balance, solve
from baloco.balance import judge
from baloco.control import mpc
from baloco.control.plant import Disturbances, Push, State
from baloco.exceptions import ScenarioError, TrajectoryFormatError
from baloco.model import TIME_EPS, Scenario
from baloco.model.timing import Step, earlier_step, earlier_touch_downs, next_steps, phase_times, with_phase_times
from baloco.view import Overlay, scene
from builders import builtin, examples

NOISE = 0.0005  # [m] the push map's measurement noise


def walk() -> Scenario:
    return builtin("walk")


def test_next_steps_of_the_walk_in_double_support():
    """At 1.6 s (both feet down) the walk's next steps are the right foot's landing at 2.6 s, lifted at 1.9 s,
    then the left foot's at 3.9 s, lifted at 3.2 s (the built-in file); by 3.2 s only the first."""
    assert next_steps(walk(), 1.6) == [Step("right_foot", 1, 1.9, 2.6), Step("left_foot", 2, 3.2, 3.9)]
    assert next_steps(walk(), 1.6, until=3.2) == [Step("right_foot", 1, 1.9, 2.6)]


def test_a_first_contact_is_a_step_without_lift_off():
    """walk-hand's hand touches the wall first at 1.9 s: after 1.6 s that is its next step, with no lift-off."""
    hand = [step for step in next_steps(builtin("walk-hand"), 1.6) if step.contact == "right_hand"]
    assert hand == [Step("right_hand", 0, None, 1.9)]


def test_no_step_after_the_last_touch_down():
    """After the walk's last touch-down (left foot, 3.9 s) there is no next step."""
    assert next_steps(walk(), 3.9) == []


@settings(max_examples=examples(40), deadline=None)
@given(
    now=st.integers(min_value=0, max_value=25).map(lambda k: k / 10),
    min_swing=st.sampled_from([0.0, 0.2, 0.4, 0.6]),
)
def test_an_earlier_step_keeps_the_past_and_the_shortest_swing(now: float, min_swing: float):
    """For any time and shortest swing, every earlier step offered leaves the contacts at samples before now
    unchanged, lifts the foot no earlier than now (or keeps a lift-off already made), keeps the swing at
    least min_swing, and lands before the scenario's touch-down and after now."""
    scenario = walk()
    step = next_steps(scenario, now)[0]
    for touch_down in earlier_touch_downs(step, now, min_swing, scenario.dt):
        made = earlier_step(scenario, step, touch_down, min_swing, now)
        if made is None:
            continue
        phases = made.contact(step.contact).phases
        lift_off = phases[step.index - 1].end
        assert lift_off is not None
        assert lift_off == step.lift_off or now - TIME_EPS <= lift_off
        assert phases[step.index].start - lift_off >= min_swing - TIME_EPS
        assert now < phases[step.index].start < step.touch_down
        past = [i for i, t in enumerate(scenario.times) if t < now - TIME_EPS]
        for i in past:
            assert made.contact_sets[i].names == scenario.contact_sets[i].names
            np.testing.assert_array_equal(made.contact_sets[i].points, scenario.contact_sets[i].points)


def test_a_lift_off_before_now_is_refused():
    """At 1.6 s the right foot cannot land at 1.7 s with a 0.4 s swing: it would have lifted at 1.3 s."""
    scenario = walk()
    step = next_steps(scenario, 1.6)[0]
    assert earlier_step(scenario, step, 1.7, 0.4, 1.6) is None


def test_a_lift_off_that_would_leave_the_robot_in_the_air_is_refused():
    """With the left foot lifting at 1.7 s, lifting the right foot at 1.6 s (to land at 2.0 s after a
    0.4 s swing) leaves no foot down over [1.7, 1.9): refused; landing at 2.4 s keeps its lift-off at 1.9 s
    and is not."""
    scenario = replace(walk(), max_acceleration=20.0).move_phase("left_foot", 1, end=1.7)
    step = next_steps(scenario, 1.5)[0]
    assert step.contact == "right_foot"
    assert earlier_step(scenario, step, 2.0, 0.4, 1.5) is None
    kept = earlier_step(scenario, step, 2.4, 0.4, 1.5)
    assert kept is not None and kept.contact("right_foot").phases[0].end == 1.9


def test_phase_times_round_trip_in_the_files_order():
    """phase_times lists each contact's phases in the file's order, and with_phase_times of them changes
    nothing: the contact sets at every sample are the scenario's."""
    scenario = walk()
    times = phase_times(scenario)
    assert times["right_foot"] == ((0.0, 1.9), (2.6, None))
    same = with_phase_times(scenario, times)
    assert [c.names for c in same.contact_sets] == [c.names for c in scenario.contact_sets]


def test_bad_phase_times_name_the_key():
    """Times for an unknown contact, a wrong number of phases, or overlapping phases are refused with the
    contact_times key."""
    scenario = walk()
    with pytest.raises(ScenarioError, match=r"contact_times\.nose"):
        with_phase_times(scenario, {"nose": ((0.0, None),)})
    with pytest.raises(ScenarioError, match=r"contact_times\.right_foot"):
        with_phase_times(scenario, {"right_foot": ((0.0, None),)})
    with pytest.raises(ScenarioError, match=r"contact_times\.right_foot.*overlap"):
        with_phase_times(scenario, {"right_foot": ((0.0, 2.0), (1.9, None))})


def retimed_plan() -> tuple[Scenario, Scenario, Trajectory]:
    """The walk, the walk with the right foot landing at 2.2 s, and an aqp plan made on the latter."""
    scenario = walk()
    step = next_steps(scenario, 1.6)[0]
    made = earlier_step(scenario, step, 2.2, 0.4, 1.6)
    assert made is not None
    plan = solve(made, method="aqp", terminal=False)
    return scenario, made, plan.with_(contact_times=phase_times(made))


def test_the_check_judges_a_plan_on_the_times_its_file_records():
    """A plan made with the right foot down from 2.2 s is judged on the contacts of that timing: the
    check's multipliers per row have the sizes of the retimed scenario's contact sets (8 points from 2.2 s
    on, where the scenario as given has 4 until 2.6 s)."""
    scenario, made, plan = retimed_plan()
    report = check_balance(scenario, plan)
    assert [len(a) for a in report.alpha] == [s.size for s in made.contact_sets[: len(plan.com_acceleration)]]
    row = round(2.3 / scenario.dt)
    assert len(report.alpha[row]) == 8 and scenario.contact_sets[row].size == 4


def test_the_verdict_warns_of_each_retimed_phase():
    """The task verdict of a retimed plan names the moved phase and both times as a warning, not a reason."""
    scenario, _, plan = retimed_plan()
    task = judge(scenario, plan).task
    assert task is not None
    assert any("right_foot's phase 1" in w and "2.2 s instead of 2.6 s" in w for w in task.warnings)
    assert not any("contact_times" in r for r in task.reasons)


def test_contact_times_round_trip_through_the_file():
    """contact_times written to the file are read back unchanged, null ends included."""
    _, made, plan = retimed_plan()
    back = Trajectory.from_dict(plan.to_dict())
    assert back.contact_times == phase_times(made)


@pytest.mark.parametrize(
    ("value", "key"),
    [
        ([[0.0, 1.9]], "contact_times"),
        ({"right_foot": []}, r"contact_times\.right_foot"),
        ({"right_foot": [[0.0, "1.9"]]}, r"contact_times\.right_foot\[0\]"),
        ({"right_foot": [[-1.0, None]]}, r"contact_times\.right_foot\[0\]"),
    ],
)
def test_a_bad_contact_times_key_is_refused_with_its_path(value: object, key: str):
    """A contact_times that is not {name: [[start, end], ...]} of times >= 0 is refused naming the key."""
    _, _, plan = retimed_plan()
    data = plan.to_dict()
    data["contact_times"] = value
    with pytest.raises(TrajectoryFormatError, match=key):
        Trajectory.from_dict(data)


@pytest.mark.slow
def test_step_timing_catches_a_double_support_push_the_fixed_timing_does_not():
    """A 20 N s forward push in the walk's double support (1.6 s) makes the closed loop fall with the
    scenario's timing; with step timing adaptation it survives, lands the right foot earlier with a swing
    of at least min_swing, the plant's contacts follow that timing, and the closed-loop file records it, with
    its rows' contacts made at that timing."""
    push = Disturbances(pushes=(Push(1.6, np.array([20.0, 0.0, 0.0])),), noise=NOISE)
    fixed = mpc.run(walk(), mpc.MpcOptions(settle=1.0).for_sensor(NOISE), push)
    assert fixed.fell
    options = mpc.MpcOptions(settle=1.0, step_timing=True).for_sensor(NOISE)
    run = mpc.start(walk(), options, push)
    closed = run.finish()
    assert not closed.fell
    assert closed.contact_times is not None
    (_, lift_off), (touch_down, _) = closed.contact_times["right_foot"]
    assert lift_off is not None and touch_down < 2.6 - TIME_EPS
    assert touch_down - lift_off >= options.min_swing - TIME_EPS
    right = run.plant.contacts_at(touch_down + 0.05)
    assert "right_foot" in right.names
    trajectory = closed.trajectory()
    assert "right_foot" in trajectory.contact_names[round(touch_down / walk().dt)]
    assert trajectory.contact_times == closed.contact_times


@pytest.mark.slow
def test_step_timing_leaves_an_undisturbed_walk_unchanged():
    """Undisturbed, every window plan of the walk is balanced, so step timing adaptation changes nothing:
    the same CoM rows and no contact_times."""
    options = mpc.MpcOptions()
    plain = mpc.run(walk(), options)
    timed = mpc.run(walk(), mpc.MpcOptions(step_timing=True))
    assert timed.contact_times is None
    np.testing.assert_array_equal(plain.true_com, timed.true_com)


@pytest.mark.slow
def test_the_controller_keeps_the_least_advance_whose_window_is_balanced():
    """After a 22 N s forward push in double support, a fresh controller's window at 1.7 s keeps the latest
    touch-down of the right foot whose window plan is balanced, as found by planning the window at every
    earlier touch-down in turn (the window of the scenario's timing is not balanced)."""
    scenario = walk()
    undisturbed = mpc.run(scenario, mpc.MpcOptions())
    row = round(1.7 / scenario.dt)
    pushed = undisturbed.true_velocity[row] + np.array([22.0 / scenario.mass, 0.0, 0.0])
    state = State(1.7, undisturbed.true_com[row], pushed, np.zeros(3))
    options = mpc.MpcOptions(step_timing=True, warm_start=False)

    def balanced(made: Scenario) -> bool:
        window = mpc.cut_window(made, 1.7, options.horizon, state, options.support_margin)
        return mpc.solve(window, terminal=False).is_balanced

    assert not balanced(scenario)
    step = next_steps(scenario, 1.7)[0]
    latest = None
    for touch_down in earlier_touch_downs(step, 1.7, options.min_swing, scenario.dt):
        made = earlier_step(scenario, step, touch_down, options.min_swing, 1.7)
        if made is not None and balanced(made):
            latest = touch_down
            break
    assert latest is not None
    controller = mpc.Controller(scenario, options)
    controller.plan(state)
    assert controller.scenario.contact("right_foot").phases[1].start == pytest.approx(latest)


def test_the_viewer_draws_the_supports_when_the_file_made_them():
    """The 3D viewer's right-foot support of a retimed plan starts when its file's contact_times say (2.2 s),
    not at the scenario's 2.6 s."""
    scenario, _, plan = retimed_plan()
    drawn = scene(scenario, [Overlay(plan, "plan")])["supports"]
    right = sorted(s["start"] for s in drawn if s["name"] == "right_foot")
    assert right == [0.0, 2.2]
