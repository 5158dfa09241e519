"""The Section 2 balance criterion and the independent check, against independent oracles."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, event, example, given
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from baloco.balance import balance_residual, check_balance, inside_cones, judge, projected_zmp, usable_mask
from baloco.exceptions import TrajectoryMismatchError
from baloco.model import Scenario
from baloco.trajectory import Discretization, Status, Trajectory
from builders import builtin, foot, make_scenario

G = np.array([0.0, 0.0, -9.81])
MASS = 30.0
TOL = 1e-3 * MASS * 9.81  # the contract's tolerance, 1e-3 M |g| [N]
UP = np.array([0.0, 0.0, 1.0])

floats = st.floats(allow_nan=False, allow_infinity=False)


def vec(low: float, high: float) -> st.SearchStrategy[NDArray[np.float64]]:
    return st.tuples(*(st.floats(low, high) for _ in range(3))).map(lambda v: np.array(v, dtype=float))


def grid_vec(half_width: float, steps: int = 16) -> st.SearchStrategy[NDArray[np.float64]]:
    """Vectors on a grid of pitch half_width / steps: no near-degenerate 1e-9 offsets, whose
    cones are too ill-conditioned for an LP oracle with a 1e-9 feasibility tolerance."""
    coordinate = st.integers(-steps, steps).map(lambda k: k * half_width / steps)
    return st.tuples(coordinate, coordinate, coordinate).map(lambda v: np.array(v, dtype=float))


def unit_vectors() -> st.SearchStrategy[NDArray[np.float64]]:
    def polar(angles: tuple[float, float]) -> NDArray[np.float64]:
        theta, phi = angles
        return np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])

    return st.tuples(st.floats(0.0, math.pi), st.floats(-math.pi, math.pi)).map(polar)


def residual_of(
    com: NDArray[np.float64], acc: NDArray[np.float64], points: NDArray[np.float64], friction: float = math.inf
) -> float:
    n = len(points)
    return balance_residual(MASS, G, com, acc, points, np.tile(UP, (n, 1)), np.full(n, friction))[0]


def two_feet() -> NDArray[np.float64]:
    """Corners of two flat 0.2 x 0.1 m feet at y = ±0.1: support polygon x in [-0.1, 0.1], y in [-0.15, 0.15]."""
    return np.array([[sx * 0.1, y + sy * 0.05, 0.0] for y in (0.1, -0.1) for sx in (1, -1) for sy in (1, -1)])


# --- static balance and flight: analytic answers -------------------------------------------


@pytest.mark.parametrize("friction", [math.inf, 0.8])
@pytest.mark.parametrize("xy", [(0.0, 0.0), (0.09, 0.14), (-0.05, -0.1), (0.0, -0.149)])
def test_static_com_above_the_support_polygon_is_balanced(xy: tuple[float, float], friction: float) -> None:
    """a = 0 with the CoM above the interior of a flat support polygon is balanced (residual ~ 0)."""
    com = np.array([*xy, 0.6])
    assert residual_of(com, np.zeros(3), two_feet(), friction) <= 1e-9


@pytest.mark.parametrize("friction", [math.inf, 0.8])
@pytest.mark.parametrize("xy", [(0.15, 0.0), (0.0, 0.2), (0.12, 0.16), (-0.3, 0.0)])
def test_static_com_outside_the_support_polygon_is_not_balanced(xy: tuple[float, float], friction: float) -> None:
    """a = 0 with the CoM above a point outside the support polygon is not balanced."""
    com = np.array([*xy, 0.6])
    assert residual_of(com, np.zeros(3), two_feet(), friction) > TOL


@pytest.mark.parametrize("offset", [0.0, 0.05, 0.3, 1.0, 5.0])
def test_single_point_residual_is_the_distance_to_its_ray(offset: float) -> None:
    """With one contact point the cone is the ray along c - x, so the static residual is
    M|g| sin(phi), phi the angle between g and c - x (analytic)."""
    com = np.array([offset, 0.0, 0.8])
    point = np.zeros((1, 3))
    phi = math.atan2(offset, 0.8)
    assert residual_of(com, np.zeros(3), point) == pytest.approx(MASS * 9.81 * math.sin(phi), abs=1e-9)


@given(acc=vec(-20.0, 20.0), com=vec(-2.0, 2.0))
def test_flight_is_balanced_iff_a_equals_g(acc: NDArray[np.float64], com: NDArray[np.float64]) -> None:
    """With no contact the residual is M |g - a|: zero exactly when a = g."""
    empty = np.zeros((0, 3))
    residual, alpha, usable = balance_residual(MASS, G, com, acc, empty, empty, np.zeros(0))
    assert residual == pytest.approx(MASS * np.linalg.norm(G - acc))
    assert alpha.shape == (0,) and usable.shape == (0,)
    assert balance_residual(MASS, G, com, G.copy(), empty, empty, np.zeros(0))[0] == 0.0


# --- flat coplanar contacts: the criterion is the ZMP-in-polygon test ----------------------


@st.composite
def flat_cases(draw: st.DrawFn) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]:
    ground = draw(st.floats(-0.2, 0.2))
    points = []
    for _ in range(draw(st.integers(1, 3))):
        cx, cy = draw(st.floats(-0.4, 0.4)), draw(st.floats(-0.4, 0.4))
        length, width, yaw = draw(st.floats(0.05, 0.3)), draw(st.floats(0.05, 0.3)), draw(st.floats(-math.pi, math.pi))
        u = np.array([math.cos(yaw), math.sin(yaw)])
        v = np.array([-u[1], u[0]])
        for su, sv in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            points.append([*(np.array([cx, cy]) + su * length / 2 * u + sv * width / 2 * v), ground])
    com = np.array([draw(st.floats(-0.5, 0.5)), draw(st.floats(-0.5, 0.5)), ground + draw(st.floats(0.3, 1.0))])
    acc = draw(vec(-3.0, 3.0))
    return np.array(points), com, acc, ground


@given(flat_cases())
def test_flat_criterion_agrees_with_zmp_in_support_polygon(
    case: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float],
) -> None:
    """Flat coplanar contacts, no friction limit: residual <= tolerance iff the ZMP
    x + z a_xy / (g_z - a_z)... (classic formula) lies in the convex hull of the contact
    points (scipy ConvexHull), for cases at least 2 cm from the polygon's boundary."""
    points, com, acc, ground = case
    height = com[2] - ground
    g0 = -G[2]
    zmp_xy = com[:2] - height * acc[:2] / (g0 + acc[2])  # classic ZMP on flat ground
    hull = ConvexHull(points[:, :2])
    signed = float(np.max(hull.equations[:, :2] @ zmp_xy + hull.equations[:, 2]))  # <0 inside
    assume(abs(signed) >= 0.02)
    balanced = residual_of(com, acc, points) <= TOL
    event("ZMP inside" if signed < 0 else "ZMP outside")
    assert balanced is (signed < 0)
    zmp = projected_zmp(com, acc, G, height=ground)[0]
    np.testing.assert_allclose(zmp[:2], zmp_xy, atol=1e-12)


