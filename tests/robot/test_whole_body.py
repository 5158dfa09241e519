"""``baloco execute`` and an independent forward-kinematics check of every whole_body.json it writes.

The check below shares no code with baloco.robot: it builds the model from the URDF the file names, recomputes
the CoM and the contact frames from q with Pinocchio, and compares them with the trajectory file and the
scenario's contact placements (model layer), the URDF's limits and the contract's tolerances. It judges the
kinematic criteria; the dynamic ones (torques, base wrench, speeds between samples) are checked independently in
test_dynamics.py, and here read from the file's own per-row arrays against its stated tolerances.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

pin = pytest.importorskip("pinocchio")
pytest.importorskip("pink")

from baloco.cli import EXIT_BAD_INPUT, EXIT_NOT_BALANCED, EXIT_OK, main  # noqa: E402
from baloco.model import load_scenario  # noqa: E402
from baloco.model.robot_spec import example_robot_data_dir  # noqa: E402
from baloco.trajectory import Trajectory  # noqa: E402
from builders import romeo_unseen_walk  # noqa: E402

if example_robot_data_dir() is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

COM_TOL = 0.010  # [m] the whole-body contract's tolerances
CONTACT_TOL = 0.005  # [m]
ANGLE_TOL = math.radians(3.0)
TILT_TOL = math.radians(15.0)


def independent_verdict(scenario_name: str | Path, trajectory_path: Path, whole_path: Path) -> dict[str, Any]:
    """Recompute the whole-body verdict of ``whole_path`` from its q alone."""
    whole = json.loads(whole_path.read_text())
    assert whole["format"] == "baloco-whole-body/1"
    robots = example_robot_data_dir()
    assert robots is not None
    urdf = Path(whole["urdf"]) if Path(whole["urdf"]).is_absolute() else robots / whole["urdf"]
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    data = model.createData()
    scenario = load_scenario(scenario_name)
    plan = Trajectory.load(trajectory_path)
    q = np.array(whole["q"])
    times = np.array(whole["t"])
    np.testing.assert_allclose(times, scenario.times, atol=1e-9)
    assert q.shape == (len(times), model.nq)
    tilt_tol = whole.get("tolerances", {}).get("trunk_tilt", TILT_TOL)
    bad = np.zeros(len(times), dtype=bool)
    com_error = np.zeros(len(times))
    for i, t in enumerate(times):
        com = pin.centerOfMass(model, data, q[i])
        pin.framesForwardKinematics(model, data, q[i])
        com_error[i] = np.linalg.norm(com - plan.com[i])
        bad[i] |= com_error[i] > COM_TOL
        for support in scenario.contact_points_at(float(t)).supports:
            spec = whole["contact_frames"][support.name]
            placement = data.oMf[model.getFrameId(spec["frame"])]
            centre = placement.act(np.array(spec["offset"]))
            error = np.linalg.norm(centre - support.position)
            assert whole["contact_errors"][support.name][i] == pytest.approx(error, abs=1e-9)
            bad[i] |= error > CONTACT_TOL
            if support.kind == "rectangle":
                assert support.axes is not None
                z_axis, x_axis = placement.rotation[:, 2], placement.rotation[:, 0]
                bad[i] |= math.acos(min(1.0, float(z_axis @ support.normal))) > ANGLE_TOL
                yaw = math.atan2(float(x_axis @ support.axes[1]), float(x_axis @ support.axes[0]))
                bad[i] |= abs(yaw) > ANGLE_TOL
        joints = q[i, 7:]
        bad[i] |= bool(np.any(joints < model.lowerPositionLimit[7:]) or np.any(joints > model.upperPositionLimit[7:]))
        rotation = pin.Quaternion(q[i, 6], q[i, 3], q[i, 4], q[i, 5]).normalized().toRotationMatrix()
        tilt = math.acos(min(1.0, rotation[2, 2]))
        assert whole["trunk_tilt"][i] == pytest.approx(tilt, abs=1e-9)
        bad[i] |= tilt > tilt_tol
        if i > 0:
            speed = np.abs(pin.difference(model, q[i - 1], q[i])[6:]) / scenario.dt
            ratio = float(np.max(speed / model.velocityLimit[6:]))
            assert whole["velocity_ratio"][i - 1] == pytest.approx(ratio, rel=1e-9)
            bad[i] |= ratio > 1.0
    np.testing.assert_allclose(whole["com_error"], com_error, atol=1e-9)
    return {"executable": not bool(bad.any()), "failing_times": [float(t) for t in times[bad]], "file": whole}


def dynamic_failing_times(whole: dict[str, Any]) -> list[float]:
    """The samples the file's dynamic arrays fail at (a row at its sample, an interval at the sample ending it),
    against the contract's limits and the file's tolerances."""
    times = np.array(whole["t"])
    tol = whole["tolerances"]
    limit = np.array([tol["base_force"]] * 3 + [tol["base_torque"]] * 3)
    rows = (np.array(whole["torque_ratio"]) > 1.0) | np.any(
        np.abs(np.array(whole["base_wrench_residual"])) > limit, axis=1
    )
    bad = np.append(rows, False) | np.concatenate([[False], np.array(whole["velocity_ratio_interpolated"]) > 1.0])
    return [float(t) for t in times[bad]]


def plan_and_execute(
    tmp_path: Path, scenario: str | Path, method: str, mass_from_plan: bool = False
) -> tuple[int, Path, Path]:
    plan = tmp_path / f"plan-{method}.json"
    assert main(["solve", str(scenario), "--method", method, "--quiet", "--out", str(plan)]) == EXIT_OK
    out = tmp_path / f"exec-{method}"
    flags = ["--mass-from-plan"] if mass_from_plan else []
    status = main(["execute", str(scenario), str(plan), "--robot", "romeo", "--out", str(out), *flags])
    return status, plan, out / "whole_body.json"


@pytest.mark.slow
def test_paper_walk_is_not_executable_upright_and_the_check_agrees(tmp_path: Path) -> None:
    """The paper's walk (CoM 0.6 m, 0.355 m strides; its 36.66 kg accepted with --mass-from-plan) is not
    executable by Romeo upright (exit 3); the file's failing times are those the forward kinematics check finds
    together with its dynamic failures, and the file gives the CoM error as a reason."""
    status, plan, whole = plan_and_execute(tmp_path, "walk", "aqp", mass_from_plan=True)
    verdict = independent_verdict("walk", plan, whole)
    assert status == EXIT_NOT_BALANCED
    assert verdict["executable"] is False and verdict["file"]["executable"] is False
    expected = sorted(set(verdict["failing_times"]) | set(dynamic_failing_times(verdict["file"])))
    assert verdict["file"]["failing_times"] == pytest.approx(expected)
    assert any(reason.startswith("CoM off the plan") for reason in verdict["file"]["reasons"])


@pytest.mark.slow
def test_an_unseen_romeo_sized_walk_is_tracked_but_overloads_the_knee(tmp_path: Path) -> None:
    """A turned, displaced Romeo-sized walk written here (mass from the model) is planned and tracked: the
    forward-kinematics check confirms every kinematic criterion. Planned within Romeo's ankle limits, its bent
    knees (CoM 0.65 m on full feet) need more torque than Romeo has (measured 1.21x): exit 3, LKneePitch named,
    failing times those of the dynamic arrays."""
    path = tmp_path / "unseen.yaml"
    path.write_text(yaml.safe_dump(romeo_unseen_walk()), encoding="utf-8")
    status, plan, whole = plan_and_execute(tmp_path, path, "aqp")
    verdict = independent_verdict(path, plan, whole)
    assert verdict["executable"] is True
    file = verdict["file"]
    assert status == EXIT_NOT_BALANCED and file["executable"] is False
    assert file["failing_times"] == pytest.approx(dynamic_failing_times(file))
    assert any(r.startswith("joint torque over its limit") and "worst LKneePitch " in r for r in file["reasons"])


def test_execute_without_a_robot_is_bad_input(tmp_path: Path) -> None:
    """A scenario naming no robot, executed without --robot, exits 2 before any IK."""
    plan = tmp_path / "walk.json"
    assert main(["solve", "walk", "--quiet", "--out", str(plan)]) == EXIT_OK
    assert main(["execute", "walk", str(plan), "--out", str(tmp_path / "out")]) == EXIT_BAD_INPUT


def test_execute_of_a_plan_for_another_grid_is_bad_input(tmp_path: Path) -> None:
    """A trajectory planned on another time grid (3.4 s against walk-romeo's 4.5 s) exits 2."""
    path = tmp_path / "unseen.yaml"
    path.write_text(yaml.safe_dump(romeo_unseen_walk()), encoding="utf-8")
    plan = tmp_path / "unseen.json"
    assert main(["solve", str(path), "--quiet", "--out", str(plan)]) == EXIT_OK
    assert main(["execute", "walk-romeo", str(plan), "--out", str(tmp_path / "out")]) == EXIT_BAD_INPUT


@pytest.mark.slow
def test_whole_body_puts_a_region_foot_where_the_plan_chose(tmp_path: Path) -> None:
    """A plan of walk-romeo whose right foot lands 3 cm ahead of its region's centre (its file's
    contact_positions) is executed with that foot there: forward kinematics of the written q puts the foot's
    contact frame within the contract's 5 mm of the chosen position once it has landed, 3 cm from the default."""
    from baloco import solve
    from baloco.balance import judge
    from baloco.model import save_scenario, with_foothold_regions
    from baloco.model.positions import ContactPositions

    scenario = with_foothold_regions(load_scenario("walk-romeo"), 1.6, size=(0.1, 0.1), play=True)
    table = {name: rows.copy() for name, rows in scenario.positions.table.items()}
    default = table["right_foot"][1].copy()
    table["right_foot"][1] = default + np.array([0.03, 0.0, 0.0])
    chosen = ContactPositions(table)
    plan = solve(scenario.with_positions(chosen)).with_(scenario=scenario.name, contact_positions=chosen)
    plan = judge(scenario, plan)
    assert plan.is_balanced
    scenario_path, plan_path, out = tmp_path / "s.yaml", tmp_path / "plan.json", tmp_path / "wb"
    save_scenario(scenario, scenario_path)
    plan.save(plan_path)
    main(["execute", str(scenario_path), str(plan_path), "--robot", "romeo", "--out", str(out)])
    whole = json.loads((out / "whole_body.json").read_text())
    robots = example_robot_data_dir()
    assert robots is not None
    urdf = Path(whole["urdf"]) if Path(whole["urdf"]).is_absolute() else robots / whole["urdf"]
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    data = model.createData()
    spec = whole["contact_frames"]["right_foot"]
    lands = next(c for c in scenario.contacts if c.name == "right_foot").phases[1].start
    landed = [i for i, t in enumerate(whole["t"]) if t >= lands - 1e-9]
    for i in landed:
        pin.framesForwardKinematics(model, data, np.array(whole["q"][i]))
        centre = data.oMf[model.getFrameId(spec["frame"])].act(np.array(spec["offset"]))
        assert np.linalg.norm(centre - table["right_foot"][1]) <= CONTACT_TOL
