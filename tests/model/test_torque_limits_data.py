"""Torque limits as data (TorqueConstraint): the first-order torque of a contact's forces about a joint."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import nnls

from baloco.model import TorqueConstraint
from builders import examples, foot, make_scenario

WEIGHT = 400.0  # [N]
ANKLE = np.array([-0.055, 0.007, 0.068])  # [m] from the sole's centre, Romeo's right ankle


def ankle_rows(position: np.ndarray) -> TorqueConstraint:
    point = position + ANKLE
    return TorqueConstraint(
        ("right_foot", "right_foot"),
        ("pitch", "roll"),
        np.array([point, point]),
        np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),
        np.array([25.76, 25.76]),
    )


@given(st.floats(-0.08, 0.18), st.floats(-0.04, 0.04), st.floats(0.4, 0.9))
@settings(max_examples=examples(30), deadline=None)
def test_a_static_com_over_an_offset_from_the_ankle_needs_the_offset_times_the_weight(
    dx: float, dy: float, height: float
) -> None:
    """One foot, a static CoM at (dx, dy) from the ankle: any balancing multipliers (here scipy's NNLS) ask the
    pitch joint for -dx W and the roll joint for dy W (tau = (x - p) x (0, 0, W))."""
    scenario = make_scenario([foot("right_foot", (0.0, 0.0, 0.0))], mass=WEIGHT / 9.81)
    contacts = scenario.contact_sets[0]
    rows = ankle_rows(np.zeros(3))
    com = rows.points[0] + np.array([dx, dy, height])
    alpha, residual = nnls((contacts.points - com).T, np.array([0.0, 0.0, -WEIGHT]))
    assert residual < 1e-6
    np.testing.assert_allclose(rows.torques(contacts, com, alpha), [-dx * WEIGHT, dy * WEIGHT], atol=1e-6)


@given(
    arrays(np.float64, 4, elements=st.floats(0.0, 1000.0)),
    arrays(np.float64, 3, elements=st.floats(-1.0, 1.0)),
)
@settings(max_examples=examples(50), deadline=None)
def test_torque_is_linear_in_the_multipliers_and_in_the_com(alpha: np.ndarray, shift: np.ndarray) -> None:
    """For fixed multipliers the rows a . x - b of com_rows give the same torques as the coefficients T(x) alpha
    at any CoM, and both equal sum_k alpha_k (c_k - p) x (x - c_k) . e computed directly."""
    scenario = make_scenario([foot("right_foot", (0.1, -0.1, 0.0))])
    contacts = scenario.contact_sets[0]
    rows = ankle_rows(np.array([0.1, -0.1, 0.0]))
    com = np.array([0.1, -0.1, 0.6]) + shift
    members = rows.members(contacts)
    direct = [
        sum(a * np.cross(c - p, com - c) @ e for a, c in zip(alpha, contacts.points, strict=True))
        for p, e in zip(rows.points, rows.axes, strict=True)
    ]
    a, b = rows.com_rows(contacts.points, members, alpha)
    np.testing.assert_allclose(rows.coefficients(contacts.points, members, com) @ alpha, direct, atol=1e-6)
    np.testing.assert_allclose(a @ com - b, direct, atol=1e-6)


def test_moved_rows_follow_their_phase() -> None:
    """A row anchored to a contact phase moves by that phase's displacement; an unanchored one stays."""
    point = np.array([[0.0, 0.0, 0.07], [1.0, 0.0, 0.07]])
    rows = TorqueConstraint(("a", "b"), ("j", "k"), point, np.eye(3)[:2], np.ones(2), (("a", 0), None)).moved(
        {("a", 0): np.array([0.1, 0.2, 0.0])}
    )
    np.testing.assert_allclose(rows.points, [[0.1, 0.2, 0.07], [1.0, 0.0, 0.07]])
