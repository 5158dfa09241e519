"""What the independent check says about a plan: its :class:`Verdict`.

The ``status``, ``balance``, ``task`` and ``terminal`` keys of
``baloco-trajectory/1`` (see ``docs/formats.md``): whether every sample is
balanced, whether the plan does what the scenario asks, and a stopping
continuation that proves its final state can be brought to rest.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import TrajectoryFormatError

REST_SPEED = 1e-3  # [m/s] largest speed of a state counted as at rest (trajectory contract)


class Status(str, Enum):
    """Whether the independent check found every sample dynamically balanced."""

    BALANCED = "balanced"
    NOT_BALANCED = "not_balanced"


@dataclass(frozen=True)
class Task:
    """Whether a plan does the scenario's task.

    Attributes:
        done: Every sample balanced, boundary conditions and bounds met, the
            method did not fail, and the final state is capturable.
        reasons: One sentence per condition that fails, with its times.
        warnings: Contacts no CoM position of the plan can use, naming the contact and phase.
    """

    done: bool
    reasons: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The ``task`` block (``warnings`` is an optional key of baloco's)."""
        data: dict[str, Any] = {"done": self.done, "reasons": list(self.reasons)}
        if self.warnings:
            data["warnings"] = list(self.warnings)
        return data

    @classmethod
    def from_dict(cls, data: Any, source: str) -> Task:
        """Read a ``task`` block.

        Raises:
            TrajectoryFormatError: naming ``source`` and the key.
        """
        if not isinstance(data, Mapping) or not isinstance(data.get("done"), bool):
            raise TrajectoryFormatError(source, "task.done", "expected true or false")
        reasons = data.get("reasons", [])
        if not isinstance(reasons, list) or not all(isinstance(r, str) for r in reasons):
            raise TrajectoryFormatError(source, "task.reasons", "expected a list of strings")
        warnings = data.get("warnings", [])
        if not isinstance(warnings, list) or not all(isinstance(w, str) for w in warnings):
            raise TrajectoryFormatError(source, "task.warnings", "expected a list of strings")
        return cls(bool(data["done"]), tuple(reasons), tuple(warnings))


@dataclass(frozen=True)
class StopRows:
    """A stopping continuation: samples from the plan's last state to rest.

    Attributes:
        t: Sample times [s], starting at the plan's last time, ``(n,)``.
        com: CoM positions [m], ``(n, 3)``.
        com_velocity: CoM velocities [m/s], ``(n, 3)``.
        com_acceleration: CoM accelerations [m/s^2], ``(n, 3)``; the last row is
            the state at rest (zero), judged as static balance.
    """

    t: NDArray[np.float64]
    com: NDArray[np.float64]
    com_velocity: NDArray[np.float64]
    com_acceleration: NDArray[np.float64]

    @property
    def travel(self) -> float:
        """Length of the CoM's path from the first to the last position [m]."""
        return float(np.sum(np.linalg.norm(np.diff(self.com, axis=0), axis=1)))

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.t[-1] - self.t[0])

    def to_dict(self) -> dict[str, Any]:
        """The ``terminal.stop`` block."""
        return {
            "t": self.t.tolist(),
            "com": self.com.tolist(),
            "com_velocity": self.com_velocity.tolist(),
            "com_acceleration": self.com_acceleration.tolist(),
        }

    @classmethod
    def from_dict(cls, data: Any, source: str) -> StopRows:
        """Read a ``terminal.stop`` block.

        Raises:
            TrajectoryFormatError: naming ``source`` and the key.
        """
        if not isinstance(data, Mapping):
            raise TrajectoryFormatError(source, "terminal.stop", "expected a mapping or null")
        t = _finite(data.get("t"), source, "terminal.stop.t", (-1,))
        n = len(t)
        if n < 1:
            raise TrajectoryFormatError(source, "terminal.stop.t", "expected at least one sample")
        rows = [_finite(data.get(key), source, f"terminal.stop.{key}", (n, 3)) for key in _ROW_KEYS]
        return cls(t, rows[0], rows[1], rows[2])


_ROW_KEYS = ("com", "com_velocity", "com_acceleration")


