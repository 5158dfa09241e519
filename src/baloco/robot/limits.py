"""Kinematic limits: where the CoM can be relative to a contact, as linear inequalities derived from the URDF.

For each contact of a robot, joint configurations are sampled within their limits (the contact's limb uniformly
over its whole range, the other joints near the reference posture); the samples whose trunk is within the stated
tilt of the contact's normal give CoM positions in the contact frame, and the polytope ``A y <= b`` is the
smallest one with fixed facet normals (a sphere of directions) holding them all (the approach of C-CROC and
sl1m). For surface contacts (feet) a height band is added: the lowest and highest CoM of the samples whose CoM is
within :data:`OVER_RADIUS` of the normal through the contact centre, i.e. standing over it; it applies in single
support, where balance keeps the CoM over the stance foot. Sampling finds only
reachable points, and the fixed facet directions enlarge their hull a little: the region approximates the convex
hull of what one limb reaches, so it is a necessary condition of execution, not a sufficient one (the whole body,
both legs at once and the velocity limits are judged by ``baloco execute``).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..balance.limits import LIMIT_TOLERANCE
from ..files import write_file
from ..model import ComConstraint, ComLimits, Scenario
from .ik import rotation_z
from .models import RobotModel
from .motion import heading, phase_rotation
from .torques import torque_limits

SAMPLER_VERSION = 3  # bump when the sampling rule changes: it is part of the cache key
NUM_DIRECTIONS = 48  # facet normals of the polytope (plus the six axis directions)
OVER_RADIUS = 0.10  # [m] a CoM this close to the normal through the contact centre is "over" the contact


@dataclass(frozen=True)
class LimitOptions:
    """How a region is sampled.

    Attributes:
        max_tilt: Largest angle between the trunk's z axis and the contact normal [rad].
        samples: Accepted configurations per contact.
        posture_spread: Half-width of the uniform spread of the other joints about the reference, as a
            fraction of their range.
        seed: Random seed (the regions are deterministic per robot and options).
    """

    max_tilt: float = math.radians(15.0)
    samples: int = 4000
    posture_spread: float = 0.1
    seed: int = 0


@dataclass(frozen=True)
class Region:
    """CoM positions reachable with one contact: ``A y <= b`` for ``y`` the CoM in the contact's frame [m].

    The contact frame is the scenario's: for rectangles (u, v, n) of the phase, for point contacts the world axes
    turned by the trunk heading.
    """

    contact: str
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    samples: int
    height_band: tuple[float, float] | None = None

    def rows(self, band: bool) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The polytope and, with ``band`` (for surface contacts), the height band ``low <= y_z <= high``,
        as ``(A, b)``."""
        if not band or self.height_band is None:
            return self.A, self.b
        low, high = self.height_band
        normal = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
        return np.vstack([self.A, normal]), np.concatenate([self.b, [-low, high]])

    def contains(self, y: NDArray[np.float64], band: bool = False, tolerance: float = LIMIT_TOLERANCE) -> bool:
        """Whether ``y`` (contact frame) is in the region (and, with ``band``, in its height band)."""
        A, b = self.rows(band)
        return bool(np.all(A @ y <= b + tolerance))


def directions() -> NDArray[np.float64]:
    """Facet normals: the six axis directions and a Fibonacci sphere of :data:`NUM_DIRECTIONS` unit vectors."""
    k = np.arange(NUM_DIRECTIONS) + 0.5
    z = 1.0 - 2.0 * k / NUM_DIRECTIONS
    angle = math.pi * (1.0 + math.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z * z)
    sphere = np.column_stack([r * np.cos(angle), r * np.sin(angle), z])
    return np.vstack([np.eye(3), -np.eye(3), sphere])


def sample_com(robot: RobotModel, contact: str, surface: bool, options: LimitOptions) -> NDArray[np.float64]:
    """CoM positions relative to the contact over accepted random configurations, ``(samples, 3)``: in the
    contact frame when ``surface`` (rectangles), else in the trunk's heading frame (point contacts)."""
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(options.seed)
    frame = robot.frame(contact)
    limb = robot.chain_velocity_indices(contact) + 1  # actuated joints are 1-dof: q index = v index + 1
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    spread = np.zeros(model.nq)
    spread[7:] = options.posture_spread * (upper[7:] - lower[7:])
    found: list[NDArray[np.float64]] = []
    attempts = 0
    while len(found) < options.samples and attempts < 400 * options.samples:
        attempts += 1
        q = robot.reference.copy()
        q[:7] = [0, 0, 0, 0, 0, 0, 1]
        others = slice(7, None)
        q[others] = np.clip(q[others] + rng.uniform(-1, 1, model.nq - 7) * spread[others], lower[others], upper[others])
        q[limb] = rng.uniform(lower[limb], upper[limb])
        com = pin.centerOfMass(model, data, q)
        pin.updateFramePlacement(model, data, frame.frame_id)
        centre, rotation = frame.placement(data)
        if not surface:
            tilt_axis = rng.normal(size=2)
            tilt = options.max_tilt * math.sqrt(rng.uniform())
            axis = np.array([*tilt_axis / np.linalg.norm(tilt_axis), 0.0])
            root = pin.exp3(tilt * axis)
            found.append(root @ (com - centre))
            continue
        if math.acos(min(1.0, float(rotation[2, 2]))) > options.max_tilt:
            continue
        found.append(rotation.T @ (com - centre))
    return np.array(found)