# --- non-coplanar contacts: NNLS against an LP membership test -----------------------------


def lp_feasible(generators: NDArray[np.float64], demand: NDArray[np.float64]) -> bool:
    """Whether demand = generators @ alpha has a solution alpha >= 0 (LP feasibility)."""
    n = generators.shape[1]
    result = linprog(np.zeros(n), A_eq=generators, b_eq=demand, bounds=[(0, None)] * n, method="highs")
    assert result.status in (0, 2), result.message
    return bool(result.status == 0)


def separation(generators: NDArray[np.float64], demand: NDArray[np.float64]) -> float:
    """A lower bound on the distance from demand to the cone of the generators (Farkas LP):
    max y.demand / |y| over y with y.w_j <= 0 for all j, |y|_inf <= 1."""
    result = linprog(
        -demand, A_ub=generators.T, b_ub=np.zeros(generators.shape[1]), bounds=[(-1, 1)] * 3, method="highs"
    )
    assert result.status == 0, result.message
    y = result.x
    return float(y @ demand / np.linalg.norm(y)) if np.linalg.norm(y) > 0 else 0.0


def angle_usable(
    points: NDArray[np.float64], normals: NDArray[np.float64], mu: NDArray[np.float64], com: NDArray[np.float64]
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """Usable points by angle: angle(x - c, n) <= atan(mu) (< 90 deg without limit); also the
    angular distance to that limit."""
    d = com - points
    cos = np.einsum("ij,ij->i", d, normals) / np.linalg.norm(d, axis=1)
    angle = np.arccos(np.clip(cos, -1.0, 1.0))
    limit = np.where(np.isinf(mu), math.pi / 2, np.arctan(mu))
    return angle <= limit, np.abs(angle - limit)


@st.composite
def contact_cases(draw: st.DrawFn) -> dict[str, Any]:
    n = draw(st.integers(1, 6))
    points = np.array([draw(grid_vec(1.0)) for _ in range(n)])
    com = draw(grid_vec(1.0))
    assume(np.min(np.linalg.norm(points - com, axis=1)) > 0.05)
    normals = []
    for c in points:  # random surfaces, or ones facing the CoM up to a tilt (mostly usable)
        facing = com - c + draw(vec(-0.5, 0.5))
        use_facing = draw(st.booleans()) and np.linalg.norm(facing) > 1e-6
        normals.append(facing / np.linalg.norm(facing) if use_facing else draw(unit_vectors()))
    mu = np.array([draw(st.one_of(st.just(math.inf), st.floats(0.1, 3.0))) for _ in range(n)])
    usable, _ = angle_usable(points, np.array(normals), mu, com)
    if draw(st.booleans()):  # a demand built inside the cone of the usable points, then nudged
        weights = np.array([draw(st.floats(0.0, 30.0)) for _ in range(n)]) * usable
        demand = (points - com).T @ weights + draw(vec(-0.5, 0.5))
    else:
        demand = draw(vec(-30.0, 30.0))
    return {"points": points, "normals": np.array(normals), "mu": mu, "com": com, "demand": demand}


INSIDE_EXAMPLE = {  # flat square under the CoM plus a wall point: demand well inside the cone
    "points": np.array([[0.2, 0.2, 0.0], [-0.2, 0.2, 0.0], [-0.2, -0.2, 0.0], [0.2, -0.2, 0.0], [0.0, 0.5, 0.5]]),
    "normals": np.array([[0.0, 0.0, 1.0]] * 4 + [[0.0, -1.0, 0.0]]),
    "mu": np.array([0.8, 0.8, 0.8, 0.8, math.inf]),
    "com": np.array([0.0, 0.0, 0.6]),
    "demand": np.array([1.0, 2.0, -20.0]),
}


@pytest.mark.slow
@given(contact_cases())
@example(INSIDE_EXAMPLE)
@example({**INSIDE_EXAMPLE, "demand": np.array([0.0, -5.0, -1.0])})
def test_nnls_residual_agrees_with_lp_membership(case: dict[str, Any]) -> None:
    """On random non-coplanar contact sets, residual <= tolerance iff M (g - a) is a
    non-negative combination of the usable c_j - x (LP feasibility), away from the cone's
    boundary (feasible under ±delta perturbations, or separated by >= delta); the residual is
    |demand - sum alpha_j w_j| for the returned alpha >= 0, zero on unusable points."""
    points, normals, mu, com, demand = (case[k] for k in ("points", "normals", "mu", "com", "demand"))
    usable, margin = angle_usable(points, normals, mu, com)
    assume(np.min(margin) > 1e-6)
    acc = G - demand / MASS
    residual, alpha, mask = balance_residual(MASS, G, com, acc, points, normals, mu)
    np.testing.assert_array_equal(mask, usable)
    assert np.all(alpha >= 0) and np.all(alpha[~usable] == 0)
    generators = (points - com).T
    assert residual == pytest.approx(np.linalg.norm(demand - generators @ alpha), abs=1e-9)
    assert residual <= np.linalg.norm(demand) + 1e-9
    if not usable.any():
        event("no usable point")
        assert residual == pytest.approx(np.linalg.norm(demand))
        return
    w = generators[:, usable]
    delta = 5 * TOL
    if lp_feasible(w, demand):
        assume(all(lp_feasible(w, demand + s * delta * e) for e in np.eye(3) for s in (1, -1)))
        event("inside the cone")
        assert residual <= TOL
    else:
        gap = separation(w, demand)
        assume(gap >= delta)
        event("outside the cone")
        assert residual >= gap * (1 - 1e-7) - 1e-9  # the LP bound, up to the solvers' precision
        assert residual > TOL


# --- usable points and the projected ZMP ---------------------------------------------------


CONE_CONTACTS = st.lists(
    st.tuples(vec(-1.0, 1.0), unit_vectors(), st.one_of(st.just(math.inf), st.floats(0.05, 5.0))),
    min_size=1,
    max_size=8,
)
"""Up to 8 contact points (position, unit normal, friction coefficient or none)."""


def clear_of_the_cone_edges(
    contacts: list[tuple[NDArray[np.float64], NDArray[np.float64], float]], com: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """The contacts' points, normals and friction, and which are usable by the cone angle; examples with the
    CoM on a point or within 1e-9 rad of a cone's edge are rejected (round-off decides there)."""
    points = np.array([c[0] for c in contacts])
    normals = np.array([c[1] for c in contacts])
    mu = np.array([c[2] for c in contacts])
    assume(np.min(np.linalg.norm(points - com, axis=1)) > 1e-3)
    expected, margin = angle_usable(points, normals, mu, com)
    assume(np.min(margin) > 1e-9)
    return points, normals, mu, expected


@given(CONE_CONTACTS, vec(-1.0, 1.0))
def test_usable_mask_agrees_with_the_cone_angle(
    contacts: list[tuple[NDArray[np.float64], NDArray[np.float64], float]], com: NDArray[np.float64]
) -> None:
    """A point is usable iff the angle between x - c and n is at most atan(mu) (below 90 deg with no limit)."""
    points, normals, mu, expected = clear_of_the_cone_edges(contacts, com)
    np.testing.assert_array_equal(usable_mask(points, normals, mu, com), expected)


@given(CONE_CONTACTS, vec(-1.0, 1.0))
def test_inside_cones_agrees_with_the_cone_angle(
    contacts: list[tuple[NDArray[np.float64], NDArray[np.float64], float]], com: NDArray[np.float64]
) -> None:
    """The cone test on precomputed limits keeps a point iff the angle between x - c and n is at most atan(mu)."""
    points, normals, mu, expected = clear_of_the_cone_edges(contacts, com)
    bounded = np.isfinite(mu)
    found = inside_cones(com[None, :] - points, normals, np.where(bounded, mu, 0.0), ~bounded)
    np.testing.assert_array_equal(found, expected)


@pytest.mark.parametrize(
    ("degrees", "usable"), [(0.0, True), (44.0, True), (46.0, False), (89.0, False), (135.0, False)]
)
def test_usable_mask_with_mu_1_is_a_45_degree_cone(degrees: float, usable: bool) -> None:
    """mu = 1: the cone's half-angle is 45 degrees."""
    angle = math.radians(degrees)
    com = np.array([math.sin(angle), 0.0, math.cos(angle)])
    assert bool(usable_mask(np.zeros((1, 3)), UP[None, :], np.ones(1), com)[0]) is usable


@given(vec(-1.0, 1.0), vec(-5.0, 5.0), st.floats(-0.5, 0.5))
def test_projected_zmp_lies_on_the_plane_and_the_line(
    com: NDArray[np.float64], acc: NDArray[np.float64], height: float
) -> None:
    """The projected ZMP is on z = height and on the line x + s (g - a) (NaN when g - a does not point down)."""
    direction = G - acc
    zmp = projected_zmp(com, acc, G, height=height)
    assert zmp.shape == (1, 3)
    if direction[2] >= -1e-9:
        assert np.all(np.isnan(zmp))
        return
    point = zmp[0]
    assert point[2] == pytest.approx(height, abs=1e-9)
    s = (height - com[2]) / direction[2]
    np.testing.assert_allclose(point, com + s * direction, atol=1e-9)
    assert np.linalg.norm(np.cross(point - com, direction)) <= 1e-9 * (1 + np.linalg.norm(point - com))


def test_projected_zmp_handles_rows() -> None:
    """Rows of CoM and acceleration give one ZMP row each; a = g gives NaN."""
    com = np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 0.5]])
    acc = np.array([[1.0, 0.0, 0.0], G])
    zmp = projected_zmp(com, acc, G)
    np.testing.assert_allclose(zmp[0], [-1.0 / 9.81, 0.0, 0.0])
    assert np.all(np.isnan(zmp[1]))


