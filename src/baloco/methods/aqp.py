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
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg.lapack import dpbsv

from ..balance import bounded_least_squares, multiplier_bounds, usable_mask
from ..exceptions import OptionError, ScenarioError, SolverError
from ..model import ComLimits, Scenario
from ..model.com_limits import check_com_limits
from ..model.contacts import reach_limits
from ..trajectory import Discretization, Iteration, Trajectory
from . import conic
from .loop import Outcome, SubproblemLoop
from .nnls import batched_nnls
from .registry import Method, check_count, check_margin

NAME = "aqp"
LIMIT_SLACK = 1e-9  # [m] round-off allowed on the linear CoM limits (the verdict's is 1e-6 m)
LIMIT_BUFFER = 1e-7  # [m] the SOCP keeps the CoM this far inside them, beyond the solver's tolerance


@dataclass(frozen=True)
class AqpOptions:
    """Options of the AQP method.

    Attributes:
        subproblems: Solve exactly this many subproblems (alpha step first)
            and stop, as in the paper's figures; ``None`` stops on ``tolerance``.
        max_subproblems: Cap on subproblems when stopping on ``tolerance``.
        tolerance: Stop once the largest residual ||eps_i|| is at most this [N];
            default 1e-5 M |g|, a hundred times inside the contract's 1e-3 M |g|.
        friction_margin: Relative tightening of the friction coefficients (and
            of the reach radii) in the CoM step, so that the result lies
            strictly inside the cones the check uses.
        initial_guess: CoM positions ``(K+1, 3)`` to start from [m]; default
            the straight line from x0 to xf.
        com_limits: Linear limits A_i x_i <= b_i on the CoM of every sample
            (one per sample t_0..t_K; those of the fixed x_0 and x_K are left
            to the verdict), e.g. a robot's kinematic limits.
        progress: Called after every subproblem with its record.
    """

    subproblems: int | None = None
    max_subproblems: int = 200
    tolerance: float | None = None
    friction_margin: float = 1e-4
    initial_guess: NDArray[np.float64] | None = None
    com_limits: ComLimits | None = None
    progress: Callable[[Iteration], None] | None = None

    def __post_init__(self) -> None:
        check_count("subproblems", self.subproblems, optional=True)
        check_count("max_subproblems", self.max_subproblems)
        check_com_limits(self.com_limits)
        if self.tolerance is not None and not self.tolerance > 0:
            raise OptionError("tolerance", f"expected a positive number of newtons, got {self.tolerance!r}")
        check_margin("friction_margin", self.friction_margin)


