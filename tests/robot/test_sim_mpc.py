"""Oracles of ``simulate --mpc``'s reference: continuous across replans, windows that head back to the plan given."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("mujoco")
pytest.importorskip("pinocchio")
pytest.importorskip("daqp")

from baloco.control.plant import State
from baloco.control.window import cut_window
from baloco.methods import solve
from baloco.model import parse_scenario
from baloco.robot.sim.reference import Blend, Sampled, com_samples, planned_velocity, smootherstep
from baloco.robot.sim.run import rejoining
from builders import SHORT, examples

finite = st.floats(min_value=-2.0, max_value=2.0, allow_nan=False)


def cubic(c: list[float], start: float) -> Sampled:
    """The cubic c0 + c1 u + c2 u^2 + c3 u^3 (u = t - ``start``, on every axis) sampled densely with its exact
    derivatives (a quintic Hermite spline through them is the cubic itself)."""
    t = start + np.linspace(0.0, 2.0, 21)
    u = t - start
    p = c[0] + c[1] * u + c[2] * u**2 + c[3] * u**3
    v = c[1] + 2 * c[2] * u + 3 * c[3] * u**2
    a = 2 * c[2] + 6 * c[3] * u
    return Sampled(t, np.tile(p[:, None], 3), np.tile(v[:, None], 3), np.tile(a[:, None], 3))


@settings(max_examples=examples(30), deadline=None)
@given(old=st.lists(finite, min_size=4, max_size=4), new=st.lists(finite, min_size=4, max_size=4))
def test_a_blend_is_continuous_and_its_derivatives_are_its_own(old: list[float], new: list[float]) -> None:
    """A blend from one reference to another over [0.5, 0.8] s starts with the old one's position, velocity and
    acceleration, ends with the new one's, and its velocity and acceleration are the central differences of its
    position and velocity (computed here) at every time inside."""
    blend = Blend(cubic(old, 0.0), cubic(new, 0.0), 0.5, 0.3)
    for t, reference in ((0.5, cubic(old, 0.0)), (0.8, cubic(new, 0.0))):
        for got, want in zip(blend.at(t), reference.at(t), strict=True):
            np.testing.assert_allclose(got, want, atol=1e-9)
    h = 1e-5
    for t in np.linspace(0.51, 0.79, 8):
        before, now, after = blend.at(t - h), blend.at(t), blend.at(t + h)
        np.testing.assert_allclose(now[1], (after[0] - before[0]) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(now[2], (after[1] - before[1]) / (2 * h), atol=1e-5)


def test_smoothstep_goes_from_zero_to_one_with_flat_ends() -> None:
    """The blend's weight is 0 and 1 at its ends with zero first and second derivatives there, and 1/2 midway."""
    assert smootherstep(0.0) == (0.0, 0.0, 0.0) and smootherstep(1.0) == (1.0, 0.0, 0.0)
    assert smootherstep(0.5)[0] == pytest.approx(0.5)
    for s in (1e-9, 1 - 1e-9):
        _, slope, curvature = smootherstep(s)
        assert slope == pytest.approx(0.0, abs=1e-12) and curvature == pytest.approx(0.0, abs=1e-6)


def test_windows_head_back_to_the_plan_given() -> None:
    """A window cut at any sample from the scenario ``--mpc`` replans (the plan given as its reference) aims at the
    plan's CoM at the window's end (its final position is that sample of the plan, or the plan's last past its
    end), whatever the measured state it starts from."""
    scenario = parse_scenario(SHORT)
    plan = solve(scenario, "aqp")
    replanned = rejoining(scenario, plan)
    for k in range(len(plan.t) - 1):
        state = State(float(plan.t[k]), plan.com[k] + 0.01, plan.com_velocity[k] - 0.05, np.zeros(3))
        window = cut_window(replanned, state.time, 0.5, state)
        end = min(k + 5, len(plan.t) - 1)
        assert window.final_position is not None
        np.testing.assert_allclose(window.final_position, plan.com[end], atol=1e-12)
        np.testing.assert_allclose(window.initial_position, state.position)


@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_a_measured_velocity_is_given_back_in_the_plans_convention(method: str) -> None:
    """At every sample of a plan, the velocity of the spline the simulation tracks, turned back with the
    acceleration row there, is the plan's own velocity row (aqp's backward difference, fppsca's exact one): a
    window planned from the plan's own state starts from the plan's own initial conditions."""
    plan = solve(parse_scenario(SHORT), method)
    spline = com_samples(plan, 0.0)
    for k in range(len(plan.t) - 1):  # (past the last sample the spline is held at rest)
        _, velocity, acceleration = spline.at(float(plan.t[k]))
        np.testing.assert_allclose(acceleration, plan.com_acceleration[k], atol=1e-12)
        np.testing.assert_allclose(planned_velocity(plan, velocity, acceleration), plan.com_velocity[k], atol=1e-12)
