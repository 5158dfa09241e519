"""The scenario's environment as static geometry in the engine.

A scenario's ``terrain`` (boxes and cylinders, :mod:`baloco.model.terrain`) becomes static geoms; without any,
the floor is the plane z = 0, and every placement off that floor (a hand on a wall, a foot on a step) gets a
:data:`PAD` square plate there, its face on the placement, so that the plan's contacts have a surface to push on.
The environment's friction is zero, so that MuJoCo (which takes the larger of two geoms' coefficients) uses each
contact box's.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from ...model import Scenario
from ...model.terrain import Cylinder
from ..motion import phase_normal

PAD = 0.15  # [m] side of a plate under an off-floor placement
PAD_THICKNESS = 0.02  # [m]
FLOOR_TOLERANCE = 1e-3  # [m] a placement this close to z = 0 with a vertical normal is on the floor


def _frame_quaternion(normal: np.ndarray) -> list[float]:
    """A unit quaternion (w, x, y, z) turning z onto ``normal``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, normal)
    s, c = float(np.linalg.norm(axis)), float(z @ normal)
    if s < 1e-12:
        return [1.0, 0.0, 0.0, 0.0] if c > 0 else [0.0, 1.0, 0.0, 0.0]
    half = math.atan2(s, c) / 2
    axis = axis / s * math.sin(half)
    return [math.cos(half), *map(float, axis)]


def add_terrain(spec: Any, scenario: Scenario, friction: float | None = None) -> list[str]:
    """Add the scenario's environment to ``spec``'s world body; returns the names of its geoms."""
    world = spec.worldbody
    mu = [0.0 if friction is None else friction, 0.005, 0.0001]
    names: list[str] = []

    def add(name: str, **kwargs: Any) -> None:
        geom = world.add_geom(name=name, friction=mu, condim=3, **kwargs)
        geom.rgba = [0.6, 0.6, 0.6, 1.0]
        names.append(name)

    terrain = scenario.terrain
    for i, piece in enumerate(terrain):
        if isinstance(piece, Cylinder):
            start, end = np.asarray(piece.start, dtype=float), np.asarray(piece.end, dtype=float)
            add(f"terrain_{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[piece.radius, 0, 0], fromto=[*start, *end])
        else:
            yaw = float(piece.yaw)
            add(
                f"terrain_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=list(np.asarray(piece.size, dtype=float) / 2),
                pos=list(np.asarray(piece.center, dtype=float)),
                quat=[math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)],
            )
    if terrain:
        return names
    add("floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05])
    for contact in scenario.contacts:
        for k, phase in enumerate(contact.phases):
            normal = phase_normal(contact, phase)
            if abs(float(phase.position[2])) <= FLOOR_TOLERANCE and normal[2] > 1 - 1e-9:
                continue
            face = phase.position
            add(
                f"pad_{contact.name}_{k}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[PAD / 2, PAD / 2, PAD_THICKNESS / 2],
                pos=list(face - PAD_THICKNESS / 2 * normal),
                quat=_frame_quaternion(normal),
            )
    return names
