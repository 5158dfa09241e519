"""The dynamic verdict of ``baloco execute``: an analytical stand, the interpolation, and an independent LP check.

The LP check is written from the whole-body contract alone: it builds the model from the URDF the file names,
finite-differences q on the manifold (pin.difference, the file's stated interpolation), recomputes the
generalised force with Pinocchio's RNEA and redistributes the contacts' forces over their corners (the scenario's
rectangles at the file's contact centres) in inscribed friction pyramids with scipy's linprog.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from scipy.optimize import linprog

pin = pytest.importorskip("pinocchio")
pytest.importorskip("pink")

from baloco.model import load_scenario  # noqa: E402
from baloco.model.robot_spec import example_robot_data_dir  # noqa: E402

if example_robot_data_dir() is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

from baloco.balance.placement import placement  # noqa: E402
from baloco.cli import EXIT_NOT_BALANCED, EXIT_OK, main  # noqa: E402
from baloco.robot.dynamics import base_tolerance, dynamics  # noqa: E402
from baloco.robot.interpolation import derivatives, spline_speeds  # noqa: E402
from baloco.robot.models import load_robot  # noqa: E402
from baloco.trajectory import Trajectory  # noqa: E402
from builders import romeo_standing, romeo_unseen_walk  # noqa: E402

RATIO_TOL = 1e-3  # agreement of the file's torque ratios with the LP's optimum


@pytest.fixture(scope="module")
def romeo() -> Any:
    return load_robot("romeo")


def standing(robot: Any, samples: int = 4) -> tuple[Any, np.ndarray]:
    """Romeo in its reference posture, still, on flat ground: a scenario with both feet where the reference
    puts them, and ``samples`` identical configurations."""
    return romeo_standing(robot, 0.1 * (samples - 1)), np.tile(robot.reference, (samples, 1))


def test_a_still_stand_needs_the_gravity_torques_and_no_base_wrench(romeo: Any) -> None:
    """Standing still in the reference posture: the base residual is zero, the feet carry the weight
    (sum of forces (0, 0, M g), no pull), every joint off the legs holds exactly its gravity torque, and the leg
    torques are the gravity torques minus the feet's wrenches through the foot Jacobians."""
    scenario, q = standing(romeo)
    tol = base_tolerance(romeo.mass, 0.01, 0.005)
    dyn = dynamics(scenario, romeo, q, tol)
    model, data = romeo.model, romeo.model.createData()
    gravity = np.asarray(pin.computeGeneralizedGravity(model, data, q[0]))
    pin.computeJointJacobians(model, data, q[0])
    pin.updateFramePlacements(model, data)
    legs = np.zeros(model.nv - 6, dtype=bool)
    for name in ("left_foot", "right_foot"):
        legs[romeo.chain_velocity_indices(name) - 6] = True
    weight = romeo.mass * 9.81
    for i in range(len(q) - 1):
        np.testing.assert_allclose(dyn.base_wrench_residual[i], 0.0, atol=1e-6 * weight)
        forces = sum(w[i, :3] for w in dyn.contact_wrenches.values())
        np.testing.assert_allclose(forces, [0.0, 0.0, weight], atol=1e-6 * weight)
        assert all(w[i, 2] >= -1e-9 for w in dyn.contact_wrenches.values())
        np.testing.assert_allclose(dyn.tau[i, ~legs], gravity[6:][~legs], atol=1e-9)
        expected = gravity.copy()
        for name, wrench in dyn.contact_wrenches.items():
            frame = romeo.frame(name)
            J = np.asarray(pin.getFrameJacobian(model, data, frame.frame_id, pin.LOCAL_WORLD_ALIGNED))
            arm = frame.placement(data)[0] - data.oMf[frame.frame_id].translation
            linear = J[:3] - np.cross(arm, J[3:].T).T
            expected -= linear.T @ wrench[i, :3] + J[3:].T @ wrench[i, 3:]
        np.testing.assert_allclose(dyn.tau[i], expected[6:], atol=1e-6)
    assert np.max(dyn.torque_ratio) < 1.0


