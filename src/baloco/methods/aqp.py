"""Section 3 method: the bilinear objective J1 minimised by alternating convex QPs.

Problem (8) of the paper, on the samples t_i = i dt of a scenario:

    min_{x, alpha}  J1 = sum_{i=0}^{K-1} ||eps_i||^2,
    eps_i = M (g - a_i) - sum_j alpha_ij (c_ij - x_i),
    s.t.  x_0 = x0,  v_0 = v0,  x_K = xf,  |a_i|_inf <= a_max,  alpha_ij >= 0,
          x_i - c_ij in the friction cone of point j whenever alpha_ij > 0,

with v_i = (x_i - x_{i-1}) / dt and a_i = (v_{i+1} - v_i) / dt (eqs. 6-7).
With x fixed, J1 splits into one non-negative least-squares problem per
sample (the *alpha step*). With alpha fixed, eps_i = M g - M a_i - S_i + sigma_i x_i
where sigma_i = sum_j alpha_ij and S_i = sum_j alpha_ij c_ij, so J1 splits per
axis into a least-squares problem whose normal matrix is pentadiagonal and the
same for all three axes (the *CoM step*). The inequality constraints are
handled exactly: the banded solution is kept when it satisfies them, otherwise
the CoM step is solved as a sparse second-order cone program.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache, cached_property

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg.lapack import dpbsv
from scipy.optimize import nnls

from ..balance import judge, usable_mask
from ..exceptions import OptionError, ScenarioError
from ..model import Scenario
from ..model.contacts import reach_limits
from ..model.geometry import tangent_bases
from ..trajectory import Discretization, Iteration, Termination, Trajectory

METHOD = "aqp"


@dataclass(frozen=True)
class AqpOptions:
    """Options of the AQP method.

    Attributes:
        subproblems: Solve exactly this many subproblems (alpha step first)
            and stop, as in the paper's figures; ``None`` stops on ``tolerance``.
        max_subproblems: Cap on subproblems when ``subproblems`` is ``None``.
        tolerance: Stop once the largest residual ||eps_i|| is at most this [N];
            default 1e-5 M |g|, a hundred times inside the contract's 1e-3 M |g|.
        cone_margin: Relative tightening of friction cones in the CoM step, so
            that the result lies strictly inside the cones the check uses.
        initial_guess: CoM positions ``(K+1, 3)`` to start from [m]; default
            the straight line from x0 to xf.
        progress: Called after every subproblem with its record.
    """

    subproblems: int | None = None
    max_subproblems: int = 200
    tolerance: float | None = None
    cone_margin: float = 1e-4
    initial_guess: NDArray[np.float64] | None = None
    progress: Callable[[Iteration], None] | None = None

    def __post_init__(self) -> None:
        if self.subproblems is not None and (not isinstance(self.subproblems, int) or self.subproblems < 1):
            raise OptionError("subproblems", f"expected a positive integer, got {self.subproblems!r}")
        if not isinstance(self.max_subproblems, int) or self.max_subproblems < 1:
            raise OptionError("max_subproblems", f"expected a positive integer, got {self.max_subproblems!r}")
        if self.tolerance is not None and not self.tolerance > 0:
            raise OptionError("tolerance", f"expected a positive number of newtons, got {self.tolerance!r}")
        if not 0 <= self.cone_margin < 1:
            raise OptionError("cone_margin", f"expected a number in [0, 1), got {self.cone_margin!r}")


@dataclass(frozen=True)
class AqpProblem:
    """Problem (8) transcribed into arrays: one row per acceleration sample i = 0..K-1.

    Contact points are padded to ``n`` per row; ``valid`` marks the real ones.

    Attributes:
        scenario: The scenario it was built from.
        points: Contact points ``(K, n, 3)`` [m].
        normals: Their unit normals ``(K, n, 3)``.
        friction: Their friction coefficients ``(K, n)``, ``inf`` for none.
        valid: Which padded entries are real points ``(K, n)``.
        x0: Initial CoM position [m].
        v0: Initial CoM velocity [m/s].
        xf: Final CoM position [m].
    """

    scenario: Scenario
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    valid: NDArray[np.bool_]
    x0: NDArray[np.float64]
    v0: NDArray[np.float64]
    xf: NDArray[np.float64]
    reach_rows: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    reach_centers: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    reach_radii: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))

    @cached_property
    def tangents(self) -> NDArray[np.float64]:
        """Two unit tangents of each point's surface ``(K, n, 2, 3)``; only the SOCP CoM step needs them."""
        return tangent_bases(self.normals)

    @property
    def num_rows(self) -> int:
        """Number K of acceleration rows."""
        return int(self.points.shape[0])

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
        ScenarioError: when the scenario has no final CoM position.
    """
    if scenario.final_position is None:
        raise ScenarioError(scenario.source, "com.final_position", "required by the aqp method (problem 8)")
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
        xf=scenario.final_position.copy(),
        reach_rows=reach_rows,
        reach_centers=reach_centers,
        reach_radii=reach_radii,
    )


def usable(problem: AqpProblem, com: NDArray[np.float64], cone_margin: float) -> NDArray[np.bool_]:
    """Which points of each row have x_i strictly inside their (tightened) friction cone, ``(K, n)``."""
    mask = usable_mask(problem.points, problem.normals, problem.friction * (1.0 - cone_margin), com[: problem.num_rows])
    return np.asarray(problem.valid & mask, dtype=bool)


def alpha_step(problem: AqpProblem, com: NDArray[np.float64], cone_margin: float) -> NDArray[np.float64]:
    """Optimal multipliers for fixed CoM positions: one NNLS problem per row, ``(K, n)``."""
    mask = usable(problem, com, cone_margin)
    demand = problem.mass * (problem.gravity[None, :] - problem.accelerations(com))
    generators = problem.points - com[: problem.num_rows, None, :]
    return batched_nnls(generators, demand, mask)


_SINGULAR = 1e-10  # relative size below which a support's columns count as linearly dependent
_MAX_ENUMERATED = 12  # points per row up to which batched_nnls enumerates supports (220 triples)


@dataclass(frozen=True)
class _Supports:
    """Every support of one, two or three of ``n`` columns, as index arrays.

    ``columns`` lists the candidates in the order empty, singles, pairs,
    triples, three columns each, padded with the dummy column ``n``; ``kind``
    (0 to 3) and ``local`` give each candidate's size and index among its size.
    ``triple_pairs[t]`` indexes into ``pairs`` the pairs (b, c), (a, c) and
    (a, b) of triple t = (a, b, c), for Cramer's rule from pair cross products.
    """

    pairs: NDArray[np.intp]
    triples: NDArray[np.intp]
    triple_pairs: NDArray[np.intp]
    columns: NDArray[np.intp]
    kind: NDArray[np.intp]
    local: NDArray[np.intp]


@cache
def _supports(n: int) -> _Supports:
    pairs = list(itertools.combinations(range(n), 2))
    triples = list(itertools.combinations(range(n), 3))
    index = {pair: p for p, pair in enumerate(pairs)}
    triple_pairs = [(index[(b, c)], index[(a, c)], index[(a, b)]) for a, b, c in triples]
    columns = [(n, n, n)] + [(a, n, n) for a in range(n)] + [(a, b, n) for a, b in pairs] + triples
    return _Supports(
        pairs=np.array(pairs, dtype=np.intp).reshape(-1, 2),
        triples=np.array(triples, dtype=np.intp).reshape(-1, 3),
        triple_pairs=np.array(triple_pairs, dtype=np.intp).reshape(-1, 3),
        columns=np.array(columns, dtype=np.intp).reshape(-1, 3),
        kind=np.repeat(np.arange(4), [1, n, len(pairs), len(triples)]).astype(np.intp),
        local=np.concatenate([np.arange(m, dtype=np.intp) for m in (1, n, len(pairs), len(triples))]),
    )


def batched_nnls(
    generators: NDArray[np.float64], demand: NDArray[np.float64], mask: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """Solve ``min ||G_k w - b_k||`` over ``w >= 0`` for many tiny problems in R^3 at once.

    Row k has the columns ``generators[k, j]`` (shape ``(K, n, 3)``) where
    ``mask[k, j]`` and the target ``demand[k]`` (``(K, 3)``); the result is
    ``(K, n)``, zero off the mask. Exact: some optimal ``w`` is supported on at
    most three linearly independent columns (Caratheodory), and on such a
    support the non-negative minimiser, when it exists, is the unconstrained
    least-squares one. So every support of size 0 to 3 is tried, those whose
    least-squares weights are non-negative are kept, and the one with the
    smallest residual wins.
    """
    rows, n, _ = generators.shape
    if n > _MAX_ENUMERATED:
        return _looped_nnls(generators, demand, mask)
    supports = _supports(n)
    # Candidates along the first axis, rows along the last, so that gathers copy contiguous rows.
    # Masked columns are zeroed, so any pair or triple holding one fails its determinant test.
    gx, gy, gz = (np.where(mask, generators[..., d], 0.0).T for d in range(3))  # (n, K) each
    bx, by, bz = demand.T  # (K,) each
    gg = gx * gx + gy * gy + gz * gz
    allowed = mask.T & (gg > 0)
    gb = gx * bx + gy * by + gz * bz

    with np.errstate(divide="ignore", invalid="ignore"):
        # One column: projection on a ray.
        w1 = np.where(allowed, gb / gg, -1.0)
        rx, ry, rz = bx - w1 * gx, by - w1 * gy, bz - w1 * gz
        residual1 = np.where(w1 >= 0, rx * rx + ry * ry + rz * rz, np.inf)

        # Two columns: projection on their plane, at squared distance (b . g_i x g_j)^2 / |g_i x g_j|^2,
        # when the 2x2 normal equations (determinant |g_i x g_j|^2) give non-negative weights.
        i, j = supports.pairs.T
        cx = gy[i] * gz[j] - gz[i] * gy[j]
        cy = gz[i] * gx[j] - gx[i] * gz[j]
        cz = gx[i] * gy[j] - gy[i] * gx[j]
        det2 = cx * cx + cy * cy + cz * cz
        gij = gx[i] * gx[j] + gy[i] * gy[j] + gz[i] * gz[j]
        ni = gg[j] * gb[i] - gij * gb[j]
        nj = gg[i] * gb[j] - gij * gb[i]
        b_cross = cx * bx + cy * by + cz * bz
        ok2 = (det2 > _SINGULAR**2 * gg[i] * gg[j]) & (ni >= 0) & (nj >= 0)
        residual2 = np.where(ok2, b_cross * b_cross / det2, np.inf)

        # Three independent columns reach b exactly; by Cramer's rule the weights are
        # (b . g_b x g_c, -b . g_a x g_c, b . g_a x g_b) / det, non-negative when their signs agree with det.
        a, b, c = supports.triples.T
        bc, ac, ab = supports.triple_pairs.T
        det3 = gx[a] * cx[bc] + gy[a] * cy[bc] + gz[a] * cz[bc]
        ok3 = det3 * det3 > _SINGULAR**2 * gg[a] * gg[b] * gg[c]
        ok3 &= (b_cross[bc] * det3 >= 0) & (b_cross[ac] * det3 <= 0) & (b_cross[ab] * det3 >= 0)
        residual3 = np.where(ok3, 0.0, np.inf)

        squared = np.concatenate([(bx * bx + by * by + bz * bz)[None, :], residual1, residual2, residual3])
        best = np.argmin(squared, axis=0)  # candidate of each row, in the order of supports.columns
        kind, local = supports.kind[best], supports.local[best]
        weights = np.zeros((rows, 3))
        k = np.flatnonzero(kind == 1)
        weights[k, 0] = w1[local[k], k]
        k = np.flatnonzero(kind == 2)
        weights[k, 0] = ni[local[k], k] / det2[local[k], k]
        weights[k, 1] = nj[local[k], k] / det2[local[k], k]
        k = np.flatnonzero(kind == 3)
        t, d = local[k], det3[local[k], k]
        weights[k, 0] = b_cross[bc[t], k] / d
        weights[k, 1] = -b_cross[ac[t], k] / d
        weights[k, 2] = b_cross[ab[t], k] / d
    alpha = np.zeros((rows, n + 1))  # the last column takes the padding of supports.columns
    columns, k = supports.columns[best], np.arange(rows)
    for m in (2, 1, 0):
        alpha[k, columns[:, m]] = weights[:, m]
    alpha = alpha[:, :n]
    return alpha


def _looped_nnls(
    generators: NDArray[np.float64], demand: NDArray[np.float64], mask: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """:func:`batched_nnls` one row at a time with scipy, for rows with many points."""
    alpha = np.zeros(mask.shape)
    for k in range(len(demand)):
        columns = np.flatnonzero(mask[k])
        if columns.size:
            alpha[k, columns] = nnls(generators[k, columns].T, demand[k])[0]
    return alpha


@dataclass(frozen=True)
class _CoMSystem:
    """The CoM step's least-squares system ||E u + f||^2 per axis, u = x_1..x_{K-1}."""

    diagonals: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    offset: NDArray[np.float64]


