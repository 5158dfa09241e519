"""A primal-dual interior-point method for fppsca's SOCP subproblem, on the banded reduced KKT of :mod:`.kkt`.

It solves the same conic QP as Clarabel, with Clarabel's data (min z'Pz/2 +
q'z subject to b - A z in a product of zero, non-negative and second-order
cones) and Clarabel's termination test on the unscaled problem:

- Mehrotra's predictor-corrector (affine step, centring sigma = (mu_aff / mu)^3,
  second-order correction) in the Nesterov-Todd scaling of every cone
  (W s = W^-1 z = lambda; W = beta (2 w w' - J)^(1/2), the non-negative rows
  as cones of dimension 1);
- the cone slacks eliminated (the Newton system in z, y only), the facet slacks
  eliminated per cone and the rest banded per sample (:mod:`.kkt`): O(K) per
  iteration;
- a start from a primal guess (:func:`primal_start`: s = b - A x pushed into
  the cones, z centred on it), the same with the multipliers of another
  subproblem's rows where known (:func:`primal_dual_start`: the previous
  control period's, another layout's), a warm start from the previous
  subproblem's point (its x and y, the slack s = b - A x of the new data and
  its z, both pushed into the interior), or else CVXOPT's least-squares point.

Raises :class:`~baloco.exceptions.SolverError` when it does not converge (an
infeasible subproblem ends there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...exceptions import SolverError
from . import band, cones, kkt

TOLERANCE = 1e-8  # Clarabel's tol_gap_abs, tol_gap_rel and tol_feas
REDUCED_TOLERANCE = 5e-5  # accepted when the iterations stall there (Clarabel's "AlmostSolved")
MAX_ITERATIONS = 50
PRIMAL_MU = 1.0  # of a first point from a primal guess (iterations fpp-walk 9, jump 17, K = 526 12; 0.1: 8, 21, 16)
PRIMAL_MARGIN = 1e-2
STEP_FRACTION = 0.99  # of the longest step to the cones' boundary
WARM_MARGIN = 1e-2  # a warm start's s and z are pushed at least this far into their cones


@dataclass
class Point:
    """A primal-dual point: columns x, equality multipliers y, cone slacks s and multipliers z.

    Attributes:
        s: The cones' slacks as padded blocks ``(c, M)`` (:class:`~.kkt.ConeGroup`).
        z: Their multipliers, the same way.
        iterations: Interior-point iterations that produced it; -1 marks a
            first point to take as it is (:func:`primal_start`).
    """

    x: NDArray[np.float64]
    y: NDArray[np.float64]
    s: NDArray[np.float64]
    z: NDArray[np.float64]
    iterations: int = 0


def jdot(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """u' J v per cone (J = diag(1, -1, ..., -1)), rows ``(c, m)``."""
    return np.asarray(u[:, 0] * v[:, 0] - np.sum(u[:, 1:] * v[:, 1:], axis=1))


def smallest_eigenvalue(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """u_0 - |u_1| per cone: positive exactly inside."""
    return np.asarray(u[:, 0] - np.linalg.norm(u[:, 1:], axis=1))


@dataclass
class ConicData:
    """One conic QP in Clarabel's form with its banded KKT structure.

    Attributes:
        structure: :class:`~.kkt.KktStructure` of the sparsity.
        hessian: P, full (symmetric) ``(n, n)``.
        linear: q.
        constraints: A (csc, sorted indices; the pattern of ``structure``).
        rhs: b.
    """

    structure: kkt.KktStructure
    hessian: sp.csr_matrix
    linear: NDArray[np.float64]
    constraints: sp.csc_matrix
    rhs: NDArray[np.float64]
    csr: tuple[CsrArrays, CsrArrays, CsrArrays] | None = None

    def arrays(self) -> tuple[CsrArrays, CsrArrays, CsrArrays]:
        """P, A_E and A_E' as CSR arrays for the kernels (built once: a subproblem's fill changes neither)."""
        if self.csr is None:
            if self.structure.hessian_csr is None:
                self.structure.hessian_csr = _csr(self.hessian)
            self.csr = (self.structure.hessian_csr, *equality_arrays(self.constraints, self.structure.dims.zero))
        return self.csr


CsrArrays = tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]


def equality_arrays(constraints: sp.csc_matrix, rows: int) -> tuple[CsrArrays, CsrArrays]:
    """The first ``rows`` rows of ``constraints`` (csc, sorted indices) as CSR arrays, and their transpose's.

    The csc entries of those rows, in column order, are the transpose's CSR;
    a stable sort by row gives the rows' own.
    """
    n = constraints.shape[1]
    indices = constraints.indices.astype(np.int64)
    columns = np.repeat(np.arange(n, dtype=np.int64), np.diff(constraints.indptr))
    kept = indices < rows
    row, column, value = indices[kept], columns[kept], np.asarray(constraints.data[kept], dtype=np.float64)
    order = np.argsort(row, kind="stable")
    return (_pointers(row, rows), column[order], value[order]), (_pointers(column, n), row, value)


