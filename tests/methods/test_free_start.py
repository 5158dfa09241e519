"""Oracles for fppsca's options for closed-loop windows (issue 12): free initial acceleration, min height."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import nnls

import baloco
from baloco.balance.check import kinematic_error
from baloco.methods.fppsca import layout
from baloco.methods.fppsca.problem import build
from baloco.methods.fppsca.solver import FppscaSolver
from baloco.model import Scenario
from builders import foot, make_scenario, phase_data


def stepping() -> Scenario:
    """Both feet down, then the right foot lifted: a sideways shift the plan must start at once."""
    reference = [(0.0, (0.0, 0.0, 0.6)), (1.5, (0.1, 0.0, 0.6))]
    right = foot("right", phases=[phase_data(0.0, (0.05, -0.1, 0.0), end=0.8)])
    contacts = [foot("left", (0.05, 0.1, 0.0)), right]
    return make_scenario(
        contacts, source="<test>", duration=1.5, reference=reference, initial_velocity=[0.0, -0.15, 0.0]
    )


def nnls_distance(scenario: Scenario, acceleration: np.ndarray) -> float:
    """|M (g - a) - sum alpha_j (c_j - x_0)| over alpha >= 0 at x_0: an independent balance test of a_0 [N]."""
    contacts = scenario.contact_sets[0]
    generators = (contacts.points - scenario.initial_position[None, :]).T
    _, residual = nnls(generators, scenario.mass * (scenario.gravity - acceleration))
    return float(residual)


def test_free_start_a0_is_balanced_at_x0() -> None:
    """With a free start, the plan's a_0 is in the balance cone at the fixed x_0 (an independent NNLS)."""
    scenario = replace(stepping(), initial_acceleration=None)
    plan = baloco.solve(scenario, method="fppsca")
    a0 = plan.com_acceleration[0]
    assert np.max(np.abs(a0)) <= scenario.max_acceleration + 1e-6
    assert nnls_distance(scenario, a0) <= 1e-3 * scenario.mass * float(np.linalg.norm(scenario.gravity))
    assert kinematic_error(scenario, plan) <= 1e-9  # rows consistent with the exact integrator from (x_0, v_0)


@pytest.mark.slow
def test_free_start_is_at_least_as_good_as_any_fixed_start() -> None:
    """Freeing a_0 relaxes the problem: its J2 is no larger than the fixed-start J2 at the free plan's own a_0."""
    free = baloco.solve(replace(stepping(), initial_acceleration=None), method="fppsca", subproblems=3)
    fixed = baloco.solve(
        replace(stepping(), initial_acceleration=free.com_acceleration[0]), method="fppsca", subproblems=3
    )
    assert free.details.jerk_plan is not None and fixed.details.jerk_plan is not None
    assert free.details.jerk_plan.objective <= fixed.details.jerk_plan.objective * (1 + 1e-4)


def test_fixed_start_pins_a0_to_the_scenario() -> None:
    """With a_0 given, the SOCP has no a_0 columns and the plan starts exactly at it (today's problem)."""
    scenario = replace(stepping(), initial_acceleration=np.array([0.2, -0.3, 0.1]))
    problem = build(scenario)
    assert not problem.free_start
    solver = FppscaSolver(problem)
    sub = solver.assemble(np.zeros(scenario.num_intervals + 1, dtype=np.int64))
    assert not sub.layout.free_start and sub.layout.size == 6 * scenario.num_intervals
    plan = baloco.solve(scenario, method="fppsca")
    np.testing.assert_array_equal(plan.com_acceleration[0], scenario.initial_acceleration)


