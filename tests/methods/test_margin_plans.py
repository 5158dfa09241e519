"""Plans made with a balance margin keep it on the real contacts (both methods), as the check reports."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from baloco.methods import solve
from baloco.model import Scenario
from baloco.model.margin import NO_MARGIN, BalanceMargin
from baloco.trajectory import Termination
from builders import builtin, examples, foot, make_scenario

HEIGHT = 0.6  # [m] the CoM above the floor


def _two_feet(start: tuple[float, float], end: tuple[float, float], margin: BalanceMargin) -> Scenario:
    feet = [foot("left_foot", (0.0, 0.1, 0.0)), foot("right_foot", (0.05, -0.1, 0.0))]
    scenario = make_scenario(feet, duration=1.0, initial_position=(*start, HEIGHT), final_position=(*end, HEIGHT))
    return scenario.with_margin(margin)


@settings(max_examples=examples(15), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    start=st.tuples(st.floats(-0.08, 0.12), st.floats(-0.12, 0.12)),
    end=st.tuples(st.floats(-0.08, 0.12), st.floats(-0.12, 0.12)),
    cop=st.floats(0.0, 0.4),
    angle=st.floats(0.0, 0.2),
)
def test_a_plan_keeps_the_margin_it_was_planned_with(
    start: tuple[float, float], end: tuple[float, float], cop: float, angle: float
) -> None:
    """An aqp plan made with margin (cop, angle), converged (every row balanced on the margin contacts), achieves
    at least that margin at every row, judged by the check on the real feet."""
    margin = BalanceMargin(cop, angle)
    plan = solve(_two_feet(start, end, margin), method="aqp")
    assume(plan.is_balanced and plan.solver.termination is Termination.CONVERGED)  # balanced on the margin feet
    margins = plan.verdict.margins
    assert margins is not None
    assert np.nanmin(margins.cop) >= cop - 1e-6
    assert np.nanmin(margins.friction_angle) >= angle - 1e-6


def test_fppsca_plans_keep_the_margin() -> None:
    """fppsca's plan of fpp-walk with margin (0.15, 0.05) is balanced on the real feet and keeps that margin
    at every row (its forces are found on the margin contacts and written on the real ones)."""
    plan = solve(builtin("fpp-walk").with_margin(BalanceMargin(0.15, 0.05)), method="fppsca")
    assert plan.is_balanced
    margins = plan.verdict.margins
    assert margins is not None
    assert np.nanmin(margins.cop) >= 0.15 - 1e-6
    assert np.nanmin(margins.friction_angle) >= 0.05 - 1e-6


def test_without_a_margin_the_zmp_reaches_the_edge() -> None:
    """Planned without a margin, walk's aqp plan presses on a foot's edge (J1's optimum lies on the boundary:
    the smallest CoP margin is 0) and never outside; with cop 0.15 its smallest margin is 0.15."""
    walk = builtin("walk")
    plain = solve(walk.with_margin(NO_MARGIN), method="aqp").verdict.margins
    kept = solve(walk.with_margin(BalanceMargin(0.15, 0.0)), method="aqp").verdict.margins
    assert plain is not None and kept is not None
    assert plain.smallest_cop is not None and -1e-9 <= plain.smallest_cop <= 1e-6
    assert kept.smallest_cop is not None and abs(kept.smallest_cop - 0.15) <= 1e-6
