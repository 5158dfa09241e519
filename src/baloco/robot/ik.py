"""Warm-started whole-body inverse kinematics per sample, with pink: CoM, contact frames, trunk, posture, limits."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from pink import Configuration, solve_ik
from pink.limits import Limit
from pink.tasks import ComTask, FrameTask, PostureTask

from .ikqp import JointPositionLimit, StepQp
from .models import RobotModel
from .momentum import AngularMomentumTask, FlightRow, FlightRowTask

FIRST_SAMPLE_ITERATIONS = 200  # the first sample starts from the reference posture, maybe far from the plan
BUDGET_MARGIN = 1e-4  # fraction of the velocity budget kept free, so QP round-off never exceeds a limit
UNBOUNDED = 1e3  # [rad] joint travel allowed where no velocity limit applies (reaching the first sample)


@dataclass(frozen=True)
class FrameTarget:
    """Where one contact should be at a sample.

    Attributes:
        position: Contact centre (or point) in the world [m].
        rotation: Frame orientation in the world, ``None`` to leave it free (point contacts, approaching hands).
        in_contact: Whether the contact is active (tracked hard, and judged) or moving (swing, approach).
    """

    position: NDArray[np.float64]
    rotation: NDArray[np.float64] | None
    in_contact: bool


@dataclass(frozen=True)
class SampleTargets:
    """The IK targets of one sample: the plan's CoM, the contact frames that are tracked, the trunk heading [rad],
    the posture (``None``: the robot's reference posture, else held with ``IkOptions.held_posture_cost``) and
    the trunk's forward lean [rad] (a pitch about the heading's lateral axis; 0: upright)."""

    com: NDArray[np.float64]
    frames: Mapping[str, FrameTarget]
    heading: float
    posture: NDArray[np.float64] | None = None
    lean: float = 0.0


@dataclass(frozen=True)
class IkOptions:
    """Task weights and the stopping rule of the per-sample IK.

    Costs are pink's (squared-error weights): contacts and the CoM dominate, the trunk keeps upright, the
    posture regularises the redundancy.
    """

    com_cost: float = 100.0
    contact_cost: float = 300.0
    moving_cost: float = 3.0  # a moving point (a hand's approach)
    swing_cost: float = 10.0  # a moving rectangle (a swing foot): at 3 it lags 15-25 mm and jumps at touchdown
    trunk_cost: float = 3.0
    posture_cost: float = 0.3  # on every joint but those of a placed rectangle's own limb (a foot's leg)
    held_posture_cost: float = 3.0  # a posture held from the previous sample (in flight and at its touchdown)
    momentum_cost: float = 0.1  # [1/(N m s)] at a flight: the centroidal angular momentum of each interval
    momentum_window: float = 0.5  # [s] how near a flight sample (the momentum cost falls to 0 over it)
    landing_speed: float = 0.75  # of each velocity limit, between samples in the interval that takes a landing
    flight_cost: float = 10.0  # a flight row's base wrench, per tolerance unit (one is 0.25 mm of CoM at 0.05 s)
    max_iterations: int = 10
    com_tolerance: float = 2e-3  # [m] stop when the CoM and every contact are this close
    contact_tolerance: float = 1e-3  # [m]
    angle_tolerance: float = 5e-3  # [rad]
    flight_tolerance: float = 0.2  # a flight row's base wrench, in tolerance units
    damping: float = 1e-8
    solver: str = "daqp"  # DAQP: the step's own QP build (baloco.robot.ikqp); another: pink's solve_ik


class SampleVelocityLimit(Limit):  # type: ignore[misc]  # pink is untyped
    """Joint velocity limits between two samples: every actuated joint moves at most ``v_max dt`` from ``q_prev``."""

    def __init__(self, robot: RobotModel) -> None:
        self.model = robot.model
        self.velocity_limit = robot.velocity_limit
        self.q_prev: NDArray[np.float64] = robot.reference.copy()
        self.budget: NDArray[np.float64] = np.full(len(self.velocity_limit), np.inf)
        n = len(self.velocity_limit)
        nv = self.model.nv
        self.G = np.zeros((2 * n, nv))
        self.G[:n, nv - n :] = np.eye(n)
        self.G[n:, nv - n :] = -np.eye(n)

    def start(self, q_prev: NDArray[np.float64], dt: float, fraction: float = 1.0) -> None:
        """Measure later steps from ``q_prev``, with ``dt`` [s] to the next sample, each joint within
        ``fraction`` of its velocity limit."""
        self.q_prev = q_prev.copy()
        if np.isfinite(dt):
            self.budget = self.velocity_limit * dt * (fraction - BUDGET_MARGIN)
        else:
            self.budget = np.full(len(self.velocity_limit), UNBOUNDED)

    def compute_qp_inequalities(self, configuration: Any, dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        n = len(self.velocity_limit)
        moved = np.asarray(pin.difference(self.model, self.q_prev, configuration.q))[-n:]
        h = np.concatenate([np.maximum(self.budget - moved, 0.0), np.maximum(self.budget + moved, 0.0)])
        return self.G, h


def limbs(robot: RobotModel) -> dict[str, NDArray[np.int_]]:
    """Per contact frame, the actuated velocity coordinates (from 0, the root's excluded) of its own limb when its
    placement fixes them: the joints between the root and the frame that carry no other contact frame (a foot's
    leg; the trunk, which carries both hands, belongs to neither), at most six (a 7-joint arm keeps one free)."""
    model = robot.model
    chains = {
        name: {int(j) for j in model.supports[model.frames[frame.frame_id].parentJoint] if j > 1}
        for name, frame in robot.contact_frames.items()
    }
    out = {}
    for name, chain in chains.items():
        shared = set().union(*(other for key, other in chains.items() if key != name))
        own = sorted(chain - shared)
        columns = [model.joints[j].idx_v + k - 6 for j in own for k in range(model.joints[j].nv)]
        out[name] = np.array(columns if len(columns) <= 6 else [], dtype=int)
    return out


def rotation_z(angle: float) -> NDArray[np.float64]:
    """Rotation by ``angle`` [rad] about the world z axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def trunk_rotation(heading: float, lean: float) -> NDArray[np.float64]:
    """The trunk's target orientation: facing ``heading`` [rad], its z axis leaning ``lean`` [rad] forward."""
    c, s = np.cos(lean), np.sin(lean)
    return np.asarray(rotation_z(heading) @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]))


