"""The balance margin the check reports (``balance_margin``), against closed forms and the margin planned."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numpy.typing import NDArray

from baloco.balance import check_balance
from baloco.model import Scenario
from baloco.trajectory import Discretization, Trajectory
from builders import foot, make_scenario, phase_data

MASS = 36.66
LENGTH, WIDTH = 0.283, 0.1045  # the builders' foot
HEIGHT = 0.6  # [m] the CoM above the floor
MU = 0.8


def _one_foot(duration: float = 0.5, com: tuple[float, float] = (0.0, 0.0)) -> Scenario:
    at = (*com, HEIGHT)
    feet = [foot("right_foot", (0.0, 0.0, 0.0))]
    return make_scenario(feet, duration=duration, initial_position=at, final_position=at)


def _rows(scenario: Scenario, com: NDArray[np.float64], acceleration: NDArray[np.float64]) -> Trajectory:
    """A plan on ``scenario`` with these positions and accelerations, the velocities their differences."""
    rows = scenario.num_intervals
    velocity = np.vstack([np.zeros(3), np.diff(com, axis=0) / scenario.dt])
    return Trajectory.planned(
        scenario,
        "test",
        Discretization.FINITE_DIFFERENCE,
        com=com,
        com_velocity=velocity,
        com_acceleration=acceleration,
        alpha=[np.zeros(s.size) for s in scenario.contact_sets[:rows]],
    )


def test_static_com_over_a_known_point() -> None:
    """A static CoM at (d, e) above one foot presses at (d, e): its CoP margin is 1 - max(|d| / (L/2),
    |e| / (W/2)) at every row, and the vertical force is atan(mu) inside its cone."""
    d, e = 0.05, -0.01
    scenario = _one_foot(com=(d, e))
    rows = scenario.num_intervals
    com = np.tile([d, e, HEIGHT], (rows + 1, 1))
    report = check_balance(scenario, _rows(scenario, com, np.zeros((rows, 3))))
    assert report.balanced
    assert report.margins is not None
    expected = 1 - max(abs(d) / (LENGTH / 2), abs(e) / (WIDTH / 2))
    assert np.allclose(report.margins.cop, expected, atol=1e-9)
    assert np.allclose(report.margins.friction_angle, math.atan(MU), atol=1e-9)


def test_accelerating_com_presses_at_the_zmp() -> None:
    """With a horizontal acceleration a the force M (a - g) meets the floor at the ZMP x - a h / |g|, so the
    CoP margin is 1 - |x - a h / |g|| / (L/2), and the force leans atan(a / |g|) towards the cone's edge."""
    scenario = _one_foot(duration=0.3)
    rows, dt, a = scenario.num_intervals, scenario.dt, 1.5
    i = np.arange(rows + 1)
    com = np.zeros((rows + 1, 3))
    com[:, 0] = a * dt**2 * i * (i + 1) / 2  # v_i = a dt i, a_i = a: the finite-difference rows of a constant a
    com[:, 2] = HEIGHT
    acceleration = np.tile([a, 0.0, 0.0], (rows, 1))
    report = check_balance(scenario, _rows(scenario, com, acceleration))
    assert report.balanced
    assert report.margins is not None
    zmp = com[:rows, 0] - a * HEIGHT / 9.81
    assert np.allclose(report.margins.cop, 1 - np.abs(zmp) / (LENGTH / 2), atol=1e-9)
    assert np.allclose(report.margins.friction_angle, math.atan(MU) - math.atan(a / 9.81), atol=1e-9)


def test_stored_forces_outside_the_foot_give_a_negative_margin() -> None:
    """The margin is read from the stored contact forces: a force whose line through the CoM meets the floor
    0.2 m ahead of the foot's centre (beyond its 0.1415 m half-length) has the margin 1 - 0.2 / 0.1415 < 0."""
    scenario = _one_foot()
    rows = scenario.num_intervals
    com = np.tile([0.0, 0.0, HEIGHT], (rows + 1, 1))
    plan = _rows(scenario, com, np.zeros((rows, 3)))
    weight = MASS * 9.81
    force = np.tile([-0.2 / HEIGHT * weight, 0.0, weight], (rows, 1))  # along x - CoP, with CoP = (0.2, 0, 0)
    plan = plan.with_(details=dataclasses.replace(plan.details, stored_forces={"right_foot": force}))
    margins = check_balance(scenario, plan).margins
    assert margins is not None
    assert np.allclose(margins.cop, 1 - 0.2 / (LENGTH / 2), atol=1e-9)
    assert np.all(margins.cop < 0)


def test_flight_rows_have_no_margin() -> None:
    """A row with no contact has no centre of pressure and no cone: null (NaN) in both."""
    phases = [phase_data(0.0, (0.0, 0.0, 0.0), end=0.2), phase_data(0.4, (0.0, 0.0, 0.0))]
    scenario = make_scenario(
        [foot("right_foot", phases=phases)], duration=0.6, final_position=(0.0, 0.0, HEIGHT), max_acceleration=10.0
    )
    rows = scenario.num_intervals
    com = np.tile([0.0, 0.0, HEIGHT], (rows + 1, 1))
    margins = check_balance(scenario, _rows(scenario, com, np.zeros((rows, 3)))).margins
    assert margins is not None
    flight = np.array([s.is_flight for s in scenario.contact_sets[:rows]])
    assert flight.any()
    assert np.all(np.isnan(margins.cop[flight])) and np.all(np.isnan(margins.friction_angle[flight]))
    assert not np.isnan(margins.cop[~flight]).any()
