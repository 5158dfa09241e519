"""The cones the interior-point method leaves out of a large subproblem: those far inside at the iterate.

On a subproblem of at least :data:`MIN_CONES` second-order cones, a facet cone
whose restricted constraint (eq. 15) holds with more than :data:`FACET_MARGIN`
|g| to spare at the iterate, and a friction cone whose CoM is more than
:data:`FRICTION_MARGIN` inside it, are left out of the interior-point method's
problem with the facet's slack column; so is a facet slot no facet fills (its
cone only says s_k >= 0). Every solution is checked against the cones left out
(:func:`violated`); when one is violated the subproblem is solved again
(:func:`.backends.solve`). By convexity nothing changes: the problem left is a
relaxation, and a relaxation's optimum that meets the constraints left out is
the optimum of the whole problem (unique: the objective is strictly convex).
The cones are chosen at iterates that are solutions, not at the first guess,
and kept while none left out comes close, so that the subproblems of a layout
share one KKT structure and warm-start from each other (docs/fppsca.md)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from . import kkt
from .rows import ROW_FAMILIES
from .socp import Subproblem

FACET_MARGIN = 0.2  # [fraction of |g|] a facet cone further inside at the iterate is left out
FRICTION_MARGIN = 0.05  # [m] a friction cone whose CoM is further inside at the iterate is left out
NEW_LAYOUT = 1.5  # the margins times this at a layout's first solve (from another layout's solution: more moves)
STALE = 0.5  # a cone left out whose margin at a later iterate is below this fraction of the above: choose again
MIN_CONES = 2000  # a subproblem with fewer second-order cones keeps them all (below, a new KKT structure costs more)
TOLERANCE = 1e-7  # [fraction of |g|, m] a cone left out and violated by more than this: solve again with all

_FACETS = ROW_FAMILIES.index("facets")
_FRICTION = ROW_FAMILIES.index("friction")


@dataclass(frozen=True)
class Screen:
    """The rows and columns of a subproblem the interior-point method keeps, and where their numbers are.

    Attributes:
        left_out: Which second-order cones are left out ``(c,)``, in the order of ``Subproblem.dims.soc``;
            ``None``: none.
        provisional: Whether the next solve chooses again: none chosen yet (at a first guess, after a
            violation) or chosen with the wider margins of a new layout.
        rows: The rows kept, in order; ``columns`` likewise.
        entries: Position in the subproblem's ``a.data`` of every entry of the kept matrix ``constraints``
            (``None`` when it keeps everything: ``constraints`` is then the subproblem's ``a`` itself).
        hessian: P on the kept columns (upper triangle); ``constraints`` A on the kept rows and columns.
        dims: The kept rows' cones; ``stage`` and ``slack`` the kept columns' (:func:`stages`).
        row_keys: The kept rows' names (:mod:`.rows`).
        num_columns: The subproblem's number of columns.
    """

    left_out: NDArray[np.bool_] | None
    provisional: bool
    rows: NDArray[np.int64]
    columns: NDArray[np.int64]
    entries: NDArray[np.int64] | None
    hessian: sp.csc_matrix
    constraints: sp.csc_matrix
    dims: kkt.ConeDims
    stage: NDArray[np.int64]
    slack: NDArray[np.bool_]
    row_keys: NDArray[np.int64]
    num_columns: int

    @classmethod
    def of(cls, sub: Subproblem, left_out: NDArray[np.bool_] | None, provisional: bool = False) -> Screen:
        """The screen of ``sub`` without the second-order cones ``left_out`` (and their facets' slack columns)."""
        stage, slack = stages(sub)
        if left_out is None or not left_out.any():  # the subproblem's own matrices, refreshed by its fill
            every_row, every_column = np.arange(sub.a.shape[0]), np.arange(sub.layout.size)
            return cls(
                None, provisional, every_row, every_column, None, sub.p, sub.a, sub.dims, stage, slack,
                sub.row_keys, sub.layout.size,
            )  # fmt: skip
        _, dim = _cones(sub)
        m_e, m_n = sub.dims.zero, sub.dims.nonneg
        kept_row = np.concatenate([np.ones(m_e + m_n, dtype=bool), ~np.repeat(left_out, dim)])
        kept_column = np.ones(sub.layout.size, dtype=bool)
        kept_column[sub.layout.s[left_out[_facet_cones(sub)]]] = False
        constraints, entries = _kept_part(sub.a, kept_row, kept_column)
        hessian, _ = _kept_part(sub.p, kept_column, kept_column)
        kept_rows, kept_columns = np.flatnonzero(kept_row), np.flatnonzero(kept_column)
        return cls(
            left_out=left_out,
            provisional=provisional,
            rows=kept_rows,
            columns=kept_columns,
            entries=entries,
            hessian=hessian,
            constraints=constraints,
            dims=kkt.ConeDims(m_e, m_n, tuple(int(d) for d in dim[~left_out])),
            stage=stage[kept_columns],
            slack=slack[kept_columns],
            row_keys=sub.row_keys[kept_rows],
            num_columns=sub.layout.size,
        )

    def refreshed(self, sub: Subproblem) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
        """A and b of the kept rows and columns with ``sub``'s current numbers (``constraints`` updated in place)."""
        if self.entries is None:
            return sub.a, sub.b
        self.constraints.data[:] = sub.a.data[self.entries]
        return self.constraints, sub.b[self.rows]

    def full(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The subproblem's columns from the kept ones ``x`` (a facet slack left out is 0: its optimum)."""
        if self.entries is None:
            return x
        out = np.zeros(self.num_columns)
        out[self.columns] = x
        return out


def stages(sub: Subproblem) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """The sample of every column of ``sub`` and which columns are facet slacks (:mod:`.kkt`'s stages)."""
    lay = sub.layout
    slack = np.zeros(lay.size, dtype=bool)
    slack[lay.s] = True
    slack[lay.start_s] = True
    return lay.sample, slack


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


def _cones(sub: Subproblem) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """First row and dimension of every second-order cone of ``sub``."""
    dim = np.array(sub.dims.soc, dtype=np.int64)
    start = sub.dims.zero + sub.dims.nonneg + np.cumsum(dim) - dim
    return start.astype(np.int64), dim


def _facet_cones(sub: Subproblem) -> NDArray[np.bool_]:
    """Which second-order cones are facet cones (the last ``num_facets``, in slot order)."""
    facet = np.zeros(len(sub.dims.soc), dtype=bool)
    facet[len(facet) - sub.layout.num_facets :] = True
    return facet


def margins(sub: Subproblem, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """How far inside its cone every second-order cone of ``sub`` is at columns ``x``.

    A facet cone: its restricted constraint's spare, t - |w|^2 for the cone
    ((t + 1) / 2, w, (t - 1) / 2), as a fraction of |g| (+inf in an unused
    slot); a friction cone: s_0 - |s_1| [m]; any other: -inf (never left out).
    """
    start, dim = _cones(sub)
    s = sub.b - sub.a @ x
    out = np.full(len(dim), -np.inf)
    friction = sub.row_keys[start, 0] == _FRICTION if len(start) else np.zeros(0, dtype=bool)
    rows = start[friction][:, None] + np.arange(3)
    tail = np.sqrt(s[rows[:, 1]] ** 2 + s[rows[:, 2]] ** 2)
    out[friction] = s[rows[:, 0]] - tail
    n_f = sub.layout.num_facets
    if n_f:
        f = s[sub.facet_row0 : sub.facet_row0 + 4 * n_f].reshape(n_f, 4)
        spare = (f[:, 0] + f[:, 3] - f[:, 1] ** 2 - f[:, 2] ** 2) * sub.facet_units
        out[_facet_cones(sub)] = np.where(sub.facet_units > 0, spare, np.inf)
    return out


def _thresholds(sub: Subproblem) -> NDArray[np.float64]:
    """:data:`FACET_MARGIN` on facet cones, :data:`FRICTION_MARGIN` on the others (which :func:`margins` bounds)."""
    start, _ = _cones(sub)
    facets = sub.row_keys[start, 0] == _FACETS if len(start) else np.zeros(0, dtype=bool)
    return np.where(facets, FACET_MARGIN, FRICTION_MARGIN)


def applies(sub: Subproblem) -> bool:
    """Whether cones may be left out of ``sub``: it has at least :data:`MIN_CONES` second-order cones."""
    return len(sub.dims.soc) >= MIN_CONES


def chosen(sub: Subproblem, margin: NDArray[np.float64], factor: float = 1.0) -> NDArray[np.bool_] | None:
    """The second-order cones to leave out at :func:`margins` ``margin`` (of a previous subproblem's solution),
    the thresholds times ``factor``; ``None`` for none far inside."""
    out = margin > factor * _thresholds(sub)
    return out if out.any() else None


def fewer(sub: Subproblem, screen: Screen, margin: NDArray[np.float64]) -> NDArray[np.bool_] | None:
    """The cones ``screen`` left out that are still far inside at :func:`margins` ``margin`` (``None`` for none)."""
    if screen.left_out is None:
        return None
    out = screen.left_out & (margin > _thresholds(sub))
    return out if out.any() else None


def stale(sub: Subproblem, screen: Screen, margin: NDArray[np.float64]) -> bool:
    """Whether a cone ``screen`` left out has come within :data:`STALE` of its threshold at :func:`margins`
    ``margin``."""
    if screen.left_out is None:
        return False
    return bool((margin < STALE * _thresholds(sub))[screen.left_out].any())


def violated(screen: Screen, margin: NDArray[np.float64]) -> bool:
    """Whether a cone ``screen`` left out is violated by more than :data:`TOLERANCE` at :func:`margins`
    ``margin``."""
    if screen.left_out is None:
        return False
    return bool((margin[screen.left_out] < -TOLERANCE).any())


def cone_ids(sub: Subproblem, screen: Screen) -> NDArray[np.int64]:
    """The kept cones (non-negative rows, then second-order cones) as indices among all of ``sub``'s, in order."""
    m_n, count = sub.dims.nonneg, len(sub.dims.soc)
    kept = np.arange(count) if screen.left_out is None else np.flatnonzero(~screen.left_out)
    return np.concatenate([np.arange(m_n), m_n + kept]).astype(np.int64)