class WholeBodyIk:
    """Per-sample IK of one robot: call :meth:`solve` in time order, each from the previous solution."""

    def __init__(self, robot: RobotModel, options: IkOptions | None = None) -> None:
        self.robot = robot
        self.options = options or IkOptions()
        o = self.options
        self.com_task = ComTask(cost=o.com_cost)
        self.trunk_task = FrameTask(robot.base_frame, position_cost=0.0, orientation_cost=o.trunk_cost)
        self.posture_task = PostureTask(cost=o.posture_cost)
        self.posture_task.set_target(robot.reference)
        self.limbs = limbs(robot)
        self.frame_tasks = {
            name: FrameTask(frame.frame, position_cost=o.contact_cost, orientation_cost=o.contact_cost)
            for name, frame in robot.contact_frames.items()
        }
        self.flight_task = FlightRowTask(robot, o.flight_cost)
        self.momentum_task = AngularMomentumTask(robot, o.momentum_cost)
        self.velocity = SampleVelocityLimit(robot)
        self.limits = [JointPositionLimit(robot.model, config_limit_gain=0.9), self.velocity]
        self.data = robot.model.createData()
        self.qp = StepQp(robot.model, self.limits, self.options.damping)

    def _frame_task(self, name: str, target: FrameTarget, configuration: Any) -> FrameTask:
        o = self.options
        task = self.frame_tasks[name]
        frame = self.robot.contact_frames[name]
        moving = o.moving_cost if target.rotation is None else o.swing_cost
        cost = o.contact_cost if target.in_contact else moving
        current = configuration.get_transform_frame_to_world(frame.frame)
        rotation = current.rotation if target.rotation is None else target.rotation
        task.set_position_cost(cost)
        task.set_orientation_cost(0.0 if target.rotation is None else cost)
        task.set_target(pin.SE3(rotation, target.position - rotation @ frame.offset))
        return task

    def _converged(self, configuration: Any, targets: SampleTargets, flight: FlightRow | None) -> bool:
        o = self.options
        if np.linalg.norm(self.com_task.compute_error(configuration)) > o.com_tolerance:
            return False
        if flight is not None and np.max(np.abs(self.flight_task.compute_error(configuration))) > o.flight_tolerance:
            return False
        for name, target in targets.frames.items():
            if not target.in_contact:
                continue
            error = self.qp.frame_error(self.frame_tasks[name], configuration)
            if np.linalg.norm(error[:3]) > o.contact_tolerance:
                return False
            if target.rotation is not None and np.linalg.norm(error[3:]) > o.angle_tolerance:
                return False
        return True

    def solve(
        self,
        q_prev: NDArray[np.float64],
        targets: SampleTargets,
        dt: float,
        flight: FlightRow | None = None,
        momentum: float = 0.0,
        landing: bool = False,
    ) -> tuple[NDArray[np.float64], int]:
        """The configuration at one sample, from the previous sample's ``q_prev`` with ``dt`` [s] between them
        (``dt = inf`` lifts the velocity limits and allows more iterations, for the first sample); returns it and
        the iterations used. After a flight row, ``flight`` is that row, whose base wrench the sample keeps
        (:class:`baloco.robot.momentum.FlightRowTask`); a positive ``momentum`` (a weight in [0, 1] of
        ``IkOptions.momentum_cost``, :func:`baloco.robot.flight.momentum_weights`) damps the interval's centroidal
        angular momentum (:class:`baloco.robot.momentum.AngularMomentumTask`), which a flight row must keep;
        ``landing`` keeps the joints within ``IkOptions.landing_speed`` of their limits over the interval that
        takes a landing, where the joints start from the flight's stillness and the smooth motion through the
        samples (:mod:`baloco.robot.interpolation`) overshoots their speeds between the samples."""
        o = self.options
        limit = o.max_iterations if np.isfinite(dt) else FIRST_SAMPLE_ITERATIONS
        configuration = Configuration(self.robot.model, self.data, q_prev.copy(), copy_data=False)
        self.velocity.start(q_prev, dt, o.landing_speed if landing else 1.0)
        self.com_task.set_target(targets.com)
        self.trunk_task.set_target(pin.SE3(trunk_rotation(targets.heading, targets.lean), np.zeros(3)))
        held = targets.posture is not None
        self.posture_task.set_target(targets.posture if held else self.robot.reference)
        posture = np.full(self.robot.model.nv - 6, o.held_posture_cost if held else o.posture_cost)
        for name, target in targets.frames.items():
            if target.rotation is not None and not held:  # a placed rectangle fixes its limb; a held posture is
                posture[self.limbs[name]] = 0.0  # the previous sample's, which the limb keeps
        self.posture_task.cost = posture
        tasks: list[Any] = [self.com_task, self.trunk_task, self.posture_task]
        tasks += [self._frame_task(name, target, configuration) for name, target in targets.frames.items()]
        if momentum > 0.0 and np.isfinite(dt):
            self.momentum_task.set_interval(q_prev, dt)
            self.momentum_task.cost = o.momentum_cost * momentum
            tasks.append(self.momentum_task)
        if flight is not None:
            self.flight_task.set_row(flight)
            tasks.append(self.flight_task)
        iterations = 0
        while iterations < limit:
            if iterations > 0 and self._converged(configuration, targets, flight):
                break
            if o.solver == "daqp":
                step = self.qp.step(configuration, tasks)
            else:
                step = solve_ik(configuration, tasks, 1.0, o.solver, o.damping, self.limits, safety_break=False)
            configuration.integrate_inplace(step, 1.0)
            iterations += 1
            for name, target in targets.frames.items():
                if target.rotation is None:
                    self._frame_task(name, target, configuration)
        q = np.asarray(configuration.q, dtype=float).copy()
        q[7:] = np.clip(q[7:], self.robot.lower, self.robot.upper)
        return q, iterations
