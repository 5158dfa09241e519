"""The multipliers of a sample within torque limits: a small convex QP per sample, shared by aqp's alpha step and
fppsca's final forces.

With the CoM x fixed, the best multipliers of one sample are

    min_alpha ||G alpha - b||^2   s.t.  lo <= alpha <= hi,  |T alpha| <= L,

with G's columns c_j - x of the usable points, b = M (g - a), the bounds of :func:`~baloco.balance.multiplier_bounds`
(lo = 0, hi = inf without force limits) and T the joints' torque coefficients
(:meth:`~baloco.model.TorqueConstraint.coefficients`). All the samples that need it are solved as one block-diagonal
QP by Clarabel, in the residual form min |r|^2, G alpha - r = b, which its equilibration handles well.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .. import conic

ZERO = 1e-9  # a multiplier below this fraction of its sample's largest is zero (the QP's interior-point round-off)


@dataclass(frozen=True)
class LimitedSample:
    """One sample's QP.

    Attributes:
        generators: G ``(3, m)`` [m], the usable points' c_j - x.
        demand: b ``(3,)`` [N].
        torque: T ``(r, m)`` [m^2].
        limits: L ``(r,)`` [N m].
        low: lo ``(m,)``; ``high`` hi ``(m,)`` [N/m].
    """

    generators: NDArray[np.float64]
    demand: NDArray[np.float64]
    torque: NDArray[np.float64]
    limits: NDArray[np.float64]
    low: NDArray[np.float64]
    high: NDArray[np.float64]


def limited_multipliers(samples: Sequence[LimitedSample], method: str) -> list[NDArray[np.float64]]:
    """The optimal multipliers of every sample's QP, in one Clarabel solve.

    Raises:
        SolverError: when Clarabel does not solve it.
    """
    blocks_eq, blocks_in, rhs_eq, rhs_in = [], [], [], []
    sizes = []
    for s in samples:
        m = s.generators.shape[1]
        sizes.append(m)
        blocks_eq.append(sp.hstack([sp.csc_matrix(s.generators), -sp.identity(3)]))
        rhs_eq.append(s.demand)
        finite_low, finite_high = np.isfinite(s.low), np.isfinite(s.high)
        eye = np.eye(m)
        rows = np.vstack([s.torque, -s.torque, -eye[finite_low], eye[finite_high]])
        blocks_in.append(sp.hstack([sp.csc_matrix(rows), sp.csc_matrix((len(rows), 3))]))
        rhs_in.append(np.concatenate([s.limits, s.limits, -s.low[finite_low], s.high[finite_high]]))
    zero = sp.block_diag(blocks_eq, format="csc")
    inequalities = sp.block_diag(blocks_in, format="csc")
    total = zero.shape[1]
    residual = np.concatenate([np.concatenate([np.zeros(m), np.ones(3)]) for m in sizes])
    hessian = sp.diags(2.0 * residual, format="csc")
    solution = conic.solve_clarabel(
        hessian,
        np.zeros(total),
        sp.vstack([zero, inequalities], format="csc"),
        np.concatenate([*rhs_eq, *rhs_in]),
        conic.zero(zero.shape[0]) + conic.nonnegative(inequalities.shape[0]),
        method,
        "torque-limited alpha step",
    )
    out, start = [], 0
    for s, m in zip(samples, sizes, strict=True):
        alpha = np.clip(solution[start : start + m], s.low, s.high)
        largest = float(np.max(np.abs(alpha), initial=0.0))
        alpha[np.abs(alpha) <= ZERO * largest] = 0.0
        out.append(alpha)
        start += m + 3
    return out
