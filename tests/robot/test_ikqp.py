"""The IK step's own QP build (``baloco.robot.ikqp``) against pink's ``build_ik`` and ``solve_ik``."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

pin = pytest.importorskip("pinocchio")
pytest.importorskip("pink")
pytest.importorskip("daqp")

from baloco.model.robot_spec import example_robot_data_dir  # noqa: E402

if example_robot_data_dir() is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

from pink import Configuration, build_ik, solve_ik  # noqa: E402
from pink.limits import ConfigurationLimit  # noqa: E402
from pink.tasks import ComTask, FrameTask, PostureTask  # noqa: E402

from baloco.robot.ik import SampleVelocityLimit  # noqa: E402
from baloco.robot.ikqp import JointPositionLimit, StepQp  # noqa: E402
from baloco.robot.models import load_robot  # noqa: E402
from baloco.robot.momentum import AngularMomentumTask, FlightRow, FlightRowTask  # noqa: E402


@pytest.fixture(scope="module")
def romeo() -> Any:
    return load_robot("romeo")


def bits(array: Any) -> bytes:
    """The array's bytes: equal arrays have equal bits, signed zeros included."""
    return np.ascontiguousarray(array, dtype=float).tobytes()


def random_problem(robot: Any, seed: int) -> tuple[Any, list[Any], list[Any], list[Any]]:
    """A configuration near the reference posture, every kind of task the IK uses (random targets and costs,
    some zero) and its two limits, as pink's and as ``baloco.robot.ikqp``'s configuration limit."""
    rng = np.random.default_rng(seed)
    model = robot.model
    q = robot.reference.copy()
    q[:3] += rng.normal(0.0, 0.05, 3)
    quaternion = q[3:7] + rng.normal(0.0, 0.1, 4)
    q[3:7] = quaternion / np.linalg.norm(quaternion)
    q[7:] = np.clip(q[7:] + rng.normal(0.0, 0.2, model.nq - 7), robot.lower, robot.upper)
    com = ComTask(cost=float(rng.uniform(1.0, 200.0)))
    com.set_target(rng.normal(0.0, 0.5, 3))
    tasks: list[Any] = [com]
    for name, frame in robot.contact_frames.items():
        task = FrameTask(frame.frame, position_cost=float(rng.uniform(1.0, 300.0)), orientation_cost=0.0)
        if name.endswith("foot"):
            task.set_orientation_cost(float(rng.uniform(0.0, 300.0)))
        task.set_target(pin.SE3(pin.exp3(rng.normal(0.0, 1.0, 3)), rng.normal(0.0, 0.5, 3)))
        tasks.append(task)
    posture = PostureTask(cost=0.3)
    posture.set_target(robot.reference)
    posture.cost = rng.choice([0.0, 0.3, 3.0], model.nv - 6)
    momentum = AngularMomentumTask(robot, float(rng.uniform(0.0, 0.1)))
    momentum.set_interval(robot.reference, 0.1)
    flight = FlightRowTask(robot, float(rng.uniform(0.0, 10.0)))
    flight.set_row(FlightRow(robot.reference, q, 0.1, rng.uniform(1.0, 5.0, 6)))
    tasks += [posture, momentum, flight]
    velocity = SampleVelocityLimit(robot)
    velocity.start(robot.reference, 0.1)
    configuration = Configuration(model, model.createData(), q, copy_data=False)
    pink_limits = [ConfigurationLimit(model, config_limit_gain=0.9), velocity]
    return configuration, tasks, pink_limits, [JointPositionLimit(model, config_limit_gain=0.9), velocity]


@given(st.integers(0, 2**32 - 1))
def test_the_step_qp_is_pinks_to_the_bit(romeo: Any, seed: int) -> None:
    """On random configurations, targets and costs, the step's QP (Hessian, linear term, inequalities) has the
    bits of pink's ``build_ik`` with the same tasks, damping and limits."""
    configuration, tasks, pink_limits, limits = random_problem(romeo, seed)
    problem = build_ik(configuration, tasks, 1.0, 1e-8, pink_limits)
    qp = StepQp(romeo.model, limits, 1e-8)
    H, c = qp.objective(configuration, tasks)
    G, h = qp.inequalities(configuration, 1.0)
    assert [bits(H), bits(c), bits(G), bits(h)] == [bits(problem.P), bits(problem.q), bits(problem.G), bits(problem.h)]


@given(st.integers(0, 2**32 - 1))
def test_the_step_is_pinks_solve_ik_to_the_bit(romeo: Any, seed: int) -> None:
    """On random problems, the step has the bits of pink's ``solve_ik`` with DAQP, repeated calls included (the
    inequality matrix built once)."""
    configuration, tasks, pink_limits, limits = random_problem(romeo, seed)
    qp = StepQp(romeo.model, limits, 1e-8)
    for _ in range(2):
        expected = solve_ik(configuration, tasks, 1.0, "daqp", 1e-8, pink_limits, safety_break=False)
        assert bits(qp.step(configuration, tasks)) == bits(expected)
        configuration.integrate_inplace(expected, 0.5)