# --- check_balance and judge on hand-built trajectories ------------------------------------


def box_scenario(duration: float = 1.0, phases: list[dict[str, Any]] | None = None, z0: float = 0.6) -> Scenario:
    """One flat 1 m x 1 m pad centred at the origin (support polygon |x|, |y| <= 0.5), no friction limit."""
    pad = foot("pad", shape={"rectangle": [1.0, 1.0]}, friction=None, phases=phases)
    return make_scenario(
        [pad],
        source="<memory>",
        name="box",
        mass=MASS,
        duration=duration,
        initial_position=(0.0, 0.0, z0),
        max_acceleration=50.0,
    )


def integrate_fd(scenario: Scenario, acc: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions and velocities of the finite-difference relations (eqs. 6-7) from K accelerations."""
    dt = scenario.dt
    x = [scenario.initial_position.copy()]
    v = [scenario.initial_velocity.copy()]
    for a in acc:
        v.append(v[-1] + a * dt)
        x.append(x[-1] + v[-1] * dt)
    return np.array(x), np.array(v)


def trajectory(
    scenario: Scenario,
    x: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    discretization: Discretization = Discretization.FINITE_DIFFERENCE,
) -> Trajectory:
    sets = scenario.contact_sets[: len(a)]
    return Trajectory(
        scenario=scenario.name,
        method="hand",
        discretization=discretization,
        mass=scenario.mass,
        gravity=scenario.gravity,
        dt=scenario.dt,
        t=scenario.times,
        com=x,
        com_velocity=v,
        com_acceleration=a,
        contact_points=[c.points for c in sets],
        contact_names=[list(c.names) for c in sets],
        alpha=[np.zeros(c.size) for c in sets],
    )


def test_standing_still_above_the_support_is_balanced() -> None:
    """x constant above the pad, v = 0, a = 0: every row balanced and the rows consistent."""
    scenario = box_scenario()
    k = scenario.num_intervals
    x = np.tile(scenario.initial_position, (k + 1, 1))
    report = check_balance(scenario, trajectory(scenario, x, np.zeros((k + 1, 3)), np.zeros((k, 3))))
    assert report.balanced and report.consistent
    assert report.unbalanced_times == [] and report.max_residual <= 1e-9
    assert len(report.residuals) == k
    np.testing.assert_allclose(report.times, scenario.times[:k])


def test_unbalanced_times_name_exactly_the_failing_samples() -> None:
    """A consistent trajectory with hard horizontal pushes at samples 3, 4 and 8 (ZMP 0.73 m from the CoM, outside
    the pad by the ZMP formula) fails at exactly 0.3, 0.4 and 0.8 s."""
    scenario = box_scenario()
    acc = np.zeros((scenario.num_intervals, 3))
    acc[3, 0], acc[4, 0], acc[8, 1] = 12.0, -12.0, 12.0
    x, v = integrate_fd(scenario, acc)
    for i in range(len(acc)):
        zmp = projected_zmp(x[i], acc[i], G)[0]
        assert bool(max(abs(zmp[0]), abs(zmp[1])) > 0.5) is (i in (3, 4, 8))
    report = check_balance(scenario, trajectory(scenario, x, v, acc))
    assert report.consistent
    np.testing.assert_allclose(report.unbalanced_times, [0.3, 0.4, 0.8])
    assert list(np.flatnonzero(report.failing)) == [3, 4, 8]
    assert not report.balanced


def test_accelerations_inconsistent_with_positions_are_not_balanced() -> None:
    """Rows that each pass the criterion but whose accelerations do not follow from the positions
    (standing still with a = 1 m/s^2 forward) are judged not balanced."""
    scenario = box_scenario()
    k = scenario.num_intervals
    x = np.tile(scenario.initial_position, (k + 1, 1))
    acc = np.tile([1.0, 0.0, 0.0], (k, 1))  # ZMP 6 cm behind the CoM, inside the pad
    report = check_balance(scenario, trajectory(scenario, x, np.zeros((k + 1, 3)), acc))
    assert report.unbalanced_times == []
    assert report.kinematic_error == pytest.approx(1.0)  # [m/s^2]: a against (v_{i+1} - v_i) / dt = 0
    assert not report.consistent and not report.balanced
    judged = judge(scenario, trajectory(scenario, x, np.zeros((k + 1, 3)), acc))
    assert judged.status is Status.NOT_BALANCED and "finite-difference" in judged.solver.message


def test_acceleration_tolerance_does_not_shrink_with_dt() -> None:
    """At dt = 1 ms, accelerations 0.9 m/s^2 off the positions' second differences are inconsistent
    (a position tolerance on a dt^2 would let them pass)."""
    scenario = dataclasses.replace(box_scenario(), dt=0.001, duration=0.05)
    k = scenario.num_intervals
    x = np.tile(scenario.initial_position, (k + 1, 1))
    acc = np.tile([0.9, 0.0, 0.0], (k, 1))
    report = check_balance(scenario, trajectory(scenario, x, np.zeros((k + 1, 3)), acc))
    assert report.kinematic_error == pytest.approx(0.9) and not report.consistent


def test_times_off_the_grid_are_inconsistent() -> None:
    """A file whose sample times are reversed (same count and dt) is not consistent with the scenario's grid."""
    scenario = box_scenario()
    k = scenario.num_intervals
    x = np.tile(scenario.initial_position, (k + 1, 1))
    rows = trajectory(scenario, x, np.zeros((k + 1, 3)), np.zeros((k, 3)))
    report = check_balance(scenario, rows.with_(t=rows.t[::-1].copy()))
    assert report.time_error == pytest.approx(scenario.duration) and not report.balanced


def test_trajectory_not_starting_at_the_initial_state_is_inconsistent() -> None:
    """Rows that follow eqs. 6-7 but start 1 cm away from the scenario's x0 are not consistent."""
    scenario = box_scenario()
    k = scenario.num_intervals
    x = np.tile(scenario.initial_position + np.array([0.01, 0.0, 0.0]), (k + 1, 1))
    report = check_balance(scenario, trajectory(scenario, x, np.zeros((k + 1, 3)), np.zeros((k, 3))))
    assert report.kinematic_error == pytest.approx(0.01) and not report.balanced


def test_flight_trajectory_is_balanced_only_in_free_fall() -> None:
    """Stand, free-fall (a = g) during a 0.3 s flight, land with a hard upward push: balanced.
    Pushing sideways once in flight makes exactly that sample fail."""
    phases = [{"start": 0.0, "end": 0.3, "position": [0, 0, 0]}, {"start": 0.6, "position": [0, 0, 0]}]
    scenario = box_scenario(phases=phases, z0=1.0)
    assert [c.is_flight for c in scenario.contact_sets[:8]] == [False] * 3 + [True] * 3 + [False] * 2
    acc = np.zeros((scenario.num_intervals, 3))
    acc[3:6] = G
    acc[6] = -3 * G  # stops the fall: v_7 = 0
    x, v = integrate_fd(scenario, acc)
    assert np.allclose(v[7:], 0.0) and x[-1, 2] > 0.3
    report = check_balance(scenario, trajectory(scenario, x, v, acc))
    assert report.balanced, report.residuals
    acc[4] += [1.0, 0.0, 0.0]
    x, v = integrate_fd(scenario, acc)
    report = check_balance(scenario, trajectory(scenario, x, v, acc))
    np.testing.assert_allclose(report.unbalanced_times, [0.4])
    assert report.residuals[4] == pytest.approx(MASS * 1.0)


def test_jerk_trajectory_integrated_exactly_is_consistent() -> None:
    """Rows integrated exactly from piecewise-constant jerk (K+1 accelerations) are consistent;
    judging covers all K+1 rows."""
    scenario = box_scenario()
    dt, k = scenario.dt, scenario.num_intervals
    rng = np.random.default_rng(3)
    jerk = rng.uniform(-1.0, 1.0, (k, 3))
    x, v, a = [scenario.initial_position], [np.zeros(3)], [np.zeros(3)]
    for j in jerk:
        x.append(x[-1] + v[-1] * dt + a[-1] * dt**2 / 2 + j * dt**3 / 6)
        v.append(v[-1] + a[-1] * dt + j * dt**2 / 2)
        a.append(a[-1] + j * dt)
    traj = trajectory(scenario, np.array(x), np.array(v), np.array(a), Discretization.JERK)
    report = check_balance(scenario, traj)
    assert report.kinematic_error <= 1e-12 and report.consistent
    assert len(report.residuals) == k + 1 and report.balanced
    x_bad = np.array(x)
    x_bad[5, 2] += 1e-3
    assert not check_balance(
        scenario, trajectory(scenario, x_bad, np.array(v), np.array(a), Discretization.JERK)
    ).consistent


def test_check_balance_rejects_a_trajectory_on_another_grid() -> None:
    """A trajectory with a different number of samples than the scenario is refused, not judged."""
    scenario = box_scenario()
    other = box_scenario(duration=2.0)
    k = other.num_intervals
    x = np.tile(other.initial_position, (k + 1, 1))
    with pytest.raises(TrajectoryMismatchError, match="expected the scenario's 11 samples") as caught:
        check_balance(scenario, trajectory(other, x, np.zeros((k + 1, 3)), np.zeros((k, 3))))
    assert caught.value.key == "t"


def test_judge_sets_not_balanced_when_one_sample_fails() -> None:
    """judge: status balanced when all rows pass; not_balanced with that time, max residual and
    per-row residuals when only the last row fails."""
    scenario = box_scenario()
    k = scenario.num_intervals
    acc = np.zeros((k, 3))
    x, v = integrate_fd(scenario, acc)
    good = judge(scenario, trajectory(scenario, x, v, acc))
    assert good.status is Status.BALANCED and good.is_balanced and good.verdict.unbalanced_times == ()
    assert good.verdict.residuals is not None and len(good.verdict.residuals) == k
    acc[k - 1, 0] = 10.0
    x, v = integrate_fd(scenario, acc)
    bad = judge(scenario, trajectory(scenario, x, v, acc))
    assert bad.status is Status.NOT_BALANCED and not bad.is_balanced
    np.testing.assert_allclose(bad.verdict.unbalanced_times, [scenario.times[k - 1]])
    assert bad.verdict.residuals is not None
    assert bad.max_residual == pytest.approx(float(np.max(bad.verdict.residuals))) and bad.max_residual > TOL
    assert np.sum(bad.verdict.residuals > TOL) == 1


# --- the multipliers of a file are a certificate, never a verdict ------------------------------


@pytest.mark.slow
@given(
    seed=st.integers(0, 2**32 - 1),
    scale=st.floats(1e-3, 1e3),
    shift=st.floats(-0.05, 0.05),
)
def test_forged_multipliers_cannot_make_an_unbalanced_row_pass(seed: int, scale: float, shift: float) -> None:
    """Whatever multipliers a file carries, the verdict per row equals the NNLS-only verdict."""
    import baloco

    scenario = builtin("walk")
    honest = baloco.solve(scenario)
    rng = np.random.default_rng(seed)
    com = honest.com.copy()
    com[1:-1, 1] += shift  # move the CoM sideways: some rows become unbalanced
    v = np.vstack([honest.com_velocity[0], np.diff(com, axis=0) / honest.dt])
    forged_alpha = [np.abs(rng.normal(size=len(a))) * scale * (rng.random() < 0.8) for a in honest.alpha]
    forged = honest.with_(com=com, com_velocity=v, com_acceleration=np.diff(v, axis=0) / honest.dt, alpha=forged_alpha)
    with_certificates = check_balance(scenario, forged)
    nnls_only = check_balance(scenario, forged, use_multipliers=False)
    np.testing.assert_array_equal(with_certificates.failing, nnls_only.failing)
    assert np.all(with_certificates.residuals >= nnls_only.residuals - 1e-9)


def test_multipliers_of_other_contact_points_are_ignored() -> None:
    """Multipliers filed against contact points that are not the scenario's are not used as a certificate."""
    import baloco

    scenario = builtin("walk")
    honest = baloco.solve(scenario)
    moved = [p + np.array([0.0, 0.0, 0.3]) for p in honest.contact_points]
    report = check_balance(scenario, honest.with_(contact_points=moved))
    exact = check_balance(scenario, honest, use_multipliers=False)
    np.testing.assert_allclose(report.residuals, exact.residuals, atol=1e-12)
