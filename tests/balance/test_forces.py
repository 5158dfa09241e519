"""Contact forces, force limits and grasps: checked against scipy's LP and bounded least squares."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from scipy.optimize import linprog, lsq_linear, minimize

import baloco
from baloco.balance import check_balance, cone_residual, multiplier_bounds
from baloco.exceptions import ScenarioError
from builders import builtin


def _lp_feasible(scenario: baloco.Scenario, trajectory: baloco.Trajectory, row: int, tol: float) -> bool:
    """An independent LP: is M (g - a) = sum alpha_j (c_j - x) feasible with the documented bounds
    (alpha >= 0 on usable pushing points, |alpha| <= F/(n d) on limited ones, any sign on grasps)?"""
    contacts = scenario.contact_sets[row]
    x, a = trajectory.com[row], trajectory.com_acceleration[row]
    demand = scenario.mass * (scenario.gravity - a)
    bounds = []
    columns = []
    for support in contacts.supports:
        for c in support.points:
            d = x - c
            normal_part = float(d @ support.normal)
            tangential = float(np.linalg.norm(d - normal_part * support.normal))
            inside = normal_part > 0 and (support.friction is None or tangential <= support.friction * normal_part)
            if not (inside or support.grasp):
                continue
            high = None if support.max_force is None else support.max_force / len(support.points) / np.linalg.norm(d)
            low = -high if support.grasp and high is not None else 0.0
            bounds.append((low, high))
            columns.append(c - x)
    if not columns:
        return bool(np.linalg.norm(demand) <= tol)
    # min sum(s) s.t. -s <= G alpha - demand <= s: an L1 residual, within sqrt(3) of the 2-norm one
    g = np.array(columns).T
    m = g.shape[1]
    cost = np.concatenate([np.zeros(m), np.ones(3)])
    upper = np.block([[g, -np.eye(3)], [-g, -np.eye(3)]])
    rhs = np.concatenate([demand, -demand])
    result = linprog(cost, A_ub=upper, b_ub=rhs, bounds=[*bounds, *([(0, None)] * 3)], method="highs")
    return bool(result.status == 0 and result.fun <= tol)


@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_stairs_grasp_balanced_by_lp_and_forces_sum(method: str) -> None:
    """stairs-grasp is balanced by both methods: every row is LP-feasible with the bounds, the stored
    forces sum to M (a - g), and the hand's force stays within its max_force."""
    scenario = builtin("stairs-grasp")
    trajectory = baloco.solve(scenario, method=method)
    assert trajectory.is_balanced
    tol = 1e-3 * scenario.mass * 9.81
    for row in range(len(trajectory.com_acceleration)):
        assert _lp_feasible(scenario, trajectory, row, tol * np.sqrt(3))
    total = sum(trajectory.contact_force_table().values())
    needed = scenario.mass * (trajectory.com_acceleration - scenario.gravity)
    assert np.max(np.linalg.norm(total - needed, axis=1)) <= tol
    hand = np.linalg.norm(trajectory.forces("right_hand"), axis=1)
    assert hand.max() <= 150.0 * (1 + 1e-9)


def test_check_rejects_forces_that_do_not_sum(tmp_path: Path) -> None:
    """A file whose stored contact_forces are scaled by 1.1 no longer sums to M (a - g): the check rejects it."""
    scenario = builtin("walk")
    path = tmp_path / "walk.json"
    baloco.solve(scenario).save(path)
    assert check_balance(scenario, baloco.Trajectory.load(path)).balanced
    data = json.loads(path.read_text())
    data["contact_forces"] = {k: (np.array(v) * 1.1).tolist() for k, v in data["contact_forces"].items()}
    path.write_text(json.dumps(data))
    report = check_balance(scenario, baloco.Trajectory.load(path))
    assert not report.balanced and report.force_error > report.tolerance


def test_check_rejects_forces_outside_their_cone(tmp_path: Path) -> None:
    """Moving all of one foot's force to the other foot keeps the sum but leaves the foot's cone on
    rows where the other foot is not in contact: the check rejects it."""
    scenario = builtin("walk")
    path = tmp_path / "walk.json"
    baloco.solve(scenario).save(path)
    data = json.loads(path.read_text())
    forces = {k: np.array(v) for k, v in data["contact_forces"].items()}
    forces["left_foot"] = forces["left_foot"] + forces["right_foot"]
    forces["right_foot"] = 0.0 * forces["right_foot"]
    data["contact_forces"] = {k: v.tolist() for k, v in forces.items()}
    path.write_text(json.dumps(data))
    assert not check_balance(scenario, baloco.Trajectory.load(path)).forces_valid


points_strategy = st.lists(st.tuples(*[st.floats(-1.0, 1.0) for _ in range(3)]), min_size=1, max_size=6)


