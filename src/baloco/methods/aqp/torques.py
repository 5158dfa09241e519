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

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ...model import ContactSet, TorqueConstraint, TorqueLimits
from ..torques import LimitedSample, limited_multipliers


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Cross products along the last axis (numpy's np.cross costs more than the arithmetic on small arrays)."""
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


@dataclass(frozen=True)
class AqpTorques:
    """The torque rows of every acceleration row i = 0..K-1, stacked, with the padded points each owns.

    Attributes:
        constraints: Row i's :class:`~baloco.model.TorqueConstraint`.
        sample: The acceleration row of each stacked torque row ``(R,)``.
        points: Its joint's point ``(R, 3)`` [m]; ``axes`` its axis ``(R, 3)``; ``limits`` its limit ``(R,)``.
        members: Its contact's points among the row's padded points ``(R, n)``.
    """

    constraints: tuple[TorqueConstraint, ...]
    sample: NDArray[np.intp]
    points: NDArray[np.float64]
    axes: NDArray[np.float64]
    limits: NDArray[np.float64]
    members: NDArray[np.bool_]

    @classmethod
    def of(cls, limits: TorqueLimits, sets: tuple[ContactSet, ...], width: int) -> AqpTorques:
        """The rows of ``limits`` on the acceleration rows of contact ``sets``, padded to ``width`` points."""
        chosen = limits.samples[: len(sets)]
        members = []
        for constraint, contacts in zip(chosen, sets, strict=True):
            own = np.zeros((constraint.num_rows, width), dtype=bool)
            own[:, : contacts.size] = constraint.members(contacts)
            members.append(own)
        sample = np.repeat(np.arange(len(chosen), dtype=np.intp), [c.num_rows for c in chosen])
        return cls(
            chosen,
            sample,
            np.vstack([c.points for c in chosen]),
            np.vstack([c.axes for c in chosen]),
            np.concatenate([c.limits for c in chosen]),
            np.vstack(members),
        )

    def owners(self, owner: NDArray[np.intp]) -> NDArray[np.intp]:
        """The region phase of each stacked row, from ``owner`` (the region phase of each padded point,
        ``(K, n)``, -1 for none): its contact's points all move with the same phase."""
        first = np.argmax(self.members, axis=1)
        return np.asarray(owner[self.sample, first], dtype=np.intp)

    def at(self, points: NDArray[np.float64]) -> AqpTorques:
        """These rows with their joints' points at ``points`` ``(R, 3)`` (moved with their region phases)."""
        return replace(self, points=points)

    def coefficients(self, points: NDArray[np.float64], com: NDArray[np.float64]) -> NDArray[np.float64]:
        """T ``(R, n)`` of every stacked row: e . ((c_k - p) x (x_i - p)) on its contact's points, 0 elsewhere."""
        arm = points[self.sample] - self.points[:, None, :]
        lever = _cross(arm, (com[self.sample] - self.points)[:, None, :])
        return np.asarray(np.einsum("rd,rkd->rk", self.axes, lever) * self.members)

    def ratios(self, points: NDArray[np.float64], com: NDArray[np.float64], alpha: NDArray[np.float64]) -> list[float]:
        """Per row i, the largest |e . tau| / L of multipliers ``alpha`` ``(K, n)`` at CoM ``com`` (0 for none)."""
        tau = np.einsum("rk,rk->r", self.coefficients(points, com), alpha[self.sample])
        out = np.zeros(len(self.constraints))
        np.maximum.at(out, self.sample, np.abs(tau) / self.limits)
        return [float(v) for v in out]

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
        coefficients = self.coefficients(points, com)
        samples = []
        for i in over:
            mine, columns = self.sample == i, np.flatnonzero(mask[i])
            samples.append(
                LimitedSample(
                    (points[i, columns] - com[i]).T,
                    demand[i],
                    coefficients[mine][:, columns],
                    self.limits[mine] * (1.0 - margin),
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
    ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]:
        """The CoM step's rows a . x_i <= b on the free samples 1..``last`` for fixed ``alpha``: samples,
        unit normals, bounds [m] and the stacked row of each (two rows per joint whose contact carries force). With
        m = sum_k alpha_k (c_k - p) over the joint's contact, e . tau = a . x_i - a . p for a = e x m."""
        free = (self.sample >= 1) & (self.sample <= last)
        index = np.flatnonzero(free)
        sample, p = self.sample[free], self.points[free]
        weights = self.members[free] * alpha[sample]
        m = np.einsum("rk,rkd->rd", weights, points[sample]) - weights.sum(axis=1)[:, None] * p
        a = _cross(self.axes[free], m)
        size = np.linalg.norm(a, axis=1)
        keep = size > 0
        a, size, sample, index = a[keep], size[keep], sample[keep].astype(np.int64), index[keep]
        b = np.einsum("rd,rd->r", a, p[keep])
        limit = self.limits[free][keep] * (1.0 - margin)
        unit = a / size[:, None]
        return (
            np.concatenate([sample, sample]),
            np.vstack([unit, -unit]),
            np.concatenate([(limit + b) / size, (limit - b) / size]),
            np.concatenate([index, index]),
        )
