"""Oracles of fppsca's looser J2 settle for control windows (``objective_tolerance`` from the controller's
``WindowRequest.objective_tolerance``, docs/mpc.md "Subproblem budget"): a looser settle only stops the same
sequence of subproblems earlier, at a plan the independent check still balances."""

from __future__ import annotations

from baloco.methods import WindowRequest, fppsca
from baloco.methods import solve as plan
from builders import builtin

LOOSE = 2e-2  # the controller's window settle (controller.WINDOW_OBJECTIVE_TOLERANCE)


def test_fppsca_takes_the_window_settle_and_height() -> None:
    """fppsca's window options carry the request's J2 settle and least height as its own options, and none of
    them when the request leaves them at 0 (the method's defaults); the budget and residual tolerance, which
    are aqp's, are not fppsca's options."""
    options = fppsca.METHOD.window_options(WindowRequest(min_height=0.4, tolerance=0.5, objective_tolerance=LOOSE))
    assert options == {"min_height": 0.4, "objective_tolerance": LOOSE}
    assert fppsca.METHOD.window_options(WindowRequest(tolerance=0.5, budget=7)) == {}
    assert fppsca.FppscaOptions(**options).objective_tolerance == LOOSE


def test_a_looser_settle_stops_the_same_subproblems_earlier_at_a_balanced_plan() -> None:
    """On ``stairs`` (whose plan's J2 changes by 8e-4 relative at its fourth subproblem) a settle of 2e-2 stops
    after a prefix of the default's subproblems: the same J2 up to the stop (the last one polished to the default
    tolerance instead of left loose), its last change within 2e-2, a plan the check balances, and a J2 no lower
    than the default's (J2 does not increase from a balanced iterate, docs/fppsca.md)."""
    scenario = builtin("stairs")
    default = plan(scenario, method="fppsca")
    loose = plan(scenario, method="fppsca", objective_tolerance=LOOSE)
    full = [i.objective for i in default.solver.iterations]
    short = [i.objective for i in loose.solver.iterations]
    assert len(short) < len(full)
    assert short[:-1] == full[: len(short) - 1]
    assert abs(short[-1] - full[len(short) - 1]) <= 1e-4 * full[len(short) - 1]
    assert abs(short[-1] - short[-2]) <= LOOSE * short[-1]
    assert loose.is_balanced and default.is_balanced
    assert full[-1] <= short[-1] * (1 + 1e-6)
