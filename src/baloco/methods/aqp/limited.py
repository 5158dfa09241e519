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


EXTRAPOLATION = (8.0, 4.0, 2.0)  # multiples of the last CoM step tried beyond it


def extrapolated(
    problem: AqpProblem,
    com: NDArray[np.float64],
    previous: NDArray[np.float64],
    alpha: NDArray[np.float64],
    friction_margin: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The CoM positions and multipliers of the alpha step, tried further along the last CoM step.

    With torque limits the two steps pin each other (for fixed multipliers the CoM moves along the limits'
    slabs, for fixed CoM the multipliers sit on them), and the alternation crawls. So the positions
    com + s (com - ``previous``) are tried for each s of :data:`EXTRAPOLATION` (every bound on the CoM alone
    kept), each with its own limited alpha step; the first with a smaller J1 than (``com``, ``alpha``) is
    kept, else ``com`` and ``alpha``: J1 never increases.
    """
    from .steps import alpha_step, feasible

    def j1(x: NDArray[np.float64], a: NDArray[np.float64]) -> float:
        return float(np.sum(problem.residuals(x, a) ** 2))

    here = j1(com, alpha)
    step = com - previous
    none = np.zeros(alpha.shape, dtype=bool)
    for scale in EXTRAPOLATION:
        x = com + scale * step
        x[0], x[len(x) - len(problem.tail) :] = problem.x0, problem.tail
        if not feasible(problem, x, none, friction_margin):
            continue
        a = limited_alpha_step(problem, x, friction_margin, alpha_step(problem, x, friction_margin))
        if j1(x, a) < here:
            return x, a
    return com, alpha


SETTLED = 1e-4  # [fraction of M |g|] with torque limits, a largest residual this small ends a stalled alternation
STALL = 1e-6  # relative decrease of J1 over a round (two subproblems) below which the alternation has stalled


def settled(objectives: list[float], largest: float, weight: float) -> bool:
    """Whether a torque-limited alternation has stalled inside :data:`SETTLED` (its residual ``largest`` [N],
    ``weight`` M |g| [N]): J1 (``objectives``, one per subproblem) fell by less than :data:`STALL` over the last
    round. Block-coordinate descent with the limits coupling both blocks can stop short of J1 = 0; ten times
    inside the contract's tolerance, the plan is balanced and within the limits."""
    if len(objectives) < 3 or largest > SETTLED * weight:
        return False
    return objectives[-3] - objectives[-1] <= STALL * objectives[-3]
