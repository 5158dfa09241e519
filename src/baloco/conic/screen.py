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
from numpy.typing import NDArray

from .compiled import Floats, Ints, compile_kernels, kernel
from .problem import ConeDims, ScreenRule, SocpProblem

NEW_LAYOUT = 1.5  # the thresholds times this at a sparsity's first solve (from another one's solution: more moves)
STALE = 0.5  # a cone left out whose margin at a later start is below this fraction of its threshold: choose again
MIN_CONES = 2000  # a problem with fewer second-order cones keeps them all (below, a new KKT structure costs more)
TOLERANCE = 1e-7  # a cone left out and violated by more than this (in its margin's units): solve again with all


@dataclass(frozen=True)
class Screen:
    """The cones of a problem the interior-point method keeps and the columns it leaves out with the others.

    The interior-point method keeps the whole problem's KKT structure and runs over the kept cones only
    (:func:`.kkt.subset`); a column left out is fixed at 0 (its optimum): eliminated with its
    cone, it takes no step.

    Attributes:
        left_out: Which second-order cones are left out ``(c,)``, in the order of ``ConeDims.soc``;
            ``None``: none.
        provisional: Whether the next solve chooses again: none chosen yet (at a first guess, after a
            violation) or chosen with the wider margins of a new sparsity.
        dims: The kept rows' cones; ``whole`` the problem's.
        cones: The kept cones (non-negative rows, then second-order cones) as indices among all the problem's.
        columns_out: The columns left out with their cones.
        num_rows: The problem's number of rows; ``num_columns`` its columns.
    """

    left_out: NDArray[np.bool_] | None
    provisional: bool
    dims: ConeDims
    whole: ConeDims
    cones: NDArray[np.int64]
    columns_out: NDArray[np.int64]
    num_rows: int
    num_columns: int

    @classmethod
    def of(cls, problem: SocpProblem, left_out: NDArray[np.bool_] | None, provisional: bool = False) -> Screen:
        """The screen of ``problem`` without the second-order cones ``left_out`` (and the columns they alone hold)."""
        dims = problem.dims
        m, n = problem.constraints.shape
        count = dims.nonneg + len(dims.soc)
        if left_out is None or not left_out.any():
            return cls(
                None, provisional, dims, dims, np.arange(count, dtype=np.int64), np.zeros(0, dtype=np.int64), m, n
            )
        assert problem.screen is not None
        column = problem.screen.column
        kept = np.flatnonzero(~left_out)
        soc = dims.soc_dims
        return cls(
            left_out=left_out,
            provisional=provisional,
            dims=ConeDims(dims.zero, dims.nonneg, tuple(soc[kept].tolist())),
            whole=dims,
            cones=np.concatenate([np.arange(dims.nonneg), dims.nonneg + kept]).astype(np.int64),
            columns_out=column[left_out & (column >= 0)].astype(np.int64),
            num_rows=m,
            num_columns=n,
        )

    @property
    def rows(self) -> NDArray[np.int64]:
        """The rows kept, in order: the equalities, the non-negative rows and the kept cones' rows."""
        if self.left_out is None:
            return np.arange(self.num_rows, dtype=np.int64)
        start, dim = cones(self.whole)
        kept = ~self.left_out
        head = [np.arange(self.dims.zero + self.dims.nonneg, dtype=np.int64)]
        return np.concatenate(head + [np.arange(r, r + d) for r, d in zip(start[kept], dim[kept], strict=True)])

    @property
    def columns(self) -> NDArray[np.int64]:
        """The columns kept, in order."""
        kept = np.ones(self.num_columns, dtype=bool)
        kept[self.columns_out] = False
        return np.flatnonzero(kept)


def staging(problem: SocpProblem) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """The stage of every column of ``problem`` and which columns may be eliminated (:mod:`.kkt`)."""
    n = problem.constraints.shape[1]
    stage = np.zeros(n, dtype=np.int64) if problem.stage is None else problem.stage
    eliminable = np.zeros(n, dtype=bool) if problem.eliminable is None else problem.eliminable
    return stage, eliminable


def cones(dims: ConeDims) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """First row and dimension of every second-order cone of ``dims``."""
    return dims.soc_starts, dims.soc_dims


def margins(problem: SocpProblem, rule: ScreenRule, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """How far inside its cone every second-order cone of ``problem`` is at columns ``x`` (:class:`Margin`)."""
    start, dim = cones(problem.dims)
    s = np.asarray(problem.rhs - problem.constraints @ x, dtype=np.float64)
    compile_kernels()
    return cone_margins(s, start, dim, rule.margin, rule.scale)


@kernel
def cone_margins(s: Floats, start: Ints, dim: Ints, kind: Ints, scale: Floats) -> Floats:  # pragma: no cover - compiled
    """:func:`margins` of the slacks ``s`` (every row) of the cones at rows ``start`` of dimensions ``dim``."""
    out = np.full(len(dim), -np.inf)
    for c in range(len(dim)):
        r, size = start[c], dim[c]
        if kind[c] == 1:  # Margin.EIGENVALUE
            tail = 0.0
            for m in range(1, size):
                tail += s[r + m] ** 2
            out[c] = s[r] - np.sqrt(tail)
        elif kind[c] == 2:  # Margin.QUADRATIC
            spare = s[r] + s[r + size - 1]
            for m in range(1, size - 1):
                spare = spare - s[r + m] ** 2
            out[c] = spare * scale[c] if scale[c] > 0 else np.inf
    return out


def applies(problem: SocpProblem) -> bool:
    """Whether cones may be left out of ``problem``: it has a rule and :func:`may_leave_out` holds."""
    return problem.screen is not None and may_leave_out(problem.dims)


def may_leave_out(dims: ConeDims) -> bool:
    """Whether cones may be left out of a problem of cones ``dims`` with a rule: it has at least
    :data:`MIN_CONES` second-order cones (a smaller problem's rule is never read)."""
    return len(dims.soc) >= MIN_CONES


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
