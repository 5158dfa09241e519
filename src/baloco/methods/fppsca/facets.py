"""Facets of the balance cone as triple-product inequalities (paper, eq. 12).

At a sample with CoM x and acceleration a, balance asks that M (g - a) lie in
the cone spanned by the vectors w_j = c_j - x from the CoM to the contact
points. Each facet of that cone is a plane through the CoM spanned by two
generators w_k, w_l, and the inside is

    (w_k x w_l) . (g - a) >= 0.

Every facet here is stored as a pair (e, d) with w_k x w_l = e + d x x, so the
inequality (e + d x x) . (g - a) >= 0 is bilinear in (x, a). For two contact
points e = c_k x c_l and d = c_l - c_k; a fixed helper direction h in place of
a point gives the same form (see :func:`hull_facets`).

Two constructions:

- :func:`paper_facets`, the paper's: one rectangular support uses its 4
  corners, two rectangular supports use the toe and heel midpoints of each
  (a subset of the double-support cone, Fig. 5).
- :func:`hull_facets`, the general one (any number of supports, points at any
  height, hands on walls): the facets of the cone as seen from a given CoM
  position, found as the convex hull of the central projection of the unit
  generators on a plane across the cone. It is exact at that CoM; where the
  contact points are coplanar it is exact for every CoM on the same side of
  their plane (the projection of a plane of points from any point off it keeps
  their convex hull), which covers flat-ground walking.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ...exceptions import BalocoError
from ...model.contacts import ContactSet
from ...model.geometry import convex_hull_ccw, cross, hull_projection, tangent_bases
from .memo import Recent

Vectors = NDArray[np.float64]

FacetKind = Literal["cone", "wedge", "ray", "subset", "flight"]

MIN_GENERATOR_LENGTH = 1e-9  # [m] a contact point this close to the CoM generates no direction
POINTED_MARGIN = 1e-6  # smallest cos(angle) between the cone's axis and a generator for a pointed cone
SUBSET_MARGIN = 0.05  # cos(angle) to gravity a generator needs in the non-pointed fallback
SHARED_FACETS = 512  # coplanar facet sets kept across solves (a controller's windows repeat the same contacts)


@dataclass(frozen=True)
class Facets:
    """Triple-product facets of one sample: (e_k + d_k x x) . (g - a) >= 0 for each k.

    Attributes:
        offsets: e_k, ``(n, 3)`` [m^2].
        directions: d_k, ``(n, 3)`` [m].
        kind: ``cone`` (full-dimensional cone, one inequality per facet),
            ``wedge`` (the generators span a plane: two opposite inequalities
            keep g - a in it), ``ray`` (one direction), ``subset`` (the
            generators are not in one half-space; a pointed sub-cone is used),
            ``flight`` (no contact, no facet: a = g instead).
        vertices: Indices of the contact points on the cone's edges, in order;
            the combinatorial structure, to tell whether it changed.
        shifts: s_k of rows (e_k + d_k x x) . (g - a) + s_k >= 0 [m^3/s^2] (torque limits, :mod:`.torques`).
        size: The number of inequalities (set from ``offsets``; read per sample on every subproblem).
    """

    offsets: NDArray[np.float64]
    directions: NDArray[np.float64]
    kind: FacetKind
    vertices: tuple[int, ...] = ()
    shifts: NDArray[np.float64] | None = None
    size: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "size", len(self.offsets))

    @property
    def structure(self) -> tuple[str, tuple[int, ...]]:
        """Kind and ordered edge points: equal structures give the same constraint set shape."""
        return self.kind, self.vertices

    def normals(self, com: NDArray[np.float64]) -> NDArray[np.float64]:
        """Facet normals w_k x w_l = e + d x x at CoM ``com``, ``(n, 3)``."""
        return np.asarray(self.offsets + cross(self.directions, com[None, :]))

    def values(self, com: NDArray[np.float64], demand: NDArray[np.float64]) -> NDArray[np.float64]:
        """Triple products (w_k x w_l) . demand, ``(n,)``; all >= 0 when ``demand`` is inside."""
        return np.asarray(self.normals(com) @ demand)


def no_facets(kind: FacetKind = "flight") -> Facets:
    """An empty facet set."""
    return Facets(np.zeros((0, 3)), np.zeros((0, 3)), kind)


def point_pair(first: Vectors, second: Vectors) -> tuple[Vectors, Vectors]:
    """(e, d) of the facet spanned by contact points ``first`` then ``second`` (rows ``(n, 3)``)."""
    return cross(first, second), second - first


def _point_then_direction(point: Vectors, direction: Vectors) -> tuple[Vectors, Vectors]:
    # (c - x) x h = c x h + h x x
    return cross(point, direction), direction.copy()


def _direction_then_point(direction: Vectors, point: Vectors) -> tuple[Vectors, Vectors]:
    # h x (c - x) = h x c + (-h) x x
    return cross(direction, point), -direction


def _cone_axis(units: NDArray[np.float64], gravity: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    """A direction h with h . u_j > 0 for all unit generators, and the smallest h . u_j.

    The mean direction usually does; otherwise the point of the convex hull of
    the u_j nearest the origin, which has p . u_j >= |p|^2 > 0 for all j
    whenever the generators lie in an open half-space (and is 0 when not).
    """
    candidates = [units.sum(axis=0), gravity]
    if len(units) > 1 and float((units @ units.sum(axis=0)).min()) <= 0.05 * float(np.linalg.norm(units.sum(axis=0))):
        candidates.append(hull_projection(units, np.zeros(3)))
    best, best_margin = candidates[1], -np.inf
    for candidate in candidates:
        norm = float(np.linalg.norm(candidate))
        if norm < 1e-9:
            continue
        axis = candidate / norm
        margin = float((units @ axis).min())
        if margin > best_margin:
            best, best_margin = axis, margin
    norm = float(np.linalg.norm(best))
    return best / norm, best_margin


def _canonical_cycle(cycle: list[int]) -> tuple[int, ...]:
    """The cycle rotated to start at its smallest index (same facets, same tuple)."""
    start = cycle.index(min(cycle))
    return tuple(cycle[start:] + cycle[:start])


def hull_facets(points: NDArray[np.float64], com: NDArray[np.float64], gravity: NDArray[np.float64]) -> Facets:
    """Facets of the cone spanned by ``points - com``, found from the contact geometry at ``com``.

    The unit generators u_j are projected from the origin onto the plane
    h . p = 1 across the cone (h: an axis with h . u_j > 0 for all j), where
    the cone becomes a convex polygon; its hull edges in counter-clockwise
    order about h are the facets, oriented so that the inside is positive.

    Degenerate sets keep the exact cone with a helper direction: when all
    generators lie in one plane through the CoM (two points, or points on a
    line) the cone is a planar wedge, described by the two opposite
    inequalities of its plane plus the two side facets of the cone spanned by
    the wedge and the plane's normal; a single direction is a ray, described
    the same way with two helper directions. When the generators are not in
    any open half-space, only those within 87 degrees of gravity are kept (a
    pointed subset of the cone).
    """
    w = points - com[None, :]
    lengths = np.linalg.norm(w, axis=1)
    keep = np.flatnonzero(lengths > MIN_GENERATOR_LENGTH)
    if len(keep) == 0:
        return no_facets("flight")
    units = w[keep] / lengths[keep, None]
    gdir = gravity / np.linalg.norm(gravity)
    axis, margin = _cone_axis(units, gdir)
    kind: FacetKind = "cone"
    if margin <= POINTED_MARGIN:
        inside = units @ gdir > SUBSET_MARGIN
        if not inside.any():
            return no_facets("flight")
        keep, units, axis, kind = keep[inside], units[inside], gdir, "subset"
    e1, e2 = tangent_bases(axis)
    projected = units / (units @ axis)[:, None]
    plane = np.stack([projected @ e1, projected @ e2], axis=1)
    hull = [int(keep[k]) for k in convex_hull_ccw(plane)]
    if len(hull) >= 3:
        hull = list(_canonical_cycle(hull))  # rows in a CoM-free order: facets shared across CoMs are the same
        first = points[hull]
        second = points[hull[1:] + hull[:1]]
        e, d = point_pair(first, second)
        return Facets(e, d, kind, tuple(hull))
    if len(hull) == 2:
        a, b = points[hull[0]], points[hull[1]]
        normal = cross(a - com, b - com)
        normal /= np.linalg.norm(normal)
        pairs = [
            point_pair(a, b),
            point_pair(b, a),
            _point_then_direction(b, normal),
            _direction_then_point(normal, a),
        ]
        return _from_pairs(pairs, "wedge", hull)
    c = points[hull[0]]
    h1, h2 = tangent_bases((c - com) / np.linalg.norm(c - com))
    pairs = [
        (cross(h1, h2), np.zeros(3)),
        _direction_then_point(h2, c),
        _point_then_direction(c, h2),
        _point_then_direction(c, h1),
        _direction_then_point(h1, c),
    ]
    return _from_pairs(pairs, "ray", hull)


def _from_pairs(
    pairs: list[tuple[NDArray[np.float64], NDArray[np.float64]]], kind: FacetKind, hull: list[int]
) -> Facets:
    """Facets from their (e, d) pairs."""
    return Facets(np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs]), kind, tuple(hull))


class PaperFacetsError(BalocoError):
    """The paper's construction does not cover a contact set.

    Attributes:
        supports: The contact set's supports, as ``name (kind)`` text.
    """

    def __init__(self, supports: str) -> None:
        self.supports = supports
        super().__init__(f"the paper's facets cover one or two rectangular supports, got: {supports}")


def paper_points(contacts: ContactSet) -> NDArray[np.float64]:
    """The points of the paper's construction, in cycle order (Fig. 5).

    One rectangular support: its 4 corners in order around the normal. Two
    rectangular supports: toe and heel (midpoints of the front and back
    edges) of the first, then heel and toe of the second.

    Raises:
        PaperFacetsError: for any other contact set.
    """
    supports = contacts.supports
    if any(s.kind != "rectangle" or s.axes is None or s.size is None for s in supports) or len(supports) not in (1, 2):
        names = ", ".join(f"{s.name} ({s.kind})" for s in supports) or "none"
        raise PaperFacetsError(names)
    if len(supports) == 1:
        return supports[0].points.copy()
    cycle = []
    for index, support in enumerate(supports):
        assert support.axes is not None and support.size is not None
        half = support.size[0] / 2.0 * support.axes[0]
        toe, heel = support.position + half, support.position - half
        cycle.extend([toe, heel] if index == 0 else [heel, toe])
    return np.array(cycle)


def paper_facets(contacts: ContactSet, com: NDArray[np.float64], gravity: NDArray[np.float64]) -> Facets:
    """The paper's facets (eq. 12) for ``contacts``, oriented so that the inside is positive at ``com``.

    Raises:
        PaperFacetsError: when ``contacts`` is not one or two rectangular supports.
    """
    if contacts.is_flight:
        return no_facets("flight")
    cycle = paper_points(contacts)
    e, d = point_pair(cycle, np.roll(cycle, -1, axis=0))
    units = cycle - com[None, :]
    units /= np.linalg.norm(units, axis=1, keepdims=True)
    axis, _ = _cone_axis(units, gravity / np.linalg.norm(gravity))
    facets = Facets(e, d, "cone", tuple(range(len(cycle))))
    if facets.values(com, axis).sum() < 0:
        reverse = cycle[::-1].copy()
        e, d = point_pair(reverse, np.roll(reverse, -1, axis=0))
        facets = Facets(e, d, "cone", tuple(range(len(cycle) - 1, -1, -1)))
    return facets


def facet_quadratic(
    offsets: NDArray[np.float64], directions: NDArray[np.float64], gravity: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Each facet as u' A u + q' u <= b in u = (x, a), the form (14) of FPP-SCA.

    -(e + d x x) . (g - a) = a' [d]x x - (g x d) . x + e . a - e . g, so
    A = 1/2 [[0, [d]x'], [[d]x, 0]], q = (-(g x d), e), b = e . g.

    Returns:
        A ``(n, 6, 6)`` (symmetric, indefinite), q ``(n, 6)``, b ``(n,)``.
    """
    n = len(offsets)
    skew = np.zeros((n, 3, 3))
    dx, dy, dz = directions[:, 0], directions[:, 1], directions[:, 2]
    skew[:, 0, 1], skew[:, 0, 2] = -dz, dy
    skew[:, 1, 0], skew[:, 1, 2] = dz, -dx
    skew[:, 2, 0], skew[:, 2, 1] = -dy, dx
    a = np.zeros((n, 6, 6))
    a[:, :3, 3:] = 0.5 * np.transpose(skew, (0, 2, 1))
    a[:, 3:, :3] = 0.5 * skew
    q, b = facet_linear(offsets, directions, gravity)
    return a, q, b


