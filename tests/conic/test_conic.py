"""Oracles for baloco.conic's one call, solve_socp, against Clarabel on random staged SOCPs feasible by construction."""

from __future__ import annotations

from typing import Any

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from baloco.conic import (
    ConeDims,
    Margin,
    ScreenRule,
    SocpProblem,
    SocpSettings,
    SolveStatus,
    Start,
    clarabel_cones,
    clarabel_settings,
    resume_socp,
    screen,
    solve_socp,
)
from baloco.conic import solve as solve_module
from baloco.exceptions import SolverError
from builders import examples


def inside(rng: np.random.Generator, dim: int) -> np.ndarray:
    """A random point strictly inside the second-order cone of dimension ``dim`` (s_0 > |s_1..|)."""
    tail = rng.normal(size=dim - 1)
    return np.concatenate([[np.linalg.norm(tail) + rng.uniform(0.1, 1.0)], tail])


def staged_problem(
    seed: int, stages: int, width: int, socs: int, slacks: bool, border: bool = False
) -> tuple[SocpProblem, np.ndarray]:
    """A random SOCP local in ``stages`` stages of ``width`` columns: P positive definite coupling neighbouring
    stages, one equality row per stage on two neighbouring stages (plus one on every stage with ``border``),
    two non-negative rows and ``socs`` second-order cones (dimension 3 or 4) per stage on its columns, each
    cone with a private slack column of its own with ``slacks``. b is set so that a random x0 is strictly
    feasible (equalities exact, every cone's slack strictly inside): the optimum exists and is unique.
    Returns the problem and x0."""
    rng = np.random.default_rng(seed)
    stage_of = np.repeat(np.arange(stages), width)
    cone_dims = rng.choice([3, 4], size=(stages, socs)) if socs else np.zeros((stages, 0), dtype=np.int64)
    n_main = stages * width
    n = n_main + (int(cone_dims.size) if slacks else 0)
    stage = np.concatenate([stage_of, np.repeat(np.arange(stages), socs) if slacks else np.zeros(0, dtype=np.int64)])
    x0 = rng.normal(size=n)
    # P: diagonally dominant, with entries between neighbouring stages.
    dense = np.zeros((n, n))
    for k in range(stages):
        cols = np.arange(k * width, (k + 1) * width)
        block = rng.normal(size=(width, width)) * 0.3
        dense[np.ix_(cols, cols)] += block + block.T
        if k + 1 < stages:
            coupling = rng.normal(size=(width, width)) * 0.2
            nxt = cols + width
            dense[np.ix_(cols, nxt)] += coupling
            dense[np.ix_(nxt, cols)] += coupling.T
    dense += (np.abs(dense).sum(axis=1).max() + 1.0) * np.eye(n)
    hessian = sp.triu(sp.csc_matrix(dense), format="csc")
    linear = rng.normal(size=n)
    rows: list[np.ndarray] = []
    for k in range(stages if width >= 2 else 0):  # equalities, fewer than the columns: full row rank
        cols = np.arange(k * width, min((k + 2) * width, n_main))
        row = np.zeros(n)
        row[cols] = rng.normal(size=len(cols))
        rows.append(row)
    if border and n_main >= len(rows) + 2:
        row = np.zeros(n)
        row[:n_main] = rng.normal(size=n_main)
        rows.append(row)
    m_e = len(rows)
    for k in range(stages):  # non-negative rows
        for _ in range(2):
            row = np.zeros(n)
            row[k * width : (k + 1) * width] = rng.normal(size=width)
            rows.append(row)
    soc: list[int] = []
    slack = n_main
    for k in range(stages):  # second-order cones
        for d in cone_dims[k]:
            block = np.zeros((int(d), n))
            block[:, k * width : (k + 1) * width] = rng.normal(size=(int(d), width))
            if slacks:
                block[0, slack] = -1.0  # s_0 grows with the slack: a relaxation
                slack += 1
            rows.extend(block)
            soc.append(int(d))
    a = np.array(rows)
    s0 = np.concatenate([np.zeros(m_e), rng.uniform(0.1, 1.0, 2 * stages)] + [inside(rng, d) for d in soc])
    b = a @ x0 + s0
    constraints = sp.csc_matrix(a)
    constraints.sort_indices()
    eliminable = np.zeros(n, dtype=bool)
    eliminable[n_main:] = True
    dims = ConeDims(m_e, 2 * stages, tuple(soc))
    return SocpProblem(hessian, linear, constraints, b, dims, stage, eliminable), x0


