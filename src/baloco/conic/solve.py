"""The one solving call, :func:`solve_socp`: the banded interior-point method (default) or Clarabel.

Both solve the same conic program to Clarabel's default tolerances; the setting ``backend`` chooses
(docs/fppsca.md, docs/benchmarks.md). The interior-point method leaves out of a large problem the cones
far inside (:mod:`.screen`) and falls back to Clarabel when it fails.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import clarabel
import numpy as np
from numpy.typing import NDArray

from ..exceptions import SolverError
from . import ipm, kkt, screen
from .clarabel_calls import clarabel_cones, clarabel_settings, solution_of
from .compiled import compile_kernels
from .problem import SocpProblem
from .screen import Screen
from .solution import Attempt, Resumable, SocpSettings, Solution, SolveStatus, Start, Workspace

Kept = list[tuple[tuple[NDArray[Any], ...], kkt.KktStructure]]
STRUCTURES: Kept = []
"""The last few small KKT structures built, most recent last, each with the sparsity and P it was built for
(compared in full, which costs less than hashing them; a read-only array kept as it is, and the same array seen
again taken as equal): a controller's windows repeat a few."""
CACHED_STRUCTURES = 8
CACHED_COLUMNS = 5000  # a larger structure is one of the few large ones kept (13 MB each at K = 1995)
LARGE_STRUCTURES: Kept = []
"""The last structures of more than :data:`CACHED_COLUMNS` columns (one long solve's layouts), likewise."""
CACHED_LARGE_STRUCTURES = 2


def solve_socp(problem: SocpProblem, start: Start | None = None, settings: SocpSettings | None = None) -> Solution:
    """Solve ``problem`` from ``start`` with ``settings``' backend.

    ``ipm`` (:mod:`.ipm`): the banded interior-point method to ``settings.tolerance``, warm-started from the point
    of ``start.previous`` (a solution of the same sparsity), else from the primal guess ``start.x`` with the
    multipliers ``start.duals`` where ``start.known`` (:func:`.ipm.primal_dual_start`), else cold; when it fails
    (or the problem is not local in its stages) Clarabel with its default settings solves it and its outcome
    counts. ``clarabel``: Clarabel without iterative refinement first (about 40 % of its time on a banded problem:
    the KKT has almost no fill, so every pass over it costs as much as the factorisation; the termination
    tolerances are Clarabel's defaults either way), updated in place from the previous solve; anything but
    ``Solved`` is solved again from scratch with the default settings, whose outcome then counts.

    Raises:
        SolverError: when the problem is not solved (naming ``settings.method``).
    """
    start = Start() if start is None else start
    settings = SocpSettings() if settings is None else settings
    workspace = Workspace() if start.previous is None else start.previous.workspace
    _release(workspace)
    if settings.backend == "clarabel":
        return _solve_clarabel(problem, workspace, settings)
    return _or_clarabel(
        lambda: problem, workspace, settings, lambda history: _solve_ipm(problem, start, workspace, settings, history)
    )


def resume_socp(solution: Solution, settings: SocpSettings | None = None) -> Solution:
    """The interior-point solve that gave ``solution`` continued to ``settings.tolerance`` on the numbers it solved
    (its own copies, whatever the problem's arrays hold since: :class:`~.solution.Resumable`): from its point as it
    is, with its cones left out, which are checked as :func:`solve_socp` checks them; when it fails, Clarabel
    solves those numbers. Only the last solve of a workspace can be resumed (the next one releases it).

    Raises:
        SolverError: when ``solution`` cannot be resumed (Clarabel's, or its workspace has solved since) or the
            problem is not solved (naming ``settings.method``).
    """
    settings = SocpSettings() if settings is None else settings
    resumable, workspace = solution.resumable, solution.workspace
    prepared = None if resumable is None else resumable.prepared
    if resumable is None or prepared is None:
        raise SolverError(settings.method, f"{settings.what}: this solve cannot be resumed (not the last ipm solve)")
    workspace.resumable = None  # released once resumed

    def resumed(history: list[Attempt]) -> Solution:
        point = prepared.resume(resumable.point, settings.method, settings.what, settings.tolerance)
        last = (resumable.point, resumable.screen)
        solved = (prepared, point, resumable.screen)
        numbers = (resumable.source, resumable.problem, resumable.linear)
        return _checked(numbers, Start(), workspace, settings, history, solved, last)

    try:
        return _or_clarabel(resumable.problem, workspace, settings, resumed)
    finally:
        resumable.prepared = None


