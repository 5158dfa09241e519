"""Oracles for the AQP method (Section 3): each subproblem and the whole solve."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import LinearConstraint, lsq_linear, minimize

import baloco
from baloco.methods.aqp import AqpOptions, AqpSolver, alpha_step, build, usable
from baloco.model import Scenario
from baloco.trajectory import Status, Termination
from builders import MASS, builtin, examples, foot, make_scenario, point_contact


def two_feet(
    left: tuple[float, float, float] = (0.0, 0.1, 0.0),
    right: tuple[float, float, float] = (0.0, -0.1, 0.0),
    start: tuple[float, float, float] = (0.0, 0.0, 0.6),
    end: tuple[float, float, float] = (0.05, 0.0, 0.6),
    duration: float = 1.0,
    max_acceleration: float = 5.0,
    friction: float | None = 0.8,
    extra: list[dict[str, object]] | None = None,
) -> Scenario:
    """A double-support scenario built from the scenario format."""
    feet = [foot("left_foot", left, friction), foot("right_foot", right, friction)]
    return make_scenario(
        feet + (extra or []),
        duration=duration,
        initial_position=start,
        final_position=end,
        max_acceleration=max_acceleration,
    )


def distance_to_cone(points: np.ndarray, com: np.ndarray, demand: np.ndarray) -> float:
    """Distance from ``demand`` to the cone of the c_j - x, by bounded-variable least squares (not NNLS)."""
    if len(points) == 0:
        return float(np.linalg.norm(demand))
    result = lsq_linear((points - com).T, demand, bounds=(0, np.inf), method="bvls")
    return float(np.linalg.norm(result.fun))


def test_alpha_step_reaches_the_bounded_least_squares_optimum() -> None:
    """Each sample's alpha is optimal: its residual equals that of an independent bounded least-squares solver."""
    problem = build(builtin("walk-hand"))
    com = AqpSolver(problem).initial_guess()
    com = com + np.random.default_rng(0).normal(scale=0.02, size=com.shape)
    com[0], com[-1] = problem.x0, problem.xf
    alpha = alpha_step(problem, com, friction_margin=0.0)
    eps = np.linalg.norm(problem.residuals(com, alpha), axis=1)
    demand = MASS * (problem.gravity - problem.accelerations(com))
    mask = usable(problem, com, 0.0)
    for i in range(problem.num_rows):
        columns = np.flatnonzero(mask[i])
        reference = lsq_linear((problem.points[i, columns] - com[i]).T, demand[i], bounds=(0, np.inf), method="bvls")
        assert eps[i] == pytest.approx(np.linalg.norm(reference.fun), abs=1e-6)


def test_com_step_is_the_least_squares_optimum_when_constraints_are_inactive() -> None:
    """The banded CoM step equals the dense least-squares optimum built from the residual definition."""
    problem = build(builtin("walk"))
    solver = AqpSolver(problem)
    com = solver.initial_guess()
    alpha = alpha_step(problem, com, 1e-4)
    stepped = solver.com_step(alpha, com)
    assert not isinstance(stepped, str)
    # Dense Jacobian of the residuals w.r.t. the free positions, by unit perturbations (exact: eps is affine).
    free = com[1:-1].reshape(-1)

    def eps(u: np.ndarray) -> np.ndarray:
        x = np.vstack([problem.x0, u.reshape(-1, 3), problem.xf])
        return problem.residuals(x, alpha).reshape(-1)

    base = eps(free)
    jac = np.column_stack([eps(free + e) - base for e in np.eye(free.size)])
    step = np.linalg.lstsq(jac, -base, rcond=None)[0]
    dense = free + step
    assert np.max(np.abs(stepped[1:-1].reshape(-1) - dense)) < 1e-7


