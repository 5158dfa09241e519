"""Oracles for fppsca's inexact intermediate subproblems (methods/fppsca/solver.py ``INTERMEDIATE_TOLERANCE``):
a subproblem solved to the looser tolerance and continued (``subsolve.polish``, ``conic.resume_socp``) reaches the
same optimum as one solved to the default tolerance, and the plans equal those of every subproblem solved to it."""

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
from baloco.conic import SolveStatus, clarabel_cones, clarabel_settings, ipm, kkt
from baloco.methods.fppsca import FppscaOptions, FppscaSolver, build, socp, solver, subsolve
from baloco.model import long_walk
from builders import builtin, examples

LOOSE = 1e-4  # looser than ipm.REDUCED_TOLERANCE: such a stop is accepted, not a failure


def filled(scenario: baloco.Scenario, noise: float, seed: int) -> tuple[socp.Subproblem, FppscaSolver]:
    """The first subproblem of ``scenario`` about a first iterate perturbed by ``noise``, filled, and its solver."""
    fpp = FppscaSolver(build(scenario), FppscaOptions())
    com, acc, _ = fpp.initial_guess()
    rng = np.random.default_rng(seed)
    com[1:] += rng.normal(0.0, noise, com[1:].shape)
    facets = fpp.facets(com, acc)
    sub = fpp.assemble(np.array([f.size for f in facets], dtype=np.int64))
    socp.fill(fpp.problem, sub, facets, com, acc, fpp.options.scaling, fpp.gravity_rows)
    return sub, fpp


def clarabel_cost(sub: socp.Subproblem) -> float:
    """Clarabel's optimal objective on the subproblem's data, default settings."""
    found = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, clarabel_cones(sub.dims), clarabel_settings()).solve()
    assert str(found.status) == "Solved"
    return float(found.obj_val)


def cost(sub: socp.Subproblem, x: np.ndarray) -> float:
    full = sub.p + sp.triu(sub.p, k=1).T
    return float(0.5 * x @ (full @ x) + sub.q @ x)


@pytest.mark.slow
@settings(max_examples=examples(12), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(steps=st.integers(1, 3), noise=st.floats(0.0, 0.03), seed=st.integers(0, 1000), tracking=st.floats(0.1, 10.0))
def test_a_resumed_loose_solve_reaches_clarabels_optimum(steps: int, noise: float, seed: int, tracking: float) -> None:
    """On random subproblems, a solve to 1e-6 continued from its own point meets the default test (status SOLVED)
    and its objective equals Clarabel's to 1e-6 relative, as a solve to the default tolerance does."""
    scenario = long_walk(steps, initial_height=0.75)
    scenario = replace(scenario, weights=replace(scenario.weights, tracking=tracking))
    sub, fpp = filled(scenario, noise, seed)
    com, acc, _ = fpp.initial_guess()
    subsolve.solve(sub, subsolve.guess(sub, com, acc), None, solver.INTERMEDIATE_TOLERANCE)
    assert sub.solution is not None and sub.solution.backend == "ipm"
    loose = sub.solution
    x = subsolve.polish(sub)
    assert sub.solution is not loose and sub.solution.status is SolveStatus.SOLVED
    reference = clarabel_cost(sub)
    assert abs(cost(sub, x) - reference) <= 1e-6 * max(1.0, abs(reference))


def test_a_stop_at_a_tolerance_above_the_reduced_one_is_accepted() -> None:
    """ipm.solve to a tolerance looser than REDUCED_TOLERANCE returns a point whose worst residual is within it
    (not a SolverError), and its objective is Clarabel's to that tolerance relative."""
    sub, _ = filled(builtin("fpp-walk"), 0.01, 1)
    structure = kkt.KktStructure.of(sub.p, sub.a, sub.dims, sub.layout.sample, subsolve.slack_columns(sub), "fppsca")
    data = ipm.ConicData(structure, sub.q, sub.a, sub.b)
    point = ipm.solve(data, None, "fppsca", "SOCP", LOOSE)
    assert point.residual <= LOOSE
    reference = clarabel_cost(sub)
    assert abs(cost(sub, point.x) - reference) <= 10 * LOOSE * max(1.0, abs(reference))


def _plans(name: str, monkeypatch: pytest.MonkeyPatch, **options: Any) -> tuple[baloco.Trajectory, baloco.Trajectory]:
    """The plan of ``name`` as fppsca makes it, and with every subproblem solved to the default tolerance."""
    scenario = builtin(name)
    fast = baloco.solve(scenario, method="fppsca", **options)
    with monkeypatch.context() as patch:
        patch.setattr(solver, "INTERMEDIATE_TOLERANCE", ipm.TOLERANCE)
        reference = baloco.solve(scenario, method="fppsca", **options)
    return fast, reference


@pytest.mark.parametrize("name", ["fpp-walk", "fpp-walk-hand", "stairs", "walk", "jump"])
def test_plans_equal_those_of_subproblems_all_solved_to_the_default_tolerance(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """On built-in scenarios the plan has the status, subproblem count and termination of the plan whose every
    subproblem is solved to 1e-8, its J2 to 1e-5 relative and its CoM to 2e-5 m (the bounds by which the two
    backends' plans agree: tests/methods/test_ipm.py)."""
    fast, reference = _plans(name, monkeypatch)
    assert fast.status is reference.status and fast.solver.termination is reference.solver.termination
    assert len(fast.solver.iterations) == len(reference.solver.iterations)
    assert fast.details.jerk_plan is not None and reference.details.jerk_plan is not None
    expected = reference.details.jerk_plan.objective
    assert abs(fast.details.jerk_plan.objective - expected) <= 1e-5 * expected
    assert np.abs(fast.com - reference.com).max() <= 2e-5


def test_the_last_of_a_fixed_count_of_subproblems_is_solved_to_the_default_tolerance() -> None:
    """With ``subproblems=2`` (no early stop) the last subproblem's solution meets the default test (SOLVED),
    though the first was solved to the looser tolerance."""
    fpp = FppscaSolver(build(builtin("fpp-walk")), FppscaOptions(subproblems=2))
    fpp.run()
    assert fpp.solved is not None and fpp.solved.solution.status is SolveStatus.SOLVED
    assert fpp.solved.solution.history[-1].iterations > 0 and len(fpp.solver_iterations) == 2
