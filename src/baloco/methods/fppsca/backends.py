"""The solvers of a subproblem's SOCP: the banded interior-point method (default) or Clarabel.

Both solve the same conic program (:class:`~.socp.Subproblem`'s data) to
Clarabel's default tolerances; the option ``solver`` of
:class:`~.problem.FppscaOptions` chooses (docs/fppsca.md, docs/benchmarks.md).
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...exceptions import SolverError
from ...trajectory import RowMultipliers
from .. import conic
from . import cones, ipm, kkt, rows, screen
from .problem import NAME
from .socp import Subproblem

STRUCTURES: OrderedDict[bytes, tuple[kkt.KktStructure, sp.csr_matrix]] = OrderedDict()
"""The last few small KKT structures built and their full P, by sparsity and P: a controller's windows
repeat a few."""
CACHED_STRUCTURES = 8
CACHED_COLUMNS = 5000  # only structures this small are kept (a window's: 16 MB each at K = 1995 would stay in memory)


def structure_of(kept: screen.Screen) -> tuple[kkt.KktStructure, sp.csr_matrix]:
    """The KKT structure of the kept problem's sparsity (and P, whose values it holds) and P in full (both
    triangles), reused when seen recently."""
    p, a = kept.hessian, kept.constraints
    key = hashlib.blake2b(digest_size=16)
    for part in (a.indptr, a.indices, p.indptr, p.indices, p.data, kept.stage, kept.slack):
        key.update(np.ascontiguousarray(part).tobytes())
    key.update(repr(kept.dims).encode())
    digest = key.digest()
    found = STRUCTURES.get(digest)
    if found is None:
        full = kkt.symmetric(p)
        found = (kkt.KktStructure.of(p, a, kept.dims, kept.stage, kept.slack), full)
        if a.shape[1] <= CACHED_COLUMNS:
            STRUCTURES[digest] = found
        while len(STRUCTURES) > CACHED_STRUCTURES:
            STRUCTURES.popitem(last=False)
    else:
        STRUCTURES.move_to_end(digest)
    return found


def guess(sub: Subproblem, com: NDArray[np.float64], acc: NDArray[np.float64]) -> NDArray[np.float64]:
    """The columns of an iterate: its positions and accelerations, zero slacks."""
    lay = sub.layout
    x = np.zeros(lay.size)
    x[lay.x[1:]] = com[1:]
    x[lay.a[1:]] = acc[1:]
    if lay.free_start:
        x[lay.a[0]] = acc[0]
    return x


def solve(
    sub: Subproblem, first: NDArray[np.float64] | None = None, known: RowMultipliers | None = None
) -> NDArray[np.float64]:
    """Solve the subproblem's current numbers with its backend.

    ``ipm`` (:mod:`.ipm`): the banded interior-point method, warm-started from
    the previous solve of the same subproblem layout (else from the primal
    guess ``first``, the iterate's columns, with the multipliers ``known``
    of the rows they name, e.g. another layout's or the previous control
    period's: :func:`.ipm.primal_dual_start`); when it fails (or the
    layout is not local in the samples) Clarabel with its default settings
    solves it and its outcome counts. ``clarabel``: see :func:`solve_clarabel`.

    Raises:
        SolverError: when the subproblem is not solved.
    """
    if sub.backend == "ipm":
        cones.compile_kernels()
        try:
            return _solve_ipm(sub, first, known)
        except SolverError:  # includes kkt.StructureError
            sub.point = None
            settings = conic.settings(updatable=True)
            solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, settings).solve()
            sub.iterations = int(solution.iterations)
            return conic.solution_of(solution, NAME, "subproblem SOCP")
    return solve_clarabel(sub)


def _solve_ipm(sub: Subproblem, first: NDArray[np.float64] | None, known: RowMultipliers | None) -> NDArray[np.float64]:
    """:func:`solve` by the interior-point method on the cones kept (:mod:`.screen`).

    The cones to leave out are chosen at the iterate ``first`` when it is a
    solution: another layout's (with the multipliers ``known``; with wider
    margins, and chosen again on the next solve) or this layout's previous
    one, not the first guess; again when one left out has come close to its
    threshold. When one left out is violated, the subproblem is solved again
    from the same start without those left out that are no longer far
    inside, then (violated again) with every cone; the next solve chooses
    again.
    """
    choose = sub.screen_cones and first is not None and screen.applies(sub)
    previous, before = sub.point, sub.screen
    if sub.conic is None or before is None:
        left_out = None
        if choose and first is not None and known is not None:
            left_out = screen.chosen(sub, screen.margins(sub, first), screen.NEW_LAYOUT)
        _keep(sub, screen.Screen.of(sub, left_out, provisional=True))
        start = _first_point(sub, first, known)
    elif choose and first is not None and previous is not None:
        start, margin = previous, screen.margins(sub, first)
        if before.provisional or screen.stale(sub, before, margin):
            left_out = screen.chosen(sub, margin)
            same = left_out is None and before.left_out is None  # nothing to leave out: keep the structure
            start = previous if same else _moved(sub, previous, before, screen.Screen.of(sub, left_out))
    else:
        start = previous
    assert sub.conic is not None
    sub.conic.constraints, sub.conic.rhs = _kept(sub).refreshed(sub)
    point = ipm.solve(sub.conic, start)
    iterations = point.iterations
    solution = _kept(sub).full(point.x)
    for fewer in (True, False):
        if _kept(sub).left_out is None:
            break
        margin = screen.margins(sub, solution)
        if not screen.violated(_kept(sub), margin):
            break
        left_out = screen.fewer(sub, _kept(sub), margin) if fewer else None
        kept = screen.Screen.of(sub, left_out, provisional=True)
        if previous is None or before is None:
            _keep(sub, kept)
            start = _first_point(sub, first, known)
        else:
            start = _moved(sub, previous, before, kept)
        assert sub.conic is not None
        point = ipm.solve(sub.conic, start)
        iterations += point.iterations
        solution = _kept(sub).full(point.x)
    sub.point, sub.iterations = point, iterations
    return solution


def _kept(sub: Subproblem) -> screen.Screen:
    """The rows and columns ``sub``'s interior-point problem keeps."""
    assert isinstance(sub.screen, screen.Screen)
    return sub.screen