def _com_system(problem: AqpProblem, alpha: NDArray[np.float64]) -> _CoMSystem:
    """E as its three diagonals (E[j, j], E[j+1, j], E[j+2, j]) and f, for fixed ``alpha``.

    Row i of E u + f is eps_i = M g - M a_i - S_i + sigma_i x_i.
    """
    rows, dt, mass = problem.num_rows, problem.dt, problem.mass
    sigma = alpha.sum(axis=1)
    weighted = np.einsum("kn,knd->kd", alpha, problem.points)
    c = mass / dt**2
    on_diagonal = np.full(rows - 1, -c)
    below = 2 * c + sigma[1:]
    below2 = np.full(rows - 1, -c)
    below2[-1] = 0.0
    fixed = np.zeros((rows, 3))
    fixed[0] = -problem.x0 / dt**2 - problem.v0 / dt
    fixed[1] += problem.x0 / dt**2
    fixed[-1] += problem.xf / dt**2
    offset = mass * problem.gravity[None, :] - mass * fixed - weighted
    offset[0] += sigma[0] * problem.x0
    return _CoMSystem((on_diagonal, below, below2), offset)


def _banded_solution(system: _CoMSystem) -> NDArray[np.float64]:
    """Unconstrained minimiser of ||E u + f||^2, all three axes at once, ``(K-1, 3)``."""
    c0, c1, c2 = system.diagonals
    f = system.offset
    n = len(c0)
    ab = np.zeros((3, n))
    ab[2] = c0**2 + c1**2 + c2**2
    ab[1, 1:] = c1[:-1] * c0[1:] + c2[:-1] * c1[1:]
    ab[0, 2:] = c2[:-2] * c0[2:]
    rhs = -(c0[:, None] * f[:-1] + c1[:, None] * f[1:])
    rhs[:-1] -= c2[:-1, None] * f[2:]
    _, solution, info = dpbsv(ab, rhs, lower=0, overwrite_ab=1, overwrite_b=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"CoM step normal matrix not positive definite (LAPACK dpbsv info {info})")
    return np.asarray(solution)


