"""The FPP-SCA subproblem as a sparse SOCP: assembly and numeric fill (solved by :mod:`.subsolve`; its columns
and constant rows in :mod:`.layout`).

Each facet inequality of problem (13) is u' A_k u + q_k' u <= b_k in
u = (x_i, a_i), with A_k indefinite (rank 4: eigenvalues +-|d_k|/2). FPP-SCA
(eqs. 14-15, Mehanna et al. 2015) splits A_k = A_k+ + A_k- on that 6-entry
block, keeps the convex part, replaces the concave part by its tangent at the
previous iterate z (an upper bound, so the convex set is inside the
non-convex one) and adds a slack s_k >= 0 penalised by lambda s_k^2. The
sparsity of the SOCP is built once per facet layout (:func:`assemble`); only
the numbers of the facet cones change between subproblems (:func:`fill`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal, cast

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...balance.criterion import vector_norm
from ...conic import Backend, ConeDims, ScreenRule, Solution, compile_kernels, kernel
from ...conic.compiled import Floats, Ints
from ...model import ComLimits
from ..rows import ConeRows, friction_cones, normal_rows, reach_rows
from . import restriction
from .facets import Facets, no_facets
from .layout import (
    MIN_FACET_NORM,
    Layout,
    dynamics_entries,
    final_state_rows,
    limit_rows,
    objective_terms,
    start_facet_rows,
)
from .memo import Recent
from .pattern import KEPT_PATTERNS, Pattern, patterned
from .problem import FppscaProblem, PointConstraints
from .restriction import FacetParts, facet_parts, shared_parts
from .rows import ROW_FAMILIES, row_keys

_ROWS_PER_FACET = 4
_FACET_ENTRIES = 26  # of a facet cone's 4 rows: (x, a, s), (x, a), (x, a), (x, a, s)
_FACET_ROWS = np.repeat(np.arange(_ROWS_PER_FACET), [7, 6, 6, 7])[None, :]
NAMES: Recent[int, tuple[Pattern, NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]] = Recent(KEPT_PATTERNS)
"""Per kept pattern of A (by id, the pattern kept alongside): its rows' families, the facet blocks' places in its
data and the rows' names, which the rows and columns fix."""


@dataclass
class Subproblem:
    """The conic data of one facet layout (Clarabel's form); only numbers change between subproblems.

    ``facet_scale`` is 1 / (|w_k x w_l| |g|) of each facet at the last fill's
    iterate: a slack in raw units times it is the violation as a fraction of |g|.
    """

    layout: Layout
    slots: NDArray[np.int64]  # facet slots per sample (K+1,)
    facet_sample: NDArray[np.int64]  # sample of each facet slot
    p: sp.csc_matrix
    q: NDArray[np.float64]
    a: sp.csc_matrix
    b: NDArray[np.float64]
    facet_entries: NDArray[np.int64]  # positions in a.data of the facet blocks, (F, 26)
    facet_row0: int
    facet_scale: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    screened: bool = False  # the |a| <= a_max and normal-distance rows are left out
    dims: ConeDims = field(default_factory=lambda: ConeDims(0, 0, ()))
    backend: Backend = "ipm"
    solution: Solution | None = None  # the last solve's, the next solve's start (its workspace: the solvers' data)
    facet_parts: FacetParts | None = None  # the iterate-free numbers of the last fill's facets
    row_keys: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))  # (m, 3)
    facet_units: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))  # a facet row's value to |g|s
    screen_cones: bool = True  # the interior-point method leaves out the cones far inside (.subsolve)
    screen_rule: ScreenRule | None = None  # the rule of the cones left out but its scales, likewise
    screened_columns: tuple[PointConstraints, NDArray[np.int64], NDArray[np.int64]] | None = None  # the rows' x, a

    def release(self) -> None:
        """Drop the solvers' data (Clarabel's object, the interior-point structure and point) of this layout."""
        self.solution = None