def facet_linear(
    offsets: NDArray[np.float64], directions: NDArray[np.float64], gravity: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """q ``(n, 6)`` and b ``(n,)`` of :func:`facet_quadratic`, under ``gravity`` ``(3,)`` or one row per facet."""
    q = np.concatenate([-cross(np.atleast_2d(gravity), directions), offsets], axis=1)
    b = offsets @ gravity if gravity.ndim == 1 else np.einsum("fi,fi->f", offsets, gravity)  # per-facet gravity rows
    return q, b


def contact_plane(contacts: ContactSet) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """A point and unit normal of the plane of ``contacts``' points, or ``None`` if they are not coplanar.

    The facets of coplanar points seen from any CoM off their plane are the
    edges of their convex hull in the plane, so one facet set serves every CoM
    on the same side.
    """
    pts = contacts.points
    if len(pts) < 3:
        return None
    centre = pts.mean(axis=0)
    _, singular, vt = np.linalg.svd(pts - centre)
    if len(singular) < 3 or singular[1] <= 1e-9 * singular[0] or singular[2] > 1e-9 * singular[0]:
        return None
    return centre, vt[2]


PLANES: OrderedDict[bytes, tuple[NDArray[np.float64], NDArray[np.float64]] | None] = OrderedDict()
""":func:`contact_plane` of contact points, by the points: the same for every solve that meets them."""

SHARED: OrderedDict[bytes, Facets] = OrderedDict()
"""Facets of coplanar points seen from one side, by the points, gravity and side: the same for every CoM on
that side, so shared by every solve that meets the same contacts (each :class:`FacetCache` is one solve's)."""

NO_CONES: Recent[bytes, bool] = Recent(SHARED_FACETS)
"""The keys of :data:`SHARED` whose points span no cone from their fixed CoM (a wedge, a ray): built at once at
the CoM asked for."""


def coplanar_facets(
    points: NDArray[np.float64],
    normal: NDArray[np.float64],
    com: NDArray[np.float64],
    gravity: NDArray[np.float64],
    above: bool,
) -> Facets:
    """:func:`hull_facets` of coplanar ``points`` (their plane's unit ``normal``) at ``com``, on the side
    ``above`` (along +``normal``) of their plane; a cone computed once per points, gravity and side.

    A cone's facets are the same for every CoM on that side, up to which of several points on one hull
    edge is kept (any of them gives the same cone). They are built from one CoM fixed by the points (off
    their centroid along the normal), so that the rows do not depend on the iterate, or on which solve
    met the contacts first. A wedge or a ray (whose helper directions depend on the CoM) is built at
    ``com`` and not kept.
    """
    key = b"".join((np.ascontiguousarray(points).tobytes(), gravity.tobytes(), b"+" if above else b"-"))
    found = SHARED.get(key)
    if found is not None:
        SHARED.move_to_end(key)
        return found
    if NO_CONES.get(key):
        return hull_facets(points, com, gravity)
    centre = points.mean(axis=0)
    reach = max(1.0, float(np.linalg.norm(points - centre, axis=1).max(initial=0.0)))
    found = hull_facets(points, centre + (reach if above else -reach) * normal, gravity)
    if found.kind != "cone":
        NO_CONES.put(key, True)
        return hull_facets(points, com, gravity)
    SHARED[key] = found
    while len(SHARED) > SHARED_FACETS:
        SHARED.popitem(last=False)
    return found
