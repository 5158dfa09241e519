"""Every key of a trajectory file judged against its scenario: tampered copies of real plans are rejected."""

from __future__ import annotations

import copy
from functools import cache
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import baloco
from baloco.balance import check_balance, task_verdict
from baloco.exceptions import TrajectoryFormatError, TrajectoryMismatchError
from baloco.trajectory.io import from_dict, to_dict
from builders import BAD_INPUT_TAMPERINGS, builtin, tamperings

PLANS = [
    pytest.param("walk", "aqp", id="walk-aqp"),
    pytest.param("fpp-walk", "fppsca", id="fpp-walk-fppsca", marks=pytest.mark.slow),
]


@cache
def plan_data(name: str, method: str) -> dict[str, Any]:
    """The file mapping of the default plan of built-in ``name`` with ``method``."""
    return to_dict(baloco.solve(builtin(name), method=method))


def judged(name: str, data: dict[str, Any]) -> tuple[bool, tuple[str, ...]]:
    """Whether the file ``data`` checks balanced on ``name``, and its task's reasons (none when done)."""
    scenario = builtin(name)
    trajectory = from_dict(baloco.Trajectory, copy.deepcopy(data), "tampered.json")
    report = check_balance(scenario, trajectory, require_forces=True)
    return report.balanced, task_verdict(scenario, trajectory, report, warn=False).reasons


@pytest.mark.parametrize(("name", "method"), PLANS)
def test_a_plan_read_back_is_balanced_and_done(name: str, method: str) -> None:
    """A solved plan's own file, read back, checks balanced and done: its stored forces and points are the
    check's own."""
    assert judged(name, plan_data(name, method)) == (True, ())


@pytest.mark.parametrize(("name", "method"), PLANS)
def test_each_tampering_is_rejected_with_its_reason(name: str, method: str) -> None:
    """Each tampering of a real plan (forces scaled, swapped or zeroed; points moved; a row emptied; names
    swapped; negative multipliers; mass or gravity changed; forces removed) is refused as not a plan of the
    scenario at the right key, or judged not balanced and not done with a reason that names it."""
    for what, (data, expected) in tamperings(plan_data(name, method)).items():
        if what in BAD_INPUT_TAMPERINGS:
            with pytest.raises(TrajectoryMismatchError) as caught:
                judged(name, data)
            assert caught.value.key.startswith(expected), what
            assert str(caught.value).startswith("<memory>: "), what
        else:
            balanced, reasons = judged(name, data)
            assert not balanced, what
            assert any(expected in reason for reason in reasons), (what, reasons)


def test_another_scenarios_plan_is_refused_with_what_differs() -> None:
    """The stairs' plan checked against the walk (same grid, a hand the walk does not have) is refused at the
    first row that names the hand, and the message says which scenario the file is a plan of."""
    data = plan_data("stairs", "aqp")
    with pytest.raises(TrajectoryMismatchError, match="the file is a plan of scenario 'stairs'") as caught:
        judged("walk", data)
    first = next(i for i, names in enumerate(data["contact_names"]) if "right_hand" in names)
    assert caught.value.key == f"contact_names[{first}]"


def test_contacts_listed_in_another_order_are_the_same_plan() -> None:
    """Listing a row's contacts in another order (points, names and multipliers together) changes nothing:
    the k-th point a row names is the k-th point of that contact."""
    data = copy.deepcopy(plan_data("walk", "aqp"))
    for i, names in enumerate(data["contact_names"]):
        order = sorted(range(len(names)), key=lambda j: names[j] != "right_foot")  # stable: right foot first
        for key in ("contact_points", "contact_names", "alpha"):
            data[key][i] = [data[key][i][j] for j in order]
    assert data["contact_names"][0][0] == "right_foot"
    assert judged("walk", data) == (True, ())


def test_a_broken_stop_makes_the_check_not_done() -> None:
    """A stopping continuation whose positions no longer follow its velocities is a reason."""
    data = copy.deepcopy(plan_data("walk", "aqp"))
    data["terminal"]["stop"]["com"][5][0] += 0.05
    balanced, reasons = judged("walk", data)
    assert balanced and any("stopping continuation fails the check" in r for r in reasons)


KINDS = ("force", "point", "alpha", "mass", "gravity")


@pytest.mark.slow
@given(
    kind=st.sampled_from(KINDS),
    row=st.integers(0, 44),
    size=st.floats(0.01, 1.0),
    sign=st.sampled_from((-1.0, 1.0)),
    axis=st.integers(0, 2),
)
@example(kind="mass", row=0, size=1.0, sign=-1.0, axis=0)  # a mass of 0: refused by the format itself
def test_random_tamperings_are_rejected(kind: str, row: int, size: float, sign: float, axis: int) -> None:
    """Any one of: a contact's force at a row scaled by 1 +- size (1-100 %), a contact point moved by
    size x 1 cm along an axis, a multiplier made negative, the mass scaled by 1 +- size, the gravity tilted by
    size x 1 m/s^2 makes the walk's plan rejected (bad input) or not balanced and not done."""
    data = copy.deepcopy(plan_data("walk", "aqp"))
    if kind == "force":
        name = max(data["contact_forces"], key=lambda c: np.linalg.norm(data["contact_forces"][c][row]))
        data["contact_forces"][name][row] = [(1 + sign * size) * f for f in data["contact_forces"][name][row]]
    elif kind == "point":
        data["contact_points"][row][0][axis] += sign * size * 0.01
    elif kind == "alpha":
        j = int(np.argmax(data["alpha"][row]))
        data["alpha"][row][j] = -size * data["alpha"][row][j]
    elif kind == "mass":
        data["mass"] *= 1 + sign * size
    else:
        data["gravity"][axis] += sign * size
    try:
        balanced, reasons = judged("walk", data)
    except (TrajectoryMismatchError, TrajectoryFormatError) as error:  # a mass scaled to 0 breaks the format
        assert error.key in ("mass", "gravity")
        return
    assert not balanced and reasons


@pytest.mark.slow
def test_a_jerk_plans_keys_are_judged() -> None:
    """fppsca's com_jerk must be the accelerations' differences over dt and its reference the scenario's
    target: either one changed makes the plan not balanced with that key named."""
    for key, change in (("com_jerk", 0.5), ("reference", 0.05)):
        data = copy.deepcopy(plan_data("fpp-walk", "fppsca"))
        data[key][10][0] += change
        balanced, reasons = judged("fpp-walk", data)
        assert not balanced and any(reason.startswith(f"{key} departs") for reason in reasons), key
