"""Oracles for baloco.conic's banded interior-point method (conic/ipm.py, kkt.py) on fppsca's subproblems, and
fppsca's use of it (both backends, the fallback to Clarabel); its kernels alone: tests/test_conic_band.py."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import baloco
from baloco.conic import clarabel_cones, clarabel_settings, compile_kernels, cones, ipm, kkt
from baloco.exceptions import SolverError
from baloco.methods.fppsca import FppscaOptions, FppscaSolver, build, socp, subsolve
from baloco.model import long_walk
from baloco.trajectory import Status, Termination
from builders import builtin, examples

compile_kernels()  # the tests call the kernels directly, compiled as the solver runs them

BUILT_IN = ["fpp-walk", "fpp-walk-hand", "stairs", "walk", "walk-hand", "jump", "stairs-grasp"]


def subproblem(scenario: baloco.Scenario, noise: float = 0.0, seed: int = 0, **options: Any) -> socp.Subproblem:
    """The first subproblem of ``scenario`` about a first iterate perturbed by ``noise`` [m, m/s^2], filled."""
    solver = FppscaSolver(build(scenario), FppscaOptions(**options))
    com, acc, _ = solver.initial_guess()
    rng = np.random.default_rng(seed)
    com[1:] += rng.normal(0.0, noise, com[1:].shape)
    acc[1:] += rng.normal(0.0, 10 * noise, acc[1:].shape) * ~solver.problem.flight[1:, None]
    solver.screening = bool(options.get("screen", False))
    facets = solver.facets(com, acc)
    sub = solver.assemble(np.array([f.size for f in facets], dtype=np.int64))
    socp.fill(solver.problem, sub, facets, com, acc, solver.options.scaling, solver.gravity_rows)
    return sub


def clarabel_solution(sub: socp.Subproblem) -> tuple[np.ndarray, float]:
    """Clarabel's x and objective on the subproblem's data, default settings."""
    cones_ = clarabel_cones(sub.dims)
    solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, cones_, clarabel_settings()).solve()
    assert str(solution.status) == "Solved"
    return np.asarray(solution.x), float(solution.obj_val)


def conic_data(sub: socp.Subproblem) -> ipm.ConicData:
    """The interior-point method's data of the whole subproblem (every cone), its stages fppsca's."""
    structure = kkt.KktStructure.of(sub.p, sub.a, sub.dims, sub.layout.sample, subsolve.slack_columns(sub), "fppsca")
    return ipm.ConicData(structure, sub.q, sub.a, sub.b)


def objective(sub: socp.Subproblem, x: np.ndarray) -> float:
    full = sub.p + sp.triu(sub.p, k=1).T
    return float(0.5 * x @ (full @ x) + sub.q @ x)


def cone_distance(sub: socp.Subproblem, slack: np.ndarray) -> float:
    """Largest violation of s in the subproblem's cones (zero rows = 0, non-negative, second-order)."""
    dims = sub.dims
    worst = float(np.abs(slack[: dims.zero]).max(initial=0.0))
    row = dims.zero
    worst = max(worst, float(-slack[row : row + dims.nonneg].min(initial=0.0)))
    row += dims.nonneg
    for dim in dims.soc:
        block = slack[row : row + dim]
        worst = max(worst, float(np.linalg.norm(block[1:]) - block[0]))
        row += dim
    return worst


def flat_cones(structure: kkt.KktStructure, blocks: np.ndarray) -> np.ndarray:
    """Padded cone blocks ``(c, M)`` back to inequality rows."""
    out = np.zeros(structure.num_inequalities + 1)
    out[structure.cones.rows] = blocks
    return out[:-1]