def clarabel_reference(problem: SocpProblem) -> tuple[np.ndarray, float]:
    """Clarabel's x and objective with its default settings."""
    solution = clarabel.DefaultSolver(
        problem.hessian, problem.linear, problem.constraints, problem.rhs, clarabel_cones(problem.dims),
        clarabel_settings(),
    ).solve()  # fmt: skip
    assert str(solution.status) == "Solved"
    return np.asarray(solution.x), float(solution.obj_val)


def cone_violation(problem: SocpProblem, x: np.ndarray) -> float:
    """Largest violation by b - A x of the problem's cones (zero rows, non-negative rows, second-order cones)."""
    s, dims = problem.rhs - problem.constraints @ x, problem.dims
    return max(float(np.abs(s[: dims.zero]).max(initial=0.0)), inequality_violation(dims, s))


def inequality_violation(dims: ConeDims, s: np.ndarray) -> float:
    """Largest violation by the rows ``s`` of the non-negative and second-order cones of ``dims`` (both self-dual)."""
    worst = float(-s[dims.zero : dims.zero + dims.nonneg].min(initial=0.0))
    row = dims.zero + dims.nonneg
    for d in dims.soc:
        worst = max(worst, float(np.linalg.norm(s[row + 1 : row + d]) - s[row]))
        row += d
    return worst


def objective(problem: SocpProblem, x: np.ndarray) -> float:
    full = problem.hessian + sp.triu(problem.hessian, k=1).T
    return float(0.5 * x @ (full @ x) + problem.linear @ x)


@settings(max_examples=examples(40), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10**6),
    stages=st.integers(1, 12),
    width=st.integers(1, 4),
    socs=st.integers(0, 3),
    slacks=st.booleans(),
    border=st.booleans(),
    backend=st.sampled_from(["ipm", "clarabel"]),
)
def test_solve_socp_reaches_clarabels_optimum(
    seed: int, stages: int, width: int, socs: int, slacks: bool, border: bool, backend: Any
) -> None:
    """On random staged SOCPs (eliminated slacks, a bordering equality or not) either backend's x is feasible to
    1e-6 and its objective equals Clarabel's to 1e-6 relative (the optimum is unique: P is positive definite),
    and the reported objective is x'Px/2 + q'x."""
    problem, _ = staged_problem(seed, stages, width, socs, slacks, border)
    reference_x, reference_cost = clarabel_reference(problem)
    solution = solve_socp(problem, settings=SocpSettings(backend))
    assert solution.backend == backend and solution.status in (SolveStatus.SOLVED, SolveStatus.ALMOST_SOLVED)
    assert cone_violation(problem, solution.x) <= 1e-6
    cost = objective(problem, solution.x)
    assert abs(cost - reference_cost) <= 1e-6 * max(1.0, abs(reference_cost))
    assert abs(solution.objective - cost) <= 1e-9 * max(1.0, abs(cost))
    assert np.abs(solution.x - reference_x).max() <= 1e-4 * max(1.0, float(np.abs(reference_x).max()))


