"""The whole predictor-corrector loop of :mod:`.ipm` as one compiled kernel (numba, :mod:`.cones`).

One call per solve instead of some twenty kernel calls and array operations
per iteration: the residuals and Clarabel's termination test, the scaling,
the factorisation (with the border's Schur complement), the affine and
combined directions and their step lengths, and the best point seen.
"""

from __future__ import annotations

import numpy as np

from .arrays import BandArrays, ConeArrays, ConeBlocks, Csr, Factors, IpmSettings
from .band import factorization, fixed_band, kkt_solve
from .compiled import Floats, Ints, U, kernel
from .cones import centrality_correction, corrector, dot, longest_step, scaling, step_dot


@kernel
def inequality_slack(
    indptr: Ints, indices: Ints, values: Floats, x: Floats, rhs: Floats, equalities: int, rows: Ints
) -> Floats:  # pragma: no cover - compiled
    """b - A x on the inequality rows (A in CSC arrays, after ``equalities`` rows) as the cones' padded blocks
    ``rows`` ``(c, M)`` (zero on the padding), A x summed column by column as scipy's product does."""
    product = np.zeros(len(rhs))
    for j in range(len(indptr) - 1):
        for k in range(indptr[j], indptr[j + 1]):
            product[U(indices[k])] += values[k] * x[j]
    padding = len(rhs) - equalities
    cones, dim = rows.shape
    out = np.zeros((cones, dim))
    for c in range(cones):
        for m in range(dim):
            if rows[c, m] < padding:
                out[c, m] = rhs[equalities + rows[c, m]] - product[equalities + rows[c, m]]
    return out


@kernel
def iterate(
    matrices: tuple[Csr, Csr, Csr],
    blocks: ConeBlocks,
    cones: ConeArrays,
    arrays: BandArrays,
    data: Floats,
    start: tuple[Floats, Floats, Floats, Floats],
    problem: tuple[Floats, Floats, Floats],
    norm_b: float,
    degree: int,
    settings: IpmSettings,
) -> tuple[Floats, Floats, Floats, Floats, int, float, float]:  # pragma: no cover - compiled
    """Mehrotra's predictor-corrector from ``start`` (x, y, s, z) until Clarabel's test passes at ``tolerance``,
    ``max_iterations`` are done or a step fails; the best point seen (by its worst residual), its iteration
    (-1: none), that residual and its primal cost x'Px/2 + q'x.

    While the longest step is below ``trigger``, up to ``correctors`` of Gondzio's centrality correctors
    (:func:`~.cones.centrality_correction` at the trial step ``+ lengthening``, band ``spread``) are
    added to the combined direction, each kept only if it lengthens the step by a tenth of ``lengthening``.

    ``matrices``: P, A_E and A_E'; ``problem``: (q, b_E, h).
    """
    max_iterations, tolerance, step_fraction, correctors, trigger, lengthening, spread = settings
    q, b_e, h = problem
    x, y, s, z = start
    best_x, best_y, best_s, best_z = x, y, s, z
    best_iteration = -1
    best_worst = np.inf
    best_cost = np.nan
    work = np.empty_like(arrays.constant)  # the factors, every iteration
    fixed = fixed_band(data, arrays)
    every_cone = np.arange(blocks.g.shape[0])
    zero_ineq, zero_dual, zero_eq = np.zeros_like(s), np.zeros(len(x)), np.zeros(len(y))
    for iteration in range(max_iterations + 1):
        r_dual, r_eq, r_ineq, stats = residuals(matrices, blocks, cones, x, y, s, z, q, b_e, h)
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
            best_iteration, best_worst, best_cost = iteration, worst, primal_cost
        if worst <= tolerance or iteration == max_iterations:
            break
        beta, w, lam, s_norms, z_norms = scaling(s, z, cones.dims)
        if not np.isfinite(beta).all():
            break
        factors, failed = factorization(data, fixed, blocks, cones, arrays, beta, w, work)
        if failed >= 0:
            break
        mu = dot(s, z, cones.dims) / degree
        dx, dy, ds, dz = direction(blocks, cones, arrays, factors, beta, w, -lam, r_ineq, r_dual, r_eq, every_cone)
        alpha = min(1.0, longest_step(s, ds, z, dz, cones.dims, s_norms, z_norms))
        mu_affine = step_dot(s, ds, z, dz, cones.dims, alpha) / degree
        sigma = 0.0
        if mu > 0:
            ratio = mu_affine / mu
            clipped = ratio if ratio > 0.0 else 0.0
            sigma = (clipped if clipped < 1.0 else 1.0) ** 3.0
        r4 = corrector(lam, beta, w, ds, dz, cones.dims, sigma * mu)
        dx, dy, ds, dz = direction(blocks, cones, arrays, factors, beta, w, r4, r_ineq, r_dual, r_eq, every_cone)
        longest = longest_step(s, ds, z, dz, cones.dims, s_norms, z_norms)
        for _ in range(correctors):
            if not longest < trigger:
                break
            trial = min(1.0, longest + lengthening)
            r4_c, corrected = centrality_correction(lam, beta, w, ds, dz, cones.dims, trial, sigma * mu, spread)
            # The direction is linear in its right-hand sides: the correction's alone, which is zero outside
            # the corrected cones, added to the current one.
            dx_c, dy_c, ds_c, dz_c = direction(
                blocks, cones, arrays, factors, beta, w, r4_c, zero_ineq, zero_dual, zero_eq, corrected
            )
            dx_c += dx
            dy_c += dy
            ds_c += ds
            dz_c += dz
            longest_c = longest_step(s, ds_c, z, dz_c, cones.dims, s_norms, z_norms)
            if not longest_c >= longest + 0.1 * lengthening:
                break
            dx, dy, ds, dz, longest = dx_c, dy_c, ds_c, dz_c, longest_c
        alpha = min(1.0, step_fraction * longest)
        if not alpha > 1e-10:
            break
        x, y, s, z = x + alpha * dx, y + alpha * dy, s + alpha * ds, z + alpha * dz
    return best_x, best_y, best_s, best_z, best_iteration, best_worst, best_cost


