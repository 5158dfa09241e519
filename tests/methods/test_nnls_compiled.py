"""Oracle of the compiled alpha-step NNLS: the same answers as the array enumeration it replaced.

The reference below is that enumeration (baloco 0.3's ``methods/nnls.py``), kept here as the test's
independent computation; scipy's NNLS is the other oracle (tests/methods/test_aqp_fast.py).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from numpy.typing import NDArray
from test_aqp_fast import nnls_batches

import baloco
from baloco.methods.aqp import build, usable
from baloco.methods.nnls import SINGULAR, batched_nnls
from builders import builtin, examples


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


def numpy_nnls(
    generators: NDArray[np.float64], demand: NDArray[np.float64], mask: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """The enumeration of 0.3 in numpy arrays (the reference): ``min ||G_k w - b_k||`` over ``w >= 0``.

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
        ok2 = (det2 > SINGULAR**2 * gg[i] * gg[j]) & (ni >= 0) & (nj >= 0)
        residual2 = np.where(ok2, b_cross * b_cross / det2, np.inf)

        # Three independent columns reach b exactly; by Cramer's rule the weights are
        # (b . g_b x g_c, -b . g_a x g_c, b . g_a x g_b) / det, non-negative when their signs agree with det.
        a, b, c = supports.triples.T
        bc, ac, ab = supports.triple_pairs.T
        det3 = gx[a] * cx[bc] + gy[a] * cy[bc] + gz[a] * cz[bc]
        ok3 = det3 * det3 > SINGULAR**2 * gg[a] * gg[b] * gg[c]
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


@pytest.mark.slow
@settings(max_examples=examples(300), deadline=None)
@given(nnls_batches())
def test_compiled_nnls_equals_the_array_enumeration(batch: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    """On random batches (masks, parallel and coplanar columns, exact ties) the compiled enumeration picks the
    same support with the same weights as the array enumeration, to round-off."""
    generators, demand, mask = batch
    np.testing.assert_allclose(batched_nnls(generators, demand, mask), numpy_nnls(generators, demand, mask), atol=1e-12)


def test_compiled_nnls_equals_the_array_enumeration_on_the_built_in_scenarios() -> None:
    """On the built-in scenarios with a final position, at the straight-line first guess, both give the same
    multipliers to round-off."""
    for name in baloco.builtin_names():
        scenario = builtin(name)
        if scenario.final_position is None:
            continue
        problem = build(scenario)
        com = np.linspace(problem.x0, problem.xf, problem.num_rows + 1)
        mask = usable(problem, com, 1e-4)
        demand = problem.mass * (problem.gravity[None, :] - problem.accelerations(com))
        generators = problem.points - com[: problem.num_rows, None, :]
        expected = numpy_nnls(generators, demand, mask)
        np.testing.assert_allclose(batched_nnls(generators, demand, mask), expected, rtol=1e-12, atol=1e-9)
