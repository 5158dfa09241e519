"""Oracles of the windows' stop test and budget (issue 27.5)."""

from __future__ import annotations

import numpy as np
import pytest

from baloco.control import mpc
from baloco.control.controller import WINDOW_BUDGET, WINDOW_TOLERANCE
from baloco.methods import WindowRequest, aqp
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
