"""Robot models, kinematic limits and whole-body execution (the ``robot`` extra; skipped without it)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

pin = pytest.importorskip("pinocchio")
pytest.importorskip("pink")

from baloco.model import parse_scenario  # noqa: E402
from baloco.model.robot_spec import example_robot_data_dir, urdf_total_mass  # noqa: E402
from builders import builtin  # noqa: E402

if example_robot_data_dir() is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

from baloco.balance import check_limits  # noqa: E402
from baloco.robot.limits import LimitOptions, com_constraints, derive_region, region  # noqa: E402
from baloco.robot.models import RobotError, load_robot, scenario_robot  # noqa: E402
from baloco.robot.motion import MotionOptions, _swing, heading  # noqa: E402

FITTED = ("walk-romeo", "walk-hand-romeo", "stairs-romeo", "jump-romeo")
FEW = LimitOptions(samples=400)


@pytest.fixture(scope="module")
def romeo() -> Any:
    return load_robot("romeo")


@pytest.fixture(scope="module")
def limits_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """One region cache for the module's tests, outside the user's home."""
    folder = tmp_path_factory.mktemp("baloco-cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("BALOCO_CACHE", str(folder))
        yield folder


@pytest.mark.parametrize("name", ["romeo", "talos"])
def test_model_mass_is_the_sum_of_the_urdf_link_masses(name: str) -> None:
    """Pinocchio's total mass of a built-in robot equals the sum of the URDF's <mass> elements."""
    robot = load_robot(name)
    assert robot.mass == pytest.approx(urdf_total_mass(robot.urdf_path), rel=1e-12)


@pytest.mark.parametrize("name", FITTED)
def test_fitted_scenarios_carry_romeo_s_mass(name: str, romeo: Any) -> None:
    """Each robot-fitted built-in names Romeo and gives Romeo's model mass."""
    scenario = builtin(name)
    assert scenario.robot is not None and scenario.robot.model == "romeo"
    assert scenario.mass == pytest.approx(romeo.mass, abs=1e-4)


def test_reference_posture_stands_on_the_floor_at_half_sitting_height(romeo: Any) -> None:
    """Romeo's reference is the SRDF's half_sitting with both soles on z = 0: CoM 0.663 m high (issue 10)."""
    data = romeo.model.createData()
    com = pin.centerOfMass(romeo.model, data, romeo.reference)
    pin.updateFramePlacements(romeo.model, data)
    for frame in ("l_sole", "r_sole"):
        assert abs(data.oMf[romeo.model.getFrameId(frame)].translation[2]) < 1e-6
    assert com[2] == pytest.approx(0.663, abs=1e-3)


def test_a_contact_s_placement_is_kept_when_the_data_moves_on(romeo: Any) -> None:
    """A contact frame's placement taken at one configuration is still that configuration's (recomputed in fresh
    data) after the same data is placed at another: a touchdown's anchor, kept over a simulation, stays where the
    contact touched down."""
    data = romeo.model.createData()
    frame = romeo.frame("left_foot")
    pin.framesForwardKinematics(romeo.model, data, romeo.reference)
    centre, rotation = frame.placement(data)
    moved = romeo.reference.copy()
    moved[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.3, -0.2, 0.5)).coeffs()
    pin.framesForwardKinematics(romeo.model, data, moved)
    fresh = romeo.model.createData()
    pin.framesForwardKinematics(romeo.model, fresh, romeo.reference)
    expected = fresh.oMf[frame.frame_id]
    assert not np.allclose(data.oMf[frame.frame_id].rotation, expected.rotation)
    np.testing.assert_allclose(rotation, expected.rotation, atol=1e-12)
    np.testing.assert_allclose(centre, expected.act(frame.offset), atol=1e-12)


def test_a_contact_without_a_frame_is_rejected(romeo: Any) -> None:
    """A scenario contact the robot has no frame for is a RobotError naming it."""
    data = {
        "robot": {"model": "romeo", "mass": 40.0},
        "timing": {"dt": 0.1, "duration": 1.0},
        "com": {"initial_position": [0, 0, 0.6], "max_acceleration": 10.0},
        "contacts": [{"name": "tail", "shape": {"point": True}, "phases": [{"start": 0.0, "position": [0, 0, 0]}]}],
    }
    with pytest.raises(RobotError) as info:
        scenario_robot(parse_scenario(data))
    assert "tail" in info.value.key


