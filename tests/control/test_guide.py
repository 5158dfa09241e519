"""Oracles of a guided controller's windows: each window's solve starts from the guide plan over the window."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.control.plant import State
from baloco.control.window import guide_window, rejoining_error
from baloco.methods import fppsca, solve
from baloco.methods.aqp import METHOD as AQP
from baloco.model import parse_scenario
from baloco.trajectory import Trajectory
from builders import SHORT, examples

INTERVALS = 6


@pytest.fixture(scope="module")
def plans() -> dict[str, Trajectory]:
    """A plan of a short step (1.6 s, dt 0.1) by each method."""
    scenario = parse_scenario(SHORT)
    return {method: solve(scenario, method) for method in ("aqp", "fppsca")}


@settings(max_examples=examples(20), deadline=None)
@given(k=st.integers(min_value=0, max_value=18))
def test_aqp_starts_from_the_guide_over_the_window(plans: dict[str, Trajectory], k: int) -> None:
    """aqp's warm start from the guide window at sample k is the guide's CoM at samples k, k+1, ... (indexed here
    from the plan's own rows), held at its last sample past the plan's end."""
    plan = plans["aqp"]
    guess = AQP.warm_start(guide_window(plan, k * plan.dt, INTERVALS)).initial_guess
    assert guess is not None and guess.shape == (INTERVALS + 1, 3)
    expected = [plan.com[min(k + i, len(plan.t) - 1)] for i in range(INTERVALS)]
    np.testing.assert_allclose(guess[:INTERVALS], expected, atol=1e-15)


@settings(max_examples=examples(20), deadline=None)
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


finite = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False)


@settings(max_examples=examples(30), deadline=None)
@given(e=st.lists(finite, min_size=3, max_size=3), r=st.lists(finite, min_size=3, max_size=3))
def test_the_rejoining_error_goes_from_the_state_to_zero(e: list[float], r: list[float]) -> None:
    """The error added to the guide starts at the given error and rate and ends at zero with zero slope at the
    horizon; its derivatives are the central differences of its values (computed here) inside."""
    error, rate, horizon = np.array(e), np.array(r), 1.6
    p, v, _ = rejoining_error(error, rate, np.array([0.0, horizon]), horizon)
    np.testing.assert_allclose(p[0], error, atol=1e-12)
    np.testing.assert_allclose(v[0], rate, atol=1e-12)
    np.testing.assert_allclose(p[1], 0.0, atol=1e-12)
    np.testing.assert_allclose(v[1], 0.0, atol=1e-12)
    h, tau = 1e-6, np.linspace(0.1, 1.5, 8)
    p, v, a = rejoining_error(error, rate, tau, horizon)
    before, after = rejoining_error(error, rate, tau - h, horizon), rejoining_error(error, rate, tau + h, horizon)
    np.testing.assert_allclose(v, (after[0] - before[0]) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(a, (after[1] - before[1]) / (2 * h), atol=1e-5)


def test_a_guide_window_from_a_state_starts_at_that_state(plans: dict[str, Trajectory]) -> None:
    """With a measured state, aqp's first iterate from the guide window starts at the state's position, and its
    rows differ from the guide's by the rejoining error alone (computed with the guide's own rows here)."""
    plan = plans["aqp"]
    k = 5
    state = State(k * plan.dt, plan.com[k] + 0.02, plan.com_velocity[k] - 0.1, np.zeros(3))
    guess = AQP.warm_start(guide_window(plan, state.time, INTERVALS, state)).initial_guess
    assert guess is not None
    np.testing.assert_allclose(guess[0], state.position, atol=1e-12)
    tau = np.arange(INTERVALS) * plan.dt
    offset = rejoining_error(np.full(3, 0.02), np.full(3, -0.1), tau, INTERVALS * plan.dt)[0]
    np.testing.assert_allclose(guess[:INTERVALS], plan.com[k : k + INTERVALS] + offset, atol=1e-12)
