"""The dynamic verdict of a whole-body motion: inverse dynamics with the contact wrenches the robot could best
apply, joint torques against the URDF's effort limits, and joint speeds between samples.

At every acceleration row (:mod:`baloco.robot.interpolation`), Pinocchio's RNEA with a free-flyer root gives the
generalised force ``M(q) a + h(q, v)``. The contacts active there supply forces at their points: each corner of a
rectangle (the scenario's rectangle, placed at the robot's contact centre) and each point of a point contact,
each force in the inscribed four-sided friction pyramid of its surface (edges on the cone), so that a rectangle's
centre of pressure stays inside it; a point without friction limit has free tangential forces (boxed like a
grasp's when it has a ``max_force``); a grasp's force is
free in sign, each component within ``max_force / (n sqrt 3)`` (a box inside its ball); a push's ``max_force``
bounds the sum of its pyramid coefficients (inside the ball). Linear programs (HiGHS) choose the forces,
lexicographically:

1. the least base residual: ``min max_k |r_k| / tol_k``, with ``r`` the floating-base wrench (the six first rows,
   world frame, about the CoM) no contact force supplies, and ``tol`` the tolerances (force, torque); then,
   within that optimum, the least ``sum_k |r_k| / tol_k`` (the components that can be zero are);
2. then, keeping each ``|r_k| / tol_k`` within what step 1 found, the least largest ``|tau_j| / effort_limit_j``
   over the joints with an effort limit.

The joint torques are the other rows, ``tau = (M a + h)[6:] - sum J_c^T f_c``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.optimize import linprog

from ..model import Scenario
from ..model.contacts import Support
from .interpolation import derivatives, spline_speeds
from .models import RobotModel

RESIDUAL_SLACK = 1e-6  # stage 2 keeps the base residual within stage 1's optimum plus this (in tolerance units)
GRAVITY = 9.81


@dataclass(frozen=True)
class Dynamics:
    """What the whole body needs at each acceleration row, and its joint speeds between samples.

    Attributes:
        tau: Joint torques [N m or N], ``(K, nv - 6)``.
        torque_ratio: Largest ``|tau_j| / effort_limit_j`` per row, ``(K,)``.
        joint_ratio: ``|tau_j| / effort_limit_j`` per row and joint, ``(K, nv - 6)``.
        contact_wrenches: Per contact, ``[fx, fy, fz, tx, ty, tz]`` per row, world frame, about the robot's
            contact centre (zero while inactive), ``(K, 6)``.
        base_wrench_residual: What no allowed contact wrench could supply, world frame, about the CoM [N, N m],
            ``(K, 6)``.
        velocity_ratio_interpolated: Largest joint speed over its limit on the interpolation, per interval.
        speed_ratio: The same per interval and joint, ``(K, nv - 6)``.
        robot_mass: Total mass of the model [kg].
        joints: Name of each actuated velocity coordinate.
        effort_limit: URDF effort limits, ``(nv - 6,)``.
        velocity_limit: URDF velocity limits, ``(nv - 6,)``.
        base_tolerance: Tolerance of each residual component (3 forces [N], 3 torques [N m]).
    """

    tau: NDArray[np.float64]
    torque_ratio: NDArray[np.float64]
    joint_ratio: NDArray[np.float64]
    contact_wrenches: dict[str, NDArray[np.float64]]
    base_wrench_residual: NDArray[np.float64]
    velocity_ratio_interpolated: NDArray[np.float64]
    speed_ratio: NDArray[np.float64]
    robot_mass: float
    joints: tuple[str, ...]
    effort_limit: NDArray[np.float64]
    velocity_limit: NDArray[np.float64]
    base_tolerance: NDArray[np.float64]

    def reasons(self, times: NDArray[np.float64]) -> list[tuple[str, NDArray[np.bool_], str]]:
        """The failed dynamic criteria at samples ``times`` ``(K+1,)``: (criterion, failing samples ``(K+1,)``,
        the worst case in words). A row fails at its sample, an interval at the sample ending it."""
        out: list[tuple[str, NDArray[np.bool_], str]] = []
        rows = times[: len(self.torque_ratio)]
        dt = float(times[1] - times[0])
        over = self.torque_ratio > 1.0
        if over.any():
            row, joint = np.unravel_index(int(np.argmax(self.joint_ratio)), self.joint_ratio.shape)
            when = _span(rows[self.joint_ratio[:, joint] > 1.0], dt)
            worst = (
                f"{self.joints[joint]} {self.joint_ratio[row, joint]:.2f}x its "
                f"{self.effort_limit[joint]:.1f} N m limit at t = {when}"
            )
            out.append(("joint torque over its limit", np.append(over, False), worst))
        excess = np.abs(self.base_wrench_residual) / self.base_tolerance
        bad = np.max(excess, axis=1) > 1.0
        if bad.any():
            row, k = np.unravel_index(int(np.argmax(excess)), excess.shape)
            unit = "N" if k < 3 else "N m"
            worst = (
                f"{'force' if k < 3 else 'torque'} {'xyz'[k % 3]} {abs(self.base_wrench_residual[row, k]):.1f} "
                f"{unit} > {self.base_tolerance[k]:.2f} {unit} at t = {rows[row]:.2f} s"
            )
            out.append(("base wrench no contact can supply", np.append(bad, False), worst))
        fast = self.velocity_ratio_interpolated > 1.0
        if fast.any():
            interval, joint = np.unravel_index(int(np.argmax(self.speed_ratio)), self.speed_ratio.shape)
            when = _span(rows[self.speed_ratio[:, joint] > 1.0], dt, end=dt)
            worst = (
                f"{self.joints[joint]} {self.speed_ratio[interval, joint]:.2f}x its "
                f"{self.velocity_limit[joint]:.2f} rad/s limit at t = {when}"
            )
            out.append(("joint speed over its limit between samples", np.concatenate([[False], fast]), worst))
        return out


def _span(times: NDArray[np.float64], dt: float, end: float = 0.0) -> str:
    """``times`` (sorted, on a grid of step ``dt``) as runs of consecutive samples, ``0.50-1.20, 3.20 s``;
    ``end`` is added to each run's last time (an interval's length, for intervals named by their start)."""
    runs: list[list[float]] = []
    for t in times:
        if runs and abs(t - runs[-1][-1] - dt) <= 1e-6 * dt:
            runs[-1].append(float(t))
        else:
            runs.append([float(t)])
    return ", ".join(f"{r[0]:.2f}-{r[-1] + end:.2f}" if len(r) > 1 or end else f"{r[0]:.2f}" for r in runs) + " s"


def joint_names(model: Any) -> tuple[str, ...]:
    """The name of each actuated velocity coordinate (a joint's name, suffixed by its axis if it has several)."""
    names: list[str] = []
    for j in range(2, model.njoints):
        nv = model.joints[j].nv
        names += [model.names[j]] if nv == 1 else [f"{model.names[j]}[{k}]" for k in range(nv)]
    return tuple(names)


def _skew(r: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


@dataclass(frozen=True)
class _Point:
    """One contact point's force: ``f = E z`` with bounds on ``z`` and an optional ``sum z <= cap`` row."""

    position: NDArray[np.float64]
    E: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    cap: float | None


def _point_forces(support: Support, centre: NDArray[np.float64]) -> list[_Point]:
    """The force parametrisation of each of ``support``'s points, the shape placed at the robot's ``centre``."""
    n = support.normal
    t1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    limit = support.point_force_limit
    out = []
    for corner in support.points:
        position = centre + corner - support.position
        if support.grasp:
            box = limit / np.sqrt(3.0)
            out.append(_Point(position, np.eye(3), np.full(3, -box), np.full(3, box), None))
        elif support.friction is None:
            box = limit / np.sqrt(3.0)
            lower, upper = np.array([0.0, -box, -box]), np.full(3, box)
            out.append(_Point(position, np.column_stack([n, t1, t2]), lower, upper, None))
        else:
            mu = support.friction
            E = np.column_stack([n + mu * t1, n - mu * t1, n + mu * t2, n - mu * t2])
            cap = None if np.isinf(limit) else limit / float(np.sqrt(1.0 + mu * mu))
            out.append(_Point(position, E, np.zeros(4), np.full(4, np.inf), cap))
    return out


@dataclass(frozen=True)
class _Row:
    """One acceleration row: the generalised force, the contact map and the base wrench map."""

    b: NDArray[np.float64]  # (nv,) M a + h
    G: NDArray[np.float64]  # (nv, n) generalised force per force coefficient
    T: NDArray[np.float64]  # (6, 6) base rows to world wrench about the CoM
    points: list[tuple[str, NDArray[np.float64], _Point]]  # (contact, centre, point)


def _row(
    robot: RobotModel,
    data: Any,
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    supports: Sequence[Support],
) -> _Row:
    model = robot.model
    b = np.asarray(pin.rnea(model, data, q, v, a), dtype=float).copy()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    com = np.asarray(pin.centerOfMass(model, data, q), dtype=float)
    columns: list[NDArray[np.float64]] = []
    points: list[tuple[str, NDArray[np.float64], _Point]] = []
    for support in supports:
        frame = robot.frame(support.name)
        J = np.asarray(pin.getFrameJacobian(model, data, frame.frame_id, pin.LOCAL_WORLD_ALIGNED))
        origin = np.asarray(data.oMf[frame.frame_id].translation)
        centre = frame.placement(data)[0]
        for point in _point_forces(support, centre):
            linear = J[:3] - _skew(point.position - origin) @ J[3:]
            columns.append(linear.T @ point.E)
            points.append((support.name, centre, point))
    G = np.hstack(columns) if columns else np.zeros((model.nv, 0))
    shift = np.eye(6)
    shift[3:, :3] = -_skew(com)
    T = shift @ np.asarray(data.oMi[1].toDualActionMatrix())
    return _Row(b, G, T, points)


def _bounds(lower: NDArray[np.float64], upper: NDArray[np.float64]) -> list[tuple[float | None, float | None]]:
    return [
        (float(lo) if np.isfinite(lo) else None, float(hi) if np.isfinite(hi) else None)
        for lo, hi in zip(lower, upper, strict=True)
    ]


def _distribute(row: _Row, weight: NDArray[np.float64], effort: NDArray[np.float64]) -> NDArray[np.float64]:
    """The force coefficients the linear programs choose (module docstring); ``effort`` is inf for a joint
    without a limit."""
    G, n = row.G, row.G.shape[1]
    if n == 0:
        return np.zeros(0)
    forces = [p for _, _, p in row.points]
    sizes = np.array([p.E.shape[1] for p in forces])
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    caps = [(k, p.cap) for k, p in enumerate(forces) if p.cap is not None]
    cap_rows = np.zeros((len(caps), n))
    for r, (k, _) in enumerate(caps):
        cap_rows[r, offsets[k] : offsets[k + 1]] = 1.0
    cap_values = np.array([c for _, c in caps], dtype=float)
    bounds = _bounds(np.concatenate([p.lower for p in forces]), np.concatenate([p.upper for p in forces]))
    WT = weight[:, None] * row.T
    base, base_map = WT @ row.b[:6], WT @ G[:6]
    # stage 1: the least max_k |r_k| / tol_k (variables x, s), then the least sum within it (x, u_1..u_6)
    cost = np.zeros(n + 1)
    cost[-1] = 1.0
    column, caps1 = np.ones((6, 1)), np.hstack([cap_rows, np.zeros((len(caps), 1))])
    first = linprog(
        cost,
        A_ub=np.vstack([np.hstack([-base_map, -column]), np.hstack([base_map, -column]), caps1]),
        b_ub=np.concatenate([-base, base, cap_values]),
        bounds=[*bounds, (0, None)],
        method="highs",
    )
    level = float(first.x[-1]) + RESIDUAL_SLACK
    eye, caps6 = np.eye(6), np.hstack([cap_rows, np.zeros((len(caps), 6))])
    spread = linprog(
        np.concatenate([np.zeros(n), np.ones(6)]),
        A_ub=np.vstack([np.hstack([-base_map, -eye]), np.hstack([base_map, -eye]), caps6]),
        b_ub=np.concatenate([-base, base, cap_values]),
        bounds=[*bounds, *[(0, level)] * 6],
        method="highs",
    )
    each = (spread.x[n:] if spread.status == 0 else np.full(6, level)) + RESIDUAL_SLACK
    # stage 2: within those residuals, the least max_j |tau_j| / effort_j (variables x, t)
    limited = np.isfinite(effort)
    joint_map, joint = G[6:][limited] / effort[limited, None], row.b[6:][limited] / effort[limited]
    flat, tall = np.zeros((6, 1)), np.ones((len(joint), 1))
    second = linprog(
        cost,
        A_ub=np.vstack(
            [
                np.hstack([-base_map, flat]),
                np.hstack([base_map, flat]),
                np.hstack([-joint_map, -tall]),
                np.hstack([joint_map, -tall]),
                caps1,
            ]
        ),
        b_ub=np.concatenate([each - base, each + base, -joint, joint, cap_values]),
        bounds=[*bounds, (0, None)],
        method="highs",
    )
    best = next(result for result in (second, spread, first) if result.status == 0)
    return np.asarray(best.x[:n], dtype=float)


def start_velocity(
    robot: RobotModel, q: NDArray[np.float64], com_velocity: NDArray[np.float64], supports: Sequence[Support]
) -> NDArray[np.float64]:
    """The least-norm velocity at ``q`` giving the CoM ``com_velocity`` with the contact frames of ``supports``
    still (zero for a CoM at rest)."""
    model = robot.model
    if not np.any(com_velocity):
        return np.zeros(model.nv)
    data = model.createData()
    rows = [np.asarray(pin.jacobianCenterOfMass(model, data, q), dtype=float)]
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    for support in supports:
        J = np.asarray(pin.getFrameJacobian(model, data, robot.frame(support.name).frame_id, pin.LOCAL_WORLD_ALIGNED))
        rows.append(J if support.kind == "rectangle" else J[:3])
    A = np.vstack(rows)
    target = np.concatenate([com_velocity, np.zeros(len(A) - 3)])
    return np.asarray(np.linalg.lstsq(A, target, rcond=None)[0], dtype=float)


def base_tolerance(mass: float, force_fraction: float, torque_arm: float) -> NDArray[np.float64]:
    """Tolerance of each base residual component: ``force_fraction`` of M g [N] on the forces, M g times
    ``torque_arm`` [m] (a centre-of-pressure shift) on the torques [N m]."""
    weight = mass * GRAVITY
    return np.array([force_fraction * weight] * 3 + [torque_arm * weight] * 3)


def dynamics(scenario: Scenario, robot: RobotModel, q: NDArray[np.float64], tolerance: NDArray[np.float64]) -> Dynamics:
    """The dynamic verdict's measures of the motion ``q`` ``(K+1, nq)`` executing ``scenario`` (its contacts
    where the plan placed them), with ``tolerance`` (:func:`base_tolerance`) on the base residual."""
    model = robot.model
    data = model.createData()
    sets = scenario.contact_sets
    start = start_velocity(robot, q[0], scenario.initial_velocity, sets[0].supports)
    d = derivatives(model, q, scenario.dt, start)
    rows = len(q) - 1
    effort = np.asarray(model.effortLimit[6:], dtype=float)
    limited = (effort > 0) & np.isfinite(effort)
    safe = np.where(limited, effort, np.inf)
    tau = np.zeros((rows, model.nv - 6))
    residual = np.zeros((rows, 6))
    wrenches = {c.name: np.zeros((rows, 6)) for c in scenario.contacts}
    weight = 1.0 / tolerance
    for i in range(rows):
        row = _row(robot, data, q[i], d.velocity[i], d.acceleration[i], sets[i].supports)
        x = _distribute(row, weight, safe)
        supplied = row.G @ x
        tau[i] = row.b[6:] - supplied[6:]
        residual[i] = row.T @ (row.b[:6] - supplied[:6])
        k = 0
        for name, centre, point in row.points:
            force = point.E @ x[k : k + point.E.shape[1]]
            k += point.E.shape[1]
            wrenches[name][i] += np.concatenate([force, np.cross(point.position - centre, force)])
    joint_ratio = np.abs(tau) / safe
    speeds = np.max(spline_speeds(d), axis=1) / robot.velocity_limit
    return Dynamics(
        tau=tau,
        torque_ratio=np.max(joint_ratio, axis=1, initial=0.0),
        joint_ratio=joint_ratio,
        contact_wrenches=wrenches,
        base_wrench_residual=residual,
        velocity_ratio_interpolated=np.max(speeds, axis=1, initial=0.0),
        speed_ratio=speeds,
        robot_mass=robot.mass,
        joints=joint_names(model),
        effort_limit=effort,
        velocity_limit=robot.velocity_limit,
        base_tolerance=tolerance,
    )
