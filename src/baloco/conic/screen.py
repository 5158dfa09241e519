"""The cones the interior-point method leaves out of a large problem: those far inside at the start.

On a problem of at least :data:`MIN_CONES` second-order cones, a cone whose
margin (:class:`~.problem.ScreenRule`) at the start's columns is above its
threshold is left out of the interior-point method's problem, with the column
only it holds. Every solution is checked against the cones left out
(:func:`violated`); when one is violated the problem is solved again
(:mod:`.solve`). By convexity nothing changes: the problem left is a
relaxation, and a relaxation's optimum that meets the constraints left out is
an optimum of the whole problem. The cones are chosen at starts that are
solutions of a related problem, and kept while none left out comes close, so
that the solves of one sparsity share one KKT structure and warm-start from
each other; at a first guess only the cones a rule marks (``ScreenRule.first_guess``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .problem import ConeDims, Margin, ScreenRule, SocpProblem

NEW_LAYOUT = 1.5  # the thresholds times this at a sparsity's first solve (from another one's solution: more moves)
STALE = 0.5  # a cone left out whose margin at a later start is below this fraction of its threshold: choose again
MIN_CONES = 2000  # a problem with fewer second-order cones keeps them all (below, a new KKT structure costs more)
TOLERANCE = 1e-7  # a cone left out and violated by more than this (in its margin's units): solve again with all


@dataclass(frozen=True)
class Screen:
    """The rows and columns of a problem the interior-point method keeps, and where their numbers are.

    Attributes:
        left_out: Which second-order cones are left out ``(c,)``, in the order of ``ConeDims.soc``;
            ``None``: none.
        provisional: Whether the next solve chooses again: none chosen yet (at a first guess, after a
            violation) or chosen with the wider margins of a new sparsity.
        rows: The rows kept, in order; ``columns`` likewise.
        entries: Position in the problem's ``constraints.data`` of every entry of the kept matrix
            ``constraints`` (``None`` when it keeps everything: ``constraints`` is then the problem's own).
        hessian: P on the kept columns (upper triangle); ``constraints`` A on the kept rows and columns.
        dims: The kept rows' cones; ``stage`` and ``eliminable`` the kept columns'.
        num_rows: The problem's number of rows; ``num_columns`` its columns.
    """

    left_out: NDArray[np.bool_] | None
    provisional: bool
    rows: NDArray[np.int64]
    columns: NDArray[np.int64]
    entries: NDArray[np.int64] | None
    hessian: sp.csc_matrix
    constraints: sp.csc_matrix
    dims: ConeDims
    stage: NDArray[np.int64]
    eliminable: NDArray[np.bool_]
    num_rows: int
    num_columns: int

    @classmethod
    def of(cls, problem: SocpProblem, left_out: NDArray[np.bool_] | None, provisional: bool = False) -> Screen:
        """The screen of ``problem`` without the second-order cones ``left_out`` (and the columns they alone hold)."""
        a, dims = problem.constraints, problem.dims
        m, n = a.shape
        stage, eliminable = staging(problem)
        if left_out is None or not left_out.any():  # the problem's own matrices, refreshed by its new numbers
            return cls(
                None, provisional, np.arange(m), np.arange(n), None, problem.hessian, a, dims, stage, eliminable, m, n
            )
        assert problem.screen is not None
        _, dim = cones(dims)
        kept_row = np.concatenate([np.ones(dims.zero + dims.nonneg, dtype=bool), ~np.repeat(left_out, dim)])
        kept_column = np.ones(n, dtype=bool)
        column = problem.screen.column
        kept_column[column[left_out & (column >= 0)]] = False
        constraints, entries = _kept_part(a, kept_row, kept_column)
        hessian, _ = _kept_part(problem.hessian, kept_column, kept_column)
        kept_rows, kept_columns = np.flatnonzero(kept_row), np.flatnonzero(kept_column)
        return cls(
            left_out=left_out,
            provisional=provisional,
            rows=kept_rows,
            columns=kept_columns,
            entries=entries,
            hessian=hessian,
            constraints=constraints,
            dims=ConeDims(dims.zero, dims.nonneg, tuple(int(d) for d in dim[~left_out])),
            stage=stage[kept_columns],
            eliminable=eliminable[kept_columns],
            num_rows=m,
            num_columns=n,
        )

    def refreshed(self, problem: SocpProblem) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
        """A and b of the kept rows and columns with ``problem``'s current numbers (``constraints`` updated in
        place)."""
        if self.entries is None:
            return problem.constraints, problem.rhs
        self.constraints.data[:] = problem.constraints.data[self.entries]
        return self.constraints, problem.rhs[self.rows]

    def full(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The problem's columns from the kept ones ``x`` (a column left out is 0: its optimum)."""
        if self.entries is None:
            return x
        out = np.zeros(self.num_columns)
        out[self.columns] = x
        return out

    def full_rows(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """One value per row of the problem from the kept rows' ``values`` (0 on the rows left out: their
        multipliers' optimum)."""
        if self.entries is None:
            return values
        out = np.zeros(self.num_rows)
        out[self.rows] = values
        return out

    def cone_ids(self) -> NDArray[np.int64]:
        """The kept cones (non-negative rows, then second-order cones) as indices among all the problem's."""
        m_n = self.dims.nonneg
        count = len(self.dims.soc) if self.left_out is None else len(self.left_out)
        kept = np.arange(count) if self.left_out is None else np.flatnonzero(~self.left_out)
        return np.concatenate([np.arange(m_n), m_n + kept]).astype(np.int64)


def staging(problem: SocpProblem) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """The stage of every column of ``problem`` and which columns may be eliminated (:mod:`.kkt`)."""
    n = problem.constraints.shape[1]
    stage = np.zeros(n, dtype=np.int64) if problem.stage is None else problem.stage
    eliminable = np.zeros(n, dtype=bool) if problem.eliminable is None else problem.eliminable
    return stage, eliminable


def _kept_part(
    matrix: sp.csc_matrix, kept_row: NDArray[np.bool_], kept_column: NDArray[np.bool_]
) -> tuple[sp.csc_matrix, NDArray[np.int64]]:
    """The rows and columns of ``matrix`` (csc, sorted indices) marked kept, and the position in ``matrix.data``
    of each of its entries."""
    column = np.repeat(np.arange(matrix.shape[1]), np.diff(matrix.indptr))
    entries = np.flatnonzero(kept_row[matrix.indices] & kept_column[column])
    new_row = np.cumsum(kept_row) - 1
    new_column = np.cumsum(kept_column) - 1
    counts = np.bincount(new_column[column[entries]], minlength=int(kept_column.sum()))
    indptr = np.concatenate([[0], np.cumsum(counts)])
    shape = (int(kept_row.sum()), int(kept_column.sum()))
    part = sp.csc_matrix((matrix.data[entries], new_row[matrix.indices[entries]], indptr), shape=shape)
    return part, entries.astype(np.int64)


def cones(dims: ConeDims) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """First row and dimension of every second-order cone of ``dims``."""
    dim = np.array(dims.soc, dtype=np.int64)
    start = dims.zero + dims.nonneg + np.cumsum(dim) - dim
    return start.astype(np.int64), dim


def margins(problem: SocpProblem, rule: ScreenRule, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """How far inside its cone every second-order cone of ``problem`` is at columns ``x`` (:class:`Margin`)."""
    start, dim = cones(problem.dims)
    s = problem.rhs - problem.constraints @ x
    out = np.full(len(dim), -np.inf)
    for size in np.unique(dim):
        eigen = np.flatnonzero((rule.margin == Margin.EIGENVALUE) & (dim == size))
        if len(eigen):
            rows = start[eigen][:, None] + np.arange(size)
            tail = np.sqrt(sum((s[rows[:, m]] ** 2 for m in range(1, size)), np.zeros(len(eigen))))
            out[eigen] = s[rows[:, 0]] - tail
        quadratic = np.flatnonzero((rule.margin == Margin.QUADRATIC) & (dim == size))
        if len(quadratic):
            rows = start[quadratic][:, None] + np.arange(size)
            spare = s[rows[:, 0]] + s[rows[:, size - 1]]
            for m in range(1, size - 1):
                spare = spare - s[rows[:, m]] ** 2
            scale = rule.scale[quadratic]
            out[quadratic] = np.where(scale > 0, spare * scale, np.inf)
    return out


def applies(problem: SocpProblem) -> bool:
    """Whether cones may be left out of ``problem``: it has a rule and at least :data:`MIN_CONES` second-order
    cones."""
    return problem.screen is not None and len(problem.dims.soc) >= MIN_CONES


def chosen(rule: ScreenRule, margin: NDArray[np.float64], factor: float = 1.0) -> NDArray[np.bool_] | None:
    """The second-order cones to leave out at :func:`margins` ``margin`` (of a related problem's solution), the
    thresholds times ``factor``; ``None`` for none far inside."""
    out = margin > factor * rule.threshold
    return out if out.any() else None


def at_first_guess(problem: SocpProblem, rule: ScreenRule, x: NDArray[np.float64]) -> NDArray[np.bool_] | None:
    """The cones to leave out at a first guess ``x``: those of ``rule.first_guess`` further inside than their
    thresholds times :data:`NEW_LAYOUT` (``None`` for none)."""
    if rule.first_guess is None or not rule.first_guess.any():
        return None
    margin = np.where(rule.first_guess, margins(problem, rule, x), -np.inf)
    return chosen(rule, margin, NEW_LAYOUT)


def fewer(rule: ScreenRule, screen: Screen, margin: NDArray[np.float64]) -> NDArray[np.bool_] | None:
    """The cones ``screen`` left out that are still far inside at :func:`margins` ``margin`` (``None`` for none)."""
    if screen.left_out is None:
        return None
    out = screen.left_out & (margin > rule.threshold)
    return out if out.any() else None


def stale(rule: ScreenRule, screen: Screen, margin: NDArray[np.float64]) -> bool:
    """Whether a cone ``screen`` left out has come within :data:`STALE` of its threshold at :func:`margins`
    ``margin``."""
    if screen.left_out is None:
        return False
    return bool((margin < STALE * rule.threshold)[screen.left_out].any())


def violated(screen: Screen, margin: NDArray[np.float64]) -> bool:
    """Whether a cone ``screen`` left out is violated by more than :data:`TOLERANCE` at :func:`margins`
    ``margin``."""
    if screen.left_out is None:
        return False
    return bool((margin[screen.left_out] < -TOLERANCE).any())
