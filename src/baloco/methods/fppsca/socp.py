"""The FPP-SCA subproblem as a sparse SOCP: column layout, assembly, numeric fill and the Clarabel call.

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
from typing import Any, Literal

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...model import ComLimits
from .. import conic
from .facets import Facets, facet_quadratic
from .problem import NAME, FppscaProblem

MIN_FACET_NORM = 1e-4  # [m^2] floor of |w_k x w_l| in the constraint scale, for a CoM near a facet's edge
_ROWS_PER_FACET = 4


def split_quadratic(a: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Factors of A = A+ + A- for a stack of symmetric blocks ``(n, m, m)``: A+ = F'F, A- = -G'G.

    Eigen-decomposition of each small block; F holds the positive part and G
    the negative part, ``(n, m, m)`` each (rows of zero where an eigenvalue has
    the other sign, so that every block keeps the same shape).
    """
    values, vectors = np.linalg.eigh(a)
    positive = np.sqrt(np.clip(values, 0.0, None))
    negative = np.sqrt(np.clip(-values, 0.0, None))
    vt = np.transpose(vectors, (0, 2, 1))
    return positive[:, :, None] * vt, negative[:, :, None] * vt


@dataclass
class Layout:
    """Columns of the SOCP: positions and accelerations of samples 1..K, and the facet slacks.

    Sample 0 is fixed by the scenario, so it has no columns; v and j have none
    either, since the exact integrator ties x and a directly (see
    :func:`assemble`). The columns are ordered sample by sample
    (x_i, a_i, the slacks of sample i's facets). ``x`` and ``a`` are
    ``(K+1, 3)`` column indices (-1 in row 0), ``s`` one per facet slot.
    """

    k: int
    num_facets: int
    x: NDArray[np.int64]
    a: NDArray[np.int64]
    s: NDArray[np.int64]

    @classmethod
    def of(cls, slots: NDArray[np.int64]) -> Layout:
        """The layout of ``slots`` facet slots per sample (``(K+1,)``, none at row 0)."""
        k = len(slots) - 1
        width = np.concatenate([[0], 6 + slots[1:]])
        start = np.cumsum(width) - width  # first column of each sample (row 0: unused)
        x = np.full((k + 1, 3), -1, dtype=np.int64)
        a = np.full((k + 1, 3), -1, dtype=np.int64)
        x[1:] = start[1:, None] + np.arange(3)
        a[1:] = start[1:, None] + 3 + np.arange(3)
        sample = np.repeat(np.arange(k + 1), slots)
        within = np.arange(len(sample)) - (np.cumsum(slots) - slots)[sample]
        return cls(k, len(sample), x, a, start[sample] + 6 + within)

    @property
    def size(self) -> int:
        """Number of columns."""
        return 6 * self.k + self.num_facets

    def jerk(
        self, solution: NDArray[np.float64], initial_acceleration: NDArray[np.float64], dt: float
    ) -> NDArray[np.float64]:
        """The jerks ``(K, 3)`` of a solution: j_i = (a_{i+1} - a_i) / dt."""
        acc = np.vstack([initial_acceleration[None, :], solution[self.a[1:]]])
        return np.asarray(np.diff(acc, axis=0) / dt)

    def slacks(self, solution: NDArray[np.float64]) -> NDArray[np.float64]:
        """The facet slacks of a solution, clipped at 0."""
        return np.clip(solution[self.s], 0.0, None)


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


def limit_rows(p: FppscaProblem, com_limits: ComLimits) -> conic.ConeRows:
    """The linear CoM limits A_i x_i <= b_i of the free samples 1..K, one non-negative row each.

    Raises:
        OptionError: when ``com_limits`` has not one constraint per sample.
    """
    com_limits.check_samples(p.num_intervals + 1)
    return conic.linear_rows(*com_limits.stacked(first=1))


