"""Oracles of the capturability certificate (baloco.methods.terminal)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.balance.criterion import contact_set_residual
from baloco.balance.verdict import check_stop
from baloco.methods import aqp, solve
from baloco.methods import terminal as certificate
from builders import builtin, examples

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


@settings(max_examples=examples(50), deadline=None)
@given(vectors, vectors, vectors, st.integers(2, 80), st.floats(0.005, 0.05))
def test_polynomial_rows_meet_their_ends_and_follow_their_derivatives(
    start: np.ndarray, velocity: np.ndarray, rest: np.ndarray, steps: int, dt: float
) -> None:
    """The closed-form continuation starts at (start, velocity), ends at rest with v = a = 0, and its samples
    are the exact derivatives of one quartic: finite differences of positions match the trapezoid of the
    velocities, and of velocities the trapezoid of the accelerations, to the quartic's O(dt^3) remainder."""
    rows = certificate.polynomial_rows(start, velocity, rest, 1.5, steps, dt)
    assert np.allclose(rows.com[0], start) and np.allclose(rows.com_velocity[0], velocity)
    assert np.array_equal(rows.com[-1], rest)
    assert not rows.com_velocity[-1].any() and not rows.com_acceleration[-1].any()
    assert np.allclose(rows.t, 1.5 + dt * np.arange(steps + 1))
    duration = steps * dt
    jerk_bound = 24 * (2 * np.abs(rest - start).max() + 2 * np.abs(velocity).max() * duration) / duration**3
    trapezoid = rows.com[:-1] + (rows.com_velocity[:-1] + rows.com_velocity[1:]) * dt / 2
    assert np.abs(rows.com[1:] - trapezoid).max() <= 2 * jerk_bound * dt**3 + 1e-12
    # a is quadratic: the average over an interval departs from the endpoints' mean by a'' dt^2 / 12
    velocity_trapezoid = rows.com_velocity[:-1] + (rows.com_acceleration[:-1] + rows.com_acceleration[1:]) * dt / 2
    snap = 24 * jerk_bound / duration
    assert np.abs(rows.com_velocity[1:] - velocity_trapezoid).max() <= snap * dt**3 + 1e-12


def test_walk_certificate_is_checked_and_matches_a_planned_continuation() -> None:
    """On the paper walk the certificate is accepted by the independent check, and it reaches the same rest
    position from the same state as the aqp-planned continuation of the same duration (the closed form is
    a shortcut for the same question, not a different one)."""
    scenario = builtin("walk")
    plan = solve(scenario, terminal=False)
    found = certificate.terminal(scenario, plan)
    assert found.capturable and found.stop is not None
    assert check_stop(scenario, plan, found.stop).valid
    rest = certificate.rest_position(scenario, scenario.contact_sets[-1], plan.com[-1], plan.com_velocity[-1])
    assert rest is not None and np.allclose(found.stop.com[-1], rest)
    planned = aqp.METHOD.plan(certificate.stop_scenario(scenario, plan, rest, found.stop.duration))
    assert len(planned.com) == len(found.stop.com)
    assert np.allclose(planned.com[-1], found.stop.com[-1]) and np.allclose(planned.com[0], found.stop.com[0])


@settings(max_examples=examples(60), deadline=None)
@given(st.floats(-0.6, 0.6), st.floats(-0.4, 0.4), st.floats(-1.5, 1.5), st.floats(-1.5, 1.5))
def test_rest_position_is_the_capture_point_projected_on_the_hull_by_nnls(
    dx: float, dy: float, vx: float, vy: float
) -> None:
    """The rest position (whose hull projection skips the NNLS for an aim inside the hull) is the one of the
    textbook construction with scipy's NNLS projection: the capture point start + v / omega moved onto the hull
    of the last contacts seen along gravity, then towards its centre, the first statically balanced one."""
    from scipy.optimize import nnls

    scenario = builtin("walk")
    contacts = scenario.contact_sets[-1]
    start = contacts.points.mean(axis=0) + np.array([dx, dy, 0.8])
    velocity = np.array([vx, vy, 0.0])
    got = certificate.rest_position(scenario, contacts, start, velocity)
    planar = contacts.points[:, :2]
    weight = float(np.linalg.norm(scenario.gravity))
    omega = np.sqrt(weight / 0.8)
    aim = start + velocity / omega
    matrix = np.vstack([planar.T, 1e4 * np.ones(len(planar))])
    weights, _ = nnls(matrix, np.concatenate([aim[:2], [1e4]]))
    edge = weights @ planar / weights.sum()
    centre = planar.mean(axis=0)
    tolerance = certificate.REST_RESIDUAL * 1e-3 * scenario.mass * weight
    expected = None
    for margin in certificate.REST_MARGINS:
        candidate = np.concatenate([edge + margin * (centre - edge), aim[2:]])
        if contact_set_residual(contacts, candidate, scenario.mass * scenario.gravity)[0] <= tolerance:
            expected = candidate
            break
    assert (got is None) == (expected is None)
    if got is not None and expected is not None:
        assert np.allclose(got, expected, rtol=0, atol=1e-7)
