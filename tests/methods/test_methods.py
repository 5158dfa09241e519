"""The method contract: registry, option checking, subproblem counts, solver failures, error types."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import json
import pkgutil
from pathlib import Path
from typing import Any

import clarabel
import numpy as np
import pytest

import baloco
from baloco.cli import main
from baloco.exceptions import BalocoError, OptionError, SolverError
from baloco.methods import METHODS, aqp
from baloco.methods.fppsca import FppscaOptions, FppscaSolver, socp, subsolve
from baloco.methods.fppsca import build as build_fppsca
from baloco.methods.fppsca.facets import PaperFacetsError
from baloco.trajectory import Termination
from builders import builtin

SCENARIO = {"aqp": "walk", "fppsca": "fpp-walk"}


@pytest.mark.parametrize("method", sorted(SCENARIO))
def test_unknown_option_lists_the_valid_ones_sorted(method: str) -> None:
    """A misspelt option raises OptionError naming it and listing the method's option fields, sorted."""
    valid = sorted(f.name for f in dataclasses.fields(METHODS[method].options))
    with pytest.raises(OptionError) as info:
        baloco.solve(builtin(SCENARIO[method]), method=method, subproblem=3)
    assert info.value.option == "subproblem"
    assert ", ".join(valid) in info.value.expected


@pytest.mark.parametrize(("option", "value"), [("subproblems", 0), ("max_subproblems", True), ("friction_margin", 1.0)])
@pytest.mark.parametrize("method", sorted(SCENARIO))
def test_bad_option_value_names_the_option(method: str, option: str, value: object) -> None:
    """A shared option with a bad value raises OptionError naming that option and what it expects."""
    with pytest.raises(OptionError) as info:
        baloco.solve(builtin(SCENARIO[method]), method=method, **{option: value})
    assert info.value.option == option and info.value.expected.startswith("expected")


def test_unknown_method_lists_the_registered_ones() -> None:
    """An unknown method name raises OptionError listing every registered method."""
    with pytest.raises(OptionError) as info:
        baloco.solve(builtin("walk"), method="ipopt")
    assert all(name in info.value.expected for name in METHODS)


@pytest.mark.parametrize("method", sorted(SCENARIO))
def test_subproblems_n_solves_exactly_n_past_convergence(method: str) -> None:
    """subproblems=N records exactly N subproblems, even when the default run converges in fewer."""
    scenario = builtin(SCENARIO[method])
    converged = baloco.solve(scenario, method=method)
    assert converged.solver.termination is Termination.CONVERGED
    n = len(converged.solver.iterations) + 2
    assert len(baloco.solve(scenario, method=method, subproblems=n).solver.iterations) == n


@pytest.mark.parametrize("method", sorted(SCENARIO))
def test_max_subproblems_caps_a_run_that_needs_more(method: str) -> None:
    """max_subproblems=N below the converged count stops after exactly N with termination subproblem_limit."""
    scenario = builtin(SCENARIO[method])
    needed = len(baloco.solve(scenario, method=method).solver.iterations)
    assert needed >= 2
    capped = baloco.solve(scenario, method=method, max_subproblems=needed - 1)
    assert len(capped.solver.iterations) == needed - 1
    assert capped.solver.termination is Termination.SUBPROBLEM_LIMIT


def test_cli_max_subproblems_reaches_the_solver(tmp_path: Path) -> None:
    """--max-subproblems 3 on walk (which needs 5 to converge) writes exactly 3 subproblems, subproblem_limit."""
    out = tmp_path / "walk.json"
    main(["solve", "walk", "--max-subproblems", "3", "--out", str(out), "--quiet"])
    data = json.loads(out.read_text(encoding="utf-8"))
    assert len(data["iterations"]) == 3 and data["termination"] == "subproblem_limit"


class _FailingSolver:
    """clarabel.DefaultSolver whose solutions report a numerical error."""

    real = clarabel.DefaultSolver

    def __init__(self, *args: Any) -> None:
        self.solver = self.real(*args)

    def update(self, **data: Any) -> None:
        self.solver.update(**data)

    def solve(self) -> Any:
        solution = self.solver.solve()
        return type("Failed", (), {"status": "NumericalError", "iterations": solution.iterations, "x": solution.x})()