def test_swing_path_rises_by_the_clearance_above_the_higher_placement() -> None:
    """A swing from z = 0 onto stairs-romeo's first stair starts and ends on the placements and peaks 0.05 above
    the stair."""
    scenario = builtin("stairs-romeo")
    foot = scenario.contacts[0]
    before, after = foot.phases[0], foot.phases[1]
    start, _ = _swing(foot, before, after, 0.0, 0.05)
    middle, _ = _swing(foot, before, after, 0.5, 0.05)
    end, rotation = _swing(foot, before, after, 1.0, 0.05)
    np.testing.assert_allclose(start, before.position, atol=1e-12)
    np.testing.assert_allclose(end, after.position, atol=1e-12)
    assert middle[2] == pytest.approx(max(before.position[2], after.position[2]) + 0.05)
    assert rotation is not None
    np.testing.assert_allclose(rotation[:, 2], [0, 0, 1], atol=1e-12)


def test_heading_follows_the_feet_yaw() -> None:
    """With both feet turned by the same yaw, the trunk heading is that yaw."""
    foot = {"shape": {"rectangle": [0.2, 0.1]}, "phases": [{"start": 0.0, "position": [0, 0, 0], "yaw": 0.7}]}
    data = {
        "robot": {"mass": 40.0},
        "timing": {"dt": 0.1, "duration": 1.0},
        "com": {"initial_position": [0, 0, 0.6], "max_acceleration": 10.0},
        "contacts": [{"name": "left_foot", **foot}, {"name": "right_foot", **foot}],
    }
    assert heading(parse_scenario(data), 0.5) == pytest.approx(0.7)


def test_region_holds_the_reference_posture_and_not_a_com_beyond_the_leg(romeo: Any) -> None:
    """The left foot's region contains the reference posture's CoM (in the sole frame, by forward kinematics) and
    excludes a CoM 0.85 m above the sole, farther than hip height plus the leg's straight length."""
    found = derive_region(romeo, "left_foot", surface=True, options=FEW)
    data = romeo.model.createData()
    com = pin.centerOfMass(romeo.model, data, romeo.reference)
    pin.updateFramePlacements(romeo.model, data)
    centre, rotation = romeo.frame("left_foot").placement(data)
    assert found.contains(rotation.T @ (com - centre))
    assert not found.contains(np.array([0.0, 0.0, 0.85]))
    low, high = found.height_band
    assert low < com[2] < high < 0.85


