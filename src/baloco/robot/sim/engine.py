"""The engine's model of a robot: an MJCF built at run time from the URDF, and the map between MuJoCo's state and
Pinocchio's.

The URDF's visual and collision meshes are dropped (romeo's are Collada, which MuJoCo cannot load; no mesh is
needed for the dynamics: the masses and inertias are the URDF's ``<inertial>``). Collision geometry is added only
where the plan touches: each contact of the scenario gets a box of its shape (a rectangle's length and width; a
point's sphere of radius :data:`POINT_SIZE` touching its point from inside, moved along its first phase's normal
away from the surface, as the frame is turned at the motion's first sample there) on its frame, ``density=0`` so
the URDF's masses stay exact, and the links stay separate bodies (``fusestatic="false"``) so that the contact
frames survive. The environment is the scenario's terrain (:mod:`.terrain`). Every joint gets the same
:data:`ARMATURE` and :data:`DAMPING` as the controller's Pinocchio model, and a motor limited to the URDF's effort
limit. Friction is nearly as hard as the normal contact (:data:`IMPRATIO`, MuJoCo's advice against the creep of
its soft friction: with its default of 1 a stance sole creeps about 1 cm in a walk's single support). MuJoCo's
``balanceinertia`` repairs a link inertia that violates the triangle inequality (Romeo's RShoulderYawLink): there
the engine's rotational inertia differs slightly from the URDF's (not its mass or centre of mass); so does a
placeholder link's inertia that is not positive definite (Go1's ``base``, 1e-6 kg), made isotropic.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ...model import Scenario
from ..models import RobotError, RobotModel
from .terrain import add_terrain

TIMESTEP = 0.001  # [s] physics step
ARMATURE = 0.05  # [kg m^2] rotor inertia added to every joint, in the engine and in the controller's model
DAMPING = 0.1  # [N m s/rad] viscous friction of every joint, in the engine and in the controller's model
SOLE_THICKNESS = 0.01  # [m] of a rectangle contact's box, above its contact surface
POINT_SIZE = 0.01  # [m] radius of a point contact's sphere
IMPRATIO = 10.0  # MuJoCo's frictional-to-normal impedance ratio: friction nearly as hard as the normal (default 1)
CONTACT_TIMECONST = 0.005  # [s] of MuJoCo's soft contacts (solref, critically damped; MuJoCo's default 0.02)


@dataclass(frozen=True)
class Perturbation:
    """What the simulated robot has that the controller does not know, or a chosen physical parameter.

    Attributes:
        mass_error: Relative change of the robot's total mass in the engine (0.05: 5 % heavier), spread over the
            links with random weights (``seed``), so that the centre of mass moves too; inertias scale with masses.
        friction: Friction coefficient of every contact (``None``: each contact's from the scenario), known to the
            controller.
        sole_scale: Factor on the size of every rectangle contact's box, known to the controller.
        seed: Seed of the mass error's weights.
    """

    mass_error: float = 0.0
    friction: float | None = None
    sole_scale: float = 1.0
    seed: int = 0

    def mass_factors(self, masses: NDArray[np.float64]) -> NDArray[np.float64]:
        """Each link's mass factor: ``1 + mass_error * w_i`` with random ``w_i >= 0`` whose mass-weighted mean is 1."""
        weights = np.random.default_rng(self.seed).uniform(0.0, 2.0, len(masses))
        total = float(masses @ weights)
        weights = weights * float(masses.sum()) / total if total > 0 else np.ones(len(masses))
        return np.asarray(1.0 + self.mass_error * weights)


@dataclass(frozen=True)
class ContactGeom:
    """A contact's collision box in the engine: its geom id, the frame it is on and its contact points.

    Attributes:
        name: The scenario contact.
        geom: MuJoCo geom id of its box.
        corners: Contact points in the contact frame, at the contact surface, ``(n, 3)`` (a rectangle's 4
            corners, scaled; a point's origin).
    """

    name: str
    geom: int
    corners: NDArray[np.float64]


@dataclass
class Engine:
    """A robot in MuJoCo and the controller's Pinocchio model of it.

    Attributes:
        robot: The robot (its Pinocchio model with the engine's armature).
        model: The MuJoCo model.
        data: The MuJoCo data.
        qpos_index: For each Pinocchio joint coordinate ``q[7:]``, its MuJoCo ``qpos`` address.
        dof_index: For each Pinocchio velocity ``v[6:]``, its MuJoCo ``qvel`` address.
        actuator_of_dof: For each actuated Pinocchio velocity, its MuJoCo actuator.
        contacts: The contacts' boxes.
        terrain_geoms: Geom ids of the environment.
        trunk_body: MuJoCo id of the root body (pushes act there).
    """

    robot: RobotModel
    model: Any
    data: Any
    qpos_index: NDArray[np.int_]
    dof_index: NDArray[np.int_]
    actuator_of_dof: NDArray[np.int_]
    contacts: Mapping[str, ContactGeom]
    terrain_geoms: frozenset[int]
    trunk_body: int
    effort_limit: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))

    def set_state(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> None:
        """Put the engine in Pinocchio's state ``(q, v)`` (free-flyer root, ``v``'s linear part in the base frame)."""
        d = self.data
        d.qpos[:3] = q[:3]
        d.qpos[3:7] = [q[6], q[3], q[4], q[5]]
        d.qpos[self.qpos_index] = q[7:]
        rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix()
        d.qvel[:3] = rotation @ v[:3]
        d.qvel[3:6] = v[3:6]
        d.qvel[self.dof_index] = v[6:]
        mujoco.mj_forward(self.model, d)

    def state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The engine's state in Pinocchio's conventions ``(q, v)``."""
        d = self.data
        w, x, y, z = d.qpos[3:7]
        norm = float(np.sqrt(w * w + x * x + y * y + z * z))
        q = np.concatenate([d.qpos[:3], np.array([x, y, z, w]) / norm, d.qpos[self.qpos_index]])
        rotation = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
        v = np.concatenate([rotation.T @ d.qvel[:3], d.qvel[3:6], d.qvel[self.dof_index]])
        return q, v

    def apply(self, tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """Set the motors' torques (Pinocchio's joint order), clipped to the effort limits; returns what is applied."""
        applied = np.clip(tau, -self.effort_limit, self.effort_limit)
        self.data.ctrl[self.actuator_of_dof] = applied
        return np.asarray(applied)

    def touching(self, contact: str) -> bool:
        """Whether the contact's box touches the environment."""
        geom = self.contacts[contact].geom
        d = self.data
        for i in range(d.ncon):
            c = d.contact[i]
            other = c.geom2 if c.geom1 == geom else c.geom1 if c.geom2 == geom else -1
            if other in self.terrain_geoms:
                return True
        return False

    def surface_normal(self, contact: str) -> NDArray[np.float64] | None:
        """The mean normal (unit, from the environment toward the robot) of the contact's box's touches, ``None``
        when it touches nothing."""
        geom = self.contacts[contact].geom
        d = self.data
        total = np.zeros(3)
        for i in range(d.ncon):
            c = d.contact[i]
            if c.geom1 == geom and c.geom2 in self.terrain_geoms:
                total -= c.frame[:3]  # MuJoCo's normal points from geom1 (the box) to geom2
            elif c.geom2 == geom and c.geom1 in self.terrain_geoms:
                total += c.frame[:3]
        norm = float(np.linalg.norm(total))
        return None if norm < 1e-9 else np.asarray(total / norm)

    def contact_wrench(self, contact: str, centre: NDArray[np.float64]) -> NDArray[np.float64]:
        """The environment's wrench on the contact's box, world frame, about ``centre``: ``[f, torque]``."""
        geom = self.contacts[contact].geom
        d = self.data
        out = np.zeros(6)
        local = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            if c.geom1 == geom and c.geom2 in self.terrain_geoms:
                sign = -1.0  # MuJoCo's force is geom1's on geom2: the box is geom1, so it receives minus that
            elif c.geom2 == geom and c.geom1 in self.terrain_geoms:
                sign = 1.0
            else:
                continue
            mujoco.mj_contactForce(self.model, d, i, local)
            frame = np.asarray(c.frame).reshape(3, 3)
            force = sign * (frame.T @ local[:3])
            out[:3] += force
            r = np.asarray(c.pos) - centre
            out[3:] += [
                r[1] * force[2] - r[2] * force[1],
                r[2] * force[0] - r[0] * force[2],
                r[0] * force[1] - r[1] * force[0],
            ]
        return out


