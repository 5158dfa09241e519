"""Oracles for the Section 4 method (FPP-SCA on the CoM jerk MPC)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import baloco
from baloco.balance import check_balance
from baloco.exceptions import OptionError, ScenarioError
from baloco.methods import fppsca
from baloco.methods.fppsca import layout, restriction, socp, subsolve
from baloco.methods.fppsca.facets import facet_quadratic
from baloco.methods.fppsca.problem import point_rows
from baloco.model import load_scenario, parse_scenario
from baloco.trajectory import Discretization, Status, Termination, Trajectory
from builders import builtin, examples, foot, make_scenario, phase_data, point_contact, scenario_data

EXAMPLES = sorted((Path(__file__).parents[2] / "examples" / "scenarios").glob("*.yaml"))


def scenario_from(contacts: list[dict[str, Any]], duration: float = 2.0, **com: Any) -> baloco.Scenario:
    """A 0.6 m high scenario tracking a 0.3 m straight walk forward over ``duration``."""
    reference = [(0.0, (0.0, 0.0, 0.6)), (duration, (0.3, 0.0, 0.6))]
    return make_scenario(contacts, source="<test>", duration=duration, reference=reference, **com)


def standing(**com: Any) -> baloco.Scenario:
    """Both feet down the whole time."""
    return scenario_from([foot("left", (0.05, 0.1, 0.0)), foot("right", (0.05, -0.1, 0.0))], **com)


def assert_independently_balanced(scenario: baloco.Scenario, trajectory: Trajectory) -> None:
    report = check_balance(scenario, trajectory)
    assert report.balanced, report.unbalanced_times
    assert trajectory.status is Status.BALANCED


@pytest.mark.parametrize("name", ["fpp-walk", "fpp-walk-hand", "stairs"])
def test_builtin_section4_scenarios_are_balanced(name: str) -> None:
    """Every built-in Section 4 scenario ends balanced under the independent check, with J2/slack histories."""
    scenario = builtin(name)
    trajectory = baloco.solve(scenario, method="fppsca")
    assert_independently_balanced(scenario, trajectory)
    k = scenario.num_intervals
    assert trajectory.discretization is Discretization.JERK
    assert trajectory.com.shape == trajectory.com_acceleration.shape == (k + 1, 3)
    assert trajectory.details.jerk_plan is not None
    assert trajectory.details.jerk_plan.reference.shape == (k + 1, 3)
    assert trajectory.details.jerk_plan.com_jerk.shape == (k, 3)
    assert 1 <= len(trajectory.solver.iterations) <= 5
    assert all(it.kind == "qcqp" and it.objective > 0 for it in trajectory.solver.iterations)
    assert trajectory.solver.iterations[-1].max_violation_ratio <= 1e-4


def test_fpp_walk_lowers_from_0_75_to_the_reference_height() -> None:
    """The CoM starts at 0.75 m and ends within 1 cm of the 0.6 m reference height (Fig. 7 right)."""
    trajectory = baloco.solve(builtin("fpp-walk"), method="fppsca")
    assert trajectory.com[0, 2] == pytest.approx(0.75)
    assert abs(trajectory.com[-10:, 2] - 0.6).max() < 0.01


def test_stairs_track_the_height_above_the_stairs() -> None:
    """On the stairs the CoM ends within 1 cm of 0.6 m above the top stair (0.3 m)."""
    trajectory = baloco.solve(builtin("stairs"), method="fppsca")
    assert abs(trajectory.com[-5:, 2] - 0.9).max() < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_harder_example_scenarios_are_balanced(path: Path) -> None:
    """Side-steps by a wall, a step up with a rail, an off-reference start, uneven feet with a hand: balanced."""
    scenario = load_scenario(path)
    assert_independently_balanced(scenario, baloco.solve(scenario, method="fppsca"))


def test_unbalanceable_scenario_reports_failing_times() -> None:
    """Feet off the ground with only a hand on a wall cannot be balanced: not_balanced at those times."""
    scenario = scenario_from(
        [
            {
                "name": "feet",
                "shape": {"rectangle": [0.283, 0.3]},
                "friction": 0.8,
                "phases": [{"start": 0.0, "end": 0.8, "position": [0, 0, 0]}, {"start": 1.2, "position": [0.3, 0, 0]}],
            },
            {
                "name": "hand",
                "shape": {"point": True},
                "normal": [0, 1, 0],
                "friction": 0.8,
                "phases": [{"start": 0.7, "end": 1.3, "position": [0.15, -0.45, 0.6]}],
            },
        ]
    )
    trajectory = baloco.solve(scenario, method="fppsca")
    report = check_balance(scenario, trajectory)
    assert trajectory.status is Status.NOT_BALANCED and not report.balanced
    assert set(np.round(report.unbalanced_times, 6)) >= {0.8, 0.9, 1.0, 1.1}
    assert list(trajectory.verdict.unbalanced_times) == report.unbalanced_times
    assert trajectory.details.jerk_plan is not None
    slacks = trajectory.details.jerk_plan.slacks
    assert slacks[8:12].min() > 1e-2


@settings(max_examples=examples(40), deadline=None)
@given(directions=arrays(np.float64, (4, 3), elements=st.floats(-2, 2, allow_nan=False)))
def test_split_parts_are_semidefinite_and_add_up(directions: np.ndarray) -> None:
    """F'F - G'G = A (facet_quadratic's block), and F'F is A's positive part from its eigen-decomposition."""
    offsets = np.cross(directions, directions[::-1])
    a, _, _ = facet_quadratic(offsets, directions, np.array([0.0, 0.0, -9.81]))
    f, g = restriction.facet_split(directions)
    plus = np.einsum("nki,nkj->nij", f, f)
    minus = -np.einsum("nki,nkj->nij", g, g)
    np.testing.assert_allclose(plus + minus, a, atol=1e-12)
    values, vectors = np.linalg.eigh(a)
    positive = np.einsum("nik,nk,njk->nij", vectors, np.clip(values, 0.0, None), vectors)
    np.testing.assert_allclose(plus, positive, atol=1e-12)
    # Rank 2 each: the restriction keeps a 2-row cone per facet.
    for block, d in zip(plus, directions, strict=True):
        assert np.sum(np.linalg.eigvalsh(block) > 1e-9 * (1 + np.linalg.norm(d))) <= 2


@settings(max_examples=examples(40), deadline=None)
@given(
    pair=arrays(np.float64, (2, 3), elements=st.floats(-1, 1, allow_nan=False)),
    u=arrays(np.float64, 6, elements=st.floats(-3, 3, allow_nan=False)),
    z=arrays(np.float64, 6, elements=st.floats(-3, 3, allow_nan=False)),
)
def test_restriction_is_an_upper_bound_touching_at_the_iterate(pair: np.ndarray, u: np.ndarray, z: np.ndarray) -> None:
    """The convexified constraint (15) is >= the original one everywhere and equal at the iterate z."""
    e = np.cross(pair[0], pair[1])[None, :]
    d = (pair[1] - pair[0])[None, :]
    a, q, b = facet_quadratic(e, d, np.array([0.0, 0.0, -9.81]))
    f, g = restriction.facet_split(d)
    a_minus = -g[0].T @ g[0]

    def original(v: np.ndarray) -> float:
        return float(v @ a[0] @ v + q[0] @ v - b[0])

    def restricted(v: np.ndarray) -> float:
        return float(np.sum((f[0] @ v) ** 2) + (2 * z @ a_minus + q[0]) @ v - b[0] - z @ a_minus @ z)

    scale = 1.0 + abs(original(u)) + abs(restricted(u))
    assert restricted(u) >= original(u) - 1e-9 * scale
    assert restricted(z) == pytest.approx(original(z), abs=1e-9 * (1 + abs(original(z))))


def true_facet_values(scenario: baloco.Scenario, facets: list[Any], x: Any, a: Any) -> Any:
    """Scaled triple products (c_k - x) x (c_l - x) . (g - a) recomputed from the hull vertices."""
    out = []
    for i, fac in enumerate(facets):
        if fac.kind != "cone":
            continue
        pts = scenario.contact_sets[i].points[list(fac.vertices)]
        w = pts - x[i]
        n = np.cross(w, np.roll(w, -1, axis=0))
        out.append((n @ (scenario.gravity - a[i])) / np.linalg.norm(n, axis=1) / 9.81)
    return np.concatenate(out)


def test_feasible_iterate_stays_feasible_and_j2_does_not_increase() -> None:
    """From a balanced first iterate (rest inside the feet), each subproblem stays feasible and J2 never rises."""
    scenario = standing(initial_position=[0.05, 0.02, 0.72])
    solver = fppsca.FppscaSolver(fppsca.build(scenario), fppsca.FppscaOptions(initial_guess="zero"))
    x, acc, jerk = solver.initial_guess()
    first_objective = solver.problem.objective(x, jerk)
    facets = solver.facets(x)
    assert true_facet_values(scenario, facets, x, acc).min() >= 0.0
    objective = solver.problem.objective(x, jerk)
    sub = solver.assemble(np.array([f.size for f in facets]))
    for _ in range(4):
        socp.fill(solver.problem, sub, facets, x, acc, "facet")
        solution = subsolve.solve(sub)
        jerk = sub.layout.jerk(solution, solver.problem.initial_state[2], scenario.dt)
        x, _, acc = solver.problem.states(jerk)
        assert true_facet_values(scenario, facets, x, acc).min() >= -1e-7
        new_objective = solver.problem.objective(x, jerk)
        assert new_objective <= objective * (1 + 1e-6) + 1e-9
        objective = new_objective
    assert objective < 0.5 * first_objective


def test_com_keeps_its_distance_from_a_hand_contact() -> None:
    """A reference running into the wall a hand touches leaves the CoM >= min_normal_distance off the wall."""
    scenario = make_scenario(
        [
            foot("feet", shape={"rectangle": [0.283, 0.5]}, friction=None),
            point_contact("hand", normal=(0, 1, 0), phases=[phase_data(0.5, (0.0, -0.45, 0.6))]),
        ],
        source="<test>",
        duration=2.0,
        reference=[(0.0, (0, 0, 0.6)), (1.0, (0.0, -0.45, 0.6))],
    )
    trajectory = baloco.solve(scenario, method="fppsca", min_normal_distance=0.15)
    hand_y = -0.45
    assert (trajectory.com[5:, 1] - hand_y).min() >= 0.15 - 1e-6
    assert_independently_balanced(scenario, trajectory)


@pytest.mark.parametrize("guess", ["zero", "tracking", "reference"])
def test_every_first_iterate_reaches_balance(guess: str) -> None:
    """The paper's z0 = 0 and the other first iterates all end balanced on fpp-walk-hand."""
    scenario = builtin("fpp-walk-hand")
    assert_independently_balanced(scenario, baloco.solve(scenario, method="fppsca", initial_guess=guess))


def test_paper_facets_balance_the_flat_walk_and_refuse_a_hand() -> None:
    """facets='paper' balances fpp-walk; it has no construction for a hand, which is an OptionError."""
    scenario = builtin("fpp-walk")
    assert_independently_balanced(scenario, baloco.solve(scenario, method="fppsca", facets="paper"))
    with pytest.raises(OptionError):
        baloco.solve(builtin("fpp-walk-hand"), method="fppsca", facets="paper")


def test_unsolvable_subproblem_is_wrapped() -> None:
    """A hard constraint that no jerk can meet gives a full not_balanced trajectory with SOLVER_FAILED."""
    scenario = standing(initial_velocity=[0.0, 6.0, 0.0], max_acceleration=0.5)
    trajectory = baloco.solve(scenario, method="fppsca")
    assert trajectory.solver.termination is Termination.SOLVER_FAILED
    assert "clarabel" in trajectory.solver.message
    assert trajectory.status is Status.NOT_BALANCED
    assert len(trajectory.com) == scenario.num_intervals + 1
    assert not check_balance(scenario, trajectory).balanced


def test_bad_options_and_missing_reference() -> None:
    """Unknown or invalid options raise OptionError; no reference and no final position raise ScenarioError."""
    scenario = builtin("fpp-walk")
    for options in ({"subproblem": 3}, {"subproblems": 0}, {"facets": "box"}, {"initial_guess": "aqp2"}):
        with pytest.raises(OptionError):
            baloco.solve(scenario, method="fppsca", **options)
    with pytest.raises(OptionError):
        baloco.solve(scenario, method="fppsca", warm_start=baloco.WarmStart(initial_guess=np.zeros((3, 3))))
    with pytest.raises(OptionError, match="initial_guess"):
        baloco.solve(scenario, method="fppsca", initial_guess=np.zeros((scenario.num_intervals, 3)))
    data = scenario_data([foot("feet", friction=None)])
    with pytest.raises(ScenarioError) as info:
        baloco.solve(parse_scenario(data, source="bare.yaml"), method="fppsca")
    assert info.value.key == "reference" and info.value.source == "bare.yaml"


def test_trajectory_file_round_trip(tmp_path: Path) -> None:
    """The result saves as baloco-trajectory/1 with discretization jerk and reads back to the same rows."""
    scenario = builtin("fpp-walk")
    trajectory = baloco.solve(scenario, method="fppsca")
    path = tmp_path / "out.json"
    trajectory.save(path)
    again = Trajectory.load(path)
    assert again.discretization is Discretization.JERK
    np.testing.assert_allclose(again.com, trajectory.com)
    assert again.details.jerk_plan is not None and trajectory.details.jerk_plan is not None
    np.testing.assert_allclose(again.details.jerk_plan.reference, trajectory.details.jerk_plan.reference)
    assert check_balance(scenario, again).balanced


@pytest.mark.slow
def test_two_point_supports_of_a_trot_are_balanced() -> None:
    """Diagonal pairs of point feet (planar wedge cones, with equality facets) end balanced under the check."""
    feet = {"lf": [0.2, 0.15, 0.0], "rf": [0.2, -0.15, 0.0], "lh": [-0.2, 0.15, 0.0], "rh": [-0.2, -0.15, 0.0]}
    swing = {"lf", "rh"}
    contacts = [
        {
            "name": name,
            "shape": {"point": True},
            "friction": 0.9,
            "phases": [{"start": 0.0, "end": 1.0, "position": p}, {"start": 1.5, "position": p}]
            if name in swing
            else [{"start": 0.0, "position": p}],
        }
        for name, p in feet.items()
    ]
    scenario = scenario_from(contacts, duration=2.5, initial_position=[0.0, 0.0, 0.4])
    trajectory = baloco.solve(scenario, method="fppsca", max_subproblems=10)
    assert_independently_balanced(scenario, trajectory)


@settings(max_examples=examples(40), deadline=None)
@given(
    corners=arrays(np.float64, (6, 2), elements=st.floats(-0.3, 0.3, allow_nan=False)),
    com=arrays(np.float64, 3, elements=st.floats(-0.8, 0.8, allow_nan=False)),
    height=st.floats(0.0, 0.3),
)
def test_left_out_point_constraints_are_implied_by_the_kept_ones(
    corners: np.ndarray, com: np.ndarray, height: float
) -> None:
    """The CoM is in the friction cone of every point iff it is in those of the kept ones; same for the distances."""
    from baloco.model.contacts import ContactSet, Support

    points = np.column_stack([corners, np.full(len(corners), height)])
    normal = np.array([0.0, 0.0, 1.0])
    supports = (
        Support("a", "points", points[:3].mean(axis=0), normal, 0.7, points[:3]),
        Support("b", "points", points[3:].mean(axis=0), normal, 0.7, points[3:]),
    )
    contacts = ContactSet.from_supports(supports)
    rows = point_rows(contacts)

    def in_cones(index: np.ndarray) -> bool:
        d = com[None, :] - contacts.points[index]
        along = d @ normal
        tangential = np.linalg.norm(d - along[:, None] * normal, axis=1)
        return bool(np.all(tangential <= 0.7 * along + 1e-9))

    assert in_cones(rows.friction) == in_cones(np.arange(contacts.size))
    distances = (com[None, :] - contacts.points) @ normal
    kept = com @ rows.distance_normals.T - rows.distance_offsets
    assert kept.min() == pytest.approx(distances.min(), abs=1e-12)


def test_socp_dynamics_are_the_exact_integrator() -> None:
    """Positions and accelerations integrated exactly from any jerks satisfy the SOCP's dynamics rows."""
    scenario = standing(initial_velocity=[0.3, -0.1, 0.05], initial_acceleration=[0.5, 0.2, -0.4])
    solver = fppsca.FppscaSolver(fppsca.build(scenario))
    k = scenario.num_intervals
    lay = layout.Layout.of(np.zeros(k + 1, dtype=np.int64))
    jerk = np.random.default_rng(3).normal(size=(k, 3)) * 5.0
    x, _, a = solver.problem.states(jerk)
    z = np.zeros(lay.size)
    z[lay.x[1:].ravel()] = x[1:].ravel()
    z[lay.a[1:].ravel()] = a[1:].ravel()
    matrix, rhs = layout.dynamics(solver.problem, lay)
    np.testing.assert_allclose(matrix @ z, rhs, atol=1e-12)
    np.testing.assert_allclose(lay.jerk(z, a[0], scenario.dt), jerk, atol=1e-9)


def test_tracking_guess_solves_the_unconstrained_tracking_problem() -> None:
    """The banded tracking first iterate equals the dense least-squares solution through the integrator's linear map."""
    scenario = builtin("fpp-walk")
    problem = fppsca.build(scenario)
    solver = fppsca.FppscaSolver(problem, fppsca.FppscaOptions(initial_guess="tracking"))
    k = problem.num_intervals
    free = problem.states(np.zeros((k, 3)))[0][1:]  # x = free + Pu j, by superposition of unit jerks
    unit = np.zeros((k, 3))
    pu = np.zeros((k, k))
    for column in range(k):
        unit[:] = 0.0
        unit[column, 0] = 1.0
        pu[:, column] = problem.states(unit)[0][1:, 0] - free[:, 0]
    normal = problem.tracking * pu.T @ pu + problem.jerk * np.eye(problem.num_intervals)
    dense = np.linalg.solve(normal, problem.tracking * pu.T @ (problem.reference[1:] - free))
    np.testing.assert_allclose(solver.initial_guess()[2], dense, atol=1e-6 * np.abs(dense).max())


def test_reach_limit_holds_in_fppsca_and_stays_balanced() -> None:
    """With `reach` on the feet, fppsca keeps the CoM within reach of every foot in contact, and balanced."""
    scenario = builtin("jump-reach")
    trajectory = baloco.solve(scenario, method="fppsca")
    assert trajectory.status is Status.BALANCED
    for i, t in enumerate(scenario.times[1:], start=1):
        for contact in scenario.contacts:
            for phase in contact.phases:
                if contact.reach is not None and phase.is_active(float(t)):
                    assert np.linalg.norm(trajectory.com[i] - phase.position) <= contact.reach * (1 + 1e-6)


def test_shared_point_rows_are_those_of_each_contact_set() -> None:
    """Rows kept across builds (by the sets' numbers) equal point_rows of each set computed afresh."""
    from baloco.methods.fppsca import problem as problem_module
    from baloco.methods.fppsca.forces import without_grasps

    problem_module.SHARED_ROWS.clear()
    for name in ("stairs", "fpp-walk-hand", "fpp-walk", "stairs"):
        for contacts in builtin(name).contact_sets:
            shared = problem_module.shared_point_rows(contacts)
            fresh = problem_module.point_rows(without_grasps(contacts))
            for got, want in zip(vars(shared).values(), vars(fresh).values(), strict=True):
                np.testing.assert_array_equal(got, want)


def test_refill_with_the_same_facets_equals_a_fresh_fill() -> None:
    """Filling a subproblem again about a new iterate (facet numbers kept) gives the A and b of a fresh assembly
    filled once about that iterate (everything recomputed)."""
    scenario = builtin("fpp-walk-hand")
    solver = fppsca.FppscaSolver(fppsca.build(scenario), fppsca.FppscaOptions())
    x, acc, _ = solver.initial_guess()
    facets = solver.facets(x, acc)
    sizes = np.array([f.size for f in facets])
    kept = solver.assemble(sizes)
    socp.fill(solver.problem, kept, facets, x, acc, "facet")
    rng = np.random.default_rng(3)
    x2, acc2 = x + rng.normal(0.0, 0.01, x.shape), acc + rng.normal(0.0, 0.2, acc.shape)
    socp.fill(solver.problem, kept, facets, x2, acc2, "facet")
    assert kept.facet_parts is not None and kept.facet_parts.holds(facets)
    fresh = solver.assemble(sizes)
    socp.fill(solver.problem, fresh, facets, x2, acc2, "facet")
    np.testing.assert_array_equal(kept.a.toarray(), fresh.a.toarray())
    np.testing.assert_array_equal(kept.b, fresh.b)
    np.testing.assert_array_equal(kept.facet_scale, fresh.facet_scale)


def test_filled_facet_cones_encode_restriction_15_at_any_point() -> None:
    """At any column vector v, each filled facet cone's rows s = b - A v satisfy
    (s0 - s3)(s0 + s3) - s1^2 - s2^2 = s_k - sigma_k r_k(u): the cone holds exactly when the scaled restriction
    (15) about the iterate z, r_k(u) = u'(A - A-)u + (q + 2 A- z)'u - b + ... recomputed from the facet's
    quadratic and its concave part, is at most the slack."""
    scenario = builtin("fpp-walk-hand")
    solver = fppsca.FppscaSolver(fppsca.build(scenario), fppsca.FppscaOptions())
    com, acc, _ = solver.initial_guess()
    facets = solver.facets(com, acc)
    sub = solver.assemble(np.array([f.size for f in facets]))
    socp.fill(solver.problem, sub, facets, com, acc, "facet")
    lay = sub.layout
    v = np.random.default_rng(5).normal(0.0, 1.0, lay.size)
    s = (sub.b - sub.a @ v)[sub.facet_row0 :].reshape(-1, 4)
    slot = 0
    for i, fac in enumerate(facets):
        if fac.size:
            a, q, b = facet_quadratic(fac.offsets, fac.directions, scenario.gravity)
            _, g = restriction.facet_split(fac.directions)
        for k in range(int(sub.slots[i])):
            cone, slack = s[slot], v[lay.s[slot]]
            margin = (cone[0] - cone[3]) * (cone[0] + cone[3]) - cone[1] ** 2 - cone[2] ** 2
            if k < fac.size:
                u = np.concatenate([v[lay.x[i]], v[lay.a[i]]])
                z = np.concatenate([com[i], acc[i]])
                concave = -g[k].T @ g[k]
                r = u @ (a[k] - concave) @ u + (q[k] + 2.0 * concave @ z) @ u - b[k] - z @ concave @ z
                normal = fac.offsets[k] + np.cross(fac.directions[k], com[i])
                sigma = 1.0 / (max(float(np.linalg.norm(normal)), layout.MIN_FACET_NORM) * 9.81)
                assert margin == pytest.approx(slack - sigma * r, rel=1e-9, abs=1e-9)
            else:  # an unused slot constrains nothing but its own slack
                assert margin == pytest.approx(slack, rel=1e-9, abs=1e-9)
            slot += 1
    assert slot == lay.num_facets


def test_screened_violation_is_the_largest_violation_of_the_left_out_rows() -> None:
    """On any solution vector, screened_violation is the largest violation, row by row, of |a_i| <= a_max and of
    n . x_i >= offset + d over the rows a screened subproblem leaves out (0 when none is violated)."""
    solver = fppsca.FppscaSolver(fppsca.build(builtin("fpp-walk")), fppsca.FppscaOptions())
    com, acc, _ = solver.initial_guess()
    facets = solver.facets(com, acc)
    solver.screening = True
    sub = solver.assemble(np.array([f.size for f in facets]))
    assert sub.screened
    p, lay, margin = solver.problem, sub.layout, solver.distance_margins()
    d = np.broadcast_to(margin, p.points.distance_offsets.shape)
    first = 0 if lay.free_start else 1
    for scale in (0.01, 30.0):
        v = np.random.default_rng(7).normal(0.0, scale, lay.size) + subsolve.guess(sub, com, acc)
        worst = 0.0
        for i in range(first, lay.k + 1):
            for axis in range(3):
                worst = max(worst, abs(v[lay.a[i, axis]]) - p.scenario.max_acceleration)
        for row, sample in enumerate(p.points.distance_samples):
            height = float(p.points.distance_normals[row] @ v[lay.x[sample]])
            worst = max(worst, p.points.distance_offsets[row] + d[row] - height)
        assert socp.screened_violation(p, sub, v, margin) == pytest.approx(worst, rel=1e-12, abs=1e-12)


def test_a_force_limited_single_support_is_refused_as_unsupported(tmp_path: Path) -> None:
    """walk with max_force 370 N on the right foot: fppsca refuses it with UnsupportedError (method, feature, and
    the first time and count of the samples at which the right foot is the only active contact, found from the
    phases independently); `baloco solve --method fppsca` exits 2 (bad input, no traceback)."""
    from dataclasses import replace

    from baloco.cli import EXIT_BAD_INPUT, main
    from baloco.exceptions import UnsupportedError

    scenario = builtin("walk")
    limited = scenario.with_contact(replace(scenario.contact("right_foot"), max_force=370.0))
    alone = [
        float(t)
        for t in scenario.times[1:]
        if [c.name for c in scenario.contacts if any(p.is_active(t) for p in c.phases)] == ["right_foot"]
    ]
    assert alone, "walk has a single support on the right foot"
    with pytest.raises(UnsupportedError) as info:
        baloco.solve(limited, method="fppsca")
    assert (info.value.method, info.value.feature) == ("fppsca", "force limits on every contact of a sample")
    assert f"at t = {alone[0]:g} s and {len(alone) - 1} more" in info.value.reason
    path = tmp_path / "limited.yaml"
    baloco.save_scenario(limited, path)
    assert main(["solve", str(path), "--method", "fppsca", "--quiet", "--out", str(tmp_path / "x.json")]) == (
        EXIT_BAD_INPUT
    )