def test_the_spline_passes_the_finite_differences_and_a_steady_motion_keeps_its_speed(romeo: Any) -> None:
    """A motion at constant joint speed has zero accelerations and the spline's speed equals it everywhere; a
    stop and start (speed v, 0, v) makes the spline's speed exceed v between samples, the finite differences
    never."""
    model = romeo.model
    dt, speed = 0.1, 0.5
    steady = np.array(
        [
            pin.integrate(model, romeo.reference, np.r_[np.zeros(6), np.full(model.nv - 6, speed * dt * k)])
            for k in range(5)
        ]
    )
    d = derivatives(model, steady, dt, np.r_[np.zeros(6), np.full(model.nv - 6, speed)])
    np.testing.assert_allclose(d.acceleration[:, 6:], 0.0, atol=1e-9)
    np.testing.assert_allclose(spline_speeds(d), speed, rtol=1e-9)
    steps = [0.0, 1.0, 1.0, 2.0]
    jerky = np.array(
        [
            pin.integrate(model, romeo.reference, np.r_[np.zeros(6), np.full(model.nv - 6, speed * dt * s)])
            for s in steps
        ]
    )
    d = derivatives(model, jerky, dt, np.zeros(model.nv))
    assert np.max(np.abs(d.steps[:, 6:])) / dt == pytest.approx(speed)
    assert np.max(spline_speeds(d)) > 1.05 * speed


def lp(cost: np.ndarray, rows: list[np.ndarray], bounds: list[np.ndarray]) -> Any:
    """``min cost x`` s.t. ``rows[k] x <= bounds[k]`` and ``x >= 0`` (pyramid coefficients and one bound)."""
    result = linprog(cost, A_ub=np.vstack(rows), b_ub=np.concatenate(bounds), bounds=(0, None), method="highs")
    assert result.status == 0
    return result


