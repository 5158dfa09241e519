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
from . import cones, ipm, kkt, rows
from .problem import NAME
from .socp import Subproblem


def stages(sub: Subproblem) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """The sample of every column and which columns are facet slacks (:mod:`.kkt`'s stages)."""
    lay = sub.layout
    slack = np.zeros(lay.size, dtype=bool)
    slack[lay.s] = True
    slack[lay.start_s] = True
    return lay.sample, slack


STRUCTURES: OrderedDict[bytes, tuple[kkt.KktStructure, sp.csr_matrix]] = OrderedDict()
"""The last few small KKT structures built and their full P, by sparsity and P: a controller's windows
repeat a few."""
CACHED_STRUCTURES = 8
CACHED_COLUMNS = 5000  # only structures this small are kept (a window's: 16 MB each at K = 1995 would stay in memory)


def structure_of(sub: Subproblem) -> tuple[kkt.KktStructure, sp.csr_matrix]:
    """The KKT structure of ``sub``'s sparsity (and P, whose values it holds) and P in full (both triangles),
    reused when seen recently."""
    stage, slack = stages(sub)
    key = hashlib.blake2b(digest_size=16)
    for part in (sub.a.indptr, sub.a.indices, sub.p.indptr, sub.p.indices, sub.p.data, stage, slack):
        key.update(np.ascontiguousarray(part).tobytes())
    key.update(repr(sub.dims).encode())
    digest = key.digest()
    found = STRUCTURES.get(digest)
    if found is None:
        full = kkt.symmetric(sub.p)
        found = (kkt.KktStructure.of(sub.p, sub.a, sub.dims, stage, slack), full)
        if sub.layout.size <= CACHED_COLUMNS:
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
            if sub.conic is None:
                sub.conic = ipm.ConicData(*structure_of(sub), sub.q, sub.a, sub.b)
            sub.conic.rhs = sub.b
            start = sub.point
            if start is None and first is not None and known is not None:
                start = ipm.primal_dual_start(sub.conic, first, *rows.matched(sub.row_keys, known))
            elif start is None and first is not None:
                start = ipm.primal_start(sub.conic, first)
            point = ipm.solve(sub.conic, start)
        except SolverError:  # includes kkt.StructureError
            sub.point = None
            settings = conic.settings(updatable=True)
            solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, settings).solve()
            sub.iterations = int(solution.iterations)
            return conic.solution_of(solution, NAME, "subproblem SOCP")
        sub.point, sub.iterations = point, point.iterations
        return point.x
    return solve_clarabel(sub)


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
    if sub.point is None or sub.conic is None:
        return None
    return Solved(sub.row_keys, sub.conic, sub.point)


def last_multipliers(sub: Subproblem) -> RowMultipliers | None:
    """The multipliers of ``sub``'s last interior-point solution, named by its rows (``None`` without one)."""
    found = solved(sub)
    return None if found is None else found.multipliers()
