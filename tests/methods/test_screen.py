"""Oracles for the cones the interior-point method leaves out of fppsca's subproblems (conic/screen.py, the rule
of methods/fppsca/subsolve.py)."""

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
from baloco.conic import clarabel_cones, clarabel_settings, kkt, screen
from baloco.conic.solve import structure_of
from baloco.methods.fppsca import FppscaOptions, FppscaSolver, build, socp, subsolve
from baloco.methods.fppsca.rows import ROW_FAMILIES
from baloco.model import long_walk
from builders import builtin, examples


def filled(name: str) -> tuple[socp.Subproblem, np.ndarray]:
    """The first subproblem of ``name`` filled about the first guess, and the guess's columns."""
    solver = FppscaSolver(build(builtin(name)), FppscaOptions())
    com, acc, _ = solver.initial_guess()
    facets = solver.facets(com, acc)
    sub = solver.assemble(np.array([f.size for f in facets], dtype=np.int64))
    socp.fill(solver.problem, sub, facets, com, acc, solver.options.scaling, solver.gravity_rows)
    return sub, subsolve.guess(sub, com, acc)


def smallest_eigenvalues(sub: socp.Subproblem, x: np.ndarray) -> np.ndarray:
    """s_0 - |s_1| of b - A x on every second-order cone, computed row by row."""
    s = sub.b - sub.a @ x
    row, out = sub.dims.zero + sub.dims.nonneg, []
    for dim in sub.dims.soc:
        out.append(s[row] - np.linalg.norm(s[row + 1 : row + dim]))
        row += dim
    return np.array(out)


def full_solution(sub: socp.Subproblem) -> tuple[np.ndarray, float]:
    """Clarabel's x and objective on the whole subproblem (every cone), default settings."""
    cones = clarabel_cones(sub.dims)
    solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, cones, clarabel_settings()).solve()
    assert str(solution.status) == "Solved"
    return np.asarray(solution.x), float(solution.obj_val)


def objective(sub: socp.Subproblem, x: np.ndarray) -> float:
    full = sub.p + sp.triu(sub.p, k=1).T
    return float(0.5 * x @ (full @ x) + sub.q @ x)


@settings(max_examples=examples(25), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(["fpp-walk", "jump", "stairs"]), noise=st.floats(0.0, 0.3), seed=st.integers(0, 10**6))
def test_a_margin_is_nonnegative_exactly_where_the_cone_holds(name: str, noise: float, seed: int) -> None:
    """At random columns, a facet or friction cone's margin is >= 0 exactly where s = b - A x is in the cone
    (s_0 >= |s_1|), and a friction cone's margin is s_0 - |s_1| itself."""
    sub, x = filled(name)
    x = x + np.random.default_rng(seed).normal(0.0, noise, x.shape)
    margins = screen.margins(subsolve.conic_problem(sub), subsolve.screen_rule(sub), x)
    eigen = smallest_eigenvalues(sub, x)
    judged = np.isfinite(margins) & (np.abs(eigen) > 1e-9)
    assert judged.sum() > len(margins) // 2
    assert np.array_equal(margins[judged] >= 0, eigen[judged] >= 0)
    friction = sub.row_keys[
        sub.dims.zero + sub.dims.nonneg + np.cumsum(sub.dims.soc) - sub.dims.soc, 0
    ] == ROW_FAMILIES.index("friction")
    assert np.allclose(margins[friction], eigen[friction], atol=1e-12)


def test_the_kept_problem_is_the_whole_one_without_the_cones_left_out() -> None:
    """Screen.of keeps the rows of the equalities, the non-negative rows and the cones kept (counted row by row)
    and every column but the left-out facets' slacks; the kept KKT structure's cones hold exactly those rows."""
    sub, _ = filled("fpp-walk")
    rng = np.random.default_rng(5)
    left_out = rng.random(len(sub.dims.soc)) < 0.5
    problem = replace(subsolve.conic_problem(sub), screen=subsolve.screen_rule(sub))  # small: no rule of its own
    kept = screen.Screen.of(problem, left_out)
    starts = sub.dims.zero + sub.dims.nonneg + np.cumsum(sub.dims.soc) - sub.dims.soc
    rows = [np.arange(sub.dims.zero + sub.dims.nonneg)]
    rows += [np.arange(r, r + d) for r, d, out in zip(starts, sub.dims.soc, left_out, strict=True) if not out]
    facet_out = left_out[len(left_out) - sub.layout.num_facets :]
    columns = np.setdiff1d(np.arange(sub.layout.size), sub.layout.s[facet_out])
    assert np.array_equal(kept.rows, np.concatenate(rows))
    assert np.array_equal(kept.columns, columns)
    assert kept.dims.soc == tuple(d for d, out in zip(sub.dims.soc, left_out, strict=True) if not out)
    structure = structure_of(problem, "fppsca")
    part = kkt.subset(structure, kept.cones, kept.dims)
    held = part.cones.rows[part.cones.rows < part.num_inequalities] + sub.dims.zero
    assert np.array_equal(np.sort(held), np.concatenate(rows)[sub.dims.zero :])