@pytest.mark.slow
@settings(max_examples=examples(15), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    steps=st.integers(1, 2),
    noise=st.floats(0.0, 0.03),
    seed=st.integers(0, 1000),
    tracking=st.floats(0.1, 10.0),
    screen=st.booleans(),
    free_start=st.booleans(),
)
def test_ipm_reaches_clarabels_optimum_on_random_subproblems(
    steps: int, noise: float, seed: int, tracking: float, screen: bool, free_start: bool
) -> None:
    """On random subproblems (short walks, perturbed iterates, weights, screening, free a_0) the IPM's point is
    feasible to 1e-6 and its objective equals Clarabel's to 1e-6 relative (the SOCP optimum is unique in value)."""
    scenario = long_walk(steps, initial_height=0.75)
    changes: dict[str, Any] = {"weights": replace(scenario.weights, tracking=tracking)}
    if free_start:
        changes["initial_acceleration"] = None
    scenario = replace(scenario, **changes)
    sub = subproblem(scenario, noise, seed, screen=screen)
    reference_x, reference_cost = clarabel_solution(sub)
    point = ipm.solve(conic_data(sub), None, "fppsca", "SOCP")
    assert cone_distance(sub, sub.b - sub.a @ point.x) <= 1e-6
    cost = objective(sub, point.x)
    assert abs(cost - reference_cost) <= 1e-6 * max(1.0, abs(reference_cost))
    assert np.abs(point.x - reference_x).max() <= 1e-3  # flat directions: x is fixed to ~sqrt(gap) only


@pytest.mark.parametrize("name", ["fpp-walk", "jump", "stairs"])
def test_ipm_point_satisfies_the_kkt_conditions(name: str) -> None:
    """At the returned point, computed independently from Clarabel's data: A x + s = b, s and z in their cones,
    P x + q + A'(y, z) = 0 and s'z = 0, each to 1e-6 of the data's scale."""
    sub = subproblem(builtin(name), 0.01, 3)
    data = conic_data(sub)
    point = ipm.solve(data, None, "fppsca", "SOCP")
    st_ = data.structure
    slack = np.concatenate([np.zeros(sub.dims.zero), flat_cones(st_, point.s)])
    multipliers = np.concatenate([point.y, flat_cones(st_, point.z)])
    scale = max(1.0, float(np.abs(sub.b).max()), float(np.abs(point.x).max()))
    assert np.abs(sub.a @ point.x + slack - sub.b).max() <= 1e-6 * scale
    assert (
        cone_distance(sub, slack) <= 1e-9
        and cone_distance(sub, np.where(np.arange(len(slack)) < sub.dims.zero, 0.0, multipliers)) <= 1e-9
    )
    full = sub.p + sp.triu(sub.p, k=1).T
    dual = full @ point.x + sub.q + sub.a.T @ multipliers
    assert np.abs(dual).max() <= 1e-6 * max(1.0, float(np.abs(sub.q).max()))
    assert abs(float(slack @ multipliers)) <= 1e-6 * max(1.0, abs(objective(sub, point.x)))


def test_ipm_with_a_border_reaches_clarabels_optimum() -> None:
    """With a final-velocity constraint (equality rows bordering the band), the IPM's objective equals Clarabel's
    to 1e-6 relative and its point is feasible to 1e-6."""
    scenario = replace(builtin("fpp-walk"), final_velocity=np.zeros(3))
    sub = subproblem(scenario, 0.01, 2)
    data = conic_data(sub)
    assert len(data.structure.border) == 3
    _, reference_cost = clarabel_solution(sub)
    point = ipm.solve(data, None, "fppsca", "SOCP")
    assert cone_distance(sub, sub.b - sub.a @ point.x) <= 1e-6
    assert abs(objective(sub, point.x) - reference_cost) <= 1e-6 * max(1.0, abs(reference_cost))