def test_region_is_cached_on_disk(romeo: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The second request for a region reads the file the first wrote, with the same inequalities."""
    monkeypatch.setenv("BALOCO_CACHE", str(tmp_path))
    first = region(romeo, "right_foot", True, FEW)
    files = list((tmp_path / "limits").glob("*.json"))
    assert len(files) == 1 and romeo.urdf_hash[:16] in files[0].name
    second = region(romeo, "right_foot", True, FEW)
    np.testing.assert_array_equal(first.A, second.A)
    np.testing.assert_array_equal(first.b, second.b)


YAWED = {
    "robot": {"model": "romeo", "mass": 40.0},
    "timing": {"dt": 0.5, "duration": 1.0},
    "com": {"initial_position": [0, 0, 0.6], "max_acceleration": 10.0},
    "contacts": [
        {
            "name": "left_foot",
            "shape": {"rectangle": [0.28, 0.1]},
            "phases": [{"start": 0.0, "end": 0.5, "position": [0.3, 0.2, 0.1], "yaw": 0.9}],
        }
    ],
}


@given(st.lists(st.floats(-0.8, 0.8), min_size=3, max_size=3))
def test_world_constraints_are_the_region_in_the_contact_frame(
    romeo: Any, limits_cache: Path, offset: list[float]
) -> None:
    """A world CoM satisfies a sample's A x <= b exactly when, turned into the yawed foot's frame, it lies in the
    foot's region and height band (single support); a sample with no active contact has no rows."""
    scenario = parse_scenario(YAWED)
    found = region(romeo, "left_foot", True, FEW)
    constraints = com_constraints(scenario, romeo, FEW)
    position = np.array([0.3, 0.2, 0.1])
    c, s = math.cos(0.9), math.sin(0.9)
    frame = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    x = position + np.array(offset)
    inside_world = bool(np.all(constraints[0].A @ x <= constraints[0].b + 1e-9))
    inside_frame = found.contains(frame.T @ (x - position), band=True, tolerance=1e-9)
    assert inside_world == inside_frame
    assert constraints[2].A.shape == (0, 3)


@pytest.mark.slow
@pytest.mark.parametrize("name", FITTED)
def test_checker_reports_the_times_a_plan_leaves_the_limits(romeo: Any, limits_cache: Path, name: str) -> None:
    """A plan that executes (each fitted scenario by aqp within Romeo's limits) is within the default limits; with
    its CoM lifted 0.5 m at t = 0.5 s it violates them there and nowhere else."""
    from baloco.methods import solve
    from baloco.robot.limits import planner_limits

    scenario = builtin(name)
    limits = planner_limits(scenario, romeo)
    plan = solve(scenario, method="aqp", limits=limits)
    assert check_limits(scenario, plan, limits).feasible
    com = plan.com.copy()
    com[round(0.5 / scenario.dt), 2] += 0.5
    report = check_limits(scenario, plan.with_(com=com), limits)
    assert report.violating_times == pytest.approx([0.5])


def test_motion_options_default_clearance_is_five_centimetres() -> None:
    """The swing clearance defaults to 5 cm, as issue 10 asks."""
    assert MotionOptions().clearance == 0.05


LEGS = {  # each robot's left leg, root to sole, from its URDF
    "romeo": ["LHipYaw", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"],
    "talos": [f"leg_left_{k}_joint" for k in range(1, 7)],
}


@pytest.mark.parametrize("name", sorted(LEGS))
def test_a_foot_s_limb_is_its_leg_and_a_seven_joint_arm_has_none(name: str) -> None:
    """The IK leaves out of its posture task the limb a placed rectangle's pose fixes: for each foot, its leg's
    six joints (the URDF's, root to sole); a hand's arm has seven, so none."""
    from baloco.robot.ik import limbs

    robot = load_robot(name)
    names = [robot.model.names[j] for j in range(2, robot.model.njoints)]
    found = limbs(robot)
    assert [names[k] for k in found["left_foot"]] == LEGS[name]
    right = [n.replace("L", "R", 1) if name == "romeo" else n.replace("left", "right") for n in LEGS[name]]
    assert [names[k] for k in found["right_foot"]] == right
    assert len(found["left_hand"]) == len(found["right_hand"]) == 0


def test_trunk_lean_is_interpolated_between_its_waypoints_and_held_beyond() -> None:
    """robot.trunk_lean's waypoints are linear in time between them and held before the first and after the last;
    a scenario without them is upright."""
    from baloco.robot.motion import trunk_lean

    data: dict[str, Any] = {
        "robot": {"model": "romeo", "mass": 40.0, "trunk_lean": [{"t": 1.0, "angle": 0.0}, {"t": 2.0, "angle": 0.2}]},
        "timing": {"dt": 0.1, "duration": 3.0},
        "com": {"initial_position": [0, 0, 0.6], "max_acceleration": 10.0},
        "contacts": [],
    }
    leaning = parse_scenario(data)
    assert [trunk_lean(leaning, t) for t in (0.0, 1.5, 1.75, 3.0)] == pytest.approx([0.0, 0.1, 0.15, 0.2])
    del data["robot"]["trunk_lean"]
    assert trunk_lean(parse_scenario(data), 1.5) == 0.0


@given(st.floats(-math.pi, math.pi), st.floats(-0.5, 0.5))
def test_trunk_rotation_leans_the_z_axis_forward_along_the_heading(heading_angle: float, lean: float) -> None:
    """The trunk's target z axis is at ``lean`` from vertical, tilted along the heading's forward axis
    (sin(lean) (cos h, sin h), cos(lean)), and its y axis stays horizontal: a pitch, no roll."""
    from baloco.robot.ik import trunk_rotation

    rotation = trunk_rotation(heading_angle, lean)
    expected = [math.sin(lean) * math.cos(heading_angle), math.sin(lean) * math.sin(heading_angle), math.cos(lean)]
    assert rotation[:, 2] == pytest.approx(expected, abs=1e-12)
    assert rotation[2, 1] == pytest.approx(0.0, abs=1e-12)
    assert rotation.T @ rotation == pytest.approx(np.eye(3), abs=1e-12)