def _repair_inertia(inertia: ET.Element) -> None:
    """An inertia that is not positive definite (a placeholder link's) made isotropic with its diagonal's mean,
    which MuJoCo accepts (others are kept: MuJoCo's ``balanceinertia`` repairs the triangle inequality)."""
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    try:
        xx, xy, xz, yy, yz, zz = (float(inertia.get(n, "0")) for n in names)
    except ValueError:
        return
    matrix = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    if np.linalg.eigvalsh(matrix)[0] > 0:
        return
    mean = max((xx + yy + zz) / 3, 1e-9)
    for n in names:
        inertia.set(n, repr(mean) if n in ("ixx", "iyy", "izz") else "0")


def _urdf_without_meshes(robot: RobotModel) -> str:
    """The URDF's text without visual or collision elements, with MuJoCo's compiler options."""
    root = ET.parse(robot.urdf_path).getroot()
    for inertia in root.iter("inertia"):
        _repair_inertia(inertia)
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", {"fusestatic": "false", "discardvisual": "false", "balanceinertia": "true"})
    return ET.tostring(root, encoding="unicode")


def controller_robot(robot: RobotModel) -> RobotModel:
    """``robot`` with the engine's armature in its Pinocchio model (a copy)."""
    model = robot.model.copy()
    model.armature[6:] = ARMATURE
    return RobotModel(
        robot.name, robot.urdf, robot.urdf_path, model, robot.reference, robot.contact_frames, robot.base_frame
    )


