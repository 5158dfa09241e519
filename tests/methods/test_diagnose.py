"""Oracles of ``diagnose``: scenarios made infeasible on purpose get a repair whose amended scenario the
independent check judges done, and one no repair can save gets none."""

from __future__ import annotations

import pytest

from baloco import OptionError, check_balance, solve
from baloco.methods.diagnose import Bound, Diagnosis, DiagnosisStatus, RepairBounds, diagnose
from baloco.model import Scenario
from builders import builtin, foot, make_scenario, phase_data, point_contact

FAST = RepairBounds(radius=0.4, max_shift=0.3, max_extension=0.5, steps=3, phases=1)


def checked_done(scenario: Scenario) -> bool:
    """Whether a fresh plan of ``scenario`` passes check_balance on every row and does its task."""
    plan = solve(scenario)
    report = check_balance(scenario, plan)
    return bool(report.balanced) and plan.task is not None and plan.task.done


def lean(hand_end: float) -> Scenario:
    """Both feet at x = 0, the CoM starting leant on a wall at x = 0.6 with the right hand, ending upright:
    the hand holds it until it is over the feet."""
    hand = point_contact(
        "right_hand", normal=(-1, 0, 0), friction=0.8, phases=[phase_data(0.0, (0.6, 0, 0.6), hand_end)]
    )
    return make_scenario(
        [foot("left_foot", (0, 0.1, 0)), foot("right_foot", (0, -0.1, 0)), hand],
        duration=3.0,
        initial_position=(0.3, 0, 0.6),
        final_position=(0, 0, 0.6),
    )


def repaired(scenario: Scenario) -> Diagnosis:
    """The scenario is not done, diagnose repairs it, and every repair's scenario is done by check_balance."""
    assert not checked_done(scenario)
    found = diagnose(scenario, bounds=FAST)
    assert found.status is DiagnosisStatus.REPAIRED
    assert found.unbalanced_times
    for repair in found.repairs:
        assert 0 < repair.amount <= repair.bound
        assert repair.scenario is not None and checked_done(repair.scenario), repair.words
    return found


@pytest.mark.slow
def test_a_foothold_moved_too_far_is_moved_back() -> None:
    """walk with the left foot's middle step at x = 2.0 m (1.5 m too far): a foothold move back by at most
    the 0.4 m radius is among the repairs, and each repair's scenario is done by the check."""
    far = builtin("walk").move_phase("left_foot", 1, position=[2.0, 0.1, 0.0])
    moves = [r for r in repaired(far).repairs if r.kind == "move_foothold"]
    assert moves and all(r.direction is not None and r.direction[0] < 0 for r in moves)


@pytest.mark.slow
def test_a_hand_phase_cut_short_is_kept_longer() -> None:
    """The lean held by the hand for one sample only (end 0.1 s) is not done; with 0.2 s it is (an
    independent plan): diagnose finds a repair, each checked done."""
    assert checked_done(lean(0.2))
    repaired(lean(0.1))


@pytest.mark.slow
def test_a_step_raised_too_high_is_repaired() -> None:
    """walk with legs of 0.75 m reach and the left foot's middle step raised to z = 1.0 m: repaired, each
    repair checked done."""
    data = builtin("walk")
    legs = data
    for contact in data.contacts:
        legs = legs.with_contact(contact.__class__(**{**_fields(contact), "reach": 0.75}))
    high = legs.move_phase("left_foot", 1, position=[0.495, 0.1, 1.0])
    repaired(high)


def _fields(contact: object) -> dict[str, object]:
    names = ("name", "shape", "normal", "friction", "phases", "reach", "max_force", "grasp")
    return {n: getattr(contact, n) for n in names}


@pytest.mark.slow
def test_no_repair_within_the_bounds() -> None:
    """A foothold 3 m beyond the walk cannot be brought back within a 5 cm radius nor repaired in time:
    unrepaired, with the unbalanced times and a binding reason."""
    far = builtin("walk").move_phase("left_foot", 1, position=[3.5, 0.1, 0.0])
    found = diagnose(far, bounds=RepairBounds(radius=0.05, max_shift=0.1, max_extension=0.1, steps=1, phases=1))
    assert found.status is DiagnosisStatus.UNREPAIRED
    assert not found.repairs
    assert found.unbalanced_times and "binding" in found.reason


def test_a_done_plan_needs_no_repair() -> None:
    """walk is planned done: the diagnosis says so after one plan."""
    found = diagnose(builtin("walk"))
    assert found.status is DiagnosisStatus.DONE and found.solves == 1 and not found.repairs


def test_bound_names_are_the_json_values() -> None:
    """Every bound's value is its lower-case name (diagnosis.json's ``binding`` strings)."""
    assert all(b.value == b.name.lower() for b in Bound)


@pytest.mark.parametrize(("key", "value"), [("radius", -0.1), ("max_shift", float("inf")), ("steps", 1.5)])
def test_a_bad_bound_names_itself(key: str, value: float) -> None:
    """A negative, infinite or fractional bound is refused with an OptionError naming it."""
    with pytest.raises(OptionError) as error:
        RepairBounds(**{key: value})  # type: ignore[arg-type]
    assert error.value.option == key


def test_a_robot_s_torque_limits_are_relaxed_alone() -> None:
    """With a robot, the bounds relaxed in turn include its torque limits alone (the scenario unchanged, its
    kinematic limits kept, its torque limits dropped) besides all of its limits (both dropped); without a
    robot, neither."""
    from baloco.methods.diagnose.elastic import relaxations

    scenario = builtin("walk")
    with_robot = {bound: (relaxed, limits, torques) for bound, relaxed, limits, torques in relaxations(scenario, True)}
    assert with_robot[Bound.TORQUE_LIMITS] == (scenario, True, False)
    assert with_robot[Bound.COM_LIMITS] == (scenario, False, False)
    without = {bound for bound, *_ in relaxations(scenario, False)}
    assert Bound.TORQUE_LIMITS not in without and Bound.COM_LIMITS not in without
