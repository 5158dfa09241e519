"""Per-cone kernels of the interior-point method (:mod:`.ipm`), compiled by numba (:mod:`.compiled`): the cone
algebra.

Every inequality cone is a block of M rows (second-order cones of any dimension, non-negative rows as
cones of dimension 1, padded with zero rows that stay zero). The kernels loop over the cones, each over its
own dimension ``dims[c]`` only (the padding's zeros change no sum; at K = 45 most cones are rows), each
touching the kept columns of one stage and at most one eliminated column (:mod:`.kkt`), so that an
interior-point iteration costs a few compiled passes over the data instead of hundreds of small numpy
calls (measured: 1-2 ms per iteration at K = 45 with numpy, docs/benchmarks.md). J = diag(1, -1, ..., -1);
the Nesterov-Todd scaling of a cone is W = beta W_bar with W_bar^2 = 2 w w' - J and w'Jw = 1.
"""

from __future__ import annotations

import math

import numpy as np

from .compiled import Floats, Ints, U, inlined_kernel, kernel


@kernel
def scaling(
    s: Floats, z: Floats, dims: Ints
) -> tuple[Floats, Floats, Floats, Floats, Floats]:  # pragma: no cover - compiled
    """Nesterov-Todd scaling of every cone (of dimension ``dims[c]``): beta ``(c,)``, w ``(c, M)`` and
    lambda = W s ``(c, M)`` (zero on the padding); and s'Js and z'Jz ``(c,)`` (:func:`jnorm2`, for
    :func:`longest_step`)."""
    cones, dim = s.shape
    beta = np.empty(cones)
    w = np.zeros((cones, dim))
    lam = np.zeros((cones, dim))
    s_norms = np.empty(cones)
    z_norms = np.empty(cones)
    for c in range(U(cones)):
        d = U(dims[c])
        s_norms[c] = jnorm2(s, c, d)
        z_norms[c] = jnorm2(z, c, d)
        s_norm = math.sqrt(s_norms[c])
        z_norm = math.sqrt(z_norms[c])
        dot = 0.0
        for m in range(d):
            dot += s[c, m] * z[c, m]
        gamma = math.sqrt((1.0 + dot / (s_norm * z_norm)) / 2.0)
        w[c, 0] = (z[c, 0] / z_norm + s[c, 0] / s_norm) / (2.0 * gamma)
        for m in range(U(1), d):
            w[c, m] = (z[c, m] / z_norm - s[c, m] / s_norm) / (2.0 * gamma)
        beta[c] = math.sqrt(z_norm / s_norm)
        apply_bar(w, s, c, d, 1.0, lam, c)
        for m in range(d):
            lam[c, m] *= beta[c]
    return beta, w, lam, s_norms, z_norms


@inlined_kernel
def jnorm2(u: Floats, c: int, d: np.uint64) -> float:  # pragma: no cover - compiled
    """u'Ju of cone ``c`` (the first ``d`` entries of a row of ``u``) as (u_0 - |u_1|)(u_0 + |u_1|), without
    the cancellation of u_0^2 - |u_1|^2."""
    tail = 0.0
    for m in range(U(1), d):
        tail += u[c, m] * u[c, m]
    tail = math.sqrt(tail)
    return float((u[c, 0] - tail) * (u[c, 0] + tail))


@inlined_kernel
def apply_bar(
    w: Floats, v: Floats, c: int, d: np.uint64, sign: float, out: Floats, row: int
) -> None:  # pragma: no cover
    """out[row] = W_bar J' v[c] J' for cone ``c`` of dimension ``d`` with J' = diag(1, sign, ..., sign)
    (sign -1: J W_bar J), rows of ``(c, M)`` arrays (``out``: any 2-d array of M columns; its padding untouched).

    Written on whole arrays with a row index: numba builds no array views in the loops over cones.
    """
    dot = 0.0
    for m in range(U(1), d):
        dot += w[c, m] * v[c, m]
    dot *= sign
    out[row, 0] = w[c, 0] * v[c, 0] + dot
    factor = v[c, 0] + dot / (1.0 + w[c, 0])
    for m in range(U(1), d):
        out[row, m] = v[c, m] + sign * w[c, m] * factor


