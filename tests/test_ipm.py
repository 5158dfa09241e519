"""Oracles for fppsca's banded interior-point method (methods/fppsca/ipm.py, kkt.py, band.py, cones.py)."""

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
from baloco.exceptions import SolverError
from baloco.methods import conic
from baloco.methods.fppsca import FppscaOptions, FppscaSolver, band, build, cones, ipm, kkt, screen, socp
from baloco.studies.longwalk import long_walk
from baloco.trajectory import Status, Termination

cones.compile_kernels()  # the tests call the kernels directly, compiled as the solver runs them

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
    solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, conic.settings()).solve()
    assert str(solution.status) == "Solved"
    return np.asarray(solution.x), float(solution.obj_val)


def conic_data(sub: socp.Subproblem) -> ipm.ConicData:
    stage, slack = screen.stages(sub)
    structure = kkt.KktStructure.of(sub.p, sub.a, sub.dims, stage, slack)
    full = (sub.p + sp.triu(sub.p, k=1).T).tocsr()
    return ipm.ConicData(structure, full, sub.q, sub.a, sub.b)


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
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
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
    point = ipm.solve(conic_data(sub))
    assert cone_distance(sub, sub.b - sub.a @ point.x) <= 1e-6
    cost = objective(sub, point.x)
    assert abs(cost - reference_cost) <= 1e-6 * max(1.0, abs(reference_cost))
    assert np.abs(point.x - reference_x).max() <= 1e-3  # flat directions: x is fixed to ~sqrt(gap) only


@pytest.mark.parametrize("name", ["fpp-walk", "jump", "stairs"])
def test_ipm_point_satisfies_the_kkt_conditions(name: str) -> None:
    """At the returned point, computed independently from Clarabel's data: A x + s = b, s and z in their cones,
    P x + q + A'(y, z) = 0 and s'z = 0, each to 1e-6 of the data's scale."""
    sub = subproblem(baloco.load_scenario(name), 0.01, 3)
    data = conic_data(sub)
    point = ipm.solve(data)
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
    scenario = replace(baloco.load_scenario("fpp-walk"), final_velocity=np.zeros(3))
    sub = subproblem(scenario, 0.01, 2)
    data = conic_data(sub)
    assert len(data.structure.border) == 3
    _, reference_cost = clarabel_solution(sub)
    point = ipm.solve(data)
    assert cone_distance(sub, sub.b - sub.a @ point.x) <= 1e-6
    assert abs(objective(sub, point.x) - reference_cost) <= 1e-6 * max(1.0, abs(reference_cost))


def test_primal_start_is_b_minus_a_x_pushed_into_the_cones() -> None:
    """primal_start's s is b - A x (scipy's product) on every inequality row, except that each cone whose
    smallest eigenvalue s_0 - |s_1| is below the margin has s_0 raised to reach it exactly."""
    sub = subproblem(baloco.load_scenario("fpp-walk"), 0.01, 4)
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
    sub = subproblem(baloco.load_scenario("fpp-walk"), min_normal_distance=50.0)
    with pytest.raises(SolverError) as info:
        ipm.solve(conic_data(sub))
    assert info.value.method == "fppsca"
    solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, conic.settings()).solve()
    assert "Infeasible" in str(solution.status)  # Clarabel agrees