@kernel
def residuals(
    matrices: tuple[Csr, Csr, Csr],
    blocks: ConeBlocks,
    cones: ConeArrays,
    x: Floats,
    y: Floats,
    s: Floats,
    z: Floats,
    q: Floats,
    b_e: Floats,
    h: Floats,
) -> tuple[Floats, Floats, Floats, Floats]:  # pragma: no cover - compiled
    """The residuals P x + q + A'(y, z), A_E x - b_E and G x + s - h, and the numbers of Clarabel's test:
    primal and dual cost, then the largest |r_eq|, |r_ineq|, |x|, |s|, |P x|, |q|, |A'(y, z)|, |r_dual|."""
    hessian, equalities, equalities_t = matrices
    g, dims = blocks.g, cones.dims
    px = csr_times(hessian.indptr, hessian.indices, hessian.values, x)
    aty = csr_times(equalities_t.indptr, equalities_t.indices, equalities_t.values, y)
    count, dim = g.shape[0], g.shape[1]
    gtz = np.zeros(len(x))
    add_transposed(blocks, cones, z, np.arange(count), gtz)
    gx = product(blocks, cones, x)
    r_ineq = np.zeros((count, dim))
    for c in range(U(count)):  # G x + s - h
        for m in range(U(dims[c])):
            r_ineq[c, m] = gx[c, m] + s[c, m] - h[c, m]
    # The costs' dot products summed in order from 0, as numpy's sum of the products is in a kernel.
    r_dual = np.empty(len(x))
    xpx = 0.0
    qx = 0.0
    for i in range(len(x)):
        aty[i] += gtz[i]
        r_dual[i] = px[i] + q[i] + aty[i]
        xpx += x[i] * px[i]
        qx += q[i] * x[i]
    r_eq = csr_times(equalities.indptr, equalities.indices, equalities.values, x)
    by = 0.0
    for i in range(len(r_eq)):
        r_eq[i] -= b_e[i]
        by += b_e[i] * y[i]
    hz = 0.0
    for c in range(count):
        for m in range(dim):
            hz += h[c, m] * z[c, m]
    stats = np.empty(10)
    stats[0] = 0.5 * xpx + qx
    stats[1] = -0.5 * xpx - by - hz
    for k, v in enumerate((r_eq, r_ineq.ravel(), x, s.ravel(), px, q, aty, r_dual)):
        stats[2 + k] = largest(v)
    return r_dual, r_eq, r_ineq, stats