def _release(workspace: Workspace) -> None:
    """Release the last solve of ``workspace`` (:class:`~.solution.Resumable`): another one starts."""
    if workspace.resumable is not None:
        workspace.resumable.prepared = None
        workspace.resumable = None


def _or_clarabel(
    problem: Callable[[], SocpProblem],
    workspace: Workspace,
    settings: SocpSettings,
    solve: Callable[[list[Attempt]], Solution],
) -> Solution:
    """The interior-point method's ``solve`` (given the attempts' list to fill), else Clarabel's solution of
    ``problem()`` with its default settings.

    Raises:
        SolverError: when Clarabel does not solve it either.
    """
    compile_kernels()
    history: list[Attempt] = []
    try:
        return solve(history)
    except SolverError:  # includes kkt.StructureError
        workspace.point = None
        history.append(Attempt("ipm", 0, failed=True))
        whole = problem()
        p, q, a, b = whole.hessian, whole.linear, whole.constraints, whole.rhs
        cones = clarabel_cones(whole.dims)
        found = clarabel.DefaultSolver(p, q, a, b, cones, clarabel_settings(updatable=True)).solve()
        iterations = int(found.iterations)
        return _clarabel_solution(found, iterations, workspace, settings, (*history, Attempt("clarabel", iterations)))


def _solve_clarabel(problem: SocpProblem, workspace: Workspace, settings: SocpSettings) -> Solution:
    """:func:`solve_socp` by Clarabel."""
    p, q, a, b = problem.hessian, problem.linear, problem.constraints, problem.rhs
    cones = clarabel_cones(problem.dims)
    if workspace.clarabel is None:
        workspace.clarabel = clarabel.DefaultSolver(p, q, a, b, cones, clarabel_settings(updatable=True, fast=True))
    else:
        workspace.clarabel.update(A=a.data, b=b)
    found = workspace.clarabel.solve()
    iterations = int(found.iterations)
    history: tuple[Attempt, ...] = (Attempt("clarabel", iterations),)
    if str(found.status) != "Solved":
        found = clarabel.DefaultSolver(p, q, a, b, cones, clarabel_settings(updatable=True)).solve()
        history = (Attempt("clarabel", iterations, failed=True), Attempt("clarabel", int(found.iterations)))
    return _clarabel_solution(found, iterations, workspace, settings, history)


def _clarabel_solution(
    found: Any, iterations: int, workspace: Workspace, settings: SocpSettings, history: tuple[Attempt, ...]
) -> Solution:
    """The :class:`Solution` of Clarabel's ``found``.

    Raises:
        SolverError: when Clarabel did not solve it.
    """
    x = solution_of(found, settings.method, settings.what)
    status = SolveStatus.SOLVED if str(found.status) == "Solved" else SolveStatus.ALMOST_SOLVED
    z = found.z
    return Solution(
        status, x, float(found.obj_val), iterations, "clarabel", history, workspace, lambda: np.asarray(z, dtype=float)
    )


