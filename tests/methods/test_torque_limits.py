"""Planning within the torque limits of the joints nearest the feet (TorqueLimits in ComLimits), both methods.

The limits here are written by hand, Romeo's ankle placed under each of the paper's walk's feet, so no robot
extra is needed; the oracles compute every torque from scratch and bound it with scipy's linprog.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from baloco.methods import solve
from baloco.methods.torques import LimitedSample, limited_multipliers
from baloco.model import ComConstraint, ComLimits, Scenario, TorqueConstraint, TorqueLimits
from builders import builtin, examples

ANKLE = np.array([-0.055, 0.0, 0.068])  # [m] in the sole's frame (u, v, n), Romeo's
LIMIT = 25.76  # [N m] Romeo's ankle pitch and roll effort limits


def ankle_limits(scenario: Scenario, limit: float = LIMIT) -> ComLimits:
    """Pitch and roll rows at every foot's ankle, every sample, and no CoM rows."""
    samples = []
    for contacts in scenario.contact_sets:
        names, joints, points, axes = [], [], [], []
        for support in contacts.supports:
            assert support.axes is not None
            frame = np.column_stack([support.axes[0], support.axes[1], support.normal])
            for joint, axis in (("pitch", frame[:, 1]), ("roll", frame[:, 0])):
                names.append(support.name)
                joints.append(joint)
                points.append(support.position + frame @ ANKLE)
                axes.append(axis)
        samples.append(
            TorqueConstraint(
                tuple(names),
                tuple(joints),
                np.array(points).reshape(-1, 3),
                np.array(axes).reshape(-1, 3),
                np.full(len(names), limit),
            )
        )
    empty = ComConstraint(np.zeros((0, 3)), np.zeros(0))
    return ComLimits.of([empty] * (scenario.num_intervals + 1), "ankles", TorqueLimits.of(samples, "ankles"))


def torque_matrix(points: np.ndarray, names: tuple[str, ...], com: np.ndarray, rows: TorqueConstraint) -> np.ndarray:
    """T[r, k] = e_r . ((c_k - p_r) x (x - c_k)) on row r's contact's points, from scratch."""
    out = np.zeros((rows.num_rows, len(points)))
    for r in range(rows.num_rows):
        for k, c in enumerate(points):
            if names[k] == rows.contacts[r]:
                out[r, k] = rows.axes[r] @ np.cross(c - rows.points[r], com - c)
    return out


def least_ratio(scenario: Scenario, trajectory, limits: ComLimits, row: int) -> float:  # type: ignore[no-untyped-def]
    """The smallest max |tau| / L over multipliers that balance row ``row`` of ``trajectory`` within the contract's
    1e-3 M |g| per axis: min t, |G alpha - b| <= tol, |T alpha| <= t L, alpha >= 0 (scipy's linprog)."""
    contacts = scenario.contact_sets[row]
    assert limits.torques is not None
    rows = limits.torques.samples[row]
    com = trajectory.com[row]
    g = (contacts.points - com).T
    b = scenario.mass * (scenario.gravity - trajectory.com_acceleration[row])
    tol = 1e-3 * scenario.mass * float(np.linalg.norm(scenario.gravity)) / np.sqrt(3)
    t = torque_matrix(contacts.points, contacts.names, com, rows) / rows.limits[:, None]
    n = contacts.size
    column = np.ones((rows.num_rows, 1))
    result = linprog(
        np.r_[np.zeros(n), 1.0],
        A_ub=np.vstack([np.c_[g, np.zeros(3)], np.c_[-g, np.zeros(3)], np.c_[t, -column], np.c_[-t, -column]]),
        b_ub=np.r_[b + tol, tol - b, np.zeros(2 * rows.num_rows)],
        bounds=[(0, None)] * (n + 1),
        method="highs",
    )
    assert result.status == 0
    return float(result.x[-1])


