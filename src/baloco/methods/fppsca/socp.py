"""The FPP-SCA subproblem as a sparse SOCP: column layout, assembly and numeric fill (solved by :mod:`.backends`).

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
from functools import cached_property
from typing import Any, Literal

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...model import ComLimits
from .. import conic
from . import cones, ipm, kkt, restriction
from .facets import Facets, no_facets
from .pattern import compressed
from .problem import FppscaProblem
from .restriction import FacetParts, facet_parts
from .rows import ROW_FAMILIES, row_keys

MIN_FACET_NORM = 1e-4  # [m^2] floor of |w_k x w_l| in the constraint scale, for a CoM near a facet's edge
_ROWS_PER_FACET = 4


@dataclass
class Layout:
    """Columns of the SOCP: positions and accelerations of samples 1..K, and the facet slacks.

    Sample 0's position and velocity are fixed by the scenario, so they have no
    columns; v and j have none either, since the exact integrator ties x and a
    directly (see :func:`assemble`). The columns are ordered sample by sample
    (x_i, a_i, the slacks of sample i's facets). ``x`` and ``a`` are ``(K+1, 3)`` column indices (-1 in
    row 0), ``s`` one per facet slot, ``sample`` the sample of every column (a slack its facet's). With a
    free start (:func:`Layout.of` with ``start_facets``) sample 0 comes first with a_0 and the slacks
    ``start_s`` of its facets, linear in a_0.
    """

    k: int
    num_facets: int
    x: NDArray[np.int64]
    a: NDArray[np.int64]
    s: NDArray[np.int64]
    start_s: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    sample: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  # of every column

    @classmethod
    def of(cls, slots: NDArray[np.int64], start_facets: int | None = None) -> Layout:
        """The layout of ``slots`` facet slots per sample (``(K+1,)``, none at row 0).

        ``start_facets``: ``None`` for a fixed a_0; else a_0 has columns, followed
        by that many slacks of the facets at x_0.
        """
        k = len(slots) - 1
        head = 0 if start_facets is None else 3 + start_facets
        width = np.concatenate([[head], 6 + slots[1:]])
        start = np.cumsum(width) - width  # first column of each sample
        x = np.full((k + 1, 3), -1, dtype=np.int64)
        a = np.full((k + 1, 3), -1, dtype=np.int64)
        x[1:] = start[1:, None] + np.arange(3)
        a[1:] = start[1:, None] + 3 + np.arange(3)
        start_s = np.zeros(0, dtype=np.int64)
        if start_facets is not None:
            a[0] = np.arange(3)
            start_s = 3 + np.arange(start_facets, dtype=np.int64)
        sample = np.repeat(np.arange(k + 1), slots)
        within = np.arange(len(sample)) - (np.cumsum(slots) - slots)[sample]
        return cls(k, len(sample), x, a, start[sample] + 6 + within, start_s, np.repeat(np.arange(k + 1), width))

    @cached_property
    def free_start(self) -> bool:
        """Whether a_0 is a decision (has columns)."""
        return bool(self.a[0, 0] >= 0)

    @cached_property
    def size(self) -> int:
        """Number of columns."""
        return 6 * self.k + self.num_facets + (3 + len(self.start_s) if self.free_start else 0)

    def start_acceleration(self, solution: NDArray[np.float64], fixed: NDArray[np.float64]) -> NDArray[np.float64]:
        """a_0 of a solution: its columns with a free start, else ``fixed``."""
        return np.asarray(solution[self.a[0]]) if self.free_start else fixed

    def jerk(
        self, solution: NDArray[np.float64], initial_acceleration: NDArray[np.float64], dt: float
    ) -> NDArray[np.float64]:
        """The jerks ``(K, 3)`` of a solution: j_i = (a_{i+1} - a_i) / dt (a_0 from the solution if free)."""
        first = self.start_acceleration(solution, initial_acceleration)
        acc = np.vstack([first[None, :], solution[self.a[1:]]])
        return np.asarray(np.diff(acc, axis=0) / dt)

    def slacks(self, solution: NDArray[np.float64]) -> NDArray[np.float64]:
        """The facet slacks of a solution, clipped at 0."""
        return np.clip(solution[self.s], 0.0, None)

    def start_slacks(self, solution: NDArray[np.float64]) -> NDArray[np.float64]:
        """The slacks of the facets at x_0 (free start), clipped at 0."""
        return np.clip(solution[self.start_s], 0.0, None)


@dataclass
class Subproblem:
    """Clarabel data of one facet layout; only numbers change between subproblems.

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
    cones: list[Any]
    facet_entries: NDArray[np.int64]  # positions in a.data of the facet blocks, (F, 26)
    facet_row0: int
    facet_scale: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    solver: Any = None
    screened: bool = False  # the |a| <= a_max and normal-distance rows are left out
    dims: kkt.ConeDims = field(default_factory=lambda: kkt.ConeDims(0, 0, ()))
    backend: Literal["ipm", "clarabel"] = "ipm"
    conic: ipm.ConicData | None = None  # the interior-point method's data, built on the first solve
    point: ipm.Point | None = None  # its last solution, the next solve's warm start
    iterations: int = 0  # interior-point iterations of the last solve (either backend)
    facet_parts: FacetParts | None = None  # the iterate-free numbers of the last fill's facets
    row_keys: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))  # (m, 3)

    def release(self) -> None:
        """Drop the solvers' data (Clarabel's object, the interior-point structure and point) of this layout."""
        self.solver = None
        self.conic = None
        self.point = None


