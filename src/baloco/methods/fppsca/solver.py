"""The FPP-SCA loop: first guess, successive convex restrictions, and the jerk-plan result.

Each subproblem restricts the facet constraints about the previous iterate
(:mod:`.socp`), is solved by :mod:`baloco.conic` (:mod:`.subsolve`), and gives the next iterate from its
jerks by the exact integrator. The loop stops when the slacks have vanished,
J2 has settled and the facets' structure no longer changes (or after exactly
``subproblems``). See docs/fppsca.md.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from ...conic import SocpSettings, compile_kernels
from ...trajectory import Discretization, JerkPlanDetails, RowMultipliers, Trajectory
from ..loop import Outcome, SubproblemLoop
from ..registry import Formulation, Method, WindowRequest
from ..warm import COLD, WarmStart, shift
from . import rows, socp, subsolve
from .facet_cache import FacetCache
from .facets import Facets
from .forces import HeldForces
from .guess import Iterate, initial_guess
from .problem import NAME, FppscaOptions, FppscaProblem, PointConstraints, build
from .torques import facet_cache, held_forces, result_multipliers
from .usable import PointUsage, UsedPoints

SUPPORT_COS = math.cos(math.pi / 4)  # a contact normal within 45 degrees of -g is a support for min_height
SCREEN_MARGIN = 0.05  # [m/s^2, m] screen only while the first iterate keeps this margin to every screened row
INTERMEDIATE_TOLERANCE = 1e-6  # an SOCP whose solution only leads to the next subproblem is solved to this
About = tuple[list[Facets], NDArray[np.float64], NDArray[np.float64]]  # an iterate's facets, CoM and acceleration


@dataclass
class FppscaSolver:
    """Successive convex restrictions of an :class:`FppscaProblem`."""

    problem: FppscaProblem
    options: FppscaOptions = field(default_factory=FppscaOptions)
    warm: WarmStart = COLD
    builds: int = 0
    cache: FacetCache | None = None
    screening: bool = False  # whether subproblems leave the screened rows out (socp.assemble)
    held: HeldForces | None = None  # force limits and grasps (.forces)
    all_points: PointConstraints | None = None  # every point's rows; self.problem.points keeps the used ones
    used: UsedPoints | None = None  # the points used at the last iterate (.usable)
    gravity_rows: NDArray[np.float64] | None = None  # shifted gravity of the last facets
    usage: PointUsage | None = None  # the index used_points reads (.usable), built once
    solver_iterations: list[int] = field(default_factory=list)  # interior-point iterations of each SOCP solve
    known: RowMultipliers | None = None  # the warm start's multipliers, the first layout's start (.subsolve)
    solved: subsolve.Solved | None = None  # the last interior-point solution
    moved: bool = False  # whether the iterate comes from a subproblem's solution (a new layout starts near it)
    margins: tuple[PointConstraints, float | NDArray[np.float64]] | None = None  # distance_margins' last answer

    def __post_init__(self) -> None:
        self.held = held_forces(self.problem, self.options.friction_margin)
        if self.options.slack_weight is not None:
            self.problem = replace(self.problem, slack=float(self.options.slack_weight))
        previous = self.warm.previous_acceleration
        if self.problem.free_start and previous is not None:
            previous = np.asarray(previous, dtype=float)
            self.problem = replace(self.problem, previous_acceleration=previous).with_start_acceleration(previous)
        if self.cache is None:
            self.cache = facet_cache(self.problem, self.options.facets, self.options.friction_margin, self.held)
        self.known = self.warm.dual_start

    def facets(self, com: NDArray[np.float64], acc: NDArray[np.float64] | None = None) -> list[Facets]:
        """Facets of every sample at CoM positions ``com`` ``(K+1, 3)``; row 0 (fixed) gets none.
        With force limits, the held forces are taken at (``com``, ``acc``) (:mod:`.forces`); only the points
        used at ``com`` generate facets (:mod:`.usable`)."""
        assert self.cache is not None
        self.gravity_rows = None if self.held is None or acc is None else self.held.gravity(com, acc)
        used = self.use(com)
        return self.cache.facets(com, self.gravity_rows, used.per_sample, used.complete)

    def use(self, com: NDArray[np.float64]) -> UsedPoints:
        """Read which points are used at ``com`` and keep only their rows in the problem; the sets found."""
        if self.all_points is None:
            self.all_points = self.problem.points
        if self.usage is None:
            self.usage = PointUsage.shared(self.problem.scenario, self.all_points, self.options.friction_margin)
        used = self.usage.at(com)
        if not used.same(self.used):
            self.used = used
            self.problem = replace(self.problem, points=self.usage.kept(self.all_points, used))
        return used

    def distance_margins(self) -> float | NDArray[np.float64]:
        """d in each normal-distance row n . x >= offset + d: ``min_normal_distance``, or ``min_height`` on supports."""
        o, points = self.options, self.problem.points
        if o.min_height <= o.min_normal_distance:
            return o.min_normal_distance
        if self.margins is None or self.margins[0] is not points:
            up = -self.problem.gravity / float(np.linalg.norm(self.problem.gravity))
            support = points.distance_normals @ up > SUPPORT_COS
            self.margins = (points, np.where(support, o.min_height, o.min_normal_distance))
        return self.margins[1]

    def assemble(self, slots: NDArray[np.int64]) -> socp.Subproblem:
        """The subproblem's SOCP for ``slots`` facets per sample (counted in ``builds``)."""
        self.builds += 1
        p = self.problem
        assert self.cache is not None
        start = self.cache.at(0, p.initial_state[0]) if p.free_start else None
        o = self.options
        sub = socp.assemble(
            p, slots, o.friction_margin, self.distance_margins(), start, self.screening, p.limits, o.solver
        )
        sub.screen_cones = o.screen
        return sub

    def solve(
        self, sub: socp.Subproblem, about: About, tolerance: float = SocpSettings.tolerance
    ) -> tuple[socp.Subproblem, NDArray[np.float64]]:
        """Fill and solve ``sub`` about the iterate (its facets, CoM and acceleration) to the interior-point
        ``tolerance``; a screened row violated puts them all back and re-solves."""
        facets, com, acc = about
        socp.fill(self.problem, sub, facets, com, acc, self.options.scaling, self.gravity_rows)
        return self._screened(sub, about, self._solved(sub, com, acc, tolerance), tolerance)

    def polish(self, sub: socp.Subproblem, about: About) -> tuple[socp.Subproblem, NDArray[np.float64]]:
        """``sub``'s solution to :data:`INTERMEDIATE_TOLERANCE` continued to the default tolerance (its numbers,
        filled ``about`` the iterate, unchanged); its iterations counted with the subproblem's."""
        loose = sub.solution
        solution = subsolve.polish(sub)
        if sub.solution is not loose and sub.solution is not None:
            self.solver_iterations[-1] += sub.solution.iterations
            self.solved = subsolve.solved(sub) or self.solved
        return self._screened(sub, about, solution, SocpSettings.tolerance)

    def _screened(
        self, sub: socp.Subproblem, about: About, solution: NDArray[np.float64], tolerance: float
    ) -> tuple[socp.Subproblem, NDArray[np.float64]]:
        """``solution`` of ``sub``, or, when it violates a screened row, that of ``sub`` with them all put back."""
        p, (facets, com, acc) = self.problem, about
        if socp.screened_violation(p, sub, solution, self.distance_margins()) > socp.SCREEN_TOLERANCE:
            self.screening = False
            sub = self.assemble(sub.slots)
            socp.fill(p, sub, facets, com, acc, self.options.scaling, self.gravity_rows)
            solution = self._solved(sub, com, acc, tolerance)
        return sub, solution

    def _solved(
        self, sub: socp.Subproblem, com: NDArray[np.float64], acc: NDArray[np.float64], tol: float
    ) -> NDArray[np.float64]:
        """The solution of ``sub``'s filled numbers; a new layout starts from the iterate, with the warm start's
        multipliers at the first guess (a solved iterate is nearer its solution than another layout's multipliers
        are: at K = 1995 the second layout took 10 iterations from them, 5 from the iterate alone)."""
        known = None if subsolve.warm(sub) or self.moved else self.known
        solution = subsolve.solve(sub, subsolve.guess(sub, com, acc), known, tol, self.moved)
        assert sub.solution is not None
        self.solver_iterations.append(sub.solution.iterations)
        self.solved = subsolve.solved(sub) or self.solved
        return solution

    def initial_guess(self) -> Iterate:
        """First iterate: CoM positions and accelerations ``(K+1, 3)``, and a consistent jerk ``(K, 3)``."""
        return initial_guess(self.problem, self.options, self.warm)

    def run(self) -> Trajectory:
        """Solve by successive convex restrictions: the planned trajectory, not judged."""
        p, opt = self.problem, self.options
        loop = SubproblemLoop(NAME, opt.subproblems, opt.max_subproblems, opt.progress)
        com, acc, jerk = self.initial_guess()
        self.screening = opt.screen and socp.screening_margin(p, com, acc, self.distance_margins()) > SCREEN_MARGIN
        facets = self.facets(com, acc)
        sub = self.assemble(np.array([f.size for f in facets], dtype=np.int64))
        built_for = self.used
        slacks, largest, previous = np.zeros(sub.layout.num_facets), 0.0, math.inf
        start_slacks = np.zeros(0)
        unmet: list[str] = []
        planned: tuple[FppscaProblem, Iterate, NDArray[np.float64], float] | None = None  # the last step's motion

        def step(index: int) -> Outcome:
            nonlocal sub, built_for, facets, com, acc, previous
            base = self.problem  # its rows follow the points used at the iterate (.usable)
            sizes = np.array([f.size for f in facets], dtype=np.int64)
            if (sizes > sub.slots).any() or self.used is not built_for:
                self.solved = None  # its solver data goes before the new layout's is built (peak memory at large K)
                sub.release()
                sub = self.assemble(np.maximum(sizes, sub.slots))
                built_for = self.used
            about, last = (facets, com, acc), index == loop.count - 1
            sub, solution = self.solve(sub, about, SocpSettings.tolerance if last else INTERMEDIATE_TOLERANCE)
            saved = (self.used, self.gravity_rows, previous)
            outcome = measured(base, solution)
            if outcome.converged and not last:  # the plan comes from a subproblem solved to the default tolerance
                self.problem, (self.used, self.gravity_rows, previous) = base, saved
                facets, com, acc = about
                sub, solution = self.polish(sub, about)
                outcome = measured(base, solution)
            return outcome

        def measured(base: FppscaProblem, solution: NDArray[np.float64]) -> Outcome:
            """The next iterate from the subproblem's ``solution`` about the current one, and the stopping test."""
            nonlocal p, com, acc, jerk, facets, slacks, start_slacks, largest, previous, unmet, planned
            p = base
            if sub.layout.free_start:
                p = self.problem = p.with_start_acceleration(
                    sub.layout.start_acceleration(solution, p.initial_state[2])
                )
            jerk = sub.layout.jerk(solution, p.initial_state[2], p.scenario.dt)
            self.moved = True
            slacks = sub.layout.slacks(solution)
            start_slacks = sub.layout.start_slacks(solution)
            new_com, vel, new_acc = p.states(jerk)
            objective = p.objective(new_com, jerk)
            planned = (p, (new_com, new_acc, jerk), vel, objective)
            largest = max(float(slacks.max()) if len(slacks) else 0.0, float(start_slacks.max(initial=0.0)))
            ratio = largest  # with facet scaling the slacks are the ratios (both sets clipped at 0)
            if opt.scaling != "facet":
                ratios = np.concatenate([slacks * sub.facet_scale, start_slacks])
                ratio = float(ratios.max()) if len(ratios) else 0.0
            new_facets = self.facets(new_com, new_acc)
            settled = abs(previous - objective) <= opt.objective_tolerance * max(abs(objective), 1e-12)
            same = self.used is built_for and (
                all(map(operator.is_, facets, new_facets))  # the usual case, at C speed
                or all(a is b or a.structure == b.structure for a, b in zip(facets, new_facets, strict=True))
            )
            unmet = unmet_tests(opt, largest, settled, same)
            com, acc, facets, previous = new_com, new_acc, new_facets, objective
            return Outcome(objective, ratio, "qcqp", not unmet)

        loop.run(step)
        if not loop.history:  # the first subproblem failed: the first guess need not be a motion
            jerk = np.zeros((p.num_intervals, 3))
        if planned is not None and planned[0] is p and planned[1][2] is jerk:
            (com, acc, _), vel, objective = planned[1:]
        else:
            com, vel, acc = p.states(jerk)
            objective = p.objective(com, jerk)
        motion = (com, vel, acc, jerk, objective)
        return planned_trajectory(loop, p, opt, sub, motion, (slacks, start_slacks), unmet, self.warm, self.builds)


