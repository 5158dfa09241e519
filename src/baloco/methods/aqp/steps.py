"""The two convex steps of aqp: the alpha step (a least-squares problem per sample) and the CoM step
(one banded least-squares solve, or a sparse SOCP when a constraint binds)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg.lapack import dpbsv

from ... import conic
from ...balance import bounded_least_squares, multiplier_bounds
from ...exceptions import SolverError
from .. import rows as cone_rows
from ..nnls import MAX_ENUMERATED, batched_nnls
from . import fast
from .problem import NAME, AqpProblem, usable
from .regions import RegionTerms, polygon_rows, position_columns

LIMIT_BUFFER = 1e-7  # [m] the SOCP keeps the CoM this far inside them, beyond the solver's tolerance


def alpha_step(problem: AqpProblem, com: NDArray[np.float64], friction_margin: float) -> NDArray[np.float64]:
    """Optimal multipliers for fixed CoM positions, ``(K, n)``: one NNLS problem per row, a bounded
    least squares on the rows with force limits or grasps (tightened by ``friction_margin``)."""
    if problem.force_limits is None and problem.points.shape[1] <= MAX_ENUMERATED:
        alpha = np.zeros(problem.valid.shape)
        fast.alpha_rows(
            problem.points,
            problem.normals,
            problem.friction,
            problem.valid,
            1.0 - friction_margin,
            np.ascontiguousarray(com),  # one compiled signature: a warm start's rows may come in Fortran order
            problem.v0,
            problem.dt,
            problem.mass,
            problem.gravity,
            alpha,
        )
        return alpha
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


def limited_points(
    problem: AqpProblem, alpha: NDArray[np.float64], first: int = 1
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The (row, point) pairs of the force limits the CoM step enforces: used, limited, on a free sample."""
    if problem.force_limits is None:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    limited = (alpha != 0) & np.isfinite(problem.force_limits)
    limited[:first] = False
    limited[problem.num_free + 1 :] = False  # the fixed tail cannot move
    rows, points = np.nonzero(limited)
    return rows.astype(np.intp), points.astype(np.intp)