def limit_rows(p: FppscaProblem, com_limits: ComLimits) -> conic.ConeRows:
    """The linear CoM limits A_i x_i <= b_i of the free samples 1..K, one non-negative row each.

    Raises:
        OptionError: when ``com_limits`` has not one constraint per sample.
    """
    com_limits.check_samples(p.num_intervals + 1)
    return conic.linear_rows(*com_limits.stacked(first=1))


def final_state_rows(
    p: FppscaProblem, lay: Layout
) -> list[tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]]:
    """Equalities v_K = vf and a_K = af when the scenario requires them: (rows from 0, columns, values, rhs).

    With a piecewise-linear acceleration, v_K = v_0 + dt (a_0 / 2 + a_1 + ... + a_{K-1} + a_K / 2).
    """
    out = []
    k, dt = p.num_intervals, p.scenario.dt
    axes = np.arange(3)
    if p.scenario.final_velocity is not None:
        weights = np.full(k + 1, dt)
        weights[0] = weights[k] = dt / 2
        first = 0 if lay.free_start else 1
        samples = np.arange(first, k + 1)
        rows = np.repeat(axes, len(samples))
        cols = lay.a[samples].T.ravel()
        vals = np.tile(weights[samples], 3)
        target = p.scenario.final_velocity - p.initial_state[1]
        if not lay.free_start:
            target = target - weights[0] * p.initial_state[2]
        out.append((rows, cols, vals, target))
    if p.scenario.final_acceleration is not None:
        out.append((axes, lay.a[k], np.ones(3), p.scenario.final_acceleration.copy()))
    return out


