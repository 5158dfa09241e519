"""Oracles of a guided controller's windows: each window's solve starts from the guide plan over the window."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.control.window import guide_window
from baloco.methods import fppsca, solve
from baloco.methods.aqp import METHOD as AQP
from baloco.model import parse_scenario
from baloco.trajectory import Trajectory
from builders import SHORT

INTERVALS = 6


@pytest.fixture(scope="module")
def plans() -> dict[str, Trajectory]:
    """A plan of a short step (1.6 s, dt 0.1) by each method."""
    scenario = parse_scenario(SHORT)
    return {method: solve(scenario, method) for method in ("aqp", "fppsca")}


@settings(max_examples=20, deadline=None)
@given(k=st.integers(min_value=0, max_value=18))
def test_aqp_starts_from_the_guide_over_the_window(plans: dict[str, Trajectory], k: int) -> None:
    """aqp's warm start from the guide window at sample k is the guide's CoM at samples k, k+1, ... (indexed here
    from the plan's own rows), held at its last sample past the plan's end."""
    plan = plans["aqp"]
    guess = AQP.warm_start(guide_window(plan, k * plan.dt, INTERVALS)).initial_guess
    assert guess is not None and guess.shape == (INTERVALS + 1, 3)
    expected = [plan.com[min(k + i, len(plan.t) - 1)] for i in range(INTERVALS)]
    np.testing.assert_allclose(guess[:INTERVALS], expected, atol=1e-15)


@settings(max_examples=20, deadline=None)
@given(k=st.integers(min_value=1, max_value=18))
def test_fppsca_starts_from_the_guide_jerks_over_the_window(plans: dict[str, Trajectory], k: int) -> None:
    """fppsca's warm start from the guide window at sample k is the guide's jerk (a_{i+1} - a_i) / dt from row
    k on, with the acceleration 0 past the plan's rows (the guide at rest after its end)."""
    plan = plans["fppsca"]
    guess = fppsca.METHOD.warm_start(guide_window(plan, k * plan.dt, INTERVALS)).initial_guess
    assert guess is not None
    a = np.vstack([plan.com_acceleration, np.zeros((INTERVALS + 12, 3))])
    for i in range(INTERVALS - 1):
        row = k + i
        np.testing.assert_allclose(guess[i], (a[row + 1] - a[row]) / plan.dt, atol=1e-9)