@given(
    points_strategy,
    st.lists(st.one_of(st.none(), st.floats(1.0, 400.0)), min_size=6, max_size=6),
    st.lists(st.booleans(), min_size=6, max_size=6),
    st.tuples(*[st.floats(-400.0, 400.0) for _ in range(3)]),
)
@example(
    [(-0.28125, 0.0, 0.0), (0.0, 0.0, 0.0), (0.125, 0.0, 0.0)], [1.0] + [None] * 5, [False] * 6, (-38.0, 0.0, -101.0)
)
def test_bounded_residual_matches_lsq_linear(
    points: list[tuple[float, float, float]], limits: list[float | None], grasp: list[bool], demand: tuple[float, ...]
) -> None:
    """For random contact sets, limits and grasps, cone_residual's bounded distance is at most, and close to,
    the best of three independent box-constrained least squares on the usable columns (L-BFGS-B on the
    squared residual, and scipy lsq_linear's 'trf' and 'bvls': each alone can stop short on repeated or
    collinear points) and is the residual of its multipliers, which respect the bounds."""
    pts = np.array(points, dtype=float)
    n = len(pts)
    com = np.array([0.05, -0.02, 0.7])
    normals = np.tile([0.0, 0.0, 1.0], (n, 1))
    friction = np.full(n, 0.8)
    force_limits = np.array([np.inf if f is None else f for f in limits[:n]])
    grasps = np.array(grasp[:n], dtype=bool) & np.isfinite(force_limits)
    target = np.array(demand)
    distance, alpha, usable = cone_residual(pts, normals, friction, com, target, force_limits, grasps)
    low, high = multiplier_bounds(pts, com, force_limits, grasps)
    assert np.all(alpha >= low - 1e-9) and np.all(alpha <= high * (1 + 1e-9) + 1e-9)
    assert np.all(alpha[~usable] == 0)
    if not usable.any():
        assert distance == pytest.approx(np.linalg.norm(target))
        return
    g = (com[None, :] - pts[usable]).T
    expected = min(
        float(np.linalg.norm(g @ lsq_linear(g, -target, bounds=(low[usable], high[usable]), **options).x + target))
        for options in ({"method": "trf", "tol": 1e-12, "lsmr_tol": "auto"}, {"method": "bvls", "tol": 1e-12})
    )
    box = list(
        zip(
            np.where(np.isfinite(low[usable]), low[usable], None),
            np.where(np.isfinite(high[usable]), high[usable], None),
            strict=True,
        )
    )
    quasi_newton = minimize(
        lambda w: (0.5 * float(np.sum((g @ w + target) ** 2)), g.T @ (g @ w + target)),
        np.clip(np.zeros(int(usable.sum())), low[usable], high[usable]),
        jac=True,
        method="L-BFGS-B",
        bounds=box,
        options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 10000},
    )
    expected = min(expected, float(np.linalg.norm(g @ quasi_newton.x + target)))
    assert distance == pytest.approx(float(np.linalg.norm(g @ alpha[usable] + target)), rel=1e-9, abs=1e-9)
    assert distance <= expected + 1e-6 * (1 + np.linalg.norm(target))
    assert distance >= expected - 1e-4 * (1 + np.linalg.norm(target))


def test_grasp_requires_max_force_and_a_point_shape() -> None:
    """grasp: true without max_force, or on a rectangle, is bad input naming the key."""
    with pytest.raises(ScenarioError, match="max_force"):
        baloco.hand("h", grasp=True)
    with pytest.raises(ScenarioError, match="grasp"):
        baloco.model.Contact(
            "f", baloco.model.Shape("rectangle", size=(0.2, 0.1)), [0, 0, 1], 0.8, (), None, 100.0, True
        )
    with pytest.raises(ScenarioError, match="max_force"):
        baloco.hand("h", max_force=-1.0)


def test_grasp_pulls_when_pushing_cannot_hold() -> None:
    """A CoM hanging below a grasped point (no other contact) is held only by a pull: the bounded residual
    is zero with the grasp and equals |M g| - 0 without it (the point's cone does not contain x - c)."""
    mass, g = 10.0, np.array([0.0, 0.0, -9.81])
    point = np.array([[0.0, 0.0, 1.0]])
    com = np.array([0.0, 0.0, 0.5])
    demand = mass * g
    args = (point, np.array([[0.0, 0.0, 1.0]]), np.array([np.inf]), com, demand)
    pulled, alpha, _ = cone_residual(*args, np.array([200.0]), np.array([True]))
    pushed, _, _ = cone_residual(*args, np.array([200.0]), np.array([False]))
    assert pulled == pytest.approx(0.0, abs=1e-9) and alpha[0] == pytest.approx(-mass * 9.81 / 0.5)
    assert pushed == pytest.approx(mass * 9.81)
    weak, _, _ = cone_residual(*args, np.array([50.0]), np.array([True]))
    assert weak == pytest.approx(mass * 9.81 - 50.0)


@pytest.mark.slow
def test_force_limit_enforced_by_aqp_on_a_foot() -> None:
    """With max_force = 370 N on the right foot (the weight is 360 N), aqp does the task on walk (balanced,
    converged: its CoM steps all solved) with every corner force of that foot at most 370/4 N, recomputed
    from the multipliers and the points."""
    scenario = builtin("walk")
    limited = scenario.with_contact(replace(scenario.contact("right_foot"), max_force=370.0))
    trajectory = baloco.solve(limited)
    assert trajectory.is_balanced
    assert trajectory.task.done, trajectory.task.reasons
    for i, names in enumerate(trajectory.contact_names):
        mine = np.array([n == "right_foot" for n in names], dtype=bool)
        if mine.any():
            arms = trajectory.com[i][None, :] - trajectory.contact_points[i][mine]
            corner = np.abs(trajectory.alpha[i][mine]) * np.linalg.norm(arms, axis=1)
            assert corner.max() <= 370.0 / 4 * (1 + 1e-9)