def assemble(
    p: FppscaProblem,
    slots: NDArray[np.int64],
    friction_margin: float,
    min_normal_distance: float,
    com_limits: ComLimits | None = None,
) -> Subproblem:
    """Sparsity and constant numbers of the subproblem with ``slots`` facets per sample (and ``com_limits``)."""
    k = p.num_intervals
    lay = Layout.of(slots)
    rows: list[NDArray[np.int64]] = []
    cols: list[NDArray[np.int64]] = []
    vals: list[NDArray[np.float64]] = []
    rhs: list[NDArray[np.float64]] = []
    row = 0

    def add(r: NDArray[np.int64], c: NDArray[np.int64], v: NDArray[np.float64] | float) -> None:
        r, c = np.broadcast_arrays(np.asarray(r, dtype=np.int64), np.asarray(c, dtype=np.int64))
        rows.append(r.ravel())
        cols.append(c.ravel())
        vals.append(np.broadcast_to(np.asarray(v, dtype=float), r.shape).ravel())

    def add_rows(family: conic.ConeRows) -> None:
        nonlocal row
        r, c, v = family.entries(lay.x[family.samples])
        add(row + r, c, v)
        rhs.append(family.offsets.ravel())
        row += family.num_rows

    # Zero cone: the dynamics, then a = g in flight.
    dyn_rows, dyn_cols, dyn_vals, dyn_rhs = dynamics_entries(p, lay)
    add(dyn_rows, dyn_cols, dyn_vals)
    rhs.append(dyn_rhs)
    row += len(dyn_rhs)
    flight = np.flatnonzero(p.flight[1:]) + 1
    add(row + 3 * np.arange(len(flight))[:, None] + np.arange(3), lay.a[flight], 1.0)
    rhs.append(np.tile(p.gravity, len(flight)))
    row += 3 * len(flight)
    zero_rows = row
    # Nonnegative cone: |a| <= a_max, normal distance, CoM limits, slacks.
    accel = lay.a[1:].ravel()
    add(row + np.arange(3 * k), accel, 1.0)
    add(row + 3 * k + np.arange(3 * k), accel, -1.0)
    rhs.append(np.full(6 * k, p.scenario.max_acceleration))
    row += 6 * k
    pc = p.points
    distance = conic.normal_rows(pc.distance_samples, pc.distance_normals, pc.distance_offsets + min_normal_distance)
    add_rows(distance)
    if com_limits is not None:
        add_rows(limit_rows(p, com_limits))
    add(row + np.arange(lay.num_facets), lay.s, -1.0)
    rhs.append(np.zeros(lay.num_facets))
    row += lay.num_facets
    nonneg_rows = row - zero_rows
    # Second-order cones: friction (3 rows per point with a finite coefficient), the optional reach limits.
    friction = conic.friction_cones(pc.cone_samples, pc.cone_points, pc.cone_normals, pc.cone_friction, friction_margin)
    add_rows(friction)
    reach = conic.reach_rows(pc.reach_samples, pc.reach_centers, pc.reach_radii)
    add_rows(reach)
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
    row += _ROWS_PER_FACET * n_f

    all_rows, all_cols = np.concatenate(rows), np.concatenate(cols)
    order_key = np.arange(1, len(all_rows) + 1, dtype=float)
    pattern = sp.csc_matrix((order_key, (all_rows, all_cols)), shape=(row, lay.size))
    pattern.sort_indices()
    position = np.empty(len(all_rows), dtype=np.int64)
    position[pattern.data.astype(np.int64) - 1] = np.arange(len(all_rows))
    a = pattern.copy()
    a.data = np.concatenate(vals)[pattern.data.astype(np.int64) - 1]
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
    )


