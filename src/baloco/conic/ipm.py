"""A primal-dual interior-point method for a staged conic QP, on the banded reduced KKT of :mod:`.kkt`.

It solves the same conic QP as Clarabel, with Clarabel's data (min z'Pz/2 +
q'z subject to b - A z in a product of zero, non-negative and second-order
cones) and Clarabel's termination test on the unscaled problem:

- Mehrotra's predictor-corrector (affine step, centring sigma = (mu_aff / mu)^3,
  second-order correction) in the Nesterov-Todd scaling of every cone
  (W s = W^-1 z = lambda; W = beta (2 w w' - J)^(1/2), the non-negative rows
  as cones of dimension 1);
- the cone slacks eliminated (the Newton system in z, y only), the columns only
  one cone holds eliminated and the rest banded per stage (:mod:`.kkt`): O(stages) per
  iteration, the whole loop one compiled call (:func:`.newton.iterate`);
- a start from a primal guess (:func:`primal_start`: s = b - A x pushed into
  the cones, z centred on it), the same with multipliers where known
  (:func:`primal_dual_start`, e.g. those of a related problem), a warm start
  from a previous point of the same structure (its x and y, the slack
  s = b - A x of the new data and its z, both pushed into the interior), or
  else CVXOPT's least-squares point.

Raises :class:`~baloco.exceptions.SolverError` when it does not converge (an
infeasible problem ends there).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..exceptions import SolverError
from . import cones, kkt, newton
from .arrays import ConeBlocks, Csr, EqualityPattern, IpmSettings
from .compiled import compile_kernels

TOLERANCE = 1e-8  # Clarabel's tol_gap_abs, tol_gap_rel and tol_feas
REDUCED_TOLERANCE = 5e-5  # accepted when the iterations stall there (Clarabel's "AlmostSolved")
MAX_ITERATIONS = 50
PRIMAL_MU = 1.0  # of a first point from a primal guess (iterations fpp-walk 9, jump 17, K = 526 12; 0.1: 8, 21, 16)
NEAR_MU = 0.5  # of one from a related solution's columns (K = 1995's second layout: 6 it., 10 from its multipliers)
PRIMAL_MARGIN = 1e-2
STEP_FRACTION = 0.99  # of the longest step to the cones' boundary
WARM_MARGIN = 1e-2  # a warm start's s and z are pushed at least this far into their cones
_ZERO = np.zeros(1)  # the padding's value, appended (never written)
SETTINGS = IpmSettings(
    MAX_ITERATIONS, TOLERANCE, STEP_FRACTION, correctors=2, trigger=0.9, lengthening=0.3, spread=10.0
)  # Gondzio's correctors: at most 2 per iteration, below a step of 0.9, trial step + 0.3, band 10
# (0.9, not 0.8: the long walks' steps of 0.85-0.9 lengthen to 0.92-0.98; K = 1995's call 27 -> 24 iterations)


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
    residual: float = 0.0  # the worst of Clarabel's termination measures at the point
    objective: float = math.nan  # x'Px/2 + q'x at the point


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
        structure: :class:`~.kkt.KktStructure` of the sparsity (and of P, whose values it holds).
        linear: q.
        constraints: A (csc, sorted indices; the pattern of ``structure``).
        rhs: b.
    """

    structure: kkt.KktStructure
    linear: NDArray[np.float64]
    constraints: sp.csc_matrix
    rhs: NDArray[np.float64]
    csr: tuple[Csr, Csr, Csr] | None = None

    def arrays(self) -> tuple[Csr, Csr, Csr]:
        """P, A_E and A_E' as CSR arrays for the kernels (built once: new numbers in A change neither)."""
        if self.csr is None:
            st = self.structure
            self.csr = (st.hessian_csr, *equality_arrays(self.constraints, st.equality_pattern))
        return self.csr


def equality_arrays(constraints: sp.csc_matrix, pattern: EqualityPattern) -> tuple[Csr, Csr]:
    """The equality rows of ``constraints`` laid out by ``pattern`` (:func:`.kkt.equality_pattern`) as CSR
    arrays, and their transpose's."""
    data = np.asarray(constraints.data, dtype=np.float64)
    return (
        Csr(pattern.indptr, pattern.columns, data[pattern.entries]),
        Csr(pattern.transposed_indptr, pattern.rows, data[pattern.transposed_entries]),
    )


