"""Whole-body execution of a CoM plan: IK at every sample, then the verdict of the whole-body format.

The verdict is computed from the configurations alone (forward kinematics and inverse dynamics,
:mod:`baloco.robot.dynamics`), never from what the IK believed: "executable" means kinematically and
dynamically.
"""

from __future__ import annotations

import itertools
import json
import math
import time
from dataclasses import dataclass, field, replace
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..balance.placement import placement
from ..exceptions import TrajectoryFormatError
from ..files import write_file
from ..model import Scenario
from ..trajectory import Trajectory
from .dynamics import Dynamics, base_tolerance, dynamics
from .flight import ballistic_com, carried, flight_samples, landing_intervals, momentum_weights
from .ik import IkOptions, WholeBodyIk
from .interpolation import describe
from .models import RobotModel, check_mass
from .momentum import FlightRow
from .motion import ContactMotion, MotionOptions, phase_rotation

FORMAT = "baloco-whole-body/1"


@dataclass(frozen=True)
class Tolerances:
    """What "executable" allows at every sample (the whole-body format's defaults)."""

    com: float = 0.010  # [m] CoM from the plan
    contact: float = 0.005  # [m] contact centre from its placement
    angle: float = math.radians(3.0)  # [rad] contact normal and rectangle yaw
    trunk_tilt: float = math.radians(15.0)  # [rad] root z axis from vertical
    base_force_fraction: float = 0.01  # of M g: each force component of the base wrench residual
    base_torque_arm: float = 0.005  # [m] M g times this: each torque component of the residual (a CoP shift)


class Verdict(str, Enum):
    """Outcome of a whole-body execution."""

    EXECUTABLE = "executable"
    NOT_EXECUTABLE = "not_executable"