def assemble(
    p: FppscaProblem,
    slots: NDArray[np.int64],
    friction_margin: float,
    min_normal_distance: float | NDArray[np.float64],
    start: Facets | None = None,
    screened: bool = False,
    com_limits: ComLimits | None = None,
    backend: Backend = "ipm",
) -> Subproblem:
    """Sparsity and constant numbers of the subproblem with ``slots`` facets per sample.

    With a free start (``p.free_start``) ``start`` holds the facets at x_0 (none in flight).
    The slacks get no s >= 0 rows: the penalty lambda s^2 has no linear term
    and a facet only relaxes as s grows, so a negative slack is never optimal
    (the same optimum, fewer rows). With ``screened`` the |a| <= a_max and
    normal-distance rows are left out as well: the caller checks them on the
    solution (:func:`screened_violation`) and re-solves with them if one is
    violated, which by convexity gives the same optimum. ``com_limits`` (a
    robot's kinematic limits) are never screened.
    """
    if p.free_start and start is None:
        start = no_facets()
    lay = Layout.shared(slots, start.size if p.free_start and start is not None else None)
    rows: list[NDArray[np.int64]] = []
    cols: list[NDArray[np.int64]] = []
    vals: list[NDArray[np.float64]] = []
    rhs: list[NDArray[np.float64]] = []
    row = 0
    family: list[int] = []  # the family (ROW_FAMILIES) of each block of rows
    counts: list[int] = []  # and its rows

    def grow(count: int, name: str) -> None:
        nonlocal row
        family.append(ROW_FAMILIES.index(name))
        counts.append(count)
        row += count

    def add(r: NDArray[np.int64], c: NDArray[np.int64], v: NDArray[np.float64] | float) -> None:
        r, c = np.asarray(r, dtype=np.int64), np.asarray(c, dtype=np.int64)
        if r.shape != c.shape:
            r, c = np.broadcast_arrays(r, c)
        rows.append(r.ravel())
        cols.append(c.ravel())
        vals.append(np.full(r.size, v) if isinstance(v, float) else np.asarray(v, dtype=float).ravel())

    def add_rows(rows_of: ConeRows, name: str) -> None:
        r, c, v = rows_of.entries(lay.x.take(rows_of.samples, axis=0))
        add(row + r, c, v)
        rhs.append(rows_of.offsets.ravel())
        grow(rows_of.num_rows, name)

    # Zero cone: the dynamics, then a = g in flight.
    dyn_rows, dyn_cols, dyn_vals, dyn_rhs = dynamics_entries(p, lay)
    add(dyn_rows, dyn_cols, dyn_vals)
    rhs.append(dyn_rhs)
    grow(len(dyn_rhs), "dynamics")
    flight = np.flatnonzero(p.flight[1:]) + 1
    if lay.free_start and p.flight[0]:
        flight = np.concatenate([[0], flight])
    if len(flight):
        add(row + 3 * np.arange(len(flight))[:, None] + np.arange(3), lay.a[flight], 1.0)
        rhs.append(np.tile(p.gravity, len(flight)))
        grow(3 * len(flight), "flight")
    for end_rows, end_cols, end_vals, end_rhs in final_state_rows(p, lay):
        add(row + end_rows, end_cols, end_vals)
        rhs.append(end_rhs)
        grow(len(end_rhs), "final")
    zero_rows = row
    # Nonnegative cone: |a| <= a_max, normal distance, slacks.
    accel = (lay.a if lay.free_start else lay.a[1:]).ravel()
    if not screened:
        add(row + np.arange(len(accel)), accel, 1.0)
        add(row + len(accel) + np.arange(len(accel)), accel, -1.0)
        rhs.append(np.full(2 * len(accel), p.scenario.max_acceleration))
        grow(2 * len(accel), "acceleration")
    if lay.free_start and start is not None and start.size:
        start_rows, start_rhs = start_facet_rows(p, lay, start)
        add(row + start_rows[0], start_rows[1], start_rows[2])
        rhs.append(start_rhs)
        grow(len(start_rhs), "start facets")
    pc = p.points
    if not screened:
        offsets = pc.distance_offsets + min_normal_distance
        add_rows(normal_rows(pc.distance_samples, pc.distance_normals, offsets), "distance")
    if com_limits is not None:
        add_rows(limit_rows(p, com_limits), "limits")
    nonneg_rows = row - zero_rows
    # Second-order cones: friction (3 rows per point with a finite coefficient), the optional reach limits.
    friction = shared_friction(pc, friction_margin)
    add_rows(friction, "friction")
    reach_cones = len(pc.reach_samples)
    if reach_cones:
        add_rows(reach_rows(pc.reach_samples, pc.reach_centers, pc.reach_radii), "reach")
    # Second-order cones of the facets: 4 rows per facet, data filled per subproblem (placeholders until then).
    facet_row0 = row
    facet_sample = lay.facet_sample
    n_f = lay.num_facets
    first_facet = sum(len(v) for v in vals)
    rhs.append(np.zeros(_ROWS_PER_FACET * n_f))
    grow(_ROWS_PER_FACET * n_f, "facets")

    made: list[tuple[NDArray[np.int64], NDArray[np.int64]]] = []  # facet_entries' answer, made at most once

    def facet_entries() -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        if not made:
            block = np.concatenate([lay.x.take(facet_sample, axis=0), lay.a.take(facet_sample, axis=0)], axis=1)
            slack_col = lay.s[:, None]
            facet_cols = np.concatenate([block, slack_col, block, block, block, slack_col], axis=1)  # (F, 26)
            facet_rows = facet_row0 + _ROWS_PER_FACET * np.arange(n_f)[:, None] + _FACET_ROWS
            made.append((facet_rows.ravel(), facet_cols.ravel()))
        return made[0]

    given_rows, given_cols, families = np.concatenate(rows), np.concatenate(cols), np.repeat(family, counts)
    start_size = None if start is None else start.size
    key = ("subproblem", slots.tobytes(), start_size, screened, first_facet, facet_row0)
    placeholders = (_FACET_ENTRIES * n_f, facet_entries)
    a, pattern, known = patterned(given_rows, given_cols, np.concatenate(vals), (row, lay.size), key, placeholders)
    names = NAMES.get(id(pattern))
    if not known or names is None or names[0] is not pattern or not np.array_equal(names[1], families):
        facet_places = pattern.position[first_facet:].reshape(n_f, _FACET_ENTRIES)
        extra_rows, extra_cols = facet_entries()
        all_rows, all_cols = np.concatenate([given_rows, extra_rows]), np.concatenate([given_cols, extra_cols])
        keys = row_keys(families, all_rows, lay.sample[all_cols])
        names = NAMES.put(id(pattern), (pattern, families, facet_places, keys))
    hessian, gradient = objective_terms(p, lay)
    return Subproblem(
        layout=lay,
        slots=slots.copy(),
        facet_sample=facet_sample,
        p=hessian,
        q=gradient,
        a=a,
        b=np.concatenate(rhs),
        facet_entries=names[2],
        facet_row0=facet_row0,
        screened=screened,
        dims=cone_dims(zero_rows, nonneg_rows, friction.num_blocks, reach_cones, n_f),
        backend=backend,
        row_keys=names[3],
    )