def derive_region(robot: RobotModel, contact: str, surface: bool, options: LimitOptions | None = None) -> Region:
    """The region of one contact, computed now (see :func:`region` for the cached one)."""
    options = options or LimitOptions()
    points = sample_com(robot, contact, surface, options)
    normals = directions()
    band = None
    if surface:
        over = points[np.linalg.norm(points[:, :2], axis=1) <= OVER_RADIUS]
        over = over if len(over) else points
        band = (float(np.min(over[:, 2])), float(np.max(over[:, 2])))
    return Region(contact, normals, np.max(points @ normals.T, axis=0), len(points), band)


def cache_dir() -> Path:
    """Folder of derived robot data: ``$BALOCO_CACHE``, else ``$XDG_CACHE_HOME/baloco``, else ``~/.cache/baloco``."""
    if os.environ.get("BALOCO_CACHE"):
        return Path(os.environ["BALOCO_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "baloco"


def region(robot: RobotModel, contact: str, surface: bool, options: LimitOptions | None = None) -> Region:
    """The region of one contact (``surface``: see :func:`sample_com`), read from the cache keyed by the URDF's
    hash, the frame and the options, and written there the first time."""
    options = options or LimitOptions()
    frame = robot.frame(contact)
    key = "-".join(
        [
            robot.urdf_hash[:16],
            contact,
            "surface" if surface else "heading",
            frame.frame,
            ",".join(f"{v:.6g}" for v in frame.offset),
            f"tilt{options.max_tilt:.6g}",
            f"n{options.samples}",
            f"s{options.posture_spread:.6g}",
            f"seed{options.seed}",
            f"v{SAMPLER_VERSION}",
        ]
    )
    path = cache_dir() / "limits" / f"{key}.json"
    if path.is_file():
        data = json.loads(path.read_text(encoding="utf-8"))
        band = None if data["height_band"] is None else (float(data["height_band"][0]), float(data["height_band"][1]))
        return Region(
            contact, np.array(data["A"], dtype=float), np.array(data["b"], dtype=float), data["samples"], band
        )
    found = derive_region(robot, contact, surface, options)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {"A": found.A.tolist(), "b": found.b.tolist(), "samples": found.samples, "height_band": found.height_band}
    write_file(path, json.dumps(payload))
    return found


def com_constraints(scenario: Scenario, robot: RobotModel, options: LimitOptions | None = None) -> list[ComConstraint]:
    """For every sample t_0..t_K, the kinematic limits of the contacts active there, on the world CoM: each
    contact's region, and the height band of a surface contact that is the only one active (single support, where
    balance keeps the CoM over it). Each row is anchored to its contact phase, so that a planner choosing a
    region phase's position moves the rows with it (:class:`~baloco.model.ComConstraint`)."""
    regions = {c.name: region(robot, c.name, c.shape.kind == "rectangle", options) for c in scenario.contacts}
    out: list[ComConstraint] = []
    for t in scenario.times:
        rows: list[NDArray[np.float64]] = []
        bounds: list[NDArray[np.float64]] = []
        anchors: list[tuple[str, int]] = []
        active = [
            (contact, k, phase)
            for contact in scenario.contacts
            for k, phase in enumerate(contact.phases)
            if phase.is_active(float(t))
        ]
        for contact, k, phase in active:
            if contact.shape.kind == "rectangle":
                rotation = phase_rotation(contact, phase)
            else:
                rotation = rotation_z(heading(scenario, float(t)))
            A, b = regions[contact.name].rows(band=len(active) == 1)
            world = A @ rotation.T
            rows.append(world)
            bounds.append(b + world @ phase.position)
            anchors += [(contact.name, contact.listed[k])] * len(b)
        if rows:
            out.append(ComConstraint(np.vstack(rows), np.concatenate(bounds), tuple(anchors)))
        else:
            out.append(ComConstraint(np.zeros((0, 3)), np.zeros(0)))
    return out


def planner_limits(
    scenario: Scenario, robot: RobotModel, options: LimitOptions | None = None, torques: bool = True
) -> ComLimits:
    """The kinematic limits of ``robot`` on ``scenario``'s samples, as the planners take them (``limits``) and the
    verdict judges them (:func:`baloco.balance.limits.check_limits`), with (``torques``) the torque limits of the
    joints nearest the contacts (:func:`baloco.robot.torques.torque_limits`)."""
    found = torque_limits(scenario, robot) if torques else None
    return ComLimits.of(com_constraints(scenario, robot, options), robot.name, found)