@kernel
def longest_step(
    s: Floats, ds: Floats, z: Floats, dz: Floats, dims: Ints, s_norms: Floats, z_norms: Floats
) -> float:  # pragma: no cover - compiled
    """Longest alpha with s + alpha ds and z + alpha dz in every cone (of dimension ``dims[c]``, s and z
    inside; ``s_norms``, ``z_norms``: their u'Ju, :func:`scaling`'s); ``inf`` when unbounded."""
    return max_step(z, dz, dims, z_norms, max_step(s, ds, dims, s_norms, np.inf))


@kernel
def max_step(u: Floats, du: Floats, dims: Ints, norms: Floats, best: float) -> float:  # pragma: no cover
    """The smaller of ``best`` and the longest alpha with u + alpha du in every cone (of dimension ``dims[c]``,
    u inside, u'Ju = ``norms[c]``).

    With c = u'Ju, b = u'J du, a = du'J du the boundary is the smallest
    positive root of a t^2 + 2 b t + c, which is c / (sqrt(b^2 - a c) - b)
    whenever that denominator is positive; u_0 + alpha du_0 >= 0 is imposed as
    well (on a row of dimension 1 the discriminant is 0 and rounding can make it negative).
    """
    for c in range(U(u.shape[0])):
        d = U(dims[c])
        cc = norms[c]
        bb = u[c, 0] * du[c, 0]
        aa = du[c, 0] * du[c, 0]
        for m in range(U(1), d):
            bb -= u[c, m] * du[c, m]
            aa -= du[c, m] * du[c, m]
        if du[c, 0] < 0.0 and -u[c, 0] / du[c, 0] < best:  # u_0 >= 0 (exact for the non-negative rows)
            best = -u[c, 0] / du[c, 0]
        disc = bb * bb - aa * cc
        if disc >= 0.0:
            denominator = math.sqrt(disc) - bb
            if denominator > 0.0:
                alpha = cc / denominator
                if alpha < best:
                    best = alpha
    return best


@kernel
def corrector(
    lam: Floats, beta: Floats, w: Floats, ds: Floats, dz: Floats, dims: Ints, centring: float
) -> Floats:  # pragma: no cover - compiled
    """lambda \\ (-lambda o lambda - (W ds) o (W^-1 dz) + centring e): the combined step's r_4 for the affine
    step (``ds``, ``dz``) in the scaling (``beta``, ``w``) of cones of dimension ``dims[c]`` (zero on the
    padding)."""
    cones, dim = lam.shape
    out = np.zeros((cones, dim))
    r = np.empty(dim)
    scaled = np.empty((2, dim))  # W ds, W^-1 dz of one cone
    for c in range(U(cones)):
        d = U(dims[c])
        apply_bar(w, ds, c, d, 1.0, scaled, 0)
        apply_bar(w, dz, c, d, -1.0, scaled, 1)
        for m in range(d):
            scaled[0, m] *= beta[c]
            scaled[1, m] /= beta[c]
        dot_ll = 0.0
        dot_dd = 0.0
        for m in range(d):
            dot_ll += lam[c, m] * lam[c, m]
            dot_dd += scaled[0, m] * scaled[1, m]
        r[0] = -dot_ll - dot_dd + centring
        for m in range(U(1), d):
            r[m] = -2.0 * lam[c, 0] * lam[c, m] - (scaled[0, 0] * scaled[1, m] + scaled[1, 0] * scaled[0, m])
        jordan_divide(lam, c, d, r, out)
    return out


