"""The interior-point method's start from known multipliers (the previous control period's, another layout's)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp

import baloco
from baloco.conic import SocpSettings, compile_kernels, ipm, kkt, solve_socp
from baloco.control import mpc
from baloco.control.plant import State
from baloco.methods import WarmStart, fppsca
from baloco.methods.fppsca import FppscaOptions, FppscaSolver, build, rows, socp, subsolve
from baloco.trajectory import RowMultipliers, Trajectory
from builders import builtin

compile_kernels()

HORIZON = 1.6  # [s] the closed loop's default preview


def windows() -> tuple[baloco.Scenario, Trajectory, baloco.Scenario]:
    """The walk's window at 0, its plan, and the next window one period later from the plan's state there."""
    scenario = builtin("walk")
    rest = State(0.0, scenario.initial_position, scenario.initial_velocity, scenario.initial_acceleration)
    first = mpc.cut_window(scenario, 0.0, HORIZON, rest, free_start=True)
    plan = mpc.solve(first, method="fppsca", terminal=False)
    dt = scenario.dt
    moved = State(dt, plan.com[1] + 0.003, plan.com_velocity[1], plan.com_acceleration[1])  # a measurement 3 mm off
    return first, plan, mpc.cut_window(scenario, dt, HORIZON, moved, free_start=True)


def first_subproblem(window: baloco.Scenario, plan: Trajectory) -> tuple[socp.Subproblem, np.ndarray, WarmStart]:
    """The next window's first subproblem (warm-started from ``plan``), filled, its iterate's columns and the
    warm start."""
    options = FppscaOptions()
    warm = fppsca.warm_start(plan)
    solver = FppscaSolver(build(window), options, warm)
    com, acc, _ = solver.initial_guess()
    solver.screening = False
    facets = solver.facets(com, acc)
    sub = solver.assemble(np.array([f.size for f in facets], dtype=np.int64))
    socp.fill(solver.problem, sub, facets, com, acc, options.scaling, solver.gravity_rows)
    return sub, subsolve.guess(sub, com, acc), warm


def conic_data(sub: socp.Subproblem) -> ipm.ConicData:
    """The interior-point method's data of the whole subproblem, its stages fppsca's."""
    slack = subsolve.slack_columns(sub)
    structure = kkt.KktStructure.of(sub.p, sub.a, sub.dims, sub.layout.sample, slack, "fppsca")
    return ipm.ConicData(structure, sub.q, sub.a, sub.b)


def cost(sub: socp.Subproblem, x: np.ndarray) -> float:
    full = sub.p + sp.triu(sub.p, k=1).T
    return float(0.5 * x @ (full @ x) + sub.q @ x)


def test_started_from_the_previous_periods_multipliers_the_subproblem_has_the_same_optimum() -> None:
    """The next window's first subproblem, solved from its iterate alone and from its iterate with the previous
    plan's multipliers shifted by one period, reaches the same optimum (objective to 1e-7 relative, the CoM
    columns to 1e-3) and the same one as Clarabel's default solver."""
    _first, plan, window = windows()
    sub, guess, warm_start = first_subproblem(window, plan)
    assert warm_start.dual_start is not None
    data = conic_data(sub)
    cold = ipm.solve(data, ipm.primal_start(data, guess), "fppsca", "SOCP")
    warm = ipm.solve(
        data, ipm.primal_dual_start(data, guess, *rows.matched(sub.row_keys, warm_start.dual_start)), "fppsca", "SOCP"
    )
    reference = solve_socp(subsolve.conic_problem(sub), settings=SocpSettings("clarabel")).x
    for x in (warm.x, reference):
        assert abs(cost(sub, x) - cost(sub, cold.x)) <= 1e-7 * max(1.0, abs(cost(sub, cold.x)))
        columns = np.concatenate([sub.layout.x[1:].ravel(), sub.layout.a[1:].ravel()])
        assert np.abs(x[columns] - cold.x[columns]).max() <= 1e-3  # flat directions: fixed to ~sqrt(gap) only


def test_a_window_planned_from_the_previous_multipliers_is_the_same_plan() -> None:
    """The next window's plan with and without the previous plan's multipliers (``dual_start``): the same
    status, J2 to 1e-6 relative and CoM to 1e-5 m (the subproblems are the same, solved to tolerance)."""
    _first, plan, window = windows()
    start = fppsca.warm_start(plan)
    assert start.dual_start is not None
    warm = mpc.solve(window, method="fppsca", terminal=False, warm_start=start)
    cold = mpc.solve(window, method="fppsca", terminal=False, warm_start=replace(start, dual_start=None))
    assert warm.status == cold.status and warm.is_balanced == cold.is_balanced
    assert warm.details.jerk_plan is not None and cold.details.jerk_plan is not None
    assert abs(warm.details.jerk_plan.objective - cold.details.jerk_plan.objective) <= 1e-6 * abs(
        cold.details.jerk_plan.objective
    )
    assert np.abs(warm.com - cold.com).max() <= 1e-5


def test_row_keys_name_every_row_once_and_match_themselves() -> None:
    """A subproblem's row keys are distinct, and its own multipliers looked up by them come back exactly, each
    found (the lookup is the identity on the same layout)."""
    _first, plan, window = windows()
    sub, _guess, _options = first_subproblem(window, plan)
    keys = sub.row_keys
    assert len(keys) == sub.a.shape[0] and len(np.unique(keys, axis=0)) == len(keys)
    values = np.random.default_rng(1).normal(size=len(keys))
    found, known = rows.matched(keys, RowMultipliers(keys[::-1].copy(), values[::-1].copy()))
    assert known.all()
    np.testing.assert_array_equal(found, values)


def test_shifted_multipliers_move_every_row_one_sample_earlier() -> None:
    """Shifting by one sample lowers each key's sample by one, keeps family and place, and drops sample 0's rows."""
    keys = np.array([[0, 0, 0], [0, 1, 2], [9, 3, 1]], dtype=np.int64)
    shifted = RowMultipliers(keys, np.array([1.0, 2.0, 3.0])).shifted(1)
    np.testing.assert_array_equal(shifted.keys, [[0, 0, 2], [9, 2, 1]])
    np.testing.assert_array_equal(shifted.values, [2.0, 3.0])


def test_dynamics_rows_are_named_by_their_latest_sample() -> None:
    """The rows of the exact integrator x_{i+2} - 2 x_{i+1} + x_i = ... are 3 per sample 1..K (x_1's equation is
    sample 1's), so that a later window's row of the same times has the same name shifted."""
    _first, plan, window = windows()
    sub, _guess, _options = first_subproblem(window, plan)
    dynamics = sub.row_keys[sub.row_keys[:, 0] == rows.ROW_FAMILIES.index("dynamics")]
    k = window.num_intervals
    np.testing.assert_array_equal(np.sort(dynamics[:, 1]), np.repeat(np.arange(1, k + 1), 3))


def test_dual_start_is_checked() -> None:
    """A warm start's ``dual_start`` that is not RowMultipliers is refused with an OptionError naming it."""
    with pytest.raises(baloco.exceptions.OptionError, match="dual_start"):
        WarmStart(dual_start=np.zeros(3))  # type: ignore[arg-type]