def _pointers(major: NDArray[np.int64], count: int) -> NDArray[np.int64]:
    """CSR/CSC pointers of entries with these major indices (0..count-1), stored in major order."""
    return np.concatenate([[0], np.cumsum(np.bincount(major, minlength=count))]).astype(np.int64)


def _csr(matrix: sp.csr_matrix) -> CsrArrays:
    return matrix.indptr.astype(np.int64), matrix.indices.astype(np.int64), np.asarray(matrix.data, dtype=np.float64)


def _padded(structure: kkt.KktStructure, v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Inequality rows ``(m_I,)`` as the cones' padded ``(c, M)`` blocks (zero in the padding)."""
    return np.concatenate([v, [0.0]])[structure.cones.rows]


def _flat(structure: kkt.KktStructure, blocks: NDArray[np.float64]) -> NDArray[np.float64]:
    """The inverse of :func:`_padded`: A-row order, with the equality rows (zero) in front."""
    out = np.zeros(structure.dims.zero + structure.num_inequalities + 1)
    out[structure.dims.zero + structure.cones.rows] = blocks
    return out[:-1]


def _push(u: NDArray[np.float64], margin: float) -> NDArray[np.float64]:
    """Each cone's vector moved along e until its smallest eigenvalue is at least ``margin``."""
    out = u.copy()
    out[:, 0] += np.maximum(margin - smallest_eigenvalue(u), 0.0)
    return out


def _shifted(u: NDArray[np.float64], shift: float) -> NDArray[np.float64]:
    """CVXOPT's shift: u + (1 + shift) e when ``shift`` (minus the smallest eigenvalue) is >= 0."""
    if shift < 0:
        return u
    out = u.copy()
    out[:, 0] += 1.0 + shift
    return out


def _cold_start(data: ConicData) -> Point:
    """CVXOPT's first point: the least-squares x, s = b - A x and z = -s, shifted into the cones."""
    st = data.structure
    m_e = st.dims.zero
    a, b = data.constraints, data.rhs
    count, dim = st.cones.rows.shape
    w = np.zeros((count, dim))
    w[:, 0] = 1.0
    ext = np.concatenate([a.data, [0.0]])
    fac = kkt.factor(st, ext, np.ones(count), w)
    h = _padded(st, b[m_e:])
    x, y = fac.solve(-data.linear + a.T @ _flat(st, h), b[:m_e])
    s = h - _padded(st, (a @ x)[m_e:])
    s = _shifted(s, -float(smallest_eigenvalue(s).min(initial=np.inf)))
    z = _shifted(-s, -float(smallest_eigenvalue(-s).min(initial=np.inf)))
    return Point(x, y, s, z)


def _warm_start(data: ConicData, previous: Point) -> Point:
    """The previous point with s = b - A x of the new data, s and z pushed into the cones."""
    st = data.structure
    m_e = st.dims.zero
    s = _padded(st, data.rhs[m_e:] - (data.constraints @ previous.x)[m_e:])
    scale = math.sqrt(max(cones.dot(previous.s, previous.z) / max(st.dims.degree, 1), 0.0))
    margin = max(WARM_MARGIN, scale)
    return Point(previous.x.copy(), previous.y.copy(), _push(s, margin), _push(previous.z, margin))


def primal_start(data: ConicData, x: NDArray[np.float64], margin: float = PRIMAL_MARGIN) -> Point:
    """A first point from a primal guess ``x``: s = b - A x pushed into the cones, z = mu s^-1 (centred).

    s^-1 = J s / (s'Js) per cone, so that s o z = mu e.
    """
    st = data.structure
    m_e = st.dims.zero
    s = _push(_padded(st, data.rhs[m_e:] - (data.constraints @ x)[m_e:]), margin)
    inverse = s.copy()
    inverse[:, 1:] *= -1.0
    inverse /= jdot(s, s)[:, None]
    return Point(x.copy(), np.zeros(m_e), s, PRIMAL_MU * inverse, iterations=-1)


def primal_dual_start(
    data: ConicData,
    x: NDArray[np.float64],
    multipliers: NDArray[np.float64],
    known: NDArray[np.bool_],
    margin: float = PRIMAL_MARGIN,
) -> Point:
    """A first point from a primal guess ``x`` and multipliers (one per row of A, in its order) where ``known``.

    s as :func:`primal_start`; y and z the known multipliers (else 0), z
    pushed at least ``margin`` into the cones.
    """
    point = primal_start(data, x, margin)
    st = data.structure
    m_e = st.dims.zero
    y = np.where(known[:m_e], multipliers[:m_e], 0.0)
    inside = _padded(st, known[m_e:].astype(float)) > 0.5
    z = np.where(inside, _padded(st, multipliers[m_e:]), 0.0)
    return Point(point.x, y, point.s, _push(z, margin), iterations=-1)


def multipliers(data: ConicData, point: Point) -> NDArray[np.float64]:
    """y and z of ``point`` as one multiplier per row of A, in its order."""
    m_e = data.structure.dims.zero
    return np.concatenate([point.y, _flat(data.structure, point.z)[m_e:]])


def solve(data: ConicData, start: Point | None = None, what: str = "subproblem SOCP") -> Point:
    """The optimum of ``data`` to Clarabel's default tolerances, from ``start`` (warm) or a cold start.

    ``start`` with negative ``iterations`` (:func:`primal_start`) is taken as
    it is; another is a previous solution, pushed into the cones.

    Raises:
        SolverError: when the iterations do not converge (e.g. an infeasible subproblem).
    """
    cones.compile_kernels()
    st, c = data.structure, data.structure.cones
    m_e = st.dims.zero
    a, b, q = data.constraints, data.rhs, data.linear
    ext = np.concatenate([a.data, [0.0]])
    hessian, equality_rows, equality_columns = data.arrays()
    b_e, h = b[:m_e], _padded(st, b[m_e:])
    if start is None:
        point = _cold_start(data)
    elif start.iterations < 0:
        point = start
    else:
        point = _warm_start(data, start)
    x, y, s, z = point.x, point.y, point.s, point.z
    degree = max(st.dims.degree, 1)
    norm_b = _norm(b)
    best: tuple[float, Point] | None = None
    blocks = kkt.ConeBlocks.of(st, ext)
    g_args = (blocks.g, blocks.slack, c.columns, c.slack)
    for iteration in range(MAX_ITERATIONS + 1):
        r_dual, r_eq, r_ineq, stats = band.residuals(
            hessian, equality_rows, equality_columns, *g_args, x, y, s, z, q, b_e, h
        )
        primal_cost, dual_cost = float(stats[0]), float(stats[1])
        gap = abs(primal_cost - dual_cost)
        gap_rel = gap / max(1.0, min(abs(primal_cost), abs(dual_cost)))
        r_primal = max(stats[2], stats[3]) / max(1.0, norm_b + stats[4] + stats[5])
        r_dual_n = stats[9] / max(1.0, stats[6] + stats[7] + stats[8])
        if not (math.isfinite(gap) and math.isfinite(r_primal) and math.isfinite(r_dual_n)):
            break
        worst = max(min(gap, gap_rel), r_primal, r_dual_n)
        if best is None or worst < best[0]:
            best = (worst, Point(x, y, s, z, iteration))
        if worst <= TOLERANCE or iteration == MAX_ITERATIONS:
            break
        beta, w, lam = cones.scaling(s, z)
        if not np.isfinite(beta).all():
            break
        try:
            fac = kkt.factor(st, ext, beta, w, blocks)
        except SolverError:
            break
        mu = cones.dot(s, z) / degree

        def direction(
            r4: NDArray[np.float64],
            fac: kkt.Factor = fac,
            beta: NDArray[np.float64] = beta,
            w: NDArray[np.float64] = w,
            r_dual: NDArray[np.float64] = r_dual,
            r_eq: NDArray[np.float64] = r_eq,
            r_ineq: NDArray[np.float64] = r_ineq,
        ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
            return band.direction(
                *g_args,
                beta,
                w,
                r4,
                r_ineq,
                r_dual,
                r_eq,
                fac.band,
                st.bandwidth,
                st.envelope,
                st.kept,
                st.column_position,
                st.row_position,
                st.border,
                c.slots,
                fac.slack_pivot,
                fac.slack_coupling,
                fac.border_columns,
                fac.border_solved,
                fac.border_inverse,
            )

        dx, dy, ds, dz = direction(-lam)
        alpha = min(1.0, cones.max_step(s, ds), cones.max_step(z, dz))
        mu_affine = cones.dot(s + alpha * ds, z + alpha * dz) / degree
        sigma = min(1.0, max(0.0, mu_affine / mu)) ** 3 if mu > 0 else 0.0
        r4 = cones.corrector(lam, cones.scale(beta, w, ds, 1), cones.scale(beta, w, dz, -1), sigma * mu)
        dx, dy, ds, dz = direction(r4)
        alpha = min(1.0, STEP_FRACTION * min(cones.max_step(s, ds), cones.max_step(z, dz)))
        if not alpha > 1e-10:
            break
        x, y, s, z = x + alpha * dx, y + alpha * dy, s + alpha * ds, z + alpha * dz
    if best is not None and best[0] <= REDUCED_TOLERANCE:
        return best[1]
    raise SolverError(
        "fppsca",
        f"{what}: interior-point method did not converge"
        + ("" if best is None else f" (worst residual {best[0]:.3g} after {best[1].iterations} iterations)"),
    )


def _norm(v: NDArray[np.float64]) -> float:
    return float(np.abs(v).max(initial=0.0))