def assemble(
    p: FppscaProblem,
    slots: NDArray[np.int64],
    friction_margin: float,
    min_normal_distance: float | NDArray[np.float64],
    start: Facets | None = None,
    screened: bool = False,
    com_limits: ComLimits | None = None,
    backend: Literal["ipm", "clarabel"] = "ipm",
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
    k = p.num_intervals
    if p.free_start and start is None:
        start = no_facets()
    lay = Layout.of(slots, start.size if p.free_start and start is not None else None)
    rows: list[NDArray[np.int64]] = []
    cols: list[NDArray[np.int64]] = []
    vals: list[NDArray[np.float64]] = []
    rhs: list[NDArray[np.float64]] = []
    row = 0
    family: list[NDArray[np.int64]] = []  # the family (ROW_FAMILIES) of every row

    def grow(count: int, name: str) -> None:
        nonlocal row
        family.append(np.full(count, ROW_FAMILIES.index(name), dtype=np.int64))
        row += count

    def add(r: NDArray[np.int64], c: NDArray[np.int64], v: NDArray[np.float64] | float) -> None:
        r, c = np.asarray(r, dtype=np.int64), np.asarray(c, dtype=np.int64)
        if r.shape != c.shape:
            r, c = np.broadcast_arrays(r, c)
        rows.append(r.ravel())
        cols.append(c.ravel())
        vals.append(np.full(r.size, v) if isinstance(v, float) else np.asarray(v, dtype=float).ravel())

    def add_rows(rows_of: conic.ConeRows, name: str) -> None:
        r, c, v = rows_of.entries(lay.x[rows_of.samples])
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
    distance = conic.normal_rows(pc.distance_samples, pc.distance_normals, pc.distance_offsets + min_normal_distance)
    if not screened:
        add_rows(distance, "distance")
    if com_limits is not None:
        add_rows(limit_rows(p, com_limits), "limits")
    nonneg_rows = row - zero_rows
    # Second-order cones: friction (3 rows per point with a finite coefficient), the optional reach limits.
    friction = conic.friction_cones(pc.cone_samples, pc.cone_points, pc.cone_normals, pc.cone_friction, friction_margin)
    add_rows(friction, "friction")
    reach = conic.reach_rows(pc.reach_samples, pc.reach_centers, pc.reach_radii)
    add_rows(reach, "reach")
    # Second-order cones of the facets: 4 rows per facet, data filled per subproblem.
    facet_row0 = row
    facet_sample = np.repeat(np.arange(k + 1), slots)
    n_f = lay.num_facets
    block = np.concatenate([lay.x[facet_sample], lay.a[facet_sample]], axis=1)
    slack_col = lay.s[:, None]
    facet_cols = np.concatenate([block, slack_col, block, block, block, slack_col], axis=1)  # (F, 26)
    facet_rows = row + _ROWS_PER_FACET * np.arange(n_f)[:, None] + np.repeat([0, 1, 2, 3], [7, 6, 6, 7])[None, :]
    first_facet = sum(len(v) for v in vals)
    add(facet_rows, facet_cols, 1.0)
    rhs.append(np.zeros(_ROWS_PER_FACET * n_f))
    grow(_ROWS_PER_FACET * n_f, "facets")

    all_rows, all_cols = np.concatenate(rows), np.concatenate(cols)
    a, order = compressed(all_rows, all_cols, np.concatenate(vals), (row, lay.size))
    position = np.empty(len(all_rows), dtype=np.int64)
    position[order] = np.arange(len(all_rows))
    facet_entries = position[first_facet : first_facet + 26 * n_f].reshape(n_f, 26)

    cones = conic.zero(zero_rows) + conic.nonnegative(nonneg_rows) + friction.cones() + reach.cones()
    cones += [clarabel.SecondOrderConeT(_ROWS_PER_FACET)] * n_f
    hessian, gradient = objective_terms(p, lay)
    return Subproblem(
        layout=lay,
        slots=slots.copy(),
        facet_sample=facet_sample,
        p=hessian,
        q=gradient,
        a=a,
        b=np.concatenate(rhs),
        cones=cones,
        facet_entries=facet_entries,
        facet_row0=facet_row0,
        screened=screened,
        dims=kkt.ConeDims(
            zero_rows, nonneg_rows, (3,) * friction.num_blocks + (4,) * reach.num_blocks + (_ROWS_PER_FACET,) * n_f
        ),
        backend=backend,
        row_keys=row_keys(np.concatenate(family), all_rows, lay.sample[all_cols]),
    )


SCREEN_TOLERANCE = 1e-7  # [m/s^2, m] a screened row violated by more than this is put back


def screening_margin(
    p: FppscaProblem,
    com: NDArray[np.float64],
    acc: NDArray[np.float64],
    min_normal_distance: float | NDArray[np.float64],
) -> float:
    """Smallest margin of the screened rows at an iterate: a_max - |a_i| [m/s^2] and n . x_i - offset [m]."""
    first = 0 if p.free_start else 1
    return _screened_margin(p, com[p.points.distance_samples], acc[first:], min_normal_distance)


def _screened_margin(
    p: FppscaProblem,
    distance_com: NDArray[np.float64],
    acc: NDArray[np.float64],
    min_normal_distance: float | NDArray[np.float64],
) -> float:
    """:func:`screening_margin` of the CoM at each normal-distance row and the free accelerations."""
    pc = p.points
    margins = [p.scenario.max_acceleration - float(np.max(np.abs(acc), initial=0.0))]
    if len(pc.distance_samples):
        heights = np.einsum("md,md->m", pc.distance_normals, distance_com)
        margins.append(float(np.min(heights - pc.distance_offsets - min_normal_distance)))
    return min(margins)


def screened_violation(
    p: FppscaProblem,
    sub: Subproblem,
    solution: NDArray[np.float64],
    min_normal_distance: float | NDArray[np.float64],
) -> float:
    """Largest violation of the rows ``sub`` left out, on ``solution`` (0 when none was left out)."""
    if not sub.screened:
        return 0.0
    lay = sub.layout  # the distance rows are on samples 1..K, which have columns
    acc = solution[lay.a if lay.free_start else lay.a[1:]]
    return max(0.0, -_screened_margin(p, solution[lay.x[p.points.distance_samples]], acc, min_normal_distance))


def start_facet_rows(
    p: FppscaProblem, lay: Layout, start: Facets
) -> tuple[tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]], NDArray[np.float64]]:
    """Non-negative rows sigma_k n_k . (g - a_0) + s_k >= 0 of the facets at the fixed x_0 (a free start).

    With x_0 fixed the facet normals n_k = e_k + d_k x x_0 are constants, so
    the balance of sample 0 is linear in a_0 and needs no restriction; sigma_k
    = 1 / (|n_k| |g|) makes s_k a fraction of |g|, as ``scaling='facet'`` does
    for the other samples. Returns (rows from 0, columns, values) and the
    right-hand side.
    """
    normals = start.normals(p.initial_state[0])
    sigma = 1.0 / (np.maximum(np.linalg.norm(normals, axis=1), MIN_FACET_NORM) * float(np.linalg.norm(p.gravity)))
    m = start.size
    index = np.arange(m)
    rows = np.concatenate([np.repeat(index, 3), index])
    cols = np.concatenate([np.tile(lay.a[0], m), lay.start_s])
    vals = np.concatenate([(sigma[:, None] * normals).ravel(), np.full(m, -1.0)])
    return (rows, cols, vals), sigma * (normals @ p.gravity)