@dataclass(frozen=True)
class Terminal:
    """Whether the final state can be brought to rest on the last sample's contacts.

    Attributes:
        capturable: A stopping continuation exists and passed the check.
        stop: The continuation (the certificate), ``None`` when not capturable.
        reason: Why no continuation was found, else ``""``.
    """

    capturable: bool
    stop: StopRows | None
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The ``terminal`` block (``travel`` [m] and ``reason`` are optional keys of baloco's)."""
        data: dict[str, Any] = {
            "capturable": self.capturable,
            "stop": None if self.stop is None else self.stop.to_dict(),
        }
        if self.stop is not None:
            data["travel"] = self.stop.travel
        if self.reason:
            data["reason"] = self.reason
        return data

    @classmethod
    def from_dict(cls, data: Any, source: str) -> Terminal:
        """Read a ``terminal`` block.

        Raises:
            TrajectoryFormatError: naming ``source`` and the key.
        """
        if not isinstance(data, Mapping) or not isinstance(data.get("capturable"), bool):
            raise TrajectoryFormatError(source, "terminal.capturable", "expected true or false")
        raw = data.get("stop")
        stop = None if raw is None else StopRows.from_dict(raw, source)
        if data["capturable"] and stop is None:
            raise TrajectoryFormatError(source, "terminal.stop", "expected the stopping continuation when capturable")
        return cls(bool(data["capturable"]), stop, str(data.get("reason", "")))


def _finite(value: Any, source: str, key: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """``value`` as a finite float array of ``shape`` (-1: any length)."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryFormatError(source, key, f"expected numbers of shape {_shape(shape)}") from None
    if array.ndim != len(shape) or any(want not in (-1, got) for want, got in zip(shape, array.shape, strict=True)):
        raise TrajectoryFormatError(source, key, f"expected numbers of shape {_shape(shape)}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise TrajectoryFormatError(source, key, "expected finite numbers (no NaN or Infinity)")
    return array


def _shape(shape: tuple[int, ...]) -> str:
    return "(" + ", ".join("n" if s == -1 else str(s) for s in shape) + ")"


@dataclass(frozen=True)
class BalanceMargins:
    """The balance margin a plan achieves at each acceleration row (the file's ``balance_margin``).

    Attributes:
        cop: The smallest centre-of-pressure margin of the row's loaded rectangles: the distance of each
            one's centre of pressure inside it as a fraction of its half-size (the smaller of length and
            width), negative when outside; NaN where no rectangle carries a load ``(rows,)``.
        friction_angle: The smallest angle [rad] by which a loaded contact's force lies inside its friction
            cone (atan(mu) minus its angle to the normal), negative when outside; NaN where no loaded contact
            has a cone ``(rows,)``.
    """

    cop: NDArray[np.float64]
    friction_angle: NDArray[np.float64]

    @property
    def smallest_cop(self) -> float | None:
        """The smallest centre-of-pressure margin over the rows, ``None`` when no row has one."""
        return _smallest(self.cop)

    @property
    def smallest_friction_angle(self) -> float | None:
        """The smallest friction-cone margin [rad] over the rows, ``None`` when no row has one."""
        return _smallest(self.friction_angle)

    def to_dict(self) -> dict[str, Any]:
        """The ``balance_margin`` block: ``{"cop": [...], "friction_angle": [...]}``, null where none."""
        return {key: [None if math.isnan(v) else float(v) for v in getattr(self, key)] for key in _MARGIN_KEYS}

    @classmethod
    def from_dict(cls, data: Any, rows: int, source: str) -> BalanceMargins:
        """Read a ``balance_margin`` block of ``rows`` acceleration rows.

        Raises:
            TrajectoryFormatError: naming ``source`` and the key.
        """
        if not isinstance(data, Mapping):
            raise TrajectoryFormatError(
                source, "balance_margin", "expected a mapping {cop: [...], friction_angle: [...]}"
            )
        columns = []
        for key in _MARGIN_KEYS:
            values = data.get(key)
            if not isinstance(values, list) or len(values) != rows or not all(map(_number_or_null, values)):
                raise TrajectoryFormatError(
                    source, f"balance_margin.{key}", f"expected {rows} numbers or nulls, one per acceleration row"
                )
            columns.append(np.array([math.nan if v is None else float(v) for v in values]))
        return cls(columns[0], columns[1])


_MARGIN_KEYS = ("cop", "friction_angle")


def _number_or_null(value: Any) -> bool:
    return value is None or (isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value))


def _smallest(values: NDArray[np.float64]) -> float | None:
    known = values[~np.isnan(values)]
    return float(known.min()) if len(known) else None


@dataclass(frozen=True)
class Verdict:
    """The independent check's judgement of a plan, set as a whole by :func:`baloco.balance.judge`.

    A plan not judged yet carries the default: not balanced, no residual, no task verdict.

    Attributes:
        status: Whether every acceleration row passed the balance check.
        max_residual: Largest balance residual found by the check [N] (NaN before it ran).
        unbalanced_times: Times of the samples that fail the check [s].
        residuals: The check's residual of each acceleration row [N], ``None`` before it ran.
        task: Whether the plan does the scenario's task, and why not (``None`` before it was judged).
        terminal: Capturability of the final state, with its certificate (``None`` when not searched).
        margins: The balance margin achieved at each row (``None`` before the check ran).
    """

    status: Status = Status.NOT_BALANCED
    max_residual: float = math.nan
    unbalanced_times: tuple[float, ...] = ()
    residuals: NDArray[np.float64] | None = None
    task: Task | None = None
    terminal: Terminal | None = None
    margins: BalanceMargins | None = None

    @property
    def is_balanced(self) -> bool:
        """Whether the independent check passed."""
        return self.status is Status.BALANCED