@dataclass(frozen=True)
class WholeBody:
    """A whole-body motion and its verdict (the content of ``whole_body.json``).

    Attributes:
        robot: The robot it was computed for.
        t: Sample times [s], ``(K+1,)``.
        q: One configuration per sample, ``(K+1, nq)``.
        com_error: Distance of the CoM of ``q[i]`` from the plan [m].
        contact_errors: Per contact, distance of its centre from its placement [m] (NaN while inactive).
        normal_errors: Per rectangle contact, angle of its normal from the phase's [rad] (NaN while inactive).
        yaw_errors: Per rectangle contact, angle of its length axis from the phase's, about the normal [rad].
        joint_limit_margin: Smallest distance of an actuated joint to a position limit [rad or m].
        velocity_ratio: Largest |dq/dt| / velocity limit over the actuated joints, per interval.
        trunk_tilt: Angle of the root's z axis from vertical [rad].
        tolerances: The tolerances of the verdict.
        dynamics: Torques, contact wrenches, base residual and interpolated joint speeds (``None``: judged
            kinematically only, which no longer makes a motion executable).
        iterations: IK iterations per sample.
        ik_seconds: IK wall time per sample [s].
        ik_cpu_seconds: IK processor time per sample [s] (what the IK costs on a loaded machine).
    """

    robot: RobotModel
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    com_error: NDArray[np.float64]
    contact_errors: dict[str, NDArray[np.float64]]
    normal_errors: dict[str, NDArray[np.float64]]
    yaw_errors: dict[str, NDArray[np.float64]]
    joint_limit_margin: NDArray[np.float64]
    velocity_ratio: NDArray[np.float64]
    trunk_tilt: NDArray[np.float64]
    tolerances: Tolerances = field(default_factory=Tolerances)
    dynamics: Dynamics | None = None
    iterations: NDArray[np.int_] | None = None
    ik_seconds: NDArray[np.float64] | None = None
    ik_cpu_seconds: NDArray[np.float64] | None = None

    def failures(self) -> tuple[NDArray[np.bool_], list[str]]:
        """Which samples fail the verdict, and one reason per failed criterion."""
        tol = self.tolerances
        failing = np.zeros(len(self.t), dtype=bool)
        reasons: list[str] = []

        def record(name: str, bad: NDArray[np.bool_], worst: str) -> None:
            if bad.any():
                failing[:] |= bad
                times = self.t[bad]
                reasons.append(
                    f"{name} at {int(bad.sum())} samples (t = {times[0]:.2f}-{times[-1]:.2f} s), worst {worst}"
                )

        record("CoM off the plan", self.com_error > tol.com, f"{np.max(self.com_error) * 1e3:.1f} mm > 10 mm")
        for name, errors in self.contact_errors.items():
            bad = np.nan_to_num(errors, nan=0.0) > tol.contact
            record(f"{name} off its placement", bad, f"{np.nanmax(errors, initial=0.0) * 1e3:.1f} mm")
        for label, table in (("normal", self.normal_errors), ("yaw", self.yaw_errors)):
            for name, errors in table.items():
                bad = np.nan_to_num(errors, nan=0.0) > tol.angle
                record(f"{name} {label} off", bad, f"{math.degrees(np.nanmax(errors, initial=0.0)):.1f} deg")
        margin = self.joint_limit_margin
        record("joint past a position limit", margin < 0.0, f"{-np.min(margin):.3g} rad past")
        over = np.concatenate([[False], self.velocity_ratio > 1.0])
        ratio = float(np.max(self.velocity_ratio, initial=0.0))
        record("joint speed over its limit", over, f"{ratio:.2f} x the limit")
        tilt = self.trunk_tilt
        worst_tilt = f"{math.degrees(np.max(tilt)):.1f} deg > {math.degrees(tol.trunk_tilt):.1f}"
        record("trunk tilted", tilt > tol.trunk_tilt, worst_tilt)
        if self.dynamics is None:
            failing[:] = True
            reasons.append("no dynamic verdict (torques, base wrench, speeds between samples) was computed")
        else:
            for name, bad, worst in self.dynamics.reasons(self.t):
                record(name, bad, worst)
        return failing, reasons

    @property
    def executable(self) -> bool:
        """Whether every sample passes, kinematically and dynamically."""
        return not bool(self.failures()[0].any())

    @property
    def verdict(self) -> Verdict:
        """The verdict as an enum."""
        return Verdict.EXECUTABLE if self.executable else Verdict.NOT_EXECUTABLE

    def to_dict(self) -> dict[str, Any]:
        """The ``baloco-whole-body/1`` mapping (plus its documented optional keys)."""
        failing, reasons = self.failures()

        def nulls(values: NDArray[np.float64]) -> list[float | None]:
            return [None if math.isnan(v) else float(v) for v in values]

        tol = self.tolerances
        out: dict[str, Any] = {
            "format": FORMAT,
            "robot": self.robot.name,
            "urdf": self.robot.urdf,
            "t": [float(v) for v in self.t],
            "q": [[float(v) for v in row] for row in self.q],
            "contact_frames": {
                name: {"frame": frame.frame, "offset": [float(v) for v in frame.offset]}
                for name, frame in self.robot.contact_frames.items()
                if name in self.contact_errors
            },
            "executable": not bool(failing.any()),
            "failing_times": [float(v) for v in self.t[failing]],
            "reasons": reasons,
            "com_error": [float(v) for v in self.com_error],
            "contact_errors": {name: nulls(v) for name, v in self.contact_errors.items()},
            "joint_limit_margin": [float(v) for v in self.joint_limit_margin],
            "velocity_ratio": [float(v) for v in self.velocity_ratio],
            "trunk_tilt": [float(v) for v in self.trunk_tilt],
            "contact_normal_errors": {name: nulls(v) for name, v in self.normal_errors.items()},
            "contact_yaw_errors": {name: nulls(v) for name, v in self.yaw_errors.items()},
            "tolerances": {
                "com": tol.com,
                "contact": tol.contact,
                "angle": tol.angle,
                "trunk_tilt": tol.trunk_tilt,
            },
        }
        dyn = self.dynamics
        if dyn is not None:

            def rows(values: NDArray[np.float64]) -> list[list[float]]:
                return [[float(v) for v in row] for row in values]

            out["tolerances"] |= {
                "torque_ratio": 1.0,
                "velocity_ratio_interpolated": 1.0,
                "base_force": float(dyn.base_tolerance[0]),
                "base_torque": float(dyn.base_tolerance[3]),
                "base_force_fraction_of_weight": tol.base_force_fraction,
                "base_torque_arm": tol.base_torque_arm,
            }
            out |= {
                "interpolation": describe(float(self.t[1] - self.t[0])),
                "tau": rows(dyn.tau),
                "torque_ratio": [float(v) for v in dyn.torque_ratio],
                "contact_wrenches": {name: rows(w) for name, w in dyn.contact_wrenches.items()},
                "base_wrench_residual": rows(dyn.base_wrench_residual),
                "velocity_ratio_interpolated": [float(v) for v in dyn.velocity_ratio_interpolated],
                "robot_mass": dyn.robot_mass,
                "joint_names": list(dyn.joints),
            }
        return out

    def save(self, path: str | Path) -> None:
        """Write the whole-body file (atomically, :func:`baloco.files.write_file`)."""
        write_file(path, json.dumps(self.to_dict(), indent=1) + "\n")


