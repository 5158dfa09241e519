"""Oracles of the MuJoCo simulation (``baloco.robot.sim``): the engine's model against Pinocchio's, a standing
robot, and the simulation file checked independently of the code that wrote it."""

from __future__ import annotations

import dataclasses
import functools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pin = pytest.importorskip("pinocchio")
pytest.importorskip("daqp")

from baloco.methods import solve  # noqa: E402
from baloco.robot.models import load_robot  # noqa: E402
from baloco.robot.sim.engine import build_engine  # noqa: E402
from baloco.robot.sim.result import FORMAT  # noqa: E402
from baloco.robot.sim.run import SimOptions, simulate  # noqa: E402
from builders import builtin, romeo_standing  # noqa: E402

CONTRACT_KEYS = {
    "format", "robot", "urdf", "engine", "controller", "perturbations", "t", "q", "v", "tau", "contact_wrenches",
    "com", "plan_com", "fell", "fall_time", "reasons", "metrics", "survived",
}  # fmt: skip
METRICS = {"com_error_max", "com_error_rms", "slip_max", "touchdown_error_max", "torque_ratio_max", "qp_failures"}


@pytest.fixture(scope="module")
def romeo() -> Any:
    return load_robot("romeo")


@pytest.mark.parametrize("name", ["romeo", "talos"])
def test_the_engine_has_pinocchios_com_and_gravity_torques(name: str) -> None:
    """On random configurations, MuJoCo's centre of mass and gravity torques (its bias forces at rest) are
    Pinocchio's on the same URDF (an independent implementation of the same rigid-body model)."""
    robot = load_robot(name)
    scenario = romeo_standing(robot, 0.2)
    engine = build_engine(robot, scenario)
    model = engine.robot.model
    data = model.createData()
    rng = np.random.default_rng(3)
    for _ in range(5):
        lower = np.maximum(model.lowerPositionLimit, -2.0)
        upper = np.minimum(model.upperPositionLimit, 2.0)
        q = np.asarray(pin.randomConfiguration(model, lower, upper))
        q[:3] = rng.uniform(-1, 1, 3)
        engine.set_state(q, np.zeros(model.nv))
        com = pin.centerOfMass(model, data, q)
        assert np.allclose(engine.data.subtree_com[engine.trunk_body], com, atol=1e-9)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix()
        bias = engine.data.qfrc_bias
        mine = np.concatenate([rotation.T @ bias[:3], bias[3:6], bias[engine.dof_index]])
        assert np.allclose(mine, gravity, atol=1e-8 * max(1.0, float(np.abs(gravity).max())))
        back, _ = engine.state()
        assert np.allclose(back, q * np.sign(q[6] * back[6] or 1.0), atol=1e-12)


def check_file(path: Path, robot: Any) -> dict[str, Any]:
    """The simulation file's fields per the contract, its CoM recomputed from q with Pinocchio and every torque
    within the URDF's effort limits."""
    data = json.loads(path.read_text())
    assert set(data) >= CONTRACT_KEYS
    assert data["format"] == FORMAT
    assert set(data["metrics"]) >= METRICS
    model = robot.model
    pdata = model.createData()
    q, tau = np.array(data["q"]), np.array(data["tau"])
    assert q.shape == (len(data["t"]), model.nq)
    assert np.array(data["v"]).shape == (len(data["t"]), model.nv)
    assert tau.shape == (len(data["t"]), model.nv - 6)
    for name, rows in data["contact_wrenches"].items():
        assert np.array(rows).shape == (len(data["t"]), 6), name
    for qk, com in zip(q, np.array(data["com"]), strict=True):
        assert np.allclose(pin.centerOfMass(model, pdata, qk), com, atol=1e-9)
    assert np.all(np.abs(tau) <= np.asarray(model.effortLimit[6:]) * (1 + 1e-12))
    assert data["survived"] == (not data["fell"] and not data["reasons"])
    assert (data["fall_time"] is None) == (not data["fell"])
    return data


@pytest.mark.slow
def test_a_standing_robot_survives_and_its_file_checks_out(romeo: Any, tmp_path: Path) -> None:
    """Romeo standing still on both feet, its CoM planned constant, survives the plan and a standing period with
    its CoM within a few millimetres of the plan, and the file passes the independent check."""
    scenario = romeo_standing(romeo, 0.5)
    trajectory = solve(scenario, "aqp")
    motion = np.tile(romeo.reference, (len(trajectory.t), 1))
    sim = simulate(scenario, trajectory, romeo, motion, SimOptions(stand=0.5))
    sim.save(tmp_path / "simulation.json")
    data = check_file(tmp_path / "simulation.json", romeo)
    assert data["survived"], data["reasons"]
    assert data["metrics"]["com_error_max"] < 0.005
    weight = sum(np.array(w)[-1, 2] for w in data["contact_wrenches"].values())
    assert weight == pytest.approx(romeo.mass * 9.81, rel=0.05)


