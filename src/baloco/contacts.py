"""Per-sample contact sets: the one place where contact timing becomes geometry.

Every solver, the balance checker and the plots read the contact points of a
sample from :attr:`baloco.scenario.Scenario.contact_sets`; nothing else looks
at phase times.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import nnls

if TYPE_CHECKING:
    from .scenario import Contact, Phase, Scenario, ShapeKind


@dataclass(frozen=True)
class Support:
    """One contact in one of its phases: a foot on the ground, a hand on a wall.

    Attributes:
        name: Name of the contact.
        kind: Shape kind of the contact.
        position: The phase's position [m].
        normal: Unit surface normal, from the environment into the robot.
        friction: Coulomb coefficient, ``None`` for no friction limit.
        points: Contact points [m], ``(k, 3)``; for a rectangle the corners in
            counter-clockwise order about the normal, starting at (+u, +v).
        axes: For a rectangle, its length and width axes (u, v), ``(2, 3)``.
        size: For a rectangle, its length and width [m].
        reach: Largest CoM distance from ``position`` [m], ``None`` for no limit.
    """

    name: str
    kind: ShapeKind
    position: NDArray[np.float64]
    normal: NDArray[np.float64]
    friction: float | None
    points: NDArray[np.float64]
    axes: NDArray[np.float64] | None = None
    size: tuple[float, float] | None = None
    reach: float | None = None


@dataclass(frozen=True)
class ContactSet:
    """The contact points active at one sample.

    Attributes:
        supports: Active supports, in the scenario's contact order.
        points: All their contact points stacked [m], ``(n, 3)``.
        normals: Unit normal of each point, ``(n, 3)``.
        friction: Friction coefficient of each point, ``inf`` for no limit, ``(n,)``.
        names: Contact name of each point.
        support_index: Index into ``supports`` of each point, ``(n,)``.
    """

    supports: tuple[Support, ...]
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    names: tuple[str, ...]
    support_index: NDArray[np.int64]

    @property
    def size(self) -> int:
        """Number of active contact points."""
        return len(self.names)

    @property
    def is_flight(self) -> bool:
        """Whether no contact is active."""
        return self.size == 0

    @classmethod
    def from_supports(cls, supports: tuple[Support, ...]) -> ContactSet:
        """Stack the points of ``supports`` into one contact set."""
        if not supports:
            empty = np.zeros((0, 3))
            return cls((), empty, empty.copy(), np.zeros(0), (), np.zeros(0, dtype=np.int64))
        counts = [len(s.points) for s in supports]
        mu = [np.inf if s.friction is None else s.friction for s in supports]
        return cls(
            supports=supports,
            points=np.vstack([s.points for s in supports]),
            normals=np.vstack([np.tile(s.normal, (n, 1)) for s, n in zip(supports, counts, strict=True)]),
            friction=np.repeat(np.array(mu, dtype=float), counts),
            names=tuple(s.name for s, n in zip(supports, counts, strict=True) for _ in range(n)),
            support_index=np.repeat(np.arange(len(supports)), counts).astype(np.int64),
        )


def tangent_bases(normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """Two unit vectors t1, t2 orthogonal to each unit normal n, with t1 x t2 = n, ``(..., 2, 3)``.

    t1 is the world x axis projected on the plane (the world y axis when n is
    nearly along x), t2 = n x t1.
    """
    helper = np.where(np.abs(normals[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    first = helper - np.sum(helper * normals, axis=-1, keepdims=True) * normals
    first = first / np.linalg.norm(first, axis=-1, keepdims=True)
    return np.stack([first, np.cross(normals, first)], axis=-2)


def hull_projection(points: NDArray[np.float64], target: NDArray[np.float64]) -> NDArray[np.float64]:
    """Closest point to ``target`` in the convex hull of ``points`` (rows, any dimension)."""
    weight = 1e4 * (1.0 + float(np.max(np.abs(points))) + float(np.max(np.abs(target))))
    matrix = np.vstack([points.T, weight * np.ones(len(points))])
    lam, _ = nnls(matrix, np.concatenate([target, [weight]]))
    lam = lam / lam.sum()
    return np.asarray(lam @ points)


def rectangle_axes(normal: NDArray[np.float64], yaw: float) -> NDArray[np.float64]:
    """Length and width axes (u, v) of a rectangle on a surface of unit ``normal``.

    u is the world x axis projected on the surface (the world y axis when the
    normal is parallel to x), v = n x u, both turned by ``yaw`` about n.
    """
    ex = np.array([1.0, 0.0, 0.0])
    u = ex - (ex @ normal) * normal
    if np.linalg.norm(u) < 1e-9:
        ey = np.array([0.0, 1.0, 0.0])
        u = ey - (ey @ normal) * normal
    u = u / np.linalg.norm(u)
    v = np.cross(normal, u)
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([c * u + s * v, -s * u + c * v])


def make_support(contact: Contact, phase: Phase) -> Support:
    """Geometry of ``contact`` during ``phase``."""
    normal = contact.normal if phase.normal is None else phase.normal
    friction = contact.friction if phase.friction is None else phase.friction
    shape = contact.shape
    if shape.kind == "rectangle":
        assert shape.size is not None
        length, width = shape.size
        axes = rectangle_axes(normal, phase.yaw)
        signs = ((1, 1), (-1, 1), (-1, -1), (1, -1))
        points = np.array([phase.position + su * length / 2 * axes[0] + sv * width / 2 * axes[1] for su, sv in signs])
        return Support(
            contact.name, "rectangle", phase.position, normal, friction, points, axes, shape.size, contact.reach
        )
    if shape.kind == "points":
        assert shape.offsets is not None
        points = phase.position + shape.offsets
        return Support(contact.name, "points", phase.position, normal, friction, points, reach=contact.reach)
    points = phase.position[None, :].copy()
    return Support(contact.name, "point", phase.position, normal, friction, points, reach=contact.reach)


def contact_set_at(scenario: Scenario, t: float) -> ContactSet:
    """Contact points active at time ``t``."""
    supports = tuple(
        make_support(contact, phase) for contact in scenario.contacts for phase in contact.phases if phase.is_active(t)
    )
    return ContactSet.from_supports(supports)


def contact_sets(scenario: Scenario) -> tuple[ContactSet, ...]:
    """Contact points active at each sample t_0..t_K of ``scenario``."""
    cache: dict[tuple[int, ...], ContactSet] = {}
    out = []
    for t in scenario.times:
        key = tuple(id(phase) for contact in scenario.contacts for phase in contact.phases if phase.is_active(float(t)))
        if key not in cache:
            cache[key] = contact_set_at(scenario, float(t))
        out.append(cache[key])
    return tuple(out)


@dataclass(frozen=True)
class StackedContacts:
    """Contact sets of many samples padded to ``n`` points each, for vectorised code.

    Attributes:
        points: Contact points ``(R, n, 3)`` [m], zero where padded.
        normals: Unit normals ``(R, n, 3)``, +z where padded.
        friction: Friction coefficients ``(R, n)``, ``inf`` for none.
        valid: Which entries are real points ``(R, n)``.
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    valid: NDArray[np.bool_]

    @property
    def num_rows(self) -> int:
        """Number R of samples."""
        return int(self.points.shape[0])

    def head(self, rows: int) -> StackedContacts:
        """The first ``rows`` samples."""
        return StackedContacts(self.points[:rows], self.normals[:rows], self.friction[:rows], self.valid[:rows])