@settings(max_examples=examples(25), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10**6), stages=st.integers(1, 8), socs=st.integers(1, 3))
def test_the_duals_satisfy_the_kkt_conditions(seed: int, stages: int, socs: int) -> None:
    """The interior-point solution's duals (one per row) are dual feasible and complementary, independently
    computed: P x + q + A'z = 0, z in the dual cones (non-negative rows >= 0, second-order cones inside), and
    s'z = 0, each to 1e-6 of the data's scale."""
    problem, _ = staged_problem(seed, stages, 3, socs, True)
    solution = solve_socp(problem)
    z, x = solution.duals, solution.x
    full = problem.hessian + sp.triu(problem.hessian, k=1).T
    residual = full @ x + problem.linear + problem.constraints.T @ z
    assert np.abs(residual).max() <= 1e-6 * max(1.0, float(np.abs(problem.linear).max()))
    dims = problem.dims
    assert inequality_violation(dims, z) <= 1e-9
    s = problem.rhs - problem.constraints @ x
    assert abs(float(s[dims.zero :] @ z[dims.zero :])) <= 1e-6 * max(1.0, abs(solution.objective))


def test_a_warm_start_from_the_previous_solution_reaches_the_new_optimum() -> None:
    """After new numbers in b (the same sparsity), a solve warm-started from the previous solution reaches the
    new problem's Clarabel optimum (objective to 1e-6 relative) in fewer iterations than a cold solve."""
    problem, _ = staged_problem(11, 20, 3, 2, True)
    first = solve_socp(problem)
    rng = np.random.default_rng(2)
    shifted = problem.rhs + rng.uniform(0.0, 0.01, len(problem.rhs)) * (np.arange(len(problem.rhs)) >= 20)
    moved = SocpProblem(
        problem.hessian, problem.linear, problem.constraints, shifted, problem.dims, problem.stage, problem.eliminable
    )
    warm = solve_socp(moved, Start(previous=first))
    cold = solve_socp(moved)
    _, reference = clarabel_reference(moved)
    for solution in (warm, cold):
        assert abs(solution.objective - reference) <= 1e-6 * max(1.0, abs(reference))
    assert warm.iterations < cold.iterations
    assert warm.workspace is first.workspace  # handed on


def test_a_start_from_the_optimal_duals_reaches_the_same_optimum() -> None:
    """A solve from a primal guess with every multiplier known (a previous optimum's) and one from the guess alone
    reach the same objective (1e-7 relative)."""
    problem, x0 = staged_problem(5, 15, 2, 2, False)
    optimum = solve_socp(problem)
    known = np.ones(len(problem.rhs), dtype=bool)
    guided = solve_socp(problem, Start(x=x0, duals=optimum.duals, known=known))
    alone = solve_socp(problem, Start(x=x0))
    assert abs(guided.objective - alone.objective) <= 1e-7 * max(1.0, abs(alone.objective))


