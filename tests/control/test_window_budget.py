"""Oracles of the windows' stop test and budget (issue 27.5)."""

from __future__ import annotations

import numpy as np
import pytest

from baloco.control import mpc
from baloco.control.controller import WINDOW_BUDGET, WINDOW_OBJECTIVE_TOLERANCE, WINDOW_TOLERANCE
from baloco.methods import WindowRequest, aqp, fppsca
from builders import builtin


def test_aqp_takes_the_window_tolerance_and_budget() -> None:
    """aqp's window options carry the request's tolerance and budget as its own options, and none of them
    when the request leaves them at 0 (the method's defaults)."""
    options = aqp.METHOD.window_options(WindowRequest(tolerance=0.5, budget=7))
    assert options == {"tolerance": 0.5, "max_subproblems": 7}
    assert aqp.METHOD.window_options(WindowRequest()) == {}
    assert aqp.AqpOptions(**options).max_subproblems == 7


@pytest.mark.slow
def test_no_window_of_the_walk_closed_loop_reaches_its_budget() -> None:
    """In aqp's undisturbed closed loop on walk every window stops on its tolerance (inside the contract's
    1e-3 M|g|) before the budget, and the robot does not fall."""
    scenario = builtin("walk")
    closed = mpc.run(scenario, mpc.MpcOptions(method="aqp", horizon=1.6))
    assert not closed.fell
    assert int(np.max(closed.subproblems)) < WINDOW_BUDGET
    assert WINDOW_TOLERANCE < 1e-3


@pytest.mark.slow
def test_fppsca_windows_stop_on_the_window_settle() -> None:
    """In fppsca's undisturbed closed loop on walk every window's plan is balanced (the check) and stops once
    J2 changed by at most the window settle, some of them by more than fppsca's own 1e-3 (the request reached
    the solve), and the robot does not fall."""
    closed = mpc.run(builtin("walk"), mpc.MpcOptions(method="fppsca", horizon=1.6))
    assert not closed.fell
    last = []
    for period in closed.periods:
        assert period.plan is not None and period.plan.trajectory is not None
        plan = period.plan.trajectory
        assert plan.is_balanced
        j2 = [i.objective for i in plan.solver.iterations]
        last.append(abs(j2[-1] - j2[-2]) / abs(j2[-1]))
    assert max(last) <= WINDOW_OBJECTIVE_TOLERANCE
    assert max(last) > fppsca.FppscaOptions().objective_tolerance