def stack(sets: tuple[ContactSet, ...]) -> StackedContacts:
    """Pad the contact sets of consecutive samples into :class:`StackedContacts`."""
    rows = len(sets)
    n = max([1, *(s.size for s in sets)])
    points = np.zeros((rows, n, 3))
    normals = np.zeros((rows, n, 3))
    normals[..., 2] = 1.0
    friction = np.full((rows, n), np.inf)
    valid = np.zeros((rows, n), dtype=bool)
    for i, contacts in enumerate(sets):
        m = contacts.size
        points[i, :m] = contacts.points
        normals[i, :m] = contacts.normals
        friction[i, :m] = contacts.friction
        valid[i, :m] = True
    return StackedContacts(points, normals, friction, valid)


def reach_limits(
    sets: tuple[ContactSet, ...], first: int = 0
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """The limits ||x_i - p|| <= reach of the supports of samples ``first``..: samples, centres p [m], radii [m]."""
    limits = [
        (i, support.position, support.reach)
        for i in range(first, len(sets))
        for support in sets[i].supports
        if support.reach is not None
    ]
    return (
        np.array([row for row, _, _ in limits], dtype=np.intp),
        np.array([center for _, center, _ in limits], dtype=float).reshape(-1, 3),
        np.array([radius for _, _, radius in limits], dtype=float),
    )