def test_the_terrain_becomes_static_geometry_where_the_scenario_puts_it(romeo: Any) -> None:
    """A scenario's box and cylinder are in the engine where and as large as the scenario says (no floor then),
    and a flat scenario gets the floor plane z = 0."""
    from baloco.model.terrain import Box, Cylinder

    scenario = romeo_standing(romeo, 0.2)
    flat = build_engine(romeo, scenario).model
    assert int(flat.geom("floor").type[0]) == int(mujoco.mjtGeom.mjGEOM_PLANE)
    solids = (Box((0.0, 0.0, -0.1), (2.0, 1.6, 0.2), yaw=0.3), Cylinder((1.0, -0.5, 0.8), (1.0, 0.5, 0.8), 0.02))
    model = build_engine(romeo, dataclasses.replace(scenario, terrain=solids)).model
    box, bar = model.geom("terrain_0"), model.geom("terrain_1")
    assert np.allclose(box.pos, (0.0, 0.0, -0.1)) and np.allclose(box.size, (1.0, 0.8, 0.1))
    assert np.allclose(box.quat, (np.cos(0.15), 0.0, 0.0, np.sin(0.15)))
    assert np.allclose(bar.pos, (1.0, 0.0, 0.8)) and np.allclose(bar.size[:2], (0.02, 0.5))
    assert all(model.geom(i).name != "floor" for i in range(model.ngeom))


def test_a_sole_on_the_floor_touches_a_surface_whose_normal_points_up_to_the_robot(romeo: Any) -> None:
    """Romeo's soles pressed 1 mm into the floor z = 0 touch a surface of normal +z (from the floor toward the
    robot), and raised 1 cm touch nothing."""
    scenario = romeo_standing(romeo, 0.2)
    engine = build_engine(romeo, scenario)
    model = engine.robot.model
    data = model.createData()
    q = romeo.reference.copy()
    pin.framesForwardKinematics(model, data, q)
    lowest = min(engine.robot.frame(name).placement(data)[0][2] for name in ("left_foot", "right_foot"))
    for height, touching in ((-0.001, True), (0.01, False)):
        q[2] = romeo.reference[2] - lowest + height
        engine.set_state(q, np.zeros(model.nv))
        for name in ("left_foot", "right_foot"):
            normal = engine.surface_normal(name)
            assert (normal is not None) == touching, (name, height)
            if normal is not None:
                assert np.allclose(normal, (0.0, 0.0, 1.0), atol=1e-9)


@pytest.mark.slow
def test_with_mpc_every_plan_period_is_replanned_and_a_push_is_survived(romeo: Any) -> None:
    """With ``mpc``, the CoM is replanned once per plan period of the plan and of the standing period after it (from
    the measured state, every window balanced: no fallback), and standing Romeo survives a 5 N s side push at
    mid-plan."""
    from baloco.robot.sim.result import Push
    from baloco.robot.sim.run import robot_mpc

    scenario = romeo_standing(romeo, 0.6)
    trajectory = solve(scenario, "aqp")
    motion = np.tile(romeo.reference, (len(trajectory.t), 1))
    options = SimOptions(stand=0.5, mpc=robot_mpc("aqp"), pushes=(Push(0.3, (0, 5, 0)),))
    sim = simulate(scenario, trajectory, romeo, motion, options)
    mpc = sim.controller["mpc"]
    assert mpc["replans"] == round((float(trajectory.t[-1]) + options.stand) / trajectory.dt)
    assert mpc["unbalanced"] == 0 and mpc["fallbacks"] == []
    assert sim.survived, sim.failures()


