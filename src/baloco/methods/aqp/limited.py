"""aqp's alpha step within torque limits (:mod:`.torques`): the unlimited step's answer, its rows past a limit
solved again as small QPs."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...balance import multiplier_bounds
from .problem import NAME, AqpProblem, usable


def limited_alpha_step(
    problem: AqpProblem, com: NDArray[np.float64], friction_margin: float, alpha: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``alpha`` (:func:`~.steps.alpha_step`'s answer at ``com``) within ``problem``'s torque limits, tightened
    by ``friction_margin`` (``alpha`` itself without torque limits)."""
    if problem.torques is None:
        return alpha
    rows = problem.num_rows
    mask = usable(problem, com, friction_margin)
    demand = problem.mass * (problem.gravity[None, :] - problem.accelerations(com))
    if problem.force_limits is None or problem.grasp is None:
        bounds = np.zeros(alpha.shape), np.full(alpha.shape, np.inf)
    else:
        bounds = multiplier_bounds(
            problem.points, com[:rows], problem.force_limits * (1.0 - friction_margin), problem.grasp
        )
    return problem.torques.alpha_step(problem.points, com[:rows], demand, mask, bounds, alpha, friction_margin, NAME)