@pytest.mark.slow
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_the_walk_is_planned_within_the_ankles_torque_limits(method: str) -> None:
    """The paper's walk with Romeo's ankle limits: the plan without them asks an ankle for more than 25.76 N m
    at some sample, even with the best distribution of its forces (linprog's least ratio > 1); the plan within
    them is done, its judged multipliers balance every row and ask every ankle for at most the limit (torques
    computed from scratch), and linprog's least ratio is at most 1 at every row."""
    scenario = builtin("walk")
    limits = ankle_limits(scenario)
    free = solve(scenario, method, limits=limits.without_torques())
    assert max(least_ratio(scenario, free, limits, i) for i in range(scenario.num_intervals)) > 1.05
    planned = solve(scenario, method, limits=limits)
    assert planned.task is not None and planned.task.done, planned.task
    assert limits.torques is not None
    for i in range(scenario.num_intervals):
        contacts, rows = scenario.contact_sets[i], limits.torques.samples[i]
        alpha = np.asarray(planned.alpha[i])
        torque = torque_matrix(contacts.points, contacts.names, planned.com[i], rows) @ alpha
        assert np.all(np.abs(torque) <= rows.limits * (1 + 1e-6)), (i, torque)
        assert least_ratio(scenario, planned, limits, i) <= 1.0 + 1e-6


def test_the_verdict_names_the_binding_joint() -> None:
    """A plan made without the ankle limits, judged with them, is not done, and the reason names the joint, the
    contact and the time of the largest torque and its ratio, as computed from scratch on the judged forces."""
    scenario = builtin("walk")
    limits = ankle_limits(scenario)
    judged = solve(scenario, "fppsca", limits=limits.without_torques())
    assert limits.torques is not None
    worst = (0.0, 0, 0)
    for i in range(scenario.num_intervals):
        contacts, rows = scenario.contact_sets[i], limits.torques.samples[i]
        ratio = np.abs(torque_matrix(contacts.points, contacts.names, judged.com[i], rows) @ judged.alpha[i]) / LIMIT
        if ratio.max() > worst[0]:
            worst = (float(ratio.max()), i, int(ratio.argmax()))
    from baloco.balance import judge

    verdict = judge(scenario, judged, limits=limits)
    assert verdict.task is not None and not verdict.task.done
    reason = verdict.task.reasons[-1]
    ratio, i, r = worst
    rows = limits.torques.samples[i]
    assert f"{rows.joints[r]} of {rows.contacts[r]}: {ratio:.3g} x" in reason, reason
    assert f"t = {scenario.times[i]:.3g} s" in reason


@given(st.integers(0, 2**32 - 1), st.floats(0.05, 2.0))
@settings(max_examples=examples(40), deadline=None)
def test_limited_multipliers_meet_random_limits_and_beat_any_lp_point(seed: int, fraction: float) -> None:
    """On random samples (4-8 points under a CoM, random torque rows and limits a random fraction of the
    unlimited answer's torques), the limited QP's multipliers are >= 0, within every limit (to 1e-6 relative),
    and their residual is at most that of a feasible point linprog finds (least L1 residual within the limits)."""
    rng = np.random.default_rng(seed)
    n, r = int(rng.integers(4, 9)), int(rng.integers(1, 4))
    points = np.c_[rng.uniform(-0.2, 0.2, (n, 2)), np.zeros(n)]
    com = np.r_[rng.uniform(-0.1, 0.1, 2), rng.uniform(0.4, 0.9)]
    g = (points - com).T
    b = np.array([rng.normal(0, 30), rng.normal(0, 30), -rng.uniform(200, 500)])
    t = rng.normal(0, 0.1, (r, n))
    free = np.linalg.lstsq(g, b, rcond=None)[0].clip(0)
    limits = np.maximum(fraction * np.abs(t @ free), 0.5)
    (alpha,) = limited_multipliers([LimitedSample(g, b, t, limits, np.zeros(n), np.full(n, np.inf))], "test")
    assert np.all(alpha >= 0)
    assert np.all(np.abs(t @ alpha) <= limits * (1 + 1e-6) + 1e-9)
    lp = linprog(
        np.r_[np.zeros(n), np.ones(3)],
        A_ub=np.vstack(
            [np.c_[g, -np.eye(3)], np.c_[-g, -np.eye(3)], np.c_[t, np.zeros((r, 3))], np.c_[-t, np.zeros((r, 3))]]
        ),
        b_ub=np.r_[b, -b, limits, limits],
        bounds=[(0, None)] * (n + 3),
        method="highs",
    )
    assert lp.status == 0
    other = lp.x[:n]
    assert np.sum((g @ alpha - b) ** 2) <= np.sum((g @ other - b) ** 2) * (1 + 1e-6) + 1e-6