def ankle_torques(robot: Any, plan: Any, contact: str, position: Any) -> Any:
    """The largest ratio |e . tau| / L over the rows of ``plan`` of the torques the plan's forces on ``contact``
    (placed at ``position``, flat, unturned) ask of its ankle pitch and roll joints, each joint's point and axis
    taken from Pinocchio at the reference posture moved onto the foot (computed here, not by baloco.robot.torques)."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, robot.reference)
    pin.framesForwardKinematics(model, data, robot.reference)
    centre = robot.frame(contact).placement(data)[0]
    side = "R" if contact.startswith("right") else "L"
    ratios = []
    for name in (f"{side}AnklePitch", f"{side}AnkleRoll"):
        j = model.getJointId(name)
        point = np.asarray(position) + (data.oMi[j].translation - centre)
        axis = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)[3:, model.joints[j].idx_v]
        for points, names, forces in zip(plan.contact_points, plan.contact_names, plan.point_forces(), strict=True):
            mine = np.array([n == contact for n in names], dtype=bool)
            moment = np.cross(points[mine] - point, forces[mine]).sum(axis=0)
            ratios.append(abs(float(axis @ moment)) / float(model.effortLimit[model.joints[j].idx_v]))
    return max(ratios)


@pytest.mark.slow
def test_mpc_windows_keep_the_ankles_within_their_torque_limits(romeo: Any) -> None:
    """A ``--mpc`` window of walk-romeo in its first single support (from the plan's state at t = 1.0 s, aqp) keeps
    the stance ankle's pitch and roll torques within the URDF's effort limits, by an independent computation of the
    torques from the window plan's forces; the same window planned for the point mass alone (``baloco mpc``'s) asks
    the ankle for more than its limit."""
    from baloco.control.controller import Controller
    from baloco.control.plant import State
    from baloco.robot.limits import planner_limits
    from baloco.robot.sim.run import robot_mpc

    scenario = builtin("walk-romeo")
    plan = solve(scenario, "aqp", limits=planner_limits(scenario, romeo))
    k = 10
    state = State(1.0, plan.com[k], plan.com_velocity[k], plan.com_acceleration[k])
    stance = scenario.contact("right_foot").phases[0].position
    ratios = []
    for limits in (functools.partial(planner_limits, robot=romeo), None):
        window = Controller(scenario, robot_mpc("aqp"), limits).plan(state)
        assert window.trajectory is not None and window.balanced
        ratios.append(ankle_torques(romeo, window.trajectory, "right_foot", stance))
    assert ratios[0] <= 1.0 + 1e-3 < ratios[1], ratios


@pytest.mark.slow
def test_a_fitted_talos_walk_survives_with_its_torque_limits_and_its_file_checks_out(tmp_path: Path) -> None:
    """walk-talos planned by fppsca and executed by the IK (executable, docs/robot.md) survives on Talos with the
    URDF's torque limits in the QP, within every tolerance of the contract (CoM error, slip, touchdowns, no QP
    failure, the standing second), and its file passes the independent check (the CoM of every q with
    Pinocchio, every torque within its effort limit)."""
    import baloco
    from baloco.robot.execute import execute

    talos = load_robot("talos")
    scenario = builtin("walk-talos")
    trajectory = baloco.solve(scenario, "fppsca")  # within Talos's limits, as baloco solve plans it
    motion = execute(scenario, trajectory, talos).q
    sim = simulate(scenario, trajectory, talos, motion)
    sim.save(tmp_path / "simulation.json")
    data = check_file(tmp_path / "simulation.json", talos)
    assert data["survived"], data["reasons"]
    assert data["t"][-1] >= float(trajectory.t[-1]) + 1.0 - 0.01
    assert data["metrics"]["qp_failures"] == 0


def test_a_point_contacts_sphere_touches_the_surface_at_its_point() -> None:
    """A point contact's sphere (walk-hand-talos's hand on the wall) is centred one radius from the contact point
    along the phase's normal, on the robot's side, so that it touches the surface at the point: the sphere's
    farthest point against the normal is the point."""
    from baloco.robot.sim.engine import POINT_SIZE

    talos = load_robot("talos")
    scenario = builtin("walk-hand-talos")
    engine = build_engine(talos, scenario)
    engine.set_state(talos.reference, np.zeros(talos.model.nv))
    data = talos.model.createData()
    pin.framesForwardKinematics(talos.model, data, talos.reference)
    point = talos.frame("right_hand").placement(data)[0]
    hand = next(c for c in scenario.contacts if c.name == "right_hand")
    normal = np.asarray(hand.normal if hand.phases[0].normal is None else hand.phases[0].normal, dtype=float)
    centre = engine.data.geom_xpos[engine.contacts["right_hand"].geom]
    assert np.allclose(centre - POINT_SIZE * normal, point, atol=1e-9)


@pytest.mark.parametrize("discretization", ["finite-difference", "jerk"])
def test_the_com_reference_of_a_constant_acceleration_plan_is_that_motion(discretization: str) -> None:
    """A CoM moving with a constant acceleration, written as either discretization's rows (finite-difference: the
    file's backward-difference velocities and second differences; jerk: the exact states), gives a CoM reference
    that is that motion (position, velocity, acceleration) between the samples, on every interval whose both ends
    have the motion's acceleration row (the finite-difference plan's first row pairs the initial velocity with the
    first position step, its last sample has no row)."""
    from baloco.robot.sim.reference import com_samples
    from baloco.trajectory import Discretization, Trajectory
    from builders import one_phase_scenario

    scenario = one_phase_scenario(0.0, None, dt=0.1, duration=1.0)
    t = scenario.times
    v0, a = np.array([0.2, -0.1, 0.0]), np.array([0.3, -0.2, 0.1])
    com = np.array([0.0, 0.0, 1.0]) + np.outer(t, v0) + np.outer(t**2 / 2, a)
    kind = Discretization(discretization)
    if kind is Discretization.FINITE_DIFFERENCE:
        velocity = np.vstack([v0, np.diff(com, axis=0) / scenario.dt])
        acceleration = np.diff(velocity, axis=0) / scenario.dt
        intervals = range(1, len(t) - 2)
    else:
        velocity = v0 + np.outer(t, a)
        acceleration = np.tile(a, (len(t), 1))
        intervals = range(len(t) - 1)
    alpha = [np.zeros(1) for _ in acceleration]
    plan = Trajectory.planned(scenario, "test", kind, com, velocity, acceleration, alpha)
    spline = com_samples(plan, 0.0)
    for i in intervals:
        for s in (0.25, 0.5, 0.75):
            time = float(t[i] + s * scenario.dt)
            p, v, acc = spline.at(time)
            assert np.allclose(p, com[0] + v0 * time + a * time**2 / 2, atol=1e-12)
            assert np.allclose(v, v0 + a * time, atol=1e-10)
            assert np.allclose(acc, a, atol=1e-8)


def test_the_controller_s_forces_keep_a_margin_inside_each_contact_s_friction(romeo: Any) -> None:
    """Romeo standing on both feet, asked (the contact-force task) for opposed horizontal forces of 0.6 times
    their normal ones on a floor of friction 0.5, gets no more than ``friction_factor`` x 0.5 at any corner (the
    edge of its friction pyramid), and does use that much (the requested forces pull to the edge)."""
    from baloco.robot.sim.controller import ContactState, Gains, Targets, WholeBodyController

    scenario = romeo_standing(romeo, 0.5)
    engine = build_engine(romeo, scenario)
    robot = engine.robot
    controller = WholeBodyController(robot)
    data = robot.model.createData()
    q, v = robot.reference, np.zeros(robot.model.nv)
    pin.framesForwardKinematics(robot.model, data, q)
    com = np.asarray(pin.centerOfMass(robot.model, data, q))
    up, half = np.array([0.0, 0.0, 1.0]), robot.mass * 9.81 / 2
    contacts, forces = [], {}
    for name, sign in (("left_foot", 1.0), ("right_foot", -1.0)):
        frame = robot.frame(name)
        contacts.append(
            ContactState(name, frame.frame_id, engine.contacts[name].corners, True, True, up, 0.5,
                         anchor=frame.placement(data))
        )  # fmt: skip
        forces[name] = np.array([0.6 * sign * half, 0.0, half])
    zero = np.zeros(3)
    targets = Targets((com, zero, zero), (q, v, np.zeros(robot.model.nv)), {}, forces)
    command = controller.step(q, v, targets, contacts)
    assert command.solved
    ratios = [np.linalg.norm(f[:2]) / f[2] for name in forces for f in command.forces[name] if f[2] > 1.0]
    limit = Gains().friction_factor * 0.5
    assert max(ratios) <= limit + 1e-6
    assert max(ratios) > 0.9 * limit


@pytest.mark.slow
def test_a_heavier_robot_than_its_model_stands_at_the_planned_height(romeo: Any) -> None:
    """Romeo 5 % heavier than the controller's model, standing: the CoM's height error ends within 1 mm of the
    plan (the integral of the height error supplies the missing weight: a constant disturbance leaves no
    steady-state error), where the CoM task's PD alone (``height_ki = 0``) leaves it about 4 mm low."""
    from baloco.robot.sim.engine import Perturbation

    scenario = romeo_standing(romeo, 0.5)
    trajectory = solve(scenario, "aqp")
    motion = np.tile(romeo.reference, (len(trajectory.t), 1))
    sim = simulate(scenario, trajectory, romeo, motion, SimOptions(stand=1.5, perturbation=Perturbation(0.05)))
    assert sim.survived, sim.reasons
    last = sim.t > sim.t[-1] - 0.2
    assert np.max(np.abs(sim.com[last, 2] - sim.plan_com[last, 2])) < 0.001