def dynamics_entries(
    p: FppscaProblem, lay: Layout
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Rows, columns, values and right-hand side of the exact integrator's 3K equalities.

    With a piecewise-linear acceleration (jerk j_i = (a_{i+1} - a_i) / dt)
    the triple integrator is, eliminating v:
    x_1 = x_0 + dt v_0 + dt^2 (a_0/3 + a_1/6) and
    x_{i+2} - 2 x_{i+1} + x_i = dt^2 (a_i + 4 a_{i+1} + a_{i+2}) / 6 for
    i = 0..K-2; the terms of the fixed sample 0 are on the right-hand side
    (a_0's on the left with a free start).
    """
    k, dt = p.num_intervals, p.scenario.dt
    x0, v0, a0 = p.initial_state
    if lay.free_start:
        a0 = np.zeros(3)
    h = dt * dt / 6.0
    axes = np.arange(3)
    rows, cols, vals = [axes, axes], [lay.x[1], lay.a[1]], [np.ones(3), np.full(3, -h)]
    if lay.free_start:
        rows, cols, vals = [*rows, axes], [*cols, lay.a[0]], [*vals, np.full(3, -2.0 * h)]
    rhs = [x0 + dt * v0 + 2.0 * h * a0]
    if k >= 2:
        # Equation 1 + i ties samples i, i+1, i+2 (i = 0..K-2); sample 0 has no columns (but a_0 with a free start).
        equation = np.broadcast_to((3 + 3 * np.arange(k - 1))[:, None, None] + axes, (k - 1, 3, 3))
        sample = np.arange(k - 1)[:, None] + np.arange(3)  # (K-1, 3): samples i, i+1, i+2
        x_cols, a_cols = lay.x[sample], lay.a[sample]  # (K-1, 3 samples, 3 axes)
        x_vals = np.broadcast_to(np.array([1.0, -2.0, 1.0])[None, :, None], x_cols.shape)
        a_vals = np.broadcast_to(np.array([-h, -4.0 * h, -h])[None, :, None], a_cols.shape)
        has_x, has_a = x_cols >= 0, a_cols >= 0
        rows += [equation[has_x], equation[has_a]]
        cols += [x_cols[has_x], a_cols[has_a]]
        vals += [x_vals[has_x], a_vals[has_a]]
        rhs += [-x0 + h * a0, np.zeros(3 * (k - 2))]
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), np.concatenate(rhs)


def dynamics(p: FppscaProblem, lay: Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
    """The exact integrator's equalities as a sparse matrix and right-hand side."""
    rows, cols, vals, rhs = dynamics_entries(p, lay)
    return sp.csc_matrix((vals, (rows, cols)), shape=(len(rhs), lay.size)), rhs


def objective_terms(p: FppscaProblem, lay: Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
    """Upper triangle of P and q with J2 + lambda sum s^2 = z'Pz/2 + q'z + constant.

    Q2 |j_i|^2 = (Q2/dt^2) |a_{i+1} - a_i|^2: a tridiagonal Hessian per axis
    over a_1..a_K (a_0..a_K with a free start, plus the boundary jerk from the
    previous command when the problem has one).
    """
    k = p.num_intervals
    w = p.jerk / (p.scenario.dt * p.scenario.dt)
    a_diag = np.full(k, 4.0 * w)
    a_diag[-1] = 2.0 * w
    rows = [lay.x[1:].ravel(), lay.a[1:].ravel(), lay.s]
    cols = [lay.x[1:].ravel(), lay.a[1:].ravel(), lay.s]
    vals = [
        np.full(3 * k, 2.0 * p.tracking),
        np.repeat(a_diag, 3),
        np.full(lay.num_facets, 2.0 * p.slack),
    ]
    if k >= 2:
        first, second = lay.a[1:-1].ravel(), lay.a[2:].ravel()
        rows.append(np.minimum(first, second))
        cols.append(np.maximum(first, second))
        vals.append(np.full(len(first), -2.0 * w))
    if lay.free_start:
        anchored = p.previous_acceleration is not None  # the jerk from the previous command to a_0
        rows += [lay.a[0], lay.a[0]]
        cols += [lay.a[0], lay.a[1]]
        vals += [np.full(3, (4.0 if anchored else 2.0) * w), np.full(3, -2.0 * w)]
        rows.append(lay.start_s)
        cols.append(lay.start_s)
        vals.append(np.full(len(lay.start_s), 2.0 * p.slack))
    hessian, _ = compressed(np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), (lay.size, lay.size))
    gradient = np.zeros(lay.size)
    gradient[lay.x[1:].ravel()] = -2.0 * p.tracking * p.reference[1:].ravel()
    if not lay.free_start:
        gradient[lay.a[1]] = -2.0 * w * p.initial_state[2]
    elif p.previous_acceleration is not None:
        gradient[lay.a[0]] = -2.0 * w * p.previous_acceleration
    return hessian, gradient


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
    if gravity_rows is not None or parts is None or not parts.holds(facets):
        parts = facet_parts(sub.slots, facets, p.gravity if gravity_rows is None else gravity_rows[sub.facet_sample])
        sub.facet_parts = None if gravity_rows is not None else parts
    cones.compile_kernels()
    sub.facet_scale = np.empty(n_f)
    restriction.restricted(
        (parts.offsets, parts.directions, parts.used, parts.linear, parts.constant, parts.plus, parts.minus),
        com[sub.facet_sample],
        acc[sub.facet_sample],
        MIN_FACET_NORM,
        float(np.linalg.norm(p.gravity)),
        scaling == "facet",
        sub.a.data,
        sub.facet_entries,
        sub.b[sub.facet_row0 : sub.facet_row0 + _ROWS_PER_FACET * n_f],
        sub.facet_scale,
    )