def _com_from_free(problem: AqpProblem, free: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.vstack([problem.x0, free, problem.xf])


def _feasible(problem: AqpProblem, com: NDArray[np.float64], used: NDArray[np.bool_], cone_margin: float) -> bool:
    a_max = problem.scenario.max_acceleration
    if np.max(np.abs(problem.accelerations(com))) > a_max * (1 + 1e-9):
        return False
    distance = np.linalg.norm(com[problem.reach_rows] - problem.reach_centers, axis=1)
    if np.any(distance > problem.reach_radii * (1 - cone_margin)):
        return False
    return bool(np.all(usable(problem, com, cone_margin)[used]))


def _select_rows(coefficients: NDArray[np.float64], samples: NDArray[np.intp], n: int) -> sp.csc_matrix:
    """Rows ``coefficients[k] @ x_{samples[k]}`` on the axis-major free positions, stacked, ``(m r, 3 n)``."""
    m, r, _ = coefficients.shape
    rows = np.broadcast_to(np.arange(m * r).reshape(m, r, 1), (m, r, 3))
    cols = np.broadcast_to(np.arange(3)[None, None, :] * n + (samples[:, None, None] - 1), (m, r, 3))
    return sp.csc_matrix((coefficients.reshape(-1), (rows.reshape(-1), cols.reshape(-1))), shape=(m * r, 3 * n))


def _conic_com_step(
    problem: AqpProblem,
    system: _CoMSystem,
    used: NDArray[np.bool_],
    cone_margin: float,
    origin: NDArray[np.float64],
) -> NDArray[np.float64] | str:
    """CoM step with its inequality constraints, as a sparse SOCP; the reason on failure.

    The SOCP is written in the step d = u - ``origin`` from the current free
    positions, so that its objective ||E d + (E origin + f)||^2 is of the size
    of J1 rather than of ||f||^2 (about (M g)^2 K): the solver's relative
    tolerances then bound the error on J1 itself.
    """
    rows, dt = problem.num_rows, problem.dt
    n = rows - 1
    c0, c1, c2 = system.diagonals
    cols = np.arange(n)
    e = sp.csc_matrix(
        (
            np.concatenate([c0, c1, c2[:-1]]),
            (np.concatenate([cols, cols + 1, cols[:-1] + 2]), np.concatenate([cols, cols, cols[:-1]])),
        ),
        shape=(rows, n),
    )
    hessian = sp.kron(sp.identity(3), 2 * (e.T @ e), format="csc")
    start = origin.T.reshape(-1)
    current = e @ origin + system.offset
    linear = np.concatenate([2 * (e.T @ current[:, d]) for d in range(3)])
    # a = G u + h per axis
    g = sp.diags([np.ones(n), -2 * np.ones(n), np.ones(n - 1)], [0, -1, -2], shape=(rows, n)) / dt**2
    h = np.zeros((rows, 3))
    h[0] = -problem.x0 / dt**2 - problem.v0 / dt
    h[1] += problem.x0 / dt**2
    h[-1] += problem.xf / dt**2
    a_max = problem.scenario.max_acceleration
    g3 = sp.kron(sp.identity(3), g, format="csc")
    h3 = h.T.reshape(-1)
    blocks = [g3, -g3]
    rhs = [a_max - h3, a_max + h3]
    cones: list[object] = [clarabel.NonnegativeConeT(2 * 3 * rows)]
    rows_i, points_j = np.nonzero(used[1:])
    rows_i = rows_i + 1
    finite = np.isfinite(problem.friction[rows_i, points_j])
    # Friction cones of the used points: ||T (x_i - c)|| <= mu' n . (x_i - c), 3 rows each.
    i, j = rows_i[finite], points_j[finite]
    mu = problem.friction[i, j] * (1 - cone_margin)
    basis = np.concatenate([(mu[:, None] * problem.normals[i, j])[:, None, :], problem.tangents[i, j]], axis=1)
    blocks.append(-_select_rows(basis, i, n))
    rhs.append(-np.einsum("mrd,md->mr", basis, problem.points[i, j]).reshape(-1))
    cones += [clarabel.SecondOrderConeT(3)] * len(i)
    # Points with no friction limit: n . (x_i - c) > 0, one row each.
    i, j = rows_i[~finite], points_j[~finite]
    if len(i):
        normals = problem.normals[i, j]
        blocks.append(-_select_rows(normals[:, None, :], i, n))
        rhs.append(-np.einsum("md,md->m", normals, problem.points[i, j]) - 1e-9)
        cones.append(clarabel.NonnegativeConeT(len(i)))
    # Reach limits: ||x_i - p|| <= reach, 4 rows each (the first is the constant radius).
    m = len(problem.reach_rows)
    reach = np.zeros((m, 4, 3))
    reach[:, 1:, :] = np.eye(3)
    blocks.append(-_select_rows(reach, problem.reach_rows, n))
    rhs.append(
        np.concatenate([problem.reach_radii[:, None] * (1 - cone_margin), -problem.reach_centers], axis=1).reshape(-1)
    )
    cones += [clarabel.SecondOrderConeT(4)] * m
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    constraints = sp.vstack(blocks, format="csc")
    solver = clarabel.DefaultSolver(
        sp.triu(hessian, format="csc"), linear, constraints, np.concatenate(rhs) - constraints @ start, cones, settings
    )
    solution = solver.solve()
    status = str(solution.status)
    if "Solved" not in status:
        return f"CoM step SOCP: clarabel status {status}"
    return np.asarray(start + np.asarray(solution.x)).reshape(3, n).T


@dataclass
class AqpSolver:
    """Alternates alpha steps and CoM steps on an :class:`AqpProblem`."""

    problem: AqpProblem
    options: AqpOptions = field(default_factory=AqpOptions)

    def initial_guess(self) -> NDArray[np.float64]:
        """The straight line from x0 to xf, or the user's guess with its ends pinned."""
        p = self.problem
        if self.options.initial_guess is None:
            line = p.scenario.straight_line(p.scenario.times)
            assert line is not None  # build() requires a final position
            return line
        guess = np.array(self.options.initial_guess, dtype=float)
        if guess.shape != (p.num_rows + 1, 3):
            raise OptionError("initial_guess", f"expected an array of shape {(p.num_rows + 1, 3)}, got {guess.shape}")
        guess[0], guess[-1] = p.x0, p.xf
        return guess

    def com_step(self, alpha: NDArray[np.float64], com: NDArray[np.float64]) -> NDArray[np.float64] | str:
        """Optimal CoM positions for fixed multipliers, or the reason the step failed."""
        p, margin = self.problem, self.options.cone_margin
        system = _com_system(p, alpha)
        candidate = _com_from_free(p, _banded_solution(system))
        used = alpha > 0
        if _feasible(p, candidate, used, margin):
            return candidate
        free = _conic_com_step(p, system, used, margin, com[1:-1])
        if isinstance(free, str):
            return free
        stepped = _com_from_free(p, free)
        # Never worse than where we are (feasible by construction): J1 must not increase.
        j1 = [float(np.sum(p.residuals(x, alpha) ** 2)) for x in (stepped, com)]
        return stepped if j1[0] <= j1[1] or not _feasible(p, com, used, margin) else com

    def run(self) -> Trajectory:
        """Solve, then judge the result with the independent balance check."""
        p, options = self.problem, self.options
        start = time.perf_counter()
        tolerance = options.tolerance
        if tolerance is None:
            tolerance = 1e-5 * p.mass * float(np.linalg.norm(p.gravity))
        cap = options.subproblems if options.subproblems is not None else options.max_subproblems
        com = self.initial_guess()
        alpha = np.zeros(p.valid.shape)
        history: list[Iteration] = []
        termination = Termination.SUBPROBLEM_LIMIT
        message = ""
        for k in range(cap):
            tick = time.perf_counter()
            if k % 2 == 0:
                alpha, kind = alpha_step(p, com, options.cone_margin), "alpha"
            else:
                stepped = self.com_step(alpha, com)
                kind = "com"
                if isinstance(stepped, str):
                    termination, message = Termination.SOLVER_FAILED, stepped
                    break
                com = stepped
            eps = np.linalg.norm(p.residuals(com, alpha), axis=1)
            record = Iteration(float(eps @ eps), float(eps.max()), time.perf_counter() - tick, kind)
            history.append(record)
            if options.progress is not None:
                options.progress(record)
            if options.subproblems is None and record.max_violation <= tolerance:
                termination = Termination.CONVERGED
                break
        if termination is Termination.SUBPROBLEM_LIMIT and options.subproblems is not None:
            message = f"stopped after the requested {options.subproblems} subproblems"
        elif termination is Termination.SUBPROBLEM_LIMIT:
            message = f"largest residual {history[-1].max_violation:.3g} N above the tolerance {tolerance:.3g} N"
        return judge(
            p.scenario, self._trajectory(com, alpha, history, time.perf_counter() - start, termination, message)
        )

    def _trajectory(
        self,
        com: NDArray[np.float64],
        alpha: NDArray[np.float64],
        history: list[Iteration],
        seconds: float,
        termination: Termination,
        message: str,
    ) -> Trajectory:
        p = self.problem
        sizes = [s.size for s in p.scenario.contact_sets[: p.num_rows]]
        return Trajectory.planned(
            p.scenario,
            METHOD,
            Discretization.FINITE_DIFFERENCE,
            com=com,
            com_velocity=np.vstack([p.v0, np.diff(com, axis=0) / p.dt]),
            com_acceleration=p.accelerations(com),
            alpha=[alpha[i, :m].copy() for i, m in enumerate(sizes)],
            iterations=history,
            solve_seconds=seconds,
            termination=termination,
            message=message,
        )


def solve(scenario: Scenario, **options: object) -> Trajectory:
    """Plan ``scenario`` with alternating QPs; see :class:`AqpOptions` for ``options``."""
    try:
        parsed = AqpOptions(**options)  # type: ignore[arg-type]
    except TypeError as exc:
        raise OptionError(str(exc).split("'")[1] if "'" in str(exc) else "?", "unknown option of method aqp") from None
    return AqpSolver(build(scenario), parsed).run()