def _padded(structure: kkt.KktStructure, v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Inequality rows ``(m_I,)`` as the cones' padded ``(c, M)`` blocks (zero in the padding)."""
    return np.concatenate([v, _ZERO])[structure.cones.rows]


def _flat(structure: kkt.KktStructure, blocks: NDArray[np.float64]) -> NDArray[np.float64]:
    """The inverse of :func:`_padded`: A-row order, with the equality rows (zero) in front."""
    out = np.zeros(structure.dims.zero + structure.num_inequalities + 1)
    out[structure.dims.zero + structure.cones.rows] = blocks
    return out[:-1]


def _slack(data: ConicData, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """s = b - A x of the inequality rows as the cones' padded blocks."""
    a, st = data.constraints, data.structure
    compile_kernels()
    return newton.inequality_slack(a.indptr, a.indices, a.data, x, data.rhs, st.dims.zero, st.cones.rows)


def _shifted(u: NDArray[np.float64], shift: float) -> NDArray[np.float64]:
    """CVXOPT's shift: u + (1 + shift) e when ``shift`` (minus the smallest eigenvalue) is >= 0."""
    if shift < 0:
        return u
    out = u.copy()
    out[:, 0] += 1.0 + shift
    return out


def _cold_start(data: ConicData, method: str) -> Point:
    """CVXOPT's first point: the least-squares x, s = b - A x and z = -s, shifted into the cones."""
    st = data.structure
    m_e = st.dims.zero
    a, b = data.constraints, data.rhs
    count, dim = st.cones.rows.shape
    w = np.zeros((count, dim))
    w[:, 0] = 1.0
    ext = np.concatenate([a.data, [0.0]])
    fac = kkt.factor(st, ext, np.ones(count), w, method)
    h = _padded(st, b[m_e:])
    x, y = fac.solve(-data.linear + a.T @ _flat(st, h), b[:m_e])
    s = h - _padded(st, (a @ x)[m_e:])
    s = _shifted(s, -float(smallest_eigenvalue(s).min(initial=np.inf)))
    z = _shifted(-s, -float(smallest_eigenvalue(-s).min(initial=np.inf)))
    return Point(x, y, s, z)


def _warm_start(data: ConicData, previous: Point) -> Point:
    """The previous point with s = b - A x of the new data, s and z pushed into the cones."""
    st = data.structure
    s = _slack(data, previous.x)
    scale = math.sqrt(max(cones.dot(previous.s, previous.z, st.cones.dims) / max(st.dims.degree, 1), 0.0))
    margin = max(WARM_MARGIN, scale)
    return Point(
        previous.x.copy(),
        previous.y.copy(),
        cones.push(s, st.cones.dims, margin),
        cones.push(previous.z, st.cones.dims, margin),
    )


def primal_start(
    data: ConicData, x: NDArray[np.float64], margin: float = PRIMAL_MARGIN, mu: float = PRIMAL_MU
) -> Point:
    """A first point from a primal guess ``x``: s = b - A x pushed into the cones, z = ``mu`` s^-1 (centred).

    s^-1 = J s / (s'Js) per cone, so that s o z = mu e.
    """
    s = _pushed_slack(data, x, margin)
    inverse = s.copy()
    inverse[:, 1:] *= -1.0
    inverse /= jdot(s, s)[:, None]
    return Point(x.copy(), np.zeros(data.structure.dims.zero), s, mu * inverse, iterations=-1)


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
    st = data.structure
    m_e = st.dims.zero
    s = _pushed_slack(data, x, margin)
    y = np.where(known[:m_e], multipliers[:m_e], 0.0)
    inside = np.concatenate([known[m_e:], [False]])[st.cones.rows]
    z = np.where(inside, _padded(st, multipliers[m_e:]), 0.0)
    return Point(x.copy(), y, s, cones.push(z, st.cones.dims, margin), iterations=-1)


def _pushed_slack(data: ConicData, x: NDArray[np.float64], margin: float) -> NDArray[np.float64]:
    """s = b - A x pushed at least ``margin`` into the cones, as their padded blocks."""
    return cones.push(_slack(data, x), data.structure.cones.dims, margin)


def multipliers(data: ConicData, point: Point) -> NDArray[np.float64]:
    """y and z of ``point`` as one multiplier per row of A, in its order."""
    m_e = data.structure.dims.zero
    return np.concatenate([point.y, _flat(data.structure, point.z)[m_e:]])


def solve(data: ConicData, start: Point | None, method: str, what: str, tolerance: float = TOLERANCE) -> Point:
    """The optimum of ``data`` to Clarabel's test at ``tolerance`` (default: Clarabel's default tolerances), from
    ``start`` (warm) or a cold start (:meth:`Prepared.solve` of :func:`prepare`).

    Raises:
        SolverError: when the iterations do not converge (e.g. an infeasible problem), naming ``method`` and
            ``what``.
    """
    return prepare(data).solve(start, method, what, tolerance)


@dataclass(frozen=True)
class Prepared:
    """The numbers of one :class:`ConicData` as the compiled loop takes them (:func:`prepare`), in arrays of its
    own: what the arrays of ``data`` held when it was prepared, whatever they hold later. A solve of them is
    continued by :meth:`resume`, which prepares nothing again.

    Attributes:
        data: The problem prepared (its structure; its arrays as they were then for a first point, read at once).
        matrices: P, A_E and A_E' as CSR arrays (fixed by the sparsity: :meth:`ConicData.arrays`).
        values: A's values with a trailing 0.
        blocks: The cones' blocks of ``values`` (:func:`.kkt.cone_blocks`).
        linear: q.
        rhs: b.
        h: b's inequality rows as the cones' padded blocks.
        norm_b: The largest |b_i| of the rows kept.
    """

    data: ConicData
    matrices: tuple[Csr, Csr, Csr]
    values: NDArray[np.float64]
    blocks: ConeBlocks
    linear: NDArray[np.float64]
    rhs: NDArray[np.float64]
    h: NDArray[np.float64]
    norm_b: float

    def solve(self, start: Point | None, method: str, what: str, tolerance: float = TOLERANCE) -> Point:
        """The optimum to Clarabel's test at ``tolerance`` from ``start``: one with negative ``iterations``
        (:func:`primal_start`) taken as it is, another (a previous solution) pushed into the cones, ``None``: a
        cold start. Call it before the arrays of ``data`` change (the first point reads them).

        Raises:
            SolverError: when the iterations do not converge (e.g. an infeasible problem), naming ``method`` and
                ``what``.
        """
        if start is None:
            point = _cold_start(self.data, method)
        elif start.iterations < 0:
            point = start
        else:
            point = _warm_start(self.data, start)
        return self.resume(point, method, what, tolerance)

    def resume(self, point: Point, method: str, what: str, tolerance: float = TOLERANCE) -> Point:
        """The optimum to Clarabel's test at ``tolerance`` from ``point`` taken as it is (e.g. a solution of these
        numbers to a looser tolerance).

        Raises:
            SolverError: when the iterations do not converge, naming ``method`` and ``what``.
        """
        st = self.data.structure
        m_e = st.dims.zero
        x, y, s, z, iterations, worst, cost = newton.iterate(
            self.matrices,
            self.blocks,
            st.cone_arrays(),
            st.band_arrays(),
            self.values,
            (point.x, point.y, point.s, point.z),
            (self.linear, self.rhs[:m_e], self.h),
            self.norm_b,
            max(st.dims.degree, 1),
            _settings(tolerance),
        )
        best = None if iterations < 0 else (worst, Point(x, y, s, z, iterations, worst, cost))
        if best is not None and best[0] <= max(REDUCED_TOLERANCE, tolerance):
            return best[1]
        raise SolverError(
            method,
            f"{what}: interior-point method did not converge"
            + ("" if best is None else f" (worst residual {best[0]:.3g} after {best[1].iterations} iterations)"),
        )


def prepare(data: ConicData) -> Prepared:
    """``data``'s numbers as the compiled loop takes them, copied."""
    compile_kernels()
    st = data.structure
    m_e = st.dims.zero
    rhs = data.rhs.copy()
    values = np.concatenate([data.constraints.data, _ZERO])
    h = _padded(st, rhs[m_e:])
    norm_b = max(newton.largest(rhs[:m_e]), newton.largest(h.ravel()))  # the rows of the cones kept
    blocks = kkt.cone_blocks(st, values)
    return Prepared(data, data.arrays(), values, blocks, data.linear.copy(), rhs, h, norm_b)


@functools.cache
def _settings(tolerance: float) -> IpmSettings:
    """:data:`SETTINGS` at ``tolerance``."""
    return SETTINGS._replace(tolerance=tolerance)
