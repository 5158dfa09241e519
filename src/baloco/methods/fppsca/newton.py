"""The whole predictor-corrector loop of :mod:`.ipm` as one compiled kernel (numba, :mod:`.cones`).

One call per solve instead of some twenty kernel calls and array operations
per iteration: the residuals and Clarabel's termination test, the scaling,
the factorisation (with the border's Schur complement), the affine and
combined directions and their step lengths, and the best point seen.
"""

from __future__ import annotations

import numpy as np

from .band import band_solve, direction, factor, residuals
from .cones import Floats, Ints, corrector, dot, kernel, max_step, scale, scaling


@kernel
def inequality_slack(
    indptr: Ints, indices: Ints, values: Floats, x: Floats, rhs: Floats, equalities: int, rows: Ints
) -> Floats:  # pragma: no cover - compiled
    """b - A x on the inequality rows (A in CSC arrays, after ``equalities`` rows) as the cones' padded blocks
    ``rows`` ``(c, M)`` (zero on the padding), A x summed column by column as scipy's product does."""
    product = np.zeros(len(rhs))
    for j in range(len(indptr) - 1):
        for k in range(indptr[j], indptr[j + 1]):
            product[indices[k]] += values[k] * x[j]
    padding = len(rhs) - equalities
    cones, dim = rows.shape
    out = np.zeros((cones, dim))
    for c in range(cones):
        for m in range(dim):
            if rows[c, m] < padding:
                out[c, m] = rhs[equalities + rows[c, m]] - product[equalities + rows[c, m]]
    return out


@kernel
def border_factor(
    band: Floats, bandwidth: int, last: Ints, data: Floats, border_entries: tuple[Ints, Ints, Ints], size: int, nb: int
) -> tuple[Floats, Floats, Floats]:  # pragma: no cover - compiled
    """The border columns B ``(size, b)``, K^-1 B and (B' K^-1 B)^-1 for factors ``band`` of :func:`~.band.ldl`."""
    b_data, b_row, b_col = border_entries
    columns_b = np.zeros((size, nb))
    solved_b = np.zeros((size, nb))
    inverse = np.zeros((nb, nb))
    if nb:
        for e in range(len(b_data)):
            columns_b[b_col[e], b_row[e]] += data[b_data[e]]
        for k in range(nb):
            solved_b[:, k] = band_solve(band, bandwidth, last, np.ascontiguousarray(columns_b[:, k]))
        inverse = np.linalg.inv(columns_b.T @ solved_b)
    return columns_b, solved_b, inverse


@kernel
def iterate(
    matrices: tuple[tuple[Ints, Ints, Floats], tuple[Ints, Ints, Floats], tuple[Ints, Ints, Floats]],
    blocks: tuple[Floats, Floats, Floats, Floats, Floats, Ints],
    cone_layout: tuple[Ints, Ints, Ints, Ints, Ints],
    kkt_layout: tuple[Floats, Floats, Ints, Ints, Ints, Ints, Ints, Ints, Ints, Ints],
    border_entries: tuple[Ints, Ints, Ints],
    data: Floats,
    bandwidth: int,
    start: tuple[Floats, Floats, Floats, Floats],
    problem: tuple[Floats, Floats, Floats],
    norm_b: float,
    degree: int,
    settings: tuple[int, float, float],
) -> tuple[Floats, Floats, Floats, Floats, int, float]:  # pragma: no cover - compiled
    """Mehrotra's predictor-corrector from ``start`` (x, y, s, z) until Clarabel's test passes at ``tolerance``,
    ``max_iterations`` are done or a step fails; the best point seen (by its worst residual), its iteration
    (-1: none) and that residual.

    ``settings``: (max_iterations, tolerance, step_fraction); ``problem``: (q, b_E, h).
    """
    hessian, equalities, equalities_t = matrices
    g, gs, gjs, jss, gjg, dims = blocks
    columns, slack, widths, block_positions, slots = cone_layout
    slack_hessian, constant, e_data, e_pos, e_pos_t, last, kept, column_position, row_position, border = kkt_layout
    max_iterations, tolerance, step_fraction = settings
    q, b_e, h = problem
    x, y, s, z = start
    size = len(last)
    nb = len(border)
    best_x, best_y, best_s, best_z = x, y, s, z
    best_iteration = -1
    best_worst = np.inf
    for iteration in range(max_iterations + 1):
        r_dual, r_eq, r_ineq, stats = residuals(
            hessian, equalities, equalities_t, g, gs, columns, slack, widths, dims, x, y, s, z, q, b_e, h
        )
        primal_cost, dual_cost = stats[0], stats[1]
        gap = abs(primal_cost - dual_cost)
        gap_rel = gap / max(1.0, min(abs(primal_cost), abs(dual_cost)))
        r_primal = max(stats[2], stats[3]) / max(1.0, norm_b + stats[4] + stats[5])
        r_dual_n = stats[9] / max(1.0, stats[6] + stats[7] + stats[8])
        if not (np.isfinite(gap) and np.isfinite(r_primal) and np.isfinite(r_dual_n)):
            break
        worst = max(min(gap, gap_rel), r_primal, r_dual_n)
        if worst < best_worst:
            best_x, best_y, best_s, best_z = x, y, s, z
            best_iteration, best_worst = iteration, worst
        if worst <= tolerance or iteration == max_iterations:
            break
        beta, w, lam = scaling(s, z)
        if not np.isfinite(beta).all():
            break
        band, pivot, coupling, failed = factor(
            data,
            g,
            gs,
            gjs,
            jss,
            gjg,
            slack,
            slack_hessian,
            block_positions,
            widths,
            dims,
            beta,
            w,
            constant,
            e_data,
            e_pos,
            e_pos_t,
            bandwidth,
            last,
        )
        if failed >= 0:
            break
        columns_b, solved_b, inverse = border_factor(band, bandwidth, last, data, border_entries, size, nb)
        mu = dot(s, z) / degree
        dx, dy, ds, dz = direction(
            g, gs, columns, slack, widths, dims, beta, w, -lam, r_ineq, r_dual, r_eq, band, bandwidth, last, kept,
            column_position, row_position, border, slots, pivot, coupling, columns_b, solved_b, inverse,
        )  # fmt: skip
        alpha = min(1.0, max_step(s, ds), max_step(z, dz))
        mu_affine = dot(s + alpha * ds, z + alpha * dz) / degree
        sigma = 0.0
        if mu > 0:
            ratio = mu_affine / mu
            clipped = ratio if ratio > 0.0 else 0.0
            sigma = (clipped if clipped < 1.0 else 1.0) ** 3.0
        r4 = corrector(lam, scale(beta, w, ds, 1), scale(beta, w, dz, -1), sigma * mu)
        dx, dy, ds, dz = direction(
            g, gs, columns, slack, widths, dims, beta, w, r4, r_ineq, r_dual, r_eq, band, bandwidth, last, kept,
            column_position, row_position, border, slots, pivot, coupling, columns_b, solved_b, inverse,
        )  # fmt: skip
        alpha = min(1.0, step_fraction * min(max_step(s, ds), max_step(z, dz)))
        if not alpha > 1e-10:
            break
        x, y, s, z = x + alpha * dx, y + alpha * dy, s + alpha * ds, z + alpha * dz
    return best_x, best_y, best_s, best_z, best_iteration, best_worst
