"""Contact regions: convex polygons on a surface inside which a planner chooses a phase's position.

A phase may give ``region`` (a convex polygon of vertices on the contact's plane) instead of a fixed
``position``, and ``region_margin``: how far the contact's shape must stay inside the region's edges.
:class:`ContactRegion` holds and validates the polygon on its own (at least 3 vertices, on one plane,
convex, not degenerate); :func:`foothold` places it under a contact's shape at a phase's normal and yaw,
giving the :class:`Foothold`: the positions p = origin + basis^T w with ``A w <= b``, the region inset by
the margin and by the shape, so that every point of the shape is at least the margin inside every edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .equality import ValueEquality
from .geometry import tangent_bases
from .values import COORDINATE, IN_MEMORY, Bound, number, vectors

MARGIN = Bound(0.0, COORDINATE, "m", ">= 0")
PLANE_TOLERANCE = 1e-6  # [m] largest distance of a region's vertex from the plane of the others
NORMAL_TOLERANCE = math.radians(1.0)  # [rad] largest angle between a region's plane normal and the phase's normal
MIN_EDGE = 1e-9  # [m] shortest edge: consecutive vertices closer than this coincide
MIN_AREA = 1e-10  # [m^2] smallest polygon area (below: degenerate, e.g. collinear vertices)
INSIDE_TOLERANCE = 1e-6  # [m] how far a chosen position's shape may poke past its inset region (the check's)


@dataclass(frozen=True, eq=False)
class ContactRegion(ValueEquality):
    """A convex polygon of vertices on one plane, with the margin the contact's shape keeps from its edges.

    Validated on construction; errors name the phase's keys ``region``, ``region[k]`` and ``region_margin``.

    Attributes:
        vertices: The polygon's vertices in order (either winding) [m], ``(m, 3)``, m >= 3.
        margin: How far every point of the contact's shape must stay inside every edge [m], >= 0.
        origin: The vertices' centroid, a point of the plane [m].
        normal: Unit normal of the plane, the sign of the right-hand rule on the given order.
    """

    vertices: NDArray[np.float64]
    margin: float = 0.0
    origin: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    normal: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        what = "a convex polygon: a list of at least 3 vertices [x, y, z] on one plane"
        vertices = vectors(self.vertices, "region", what)
        if len(vertices) < 3:
            raise ScenarioError(IN_MEMORY, "region", f"expected {what}, got {len(vertices)} vertex(es)")
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "margin", number(self.margin, "region_margin", MARGIN))
        for k in range(len(vertices)):
            gap = float(np.linalg.norm(vertices[(k + 1) % len(vertices)] - vertices[k]))
            if gap < MIN_EDGE:
                raise ScenarioError(
                    IN_MEMORY,
                    f"region[{(k + 1) % len(vertices)}]",
                    f"expected distinct consecutive vertices (a degenerate polygon), it coincides with region[{k}]",
                )
        centred = vertices - vertices.mean(axis=0)
        _, spread, rows = np.linalg.svd(centred)
        if spread[1] < MIN_EDGE:
            raise ScenarioError(
                IN_MEMORY,
                "region",
                "expected a polygon of non-zero area, its vertices lie on one line (a degenerate polygon)",
            )
        normal = rows[2]
        area_vector = np.sum(np.cross(vertices, np.roll(vertices, -1, axis=0)), axis=0) / 2
        if float(area_vector @ normal) < 0:
            normal = -normal
        off = np.abs(centred @ normal)
        worst = int(np.argmax(off))
        if off[worst] > PLANE_TOLERANCE:
            raise ScenarioError(
                IN_MEMORY,
                f"region[{worst}]",
                f"expected the vertices on one plane (within {PLANE_TOLERANCE:g} m), this one is "
                f"{off[worst]:.3g} m off the plane of the others (a non-planar polygon)",
            )
        object.__setattr__(self, "origin", vertices.mean(axis=0))
        object.__setattr__(self, "normal", normal)
        _check_convex(self.corners(tangent_bases(normal)))
        area = float(np.linalg.norm(area_vector))
        if area < MIN_AREA:
            raise ScenarioError(
                IN_MEMORY, "region", f"expected a polygon of non-zero area, got {area:.3g} m^2 (a degenerate polygon)"
            )

    def corners(self, basis: NDArray[np.float64]) -> NDArray[np.float64]:
        """The vertices in plane coordinates w = basis (v - origin), ``(m, 2)``."""
        return np.asarray((self.vertices - self.origin) @ basis.T)

    def angle_to(self, normal: NDArray[np.float64]) -> float:
        """Angle between the plane and a surface of unit ``normal`` [rad], in [0, pi/2] (either winding)."""
        return float(np.arccos(min(1.0, abs(float(self.normal @ normal)))))


def _check_convex(corners: NDArray[np.float64]) -> None:
    """Raise at ``region`` unless the polygon of ``corners`` (in order) is convex and simple."""
    edges = np.roll(corners, -1, axis=0) - corners
    turns = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    scale = float(np.max(np.abs(corners))) ** 2
    winding = 1.0 if float(np.sum(turns)) >= 0 else -1.0
    angles = np.arctan2(winding * turns, np.sum(edges * np.roll(edges, -1, axis=0), axis=1))
    reflex = np.flatnonzero(winding * turns < -1e-9 * scale)
    if len(reflex) or abs(float(np.sum(angles)) - 2 * math.pi) > 1e-6:
        k = int(reflex[0] + 1) % len(corners) if len(reflex) else 0
        raise ScenarioError(
            IN_MEMORY,
            "region",
            f"expected a convex polygon with its vertices in order around it; it turns the other way at region[{k}]"
            if len(reflex)
            else "expected a convex polygon with its vertices in order around it; it winds around more than once",
        )


@dataclass(frozen=True)
class Foothold:
    """Where a region phase's position may be: p = origin + basis^T w with ``A w <= b`` (w in the plane, [m]).

    The half-planes are the region's edges moved inwards by the margin and by the shape's reach towards
    each edge (its points at the phase's yaw), so that every point of the shape stays at least the margin
    inside every edge. The chosen position of a region phase with none chosen yet is ``centre``.

    Attributes:
        origin: A point of the region's plane [m].
        basis: Two orthonormal in-plane axes ``(2, 3)``; ``normal`` = basis[0] x basis[1].
        normal: Unit normal of the region's plane, on the side of the phase's normal.
        A: Outward unit edge normals in plane coordinates ``(e, 2)``.
        b: Their bounds [m] ``(e,)``.
        inset: The vertices of the feasible polygon {w : A w <= b}, counter-clockwise, ``(q, 2)``.
        centre: The area centroid of the feasible polygon, as a position [m].
    """

    origin: NDArray[np.float64]
    basis: NDArray[np.float64]
    normal: NDArray[np.float64]
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    inset: NDArray[np.float64]
    centre: NDArray[np.float64]

    def position(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        """The position [m] of plane coordinates ``w`` ``(2,)``."""
        return np.asarray(self.origin + w @ self.basis)

    def coordinates(self, position: NDArray[np.float64]) -> NDArray[np.float64]:
        """Plane coordinates ``(2,)`` of ``position`` (its projection on the plane)."""
        return np.asarray(self.basis @ (np.asarray(position, dtype=float) - self.origin))

    def excess(self, position: NDArray[np.float64]) -> float:
        """How far ``position`` is outside the foothold [m]: its distance from the plane, or how far its shape
        pokes past an inset edge, whichever is larger; 0 or less inside."""
        w = self.coordinates(position)
        off_plane = abs(float(self.normal @ (np.asarray(position, dtype=float) - self.origin)))
        return max(off_plane, float(np.max(self.A @ w - self.b)))


def foothold(region: ContactRegion, normal: NDArray[np.float64], offsets: NDArray[np.float64]) -> Foothold:
    """``region`` under a shape of point ``offsets`` ``(s, 3)`` (from the position, at the phase's yaw) on a
    surface of unit ``normal``.

    Raises:
        ScenarioError: at ``region`` when the plane's normal is more than 1 degree from ``normal``, at
            ``region_margin`` when no position keeps the shape that far inside (the inset region is empty).
    """
    angle = region.angle_to(normal)
    if angle > NORMAL_TOLERANCE:
        raise ScenarioError(
            IN_MEMORY,
            "region",
            f"expected a polygon on a plane whose normal agrees with the phase's normal "
            f"{np.round(normal, 6).tolist()} within 1 degree, its plane's normal "
            f"{np.round(region.normal, 6).tolist()} is {math.degrees(angle):.3g} degrees off",
        )
    plane_normal = region.normal if float(region.normal @ normal) > 0 else -region.normal
    basis = tangent_bases(plane_normal)
    corners = region.corners(basis)
    if _signed_area(corners) < 0:
        corners = corners[::-1]
    edges = np.roll(corners, -1, axis=0) - corners
    outward = np.stack([edges[:, 1], -edges[:, 0]], axis=1) / np.linalg.norm(edges, axis=1)[:, None]
    reach = np.max(outward @ (offsets @ basis.T).T, axis=1)
    bounds = np.einsum("ed,ed->e", outward, corners) - region.margin - reach
    inset = _clip(outward, bounds, float(np.max(np.abs(corners))) + float(np.max(np.abs(offsets), initial=0.0)) + 1)
    if not len(inset):
        raise ScenarioError(
            IN_MEMORY,
            "region_margin",
            f"expected a region large enough for the contact's shape with a margin of {region.margin:g} m: "
            "no position keeps every point of the shape that far inside (the inset region is empty)",
        )
    centre2 = _centroid(inset)
    return Foothold(region.origin, basis, plane_normal, outward, bounds, inset, region.origin + centre2 @ basis)


def _signed_area(corners: NDArray[np.float64]) -> float:
    following = np.roll(corners, -1, axis=0)
    return float(np.sum(corners[:, 0] * following[:, 1] - following[:, 0] * corners[:, 1]) / 2)


def _clip(outward: NDArray[np.float64], bounds: NDArray[np.float64], extent: float) -> NDArray[np.float64]:
    """Vertices of {w : outward w <= bounds} (bounded by a square of half-side ``extent``), ccw; none when empty."""
    polygon = np.array([[extent, extent], [-extent, extent], [-extent, -extent], [extent, -extent]])
    slack = 1e-12 * extent
    for m, bound in zip(outward, bounds, strict=True):
        if not len(polygon):
            break
        values = polygon @ m - bound
        kept: list[NDArray[np.float64]] = []
        for k in range(len(polygon)):
            here, there = values[k], values[(k + 1) % len(polygon)]
            if here <= slack:
                kept.append(polygon[k])
            if (here <= slack) != (there <= slack):
                s = here / (here - there)
                kept.append(polygon[k] + s * (polygon[(k + 1) % len(polygon)] - polygon[k]))
        polygon = np.array(kept).reshape(-1, 2)
    return polygon


def _centroid(polygon: NDArray[np.float64]) -> NDArray[np.float64]:
    """Area centroid of a convex polygon (the vertices' mean when its area vanishes)."""
    area = _signed_area(polygon)
    if abs(area) < MIN_AREA:
        return np.asarray(polygon.mean(axis=0))
    following = np.roll(polygon, -1, axis=0)
    cross = polygon[:, 0] * following[:, 1] - following[:, 0] * polygon[:, 1]
    return np.asarray(((polygon + following) * cross[:, None]).sum(axis=0) / (6 * area))