def test_free_start_dynamics_match_the_integrator() -> None:
    """The free-start equalities hold for (x, a) from the exact integrator with any a_0 and jerks."""
    scenario = replace(stepping(), initial_acceleration=None)
    problem = build(scenario)
    rng = np.random.default_rng(3)
    a0 = rng.normal(size=3)
    problem = problem.with_start_acceleration(a0)
    lay = layout.Layout.of(np.zeros(scenario.num_intervals + 1, dtype=np.int64), start_facets=0)
    jerk = rng.normal(size=(scenario.num_intervals, 3))
    x, _, a = problem.states(jerk)
    z = np.zeros(lay.size)
    z[lay.x[1:].ravel()] = x[1:].ravel()
    z[lay.a.ravel()] = a.ravel()
    matrix, rhs = layout.dynamics(problem, lay)
    np.testing.assert_allclose(matrix @ z, rhs, atol=1e-12)
    np.testing.assert_allclose(lay.jerk(z, np.zeros(3), scenario.dt), jerk, atol=1e-9)


def test_start_facet_rows_read_a0_and_their_slacks() -> None:
    """The free start's facet rows at any (a_0, s) are sigma_k n_k . a_0 - s_k, with n_k the facets' normals at
    x_0 and sigma_k = 1 / (|n_k| |g|), whatever the layout's slots."""
    scenario = replace(stepping(), initial_acceleration=None)
    problem = build(scenario)
    start = FppscaSolver(problem).cache.at(0, problem.initial_state[0])  # type: ignore[union-attr]
    assert start.size > 0
    rng = np.random.default_rng(5)
    for slots in (np.zeros(scenario.num_intervals + 1, dtype=np.int64), rng.integers(0, 5, scenario.num_intervals + 1)):
        slots[0] = 0
        lay = layout.Layout.of(slots, start_facets=start.size)
        (rows, cols, vals), _ = layout.start_facet_rows(problem, lay, start)
        z = rng.normal(size=lay.size)
        got = np.zeros(start.size)
        np.add.at(got, rows, vals * z[cols])
        x0 = problem.initial_state[0]
        normals = np.array([o + np.cross(d, x0) for o, d in zip(start.offsets, start.directions, strict=True)])
        sigma = 1.0 / (np.linalg.norm(normals, axis=1) * np.linalg.norm(problem.gravity))
        np.testing.assert_allclose(got, sigma * (normals @ z[lay.a[0]]) - z[lay.start_s], atol=1e-12)


@pytest.mark.slow
def test_boundary_jerk_pulls_a0_to_the_previous_command() -> None:
    """The boundary-jerk term Q2 |(a_0 - a_prev)/dt|^2 moves a_0 towards a_prev (a larger a_prev, a larger a_0)."""
    scenario = replace(stepping(), initial_acceleration=None)
    low = baloco.solve(
        scenario, method="fppsca", warm_start=baloco.WarmStart(previous_acceleration=np.array([0.0, -1.0, 0.0]))
    )
    high = baloco.solve(
        scenario, method="fppsca", warm_start=baloco.WarmStart(previous_acceleration=np.array([0.0, 1.0, 0.0]))
    )
    assert high.com_acceleration[0, 1] > low.com_acceleration[0, 1]


@pytest.mark.parametrize("value", [[1.0, 2.0], [np.nan, 0.0, 0.0]])
def test_previous_acceleration_must_be_three_numbers(value: list[float]) -> None:
    """A bad previous_acceleration is an OptionError naming the option."""
    with pytest.raises(baloco.OptionError, match="previous_acceleration"):
        baloco.WarmStart(previous_acceleration=np.array(value))


def test_min_height_keeps_the_com_above_the_supports() -> None:
    """With min_height h, every sample's CoM is at least h above the ground, where the reference asks for less."""
    reference = [(0.0, (0.05, 0.0, 0.6)), (1.0, (0.05, 0.0, 0.3)), (2.0, (0.05, 0.0, 0.3))]
    contacts = [foot("left", (0.05, 0.1, 0.0)), foot("right", (0.05, -0.1, 0.0))]
    scenario = make_scenario(contacts, source="<test>", duration=2.0, reference=reference)
    free = baloco.solve(scenario, method="fppsca")
    held = baloco.solve(scenario, method="fppsca", min_height=0.45)
    assert free.com[:, 2].min() < 0.4
    assert held.com[1:, 2].min() >= 0.45 - 1e-6