def unmet_tests(options: FppscaOptions, largest: float, settled: bool, same: bool) -> list[str]:
    """The stopping tests that fail after a subproblem with the ``largest`` slack, J2 ``settled`` or not and the
    facets' structure the ``same`` or not, in words (none: converged)."""
    unmet = []
    if largest > options.slack_tolerance:
        unmet.append(f"largest slack {largest:.3g} above the tolerance {options.slack_tolerance:g}")
    if not settled:
        unmet.append("J2 still changing")
    if not same:
        unmet.append("the facets' structure still changing")
    return unmet


def planned_trajectory(
    loop: SubproblemLoop,
    p: FppscaProblem,
    opt: FppscaOptions,
    sub: socp.Subproblem,
    motion: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float],
    slack_sets: tuple[NDArray[np.float64], NDArray[np.float64]],
    unmet: list[str],
    warm: WarmStart,
    builds: int,
) -> Trajectory:
    """The loop's planned trajectory: the ``motion`` (CoM, velocity, acceleration, jerk, J2) of the last
    subproblem ``sub`` with its facet and start slacks, from the start ``warm`` after ``builds`` layouts, not
    judged."""
    com, vel, acc, jerk, objective = motion
    slacks, start_slacks = slack_sets
    per_sample = np.zeros(p.num_intervals + 1)
    if len(slacks) and len(slacks) == len(sub.facet_sample):  # the slots are in sample order
        filled = sub.slots > 0
        per_sample[filled] = np.maximum(np.maximum.reduceat(slacks, (np.cumsum(sub.slots) - sub.slots)[filled]), 0.0)
    per_sample[0] = float(start_slacks.max(initial=0.0))
    details = JerkPlanDetails(
        com_jerk=jerk,
        reference=p.reference,
        slacks=per_sample,
        objective=objective,
        facets=opt.facets,
        facet_counts=sub.slots,
        initial_guess=opt.initial_guess if warm.initial_guess is None else "array",
        solver_builds=builds,
        multipliers=subsolve.last_multipliers(sub),
    )
    return loop.result(  # multipliers left at zero but within torque limits: the verdict fills in the check's
        p.scenario,
        NAME,
        Discretization.JERK,
        com=com,
        com_velocity=vel,
        com_acceleration=acc,
        alpha=result_multipliers(p, com, acc, opt.friction_margin),
        unmet=lambda: "; ".join(unmet),
        fallback="the zero-jerk motion",
        jerk_plan=details,
    )


