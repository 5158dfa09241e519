"""Torque limits of the joints nearest each contact, as data: what a plan's contact forces may ask of a robot's
ankles and wrists, to first order.

A plan's force at contact point c_k is alpha_k (x - c_k): it lies on the line through the CoM x. About a point
p of a joint's axis e, the moment of a contact's forces on the robot is

    tau = sum_k alpha_k (c_k - p) x (x - c_k) = sum_k alpha_k (c_k - p) x (x - p),

and, with no mass nor inertia of the foot (or hand) beyond the joint, the joint must supply e . tau. The limit
``|e . tau| <= L`` is linear in the multipliers for a fixed CoM and linear in the CoM for fixed multipliers
(:meth:`TorqueConstraint.coefficients`, :meth:`TorqueConstraint.com_rows`). The rows are world-frame data per
sample, built by the robot layer (:func:`baloco.robot.torques.torque_limits`) from the URDF's effort limits at
the robot's nominal posture, so that the methods and the verdict never import the robot layer.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..exceptions import OptionError
from .contacts import ContactSet


@dataclass(frozen=True)
class TorqueConstraint:
    """The joint-axis rows of one sample (zero rows when no limited contact is active).

    Attributes:
        contacts: The contact of each row (its points are the contact set's points of that name).
        joints: The joint of each row (the URDF's name, for messages).
        points: A point of each joint's axis, world frame ``(r, 3)`` [m].
        axes: The unit axis of each row, world frame ``(r, 3)``.
        limits: The effort limit of each row ``(r,)`` [N m].
        anchors: Per row, the contact phase ``(contact, listed phase index)`` its point moves with (empty: none).
    """

    contacts: tuple[str, ...]
    joints: tuple[str, ...]
    points: NDArray[np.float64]
    axes: NDArray[np.float64]
    limits: NDArray[np.float64]
    anchors: tuple[tuple[str, int] | None, ...] = ()

    def __post_init__(self) -> None:
        points, axes = np.asarray(self.points, dtype=float).reshape(-1, 3), np.asarray(self.axes, dtype=float)
        limits = np.asarray(self.limits, dtype=float).reshape(-1)
        r = len(limits)
        if axes.shape != (r, 3) or points.shape != (r, 3) or len(self.contacts) != r or len(self.joints) != r:
            raise OptionError(
                "torque_limits", f"expected r contacts, joints, points (r, 3), axes (r, 3) and limits (r,), got r={r}"
            )
        if not (np.isfinite(points).all() and np.isfinite(axes).all() and np.all(limits > 0)):
            raise OptionError("torque_limits", "expected finite points and axes and positive limits")
        if self.anchors and len(self.anchors) != r:
            raise OptionError("torque_limits", f"expected no anchors or one per row ({r})")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "axes", axes)
        object.__setattr__(self, "limits", limits)

    @property
    def num_rows(self) -> int:
        """r."""
        return len(self.limits)

    def members(self, contacts: ContactSet) -> NDArray[np.bool_]:
        """Which of ``contacts``' points each row's contact owns ``(r, n)``."""
        names = np.array(contacts.names, dtype=object)
        return np.array([names == c for c in self.contacts], dtype=bool).reshape(self.num_rows, contacts.size)

    def coefficients(
        self, points: NDArray[np.float64], members: NDArray[np.bool_], com: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """T ``(r, n)`` with e_r . tau_r = T alpha for the contact ``points`` ``(n, 3)`` and CoM ``com``:
        T[r, k] = e_r . ((c_k - p_r) x (x - p_r)) on the row's own points, 0 elsewhere."""
        arm = points[None, :, :] - self.points[:, None, :]
        lever = np.cross(arm, (com - self.points)[:, None, :])
        return np.asarray(np.einsum("rd,rkd->rk", self.axes, lever) * members)

    def com_rows(
        self, points: NDArray[np.float64], members: NDArray[np.bool_], alpha: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(a, b)`` with e_r . tau_r = a_r . x - b_r for fixed multipliers ``alpha`` ``(n,)``: with
        m_r = sum_k alpha_k (c_k - p_r) over the row's points, a_r = e_r x m_r and b_r = a_r . p_r."""
        weights = members * alpha[None, :]
        m = weights @ points - weights.sum(axis=1)[:, None] * self.points
        a = np.cross(self.axes, m)
        return a, np.einsum("rd,rd->r", a, self.points)

    def torques(
        self, contacts: ContactSet, com: NDArray[np.float64], alpha: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """e_r . tau_r of every row for multipliers ``alpha`` on ``contacts`` at CoM ``com`` ``(r,)`` [N m]."""
        if not self.num_rows:
            return np.zeros(0)
        return self.coefficients(contacts.points, self.members(contacts), com) @ alpha

    def moved(self, displacements: Mapping[tuple[str, int], NDArray[np.float64]]) -> TorqueConstraint:
        """These rows with the point of every row anchored to a moved contact phase moved by its displacement."""
        shifts = [None if a is None else displacements.get(a) for a in self.anchors]
        if not any(d is not None for d in shifts):
            return self
        d = np.array([np.zeros(3) if v is None else v for v in shifts], dtype=float)
        return TorqueConstraint(self.contacts, self.joints, self.points + d, self.axes, self.limits, self.anchors)


NO_TORQUES = TorqueConstraint((), (), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))


@dataclass(frozen=True)
class TorqueLimits:
    """The joint-axis rows of every sample t_0..t_K (:class:`TorqueConstraint`).

    Attributes:
        samples: One constraint per sample, in time order.
        source: What the rows stand for, for messages (e.g. ``"romeo"``).
    """

    samples: tuple[TorqueConstraint, ...]
    source: str = ""

    @classmethod
    def of(cls, constraints: Sequence[TorqueConstraint], source: str = "") -> TorqueLimits:
        """The limits of a per-sample sequence of constraints."""
        return cls(tuple(constraints), source)

    @property
    def num_samples(self) -> int:
        """K + 1."""
        return len(self.samples)

    @property
    def any(self) -> bool:
        """Whether some sample has a row."""
        return any(c.num_rows for c in self.samples)

    def moved(self, displacements: Mapping[tuple[str, int], NDArray[np.float64]]) -> TorqueLimits:
        """These limits with the rows anchored to each moved contact phase moved with it."""
        if not displacements:
            return self
        return TorqueLimits(tuple(c.moved(displacements) for c in self.samples), self.source)

    def check_samples(self, num_samples: int) -> None:
        """Raise OptionError unless there is one constraint per sample of a grid of ``num_samples``."""
        if self.num_samples != num_samples:
            raise OptionError(
                "torque_limits", f"expected one constraint per sample ({num_samples}), got {self.num_samples}"
            )