def force_balls(
    problem: AqpProblem, alpha: NDArray[np.float64], first: int = 1
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """The force limits with ``alpha`` fixed, ||x_i - c_ij|| <= F_ij / |alpha_ij|: rows, centres [m], radii [m]."""
    rows, points = limited_points(problem, alpha, first)
    if problem.force_limits is None:
        return rows, np.zeros((0, 3)), np.zeros(0)
    radii = problem.force_limits[rows, points] / np.abs(alpha[rows, points])
    return rows, problem.points[rows, points], radii


@dataclass(frozen=True)
class CoMSystem:
    """The CoM step's least-squares system ||E u + f||^2 per axis, u = x_1..x_{K-1}."""

    diagonals: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    offset: NDArray[np.float64]


def com_system(problem: AqpProblem, alpha: NDArray[np.float64]) -> CoMSystem:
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
    fixed = fixed_accelerations(problem)
    offset = mass * problem.gravity[None, :] - mass * fixed - weighted
    offset[0] += sigma[0] * problem.x0
    for sample, position in fixed_tail(problem):
        offset[sample] += sigma[sample] * position
    return CoMSystem((on_diagonal, below, below2), offset)


def fixed_tail(problem: AqpProblem) -> list[tuple[int, NDArray[np.float64]]]:
    """The fixed last samples that are also acceleration rows (all but x_K), with their positions."""
    first = problem.num_free + 1
    return [(first + q, p) for q, p in enumerate(problem.tail) if first + q < problem.num_rows]


def fixed_accelerations(problem: AqpProblem) -> NDArray[np.float64]:
    """The part of a_0..a_{K-1} due to the fixed x_0, v_0 and tail, ``(K, 3)`` [m/s^2] (read-only)."""
    return problem.fixed_accelerations


def banded_solution(system: CoMSystem) -> NDArray[np.float64]:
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


def com_from_free(problem: AqpProblem, free: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.vstack([problem.x0, free, problem.tail])


def feasible(
    problem: AqpProblem,
    com: NDArray[np.float64],
    used: NDArray[np.bool_],
    friction_margin: float,
    alpha: NDArray[np.float64] | None = None,
) -> bool:
    if not problem.within_acceleration(com):
        return False
    if len(problem.reach_rows):
        distance = np.linalg.norm(com[problem.reach_rows] - problem.reach_centers, axis=1)
        if np.any(distance > problem.reach_radii * (1 - friction_margin)):
            return False
    if alpha is not None and problem.force_limits is not None:
        rows, centers, radii = force_balls(problem, alpha)
        if np.any(np.linalg.norm(com[rows] - centers, axis=1) > radii * (1 - friction_margin)):
            return False
    if not problem.within_limits(com):
        return False
    torques = problem.torques
    if alpha is not None and torques is not None and not torques.within(problem.points, com, alpha, friction_margin):
        return False
    if problem.grasp is None:
        scale = 1.0 - friction_margin
        at = np.ascontiguousarray(com)
        return bool(fast.used_usable(problem.points, problem.normals, problem.friction, scale, at, used))
    return bool(np.all(usable(problem, com, friction_margin)[used]))


SOCP_BUFFER = 1e-7  # extra relative tightening of the SOCP's cones and radii, beyond the solver's tolerance


BACKTRACK = (0.99, 0.9, 0.5, 0.25, 0.1)  # fractions of an SOCP step tried when the solver's answer is still infeasible


def feasible_along(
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
        if feasible(problem, candidate, used, friction_margin, alpha):
            return np.asarray(candidate)
    return com


def conic_com_step(
    problem: AqpProblem,
    system: CoMSystem,
    used: NDArray[np.bool_],
    friction_margin: float,
    origin: NDArray[np.float64],
    alpha: NDArray[np.float64],
    regions: tuple[RegionTerms, NDArray[np.float64]] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """CoM step with its inequality constraints, as a sparse SOCP: the free positions, and the steps dw of
    the region phases' plane coordinates (``(0, 2)`` without ``regions``).

    The SOCP is written in the step d = u - ``origin`` from the current free
    positions, so that its objective ||E d + (E origin + f)||^2 is of the size
    of J1 rather than of ||f||^2 (about (M g)^2 K): the solver's relative
    tolerances then bound the error on J1 itself. With ``regions`` (the terms and
    the current coordinates w; ``problem`` is at w) the region phases' positions are
    decisions too: eps_i gains -sum_j alpha_ij B_r^T dw_r, every row on x_i - c_ij
    gains its dw columns (a CoM limit row anchored to a region phase too), and the inset polygons bound
    w + dw (:mod:`.regions`); the objective gains the position cost rho |w + dw - w_ref|^2
    (``terms.weight``, ``terms.preferred``).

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
    terms, w = regions if regions is not None else (None, np.zeros((0, 2)))
    total = 3 * n + 2 * len(w)
    current = e @ origin + system.offset
    residual = sp.kron(sp.identity(3), e, format="csc")
    if terms is not None:
        residual = sp.hstack([residual, -moving_columns(terms, alpha, rows)], format="csc")
    start = np.concatenate([origin.T.reshape(-1), np.zeros(2 * len(w))])
    extra_hessian, extra_linear = sp.csc_matrix((total, total)), np.zeros(total)
    if terms is not None and terms.weight > 0:  # rho |w + dw - w_ref|^2
        position = np.concatenate([np.zeros(3 * n), np.ones(2 * len(w))])
        extra_hessian = sp.diags(2 * terms.weight * position, format="csc")
        extra_linear = np.concatenate([np.zeros(3 * n), 2 * terms.weight * (w - terms.preferred).reshape(-1)])
    # a = G u + h per axis
    g = sp.diags([np.ones(n), -2 * np.ones(n), np.ones(r2)], [0, -1, -2], shape=(rows, n)) / dt**2
    h = fixed_accelerations(problem)
    a_max = problem.scenario.max_acceleration
    g3 = sp.kron(sp.identity(3), g, format="csc")
    h3 = h.T.reshape(-1)
    gripped = np.zeros_like(used) if problem.grasp is None else problem.grasp
    rows_i, points_j = np.nonzero(used[1 : n + 1] & ~gripped[1 : n + 1])  # a grasp point has no cone
    rows_i = rows_i + 1
    finite = np.isfinite(problem.friction[rows_i, points_j])
    owner = np.full(used.shape, -1, dtype=np.intp) if terms is None else terms.owner
    i, j = rows_i[finite], points_j[finite]
    friction = cone_rows.friction_cones(
        i, problem.points[i, j], problem.normals[i, j], problem.friction[i, j], friction_margin
    )
    owners = [owner[i, j]]
    i, j = rows_i[~finite], points_j[~finite]
    normals = problem.normals[i, j]
    # Points with no friction limit: n . (x_i - c) > 0.
    unlimited = cone_rows.normal_rows(i, normals, np.einsum("md,md->m", normals, problem.points[i, j]) + 1e-9)
    owners.append(owner[i, j])
    free = problem.reach_rows <= n
    reach = cone_rows.reach_rows(
        problem.reach_rows[free], problem.reach_centers[free], problem.reach_radii[free], friction_margin, dense=True
    )
    owners.append(np.full(int(free.sum()), -1, dtype=np.intp) if terms is None else terms.reach_owner[free])
    families = [friction, unlimited, reach]
    if problem.force_limits is not None:
        families.append(cone_rows.reach_rows(*force_balls(problem, alpha), friction_margin, dense=True))
        owners.append(owner[limited_points(problem, alpha)])
    if len(problem.limit_samples):
        bounds = problem.limit_bounds - LIMIT_BUFFER
        families.append(cone_rows.linear_rows(problem.limit_samples, problem.limit_normals, bounds))
        owners.append(np.full(len(bounds), -1, dtype=np.intp) if terms is None else terms.limit_owner)
    if problem.torques is not None:
        samples, normals, bounds, index = problem.torques.com_rows(problem.points, alpha, friction_margin, n)
        families.append(cone_rows.linear_rows(samples, normals, bounds - LIMIT_BUFFER))
        owners.append(np.full(len(bounds), -1, dtype=np.intp) if terms is None else terms.torque_owner[index])
    # x_i's columns on the axis-major free positions u = x_1..x_{K-1}
    blocks = [sp.hstack([g3, sp.csc_matrix((3 * rows, total - 3 * n))]) for g3 in (g3, -g3)]
    for f, f_owners in zip(families, owners, strict=True):
        block = f.matrix(np.arange(3)[None, :] * n + (f.samples[:, None] - 1), total)
        if terms is not None:
            block = block + position_columns(f, f_owners, terms, 3 * n, total)
        blocks.append(block)
    rhs = [a_max - h3, a_max + h3] + [f.offsets.reshape(-1) for f in families]
    cones = conic.nonnegative(2 * 3 * rows)
    for family in families:
        cones += family.cones()
    if terms is not None:
        polygons, bounds = polygon_rows(terms, w, LIMIT_BUFFER, 3 * n, total)
        blocks.append(polygons)
        rhs.append(bounds)
        cones += conic.nonnegative(len(bounds))
    constraints = sp.vstack(blocks, format="csc")
    step = least_squares_socp(
        LeastSquares(residual, current.T.reshape(-1), extra_hessian, extra_linear),
        constraints,
        np.concatenate(rhs) - constraints @ start,
        cones,
    )
    return np.asarray(start[: 3 * n] + step[: 3 * n]).reshape(3, n).T, np.asarray(step[3 * n :]).reshape(-1, 2)


@dataclass(frozen=True)
class LeastSquares:
    """The objective ||R z + r0||^2 + z' H z / 2 + h' z of a conic step, R and r0 apart from the extra terms."""

    matrix: sp.csc_matrix
    offset: NDArray[np.float64]
    extra_hessian: sp.csc_matrix
    extra_linear: NDArray[np.float64]


def least_squares_socp(
    objective: LeastSquares, constraints: sp.csc_matrix, rhs: NDArray[np.float64], cones: list[Any]
) -> NDArray[np.float64]:
    """The minimiser z of ``objective`` subject to rhs - constraints z in ``cones``, by Clarabel.

    First as a quadratic cost, P = 2 R'R + H. Anything but solved is solved again with the residual as
    variables (min |r|^2 + ..., r = R z + r0 as equality rows): R's entries are about M / dt^2, so P's
    are about (M / dt^2)^2 (1e8 to 1e11 on the built-ins) against constraint rows of order 1, beyond
    Clarabel's equilibration (it scales by at most 1e4), and near a step of zero Clarabel can stall there
    (InsufficientProgress); the residual form leaves P = 2 I on r and R in the rows, which it equilibrates.
    The first form is kept for every step it solves, whose plans it has always made.

    Raises:
        SolverError: when Clarabel solves neither form.
    """
    r, r0 = objective.matrix, objective.offset
    hessian = 2 * (r.T @ r) + objective.extra_hessian
    linear = 2 * (r.T @ r0) + objective.extra_linear
    try:
        return conic.solve_clarabel(
            sp.triu(hessian, format="csc"), linear, constraints, rhs, cones, NAME, "CoM step SOCP"
        )
    except SolverError:
        pass
    m, total = r.shape
    eye = sp.identity(m, format="csc")
    solution = conic.solve_clarabel(
        sp.triu(sp.block_diag([objective.extra_hessian, 2 * eye], format="csc"), format="csc"),
        np.concatenate([objective.extra_linear, np.zeros(m)]),
        sp.vstack(
            [sp.hstack([r, -eye]), sp.hstack([constraints, sp.csc_matrix((constraints.shape[0], m))])], format="csc"
        ),
        np.concatenate([-r0, rhs]),
        conic.zero(m) + cones,
        NAME,
        "CoM step SOCP (residual form)",
    )
    return solution[:total]


def moving_columns(terms: RegionTerms, alpha: NDArray[np.float64], rows: int) -> sp.csc_matrix:
    """W with eps (axis-major rows) gaining -W dw: W[d K + i, 2 r + k] = sum over row i's points of phase r of
    alpha_ij B_r[k, d]."""
    owner = terms.owner[:rows]
    weights = np.zeros((rows, max(terms.num_phases, 1)))
    inside = owner >= 0
    np.add.at(weights, (np.nonzero(inside)[0], owner[inside]), alpha[:rows][inside])
    data, row_index, col_index = [], [], []
    for r in range(terms.num_phases):
        samples = np.flatnonzero(weights[:, r])
        for d in range(3):
            for k in range(2):
                data.append(weights[samples, r] * terms.bases[r, k, d])
                row_index.append(d * rows + samples)
                col_index.append(np.full(len(samples), 2 * r + k))
    if not data:
        return sp.csc_matrix((3 * rows, 2 * terms.num_phases))
    return sp.csc_matrix(
        (np.concatenate(data), (np.concatenate(row_index), np.concatenate(col_index))),
        shape=(3 * rows, 2 * terms.num_phases),
    )
