"""aqp within force and torque limits: the alpha step within torque limits (:mod:`.torques`: the unlimited step's
answer, its rows past a limit solved again as small QPs), the extrapolated CoM of the alpha step, the released CoM
step and the settled stop."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ...balance import multiplier_bounds
from .problem import NAME, AqpProblem, usable
from .steps import alpha_step, banded_solution, com_from_free, com_system, feasible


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


EXTRAPOLATION = (64.0, 16.0, 4.0, 2.0)  # multiples of the last CoM step tried beyond it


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
    kept, else ``com`` and ``alpha``: J1 never increases. The long steps first: on the Romeo built-ins they
    save the most subproblems.
    """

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


PINNED = 0.25  # a CoM step that lowers J1 by less than this fraction of it is pinned: releasing a contact is tried


def limited_contacts(problem: AqpProblem) -> tuple[NDArray[np.bool_], ...]:
    """Per contact with a force limit, a grasp or torque rows, the mask ``(K, n)`` of its points in every row,
    in the order of the contacts' names."""
    limits, grasp = problem.force_limits, problem.grasp
    if (limits is None or grasp is None) and problem.torques is None:
        return ()
    width = problem.points.shape[1]
    names = np.full((problem.num_rows, width), "", dtype=object)
    for i, contacts in enumerate(problem.scenario.planner_contact_sets[: problem.num_rows]):
        names[i, : contacts.size] = contacts.names
    chosen: set[str] = set()
    if limits is not None and grasp is not None:
        chosen |= set(names[problem.valid & (np.isfinite(limits) | grasp)])
    if problem.torques is not None:
        chosen |= {name for constraint in problem.torques.constraints for name in constraint.contacts}
    return tuple(np.asarray(problem.valid & (names == name), dtype=bool) for name in sorted(chosen))


CoMStep = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]


def released(
    problem: AqpProblem,
    contacts: tuple[NDArray[np.bool_], ...],
    alpha: NDArray[np.float64],
    com: NDArray[np.float64],
    stepped: NDArray[np.float64],
    objectives: tuple[float, float],
    com_step: CoMStep,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The CoM step ``stepped`` from ``com`` with ``alpha``, or, where the limits pin it, the CoM step with one
    limited contact (of ``contacts``, :func:`limited_contacts`) released: the CoM positions and multipliers kept.
    ``objectives`` are J1 at (``com``, ``alpha``) and at (``stepped``, ``alpha``), which the loop has already
    computed (:meth:`~.problem.AqpProblem.residual_norms`, as every J1 here).

    For fixed multipliers a force limit is a ball about its point and a torque limit a pair of slabs, and the
    alpha step leaves each of them through the current CoM when it puts the force or the torque on its limit. The
    CoM cannot cross them, and the alternation stalls at a point that is not stationary for the pair (x, alpha):
    the contact's force could shrink while the CoM moves. So when ``stepped`` lowers J1 by less than
    :data:`PINNED` of it, each limited contact carrying force, the lightest first, has its multipliers set to 0 in
    every row and ``com_step`` is solved again with them; the first pair with a smaller J1 than (``stepped``,
    ``alpha``) is kept, else that one. ``com`` is feasible for the released multipliers too (a contact less is a
    support, balls and slabs less), so the CoM step keeps J1 from rising, and J1 never increases. A contact whose
    release cannot win (J1's unconstrained minimum over the CoM already above) is skipped without a conic solve.
    """

    def j1(x: NDArray[np.float64], a: NDArray[np.float64]) -> float:
        norms, _ = problem.residual_norms(x, a)
        return float(norms @ norms)

    here, best = objectives
    if not contacts or best < (1.0 - PINNED) * here:
        return stepped, alpha
    lever = np.linalg.norm(problem.points - com[: problem.num_rows, None, :], axis=2)
    carried = np.array([np.sum(np.abs(alpha[mask]) * lever[mask]) for mask in contacts])
    for k in np.argsort(carried, kind="stable"):
        if carried[k] == 0:
            continue
        free = np.where(contacts[k], 0.0, alpha)
        if j1(com_from_free(problem, banded_solution(com_system(problem, free))), free) >= best:
            continue
        x = com_step(free, com)
        if j1(x, free) < best:
            return x, free
    return stepped, alpha
