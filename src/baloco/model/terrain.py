"""Terrain: the static solids a scenario's contacts rest on (the format's optional ``terrain`` key).

A :class:`Box` (a floor slab, a stair, a platform, a wall) and a :class:`Cylinder` (a rail, a bar) in
world coordinates, validated on construction (errors name the keys below ``terrain[i].box`` or
``terrain[i].cylinder``). Their geometry is what the contact checks of :mod:`baloco.model.footing` and the
viewer read: a box's :class:`Face` s, its corners, and how deep points lie inside a solid. A scenario
without terrain keeps the 0.2 meaning: a flat infinite floor at z = 0 plus free-standing surfaces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .values import IN_MEMORY, LENGTHS, YAW, number, numbers, vector

MIN_AXIS = 1e-9  # [m] shortest cylinder axis: closer ends coincide
FACE_NAMES = ("+x face", "-x face", "+y face", "-y face", "top face", "bottom face")


def _triple(values: NDArray[np.float64]) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


@dataclass(frozen=True)
class Face:
    """One flat rectangular face of a box.

    Attributes:
        name: ``top face``, ``bottom face``, or ``+x face`` ... ``-y face`` (the box's own axes, turned by its yaw).
        centre: Centre of the face [m], ``(3,)``.
        normal: Outward unit normal, ``(3,)``.
        axes: Two unit vectors spanning the face, ``(2, 3)``.
        half: Half extents along ``axes`` [m], ``(2,)``.
    """

    name: str
    centre: NDArray[np.float64]
    normal: NDArray[np.float64]
    axes: NDArray[np.float64]
    half: NDArray[np.float64]

    def height(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Signed distance of ``points`` ``(n, 3)`` above the face's plane along its normal [m], ``(n,)``."""
        return np.asarray((points - self.centre) @ self.normal)

    def excess(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """How far each of ``points`` ``(n, 3)``, projected on the plane, lies outside the face [m] (the largest
        of its two coordinates' excesses; negative inside), ``(n,)``."""
        local = (points - self.centre) @ self.axes.T
        return np.asarray(np.max(np.abs(local) - self.half, axis=1))


@dataclass(frozen=True)
class Box:
    """A box: ``size`` along its own axes, which are the world's turned by ``yaw`` about z.

    Attributes:
        center: Centre [m] (``center``).
        size: Side lengths (lx, ly, lz) [m], each > 0 (``size``).
        yaw: Rotation about the world z axis [rad] (``yaw``, default 0).
    """

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _triple(vector(self.center, "center")))
        sizes = numbers(self.size, "size", LENGTHS, 3, "a list of 3 numbers > 0 (lx, ly, lz)")
        object.__setattr__(self, "size", _triple(sizes))
        object.__setattr__(self, "yaw", number(self.yaw, "yaw", YAW))

    @property
    def axes(self) -> NDArray[np.float64]:
        """The box's own x, y, z axes in the world frame, as rows ``(3, 3)``."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])

    @cached_property
    def faces(self) -> tuple[Face, ...]:
        """The six faces, in the order of :data:`FACE_NAMES`."""
        axes, half, centre = self.axes, np.array(self.size) / 2, np.array(self.center)
        out = []
        for k, name in enumerate(FACE_NAMES):
            axis, sign = k // 2, 1.0 if k % 2 == 0 else -1.0
            others = [i for i in range(3) if i != axis]
            normal = sign * axes[axis]
            out.append(Face(name, centre + half[axis] * normal, normal, axes[others], half[others]))
        return tuple(out)

    def corners(self) -> NDArray[np.float64]:
        """The eight corners [m], ``(8, 3)``: centre + (±lx/2, ±ly/2, ±lz/2) along the box's axes, x slowest."""
        signs = np.array([(sx, sy, sz) for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)], dtype=float)
        return np.asarray(np.array(self.center) + (signs * np.array(self.size) / 2) @ self.axes)

    def depth(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """How deep each of ``points`` ``(n, 3)`` lies inside the box [m]: the distance to its nearest face
        when inside, negative outside, ``(n,)``."""
        local = (points - np.array(self.center)) @ self.axes.T
        return np.asarray(np.min(np.array(self.size) / 2 - np.abs(local), axis=1))


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder (a rail, a bar) around the segment from ``start`` to ``end``.

    Attributes:
        start: One end of the axis [m] (the format's ``from``).
        end: The other end [m] (``to``), distinct from ``start``.
        radius: Radius [m], > 0 (``radius``).
    """

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        start, end = vector(self.start, "from"), vector(self.end, "to")
        if float(np.linalg.norm(end - start)) < MIN_AXIS:
            raise ScenarioError(IN_MEMORY, "to", f"expected a point other than from = {start.tolist()} (an axis)")
        object.__setattr__(self, "start", _triple(start))
        object.__setattr__(self, "end", _triple(end))
        object.__setattr__(self, "radius", number(self.radius, "radius", LENGTHS))

    @cached_property
    def length(self) -> float:
        """Length of the axis [m]."""
        return float(np.linalg.norm(np.subtract(self.end, self.start)))

    @cached_property
    def direction(self) -> NDArray[np.float64]:
        """Unit vector from ``start`` to ``end``."""
        return np.subtract(self.end, self.start) / self.length

    def axial(self, points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """For ``points`` ``(n, 3)``: the distances along the axis from ``start`` and off the axis [m], ``(n,)``."""
        relative = points - np.array(self.start)
        along = relative @ self.direction
        off = np.linalg.norm(relative - along[:, None] * self.direction, axis=1)
        return np.asarray(along), np.asarray(off)

    def depth(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """How deep each of ``points`` ``(n, 3)`` lies inside the cylinder [m] (distance to the nearest of its
        surface and end caps when inside, negative outside), ``(n,)``."""
        along, off = self.axial(points)
        return np.asarray(np.minimum(self.radius - off, np.minimum(along, self.length - along)))

    def surface_gap(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distance of each of ``points`` ``(n, 3)`` from the curved surface between the end caps [m], ``(n,)``."""
        along, off = self.axial(points)
        beyond = np.maximum(np.maximum(-along, along - self.length), 0.0)
        return np.asarray(np.hypot(off - self.radius, beyond))


Solid = Box | Cylinder


def solid_kind(solid: Solid) -> str:
    """The format's key of ``solid``: ``box`` or ``cylinder``."""
    return "box" if isinstance(solid, Box) else "cylinder"


def terrain_tuple(terrain: Any) -> tuple[Solid, ...]:
    """``terrain`` as a tuple, once it is a list or tuple of :class:`Box` and :class:`Cylinder`.

    Raises:
        ScenarioError: at ``terrain`` or ``terrain[i]``.
    """
    if not isinstance(terrain, list | tuple):
        raise ScenarioError(IN_MEMORY, "terrain", "expected a list of solids (Box, Cylinder)")
    for i, solid in enumerate(terrain):
        if not isinstance(solid, Box | Cylinder):
            raise ScenarioError(IN_MEMORY, f"terrain[{i}]", f"expected a Box or a Cylinder, got {type(solid).__name__}")
    return tuple(terrain)