def _contact_corners(scenario: Scenario, name: str, scale: float) -> NDArray[np.float64]:
    contact = next(c for c in scenario.contacts if c.name == name)
    if contact.shape.kind != "rectangle":
        return np.zeros((1, 3))
    assert contact.shape.size is not None
    length, width = contact.shape.size
    half = np.array([length, width]) * scale / 2.0
    return np.array([[sx * half[0], sy * half[1], 0.0] for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1))])


def _sphere_centre(robot: RobotModel, scenario: Scenario, name: str, motion: NDArray[np.float64] | None) -> Any:
    """Where a point contact's sphere is centred in its frame: the point moved inwards, along the normal of the
    contact's first phase (which points from the surface to the robot) as the frame is turned at the first sample
    of that phase (the reference posture without a motion), so that the sphere touches the surface at the point."""
    contact = next(c for c in scenario.contacts if c.name == name)
    frame = robot.frame(name)
    phase = contact.phases[0]
    q = robot.reference
    if motion is not None:
        index = int(np.clip(np.searchsorted(scenario.times, phase.start - 1e-9), 0, len(motion) - 1))
        q = motion[index]
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    rotation = np.asarray(data.oMf[frame.frame_id].rotation)
    normal = contact.normal if phase.normal is None else phase.normal
    return frame.offset + POINT_SIZE * (rotation.T @ normal)