def run(problem: FppscaProblem, options: FppscaOptions, warm: WarmStart = COLD) -> Trajectory:
    """The FPP-SCA loop on a built problem."""
    return FppscaSolver(problem, options, warm).run()


def warm_start(previous: Trajectory) -> WarmStart:
    """The start from ``previous`` (the last window's plan) shifted by one period: its jerks
    j_i = (a_{i+1} - a_i) / dt shifted, the acceleration it commanded at the period's end, and the multipliers
    of its last subproblem shifted (the interior-point method's start)."""
    jerk = np.diff(previous.com_acceleration, axis=0) / previous.dt
    plan = previous.details.jerk_plan
    return WarmStart(
        initial_guess=shift(jerk),
        previous_acceleration=previous.com_acceleration[1].copy(),
        dual_start=None if plan is None or plan.multipliers is None else plan.multipliers.shifted(1),
    )


def load_kernels() -> None:
    """Compile (or load from numba's disk cache) the kernels of an ordinary solve, by solving ``fpp-walk``:
    between them its subproblems call every kernel of a solve without grasps, force limits or regions, but the
    look-up of a new layout's multipliers (its one layout needs none), called here."""
    from ...model import load_scenario

    run(build(load_scenario("fpp-walk"), None), FppscaOptions())
    compile_kernels()
    rows.first_not_below(np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64))


def window_options(request: WindowRequest) -> dict[str, float]:
    """The least CoM height above the supports (``min_height``) and the window's J2 settle
    (``objective_tolerance``) the controller asks for."""
    options: dict[str, float] = {}
    if request.min_height > 0:
        options["min_height"] = request.min_height
    if request.objective_tolerance > 0:
        options["objective_tolerance"] = request.objective_tolerance
    return options


METHOD: Method[FppscaOptions, FppscaProblem] = Method(
    NAME,
    FppscaOptions,
    build,
    run,
    "Section 4: jerk MPC with non-convex balance constraints, by FPP-SCA",
    formulation=Formulation.JERK,
    regions=False,
    force_limits=True,
    warm_start=warm_start,
    window_options=window_options,
    kernels=load_kernels,
)
