"""An inverse-dynamics check of a whole-body motion written from the file contracts alone (whole-body-format.md,
trajectory-format.md, scenario-format.md), not from baloco's code.

It reads ``q`` from whole_body.json and each contact's force from the plan's ``contact_forces``, builds the URDF
with a free-flyer root in Pinocchio, and at each acceleration row i (rows 1..K-1, where the finite differences
of both neighbours exist, and row 0 when the plan starts at rest: the robot still before t_0):

- ``v+ = difference(q[i], q[i+1]) / dt``, ``v- = -difference(q[i], q[i-1]) / dt`` (both in the tangent space at
  ``q[i]``), ``v = (v- + v+) / 2``, ``a = (v+ - v-) / dt``; ``b = rnea(q[i], v, a)``;
- each active contact's plan force is split over its points (the plan's ``contact_points`` of that row, moved to
  the robot's contact centre: the frame's placement applied to its ``offset``), each point's force in a
  four-sided friction pyramid of the scenario's ``friction`` about its ``normal`` (its edges on the cone, turned
  so that one edge plane holds the plan's force: every force of the cone is reachable), summing to the plan's;
- a linear program (HiGHS) first finds the least largest base torque residual (the free-flyer rows' wrench, in
  the world frame about the CoM, over its tolerance), then, allowing the residual up to that or to the
  tolerance, the least largest ``|tau_j| / effort_j``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yaml
from numpy.typing import NDArray
from scipy.optimize import linprog


@dataclass(frozen=True)
class Check:
    """What the check found.

    Attributes:
        times: The rows' times [s].
        torque_ratio: Largest ``|tau_j| / effort_j`` per row.
        joint: The joint of each row's largest ratio.
        base_torque: Least largest base torque residual component per row [N m] (the first program's).
        base_force: Largest base force residual component per row [N] (the plan's forces against the motion's).
        torque_tolerance: The whole-body file's base torque tolerance [N m].
    """

    times: NDArray[np.float64]
    torque_ratio: NDArray[np.float64]
    joint: list[str]
    base_torque: NDArray[np.float64]
    base_force: NDArray[np.float64]
    torque_tolerance: float


def _skew(r: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _pyramid(normal: NDArray[np.float64], mu: float, force: NDArray[np.float64]) -> NDArray[np.float64]:
    """The four edges (columns) of the pyramid inscribed in the cone, one edge plane through ``force``."""
    n = normal / np.linalg.norm(normal)
    tangent = force - (force @ n) * n
    if np.linalg.norm(tangent) < 1e-9:
        tangent = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    t1 = tangent / np.linalg.norm(tangent)
    t2 = np.cross(n, t1)
    return np.column_stack([n + mu * t1, n - mu * t1, n + mu * t2, n - mu * t2])


def _urdf(name: str) -> Path:
    robots = Path(pin.__file__).resolve()
    for parent in robots.parents:
        candidate = parent / "share" / "example-robot-data" / "robots" / name
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(name)


def _contacts(scenario: Path) -> dict[str, dict[str, Any]]:
    document = yaml.safe_load(scenario.read_text())
    return {c["name"]: c for c in document["contacts"]}


def _read(
    whole_body: Path, trajectory: Path, scenario: Path
) -> tuple[dict[str, Any], dict[str, Any], dict[str, dict[str, Any]], Any]:
    """The whole-body file, the trajectory, the scenario's contacts by name, and the URDF's model with a free
    flyer."""
    body = json.loads(whole_body.read_text())
    plan = json.loads(trajectory.read_text())
    model = pin.buildModelFromUrdf(str(_urdf(body["urdf"])), pin.JointModelFreeFlyer())
    return body, plan, _contacts(scenario), model


def check(whole_body: Path, trajectory: Path, scenario: Path) -> Check:
    """Run the check on the three files (module docstring)."""
    body, plan, contacts, model = _read(whole_body, trajectory, scenario)
    data = model.createData()
    q = np.array(body["q"], dtype=float)
    t = np.array(body["t"], dtype=float)
    dt = float(t[1] - t[0])
    effort = np.asarray(model.effortLimit[6:], dtype=float)
    names = [
        model.names[j] + ("" if model.joints[j].nv == 1 else f"[{k}]")
        for j in range(2, model.njoints)
        for k in range(model.joints[j].nv)
    ]
    tolerance = float(body["tolerances"]["base_torque"])
    forces = {name: np.array(rows, dtype=float) for name, rows in plan["contact_forces"].items()}
    ratios, joints, torques, residual_forces, times = [], [], [], [], []
    at_rest = not np.any(plan["com_velocity"][0])
    for i in range(0 if at_rest else 1, len(q) - 1):
        after = np.asarray(pin.difference(model, q[i], q[i + 1])) / dt
        before = -np.asarray(pin.difference(model, q[i], q[i - 1])) / dt if i else np.zeros(model.nv)
        b = np.asarray(pin.rnea(model, data, q[i], (after + before) / 2.0, (after - before) / dt), dtype=float)
        pin.computeJointJacobians(model, data, q[i])
        pin.updateFramePlacements(model, data)
        com = np.asarray(pin.centerOfMass(model, data, q[i]), dtype=float)
        points = np.array(plan["contact_points"][i], dtype=float).reshape(-1, 3)
        owners = plan["contact_names"][i]
        columns: list[NDArray[np.float64]] = []
        equalities: list[tuple[int, int, NDArray[np.float64]]] = []
        targets: list[NDArray[np.float64]] = []
        for name in dict.fromkeys(owners):
            contact = contacts[name]
            frame = body["contact_frames"][name]
            frame_id = model.getFrameId(frame["frame"])
            placement = data.oMf[frame_id]
            centre = np.asarray(placement.act(np.array(frame["offset"], dtype=float)))
            J = np.asarray(pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED))
            mine = points[[k for k, owner in enumerate(owners) if owner == name]]
            force = forces[name][i]
            edges = _pyramid(np.array(contact.get("normal", [0.0, 0.0, 1.0]), dtype=float), contact["friction"], force)
            first = sum(c.shape[1] for c in columns)
            for point in mine:
                at = centre + point - mine.mean(axis=0)
                linear = J[:3] - _skew(at - placement.translation) @ J[3:]
                columns.append(linear.T @ edges)
            equalities.append((first, len(mine), edges))
            targets.append(force)
        G = np.hstack(columns) if columns else np.zeros((model.nv, 0))
        n = G.shape[1]
        A_eq = np.zeros((3 * len(equalities), n + 1))
        for r, (first, count, edges) in enumerate(equalities):
            for k in range(count):
                A_eq[3 * r : 3 * r + 3, first + 4 * k : first + 4 * k + 4] = edges
        b_eq = np.concatenate(targets) if targets else np.zeros(0)
        # the base rows as a world wrench about the CoM: residual = W (b[:6] - G[:6] x)
        shift = np.eye(6)
        shift[3:, :3] = -_skew(com)
        W = shift @ np.asarray(data.oMi[1].toDualActionMatrix())
        base, base_map = W @ b[:6], W @ G[:6]
        cost = np.zeros(n + 1)
        cost[-1] = 1.0
        column = np.ones((3, 1))
        torque_rows = np.vstack([np.hstack([-base_map[3:], -column]), np.hstack([base_map[3:], -column])])
        first_lp = linprog(
            cost,
            A_ub=torque_rows,
            b_ub=np.concatenate([-base[3:], base[3:]]),
            A_eq=A_eq if n else None,
            b_eq=b_eq if n else None,
            bounds=[(0, None)] * (n + 1),
            method="highs",
        )
        assert first_lp.status == 0, f"row {i}: no distribution of the plan's forces ({first_lp.message})"
        allowed = max(float(first_lp.x[-1]), tolerance) + 1e-9
        limited = np.isfinite(effort) & (effort > 0)
        joint_map, joint_b = G[6:][limited] / effort[limited, None], b[6:][limited] / effort[limited]
        tall = np.ones((int(limited.sum()), 1))
        flat = np.zeros((3, 1))
        second = linprog(
            cost,
            A_ub=np.vstack(
                [
                    np.hstack([-base_map[3:], flat]),
                    np.hstack([base_map[3:], flat]),
                    np.hstack([-joint_map, -tall]),
                    np.hstack([joint_map, -tall]),
                ]
            ),
            b_ub=np.concatenate([allowed - base[3:], allowed + base[3:], -joint_b, joint_b]),
            A_eq=A_eq if n else None,
            b_eq=b_eq if n else None,
            bounds=[(0, None)] * (n + 1),
            method="highs",
        )
        assert second.status == 0, f"row {i}: {second.message}"
        x = second.x[:n]
        tau = b[6:] - G[6:] @ x
        ratio = np.where(limited, np.abs(tau) / np.where(limited, effort, 1.0), 0.0)
        ratios.append(float(ratio.max()))
        joints.append(names[int(ratio.argmax())])
        torques.append(float(first_lp.x[-1]))
        residual_forces.append(float(np.abs(base[:3] - base_map[:3] @ x).max()))
        times.append(float(t[i]))
    return Check(np.array(times), np.array(ratios), joints, np.array(torques), np.array(residual_forces), tolerance)


def _hermite_slopes(s: NDArray[np.float64]) -> NDArray[np.float64]:
    """Derivatives of the six quintic Hermite basis functions at ``s`` (rows: p0, v0, a0, a1, v1, p1)."""
    return np.array(
        [
            -30 * s**2 + 60 * s**3 - 30 * s**4,
            1 - 18 * s**2 + 32 * s**3 - 15 * s**4,
            (2 * s - 9 * s**2 + 12 * s**3 - 5 * s**4) / 2,
            (3 * s**2 - 8 * s**3 + 5 * s**4) / 2,
            -12 * s**2 + 28 * s**3 - 15 * s**4,
            30 * s**2 - 60 * s**3 + 30 * s**4,
        ]
    )


def kinematic_failures(whole_body: Path, trajectory: Path, scenario: Path) -> list[str]:
    """The whole-body contract's kinematic criteria the motion fails, from ``q`` alone: the CoM within 10 mm of the
    plan's; each active contact's centre within 5 mm of its phase's position and, for a rectangle on a flat phase,
    its normal and yaw within 3 degrees; every joint within its URDF limits; the joint speeds between samples
    (``difference(q[i], q[i+1]) / dt``) and on the quintic Hermite spline the file's ``interpolation`` states
    (velocity and acceleration at each sample the finite differences, at t_K the last interval's velocity and
    zero acceleration; 41 points per interval) within the URDF's velocity limits; the root's z axis within the
    file's trunk tilt of vertical. Each failure is named once, with its first sample time."""
    body, plan, contacts, model = _read(whole_body, trajectory, scenario)
    data = model.createData()
    q = np.array(body["q"], dtype=float)
    t = np.array(body["t"], dtype=float)
    dt = float(t[1] - t[0])
    tilt = float(body.get("tolerances", {}).get("trunk_tilt", np.radians(15.0)))
    angle = np.radians(3.0)
    found: dict[str, float] = {}

    def fail(name: str, when: float) -> None:
        found.setdefault(name, when)

    for i, when in enumerate(t):
        com = pin.centerOfMass(model, data, q[i])
        pin.framesForwardKinematics(model, data, q[i])
        if np.linalg.norm(com - np.array(plan["com"][i])) > 0.010:
            fail("CoM off the plan", when)
        for name, contact in contacts.items():
            active = [
                p for p in contact["phases"] if p["start"] - 1e-9 <= when and ("end" not in p or when < p["end"] - 1e-9)
            ]
            if not active:
                continue
            frame = body["contact_frames"][name]
            placement = data.oMf[model.getFrameId(frame["frame"])]
            if np.linalg.norm(placement.act(np.array(frame["offset"], dtype=float)) - active[0]["position"]) > 0.005:
                fail(f"{name} off its placement", when)
            normal = np.array(active[0].get("normal", contact.get("normal", [0.0, 0.0, 1.0])), dtype=float)
            if "rectangle" in contact["shape"] and abs(normal[2]) > 1.0 - 1e-9:
                z_axis, x_axis = placement.rotation[:, 2], placement.rotation[:, 0]
                yaw = float(active[0].get("yaw", 0.0))
                if np.arccos(min(1.0, float(z_axis[2]))) > angle:
                    fail(f"{name} normal off", when)
                if abs(np.angle(np.exp(1j * (np.arctan2(x_axis[1], x_axis[0]) - yaw)))) > angle:
                    fail(f"{name} yaw off", when)
        if np.any(q[i, 7:] < model.lowerPositionLimit[7:]) or np.any(q[i, 7:] > model.upperPositionLimit[7:]):
            fail("joint past a position limit", when)
        rotation = pin.Quaternion(q[i, 6], q[i, 3], q[i, 4], q[i, 5]).normalized().toRotationMatrix()
        if np.arccos(min(1.0, rotation[2, 2])) > tilt:
            fail("trunk tilted", when)
    limit = np.asarray(model.velocityLimit[6:], dtype=float)
    steps = np.array([np.asarray(pin.difference(model, q[i], q[i + 1]))[6:] for i in range(len(q) - 1)])
    for i in np.flatnonzero(np.max(np.abs(steps) / dt / limit, axis=1) > 1.0)[:1]:
        fail("joint speed over its limit", float(t[i + 1]))
    after = steps / dt
    before = np.vstack([np.zeros((1, after.shape[1])), after[:-1]])  # the plans start at rest
    velocity = np.vstack([(before + after) / 2.0, after[-1:]])
    acceleration = np.vstack([(after - before) / dt, np.zeros((1, after.shape[1]))])
    basis = _hermite_slopes(np.linspace(0.0, 1.0, 41))  # (6, 41)
    for i in range(len(steps)):
        ends = np.array(
            [
                np.zeros_like(steps[i]),
                velocity[i] * dt,
                acceleration[i] * dt * dt,
                acceleration[i + 1] * dt * dt,
                velocity[i + 1] * dt,
                steps[i],
            ]
        )
        if np.max(np.abs(basis.T @ ends) / dt / limit) > 1.0:
            fail("joint speed over its limit between samples", float(t[i + 1]))
            break
    return [f"{name} (first at t = {when:.2f} s)" for name, when in found.items()]