@lru_cache(maxsize=KEPT_PATTERNS)
def cone_dims(zero: int, nonneg: int, friction: int, reach: int, facets: int) -> ConeDims:
    """The cones of a subproblem with these rows and cones, one object for the same numbers among the last few
    (its arrays converted once: the KKT structure's key reads them)."""
    return ConeDims(zero, nonneg, (3,) * friction + (4,) * reach + (_ROWS_PER_FACET,) * facets)


KEPT_CONE_ROWS = 4096
BANKED_CONES = 2000  # the cones of more points are computed at once (a long walk's 10 000: 1.3x faster)


@dataclass
class ConeRowBank:
    """The friction-cone rows (:func:`~baloco.methods.rows.friction_cones`) of the last few thousand contact
    points, each by its numbers: a control window meets its samples' contact points again, shifted by a sample, in
    the next window, and a solve's next layouts keep most of them."""

    places: dict[bytes, int] = field(default_factory=dict)  # a cone's point, normal, coefficient and margin
    basis: NDArray[np.float64] = field(default_factory=lambda: np.empty((KEPT_CONE_ROWS, 3, 3)))
    offsets: NDArray[np.float64] = field(default_factory=lambda: np.empty((KEPT_CONE_ROWS, 3)))
    last: tuple[PointConstraints, float, ConeRows] | None = None  # the last answer (a solve's next layouts')

    def rows(self, points: PointConstraints, friction_margin: float) -> ConeRows:
        """The friction cones of ``points``, each cone's rows computed at its first meeting."""
        if self.last is not None and self.last[0] is points and self.last[1] == friction_margin:
            return self.last[2]
        m = len(points.cone_samples)
        if m > BANKED_CONES:  # a long walk's: the look-ups would cost more than the rows
            parts = (points.cone_samples, points.cone_points, points.cone_normals, points.cone_friction)
            return self._kept(points, friction_margin, friction_cones(*parts, friction_margin))
        numbers = np.empty((m, 8))
        numbers[:, 0:3], numbers[:, 3:6] = points.cone_points, points.cone_normals
        numbers[:, 6], numbers[:, 7] = points.cone_friction, friction_margin
        keys = cast(list[bytes], numbers.view(np.dtype((np.void, 64))).ravel().tolist())  # one per cone
        places = self.places
        found = [places.get(key, -1) for key in keys]
        if -1 in found:
            new = list(dict.fromkeys(key for key, at in zip(keys, found, strict=True) if at < 0))
            if len(new) + len(places) > KEPT_CONE_ROWS:
                if len(new) > KEPT_CONE_ROWS:  # too many to keep: computed as they are
                    parts = (points.cone_samples, points.cone_points, points.cone_normals, points.cone_friction)
                    return self._kept(points, friction_margin, friction_cones(*parts, friction_margin))
                places.clear()
                new = list(dict.fromkeys(keys))
            first = {key: index for index, key in enumerate(keys)}
            chosen = np.array([first[key] for key in new], dtype=np.int64)
            made = friction_cones(
                points.cone_samples.take(chosen),
                points.cone_points.take(chosen, axis=0),
                points.cone_normals.take(chosen, axis=0),
                points.cone_friction.take(chosen),
                friction_margin,
            )
            start = len(places)
            self.basis[start : start + len(new)] = made.coefficients
            self.offsets[start : start + len(new)] = made.offsets
            places.update(zip(new, range(start, start + len(new)), strict=True))
            found = [places[key] for key in keys]
        taken = np.array(found, dtype=np.int64)
        basis, offsets = self.basis.take(taken, axis=0), self.offsets.take(taken, axis=0)
        return self._kept(points, friction_margin, ConeRows(points.cone_samples, basis, offsets, FULL, True))

    def _kept(self, points: PointConstraints, friction_margin: float, rows: ConeRows) -> ConeRows:
        """``rows``, kept as the last answer, for ``points`` (the object: no solve changes it)."""
        self.last = (points, friction_margin, rows)
        return rows


