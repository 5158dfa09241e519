"""Contacts against the terrain: every contact phase of a scenario with terrain must rest on it.

The rules (docs/formats.md, "Terrain"), each within :data:`TOLERANCE`:

- a rectangle (a sole, a flat hand) lies on one face of one box: its outward normal is the contact's normal
  (within :data:`~baloco.model.regions.NORMAL_TOLERANCE`), the rectangle's corners are in the face's plane
  and inside the face (fully supported, no overhang); a cylinder holds no rectangle;
- a ``point`` or ``points`` contact has each point on a box face or on a cylinder's curved surface;
- a phase with a ``region`` has its polygon on one box face, as a rectangle's corners are (so that every
  position the planner may choose in it is supported);
- no point of a contact (a point contact's points; for a rectangle or a region, its whole outline and the
  slab :data:`BODY` thick above it along the normal, the sole's own body, sampled) lies inside any solid
  deeper than the tolerance: a foot on the floor under a stair is refused, although its sole only touches
  the stair's bottom face.

A violation is bad input: a :class:`~baloco.exceptions.ScenarioError` at ``contacts[j].phases[k]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .contacts import Contact, Phase, shape_points
from .regions import NORMAL_TOLERANCE
from .terrain import Box, Cylinder, Face, Solid, solid_kind
from .values import IN_MEMORY

TOLERANCE = 0.005  # [m] how far a contact may be off a surface, overhang it, or sink into a solid
BODY = 0.02  # [m] thickness of the slab above a flat contact (a sole) that must be free of solids too
GRID = 5  # samples per direction of each triangle (centre, edge) of a flat contact's outline
MEMO_SIZE = 4096  # phases whose verdict is remembered (the oldest forgotten first)
_MEMO: dict[tuple[object, ...], str] = {}
_COS_NORMAL = float(np.cos(NORMAL_TOLERANCE))


@dataclass(frozen=True)
class _Fit:
    """How a set of points sits on one face: the worst distance off its plane and past its edges [m]."""

    solid: int
    face: Face
    gap: float
    overhang: float

    @property
    def miss(self) -> float:
        return max(abs(self.gap), self.overhang)

    def describe(self) -> str:
        return f"the {self.face.name} of terrain[{self.solid}]"


def _faces(terrain: Sequence[Solid]) -> list[tuple[int, Face]]:
    return [(i, face) for i, solid in enumerate(terrain) if isinstance(solid, Box) for face in solid.faces]


def _fit(solid: int, face: Face, points: NDArray[np.float64]) -> _Fit:
    heights = face.height(points)
    gap = float(heights[np.argmax(np.abs(heights))])
    return _Fit(solid, face, gap, float(np.max(face.excess(points))))


def _best_fit(faces: list[tuple[int, Face]], points: NDArray[np.float64], normal: NDArray[np.float64]) -> _Fit | None:
    fits = [_fit(i, face, points) for i, face in faces if float(face.normal @ normal) >= _COS_NORMAL]
    return min(fits, key=lambda fit: fit.miss, default=None)


def _on_a_face(
    faces: list[tuple[int, Face]], points: NDArray[np.float64], normal: NDArray[np.float64], what: str
) -> str:
    """Why ``points`` (a rectangle's corners, a region's vertices) do not lie on one box face of outward
    ``normal``; empty when they do."""
    fit = _best_fit(faces, points, normal)
    if fit is None:
        return (
            f"{what} has normal {np.round(normal, 6).tolist()}, and no box face of the terrain has it (within "
            f"{np.degrees(NORMAL_TOLERANCE):g} degree); expected it on a box face with that outward normal"
        )
    if abs(fit.gap) > TOLERANCE:
        where = "above" if fit.gap > 0 else "below"
        return (
            f"{what} is {abs(fit.gap):.3g} m {where} the plane of {fit.describe()}, the nearest face with its normal; "
            f"expected it on a face within {TOLERANCE:g} m"
        )
    if fit.overhang > TOLERANCE:
        return (
            f"{what} overhangs {fit.describe()} by {fit.overhang:.3g} m; expected it fully supported by one face "
            f"(within {TOLERANCE:g} m)"
        )
    return ""


def _surface_distance(
    faces: list[tuple[int, Face]], rails: list[tuple[int, Cylinder]], point: NDArray[np.float64]
) -> tuple[float, str]:
    """The distance of ``point`` from the nearest box face or cylinder surface [m], and that surface's name."""
    best, name = np.inf, ""
    row = point[None, :]
    for i, face in faces:
        distance = float(np.hypot(face.height(row)[0], max(float(face.excess(row)[0]), 0.0)))
        if distance < best:
            best, name = distance, f"the {face.name} of terrain[{i}]"
    for i, rail in rails:
        distance = float(rail.surface_gap(row)[0])
        if distance < best:
            best, name = distance, f"the surface of terrain[{i}] (a cylinder)"
    return best, name