def trunk_tilt(q: NDArray[np.float64]) -> float:
    """Angle [rad] of the root's z axis from vertical, for a free-flyer configuration."""
    rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix()
    return float(np.arccos(np.clip(rotation[2, 2], -1.0, 1.0)))


def judge(
    scenario: Scenario,
    com_plan: NDArray[np.float64],
    robot: RobotModel,
    q: NDArray[np.float64],
    tolerances: Tolerances | None = None,
) -> WholeBody:
    """Measure configurations ``q`` (one per sample) against the plan's CoM and the scenario's contacts, and their
    dynamics (:func:`baloco.robot.dynamics.dynamics`) against the robot's torque and speed limits."""
    model = robot.model
    data = model.createData()
    times = scenario.times
    n = len(times)
    com_error = np.zeros(n)
    contact_errors = {c.name: np.full(n, np.nan) for c in scenario.contacts}
    rectangles = [c for c in scenario.contacts if c.shape.kind == "rectangle"]
    normal_errors = {c.name: np.full(n, np.nan) for c in rectangles}
    yaw_errors = {c.name: np.full(n, np.nan) for c in rectangles}
    margin = np.zeros(n)
    tilt = np.zeros(n)
    for i, t in enumerate(times):
        com = pin.centerOfMass(model, data, q[i])
        pin.updateFramePlacements(model, data)
        com_error[i] = float(np.linalg.norm(com - com_plan[i]))
        for contact in scenario.contacts:
            phase = next((p for p in contact.phases if p.is_active(float(t))), None)
            if phase is None:
                continue
            centre, rotation = robot.frame(contact.name).placement(data)
            contact_errors[contact.name][i] = float(np.linalg.norm(centre - phase.position))
            if contact.shape.kind == "rectangle":
                want = phase_rotation(contact, phase)
                normal_errors[contact.name][i] = float(np.arccos(np.clip(rotation[:, 2] @ want[:, 2], -1.0, 1.0)))
                axis = rotation[:, 0] - (rotation[:, 0] @ want[:, 2]) * want[:, 2]
                yaw = math.atan2(float(axis @ want[:, 1]), float(axis @ want[:, 0]))
                yaw_errors[contact.name][i] = abs(yaw)
        joints = q[i, 7:]
        margin[i] = float(np.min(np.minimum(joints - robot.lower, robot.upper - joints)))
        tilt[i] = trunk_tilt(q[i])
    velocity = np.array([np.asarray(pin.difference(model, a, b))[6:] for a, b in itertools.pairwise(q)])
    ratio = np.max(np.abs(velocity) / scenario.dt / robot.velocity_limit, axis=1) if len(velocity) else np.zeros(0)
    tol = tolerances or Tolerances()
    dyn = None
    if n > 1:
        dyn = dynamics(scenario, robot, q, base_tolerance(robot.mass, tol.base_force_fraction, tol.base_torque_arm))
    return WholeBody(
        robot, times, q, com_error, contact_errors, normal_errors, yaw_errors, margin, ratio, tilt, tol, dyn
    )


