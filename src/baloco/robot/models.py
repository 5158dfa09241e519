"""Robot models: a URDF with a free-flyer root, its reference posture, and where each scenario contact sits.

Needs the ``robot`` extra (Pinocchio, example-robot-data).
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from ..model import BUILTIN_ROBOTS, ContactFrameSpec, RobotSpec, Scenario
from ..model.robot_spec import example_robot_data_dir, urdf_path

ROMEO_FOOT_CENTRE = (0.0553, 0.0073, 0.0)  # [m] centre of the foot's visual mesh box in l_sole (y mirrored for r_sole)

DEFAULT_CONTACT_FRAMES: dict[str, dict[str, ContactFrameSpec]] = {
    "romeo": {
        "left_foot": ContactFrameSpec("l_sole", ROMEO_FOOT_CENTRE),
        "right_foot": ContactFrameSpec("r_sole", (ROMEO_FOOT_CENTRE[0], -ROMEO_FOOT_CENTRE[1], 0.0)),
        "left_hand": ContactFrameSpec("l_gripper"),
        "right_hand": ContactFrameSpec("r_gripper"),
    },
    "talos": {
        "left_foot": ContactFrameSpec("left_sole_link"),
        "right_foot": ContactFrameSpec("right_sole_link"),
        "left_hand": ContactFrameSpec("gripper_left_base_link"),
        "right_hand": ContactFrameSpec("gripper_right_base_link"),
    },
}
FOOT_NAMES = ("left_foot", "right_foot")


class RobotError(ScenarioError):
    """A robot cannot be loaded or does not have what a scenario asks of it."""


MASS_TOLERANCE = 0.01  # largest relative difference of a plan's mass from its robot's (the URDF's total mass)


class MassMismatchError(RobotError):
    """A plan or scenario is for another mass than its robot's.

    Attributes:
        mass: The plan's (or scenario's) mass [kg].
        robot: The robot's name.
        robot_mass: The robot's total mass (its URDF's, by Pinocchio) [kg].
        tolerance: The relative difference accepted.
    """

    def __init__(self, source: str, key: str, mass: float, robot: str, robot_mass: float, what: str) -> None:
        self.mass = mass
        self.robot = robot
        self.robot_mass = robot_mass
        self.tolerance = MASS_TOLERANCE
        off = (mass - robot_mass) / robot_mass
        super().__init__(
            source,
            key,
            f"expected a {what} for {robot}'s mass {robot_mass:.6g} kg (its URDF's total mass, within "
            f"{MASS_TOLERANCE:.0%}), got {mass:.6g} kg ({off:+.1%}); --mass-from-plan (mass_from_plan=True) "
            f"accepts the {what}'s mass",
        )


def check_mass(mass: float, robot: RobotModel, source: str, key: str = "robot.mass", what: str = "plan") -> None:
    """Refuse ``mass`` [kg] (a plan's or scenario's, at ``key`` of ``source``) when it differs from ``robot``'s
    total mass by more than :data:`MASS_TOLERANCE` of it.

    Raises:
        MassMismatchError: with both masses.
    """
    if abs(mass - robot.mass) > MASS_TOLERANCE * robot.mass:
        raise MassMismatchError(source, key, mass, robot.name, robot.mass, what)


@dataclass(frozen=True)
class ContactFrame:
    """A contact's frame on the robot: the URDF frame, its Pinocchio id and the offset of the contact in it [m]."""

    name: str
    frame: str
    frame_id: int
    offset: NDArray[np.float64]

    def placement(self, data: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World position of the contact centre (or point) and the frame's rotation, after frame placements."""
        oMf = data.oMf[self.frame_id]
        return np.asarray(oMf.act(self.offset)), np.array(oMf.rotation)  # a copy: oMf.rotation views the data


@dataclass(frozen=True)
class RobotModel:
    """A robot ready for kinematics.

    Attributes:
        name: ``romeo``, ``talos`` or the URDF's stem.
        urdf: The URDF as the whole-body format records it (path under example-robot-data's ``robots/``
            for built-ins, else the path as given).
        urdf_path: The URDF file read.
        model: Pinocchio model with a free-flyer root.
        reference: Reference posture (``half_sitting`` when an SRDF has it), root placed with the soles on z = 0.
        contact_frames: Scenario contact name to its frame.
        base_frame: Frame attached to the root joint (trunk orientation task).
    """

    name: str
    urdf: str
    urdf_path: Path
    model: Any
    reference: NDArray[np.float64]
    contact_frames: Mapping[str, ContactFrame]
    base_frame: str

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @property
    def urdf_hash(self) -> str:
        """SHA-256 of the URDF file's bytes (cache key of derived data)."""
        return hashlib.sha256(self.urdf_path.read_bytes()).hexdigest()

    @property
    def lower(self) -> NDArray[np.float64]:
        """Lower position limits of the actuated joints [rad or m], ``(nq - 7,)``."""
        return np.asarray(self.model.lowerPositionLimit[7:], dtype=float)

    @property
    def upper(self) -> NDArray[np.float64]:
        """Upper position limits of the actuated joints, ``(nq - 7,)``."""
        return np.asarray(self.model.upperPositionLimit[7:], dtype=float)

    @property
    def velocity_limit(self) -> NDArray[np.float64]:
        """Velocity limits of the actuated joints [rad/s or m/s], ``(nv - 6,)``."""
        return np.asarray(self.model.velocityLimit[6:], dtype=float)

    def frame(self, contact: str) -> ContactFrame:
        """The frame of a scenario contact.

        Raises:
            RobotError: when the robot has no frame for it.
        """
        if contact not in self.contact_frames:
            known = ", ".join(sorted(self.contact_frames))
            raise RobotError(
                "robot", f"contact_frames.{contact}", f"a frame for contact {contact!r} (robot has: {known})"
            )
        return self.contact_frames[contact]

    def chain_velocity_indices(self, contact: str) -> NDArray[np.int_]:
        """Velocity indices of the actuated joints between the root and a contact's frame (its limb)."""
        joint = self.model.frames[self.frame(contact).frame_id].parentJoint
        support = [j for j in self.model.supports[joint] if j > 1]
        return np.array([self.model.joints[j].idx_v for j in support], dtype=int)


def _place_on_floor(model: Any, q: NDArray[np.float64], frames: Mapping[str, ContactFrame]) -> NDArray[np.float64]:
    """``q`` with the root raised so that the lowest foot contact (or frame, without feet) is at z = 0."""
    data = model.createData()
    q = q.copy()
    q[:3] = 0.0
    pin.framesForwardKinematics(model, data, q)
    feet = [f for n, f in frames.items() if n in FOOT_NAMES] or list(frames.values())
    if feet:
        q[2] = -min(float(f.placement(data)[0][2]) for f in feet)
    return q


def _reference_posture(model: Any, srdf: Path | None) -> NDArray[np.float64]:
    q = np.asarray(pin.neutral(model), dtype=float)
    if srdf is None:
        return q
    pin.loadReferenceConfigurations(model, str(srdf), False)
    if "half_sitting" in model.referenceConfigurations:
        return np.asarray(model.referenceConfigurations["half_sitting"], dtype=float).copy()
    return q


def load_robot(spec: RobotSpec | str, source: str = "robot") -> RobotModel:
    """Load the robot ``spec`` names (or a built-in robot by name).

    Raises:
        RobotError: for an unknown robot, a missing URDF, or a contact frame the URDF lacks.
    """
    if isinstance(spec, str):
        if spec not in BUILTIN_ROBOTS:
            known = ", ".join(sorted(BUILTIN_ROBOTS))
            raise RobotError(source, "robot.model", f"expected a built-in robot ({known}), got {spec!r}")
        spec = RobotSpec(model=spec)
    path = urdf_path(spec)
    if spec.model is not None:
        if path is None:
            raise RobotError(source, "robot.model", "expected example-robot-data to be installed")
        urdf = BUILTIN_ROBOTS[spec.model].urdf
        robots = example_robot_data_dir()
        srdf: Path | None = None if robots is None else robots / BUILTIN_ROBOTS[spec.model].srdf
        defaults = DEFAULT_CONTACT_FRAMES.get(spec.model, {})
    else:
        urdf = str(spec.urdf)
        srdf = None if spec.srdf is None else Path(spec.base_dir) / spec.srdf
        defaults = {}
    if path is None or not path.is_file():
        raise RobotError(source, "robot.urdf", f"expected an existing URDF file, got {spec.urdf!r}")
    if srdf is not None and not srdf.is_file():
        raise RobotError(source, "robot.srdf", f"expected an existing SRDF file, got {srdf}")
    try:
        model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        raise RobotError(source, "robot.urdf", f"expected a URDF Pinocchio can read: {exc}") from None
    frames: dict[str, ContactFrame] = {}
    for name, frame_spec in {**defaults, **spec.contact_frames}.items():
        if not model.existFrame(frame_spec.frame):
            raise RobotError(source, f"robot.contact_frames.{name}.frame", f"a frame of {path.name}")
        frames[name] = ContactFrame(
            name, frame_spec.frame, int(model.getFrameId(frame_spec.frame)), np.array(frame_spec.offset, dtype=float)
        )
    base = next(f.name for f in model.frames if f.parentJoint == 1 and f.type == pin.FrameType.BODY)
    reference = _place_on_floor(model, _reference_posture(model, srdf), frames)
    return RobotModel(spec.name, urdf, path, model, reference, frames, base)


def scenario_robot(scenario: Scenario, name: str | None = None) -> RobotModel:
    """The robot to execute ``scenario`` with: ``name`` (a built-in) when given, else the one the scenario names
    (and the scenario's, its contact frames included, when ``name`` is the built-in it names).

    Raises:
        RobotError: when neither names a robot, or it lacks a frame for one of the scenario's contacts.
    """
    if name is not None and (scenario.robot is None or scenario.robot.model != name):
        robot = load_robot(name, scenario.source)
    elif scenario.robot is not None:
        robot = load_robot(scenario.robot, scenario.source)
    else:
        raise RobotError(scenario.source, "robot.model", "a robot (robot.model or robot.urdf, or --robot NAME)")
    for contact in scenario.contacts:
        if contact.name not in robot.contact_frames:
            raise RobotError(
                scenario.source,
                f"robot.contact_frames.{contact.name}",
                f"a frame of {robot.name} for contact {contact.name!r}",
            )
    return robot


__all__ = [
    "MASS_TOLERANCE",
    "MassMismatchError",
    "RobotError",
    "RobotModel",
    "check_mass",
    "load_robot",
    "scenario_robot",
]