@dataclass(frozen=True)
class AqpProblem:
    """Problem (8) transcribed into arrays: one row per acceleration sample i = 0..K-1.

    Contact points are padded to ``n`` per row; ``valid`` marks the real ones.
    ``reach_*`` are the contacts' reach limits, ``limit_*`` the linear CoM
    limits a . x_i <= b of the free samples (the ``com_limits`` option).

    Attributes:
        scenario: The scenario it was built from.
        points: Contact points ``(K, n, 3)`` [m].
        normals: Their unit normals ``(K, n, 3)``.
        friction: Their friction coefficients ``(K, n)``, ``inf`` for none.
        valid: Which padded entries are real points ``(K, n)``.
        x0: Initial CoM position [m].
        v0: Initial CoM velocity [m/s].
        tail: The fixed last positions x_{K-m+1}..x_K [m], ``(m, 3)``: x_K = xf,
            and x_{K-1}, x_{K-2} when the final velocity and acceleration are required.
    """

    scenario: Scenario
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    valid: NDArray[np.bool_]
    x0: NDArray[np.float64]
    v0: NDArray[np.float64]
    tail: NDArray[np.float64]
    reach_rows: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    reach_centers: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    reach_radii: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    force_limits: NDArray[np.float64] | None = None
    grasp: NDArray[np.bool_] | None = None

    @property
    def bounded_rows(self) -> NDArray[np.bool_]:
        """Rows with a force limit or a grasp point, ``(K,)``: their alpha step is a bounded least squares."""
        if self.force_limits is None or self.grasp is None:
            return np.zeros(self.num_rows, dtype=bool)
        return np.asarray(np.any(self.valid & (np.isfinite(self.force_limits) | self.grasp), axis=1), dtype=bool)

    limit_samples: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    limit_normals: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    limit_bounds: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))

    def with_limits(self, limits: ComLimits) -> AqpProblem:
        """This problem with ``limits`` on the free samples x_1..x_{K-m}.

        Raises:
            OptionError: when ``limits`` has not one constraint per sample.
        """
        limits.check_samples(self.num_rows + 1)
        samples, normals, bounds = limits.stacked(first=1, last=self.num_free)
        return replace(self, limit_samples=samples, limit_normals=normals, limit_bounds=bounds)

    def within_limits(self, com: NDArray[np.float64]) -> bool:
        """Whether CoM positions ``com`` ``(K+1, 3)`` meet the linear CoM limits of the free samples."""
        rows = np.einsum("md,md->m", self.limit_normals, com[self.limit_samples])
        return bool(np.all(rows <= self.limit_bounds + LIMIT_SLACK))

    @property
    def num_rows(self) -> int:
        """Number K of acceleration rows."""
        return int(self.points.shape[0])

    @property
    def xf(self) -> NDArray[np.float64]:
        """Final CoM position [m]."""
        return np.asarray(self.tail[-1])

    @property
    def num_free(self) -> int:
        """Number of free positions x_1..x_{K-m}."""
        return self.num_rows - len(self.tail)

    @property
    def dt(self) -> float:
        """Sampling period [s]."""
        return self.scenario.dt

    @property
    def mass(self) -> float:
        """Robot mass [kg]."""
        return self.scenario.mass

    @property
    def gravity(self) -> NDArray[np.float64]:
        """Gravity vector [m/s^2]."""
        return self.scenario.gravity

    def accelerations(self, com: NDArray[np.float64]) -> NDArray[np.float64]:
        """Accelerations a_0..a_{K-1} of CoM positions ``com`` (eqs. 6-7)."""
        velocity = np.vstack([self.v0, np.diff(com, axis=0) / self.dt])
        return np.asarray(np.diff(velocity, axis=0) / self.dt)

    def residuals(self, com: NDArray[np.float64], alpha: NDArray[np.float64]) -> NDArray[np.float64]:
        """eps_i of every row, ``(K, 3)`` [N]."""
        demand = self.mass * (self.gravity[None, :] - self.accelerations(com))
        generators = self.points - com[: self.num_rows, None, :]
        return np.asarray(demand - np.einsum("kn,knd->kd", alpha, generators))


def build(scenario: Scenario) -> AqpProblem:
    """Transcribe ``scenario`` into an :class:`AqpProblem`.

    Raises:
        ScenarioError: when the scenario has no final CoM position, or a final
            acceleration without a final velocity.
    """
    if scenario.final_position is None:
        raise ScenarioError(scenario.source, "com.final_position", "required by the aqp method (problem 8)")
    tail = [scenario.final_position.copy()]
    dt = scenario.dt
    if scenario.final_velocity is not None:
        tail.insert(0, tail[0] - scenario.final_velocity * dt)
        if scenario.final_acceleration is not None:
            before = scenario.final_velocity - scenario.final_acceleration * dt  # v_{K-1}
            tail.insert(0, tail[0] - before * dt)
    elif scenario.final_acceleration is not None:
        raise ScenarioError(
            scenario.source, "com.final_acceleration", "with the aqp method, also give com.final_velocity"
        )
    if len(tail) > scenario.num_intervals:
        raise ScenarioError(
            scenario.source, "timing.duration", f"expected more than {len(tail)} intervals for the final conditions"
        )
    stacked = scenario.stacked_contacts.head(scenario.num_intervals)
    reach_rows, reach_centers, reach_radii = reach_limits(scenario.contact_sets[: scenario.num_intervals], first=1)
    return AqpProblem(
        scenario=scenario,
        points=stacked.points,
        normals=stacked.normals,
        friction=stacked.friction,
        valid=stacked.valid,
        x0=scenario.initial_position.copy(),
        v0=scenario.initial_velocity.copy(),
        tail=np.array(tail),
        reach_rows=reach_rows,
        reach_centers=reach_centers,
        reach_radii=reach_radii,
        force_limits=stacked.force_limits if stacked.has_force_bounds else None,
        grasp=stacked.grasp if stacked.has_force_bounds else None,
    )