def execute(
    scenario: Scenario,
    trajectory: Trajectory,
    robot: RobotModel,
    motion: MotionOptions | None = None,
    ik: IkOptions | None = None,
    tolerances: Tolerances | None = None,
    mass_from_plan: bool = False,
) -> WholeBody:
    """Track a CoM plan with the whole body: the contact motions of ``motion``, IK warm-started at every sample;
    the contacts are where and when the plan made them (its ``contact_positions`` and ``contact_times``,
    :func:`baloco.balance.placement`). The plan (its ``mass``) and the scenario must be for the robot's mass
    (its URDF's total, within 1 %), unless ``mass_from_plan`` accepts theirs.

    Raises:
        TrajectoryFormatError: when the trajectory is not on the scenario's time grid.
        MassMismatchError: when the plan's or the scenario's mass is not the robot's (before any IK).
    """
    if not mass_from_plan:
        check_mass(trajectory.mass, robot, f"the plan for {trajectory.scenario}", "mass", "plan")
        check_mass(scenario.mass, robot, scenario.source, what="scenario")
    scenario = placement(scenario, trajectory).scenario
    times = scenario.times
    if len(trajectory.t) != len(times) or not np.allclose(trajectory.t, times, atol=1e-9):
        raise TrajectoryFormatError(
            trajectory.scenario, "t", f"expected the {len(times)} sample times of scenario {scenario.name!r}"
        )
    motions = ContactMotion(scenario, robot, motion)
    solver = WholeBodyIk(robot, ik)
    tol = tolerances or Tolerances()
    limits = base_tolerance(robot.mass, tol.base_force_fraction, tol.base_torque_arm)
    com = ballistic_com(scenario, trajectory.com)
    flight = flight_samples(scenario)
    momentum = momentum_weights(scenario, solver.options.momentum_window)
    landing = landing_intervals(scenario)
    q = np.zeros((len(times), robot.model.nq))
    iterations = np.zeros(len(times), dtype=int)
    seconds = np.zeros(len(times))
    cpu_seconds = np.zeros(len(times))
    current = robot.reference.copy()
    kinematics = robot.model.createData()
    current[:2] += trajectory.com[0, :2] - pin.centerOfMass(robot.model, kinematics, current)[:2]
    for i in range(len(times)):
        start, cpu_start = time.perf_counter(), time.process_time()
        targets = motions.targets(i, com[i])
        if i >= 1 and flight[i]:
            targets = carried(targets, robot, q[i - 1], kinematics)
        elif i >= 2 and flight[i - 1]:
            targets = replace(targets, posture=q[i - 1])
        row = FlightRow(q[i - 2], q[i - 1], scenario.dt, limits) if i >= 2 and flight[i - 1] else None
        dt = scenario.dt if i > 0 else math.inf
        current, iterations[i] = solver.solve(current, targets, dt, row, float(momentum[i]), bool(landing[i]))
        seconds[i] = time.perf_counter() - start
        cpu_seconds[i] = time.process_time() - cpu_start
        q[i] = current
    whole = judge(scenario, trajectory.com, robot, q, tolerances)
    timing = {"iterations": iterations, "ik_seconds": seconds, "ik_cpu_seconds": cpu_seconds}
    return WholeBody(**{**whole.__dict__, **timing})