def test_com_step_with_binding_acceleration_bound_matches_a_dense_qp() -> None:
    """With |a| <= a_max binding, the CoM step's J1 is no worse than an independent dense trust-constr QP solve."""
    scenario = two_feet(end=(0.3, 0.0, 0.6), duration=1.0, max_acceleration=1.5)
    problem = build(scenario)
    solver = AqpSolver(problem, AqpOptions(friction_margin=0.0))
    com = solver.initial_guess()
    alpha = alpha_step(problem, com, 0.0)
    stepped = solver.com_step(alpha, com)
    assert not isinstance(stepped, str)
    assert np.max(np.abs(problem.accelerations(stepped))) <= 1.5 + 1e-6

    def j1(u: np.ndarray) -> float:
        x = np.vstack([problem.x0, u.reshape(-1, 3), problem.xf])
        r = problem.residuals(x, alpha)
        return float(np.sum(r * r))

    # Affine maps u -> eps and u -> a from the definitions, by unit perturbations.
    free = com[1:-1].reshape(-1)

    def rows(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.vstack([problem.x0, u.reshape(-1, 3), problem.xf])
        return problem.residuals(x, alpha).reshape(-1), problem.accelerations(x).reshape(-1)

    eps0, acc0 = rows(free)
    basis = np.eye(free.size)
    jac_eps = np.column_stack([rows(free + e)[0] - eps0 for e in basis])
    jac_acc = np.column_stack([rows(free + e)[1] - acc0 for e in basis])
    bound = LinearConstraint(jac_acc, -1.5 - acc0, 1.5 - acc0)

    def j1_step(d: np.ndarray) -> float:
        r = eps0 + jac_eps @ d
        return float(r @ r)

    dense = minimize(
        j1_step,
        np.zeros(free.size),
        jac=lambda d: 2 * jac_eps.T @ (eps0 + jac_eps @ d),
        hess=lambda d: 2 * jac_eps.T @ jac_eps,
        constraints=[bound],
        method="trust-constr",
        options={"gtol": 1e-10, "xtol": 1e-12, "maxiter": 5000},
    )
    assert np.max(np.abs(acc0 + jac_acc @ dense.x)) <= 1.5 + 1e-5
    assert np.max(np.abs(problem.accelerations(com))) > 1.5, "the test needs the bound to bind"
    assert j1(stepped[1:-1].reshape(-1)) <= dense.fun * (1 + 1e-4) + 1e-6


def test_com_step_residual_form_gives_the_quadratic_form_minimiser(monkeypatch: pytest.MonkeyPatch) -> None:
    """The CoM step's second form (the residual as variables, tried when Clarabel does not solve the quadratic
    form) has the same minimiser: on a step with a binding |a| <= a_max, J1 of both agree to 1e-6 relative."""
    from baloco.exceptions import SolverError
    from baloco.methods.aqp import steps

    scenario = two_feet(end=(0.3, 0.0, 0.6), duration=1.0, max_acceleration=1.5)
    problem = build(scenario)
    solver = AqpSolver(problem, AqpOptions(friction_margin=0.0))
    com = solver.initial_guess()
    alpha = alpha_step(problem, com, 0.0)
    quadratic = solver.com_step(alpha, com)
    real = steps.conic.solve_clarabel
    forms: list[str] = []

    def first_fails(*args: object) -> np.ndarray:
        forms.append(str(args[-1]))
        if len(forms) == 1:
            raise SolverError("aqp", "forced")
        return real(*args)  # type: ignore[arg-type]

    monkeypatch.setattr(steps.conic, "solve_clarabel", first_fails)
    residual = solver.com_step(alpha, com)
    assert forms == ["CoM step SOCP", "CoM step SOCP (residual form)"]
    assert not isinstance(quadratic, str) and not isinstance(residual, str)
    j1 = [float(np.sum(problem.residuals(x, alpha) ** 2)) for x in (quadratic, residual)]
    assert j1[1] == pytest.approx(j1[0], rel=1e-6, abs=1e-6)
    assert np.max(np.abs(problem.accelerations(residual))) <= 1.5 + 1e-6


def test_subproblems_option_solves_exactly_that_many_alternating_steps() -> None:
    """subproblems=N records N subproblems, alternating alpha and CoM steps, alpha first (paper's Fig. 2 = 2)."""
    for n in (1, 2, 5):
        trajectory = baloco.solve(builtin("walk"), subproblems=n)
        kinds = [record.kind for record in trajectory.solver.iterations]
        assert kinds == ["alpha" if k % 2 == 0 else "com" for k in range(n)]


def test_j1_after_four_subproblems_is_over_1000_times_smaller() -> None:
    """The paper's claim on the walk: J1 after 4 optimisations is more than 1000 times smaller than after the first."""
    history = baloco.solve(builtin("walk"), subproblems=4).solver.iterations
    assert history[3].objective < history[0].objective / 1000


@pytest.mark.parametrize("name", ["walk", "walk-hand", "jump"])
def test_builtin_scenarios_solve_to_balanced_by_an_lp_check(name: str) -> None:
    """Every built-in Section 3 scenario ends balanced, and a BVLS distance to the cone agrees on each sample."""
    scenario = builtin(name)
    trajectory = baloco.solve(scenario)
    assert trajectory.status is Status.BALANCED
    tolerance = 1e-3 * MASS * 9.81
    for i, acceleration in enumerate(trajectory.com_acceleration):
        contacts = scenario.contact_sets[i]
        d = trajectory.com[i] - contacts.points
        normal_part = np.einsum("ij,ij->i", d, contacts.normals)
        angle = np.arccos(np.clip(normal_part / np.linalg.norm(d, axis=1), -1, 1))
        ok = angle <= np.arctan(contacts.friction)
        demand = MASS * (scenario.gravity - acceleration)
        assert distance_to_cone(contacts.points[ok], trajectory.com[i], demand) <= tolerance * (1 + 1e-6)


def test_jump_flight_follows_gravity() -> None:
    """During the jump's flight (no contact) the CoM acceleration equals g."""
    scenario = builtin("jump")
    trajectory = baloco.solve(scenario)
    flight = [i for i in range(scenario.num_intervals) if scenario.contact_sets[i].is_flight]
    assert len(flight) == 4
    assert np.allclose(trajectory.com_acceleration[flight], scenario.gravity, atol=1e-3 / MASS * 0.99)


def test_used_multipliers_keep_the_com_in_their_friction_cones() -> None:
    """Every point given a positive multiplier has the CoM within its friction angle (independent angle test)."""
    scenario = builtin("walk-hand")
    trajectory = baloco.solve(scenario)
    for i, alpha in enumerate(trajectory.alpha):
        contacts = scenario.contact_sets[i]
        d = trajectory.com[i] - contacts.points
        cos = np.einsum("ij,ij->i", d, contacts.normals) / np.linalg.norm(d, axis=1)
        used = alpha > 1e-9
        assert np.all(np.arccos(np.clip(cos[used], -1, 1)) <= np.arctan(contacts.friction[used]))


def test_free_fall_between_equal_ends_is_reported_not_balanced() -> None:
    """With no contact at all, returning to x0 from rest cannot follow a = g: the result is not_balanced."""
    scenario = make_scenario([], final_position=(0, 0, 0.6), max_acceleration=20.0)
    trajectory = baloco.solve(scenario, max_subproblems=20)
    assert trajectory.status is Status.NOT_BALANCED
    assert trajectory.solver.termination is Termination.SUBPROBLEM_LIMIT
    assert len(trajectory.verdict.unbalanced_times) > 0
    failing = set(np.round(trajectory.verdict.unbalanced_times, 9))
    for t, acceleration in zip(scenario.times, trajectory.com_acceleration, strict=False):
        off = MASS * np.linalg.norm(acceleration - scenario.gravity) > 1e-3 * MASS * 9.81
        assert off == (round(float(t), 9) in failing)


def test_wall_only_contact_cannot_hold_the_robot_up() -> None:
    """A single hand on a vertical wall (horizontal forces only) with fixed ends is never reported balanced."""
    hand = point_contact("hand", (0.0, -0.4, 0.6), normal=(0, 1, 0), friction=0.5)
    scenario = make_scenario([hand], final_position=(0, 0, 0.6), max_acceleration=20.0)
    assert baloco.solve(scenario, max_subproblems=30).status is Status.NOT_BALANCED


@settings(max_examples=examples(15))
@given(
    dx=st.floats(-0.15, 0.15),
    dy=st.floats(-0.08, 0.08),
    height=st.floats(0.4, 0.9),
    gap=st.floats(0.15, 0.3),
    step=st.floats(0.0, 0.1),
    friction=st.sampled_from([None, 0.5, 0.8, 1.2]),
)
def test_whatever_aqp_calls_balanced_passes_an_independent_check(
    dx: float, dy: float, height: float, gap: float, step: float, friction: float | None
) -> None:
    """On random double supports, what aqp reports balanced is within tolerance of the cone (BVLS) at each sample."""
    scenario = two_feet(
        left=(0.0, gap / 2, 0.0),
        right=(step, -gap / 2, 0.0),
        start=(dx, dy, height),
        end=(step / 2, 0.0, height),
        friction=friction,
    )
    trajectory = baloco.solve(scenario, max_subproblems=30)
    history = [record.objective for record in trajectory.solver.iterations]
    assert all(b <= a * (1 + 1e-9) + 1e-9 for a, b in itertools.pairwise(history))
    if trajectory.status is not Status.BALANCED:
        return
    tolerance = 1e-3 * MASS * 9.81
    for i, acceleration in enumerate(trajectory.com_acceleration):
        contacts = scenario.contact_sets[i]
        d = trajectory.com[i] - contacts.points
        cos = np.einsum("ij,ij->i", d, contacts.normals) / np.linalg.norm(d, axis=1)
        ok = np.arccos(np.clip(cos, -1, 1)) <= np.arctan(contacts.friction)
        demand = MASS * (scenario.gravity - acceleration)
        assert distance_to_cone(contacts.points[ok], trajectory.com[i], demand) <= tolerance * (1 + 1e-6)


def test_unknown_option_is_a_clear_error() -> None:
    """A misspelt option raises OptionError naming it."""
    with pytest.raises(baloco.OptionError, match="subproblem"):
        baloco.solve(builtin("walk"), subproblem=2)


def test_missing_final_position_is_a_scenario_error() -> None:
    """aqp needs com.final_position; without it the error names that key."""
    scenario = two_feet()
    from dataclasses import replace

    with pytest.raises(baloco.ScenarioError) as info:
        baloco.solve(replace(scenario, final_position=None))
    assert info.value.key == "com.final_position"


def test_reach_limit_keeps_the_com_within_leg_length_and_balanced() -> None:
    """With `reach` on the feet, the jump stays within reach of every foot in contact and is still balanced."""
    scenario = builtin("jump-reach")
    trajectory = baloco.solve(scenario, max_subproblems=100)
    assert trajectory.status is Status.BALANCED
    for i in range(1, scenario.num_intervals):
        for contact in scenario.contacts:
            for phase in contact.phases:
                if contact.reach is not None and phase.is_active(float(scenario.times[i])):
                    assert np.linalg.norm(trajectory.com[i] - phase.position) <= contact.reach + 1e-9
    unlimited = baloco.solve(builtin("jump"))
    assert trajectory.com[:, 2].max() < unlimited.com[:, 2].max() - 0.1


def test_a_balanced_guess_beyond_a_max_is_not_accepted_as_is() -> None:
    """A guess that balances every sample but starts with a_0 = 6 m/s^2 > a_max = 5 (at rest while the
    CoM falls at 0.6 m/s, as a warm start after a push) is not returned: the plan keeps |a_i| <= a_max."""
    from dataclasses import replace

    scenario = replace(two_feet(end=(0.0, 0.0, 0.6)), initial_velocity=np.array([0.0, 0.0, -0.6]))
    guess = np.repeat(scenario.initial_position[None, :], scenario.num_intervals + 1, axis=0)
    problem = build(scenario)
    assert np.max(np.abs(problem.accelerations(guess))) == pytest.approx(6.0)
    assert np.max(np.abs(problem.residuals(guess, alpha_step(problem, guess, 0.0)))) < 1e-6  # balanced as it is
    plan = baloco.solve(scenario, method="aqp", warm_start=baloco.WarmStart(initial_guess=guess))
    assert plan.status is Status.BALANCED
    assert np.max(np.abs(problem.accelerations(plan.com))) <= 5.0 * (1 + 1e-9)
