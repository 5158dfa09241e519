"""Linear limits on the CoM of each sample, as data: what the planners' ``com_limits`` option takes.

A robot's kinematic limits (:func:`baloco.robot.limits.com_constraints`) are ``A_i x_i <= b_i`` on the
world-frame CoM ``x_i`` of every sample t_0..t_K. The planners enforce them without knowing where they come
from: this module only holds the rows, so that the methods never import the robot layer.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..exceptions import OptionError
from .torque_limits import TorqueLimits


@dataclass(frozen=True)
class ComConstraint:
    """Linear constraints ``A x <= b`` on the world-frame CoM ``x`` [m] at one sample (zero rows when none apply).

    Attributes:
        A: Row normals ``(r, 3)``.
        b: Bounds ``(r,)`` [m when the rows are unit normals], with every anchor phase at the scenario's
            position (a region phase at its default, :attr:`~baloco.model.Scenario.positions`).
        anchors: Per row, the contact phase ``(contact, listed phase index)`` the row moves with, ``None``
            for a row fixed in the world; empty (the default) for no anchors at all. A row anchored to a
            phase at p reads a . (x - p) <= b - a . p_0, p_0 the position ``b`` was built with, so that a
            planner that moves the phase by d shifts its bound by a . d.
    """

    A: NDArray[np.float64]
    b: NDArray[np.float64]
    anchors: tuple[tuple[str, int] | None, ...] = ()

    def __post_init__(self) -> None:
        A, b = np.asarray(self.A, dtype=float), np.asarray(self.b, dtype=float)
        if A.ndim != 2 or A.shape[1] != 3 or b.shape != (A.shape[0],):
            raise OptionError("com_limits", f"expected rows A (r, 3) and bounds b (r,), got {A.shape} and {b.shape}")
        if not (np.isfinite(A).all() and np.isfinite(b).all()):
            raise OptionError("com_limits", "expected finite rows and bounds")
        anchors = tuple(self.anchors)
        if anchors and len(anchors) != len(b):
            raise OptionError("com_limits", f"expected no anchors or one per row ({len(b)}), got {len(anchors)}")
        if not all(
            a is None
            or (isinstance(a, tuple | list) and len(a) == 2 and isinstance(a[0], str) and isinstance(a[1], int))
            for a in anchors
        ):
            raise OptionError("com_limits", "expected each anchor to be None or a (contact name, phase index) pair")
        object.__setattr__(self, "anchors", tuple(None if a is None else (a[0], a[1]) for a in anchors))
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "b", b)


@dataclass(frozen=True)
class ComLimits:
    """``A_i x_i <= b_i`` on the CoM of every sample t_0..t_K.

    Attributes:
        samples: One :class:`ComConstraint` per sample, in time order.
        source: What the rows stand for, for messages (e.g. ``"romeo"``).
        torques: The torque limits of the joints nearest the contacts (:class:`~baloco.model.TorqueLimits`),
            which the methods plan within and the verdict judges, ``None`` for none.
    """

    samples: tuple[ComConstraint, ...]
    source: str = ""
    torques: TorqueLimits | None = None

    @classmethod
    def of(
        cls, constraints: Sequence[ComConstraint], source: str = "", torques: TorqueLimits | None = None
    ) -> ComLimits:
        """The limits of a per-sample sequence of constraints (and torque limits)."""
        return cls(tuple(constraints), source, torques)

    def without_torques(self) -> ComLimits:
        """These CoM limits alone."""
        return ComLimits(self.samples, self.source)

    @property
    def num_samples(self) -> int:
        """K + 1."""
        return len(self.samples)

    def stacked(
        self, first: int = 0, last: int | None = None
    ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
        """The rows of samples ``first`` to ``last`` (inclusive; default the last sample) as one stack.

        Returns:
            The sample of each row ``(m,)``, the normals ``(m, 3)`` and the bounds ``(m,)``.
        """
        end = self.num_samples - 1 if last is None else last
        chosen = range(first, end + 1)
        counts = [len(self.samples[i].b) for i in chosen]
        samples = np.repeat(np.arange(first, end + 1, dtype=np.int64), counts)
        if not samples.size:
            return samples, np.zeros((0, 3)), np.zeros(0)
        normals = np.vstack([self.samples[i].A for i in chosen])
        bounds = np.concatenate([self.samples[i].b for i in chosen])
        return samples, normals, bounds

    def stacked_anchors(self, first: int = 0, last: int | None = None) -> tuple[tuple[str, int] | None, ...]:
        """The anchor of each row of :meth:`stacked` (same arguments), ``None`` for an unanchored row."""
        end = self.num_samples - 1 if last is None else last
        return tuple(anchor for c in self.samples[first : end + 1] for anchor in (c.anchors or (None,) * len(c.b)))

    def moved(self, displacements: Mapping[tuple[str, int], NDArray[np.float64]]) -> ComLimits:
        """These limits with each contact phase ``(contact, listed phase index)`` of ``displacements`` moved by
        its displacement d [m]: the bound of every row anchored to it grows by a . d (the others unchanged)."""
        if not displacements:
            return self
        torques = None if self.torques is None else self.torques.moved(displacements)
        moved = []
        for c in self.samples:
            shifts = [None if a is None else displacements.get(a) for a in c.anchors]
            if not any(d is not None for d in shifts):
                moved.append(c)
                continue
            d = np.array([np.zeros(3) if v is None else v for v in shifts], dtype=float)
            moved.append(ComConstraint(c.A, c.b + np.einsum("rd,rd->r", c.A, d), c.anchors))
        return ComLimits(tuple(moved), self.source, torques)

    def excess(self, com: NDArray[np.float64]) -> NDArray[np.float64]:
        """Per sample, the largest ``A_i x_i - b_i`` of CoM positions ``com`` ``(K+1, 3)``, 0 where inside [m]."""
        return np.array(
            [max(0.0, float(np.max(c.A @ x - c.b, initial=0.0))) for c, x in zip(self.samples, com, strict=True)]
        )

    def check_samples(self, num_samples: int) -> None:
        """Raise OptionError unless there is one constraint per sample of a grid of ``num_samples``."""
        if self.num_samples != num_samples:
            raise OptionError(
                "com_limits", f"expected one constraint per sample ({num_samples}), got {self.num_samples}"
            )
        if self.torques is not None:
            self.torques.check_samples(num_samples)


def check_com_limits(value: object) -> None:
    """Raise OptionError unless ``value`` is a :class:`ComLimits` or ``None`` (the ``com_limits`` option)."""
    if value is not None and not isinstance(value, ComLimits):
        raise OptionError("com_limits", f"expected baloco.model.ComLimits or None, got {type(value).__name__}")
