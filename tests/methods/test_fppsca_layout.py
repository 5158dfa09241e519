"""Oracles for the FPP-SCA subproblem's columns and constant rows (methods/fppsca/layout.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from baloco.methods.fppsca import layout
from baloco.methods.fppsca.problem import build
from builders import builtin


@pytest.mark.parametrize("start", ["fixed", "free", "anchored"])
def test_objective_terms_are_j2_and_the_slack_penalty(start: str) -> None:
    """z'Pz/2 + q'z differs between two motions (with slacks) by exactly their difference of J2 + lambda sum s^2,
    J2 from the exact integrator's states (FppscaProblem.objective), for random slots per sample."""
    scenario = builtin("fpp-walk")
    scenario = replace(scenario, initial_acceleration=np.array([0.1, 0.0, 0.2]) if start == "fixed" else None)
    problem = build(scenario)
    if start == "anchored":
        problem = replace(problem, previous_acceleration=np.array([0.3, -0.1, 0.05]))
    rng = np.random.default_rng(7)
    slots = rng.integers(0, 4, problem.num_intervals + 1)
    slots[0] = 0
    lay = layout.Layout.of(slots, None if start == "fixed" else 3)
    hessian, gradient = layout.objective_terms(problem, lay)
    upper = hessian.toarray()
    full = upper + upper.T - np.diag(upper.diagonal())

    def both(seed: int) -> tuple[float, float]:
        draw = np.random.default_rng(seed)
        moved = problem if start == "fixed" else problem.with_start_acceleration(draw.normal(size=3))
        jerk = draw.normal(size=(problem.num_intervals, 3))
        x, _, a = moved.states(jerk)
        z = np.zeros(lay.size)
        z[lay.x[1:].ravel()] = x[1:].ravel()
        z[lay.a[1:].ravel()] = a[1:].ravel()
        if lay.free_start:
            z[lay.a[0]] = a[0]
        slacks = draw.normal(size=len(lay.s) + len(lay.start_s))
        z[np.concatenate([lay.s, lay.start_s])] = slacks
        quadratic = 0.5 * z @ full @ z + gradient @ z
        return quadratic, moved.objective(x, jerk) + problem.slack * float(slacks @ slacks)

    (q1, j1), (q2, j2) = both(1), both(2)
    assert q1 - q2 == pytest.approx(j1 - j2, rel=1e-9, abs=1e-6)