def test_a_start_near_a_related_solution_screens_as_from_one_and_reaches_the_optimum(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """From the columns of a related problem's solution marked ``near`` (no multipliers), a rule that marks no
    cone for a first guess still leaves out those further inside than 1.5 times the threshold at those columns
    (computed directly, as from another sparsity's solution), and the solution is feasible for the whole problem
    to 1e-6 with Clarabel's objective to 1e-6 relative."""
    monkeypatch.setattr(screen, "MIN_CONES", 0)
    problem, _ = staged_problem(8, 30, 3, 3, False)
    related = solve_socp(problem).x
    rng = np.random.default_rng(4)
    shifted = problem.rhs + rng.uniform(0.0, 0.01, len(problem.rhs)) * (np.arange(len(problem.rhs)) >= 30)
    count = len(problem.dims.soc)
    rule = ScreenRule(
        np.full(count, Margin.EIGENVALUE, dtype=np.int64), np.full(count, 0.2), np.ones(count),
        np.full(count, -1, dtype=np.int64), np.zeros(count, dtype=bool),
    )  # fmt: skip
    moved = SocpProblem(
        problem.hessian, problem.linear, problem.constraints, shifted, problem.dims, problem.stage,
        problem.eliminable, rule,
    )  # fmt: skip
    _, reference = clarabel_reference(moved)
    expected = screen.margins(moved, rule, related) > 0.2 * screen.NEW_LAYOUT
    solution = solve_socp(moved, Start(x=related, near=True))
    assert expected.any() and solution.history[0].left_out == int(expected.sum())
    assert cone_violation(moved, solution.x) <= 1e-6
    assert abs(solution.objective - reference) <= 1e-6 * max(1.0, abs(reference))


def test_an_infeasible_problem_raises_solver_error_naming_the_caller() -> None:
    """Two contradicting non-negative rows (x >= 1 and x <= -1) have no feasible point: SolverError, naming the
    settings' method, from either backend (the interior-point method falls back to Clarabel, which agrees)."""
    hessian = sp.csc_matrix(np.eye(1))
    constraints = sp.csc_matrix(np.array([[-1.0], [1.0]]))
    problem = SocpProblem(hessian, np.zeros(1), constraints, np.array([-1.0, -1.0]), ConeDims(0, 2, ()))
    for backend in ("ipm", "clarabel"):
        with pytest.raises(SolverError) as info:
            solve_socp(problem, settings=SocpSettings(backend, method="caller"))  # type: ignore[arg-type]
        assert info.value.method == "caller"


def test_a_problem_not_local_in_its_stages_is_solved_by_clarabel() -> None:
    """A cone touching columns of two stages cannot be banded: the interior-point attempt fails and Clarabel's
    answer (its objective) is the solution, with the failed attempt in the history."""
    problem, _ = staged_problem(3, 4, 2, 1, False)
    stage = problem.stage
    assert stage is not None
    mixed = stage.copy()
    mixed[0] = 1  # a column of stage 0 moved to stage 1: stage 0's cones now touch two stages
    crossed = SocpProblem(problem.hessian, problem.linear, problem.constraints, problem.rhs, problem.dims, mixed)
    solution = solve_socp(crossed)
    _, reference = clarabel_reference(crossed)
    assert solution.backend == "clarabel" and solution.history[0].failed
    assert abs(solution.objective - reference) <= 1e-7 * max(1.0, abs(reference))


def eigenvalue_screened(problem: SocpProblem, threshold: float) -> SocpProblem:
    """``problem`` with a rule that leaves out every second-order cone whose smallest eigenvalue exceeds
    ``threshold`` at the start."""
    count = len(problem.dims.soc)
    rule = ScreenRule(
        np.full(count, Margin.EIGENVALUE, dtype=np.int64), np.full(count, threshold), np.ones(count),
        np.full(count, -1, dtype=np.int64),
    )  # fmt: skip
    return SocpProblem(
        problem.hessian, problem.linear, problem.constraints, problem.rhs, problem.dims, problem.stage,
        problem.eliminable, rule,
    )  # fmt: skip


def test_cones_far_inside_are_left_out_and_the_optimum_kept(monkeypatch: pytest.MonkeyPatch) -> None:
    """With a rule that leaves out every second-order cone whose smallest eigenvalue exceeds 0.2 at the start
    (here on a small problem), some cones are left out, x is feasible for the whole problem to 1e-6 and the
    objective is Clarabel's on the whole problem to 1e-6 relative; a rule that leaves out every cone (threshold
    -inf) violates some, and the re-solve still reaches the optimum."""
    monkeypatch.setattr(screen, "MIN_CONES", 0)
    problem, x0 = staged_problem(8, 30, 3, 3, False)
    _, reference = clarabel_reference(problem)
    for threshold in (0.2, -np.inf):
        screened = eigenvalue_screened(problem, threshold)
        solution = solve_socp(screened, Start(x=x0, duals=np.zeros(len(problem.rhs))))
        assert solution.history[0].left_out > 0
        if threshold == -np.inf:
            assert len(solution.history) > 1  # violated: solved again
        assert cone_violation(problem, solution.x) <= 1e-6
        assert abs(solution.objective - reference) <= 1e-6 * max(1.0, abs(reference))


def test_a_resumed_solve_reaches_the_default_test_on_the_numbers_it_solved() -> None:
    """A solve to 1e-4 resumed to the default tolerance meets it (SOLVED) with Clarabel's objective to 1e-7
    relative, and its x is bit for bit the same when the problem's arrays (A's values, b, q) were overwritten
    in place between the two: the resume continues the numbers solved."""
    problem, _ = staged_problem(21, 25, 3, 2, True)
    _, reference = clarabel_reference(problem)
    loose = SocpSettings(tolerance=1e-4)
    untouched = resume_socp(solve_socp(problem, settings=loose))
    assert untouched.status is SolveStatus.SOLVED
    assert abs(untouched.objective - reference) <= 1e-7 * max(1.0, abs(reference))
    changed, _ = staged_problem(21, 25, 3, 2, True)
    first = solve_socp(changed, settings=loose)
    changed.constraints.data[:] *= 2.0
    changed.rhs[:] += 1.0
    changed.linear[:] = 0.0
    resumed = resume_socp(first)
    assert np.array_equal(resumed.x, untouched.x) and resumed.iterations == untouched.iterations


def test_only_the_last_solve_of_a_workspace_can_be_resumed() -> None:
    """A solve followed by another of its workspace, a solve already resumed and Clarabel's solution cannot be
    resumed (SolverError naming the caller); the last solve can."""
    problem, _ = staged_problem(4, 10, 2, 2, True)
    settings = SocpSettings(method="caller", tolerance=1e-4)
    first = solve_socp(problem, settings=settings)
    second = solve_socp(problem, Start(previous=first), settings)
    resume_socp(second)
    for done in (first, second, solve_socp(problem, settings=SocpSettings("clarabel", method="caller"))):
        with pytest.raises(SolverError) as info:
            resume_socp(done, settings)
        assert info.value.method == "caller"


def test_a_resumed_solve_keeps_its_cones_left_out_and_the_optimum(monkeypatch: pytest.MonkeyPatch) -> None:
    """A solve to 1e-4 that leaves cones out (a rule of smallest eigenvalues above 0.2 at the start), resumed
    after the problem's arrays were overwritten in place, leaves as many out, is feasible for the original
    problem to 1e-6 and has its Clarabel objective to 1e-6 relative."""
    monkeypatch.setattr(screen, "MIN_CONES", 0)
    problem, x0 = staged_problem(8, 30, 3, 3, False)
    original = SocpProblem(
        problem.hessian, problem.linear.copy(), problem.constraints.copy(), problem.rhs.copy(), problem.dims
    )
    _, reference = clarabel_reference(original)
    screened = eigenvalue_screened(problem, 0.2)
    first = solve_socp(screened, Start(x=x0, duals=np.zeros(len(problem.rhs))), SocpSettings(tolerance=1e-4))
    problem.rhs[:] -= 5.0
    resumed = resume_socp(first)
    assert first.history[-1].left_out > 0 and resumed.history[0].left_out == first.history[-1].left_out
    assert cone_violation(original, resumed.x) <= 1e-6
    assert abs(resumed.objective - reference) <= 1e-6 * max(1.0, abs(reference))


def test_a_kept_structure_is_that_of_the_same_sparsity_and_p() -> None:
    """structure_of gives the structure it built for a problem of equal arrays (new objects, the values of A and
    b changed) again, and another for P's values changed or another stage of one column."""
    problem, _ = staged_problem(9, 6, 3, 2, True)
    first = solve_module.structure_of(problem, "caller")
    copied = SocpProblem(
        problem.hessian.copy(), problem.linear, problem.constraints * 2.0, problem.rhs + 1.0, problem.dims,
        None if problem.stage is None else problem.stage.copy(), problem.eliminable,
    )  # fmt: skip
    assert solve_module.structure_of(copied, "caller") is first
    scaled = SocpProblem(problem.hessian * 2.0, problem.linear, problem.constraints, problem.rhs, problem.dims,
                         problem.stage, problem.eliminable)  # fmt: skip
    assert problem.stage is not None
    restaged = problem.stage.copy()
    restaged[-1] = restaged[-1] - 1  # a slack column moved to the previous stage: still staged
    moved = SocpProblem(problem.hessian, problem.linear, problem.constraints, problem.rhs, problem.dims, restaged,
                        problem.eliminable)  # fmt: skip
    for other in (scaled, moved):
        assert solve_module.structure_of(other, "caller") is not first


def test_at_a_first_guess_only_the_marked_cones_are_left_out(monkeypatch: pytest.MonkeyPatch) -> None:
    """From a primal guess without multipliers, a rule that marks no cone for a first guess leaves none out; one
    that marks every other cone leaves out only marked ones (those further inside than 1.5 times the threshold
    at the guess, computed directly), and the solution is feasible for the whole problem to 1e-6 with
    Clarabel's objective on the whole problem to 1e-6 relative."""
    monkeypatch.setattr(screen, "MIN_CONES", 0)
    problem, x0 = staged_problem(8, 30, 3, 3, False)
    _, reference = clarabel_reference(problem)
    count = len(problem.dims.soc)
    marked = np.arange(count) % 2 == 0
    for first_guess in (np.zeros(count, dtype=bool), marked):
        rule = ScreenRule(
            np.full(count, Margin.EIGENVALUE, dtype=np.int64), np.full(count, 0.2), np.ones(count),
            np.full(count, -1, dtype=np.int64), first_guess,
        )  # fmt: skip
        screened = SocpProblem(
            problem.hessian, problem.linear, problem.constraints, problem.rhs, problem.dims, problem.stage,
            problem.eliminable, rule,
        )  # fmt: skip
        expected = first_guess & (screen.margins(problem, rule, x0) > 0.2 * screen.NEW_LAYOUT)
        solution = solve_socp(screened, Start(x=x0))
        assert solution.history[0].left_out == int(expected.sum())
        assert cone_violation(problem, solution.x) <= 1e-6
        assert abs(solution.objective - reference) <= 1e-6 * max(1.0, abs(reference))
    assert expected.any()


@settings(max_examples=examples(30), deadline=None)
@given(seed=st.integers(0, 10**6), scale=st.floats(0.0, 2.0))
def test_quadratic_margin_is_the_spare_of_the_quadratic_constraint(seed: int, scale: float) -> None:
    """A QUADRATIC margin of the cone ((t + 1) / 2, w, (t - 1) / 2) at random t, w equals (t - |w|^2) times the
    scale, +inf at scale 0; an EIGENVALUE margin equals s_0 - |s_1..| (computed directly)."""
    rng = np.random.default_rng(seed)
    t, w = rng.normal(), rng.normal(size=2)
    quadratic = np.concatenate([[(t + 1) / 2], w, [(t - 1) / 2]])
    other = rng.normal(size=3)
    s = np.concatenate([quadratic, other])
    problem = SocpProblem(sp.csc_matrix((1, 1)), np.zeros(1), sp.csc_matrix((7, 1)), s, ConeDims(0, 0, (4, 3)))
    rule = ScreenRule(
        np.array([Margin.QUADRATIC, Margin.EIGENVALUE], dtype=np.int64), np.zeros(2), np.array([scale, 1.0]),
        np.full(2, -1, dtype=np.int64),
    )  # fmt: skip
    margin = screen.margins(problem, rule, np.zeros(1))
    expected = (t - w @ w) * scale if scale > 0 else np.inf
    assert margin[0] == pytest.approx(expected, rel=1e-12, abs=1e-12)
    assert margin[1] == pytest.approx(other[0] - np.linalg.norm(other[1:]), rel=1e-12, abs=1e-12)