def build_engine(
    robot: RobotModel,
    scenario: Scenario,
    perturbation: Perturbation | None = None,
    motion: NDArray[np.float64] | None = None,
) -> Engine:
    """The robot and the scenario's terrain in MuJoCo, and the controller's model of the robot (``motion``: the
    whole-body motion to be tracked, one configuration per sample, which orients the point contacts' spheres).

    Raises:
        RobotError: for a URDF MuJoCo cannot compile or whose joints are not all one-degree-of-freedom.
    """
    perturbation = perturbation or Perturbation()
    robot = controller_robot(robot)
    pmodel = robot.model
    if pmodel.nq - 7 != pmodel.nv - 6:
        raise RobotError("robot", "robot.urdf", "a URDF whose joints are all revolute or prismatic (no continuous)")
    try:
        spec = mujoco.MjSpec.from_string(_urdf_without_meshes(robot))
    except ValueError as exc:
        raise RobotError("robot", "robot.urdf", f"a URDF MuJoCo can read: {exc}") from None
    spec.option.timestep = TIMESTEP
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.option.impratio = IMPRATIO
    root = spec.worldbody.first_body()
    root.add_freejoint()
    for joint in spec.joints:
        if joint.type != mujoco.mjtJoint.mjJNT_FREE:
            joint.armature = ARMATURE
            joint.damping = [DAMPING, 0.0, 0.0]
    joint_names = [pmodel.names[j] for j in range(2, pmodel.njoints)]
    efforts = np.asarray(pmodel.effortLimit[6:], dtype=float)
    for name, effort in zip(joint_names, efforts, strict=True):
        motor = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        motor.ctrllimited = True
        motor.ctrlrange = [-effort, effort]
    frictions = {c.name: c.friction for c in scenario.contacts}
    boxes: dict[str, tuple[Any, NDArray[np.float64]]] = {}
    for contact in scenario.contacts:
        frame = robot.frame(contact.name)
        body = spec.body(pmodel.frames[frame.frame_id].name)
        if body is None:
            raise RobotError("robot", f"robot.contact_frames.{contact.name}", "a link of the URDF (not a joint frame)")
        corners = _contact_corners(scenario, contact.name, perturbation.sole_scale)
        friction = perturbation.friction if perturbation.friction is not None else frictions[contact.name]
        mu = 1.0 if friction is None else float(friction)
        if contact.shape.kind == "rectangle":
            kind = mujoco.mjtGeom.mjGEOM_BOX
            size = [float(np.max(corners[:, 0])), float(np.max(corners[:, 1])), SOLE_THICKNESS / 2]
            centre = frame.offset + np.array([0.0, 0.0, SOLE_THICKNESS / 2])
        else:
            kind, size = mujoco.mjtGeom.mjGEOM_SPHERE, [POINT_SIZE, 0.0, 0.0]
            centre = _sphere_centre(robot, scenario, contact.name, motion)
        geom = body.add_geom(name=f"contact_{contact.name}", type=kind, size=size, pos=list(centre))
        geom.density = 0.0
        geom.friction = [mu, 0.005, 0.0001]
        geom.condim = 3
        boxes[contact.name] = (geom, corners + frame.offset)
    terrain = add_terrain(spec, scenario, perturbation.friction)
    try:
        model = spec.compile()
    except ValueError as exc:
        raise RobotError("robot", "robot.urdf", f"a model MuJoCo can compile: {exc}") from None
    model.geom_solref[:] = (CONTACT_TIMECONST, 1.0)
    if perturbation.mass_error:
        factors = perturbation.mass_factors(np.asarray(model.body_mass, dtype=float))
        model.body_mass[:] *= factors
        model.body_inertia[:] *= factors[:, None]
    data = mujoco.MjData(model)
    qpos_index = np.array([model.jnt_qposadr[model.joint(n).id] for n in joint_names], dtype=int)
    dof_index = np.array([model.jnt_dofadr[model.joint(n).id] for n in joint_names], dtype=int)
    actuators = np.array([model.actuator(n).id for n in joint_names], dtype=int)
    contacts = {
        name: ContactGeom(name, model.geom(f"contact_{name}").id, corners) for name, (_, corners) in boxes.items()
    }
    terrain_ids = frozenset(model.geom(g).id for g in terrain)
    return Engine(
        robot, model, data, qpos_index, dof_index, actuators, contacts, terrain_ids, model.body(root.name).id, efforts
    )