def _inside(terrain: Sequence[Solid], points: NDArray[np.float64], what: str) -> str:
    """Why some of ``points`` lie inside a solid deeper than the tolerance; empty when none does."""
    for i, solid in enumerate(terrain):
        depth = solid.depth(points)
        worst = int(np.argmax(depth))
        if depth[worst] > TOLERANCE:
            return (
                f"{what} is {depth[worst]:.3g} m inside terrain[{i}] (a {solid_kind(solid)}) at "
                f"{np.round(points[worst], 6).tolist()}; expected no contact inside a solid (within {TOLERANCE:g} m)"
            )
    return ""


def _body(outline: NDArray[np.float64], normal: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points of the slab :data:`BODY` thick above a flat contact's convex ``outline`` ``(m, 3)``: in each triangle
    of its centre and an edge, a :data:`GRID` x :data:`GRID` grid of blends, at the sole and at the slab's top,
    ``(2 m GRID^2, 3)``."""
    weights = np.linspace(0.0, 1.0, GRID)
    centre = outline.mean(axis=0)
    first, second = outline - centre, np.roll(outline, -1, axis=0) - centre
    edge = (1 - weights)[None, :, None] * first[:, None, :] + weights[None, :, None] * second[:, None, :]
    sole = (centre + weights[None, :, None, None] * edge[:, None, :, :]).reshape(-1, 3)
    return np.vstack([sole, sole + BODY * normal])


def phase_footing(contact: Contact, phase: Phase, terrain: Sequence[Solid]) -> str:
    """Why ``phase`` of ``contact`` does not rest on ``terrain`` (the module's rules); empty when it does.

    Remembered (the last :data:`MEMO_SIZE` phases): a scenario is validated again at every edit, with the same
    phases."""
    normal = contact.normal if phase.normal is None else phase.normal
    region = None if phase.region is None else phase.region.vertices.tobytes()
    key = (contact.name, contact.shape, phase.position.tobytes(), phase.yaw, normal.tobytes(), region, tuple(terrain))
    if key not in _MEMO:
        if len(_MEMO) >= MEMO_SIZE:
            _MEMO.pop(next(iter(_MEMO)))
        if phase.region is not None:
            _MEMO[key] = _placed(contact.name, "region", phase.region.vertices, normal, tuple(terrain))
        else:
            points = phase.position + shape_points(contact.shape, normal, phase.yaw)
            _MEMO[key] = _placed(contact.name, contact.shape.kind, points, normal, tuple(terrain))
    return _MEMO[key]


def _placed(
    name: str, kind: str, points: NDArray[np.float64], normal: NDArray[np.float64], terrain: tuple[Solid, ...]
) -> str:
    """:func:`phase_footing` of the contact ``name``'s ``points`` of ``kind`` (a region's vertices, a rectangle's
    corners, its points) at surface ``normal``."""
    faces = _faces(terrain)
    if kind in ("region", "rectangle"):
        what = f"{name}'s {kind}"
        return _on_a_face(faces, points, normal, what) or _inside(terrain, _body(points, normal), what)
    rails = [(i, solid) for i, solid in enumerate(terrain) if isinstance(solid, Cylinder)]
    for n, point in enumerate(points):
        what = f"{name}'s point" if kind == "point" else f"{name}'s point {n}"
        distance, nearest = _surface_distance(faces, rails, point)
        if distance > TOLERANCE:
            return (
                f"{what} {np.round(point, 6).tolist()} is {distance:.3g} m from the terrain's nearest surface, "
                f"{nearest}; expected it on a box face or a cylinder's surface within {TOLERANCE:g} m"
            )
    return _inside(terrain, points, f"{name}'s {kind}")


def check_footing(contacts: Sequence[Contact], terrain: Sequence[Solid]) -> None:
    """Every phase of ``contacts`` rests on ``terrain`` (nothing to check without terrain).

    Raises:
        ScenarioError: at ``contacts[j].phases[k]`` (the phase as listed), saying what is wrong.
    """
    if not terrain:
        return
    for j, contact in enumerate(contacts):
        for k, phase in enumerate(contact.phases):
            reason = phase_footing(contact, phase, terrain)
            if reason:
                raise ScenarioError(IN_MEMORY, f"contacts[{j}].phases[{contact.listed[k]}]", reason)