def usable(problem: AqpProblem, com: NDArray[np.float64], friction_margin: float) -> NDArray[np.bool_]:
    """Which points of each row have x_i strictly inside their (tightened) friction cone, ``(K, n)``."""
    mask = usable_mask(
        problem.points,
        problem.normals,
        problem.friction * (1.0 - friction_margin),
        com[: problem.num_rows],
        problem.grasp,
    )
    return np.asarray(problem.valid & mask, dtype=bool)


def alpha_step(problem: AqpProblem, com: NDArray[np.float64], friction_margin: float) -> NDArray[np.float64]:
    """Optimal multipliers for fixed CoM positions, ``(K, n)``: one NNLS problem per row, a bounded
    least squares on the rows with force limits or grasps (tightened by ``friction_margin``)."""
    mask = usable(problem, com, friction_margin)
    demand = problem.mass * (problem.gravity[None, :] - problem.accelerations(com))
    generators = problem.points - com[: problem.num_rows, None, :]
    alpha = batched_nnls(generators, demand, mask)
    if problem.force_limits is None or problem.grasp is None:
        return alpha
    low, high = multiplier_bounds(
        problem.points, com[: problem.num_rows], problem.force_limits * (1.0 - friction_margin), problem.grasp
    )
    for i in np.flatnonzero(problem.bounded_rows):
        columns = np.flatnonzero(mask[i])
        alpha[i] = 0.0
        alpha[i, columns] = bounded_least_squares(
            generators[i, columns].T, demand[i], low[i, columns], high[i, columns]
        )
    return alpha