def test_primal_start_is_b_minus_a_x_pushed_into_the_cones() -> None:
    """primal_start's s is b - A x (scipy's product) on every inequality row, except that each cone whose
    smallest eigenvalue s_0 - |s_1| is below the margin has s_0 raised to reach it exactly."""
    sub = subproblem(builtin("fpp-walk"), 0.01, 4)
    data = conic_data(sub)
    x = np.random.default_rng(3).normal(size=sub.a.shape[1])
    margin = 0.05
    got = flat_cones(data.structure, ipm.primal_start(data, x, margin).s)
    expected = (sub.b - sub.a @ x)[sub.dims.zero :]
    first = np.concatenate([np.arange(sub.dims.nonneg), sub.dims.nonneg + np.cumsum((0, *sub.dims.soc))[:-1]])
    others = np.setdiff1d(np.arange(len(expected)), first)
    np.testing.assert_array_equal(got[others], expected[others])
    row = sub.dims.nonneg
    eigen = list(got[: sub.dims.nonneg] - margin)
    for dim in sub.dims.soc:
        eigen.append(got[row] - np.linalg.norm(got[row + 1 : row + dim]) - margin)
        row += dim
    lifted = got[first] != expected[first]
    assert (np.array(eigen) >= -1e-12).all()
    np.testing.assert_allclose(np.array(eigen)[lifted], 0.0, atol=1e-12)


def test_infeasible_subproblem_raises_solver_error() -> None:
    """A subproblem whose CoM must be 50 m above the feet one sample after rest has no feasible point: SolverError."""
    sub = subproblem(builtin("fpp-walk"), min_normal_distance=50.0)
    with pytest.raises(SolverError) as info:
        ipm.solve(conic_data(sub), None, "fppsca", "SOCP")
    assert info.value.method == "fppsca"
    cones_ = clarabel_cones(sub.dims)
    solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, cones_, clarabel_settings()).solve()
    assert "Infeasible" in str(solution.status)  # Clarabel agrees


@pytest.mark.parametrize(("name", "free"), [("fpp-walk", False), ("walk", True)])
def test_reduced_kkt_solve_equals_the_dense_newton_system(name: str, free: bool) -> None:
    """The banded reduced solve (slacks eliminated, a final-velocity border) equals a dense solve of
    [P + G'W^2G, A_E'; A_E, 0] built from the data and the scaling's W^2 = beta^2 (2 w w' - J)."""
    scenario = builtin(name)
    changes: dict[str, Any] = {"final_velocity": np.zeros(3)}
    if free:
        changes["initial_acceleration"] = None
    scenario = replace(scenario, **changes)
    sub = subproblem(scenario, 0.01, 5)
    data = conic_data(sub)
    structure = data.structure
    assert len(structure.border) == 3
    rng = np.random.default_rng(1)
    count, dim = structure.cones.rows.shape
    s = np.abs(rng.normal(size=(count, dim))) * 0.1
    s[:, 0] = np.linalg.norm(s[:, 1:], axis=1) + rng.uniform(0.1, 1.0, count)
    z = np.abs(rng.normal(size=(count, dim))) * 0.1
    z[:, 0] = np.linalg.norm(z[:, 1:], axis=1) + rng.uniform(0.1, 1.0, count)
    pad = structure.cones.rows >= structure.num_inequalities
    s[pad], z[pad] = 0.0, 0.0
    beta, w, _, _, _ = cones.scaling(s, z, structure.cones.dims)
    ext = np.concatenate([sub.a.data, [0.0]])
    factor = kkt.factor(structure, ext, beta, w, "fppsca")
    m_e = sub.dims.zero
    g = sub.a[m_e:].toarray()
    j = -np.eye(dim)
    j[0, 0] = 1.0
    w2_blocks = (beta**2)[:, None, None] * (2 * w[:, :, None] * w[:, None, :] - j)
    w2 = np.zeros((structure.num_inequalities + 1,) * 2)
    rows = structure.cones.rows
    for c in range(count):
        w2[np.ix_(rows[c], rows[c])] += w2_blocks[c]
    w2 = w2[:-1, :-1]
    hessian = (sub.p + sp.triu(sub.p, k=1).T).toarray() + g.T @ w2 @ g
    equalities = sub.a[:m_e].toarray()
    dense = np.block([[hessian, equalities.T], [equalities, np.zeros((m_e, m_e))]])
    rhs_x, rhs_y = rng.normal(size=structure.num_columns), rng.normal(size=m_e)
    expected = np.linalg.solve(dense, np.concatenate([rhs_x, rhs_y]))
    step, dual = factor.solve(rhs_x, rhs_y)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(np.concatenate([step, dual]), expected, atol=1e-7 * scale)