@kernel
def largest(v: Floats) -> float:  # pragma: no cover - compiled
    """max |v_i| (0 for an empty ``v``, NaN when one is).

    Four running maxima over the entries in turn, exact in any order: four independent chains (2x faster).
    """
    n = U(len(v))
    top0, top1, top2, top3 = 0.0, 0.0, 0.0, 0.0
    nan = False
    quads = n - n % U(4)
    for i in range(U(0), quads, U(4)):
        a0, a1, a2, a3 = abs(v[i]), abs(v[i + U(1)]), abs(v[i + U(2)]), abs(v[i + U(3)])
        top0 = a0 if a0 > top0 else top0
        top1 = a1 if a1 > top1 else top1
        top2 = a2 if a2 > top2 else top2
        top3 = a3 if a3 > top3 else top3
        nan |= (a0 != a0) | (a1 != a1) | (a2 != a2) | (a3 != a3)
    for i in range(quads, n):
        a0 = abs(v[i])
        top0 = a0 if a0 > top0 else top0
        nan |= a0 != a0
    if nan:
        return np.nan
    return max(max(top0, top1), max(top2, top3))


@kernel
def csr_times(indptr: Ints, indices: Ints, values: Floats, x: Floats) -> Floats:  # pragma: no cover - compiled
    """A x for A in CSR arrays."""
    rows = len(indptr) - 1
    out = np.zeros(rows)
    for r in range(rows):
        total = 0.0
        for k in range(U(indptr[r]), U(indptr[r + 1])):
            total += values[k] * x[U(indices[k])]
        out[r] = total
    return out


@kernel
def direction(
    blocks: ConeBlocks,
    cones: ConeArrays,
    arrays: BandArrays,
    factors: Factors,
    beta: Floats,
    w: Floats,
    r4: Floats,
    r_ineq: Floats,
    r_dual: Floats,
    r_eq: Floats,
    nonzero: Ints,
) -> tuple[Floats, Floats, Floats, Floats]:  # pragma: no cover - compiled
    """One Newton direction (dx, dy, ds, dz) for the complementarity right-hand side ``r4``
    (``nonzero``: the cones where ``r4`` or ``r_ineq`` may be nonzero).

    dz = W^2 (G dx - r_3 + W^-1 r_4) and ds = r_3 - G dx with r_3 = -r_ineq,
    where (P + G'W^2G) dx + A_E'dy = -r_dual + G'W^2 (r_3 - W^-1 r_4) and A_E dx = -r_eq.
    """
    dims = cones.dims
    count, dim = blocks.g.shape[0], blocks.g.shape[1]
    t = np.zeros((count, dim))
    rhs = np.zeros(len(r_dual))
    u = np.empty(dim)
    for cone in nonzero:  # t = W^2 (r_3 - W^-1 r_4), cone by cone (unsigned indices: no wraparound)
        c, d = U(cone), U(dims[cone])
        b2 = beta[c] * beta[c]
        bar = 0.0
        for m in range(U(1), d):
            bar += w[c, m] * r4[c, m]
        bar *= -1.0
        u[0] = -r_ineq[c, 0] - (w[c, 0] * r4[c, 0] + bar) / beta[c]
        along = r4[c, 0] + bar / (1.0 + w[c, 0])
        for m in range(U(1), d):
            u[m] = -r_ineq[c, m] - (r4[c, m] + -1.0 * w[c, m] * along) / beta[c]
        total = 0.0
        for m in range(d):
            total += w[c, m] * u[m]
        t[c, 0] = b2 * (2.0 * w[c, 0] * total - u[0])
        for m in range(U(1), d):
            t[c, m] = b2 * (2.0 * w[c, m] * total + u[m])
    add_transposed(blocks, cones, t, nonzero, rhs)  # a pass of its own: the chains above overlap across cones
    rhs -= r_dual
    dx, dy = kkt_solve(factors, arrays, cones, rhs, -r_eq)
    gdx = product(blocks, cones, dx)
    ds = np.zeros((count, dim))
    dz = np.zeros((count, dim))
    for cone in range(U(count)):  # ds = r_3 - G dx and dz = W^2 G dx - t, cone by cone
        c, d = U(cone), U(dims[cone])
        for m in range(d):
            ds[c, m] = -r_ineq[c, m] - gdx[c, m]
        b2 = beta[c] * beta[c]
        total = 0.0
        for m in range(d):
            total += w[c, m] * gdx[c, m]
        dz[c, 0] = b2 * (2.0 * w[c, 0] * total - gdx[c, 0]) - t[c, 0]
        for m in range(U(1), d):
            dz[c, m] = b2 * (2.0 * w[c, m] * total + gdx[c, m]) - t[c, m]
    return dx, dy, ds, dz