@settings(max_examples=60, deadline=None)
@given(
    size=st.integers(1, 40),
    bandwidth=st.integers(1, 6),
    density=st.sampled_from([1.0, 0.5, 0.2]),
    seed=st.integers(0, 10**6),
)
def test_banded_ldl_solve_equals_a_dense_solve(size: int, bandwidth: int, density: float, seed: int) -> None:
    """L D L' in lower band storage over the envelope of the nonzeros, then the solve, equals numpy's dense
    solve on random SPD banded matrices, full or with random zero entries in the band."""
    rng = np.random.default_rng(seed)
    factor = np.tril(np.triu(rng.normal(size=(size, size)), -bandwidth // 2), 0)
    matrix = factor @ factor.T + 0.5 * np.eye(size)
    matrix = np.where(np.abs(np.subtract.outer(np.arange(size), np.arange(size))) <= bandwidth, matrix, 0.0)
    keep = np.tril(rng.random((size, size)) < density, -1)
    matrix = np.where(keep | keep.T | np.eye(size, dtype=bool), matrix, 0.0)
    matrix += (np.abs(matrix).sum(axis=1).max() + 1.0) * np.eye(size)  # diagonally dominant: SPD after the cut
    rows = bandwidth + 1
    storage = np.zeros(rows * size + 1)
    for j in range(size):
        for i in range(j, min(size, j + rows)):
            storage[(i - j) + j * rows] = matrix[i, j]
    positions = np.flatnonzero(storage[:-1])
    last = kkt.envelope([positions], rows, size)
    assert (last >= np.arange(size)).all() and (last <= np.minimum(np.arange(size) + bandwidth, size - 1)).all()
    assert band.ldl(storage, bandwidth, last) == -1
    rhs = rng.normal(size=size)
    np.testing.assert_allclose(
        band.band_solve(storage, bandwidth, last, rhs), np.linalg.solve(matrix, rhs), rtol=1e-9, atol=1e-10
    )


@pytest.mark.parametrize(("name", "free"), [("fpp-walk", False), ("walk", True)])
def test_reduced_kkt_solve_equals_the_dense_newton_system(name: str, free: bool) -> None:
    """The banded reduced solve (slacks eliminated, a final-velocity border) equals a dense solve of
    [P + G'W^2G, A_E'; A_E, 0] built from the data and the scaling's W^2 = beta^2 (2 w w' - J)."""
    scenario = baloco.load_scenario(name)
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
    beta, w, _ = cones.scaling(s, z)
    ext = np.concatenate([sub.a.data, [0.0]])
    factor = kkt.factor(structure, ext, beta, w)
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


def test_nesterov_todd_scaling_maps_s_and_z_to_the_same_point() -> None:
    """W s = W^-1 z = lambda, for random points inside second-order cones of dimension 1, 3 and 4 (padded)."""
    rng = np.random.default_rng(7)
    s = rng.normal(size=(30, 4))
    z = rng.normal(size=(30, 4))
    s[10:20, 1:] = 0.0  # non-negative rows
    z[10:20, 1:] = 0.0
    s[20:, 3] = 0.0  # dimension 3
    z[20:, 3] = 0.0
    s[:, 0] = np.linalg.norm(s[:, 1:], axis=1) + rng.uniform(0.01, 2.0, 30)
    z[:, 0] = np.linalg.norm(z[:, 1:], axis=1) + rng.uniform(0.01, 2.0, 30)
    beta, w, lam = cones.scaling(s, z)
    for c in range(30):  # W = beta [[w_0, w_1'], [w_1, I + w_1 w_1' / (1 + w_0)]], dense
        w0, w1 = w[c, 0], w[c, 1:]
        corner = np.eye(3) + np.outer(w1, w1) / (1 + w0)
        scaling = beta[c] * np.block([[np.array([[w0]]), w1[None, :]], [w1[:, None], corner]])
        np.testing.assert_allclose(scaling @ s[c], lam[c], atol=1e-12)
        np.testing.assert_allclose(np.linalg.solve(scaling, z[c]), lam[c], atol=1e-12)


def _inside_cones(rng: np.random.Generator, count: int) -> np.ndarray:
    """Random points inside cones of dimension 1, 3 and 4 (padded to 4 columns)."""
    u = rng.normal(size=(count, 4))
    u[: count // 3, 1:] = 0.0
    u[count // 3 : 2 * count // 3, 3] = 0.0
    u[:, 0] = np.linalg.norm(u[:, 1:], axis=1) + rng.uniform(0.01, 2.0, count)
    return u


def _jordan(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.concatenate([[u @ v], u[0] * v[1:] + v[0] * u[1:]])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), step=st.floats(0.05, 1.0), target=st.floats(1e-6, 1.0))
def test_centrality_correction_moves_the_trial_complementarity_into_the_band(
    seed: int, step: float, target: float
) -> None:
    """lambda o correction = t - v per cone, against a dense computation: v = (W s~) o (W^-1 z~) at the trial
    step, t its eigenvalues (from the spectral decomposition) clipped to [target / 10, 10 target], the
    e-component of t - v at least -10 target; cones already inside the band get no correction and are not
    listed as corrected."""
    rng = np.random.default_rng(seed)
    count = 24
    s, z = _inside_cones(rng, count), _inside_cones(rng, count)
    ds, dz = rng.normal(size=(count, 4)), rng.normal(size=(count, 4))
    ds[: count // 3, 1:] = dz[: count // 3, 1:] = 0.0
    ds[count // 3 : 2 * count // 3, 3] = dz[count // 3 : 2 * count // 3, 3] = 0.0
    beta, w, lam = cones.scaling(s, z)
    out, corrected = cones.centrality_correction(lam, beta, w, ds, dz, step, target, 10.0)
    outside = []
    for c in range(count):
        w0, w1 = w[c, 0], w[c, 1:]
        corner = np.eye(3) + np.outer(w1, w1) / (1 + w0)
        scaling = beta[c] * np.block([[np.array([[w0]]), w1[None, :]], [w1[:, None], corner]])
        v = _jordan(lam[c] + step * scaling @ ds[c], lam[c] + step * np.linalg.solve(scaling, dz[c]))
        tail = np.linalg.norm(v[1:])
        unit = v[1:] / tail if tail > 0 else np.zeros(3)
        eigen = np.array([v[0] + tail, v[0] - tail])
        clipped = np.clip(eigen, target / 10, 10 * target)
        wanted = np.concatenate([[clipped.mean()], unit * (clipped[0] - clipped[1]) / 2]) - v
        wanted[0] = max(wanted[0], -10 * target)
        if np.all(clipped == eigen):
            wanted[:] = 0.0
        else:
            outside.append(c)
        np.testing.assert_allclose(_jordan(lam[c], out[c]), wanted, atol=1e-9 * max(1.0, np.abs(v).max()))
    assert corrected.tolist() == outside


@pytest.mark.parametrize("name", BUILT_IN)
def test_ipm_and_clarabel_give_the_same_plan_on_the_built_ins(name: str) -> None:
    """solver='ipm' and solver='clarabel' give the same status, subproblem count and J2 (to 1e-5 relative) and
    CoM (to 5e-5 m) on every built-in scenario fppsca plans."""
    scenario = baloco.load_scenario(name)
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
    scenario = baloco.load_scenario("fpp-walk")
    reference = baloco.solve(scenario, method="fppsca", solver="clarabel")
    monkeypatch.setattr(ipm, "solve", _ipm_fails)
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

    monkeypatch.setattr(ipm, "solve", _ipm_fails)
    monkeypatch.setattr(clarabel, "DefaultSolver", Failing)
    scenario = baloco.load_scenario("fpp-walk")
    trajectory = baloco.solve(scenario, method="fppsca")
    assert trajectory.solver.termination is Termination.SOLVER_FAILED and "NumericalError" in trajectory.solver.message
    assert len(trajectory.com) == scenario.num_intervals + 1


@settings(max_examples=30, deadline=None)
@given(size=st.integers(1, 30), density=st.floats(0.0, 0.5), seed=st.integers(0, 10_000))
def test_symmetric_and_upper_triangle_equal_scipys(size: int, density: float, seed: int) -> None:
    """On random sparse matrices, kkt.upper_triangle equals sp.triu and kkt.symmetric of the upper triangle
    equals U + triu(U, 1)' (as dense arrays)."""
    matrix = sp.random(size, size, density=density, random_state=seed, format="csc")
    upper = sp.triu(matrix, format="csc")
    np.testing.assert_array_equal(kkt.upper_triangle(matrix).toarray(), upper.toarray())
    np.testing.assert_array_equal(kkt.symmetric(upper).toarray(), (upper + sp.triu(upper, k=1).T).toarray())


@settings(max_examples=30, deadline=None)
@given(rows=st.integers(1, 20), extra=st.integers(0, 10), columns=st.integers(1, 25), seed=st.integers(0, 10_000))
def test_equality_arrays_equal_scipys_row_slice(rows: int, extra: int, columns: int, seed: int) -> None:
    """ipm.equality_arrays of a random csc matrix equal scipy's CSR of its first rows and of their transpose."""
    matrix = sp.random(rows + extra, columns, density=0.3, random_state=seed, format="csc")
    matrix.sort_indices()
    own, transposed = ipm.equality_arrays(matrix, rows)
    top = matrix[:rows].tocsr()
    top.sort_indices()
    flipped = top.T.tocsr()
    flipped.sort_indices()
    for arrays, expected in ((own, top), (transposed, flipped)):
        np.testing.assert_array_equal(arrays[0], expected.indptr)
        np.testing.assert_array_equal(arrays[1], expected.indices)
        np.testing.assert_array_equal(arrays[2], expected.data)