@pytest.mark.parametrize("name", BUILT_IN)
def test_ipm_and_clarabel_give_the_same_plan_on_the_built_ins(name: str) -> None:
    """solver='ipm' and solver='clarabel' give the same status, subproblem count and J2 (to 1e-5 relative) and
    CoM (to 5e-5 m) on every built-in scenario fppsca plans."""
    scenario = builtin(name)
    fast = baloco.solve(scenario, method="fppsca", solver="ipm")
    reference = baloco.solve(scenario, method="fppsca", solver="clarabel")
    assert fast.status is reference.status and len(fast.solver.iterations) == len(reference.solver.iterations)
    assert fast.details.jerk_plan is not None and reference.details.jerk_plan is not None
    assert (
        abs(fast.details.jerk_plan.objective - reference.details.jerk_plan.objective)
        <= 1e-5 * reference.details.jerk_plan.objective
    )
    assert np.abs(fast.com - reference.com).max() <= 5e-5
    assert reference.status is Status.BALANCED or name == "stairs-grasp"


def test_solver_option_is_checked() -> None:
    """An unknown solver name is an OptionError naming the option."""
    with pytest.raises(baloco.OptionError) as info:
        FppscaOptions(solver="cvxopt")  # type: ignore[arg-type]
    assert info.value.option == "solver"


def _ipm_fails(*_args: Any, **_kwargs: Any) -> ipm.Point:
    raise SolverError("fppsca", "interior-point method did not converge (forced)")


def test_a_failed_interior_point_solve_falls_back_to_clarabel(monkeypatch: pytest.MonkeyPatch) -> None:
    """When the IPM raises SolverError, Clarabel solves the subproblems: the plan is the solver='clarabel' one
    (same status and subproblem count, J2 to 1e-5 relative)."""
    scenario = builtin("fpp-walk")
    reference = baloco.solve(scenario, method="fppsca", solver="clarabel")
    monkeypatch.setattr(ipm.Prepared, "solve", _ipm_fails)
    fallback = baloco.solve(scenario, method="fppsca")
    assert fallback.status is reference.status and len(fallback.solver.iterations) == len(reference.solver.iterations)
    assert fallback.details.jerk_plan is not None and reference.details.jerk_plan is not None
    assert (
        abs(fallback.details.jerk_plan.objective - reference.details.jerk_plan.objective)
        <= 1e-5 * reference.details.jerk_plan.objective
    )


def test_when_both_solvers_fail_the_plan_reports_solver_failed(monkeypatch: pytest.MonkeyPatch) -> None:
    """With the IPM and Clarabel both failing, the default solve returns a full trajectory, SOLVER_FAILED,
    with Clarabel's status in the message."""

    class Failing:
        def __init__(self, *_args: Any) -> None:
            pass

        def solve(self) -> Any:
            return type("Solution", (), {"status": "NumericalError", "iterations": 0, "x": []})()

    monkeypatch.setattr(ipm.Prepared, "solve", _ipm_fails)
    monkeypatch.setattr(clarabel, "DefaultSolver", Failing)
    scenario = builtin("fpp-walk")
    trajectory = baloco.solve(scenario, method="fppsca")
    assert trajectory.solver.termination is Termination.SOLVER_FAILED and "NumericalError" in trajectory.solver.message
    assert len(trajectory.com) == scenario.num_intervals + 1