def _solve_ipm(
    problem: SocpProblem, start: Start, workspace: Workspace, settings: SocpSettings, history: list[Attempt]
) -> Solution:
    """:func:`solve_socp` by the interior-point method on the cones kept (:mod:`.screen`).

    The cones to leave out are chosen at the primal guess ``start.x`` when it is a solution: of another
    sparsity (with known multipliers, or ``start.near``; with wider margins, and chosen again on the next
    solve) or of this sparsity's previous solve; at a first guess only among the rule's ``first_guess`` cones
    (with the wider margins, chosen again on the next solve); again when one left out has come close to its
    threshold. The solution is checked against the cones left out (:func:`_checked`). Every screen of a
    sparsity shares its KKT structure (built once, on every cone).
    """
    first, rule, method = start.x, problem.screen, settings.method
    choose = settings.screen and first is not None and screen.applies(problem)
    previous, before = workspace.point, workspace.screen
    if workspace.structure is None:
        workspace.structure = structure_of(problem, method)
    begin: ipm.Point | None
    if workspace.data is None or before is None:
        left_out = None
        if choose and first is not None and rule is not None:
            if start.duals is not None or start.near:
                left_out = screen.chosen(rule, screen.margins(problem, rule, first), screen.NEW_LAYOUT)
            else:
                left_out = screen.at_first_guess(problem, rule, first)
        _keep(problem, workspace, Screen.of(problem, left_out, provisional=True))
        begin = _first_point(workspace, start)
    elif choose and first is not None and rule is not None and previous is not None:
        begin, margin = previous, screen.margins(problem, rule, first)
        if before.provisional or screen.stale(rule, before, margin):
            left_out = screen.chosen(rule, margin)
            same = left_out is None and before.left_out is None  # nothing to leave out: keep the screen
            if not same:
                begin = _moved(problem, workspace, previous, before, Screen.of(problem, left_out))
    else:
        begin = previous
    data, kept = _current(workspace)
    data.constraints, data.rhs = problem.constraints, problem.rhs
    prepared = ipm.prepare(data)
    point = prepared.solve(begin, method, settings.what, settings.tolerance)
    numbers = (problem, lambda: problem, problem.linear.copy())
    return _checked(numbers, start, workspace, settings, history, (prepared, point, kept), (previous, before))


def _checked(
    numbers: tuple[SocpProblem, Callable[[], SocpProblem], NDArray[np.float64]],
    start: Start,
    workspace: Workspace,
    settings: SocpSettings,
    history: list[Attempt],
    solved: tuple[ipm.Prepared, ipm.Point, Screen],
    last: tuple[ipm.Point | None, Screen | None],
) -> Solution:
    """The solution whose interior-point ``solved`` is (the numbers prepared, the point and the cones kept),
    checked against the cones left out; ``numbers``: the problem given (its sparsity, P and screen rule), the
    problem as solved and its q as solved (a copy).

    When one left out is violated, the problem is solved again without those left out that are no longer far
    inside, then (violated again) with every cone: from the workspace's ``last`` point and screen (before the
    solve), else (none) from ``start``. The next solve chooses again.
    """
    (source, problem, linear), (prepared, point, kept), (previous, before) = numbers, solved, last
    rule, method = source.screen, settings.method
    history.append(Attempt("ipm", point.iterations, _count(kept)))
    iterations = point.iterations
    for fewer in (True, False):
        if kept.left_out is None or rule is None:
            break
        whole = problem()
        margin = screen.margins(whole, rule, point.x)
        if not screen.violated(kept, margin):
            break
        left_out = screen.fewer(rule, kept, margin) if fewer else None
        again = Screen.of(whole, left_out, provisional=True)
        begin: ipm.Point | None
        if previous is None or before is None:
            _keep(whole, workspace, again)
            begin = _first_point(workspace, start)
        else:
            begin = _moved(whole, workspace, previous, before, again)
        data, kept = _current(workspace)
        prepared = ipm.prepare(data)
        point = prepared.solve(begin, method, settings.what, settings.tolerance)
        history.append(Attempt("ipm", point.iterations, _count(kept)))
        iterations += point.iterations
    workspace.point = point
    data = prepared.data
    resumable = workspace.resumable = Resumable(prepared, point, kept, source, linear)
    status = SolveStatus.SOLVED if point.residual <= settings.tolerance else SolveStatus.ALMOST_SOLVED
    return Solution(
        status, point.x, point.objective, iterations, "ipm", tuple(history), workspace,
        lambda: ipm.multipliers(data, point), resumable,
    )  # fmt: skip


def _count(kept: Screen) -> int:
    return 0 if kept.left_out is None else int(kept.left_out.sum())


def _current(workspace: Workspace) -> tuple[ipm.ConicData, Screen]:
    """The interior-point problem and the cones it keeps."""
    assert workspace.data is not None and workspace.screen is not None
    return workspace.data, workspace.screen