FULL = np.ones((3, 3), dtype=bool)  # every entry of a friction cone's G is stored (friction_cones)
FULL.flags.writeable = False
FRICTION_ROWS = ConeRowBank()


def shared_friction(points: PointConstraints, friction_margin: float) -> ConeRows:
    """:func:`~baloco.methods.rows.friction_cones` of ``points``' cones, each cone computed once per its numbers
    (:class:`ConeRowBank`)."""
    return FRICTION_ROWS.rows(points, friction_margin)


SCREEN_TOLERANCE = 1e-7  # [m/s^2, m] a screened row violated by more than this is put back


def screening_margin(
    p: FppscaProblem,
    com: NDArray[np.float64],
    acc: NDArray[np.float64],
    min_normal_distance: float | NDArray[np.float64],
) -> float:
    """Smallest margin of the screened rows at an iterate: a_max - |a_i| [m/s^2] and n . x_i - offset [m]."""
    first = 0 if p.free_start else 1
    x_columns = 3 * p.points.distance_samples[:, None] + np.arange(3, dtype=np.int64)
    a_columns = np.arange(3 * first, acc.size, dtype=np.int64)
    return _screened_margin(p, (com.ravel(), x_columns), (acc.ravel(), a_columns), min_normal_distance)


def _screened_margin(
    p: FppscaProblem,
    positions: tuple[NDArray[np.float64], NDArray[np.int64]],
    accelerations: tuple[NDArray[np.float64], NDArray[np.int64]],
    min_normal_distance: float | NDArray[np.float64],
) -> float:
    """:func:`screening_margin` of the CoM at each normal-distance row and the free accelerations, each given as
    values and the places in them of the rows' (x_i, ``(n, 3)``) and of the accelerations."""
    pc = p.points
    d = min_normal_distance
    distance = np.full(len(pc.distance_offsets), float(d)) if isinstance(d, (int, float)) else np.asarray(d)
    compile_kernels()
    return screened_rows_margin(
        *positions, *accelerations, pc.distance_normals, pc.distance_offsets, distance, p.scenario.max_acceleration
    )