@pytest.fixture
def clarabel_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(clarabel, "DefaultSolver", _FailingSolver)


@pytest.mark.usefixtures("clarabel_fails")
def test_failed_aqp_socp_returns_the_last_iterate_with_the_reason() -> None:
    """When Clarabel fails on aqp's SOCP CoM step (jump-reach: reach limits bind at once), the solve returns
    the iterate before it, full length, with SOLVER_FAILED and Clarabel's status in the message."""
    scenario = builtin("jump-reach")
    trajectory = baloco.solve(scenario)
    assert trajectory.solver.termination is Termination.SOLVER_FAILED
    assert "NumericalError" in trajectory.solver.message and "clarabel" in trajectory.solver.message
    assert [i.kind for i in trajectory.solver.iterations] == ["alpha"]
    np.testing.assert_allclose(trajectory.com, scenario.straight_line(scenario.times))


@pytest.mark.usefixtures("clarabel_fails")
def test_aqp_com_step_raises_solver_error() -> None:
    """The CoM step itself raises SolverError (method aqp) when its SOCP is not solved."""
    problem = aqp.build(builtin("jump-reach"))
    solver = aqp.AqpSolver(problem)
    com = solver.initial_guess()
    alpha = aqp.alpha_step(problem, com, solver.options.friction_margin)
    with pytest.raises(SolverError) as info:
        solver.com_step(alpha, com)
    assert info.value.method == "aqp" and "NumericalError" in info.value.reason


@pytest.mark.usefixtures("clarabel_fails")
def test_failed_fppsca_subproblem_raises_and_the_solve_still_returns() -> None:
    """With solver='clarabel', the fppsca subproblem solve raises SolverError when Clarabel fails; the whole
    solve returns a full trajectory, SOLVER_FAILED."""
    scenario = builtin("fpp-walk")
    solver = FppscaSolver(build_fppsca(scenario), FppscaOptions(solver="clarabel"))
    com, acc, _ = solver.initial_guess()
    facets = solver.facets(com)
    sub = solver.assemble(np.array([f.size for f in facets]))
    socp.fill(solver.problem, sub, facets, com, acc, "facet")
    with pytest.raises(SolverError) as info:
        subsolve.solve(sub)
    assert info.value.method == "fppsca"
    trajectory = baloco.solve(scenario, method="fppsca", solver="clarabel")
    assert trajectory.solver.termination is Termination.SOLVER_FAILED and "NumericalError" in trajectory.solver.message
    assert not trajectory.solver.iterations and len(trajectory.com) == scenario.num_intervals + 1


def test_every_baloco_exception_derives_from_balocoerror() -> None:
    """Every exception class defined in a baloco library module is a BalocoError."""
    package = Path(baloco.__file__).parent
    found = []
    for module in pkgutil.walk_packages([str(package)], "baloco."):
        if module.name.startswith("baloco.studies") or module.name.endswith("__main__"):
            continue
        for _, value in inspect.getmembers(importlib.import_module(module.name), inspect.isclass):
            if issubclass(value, BaseException) and value.__module__.startswith("baloco"):
                found.append(value)
    assert PaperFacetsError in found and SolverError in found
    assert all(issubclass(cls, BalocoError) for cls in found), [c for c in found if not issubclass(c, BalocoError)]


@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_a_task_that_cannot_be_done_is_not_planned_and_not_done_with_the_reason(method: str) -> None:
    """jump with max_acceleration 5 m/s^2 (flight needs a = g): solve plans nothing (no subproblem), returns
    a trajectory on the scenario's grid, solver_failed, whose task is not done with the scenario's reason;
    an unknown option is still refused first."""
    scenario = dataclasses.replace(builtin("jump"), max_acceleration=5.0)
    trajectory = baloco.solve(scenario, method=method)
    assert trajectory.solver.iterations == ()
    assert trajectory.solver.termination is baloco.Termination.SOLVER_FAILED
    assert not trajectory.task.done
    assert scenario.infeasibility is not None
    assert any(scenario.infeasibility in reason for reason in trajectory.task.reasons)
    assert len(trajectory.com) == scenario.num_intervals + 1
    with pytest.raises(OptionError):
        baloco.solve(scenario, method=method, no_such_option=1)
