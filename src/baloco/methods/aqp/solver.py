"""Section 3 method: the bilinear objective J1 minimised by alternating convex QPs.

Problem (8) of the paper, on the samples t_i = i dt of a scenario:

    min_{x, alpha}  J1 = sum_{i=0}^{K-1} ||eps_i||^2,
    eps_i = M (g - a_i) - sum_j alpha_ij (c_ij - x_i),
    s.t.  x_0 = x0,  v_0 = v0,  x_K = xf,  |a_i|_inf <= a_max,  alpha_ij >= 0,
          v_K = vf and a_{K-1} = af when the scenario asks (they fix x_{K-1}, x_{K-2}),
          x_i - c_ij in the friction cone of point j whenever alpha_ij > 0,
          |alpha_ij| ||x_i - c_ij|| <= F_ij  (point force limit, from ``max_force``),
          A_i x_i <= b_i (optional linear limits, e.g. a robot's kinematic limits),

with v_i = (x_i - x_{i-1}) / dt and a_i = (v_{i+1} - v_i) / dt (eqs. 6-7).
With x fixed, J1 splits into one non-negative least-squares problem per
sample (the *alpha step*). With alpha fixed, eps_i = M g - M a_i - S_i + sigma_i x_i
where sigma_i = sum_j alpha_ij and S_i = sum_j alpha_ij c_ij, so J1 splits per
axis into a least-squares problem whose normal matrix is pentadiagonal and the
same for all three axes (the *CoM step*). The inequality constraints are
handled exactly: the banded solution is kept when it satisfies them, otherwise
the CoM step is solved as a sparse second-order cone program.

Force limits and grasps (``max_force``, ``grasp``; alpha_ij may be negative on
a grasp point, which has no friction cone) box the multipliers: with x fixed,
lo_ij <= alpha_ij <= hi_ij (:func:`~baloco.balance.multiplier_bounds`), so the
alpha step of such a row is a bounded least squares; with alpha fixed, the
force limit is the ball ||x_i - c_ij|| <= F_ij / |alpha_ij| in the CoM step.
Rows without either keep the exact batched NNLS.

The transcription is in :mod:`.problem`, the two steps in :mod:`.steps`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ...exceptions import OptionError
from ...trajectory import Discretization, Trajectory
from ..loop import Outcome, SubproblemLoop
from ..registry import Formulation, Method, WindowRequest
from ..warm import COLD, WarmStart, shift
from .fast import load_kernels
from .limited import extrapolated, limited_alpha_step, limited_contacts, released, settled
from .problem import NAME, AqpOptions, AqpProblem, build, usable
from .regions import RegionTerms, moved, region_terms
from .steps import (
    BACKTRACK,
    SOCP_BUFFER,
    alpha_step,
    banded_solution,
    com_from_free,
    com_system,
    conic_com_step,
    feasible,
    feasible_along,
)

__all__ = ["METHOD", "NAME", "AqpOptions", "AqpProblem", "AqpSolver", "alpha_step", "build", "run", "usable"]


@dataclass
class AqpSolver:
    """Alternates alpha steps and CoM steps on an :class:`AqpProblem`."""

    problem: AqpProblem
    options: AqpOptions = field(default_factory=AqpOptions)
    warm: WarmStart = COLD

    terms: RegionTerms | None = field(init=False, default=None)
    w: NDArray[np.float64] = field(init=False, default_factory=lambda: np.zeros((0, 2)))
    limited: tuple[NDArray[np.bool_], ...] = field(init=False, default=())  # the contacts a CoM step may release

    def __post_init__(self) -> None:
        self.limited = limited_contacts(self.problem)
        terms = region_terms(self.problem)
        if terms is not None:
            self.terms = terms.preferring(self.options.position_weight, self.warm.preferred_positions)
            self.w = self.terms.start()

    def initial_guess(self) -> NDArray[np.float64]:
        """The straight line from x0 to xf, or the warm start's guess with its ends pinned."""
        p = self.problem
        if self.warm.initial_guess is None:
            line = p.scenario.straight_line(p.scenario.times)
            assert line is not None  # build() requires a final position
            line[len(line) - len(p.tail) :] = p.tail
            return line
        guess = np.array(self.warm.initial_guess, dtype=float)
        if guess.shape != (p.num_rows + 1, 3):
            raise OptionError("initial_guess", f"expected an array of shape {(p.num_rows + 1, 3)}, got {guess.shape}")
        guess[0], guess[len(guess) - len(p.tail) :] = p.x0, p.tail
        return guess

    def com_step(self, alpha: NDArray[np.float64], com: NDArray[np.float64]) -> NDArray[np.float64]:
        """Optimal CoM positions for fixed multipliers (the contacts where they are).

        Raises:
            SolverError: when the normal matrix is singular or the SOCP is not solved.
        """
        p, margin = self.at(self.w), self.options.friction_margin
        system = com_system(p, alpha)
        candidate = com_from_free(p, banded_solution(system))
        used = alpha != 0
        if feasible(p, candidate, used, margin, alpha):
            return candidate
        free, _ = conic_com_step(p, system, used, margin + SOCP_BUFFER, com[1 : p.num_free + 1], alpha)
        stepped = com_from_free(p, free)
        here = feasible(p, com, used, margin, alpha)
        if here and not feasible(p, stepped, used, margin, alpha):
            stepped = feasible_along(p, com, stepped, used, margin, alpha)
        # Never worse than where we are (feasible by construction): J1 must not increase.
        j1 = [float(np.sum(p.residuals(x, alpha) ** 2)) for x in (stepped, com)]
        return stepped if j1[0] <= j1[1] or not here else com

    def joint_step(
        self, alpha: NDArray[np.float64], com: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Optimal CoM positions and region phase positions (plane coordinates) for fixed multipliers.

        The SOCP minimises J1 + the position cost (:meth:`RegionTerms.cost`). The step from the current
        (x, w) to its answer is kept when the answer is feasible, else its longest feasible tried fraction,
        else no step (J1 + cost never increases: every constraint is convex in (x, w), and so is J1 + cost
        for fixed alpha).

        Raises:
            SolverError: when the SOCP is not solved.
        """
        assert self.terms is not None
        p, margin, w = self.at(self.w), self.options.friction_margin, self.w
        system = com_system(p, alpha)
        used = alpha != 0
        free, dw = conic_com_step(
            p, system, used, margin + SOCP_BUFFER, com[1 : p.num_free + 1], alpha, (self.terms, w)
        )
        stepped = com_from_free(p, free)

        def valid(x: NDArray[np.float64], coordinates: NDArray[np.float64]) -> bool:
            inside = all(
                float(np.max(f.foothold.A @ c - f.foothold.b)) <= 0
                for f, c in zip(self.terms.phases, coordinates, strict=True)  # type: ignore[union-attr]
            )
            return inside and feasible(self.at(coordinates), x, used, margin, alpha)

        def j1(x: NDArray[np.float64], coordinates: NDArray[np.float64]) -> float:
            cost = self.terms.cost(coordinates)  # type: ignore[union-attr]
            return float(np.sum(self.at(coordinates).residuals(x, alpha) ** 2)) + cost

        here = valid(com, w)
        for theta in (1.0, *BACKTRACK):
            x, c = com + theta * (stepped - com), w + theta * dw
            if valid(x, c):
                break
        else:
            return com, w
        return (x, c) if j1(x, c) <= j1(com, w) or not here else (com, w)

    def at(self, w: NDArray[np.float64]) -> AqpProblem:
        """The problem with the region phases at plane coordinates ``w`` (the problem itself without regions)."""
        return self.problem if self.terms is None else moved(self.problem, self.terms, w)

    def run(self) -> Trajectory:
        """Solve: the planned trajectory, not judged."""
        p, options = self.problem, self.options
        load_kernels()  # before the loop starts its clock: compiling or loading is not solving
        loop = SubproblemLoop(NAME, options.subproblems, options.max_subproblems, options.progress)
        tolerance = options.tolerance
        if tolerance is None:
            tolerance = 1e-5 * p.mass * float(np.linalg.norm(p.gravity))
        weight = p.mass * float(np.linalg.norm(p.gravity))
        com = self.initial_guess()
        alpha = np.zeros(p.valid.shape)
        largest = [np.inf]  # the largest residual [N] after the last subproblem
        previous: NDArray[np.float64] | None = None  # the CoM before the last CoM step
        objectives: list[float] = []

        def step(k: int) -> Outcome:
            nonlocal com, alpha, previous
            eps: NDArray[np.float64] | None = None
            if k % 2 == 0:
                at = self.at(self.w)
                alpha, kind = alpha_step(at, com, options.friction_margin), "alpha"
                alpha = limited_alpha_step(at, com, options.friction_margin, alpha)
                if (at.torques is not None or options.extrapolate) and previous is not None:
                    com, alpha = extrapolated(at, com, previous, alpha, options.friction_margin)
            elif self.terms is None:
                previous, kind = com, "com"
                stepped = self.com_step(alpha, com)
                eps, peak = p.residual_norms(stepped, alpha)
                pair = (objectives[-1], float(eps @ eps))  # J1 before and after the step, alpha held
                com, alpha = released(p, self.limited, alpha, previous, stepped, pair, self.com_step)
                if com is not stepped:  # a contact released: other multipliers, other residuals
                    eps = None
            else:
                (com, self.w), kind = self.joint_step(alpha, com), "com"
            at = self.at(self.w)
            if eps is None:
                eps, peak = at.residual_norms(com, alpha)
            largest[0] = float(eps.max())
            # The first guess need not meet the CoM limits nor |a| <= a_max (a warm start from a pushed state):
            # only a CoM step puts the plan inside them.
            bounded = at.within_limits(com) and p.within_bound(peak)  # limits move with w
            cost = 0.0 if self.terms is None else self.terms.cost(self.w)  # the objective is J1 + position cost
            objective = float(eps @ eps) + cost
            objectives.append(objective)
            done = largest[0] <= tolerance or (p.torques is not None and settled(objectives, largest[0], weight))
            return Outcome(objective, largest[0] / weight, kind, done and bounded)

        loop.run(step)
        sizes = [s.size for s in p.scenario.contact_sets[: p.num_rows]]
        return loop.result(
            p.scenario,
            NAME,
            Discretization.FINITE_DIFFERENCE,
            com=com,
            com_velocity=np.vstack([p.v0, np.diff(com, axis=0) / p.dt]),
            com_acceleration=p.accelerations(com),
            alpha=[alpha[i, :m].copy() for i, m in enumerate(sizes)],
            contact_positions=None if self.terms is None else self.terms.positions(p, self.w),
            unmet=lambda: f"largest residual {largest[0]:.3g} N above the tolerance {tolerance:.3g} N",
        )


def run(problem: AqpProblem, options: AqpOptions, warm: WarmStart = COLD) -> Trajectory:
    """The aqp solver loop on a built problem."""
    return AqpSolver(problem, options, warm).run()


def warm_start(previous: Trajectory) -> WarmStart:
    """The start from ``previous`` (the last window's plan) shifted by one period: its CoM rows (the first is
    then pinned to the measured position, the last to the new window's end)."""
    return WarmStart(initial_guess=shift(previous.com))


def window_options(request: WindowRequest) -> dict[str, float]:
    """The window's stop test and budget, and the position cost towards the latest foothold choice in a window
    with region phases."""
    options: dict[str, float] = {}
    if request.tolerance > 0:
        options["tolerance"] = request.tolerance
    if request.budget > 0:
        options["max_subproblems"] = request.budget
    if request.foothold_weight > 0:
        options["position_weight"] = request.foothold_weight
    return options


METHOD: Method[AqpOptions, AqpProblem] = Method(
    NAME,
    AqpOptions,
    build,
    run,
    "Section 3: bilinear J1 by alternating convex QPs (finite differences)",
    formulation=Formulation.ACCELERATION,
    regions=True,
    force_limits=True,
    warm_start=warm_start,
    window_options=window_options,
    kernels=load_kernels,
)
