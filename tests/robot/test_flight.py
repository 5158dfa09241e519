"""Flight in the whole-body motion: the ballistic CoM targets and the momentum tasks of the IK."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("pink")

import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from pink import Configuration

from baloco.robot.dynamics import base_tolerance, dynamics
from baloco.robot.flight import ballistic_com, flight_samples, landing_intervals, momentum_weights
from baloco.robot.models import RobotModel, load_robot
from baloco.robot.momentum import AngularMomentumTask, FlightRow, FlightRowTask
from builders import builtin, examples


@settings(max_examples=examples(20), deadline=None)
@given(st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3), st.floats(0.3, 0.9))
def test_ballistic_com_has_gravity_as_its_flight_rows_finite_differences(offset: list[float], height: float) -> None:
    """On jump-romeo (one flight sample), any CoM path becomes, at its flight samples, one whose second finite
    differences there are exactly g, and every sample in contact keeps its position."""
    scenario = builtin("jump-romeo")
    flight = flight_samples(scenario)
    assert flight.sum() == 1
    t = scenario.times
    com = np.column_stack([np.sin(t) * offset[0], np.cos(t) * offset[1], height + offset[2] * t])
    out = ballistic_com(scenario, com)
    assert np.array_equal(out[~flight], com[~flight])
    for i in np.flatnonzero(flight):
        second = (out[i + 1] - 2 * out[i] + out[i - 1]) / scenario.dt**2
        assert second == pytest.approx(scenario.gravity, abs=1e-9)


def test_momentum_weights_fall_from_the_flight_sample_over_the_window() -> None:
    """jump-romeo's momentum weights (its one flight sample at t = 2.0 s, samples 0.05 s apart) are 1 - gap / 0.5
    at gap seconds from it: 1 at the flight, 0.9 at its neighbours, 0 from 0.5 s away, on 19 samples."""
    scenario = builtin("jump-romeo")
    weights = momentum_weights(scenario, 0.5)
    gap = np.abs(scenario.times - 2.0)
    assert weights == pytest.approx(np.clip(1.0 - gap / 0.5, 0.0, 1.0), abs=1e-9)
    assert (weights > 0).sum() == 19 and weights[np.argmin(gap)] == pytest.approx(1.0)


def test_landing_interval_is_the_one_after_the_touchdown_sample() -> None:
    """jump-romeo's landing interval ends at t = 2.10 s: the flight sample is 2.0 s, the touchdown 2.05 s."""
    scenario = builtin("jump-romeo")
    assert scenario.times[landing_intervals(scenario)] == pytest.approx([2.10])


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return load_robot("romeo")


def _configurations(robot: RobotModel, seed: int) -> list[NDArray[np.float64]]:
    """Three configurations near the reference posture, each a random small step from the one before."""
    rng = np.random.default_rng(seed)
    out = []
    q = robot.reference.copy()
    for _ in range(3):
        step = np.zeros(robot.model.nv)
        step[:6] = rng.normal(0.0, 0.01, 6)
        step[6:] = rng.normal(0.0, 0.02, robot.model.nv - 6)
        q = np.asarray(pin.integrate(robot.model, q, step))
        out.append(q)
    return out


def test_flight_row_task_is_the_verdicts_flight_residual_and_its_jacobian_its_derivative(robot: RobotModel) -> None:
    """The task's error at the third of three configurations is the dynamic verdict's base residual of the
    middle row in flight (no contact), in tolerance units; its Jacobian matches central finite differences."""
    scenario = builtin("jump-romeo")
    flight_at = int(np.flatnonzero(flight_samples(scenario))[0])
    before, row, after = _configurations(robot, 3)
    tolerance = base_tolerance(robot.mass, 0.01, 0.005)
    task = FlightRowTask(robot, 1.0)
    task.set_row(FlightRow(before, row, scenario.dt, tolerance))
    configuration = Configuration(robot.model, robot.model.createData(), after)
    q = np.tile(robot.reference, (len(scenario.times), 1))
    q[flight_at - 1 : flight_at + 2] = [before, row, after]
    verdict = dynamics(scenario, robot, q, tolerance)
    expected = verdict.base_wrench_residual[flight_at] / tolerance
    assert task.compute_error(configuration) == pytest.approx(expected, rel=1e-6, abs=1e-6)
    J = task.compute_jacobian(configuration)
    h = 1e-6
    for k in (0, 4, 9, 20):
        e = np.zeros(robot.model.nv)
        e[k] = h
        plus = Configuration(robot.model, robot.model.createData(), pin.integrate(robot.model, after, e))
        minus = Configuration(robot.model, robot.model.createData(), pin.integrate(robot.model, after, -e))
        numeric = (task.compute_error(plus) - task.compute_error(minus)) / (2 * h)
        assert J[:, k] == pytest.approx(numeric, rel=1e-3, abs=1e-3 * np.abs(J).max())


def test_angular_momentum_task_is_pinocchios_centroidal_momentum(robot: RobotModel) -> None:
    """The task's error is the angular part of Pinocchio's centroidal momentum at the previous configuration
    with the interval's finite-difference velocity."""
    previous, _, q = _configurations(robot, 5)
    task = AngularMomentumTask(robot, 1.0)
    task.set_interval(previous, 0.05)
    v = np.asarray(pin.difference(robot.model, previous, q)) / 0.05
    momentum = pin.computeCentroidalMomentum(robot.model, robot.model.createData(), previous, v)
    configuration = Configuration(robot.model, robot.model.createData(), q)
    assert task.compute_error(configuration) == pytest.approx(np.asarray(momentum.angular), rel=1e-9, abs=1e-12)