def dynamics_entries(
    p: FppscaProblem, lay: Layout
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Rows, columns, values and right-hand side of the exact integrator's 3K equalities.

    With a piecewise-linear acceleration (jerk j_i = (a_{i+1} - a_i) / dt)
    the triple integrator is, eliminating v:
    x_1 = x_0 + dt v_0 + dt^2 (a_0/3 + a_1/6) and
    x_{i+2} - 2 x_{i+1} + x_i = dt^2 (a_i + 4 a_{i+1} + a_{i+2}) / 6 for
    i = 0..K-2; the terms of the fixed sample 0 are on the right-hand side.
    """
    k, dt = p.num_intervals, p.scenario.dt
    x0, v0, a0 = p.initial_state
    h = dt * dt / 6.0
    axes = np.arange(3)
    rows, cols, vals = [axes, axes], [lay.x[1], lay.a[1]], [np.ones(3), np.full(3, -h)]
    rhs = [x0 + dt * v0 + 2.0 * h * a0]
    if k >= 2:
        equation = 3 + 3 * np.arange(k - 1)[:, None] + axes  # (K-1, 3): samples i, i+1, i+2
        for shift, (cx, ca) in enumerate(((1.0, -h), (-2.0, -4.0 * h), (1.0, -h))):
            i = np.arange(1 if shift == 0 else 0, k - 1)  # sample 0 is fixed
            rows += [equation[i].ravel(), equation[i].ravel()]
            cols += [lay.x[i + shift].ravel(), lay.a[i + shift].ravel()]
            vals += [np.full(3 * len(i), cx), np.full(3 * len(i), ca)]
        rhs += [-x0 + h * a0, np.zeros(3 * (k - 2))]
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), np.concatenate(rhs)


def dynamics(p: FppscaProblem, lay: Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
    """The exact integrator's equalities as a sparse matrix and right-hand side."""
    rows, cols, vals, rhs = dynamics_entries(p, lay)
    return sp.csc_matrix((vals, (rows, cols)), shape=(len(rhs), lay.size)), rhs


def objective_terms(p: FppscaProblem, lay: Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
    """Upper triangle of P and q with J2 + lambda sum s^2 = z'Pz/2 + q'z + constant.

    Q2 |j_i|^2 = (Q2/dt^2) |a_{i+1} - a_i|^2 with a_0 fixed: a tridiagonal
    Hessian per axis over a_1..a_K.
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
    hessian = sp.csc_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(lay.size, lay.size)
    )
    gradient = np.zeros(lay.size)
    gradient[lay.x[1:].ravel()] = -2.0 * p.tracking * p.reference[1:].ravel()
    gradient[lay.a[1]] = -2.0 * w * p.initial_state[2]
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
    e = np.zeros((n_f, 3))
    d = np.zeros((n_f, 3))
    start = np.concatenate([[0], np.cumsum(sub.slots)[:-1]])
    for i, fac in enumerate(facets):
        if fac.size:
            e[start[i] : start[i] + fac.size] = fac.offsets
            d[start[i] : start[i] + fac.size] = fac.directions
    used = np.zeros(n_f, dtype=bool)
    for i, fac in enumerate(facets):
        used[start[i] : start[i] + fac.size] = True
    gnorm = float(np.linalg.norm(p.gravity))
    x_bar, a_bar = com[sub.facet_sample], acc[sub.facet_sample]
    normal_norm = np.linalg.norm(e + np.cross(d, x_bar), axis=1)
    sub.facet_scale = 1.0 / (np.maximum(normal_norm, MIN_FACET_NORM) * gnorm)
    sigma = np.where(used, sub.facet_scale if scaling == "facet" else 1.0, 0.0)
    gravity = p.gravity if gravity_rows is None else gravity_rows[sub.facet_sample]
    quad, lin, const = facet_quadratic(e, d, gravity)
    f_plus, g_minus = split_quadratic(quad)
    # Eigenvalues are -|d|/2 (twice), 0 (twice), +|d|/2 (twice): each part has rank 2.
    f_plus, g_minus = f_plus[:, 4:, :], g_minus[:, :2, :]
    z = np.concatenate([x_bar, a_bar], axis=1)
    gz = np.einsum("fij,fj->fi", g_minus, z)
    c0 = sigma * (const - np.einsum("fi,fi->f", gz, gz))
    c = sigma[:, None] * (2.0 * np.einsum("fij,fi->fj", g_minus, gz) - lin)
    y = np.sqrt(sigma)[:, None, None] * f_plus  # (F, 2, 6)
    half = np.concatenate([-c / 2.0, np.full((n_f, 1), -0.5)], axis=1)
    values = np.concatenate([half, -y[:, 0, :], -y[:, 1, :], half], axis=1)
    sub.a.data[sub.facet_entries] = values
    rows = sub.facet_row0 + _ROWS_PER_FACET * np.arange(n_f)
    sub.b[rows] = (c0 + 1.0) / 2.0
    sub.b[rows + 1] = 0.0
    sub.b[rows + 2] = 0.0
    sub.b[rows + 3] = (c0 - 1.0) / 2.0


def solve(sub: Subproblem) -> NDArray[np.float64]:
    """Solve the subproblem's current numbers.

    The first attempt skips Clarabel's iterative refinement of the KKT
    solves (about 40 % of its time here: the KKT has almost no fill, so
    every pass over it costs as much as the factorisation); the
    termination tolerances are Clarabel's defaults either way. Anything
    but ``Solved`` is solved again from scratch with the default settings
    (refinement on), whose outcome then counts.

    Raises:
        SolverError: when Clarabel does not solve it.
    """
    if sub.solver is None:
        sub.solver = clarabel.DefaultSolver(
            sub.p, sub.q, sub.a, sub.b, sub.cones, conic.settings(updatable=True, fast=True)
        )
    else:
        sub.solver.update(A=sub.a.data, b=sub.b)
    solution = sub.solver.solve()
    if str(solution.status) != "Solved":
        settings = conic.settings(updatable=True)
        solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, settings).solve()
    return conic.solution_of(solution, NAME, "subproblem SOCP")