def independent_dynamics(scenario_name: str, plan_path: Path, whole: dict[str, Any]) -> dict[str, np.ndarray]:
    """Per acceleration row, from the contract: the least tolerance-weighted base residual (max norm) and the
    least largest torque ratio with the residual the file reports; and tau recomputed from the file's wrenches."""
    robots = example_robot_data_dir()
    assert robots is not None
    model = pin.buildModelFromUrdf(str(robots / whole["urdf"]), pin.JointModelFreeFlyer())
    data = model.createData()
    scenario = placement(load_scenario(scenario_name), Trajectory.load(plan_path)).scenario
    assert not np.any(scenario.initial_velocity)
    q, dt = np.array(whole["q"]), scenario.dt
    steps = [np.zeros(model.nv)] + [pin.difference(model, q[i], q[i + 1]) for i in range(len(q) - 1)]
    tol = np.array([whole["tolerances"]["base_force"]] * 3 + [whole["tolerances"]["base_torque"]] * 3)
    effort = model.effortLimit[6:]
    out: dict[str, list[Any]] = {"residual_level": [], "ratio": [], "tau": []}
    for i in range(len(q) - 1):
        v = (steps[i] + steps[i + 1]) / (2 * dt)
        a = (steps[i + 1] - steps[i]) / dt**2
        need = pin.rnea(model, data, q[i], v, a).copy()
        pin.computeJointJacobians(model, data, q[i])
        pin.framesForwardKinematics(model, data, q[i])
        com = pin.centerOfMass(model, data, q[i])
        to_world = data.oMi[1].toDualActionMatrix()
        about_com = np.eye(6)
        about_com[3:, :3] = -pin.skew(com)
        T = about_com @ to_world
        columns = []
        recomputed = need.copy()
        for support in scenario.contact_sets[i].supports:
            spec = whole["contact_frames"][support.name]
            fid = model.getFrameId(spec["frame"])
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            origin = data.oMf[fid].translation
            centre = data.oMf[fid].act(np.array(spec["offset"]))
            wrench = np.array(whole["contact_wrenches"][support.name][i])
            at_centre = J[:3] - pin.skew(centre - origin) @ J[3:]
            recomputed -= at_centre.T @ wrench[:3] + J[3:].T @ wrench[3:]
            n, mu = support.normal, support.friction
            assert mu is not None
            t1 = np.cross(n, [1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.cross(n, [0.0, 1.0, 0.0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n, t1)
            for corner in support.points:
                point = centre + corner - support.position
                at_point = J[:3] - pin.skew(point - origin) @ J[3:]
                for edge in (n + mu * t1, n - mu * t1, n + mu * t2, n - mu * t2):
                    columns.append(at_point.T @ edge)
        G = np.array(columns).T
        n = G.shape[1]
        base_map, base = (T @ G[:6]) / tol[:, None], (T @ need[:6]) / tol
        one = np.ones((6, 1))
        first = lp(np.r_[np.zeros(n), 1.0], [np.hstack([-base_map, -one]), np.hstack([base_map, -one])], [-base, base])
        allowed = np.abs(np.array(whole["base_wrench_residual"][i])) / tol + 1e-5
        joint_map, joint = G[6:] / effort[:, None], need[6:] / effort
        tall, flat = np.ones((len(effort), 1)), np.zeros((6, 1))
        second = lp(
            np.r_[np.zeros(n), 1.0],
            [
                np.hstack([-base_map, flat]),
                np.hstack([base_map, flat]),
                np.hstack([-joint_map, -tall]),
                np.hstack([joint_map, -tall]),
            ],
            [allowed - base, allowed + base, -joint, joint],
        )
        out["residual_level"].append(first.fun)
        out["ratio"].append(second.fun)
        out["tau"].append(recomputed[6:])
    return {key: np.array(values) for key, values in out.items()}


@pytest.mark.slow
def test_the_torque_ratios_of_an_unseen_walk_agree_with_an_independent_lp(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A Romeo-sized walk not from baloco's files (builders.romeo_unseen_walk), planned by aqp and executed (exit
    3): the file's tau is RNEA minus its contact wrenches through the contact Jacobians; its residual is the
    least an LP over corner forces in friction pyramids finds (max norm, in tolerance units); its torque ratios
    are the LP's least ratios with that residual, within 1e-3; the verdict, in the file and in the printed
    summary, names the binding joint over its limit with the LP's ratio."""
    scenario, plan, out = tmp_path / "unseen.yaml", tmp_path / "plan.json", tmp_path / "run"
    scenario.write_text(yaml.safe_dump(romeo_unseen_walk()), encoding="utf-8")
    assert main(["solve", str(scenario), "--method", "aqp", "--quiet", "--out", str(plan)]) == EXIT_OK
    capsys.readouterr()
    assert main(["execute", str(scenario), str(plan), "--out", str(out)]) == EXIT_NOT_BALANCED
    printed = capsys.readouterr().out
    whole = json.loads((out / "whole_body.json").read_text())
    check = independent_dynamics(str(scenario), plan, whole)
    tau = np.array(whole["tau"])
    np.testing.assert_allclose(tau, check["tau"], atol=1e-6 * np.max(np.abs(tau)))
    effort = load_robot("romeo").model.effortLimit[6:]
    np.testing.assert_allclose(whole["torque_ratio"], np.max(np.abs(tau) / effort, axis=1), rtol=1e-9)
    tol = np.array([whole["tolerances"]["base_force"]] * 3 + [whole["tolerances"]["base_torque"]] * 3)
    level = np.max(np.abs(np.array(whole["base_wrench_residual"])) / tol, axis=1)
    np.testing.assert_allclose(level, check["residual_level"], atol=1e-4)
    np.testing.assert_allclose(whole["torque_ratio"], check["ratio"], atol=RATIO_TOL)
    assert whole["executable"] is False
    worst = max(whole["torque_ratio"])
    joint = whole["joint_names"][int(np.argmax(np.max(np.abs(tau) / effort, axis=0)))]
    torque = next(r for r in whole["reasons"] if r.startswith("joint torque over its limit"))
    assert f"worst {joint} {worst:.2f}x" in torque and f"largest torque {worst:.2f}x its limit ({joint})" in printed
    assert np.max(check["ratio"]) == pytest.approx(worst, abs=RATIO_TOL) and worst > 1.0