def _force_balls(
    problem: AqpProblem, alpha: NDArray[np.float64], first: int = 1
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """The force limits with ``alpha`` fixed, ||x_i - c_ij|| <= F_ij / |alpha_ij|: rows, centres [m], radii [m]."""
    if problem.force_limits is None:
        return np.zeros(0, dtype=np.intp), np.zeros((0, 3)), np.zeros(0)
    limited = (alpha != 0) & np.isfinite(problem.force_limits)
    limited[:first] = False
    limited[problem.num_free + 1 :] = False  # the fixed tail cannot move
    rows, points = np.nonzero(limited)
    radii = problem.force_limits[rows, points] / np.abs(alpha[rows, points])
    return rows.astype(np.intp), problem.points[rows, points], radii


@dataclass(frozen=True)
class _CoMSystem:
    """The CoM step's least-squares system ||E u + f||^2 per axis, u = x_1..x_{K-1}."""

    diagonals: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    offset: NDArray[np.float64]


def _com_system(problem: AqpProblem, alpha: NDArray[np.float64]) -> _CoMSystem:
    """E as its three diagonals (E[j, j], E[j+1, j], E[j+2, j]) and f, for fixed ``alpha``.

    Row i of E u + f is eps_i = M g - M a_i - S_i + sigma_i x_i.
    """
    rows, dt, mass, n = problem.num_rows, problem.dt, problem.mass, problem.num_free
    sigma = alpha.sum(axis=1)
    weighted = np.einsum("kn,knd->kd", alpha, problem.points)
    c = mass / dt**2
    on_diagonal = np.full(n, -c)
    below = 2 * c + sigma[1 : n + 1]
    below2 = np.full(n, -c)
    if n + 1 >= rows:
        below2[-1] = 0.0
    fixed = _fixed_accelerations(problem)
    offset = mass * problem.gravity[None, :] - mass * fixed - weighted
    offset[0] += sigma[0] * problem.x0
    for sample, position in _fixed_tail(problem):
        offset[sample] += sigma[sample] * position
    return _CoMSystem((on_diagonal, below, below2), offset)


def _fixed_tail(problem: AqpProblem) -> list[tuple[int, NDArray[np.float64]]]:
    """The fixed last samples that are also acceleration rows (all but x_K), with their positions."""
    first = problem.num_free + 1
    return [(first + q, p) for q, p in enumerate(problem.tail) if first + q < problem.num_rows]


def _fixed_accelerations(problem: AqpProblem) -> NDArray[np.float64]:
    """The part of a_0..a_{K-1} due to the fixed x_0, v_0 and tail, ``(K, 3)`` [m/s^2]."""
    rows, dt = problem.num_rows, problem.dt
    fixed = np.zeros((rows, 3))
    fixed[0] = -problem.x0 / dt**2 - problem.v0 / dt
    fixed[1] += problem.x0 / dt**2
    first = problem.num_free + 1
    for q, position in enumerate(problem.tail):
        sample = first + q
        fixed[sample - 1] += position / dt**2
        if sample < rows:
            fixed[sample] -= 2 * position / dt**2
        if sample + 1 < rows:
            fixed[sample + 1] += position / dt**2
    return fixed


def _banded_solution(system: _CoMSystem) -> NDArray[np.float64]:
    """Unconstrained minimiser of ||E u + f||^2, all three axes at once, ``(K-1, 3)``."""
    c0, c1, c2 = system.diagonals
    f = system.offset
    n = len(c0)
    ab = np.zeros((3, n))
    ab[2] = c0**2 + c1**2 + c2**2
    ab[1, 1:] = c1[:-1] * c0[1:] + c2[:-1] * c1[1:]
    ab[0, 2:] = c2[:-2] * c0[2:]
    reach2 = min(n, len(f) - 2)  # columns whose third entry is inside E
    rhs = -(c0[:, None] * f[:n] + c1[:, None] * f[1 : n + 1])
    rhs[:reach2] -= c2[:reach2, None] * f[2 : 2 + reach2]
    _, solution, info = dpbsv(ab, rhs, lower=0, overwrite_ab=1, overwrite_b=1)
    if info != 0:
        raise SolverError(NAME, f"CoM step normal matrix not positive definite (LAPACK dpbsv info {info})")
    return np.asarray(solution)


def _com_from_free(problem: AqpProblem, free: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.vstack([problem.x0, free, problem.tail])


def _feasible(
    problem: AqpProblem,
    com: NDArray[np.float64],
    used: NDArray[np.bool_],
    friction_margin: float,
    alpha: NDArray[np.float64] | None = None,
) -> bool:
    a_max = problem.scenario.max_acceleration
    if np.max(np.abs(problem.accelerations(com))) > a_max * (1 + 1e-9):
        return False
    distance = np.linalg.norm(com[problem.reach_rows] - problem.reach_centers, axis=1)
    if np.any(distance > problem.reach_radii * (1 - friction_margin)):
        return False
    if alpha is not None:
        rows, centers, radii = _force_balls(problem, alpha)
        if np.any(np.linalg.norm(com[rows] - centers, axis=1) > radii * (1 - friction_margin)):
            return False
    if not problem.within_limits(com):
        return False
    return bool(np.all(usable(problem, com, friction_margin)[used]))


SOCP_BUFFER = 1e-7  # extra relative tightening of the SOCP's cones and radii, beyond the solver's tolerance
BACKTRACK = (0.99, 0.9, 0.5, 0.25, 0.1)  # fractions of an SOCP step tried when the solver's answer is still infeasible


def _feasible_along(
    problem: AqpProblem,
    com: NDArray[np.float64],
    stepped: NDArray[np.float64],
    used: NDArray[np.bool_],
    friction_margin: float,
    alpha: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The longest tried fraction of the step from feasible ``com`` to ``stepped`` that is feasible, else ``com``.

    The SOCP's answer may break a cone of a used point by the solver's
    tolerance; that point would then drop out of the next alpha step and J1
    could grow. The constraints are convex and J1 is convex in x for fixed
    alpha, so every point of the segment is at most J1(com) when J1(stepped)
    is: a feasible fraction keeps the descent.
    """
    for theta in BACKTRACK:
        candidate = com + theta * (stepped - com)
        if _feasible(problem, candidate, used, friction_margin, alpha):
            return np.asarray(candidate)
    return com


def _conic_com_step(
    problem: AqpProblem,
    system: _CoMSystem,
    used: NDArray[np.bool_],
    friction_margin: float,
    origin: NDArray[np.float64],
    alpha: NDArray[np.float64],
) -> NDArray[np.float64]:
    """CoM step with its inequality constraints, as a sparse SOCP.

    The SOCP is written in the step d = u - ``origin`` from the current free
    positions, so that its objective ||E d + (E origin + f)||^2 is of the size
    of J1 rather than of ||f||^2 (about (M g)^2 K): the solver's relative
    tolerances then bound the error on J1 itself.

    Raises:
        SolverError: when Clarabel does not solve the SOCP.
    """
    rows, dt = problem.num_rows, problem.dt
    n = problem.num_free
    r2 = min(n, rows - 2)
    c0, c1, c2 = system.diagonals
    cols = np.arange(n)
    e = sp.csc_matrix(
        (
            np.concatenate([c0, c1, c2[:r2]]),
            (np.concatenate([cols, cols + 1, cols[:r2] + 2]), np.concatenate([cols, cols, cols[:r2]])),
        ),
        shape=(rows, n),
    )
    hessian = sp.kron(sp.identity(3), 2 * (e.T @ e), format="csc")
    start = origin.T.reshape(-1)
    current = e @ origin + system.offset
    linear = np.concatenate([2 * (e.T @ current[:, d]) for d in range(3)])
    # a = G u + h per axis
    g = sp.diags([np.ones(n), -2 * np.ones(n), np.ones(r2)], [0, -1, -2], shape=(rows, n)) / dt**2
    h = _fixed_accelerations(problem)
    a_max = problem.scenario.max_acceleration
    g3 = sp.kron(sp.identity(3), g, format="csc")
    h3 = h.T.reshape(-1)
    gripped = np.zeros_like(used) if problem.grasp is None else problem.grasp
    rows_i, points_j = np.nonzero(used[1 : n + 1] & ~gripped[1 : n + 1])  # a grasp point has no cone
    rows_i = rows_i + 1
    finite = np.isfinite(problem.friction[rows_i, points_j])
    i, j = rows_i[finite], points_j[finite]
    friction = conic.friction_cones(
        i, problem.points[i, j], problem.normals[i, j], problem.friction[i, j], friction_margin
    )
    i, j = rows_i[~finite], points_j[~finite]
    normals = problem.normals[i, j]
    # Points with no friction limit: n . (x_i - c) > 0.
    unlimited = conic.normal_rows(i, normals, np.einsum("md,md->m", normals, problem.points[i, j]) + 1e-9)
    free = problem.reach_rows <= n
    reach = conic.reach_rows(
        problem.reach_rows[free], problem.reach_centers[free], problem.reach_radii[free], friction_margin, dense=True
    )
    families = [friction, unlimited, reach]
    if problem.force_limits is not None:
        families.append(conic.reach_rows(*_force_balls(problem, alpha), friction_margin, dense=True))
    if len(problem.limit_samples):
        bounds = problem.limit_bounds - LIMIT_BUFFER
        families.append(conic.linear_rows(problem.limit_samples, problem.limit_normals, bounds))
    # x_i's columns on the axis-major free positions u = x_1..x_{K-1}
    blocks = [g3, -g3] + [f.matrix(np.arange(3)[None, :] * n + (f.samples[:, None] - 1), 3 * n) for f in families]
    rhs = [a_max - h3, a_max + h3] + [f.offsets.reshape(-1) for f in families]
    cones = conic.nonnegative(2 * 3 * rows)
    for family in families:
        cones += family.cones()
    constraints = sp.vstack(blocks, format="csc")
    step = conic.solve(
        sp.triu(hessian, format="csc"),
        linear,
        constraints,
        np.concatenate(rhs) - constraints @ start,
        cones,
        NAME,
        "CoM step SOCP",
    )
    return np.asarray(start + step).reshape(3, n).T


@dataclass
class AqpSolver:
    """Alternates alpha steps and CoM steps on an :class:`AqpProblem`."""

    problem: AqpProblem
    options: AqpOptions = field(default_factory=AqpOptions)

    def __post_init__(self) -> None:
        if self.options.com_limits is not None:
            self.problem = self.problem.with_limits(self.options.com_limits)

    def initial_guess(self) -> NDArray[np.float64]:
        """The straight line from x0 to xf, or the user's guess with its ends pinned."""
        p = self.problem
        if self.options.initial_guess is None:
            line = p.scenario.straight_line(p.scenario.times)
            assert line is not None  # build() requires a final position
            line[len(line) - len(p.tail) :] = p.tail
            return line
        guess = np.array(self.options.initial_guess, dtype=float)
        if guess.shape != (p.num_rows + 1, 3):
            raise OptionError("initial_guess", f"expected an array of shape {(p.num_rows + 1, 3)}, got {guess.shape}")
        guess[0], guess[len(guess) - len(p.tail) :] = p.x0, p.tail
        return guess

    def com_step(self, alpha: NDArray[np.float64], com: NDArray[np.float64]) -> NDArray[np.float64]:
        """Optimal CoM positions for fixed multipliers.

        Raises:
            SolverError: when the normal matrix is singular or the SOCP is not solved.
        """
        p, margin = self.problem, self.options.friction_margin
        system = _com_system(p, alpha)
        candidate = _com_from_free(p, _banded_solution(system))
        used = alpha != 0
        if _feasible(p, candidate, used, margin, alpha):
            return candidate
        stepped = _com_from_free(
            p, _conic_com_step(p, system, used, margin + SOCP_BUFFER, com[1 : p.num_free + 1], alpha)
        )
        here = _feasible(p, com, used, margin, alpha)
        if here and not _feasible(p, stepped, used, margin, alpha):
            stepped = _feasible_along(p, com, stepped, used, margin, alpha)
        # Never worse than where we are (feasible by construction): J1 must not increase.
        j1 = [float(np.sum(p.residuals(x, alpha) ** 2)) for x in (stepped, com)]
        return stepped if j1[0] <= j1[1] or not here else com

    def run(self) -> Trajectory:
        """Solve, then judge the result with the independent balance check."""
        p, options = self.problem, self.options
        loop = SubproblemLoop(NAME, options.subproblems, options.max_subproblems, options.progress)
        tolerance = options.tolerance
        if tolerance is None:
            tolerance = 1e-5 * p.mass * float(np.linalg.norm(p.gravity))
        weight = p.mass * float(np.linalg.norm(p.gravity))
        com = self.initial_guess()
        alpha = np.zeros(p.valid.shape)
        largest = [np.inf]  # the largest residual [N] after the last subproblem

        def step(k: int) -> Outcome:
            nonlocal com, alpha
            if k % 2 == 0:
                alpha, kind = alpha_step(p, com, options.friction_margin), "alpha"
            else:
                com, kind = self.com_step(alpha, com), "com"
            eps = np.linalg.norm(p.residuals(com, alpha), axis=1)
            largest[0] = float(eps.max())
            # The first guess need not meet the CoM limits: only a CoM step puts the plan inside them.
            return Outcome(
                float(eps @ eps), largest[0] / weight, kind, largest[0] <= tolerance and p.within_limits(com)
            )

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
            unmet=lambda: f"largest residual {largest[0]:.3g} N above the tolerance {tolerance:.3g} N",
        )


def run(problem: AqpProblem, options: AqpOptions) -> Trajectory:
    """The aqp solver loop on a built problem."""
    return AqpSolver(problem, options).run()


METHOD: Method[AqpOptions, AqpProblem] = Method(
    NAME, AqpOptions, build, run, "Section 3: bilinear J1 by alternating convex QPs (finite differences)"
)


def solve(scenario: Scenario, **options: object) -> Trajectory:
    """Plan ``scenario`` with alternating QPs; see :class:`AqpOptions` for ``options``."""
    return METHOD.solve(scenario, **options)