def _checked_solves(monkeypatch: pytest.MonkeyPatch) -> list[tuple[float, float, int]]:
    """Every subproblem solve's objective, Clarabel's on the whole subproblem, and the cones left out."""
    seen: list[tuple[float, float, int]] = []
    solve = subsolve.solve

    def checked(sub: socp.Subproblem, first: Any = None, known: Any = None, *tolerance: float) -> np.ndarray:
        x = solve(sub, first, known, *tolerance)
        _, reference = full_solution(sub)
        assert sub.solution is not None
        seen.append((objective(sub, x), reference, sub.solution.history[-1].left_out))
        return x

    monkeypatch.setattr(subsolve, "solve", checked)
    return seen


def test_screened_subproblems_have_the_whole_subproblems_optimum(monkeypatch: pytest.MonkeyPatch) -> None:
    """With the cones far inside left out (here on small subproblems too), every subproblem of fpp-walk, jump and
    stairs reaches the objective Clarabel finds with every cone, to 1e-6 relative, and some cones were left out."""
    monkeypatch.setattr(screen, "MIN_CONES", 0)
    seen = _checked_solves(monkeypatch)
    for name in ("fpp-walk", "jump", "stairs"):
        baloco.solve(builtin(name), method="fppsca", max_subproblems=5)
    assert sum(left for _, _, left in seen) > 0
    for value, reference, _ in seen:
        assert abs(value - reference) <= 1e-6 * max(1.0, abs(reference))


def test_a_violated_cone_left_out_is_put_back(monkeypatch: pytest.MonkeyPatch) -> None:
    """Leaving out every facet with any room at the iterate (margin 0) violates some on jump; each such
    subproblem is solved again and still reaches the whole subproblem's objective to 1e-6 relative."""
    monkeypatch.setattr(screen, "MIN_CONES", 0)
    monkeypatch.setattr(subsolve, "FACET_MARGIN", 0.0)
    violations: list[bool] = []
    violated = screen.violated

    def spied(kept: screen.Screen, margin: np.ndarray) -> bool:
        found = violated(kept, margin)
        violations.append(found)
        return found

    monkeypatch.setattr(screen, "violated", spied)
    seen = _checked_solves(monkeypatch)
    baloco.solve(builtin("jump"), method="fppsca", max_subproblems=5)
    assert any(violations)
    for value, reference, _ in seen:
        assert abs(value - reference) <= 1e-6 * max(1.0, abs(reference))


def test_small_subproblems_keep_every_cone(monkeypatch: pytest.MonkeyPatch) -> None:
    """Below MIN_CONES second-order cones no cone is left out: fpp-walk's subproblems keep them all."""
    seen = _checked_solves(monkeypatch)
    baloco.solve(builtin("fpp-walk"), method="fppsca", max_subproblems=5)
    assert seen and all(left == 0 for _, _, left in seen)


def test_a_long_walk_leaves_cones_out_and_keeps_the_optimum(monkeypatch: pytest.MonkeyPatch) -> None:
    """On a walk of 20 steps (more than MIN_CONES cones) cones are left out and every subproblem reaches the
    whole subproblem's objective to 1e-6 relative; the plan is balanced."""
    seen = _checked_solves(monkeypatch)
    plan = baloco.solve(long_walk(20, initial_height=0.75), method="fppsca", max_subproblems=5)
    assert plan.is_balanced
    assert any(left > 0 for _, _, left in seen)
    for value, reference, _ in seen:
        assert abs(value - reference) <= 1e-6 * max(1.0, abs(reference))
