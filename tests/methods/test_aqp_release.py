"""Oracles for aqp's released CoM step (docs/aqp.md, "Released CoM step"): a force-limited hand no longer pins
the alternation, and J1 still never increases.

The scenarios are the paper's walk-hand with its hand capped (``max_force``): the paper's walk, the same feet
and timing without the hand, is balanced, so a balanced plan that uses the hand at most at its cap exists (the
walk's own, the hand at zero).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import baloco
import baloco.methods.aqp.solver as solver_module
from baloco.balance import check_balance
from baloco.model import Scenario
from baloco.trajectory import Trajectory
from builders import builtin, examples

HAND = "right_hand"


def capped_walk_hand(max_force: float) -> Scenario:
    """The paper's walk-hand with its hand pressing at most ``max_force`` [N]."""
    scenario = builtin("walk-hand")
    return scenario.with_contact(replace(scenario.contact(HAND), max_force=max_force))


def hand_forces(scenario: Scenario, plan: Trajectory) -> np.ndarray:
    """|alpha_j| ||c_j - x_i|| of the hand's point at every row where it is active, from the plan's multipliers."""
    forces = []
    for i, contacts in enumerate(scenario.contact_sets[: len(plan.alpha)]):
        mine = np.array(contacts.names) == HAND
        if mine.any():
            alpha = np.abs(np.asarray(plan.alpha[i])[mine])
            forces.append(alpha * np.linalg.norm(contacts.points[mine] - plan.com[i], axis=1))
    return np.concatenate(forces)


def never_rises(plan: Trajectory) -> bool:
    """Whether the recorded J1 never increases from one subproblem to the next (round-off 1e-9 relative)."""
    history = [record.objective for record in plan.solver.iterations]
    return all(b <= a * (1 + 1e-9) + 1e-9 for a, b in itertools.pairwise(history))


def test_a_hand_capped_at_8_n_is_balanced_within_its_cap() -> None:
    """walk-hand with its hand capped at 8 N: aqp's plan is balanced by the independent check and done within 10
    subproblems, its J1 never rises, and its hand force, recomputed from the multipliers, is at most 8 N at every
    row and leans on the wall (more than 1 N at some row)."""
    scenario = capped_walk_hand(8.0)
    plan = baloco.solve(scenario, "aqp")
    report = check_balance(scenario, plan)
    assert plan.is_balanced and report.max_residual <= report.tolerance
    assert plan.task is not None and plan.task.done, plan.task
    assert len(plan.solver.iterations) <= 10 and never_rises(plan)
    forces = hand_forces(scenario, plan)
    assert forces.max() <= 8.0 * (1 + 1e-9) and forces.max() > 1.0


@pytest.mark.slow
def test_without_the_release_the_capped_hand_pins_the_alternation(monkeypatch: pytest.MonkeyPatch) -> None:
    """The stall is the alternation's, not the problem's: with every CoM step kept as it is (no release), the same
    scenario is not balanced after the 200-subproblem cap, though a balanced plan exists (the module's docstring)."""
    monkeypatch.setattr(
        solver_module, "released", lambda problem, contacts, alpha, com, stepped, objectives, step: (stepped, alpha)
    )
    scenario = capped_walk_hand(8.0)
    plan = baloco.solve(scenario, "aqp")
    assert len(plan.solver.iterations) == 200 and never_rises(plan)
    assert not plan.is_balanced


@settings(max_examples=examples(6), deadline=None)
@given(max_force=st.floats(0.5, 60.0), friction=st.sampled_from([0.3, 0.8]))
def test_j1_never_rises_with_a_capped_hand(max_force: float, friction: float) -> None:
    """On walk-hand with a random hand cap and hand friction, J1 never rises over the subproblems (release steps
    included), and a plan reported balanced passes the independent check with its hand within the cap."""
    scenario = capped_walk_hand(max_force)
    scenario = scenario.with_contact(replace(scenario.contact(HAND), friction=friction))
    plan = baloco.solve(scenario, "aqp", max_subproblems=40)
    assert never_rises(plan)
    if plan.is_balanced:
        report = check_balance(scenario, plan)
        assert report.max_residual <= report.tolerance
        assert hand_forces(scenario, plan).max() <= max_force * (1 + 1e-9)