@kernel
def centrality_correction(
    lam: Floats,
    beta: Floats,
    w: Floats,
    ds: Floats,
    dz: Floats,
    dims: Ints,
    step: float,
    target: float,
    spread: float,
) -> tuple[Floats, Ints]:  # pragma: no cover - compiled
    """Gondzio's centrality corrector in every cone (of dimension ``dims[c]``): lambda \\ (t - v), where
    v = (lambda + step W ds) o (lambda + step W^-1 dz) is the scaled complementarity after a trial ``step``
    along (``ds``, ``dz``) and t is v with its eigenvalues v_0 +- |v_1| clipped to [``target`` / ``spread``,
    ``target`` * ``spread``] (t - v at least -``target`` * ``spread`` along e); and the cones corrected, those
    outside that band."""
    cones, dim = lam.shape
    out = np.zeros((cones, dim))
    corrected = np.empty(cones, dtype=np.int64)
    count = 0
    scaled = np.empty((2, dim))  # the trial W s and W^-1 z of one cone
    v = np.empty(dim)
    lowest, highest = target / spread, target * spread
    for c in range(U(cones)):
        d = U(dims[c])
        apply_bar(w, ds, c, d, 1.0, scaled, 0)
        apply_bar(w, dz, c, d, -1.0, scaled, 1)
        for m in range(d):
            scaled[0, m] = lam[c, m] + step * beta[c] * scaled[0, m]
            scaled[1, m] = lam[c, m] + step * scaled[1, m] / beta[c]
        v[0] = 0.0
        for m in range(d):
            v[0] += scaled[0, m] * scaled[1, m]
        tail = 0.0
        for m in range(U(1), d):
            v[m] = scaled[0, 0] * scaled[1, m] + scaled[1, 0] * scaled[0, m]
            tail += v[m] * v[m]
        tail = math.sqrt(tail)
        high, low = v[0] + tail, v[0] - tail
        if lowest <= low and high <= highest:
            continue
        corrected[count] = c
        count += 1
        high_t = min(max(high, lowest), highest)
        low_t = min(max(low, lowest), highest)
        ratio = (high_t - low_t) / (2.0 * tail) if tail > 0.0 else 0.0
        v[0] = max((high_t + low_t) / 2.0 - v[0], -highest)
        for m in range(U(1), d):
            v[m] = v[m] * ratio - v[m]
        jordan_divide(lam, c, d, v, out)
    return out, corrected[:count]


@inlined_kernel
def jordan_divide(lam: Floats, c: int, d: np.uint64, u: Floats, out: Floats) -> None:  # pragma: no cover - compiled
    """out[c] = lambda[c] \\ u: the x with lambda[c] o x = u (o the Jordan product of the cone, of dimension
    ``d``; the padding of out[c] untouched)."""
    jll = lam[c, 0] * lam[c, 0]
    dot1 = 0.0
    for m in range(U(1), d):
        jll -= lam[c, m] * lam[c, m]
        dot1 += lam[c, m] * u[m]
    x0 = (lam[c, 0] * u[0] - dot1) / jll
    out[c, 0] = x0
    for m in range(U(1), d):
        out[c, m] = (u[m] - lam[c, m] * x0) / lam[c, 0]


@kernel
def dot(u: Floats, v: Floats, dims: Ints) -> float:  # pragma: no cover - compiled
    """u . v of padded cone blocks ``(c, M)`` over each cone's ``dims[c]`` entries, without BLAS (whose threads
    cost milliseconds on a loaded machine at K ~ 2000)."""
    total = 0.0
    for c in range(U(u.shape[0])):
        for m in range(U(dims[c])):
            total += u[c, m] * v[c, m]
    return total


@kernel
def push(u: Floats, dims: Ints, margin: float) -> Floats:  # pragma: no cover - compiled
    """Each cone's vector (of dimension ``dims[c]``) moved along e until its smallest eigenvalue u_0 - |u_1| is
    at least ``margin``."""
    out = u.copy()
    for c in range(U(u.shape[0])):
        tail = 0.0
        for m in range(U(1), U(dims[c])):
            tail += u[c, m] * u[c, m]
        lift = margin - (u[c, 0] - math.sqrt(tail))
        if lift > 0.0 or lift != lift:
            out[c, 0] += lift
    return out


@kernel
def step_dot(
    s: Floats, ds: Floats, z: Floats, dz: Floats, dims: Ints, alpha: float
) -> float:  # pragma: no cover - compiled
    """(s + alpha ds) . (z + alpha dz) of padded cone blocks over each cone's ``dims[c]`` entries."""
    total = 0.0
    for c in range(U(s.shape[0])):
        for m in range(U(dims[c])):
            total += (s[c, m] + alpha * ds[c, m]) * (z[c, m] + alpha * dz[c, m])
    return total