@kernel
def add_transposed(
    blocks: ConeBlocks, cones: ConeArrays, v: Floats, nonzero: Ints, out: Floats
) -> None:  # pragma: no cover
    """out += G'v for the padded cone blocks ``v`` ``(c, M)`` of the cones ``nonzero``, cone by cone (each
    column's sum over the cone's rows in order from 0)."""
    g, gs = blocks.g, blocks.slack
    columns, slack, widths, dims = cones.columns, cones.slack, cones.widths, cones.dims
    for cone in nonzero:
        c = U(cone)
        d, active, sc = U(dims[c]), U(widths[c]), slack[c]
        if d == U(4):  # the common cone written out, the same sums: 1.6x faster than the loop over its rows
            v0, v1, v2, v3 = v[c, 0], v[c, 1], v[c, 2], v[c, 3]
            for k in range(active):
                out[U(columns[c, k])] += 0.0 + g[c, 0, k] * v0 + g[c, 1, k] * v1 + g[c, 2, k] * v2 + g[c, 3, k] * v3
            if sc >= 0:
                out[U(sc)] += 0.0 + gs[c, 0] * v0 + gs[c, 1] * v1 + gs[c, 2] * v2 + gs[c, 3] * v3
            continue
        for k in range(active):
            total = 0.0
            for m in range(d):
                total += g[c, m, k] * v[c, m]
            out[U(columns[c, k])] += total
        if sc >= 0:
            total = 0.0
            for m in range(d):
                total += gs[c, m] * v[c, m]
            out[U(sc)] += total


@kernel
def product(blocks: ConeBlocks, cones: ConeArrays, x: Floats) -> Floats:  # pragma: no cover - compiled
    """G x as the cones' padded blocks ``(c, M)`` (zero on the padding): each row's sum over the cone's columns
    in order from 0, then its eliminated column's term."""
    g, gs = blocks.g, blocks.slack
    columns, slack, widths, dims = cones.columns, cones.slack, cones.widths, cones.dims
    count, dim = g.shape[0], g.shape[1]
    out = np.zeros((count, dim))
    for c in range(U(count)):
        d, active, sc = U(dims[c]), U(widths[c]), slack[c]
        x_s = x[U(sc)] if sc >= 0 else 0.0
        if active == U(6):  # the common cone written out, the same sums: faster than the loop over its columns
            x0, x1, x2 = x[U(columns[c, 0])], x[U(columns[c, 1])], x[U(columns[c, 2])]
            x3, x4, x5 = x[U(columns[c, 3])], x[U(columns[c, 4])], x[U(columns[c, 5])]
            for m in range(d):
                total = 0.0 + g[c, m, 0] * x0 + g[c, m, 1] * x1 + g[c, m, 2] * x2
                total = total + g[c, m, 3] * x3 + g[c, m, 4] * x4 + g[c, m, 5] * x5
                if sc >= 0:
                    total += gs[c, m] * x_s
                out[c, m] = total
            continue
        for m in range(d):
            total = 0.0
            for k in range(active):
                total += g[c, m, k] * x[U(columns[c, k])]
            if sc >= 0:
                total += gs[c, m] * x_s
            out[c, m] = total
    return out
