"""Torque limits in aqp (:class:`~baloco.model.TorqueLimits`): both steps stay convex QPs.

The torque of a limited joint, e . sum_k alpha_k (c_k - p) x (x_i - p), is linear in the multipliers for fixed
CoM positions and linear in the CoM for fixed multipliers. So:

- the alpha step keeps the batched NNLS (or bounded least squares) of every row its answer already keeps within
  the limits (then it is optimal for the limited problem too) and solves the others exactly as small QPs
  (:func:`~baloco.methods.torques.limited_multipliers`);
- the CoM step gains two linear rows per joint and free sample, |a . x_i - b| <= L (a = e x m,
  :meth:`~baloco.model.TorqueConstraint.com_rows`), normalised to metres.

The limits are tightened by the relative ``margin`` (the friction margin) so that the plan lies strictly inside
the ones the verdict judges.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...model import ContactSet, TorqueConstraint, TorqueLimits
from ..torques import LimitedSample, limited_multipliers


@dataclass(frozen=True)
class AqpTorques:
    """The torque rows of every acceleration row i = 0..K-1, with the padded points each owns.

    Attributes:
        constraints: Row i's :class:`~baloco.model.TorqueConstraint`.
        members: Row i's ``(r, n)`` mask over the padded points of :class:`~.problem.AqpProblem`.
    """

    constraints: tuple[TorqueConstraint, ...]
    members: tuple[NDArray[np.bool_], ...]

    @classmethod
    def of(cls, limits: TorqueLimits, sets: tuple[ContactSet, ...], width: int) -> AqpTorques:
        """The rows of ``limits`` on the acceleration rows of contact ``sets``, padded to ``width`` points."""
        members = []
        for constraint, contacts in zip(limits.samples, sets, strict=False):
            own = np.zeros((constraint.num_rows, width), dtype=bool)
            own[:, : contacts.size] = constraint.members(contacts)
            members.append(own)
        return cls(limits.samples[: len(sets)], tuple(members))

    def ratios(self, points: NDArray[np.float64], com: NDArray[np.float64], alpha: NDArray[np.float64]) -> list[float]:
        """Per row i, the largest |e . tau| / L of multipliers ``alpha`` ``(K, n)`` at CoM ``com`` (0 for none)."""
        out = []
        for i, (c, own) in enumerate(zip(self.constraints, self.members, strict=True)):
            if not c.num_rows:
                out.append(0.0)
                continue
            tau = c.coefficients(points[i], own, com[i]) @ alpha[i]
            out.append(float(np.max(np.abs(tau) / c.limits)))
        return out

    def within(
        self, points: NDArray[np.float64], com: NDArray[np.float64], alpha: NDArray[np.float64], margin: float
    ) -> bool:
        """Whether every torque of ``alpha`` at ``com`` is within its limit tightened by ``margin``."""
        return max(self.ratios(points, com, alpha), default=0.0) <= 1.0 - margin + 1e-12

    def alpha_step(
        self,
        points: NDArray[np.float64],
        com: NDArray[np.float64],
        demand: NDArray[np.float64],
        mask: NDArray[np.bool_],
        bounds: tuple[NDArray[np.float64], NDArray[np.float64]],
        alpha: NDArray[np.float64],
        margin: float,
        method: str,
    ) -> NDArray[np.float64]:
        """``alpha`` (the unlimited step's answer, ``(K, n)``) with every row it takes past a tightened limit
        replaced by its limited QP's answer on the usable points ``mask``, within ``bounds`` (lo, hi)."""
        ratios = self.ratios(points, com, alpha)
        over = [i for i, ratio in enumerate(ratios) if ratio > 1.0 - margin]
        if not over:
            return alpha
        low, high = bounds
        samples = []
        for i in over:
            c, columns = self.constraints[i], np.flatnonzero(mask[i])
            torque = c.coefficients(points[i], self.members[i], com[i])[:, columns]
            samples.append(
                LimitedSample(
                    (points[i, columns] - com[i]).T,
                    demand[i],
                    torque,
                    c.limits * (1.0 - margin),
                    low[i, columns],
                    high[i, columns],
                )
            )
        out = alpha.copy()
        for i, found in zip(over, limited_multipliers(samples, method), strict=True):
            out[i] = 0.0
            out[i, np.flatnonzero(mask[i])] = found
        return out

    def com_rows(
        self, points: NDArray[np.float64], alpha: NDArray[np.float64], margin: float, last: int
    ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
        """The CoM step's rows a . x_i <= b on the free samples 1..``last`` for fixed ``alpha``: samples,
        unit normals and bounds [m] (two rows per joint whose contact carries force)."""
        samples, normals, bounds = [], [], []
        for i in range(1, min(last, len(self.constraints) - 1) + 1):
            c = self.constraints[i]
            if not c.num_rows:
                continue
            a, b = c.com_rows(points[i], self.members[i], alpha[i])
            size = np.linalg.norm(a, axis=1)
            keep = size > 0
            a, b, size, limit = a[keep], b[keep], size[keep], c.limits[keep] * (1.0 - margin)
            unit = a / size[:, None]
            samples.append(np.full(2 * len(a), i, dtype=np.int64))
            normals.append(np.vstack([unit, -unit]))
            bounds.append(np.concatenate([(limit + b) / size, (limit - b) / size]))
        if not samples:
            return np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0)
        return np.concatenate(samples), np.vstack(normals), np.concatenate(bounds)