@kernel
def screened_rows_margin(
    x: Floats,
    x_columns: Ints,
    a: Floats,
    a_columns: Ints,
    normals: Floats,
    offsets: Floats,
    distance: Floats,
    max_acceleration: float,
) -> float:  # pragma: no cover - compiled
    """min(a_max - max |a|, min (n . x - offset - d)) over the accelerations at ``a_columns`` of ``a`` and the
    normal-distance rows with CoM at ``x_columns`` ``(n, 3)`` of ``x``, summed as numpy's elementwise form."""
    largest = 0.0
    for i in range(len(a_columns)):
        largest = max(largest, abs(a[a_columns[i]]))
    margin = max_acceleration - largest
    for r in range(len(offsets)):
        c = x_columns[r]
        height = normals[r, 0] * x[c[0]] + normals[r, 1] * x[c[1]] + normals[r, 2] * x[c[2]]
        margin = min(margin, (height - offsets[r]) - distance[r])
    return margin


def screened_violation(
    p: FppscaProblem,
    sub: Subproblem,
    solution: NDArray[np.float64],
    min_normal_distance: float | NDArray[np.float64],
) -> float:
    """Largest violation of the rows ``sub`` left out, on ``solution`` (0 when none was left out)."""
    if not sub.screened:
        return 0.0
    pc, lay = p.points, sub.layout  # the distance rows are on samples 1..K, which have columns
    if sub.screened_columns is None or sub.screened_columns[0] is not pc:
        accelerations = (lay.a if lay.free_start else lay.a[1:]).ravel()
        sub.screened_columns = (pc, lay.x.take(pc.distance_samples, axis=0), accelerations)
    _, x_columns, a_columns = sub.screened_columns
    return max(0.0, -_screened_margin(p, (solution, x_columns), (solution, a_columns), min_normal_distance))


def fill(
    p: FppscaProblem,
    sub: Subproblem,
    facets: list[Facets],
    com: NDArray[np.float64],
    acc: NDArray[np.float64],
    scaling: Literal["facet", "none"],
    gravity_rows: NDArray[np.float64] | None = None,
) -> None:
    """Numbers of the facet cones: restriction (15) about the iterate (``com``, ``acc``); with
    ``gravity_rows`` ``(K+1, 3)``, each sample's facets use its shifted gravity (:mod:`.forces`)."""
    n_f = sub.layout.num_facets
    parts = sub.facet_parts
    if gravity_rows is not None:
        parts = facet_parts(sub.slots, facets, gravity_rows.take(sub.facet_sample, axis=0))
        sub.facet_parts = None
    elif parts is None or not parts.holds(facets):
        parts = sub.facet_parts = shared_parts(sub.slots, facets, p.gravity)
    compile_kernels()
    sub.facet_scale = np.empty(n_f)
    restriction.restricted(
        (parts.offsets, parts.directions, parts.used, parts.linear, parts.constant, parts.plus, parts.minus),
        com.take(sub.facet_sample, axis=0),  # take: a row gather several times faster than indexing
        acc.take(sub.facet_sample, axis=0),
        MIN_FACET_NORM,
        vector_norm(p.gravity),
        scaling == "facet",
        sub.a.data,
        sub.facet_entries,
        sub.b[sub.facet_row0 : sub.facet_row0 + _ROWS_PER_FACET * n_f],
        sub.facet_scale,
    )
    sub.facet_units = parts.units if scaling == "facet" else np.where(parts.used, sub.facet_scale, 0.0)