def structure_of(problem: SocpProblem, method: str) -> kkt.KktStructure:
    """The KKT structure of ``problem``'s sparsity (and P, whose values it holds) on every cone, reused when seen
    recently.

    Raises:
        StructureError: when the problem is not local in its stages.
    """
    p, a = problem.hessian, problem.constraints
    stage, eliminable = screen.staging(problem)
    dims = problem.dims
    counts = np.array([dims.zero, dims.nonneg, *a.shape, *p.shape])
    parts = (a.indptr, a.indices, p.indptr, p.indices, p.data, stage, eliminable, dims.soc_dims, counts)
    large = a.shape[1] > CACHED_COLUMNS
    kept, count = (LARGE_STRUCTURES, CACHED_LARGE_STRUCTURES) if large else (STRUCTURES, CACHED_STRUCTURES)
    for at in range(len(kept) - 1, -1, -1):
        known, structure = kept[at]
        if all(k is v or (k.dtype == v.dtype and np.array_equal(k, v)) for k, v in zip(known, parts, strict=True)):
            kept.append(kept.pop(at))
            return structure
    structure = kkt.KktStructure.of(p, a, dims, stage, eliminable, method)
    kept.append((tuple(v if not v.flags.writeable else np.array(v) for v in parts), structure))
    del kept[: max(len(kept) - count, 0)]
    return structure


def _keep(problem: SocpProblem, workspace: Workspace, kept: Screen) -> None:
    """Solve ``problem`` from now on with the cones ``kept`` (a new interior-point problem, no point).

    Raises:
        StructureError: when a column left out is not eliminated with its cone (it would keep a step).
    """
    assert workspace.structure is not None
    structure = workspace.structure
    linear = problem.linear
    if kept.left_out is not None:
        if (structure.column_position[kept.columns_out] >= 0).any():
            raise kkt.StructureError("conic", "a column left out with its cone is not eliminated with it")
        structure = kkt.subset(structure, kept.cones, kept.dims)
        linear = linear.copy()
        linear[kept.columns_out] = 0.0
    csr = None if workspace.data is None else workspace.data.csr
    workspace.screen, workspace.point = kept, None
    workspace.data = ipm.ConicData(structure, linear, problem.constraints, problem.rhs, csr)


def _moved(problem: SocpProblem, workspace: Workspace, point: ipm.Point, of: Screen, kept: Screen) -> ipm.Point:
    """Solve ``problem`` from now on with ``kept``, warm-started from ``point`` of the cones ``of``: the same x
    (0 on the columns left out) and y, and s and z on the cones both keep (0 on the others: :func:`.ipm.solve`
    pushes them into their cones).

    Raises:
        StructureError: when a column left out is not eliminated with its cone.
    """
    _keep(problem, workspace, kept)
    data, _ = _current(workspace)
    before, after = of.cones, kept.cones
    width, new_width = point.s.shape[1], data.structure.cones.rows.shape[1]
    at = np.minimum(np.searchsorted(before, after), max(len(before) - 1, 0))
    found = before[at] == after if len(before) else np.zeros(len(after), dtype=bool)
    common = min(width, new_width)
    s, z = np.zeros((len(after), new_width)), np.zeros((len(after), new_width))
    s[found, :common] = point.s[at[found], :common]
    z[found, :common] = point.z[at[found], :common]
    x = point.x.copy()
    x[kept.columns_out] = 0.0
    return ipm.Point(x, point.y.copy(), s, z)


def _first_point(workspace: Workspace, start: Start) -> ipm.Point | None:
    """A first point of the kept problem from the columns ``start.x`` (0 on the columns left out) and, where
    they are known, the multipliers ``start.duals`` (``None`` without ``start.x``: a cold start)."""
    data, kept = _current(workspace)
    if start.x is None:
        return None
    x = start.x.copy()
    x[kept.columns_out] = 0.0
    if start.duals is None:
        return ipm.primal_start(data, x, mu=ipm.NEAR_MU if start.near else ipm.PRIMAL_MU)
    known = np.ones(len(start.duals), dtype=bool) if start.known is None else start.known
    return ipm.primal_dual_start(data, x, start.duals, known)