def _keep(sub: Subproblem, kept: screen.Screen) -> None:
    """Solve ``sub`` from now on with the rows and columns ``kept`` (a new interior-point problem, no point)."""
    constraints, rhs = kept.refreshed(sub)
    sub.screen, sub.point = kept, None
    sub.conic = ipm.ConicData(*structure_of(kept), sub.q[kept.columns], constraints, rhs)


def _moved(sub: Subproblem, point: ipm.Point, of: screen.Screen, kept: screen.Screen) -> ipm.Point:
    """Solve ``sub`` from now on with ``kept``, warm-started from ``point`` of the rows and columns ``of``: the same
    x and y, and s and z on the cones both keep (0 on the others: :func:`.ipm.solve` pushes them into their
    cones)."""
    full = of.full(point.x)
    _keep(sub, kept)
    assert sub.conic is not None
    before, after = screen.cone_ids(sub, of), screen.cone_ids(sub, kept)
    width, new_width = point.s.shape[1], sub.conic.structure.cones.rows.shape[1]
    at = np.minimum(np.searchsorted(before, after), max(len(before) - 1, 0))
    found = before[at] == after if len(before) else np.zeros(len(after), dtype=bool)
    common = min(width, new_width)
    s, z = np.zeros((len(after), new_width)), np.zeros((len(after), new_width))
    s[found, :common] = point.s[at[found], :common]
    z[found, :common] = point.z[at[found], :common]
    return ipm.Point(full[kept.columns], point.y.copy(), s, z)


def _first_point(sub: Subproblem, first: NDArray[np.float64] | None, known: RowMultipliers | None) -> ipm.Point | None:
    """A first point of ``sub``'s kept problem from the columns ``first`` and, where they name its rows, the
    multipliers ``known`` (``None`` without ``first``: a cold start)."""
    assert sub.conic is not None
    if first is None:
        return None
    x = first[_kept(sub).columns]
    if known is None:
        return ipm.primal_start(sub.conic, x)
    return ipm.primal_dual_start(sub.conic, x, *rows.matched(_kept(sub).row_keys, known))


def solve_clarabel(sub: Subproblem) -> NDArray[np.float64]:
    """Solve the subproblem's current numbers with Clarabel.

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
    sub.iterations = int(solution.iterations)
    if str(solution.status) != "Solved":
        settings = conic.settings(updatable=True)
        solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, settings).solve()
    return conic.solution_of(solution, NAME, "subproblem SOCP")


@dataclass(frozen=True)
class Solved:
    """An interior-point solution of a subproblem with what names its multipliers (a solution is never changed
    in place: the next solve starts from copies)."""

    row_keys: NDArray[np.int64]
    conic: ipm.ConicData
    point: ipm.Point

    def multipliers(self) -> RowMultipliers:
        """Its multipliers named by the rows; the names as int32, since every control period's plan keeps them."""
        return RowMultipliers(self.row_keys.astype(np.int32), ipm.multipliers(self.conic, self.point))


def solved(sub: Subproblem) -> Solved | None:
    """``sub``'s last interior-point solution (``None`` without one)."""
    if sub.point is None or sub.conic is None or sub.screen is None:
        return None
    return Solved(sub.screen.row_keys, sub.conic, sub.point)


def last_multipliers(sub: Subproblem) -> RowMultipliers | None:
    """The multipliers of ``sub``'s last interior-point solution, named by its rows (``None`` without one)."""
    found = solved(sub)
    return None if found is None else found.multipliers()
