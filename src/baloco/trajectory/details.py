"""Typed method- and controller-specific parts of a trajectory file.

A jerk plan (``fppsca``) writes :class:`JerkPlanDetails` as top-level keys;
a closed-loop run writes :class:`ClosedLoopDetails` as the ``closed_loop``
block. Both read back from the same keys (see docs/formats.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..exceptions import TrajectoryFormatError


def finite_or_none(value: float) -> float | None:
    """``value`` as a float, ``None`` (JSON ``null``) when it is not finite."""
    return float(value) if math.isfinite(value) else None


def nan_if_none(value: Any) -> float:
    """The float of a JSON number, NaN for ``null``."""
    return math.nan if value is None else float(value)


def jsonable(value: Any) -> Any:
    """``value`` with arrays as lists, non-finite floats as ``None`` and enums as their values."""
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, float | np.floating):
        return finite_or_none(float(value))
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, Enum):
        return value.value
    return value


def _require(data: Mapping[str, Any], key: str, source: str, where: str, expected: str) -> Any:
    if key not in data:
        raise TrajectoryFormatError(source, f"{where}{key}", f"required: {expected}")
    return data[key]


def _rows(value: Any, source: str, key: str, width: int | None = 3) -> NDArray[np.float64]:
    try:
        array = np.array([nan_if_none(v) for v in np.ravel(np.array(value, dtype=object))], dtype=float)
        return array.reshape(-1, width) if width is not None else array
    except (TypeError, ValueError):
        shape = f"rows of {width} numbers" if width is not None else "a list of numbers"
        raise TrajectoryFormatError(source, key, f"expected {shape}") from None


@dataclass(frozen=True)
class Push:
    """An external push: an impulse applied instantaneously.

    Attributes:
        time: When it acts [s].
        impulse: Impulse [N s], world frame; the CoM velocity jumps by impulse / M_true.
    """

    time: float
    impulse: NDArray[np.float64]

    def to_dict(self) -> dict[str, object]:
        """``{"time": t, "impulse": [ix, iy, iz]}``."""
        return {"time": float(self.time), "impulse": [float(v) for v in self.impulse]}

    @classmethod
    def from_dict(cls, data: Any, source: str = "<memory>", key: str = "pushes") -> Push:
        """Read ``{"time": t, "impulse": [ix, iy, iz]}``.

        Raises:
            TrajectoryFormatError: naming ``source`` and ``key``.
        """
        if not isinstance(data, Mapping) or "time" not in data or "impulse" not in data:
            raise TrajectoryFormatError(source, key, 'expected {"time": t, "impulse": [ix, iy, iz]}')
        return cls(float(data["time"]), _rows(data["impulse"], source, f"{key}.impulse", None))


@dataclass(frozen=True)
class RowMultipliers:
    """The Lagrange multipliers of a jerk plan's last convex subproblem, one per constraint row.

    Each row is named by ``keys`` ``(m, 3)``: its family (which kind of
    constraint), its sample and its place among that family's rows of that
    sample, so that another subproblem's rows (another layout, a later
    window) can find theirs. Kept in memory only (never written to a file):
    the next control period's solve starts its interior-point method from
    them (a :class:`~baloco.methods.warm.WarmStart`'s ``dual_start``).
    """

    keys: NDArray[np.integer[Any]]
    values: NDArray[np.float64]

    def shifted(self, samples: int) -> RowMultipliers:
        """The same multipliers for a window starting ``samples`` later (rows before its start dropped)."""
        keys = self.keys.copy()
        keys[:, 1] -= samples
        kept = keys[:, 1] >= 0
        return RowMultipliers(keys[kept], self.values[kept].copy())


@dataclass(frozen=True)
class JerkPlanDetails:
    """What a jerk plan (``fppsca``) adds to its trajectory, as top-level file keys.

    Attributes:
        com_jerk: Jerk held over each interval ``(K, 3)`` [m/s^3].
        reference: Reference CoM x_r(t_i) ``(K+1, 3)`` [m].
        slacks: Largest facet slack of each sample ``(K+1,)``, in the
            constraint's scale (a fraction of |g| with ``scaling='facet'``).
        objective: J2 of the plan.
        facets: Facet construction used (``hull`` or ``paper``).
        facet_counts: Facet slots of each sample in the last subproblem ``(K+1,)``.
        initial_guess: Which first iterate (``reference``, ``tracking``, ``zero``, ``aqp`` or ``array``).
        solver_builds: How many times the subproblem's sparsity was built.
        multipliers: The last subproblem's multipliers (:class:`RowMultipliers`;
            in memory only, ``None`` when read from a file or not available).
    """

    com_jerk: NDArray[np.float64]
    reference: NDArray[np.float64]
    slacks: NDArray[np.float64]
    objective: float
    facets: str
    facet_counts: NDArray[np.int64]
    initial_guess: str
    solver_builds: int
    multipliers: RowMultipliers | None = field(default=None, compare=False, repr=False)

    KEYS: ClassVar[tuple[str, ...]] = (
        "com_jerk",
        "reference",
        "slacks",
        "objective",
        "facets",
        "facet_counts",
        "initial_guess",
        "solver_builds",
    )

    def to_dict(self) -> dict[str, Any]:
        """The top-level keys it writes, in file order."""
        return {key: jsonable(getattr(self, key)) for key in self.KEYS}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "<memory>") -> JerkPlanDetails:
        """Read the keys of a file that has ``com_jerk``.

        Raises:
            TrajectoryFormatError: when one of its keys is missing or malformed.
        """
        need = {key: _require(data, key, source, "", "written with com_jerk by a jerk plan") for key in cls.KEYS}
        return cls(
            com_jerk=_rows(need["com_jerk"], source, "com_jerk"),
            reference=_rows(need["reference"], source, "reference"),
            slacks=_rows(need["slacks"], source, "slacks", None),
            objective=nan_if_none(need["objective"]),
            facets=str(need["facets"]),
            facet_counts=np.array(need["facet_counts"], dtype=np.int64).reshape(-1),
            initial_guess=str(need["initial_guess"]),
            solver_builds=int(need["solver_builds"]),
        )


@dataclass(frozen=True)
class ClosedLoopDetails:
    """The ``closed_loop`` block of a closed-loop (or replayed) run: one entry per simulated period.

    Attributes:
        method: Planning method, or ``open-loop:METHOD`` for a replayed plan.
        horizon: Window length [s].
        control_period: Control period [s].
        periods: Number of periods simulated.
        warm_start: Whether windows were warm-started.
        fell: Whether the robot fell.
        fall_time: When it fell [s], ``None`` if it did not.
        fall_reason: Which fall condition, else ``""``.
        solve_seconds: Wall time of each period's solve [s].
        subproblems: Convex subproblems of each period.
        plan_balanced: Whether each period's plan passed the check (``None``: no plan).
        commanded_acceleration: a_cmd at the start of each period ``(periods, 3)`` [m/s^2].
        realized_acceleration: Mean acceleration from gravity and contacts ``(periods, 3)`` [m/s^2].
        shortfall: Largest |a_cmd - a_real| over each period's fine steps [m/s^2].
        true_com: The plant's CoM at the control samples ``(periods + 1, 3)`` [m].
        true_velocity: Its velocity there ``(periods + 1, 3)`` [m/s].
        pushes: The pushes applied.
        mass_error: Relative mass error of the plant.
        noise: Measurement noise [m].
        seed: Seed of the noise.
        row_position_offset: Largest lead of the position rows over the true CoM [m], when written.
    """

    method: str
    horizon: float
    control_period: float
    periods: int
    warm_start: bool
    fell: bool
    fall_time: float | None
    fall_reason: str
    solve_seconds: NDArray[np.float64]
    subproblems: NDArray[np.int64]
    plan_balanced: tuple[bool | None, ...]
    commanded_acceleration: NDArray[np.float64]
    realized_acceleration: NDArray[np.float64]
    shortfall: NDArray[np.float64]
    true_com: NDArray[np.float64]
    true_velocity: NDArray[np.float64]
    pushes: tuple[Push, ...]
    mass_error: float
    noise: float
    seed: int
    row_position_offset: float | None = None

    _SCALARS: ClassVar[tuple[str, ...]] = (
        "method",
        "horizon",
        "control_period",
        "periods",
        "warm_start",
        "fell",
        "fall_time",
        "fall_reason",
    )
    _SERIES: ClassVar[tuple[str, ...]] = (
        "solve_seconds",
        "subproblems",
        "plan_balanced",
        "commanded_acceleration",
        "realized_acceleration",
    )
    _STATE: ClassVar[tuple[str, ...]] = ("shortfall", "true_com", "true_velocity")

    def to_dict(self) -> dict[str, Any]:
        """The ``closed_loop`` block, in file order."""
        block = {key: jsonable(getattr(self, key)) for key in self._SCALARS + self._SERIES + self._STATE}
        block["pushes"] = [push.to_dict() for push in self.pushes]
        block.update(mass_error=jsonable(self.mass_error), noise=jsonable(self.noise), seed=self.seed)
        if self.row_position_offset is not None:
            block["row_position_offset"] = jsonable(self.row_position_offset)
        return block

    @classmethod
    def from_dict(cls, data: Any, source: str = "<memory>") -> ClosedLoopDetails:
        """Read a ``closed_loop`` block.

        Raises:
            TrajectoryFormatError: naming ``closed_loop.KEY`` when a key is missing or malformed.
        """
        if not isinstance(data, Mapping):
            raise TrajectoryFormatError(source, "closed_loop", "expected an object")
        keys = cls._SCALARS + cls._SERIES + cls._STATE + ("pushes", "mass_error", "noise", "seed")
        need = {key: _require(data, key, source, "closed_loop.", "part of the closed-loop block") for key in keys}
        pushes = need["pushes"] if isinstance(need["pushes"], list) else None
        if pushes is None:
            raise TrajectoryFormatError(source, "closed_loop.pushes", "expected a list")
        offset = data.get("row_position_offset")
        fall_time = need["fall_time"]
        return cls(
            method=str(need["method"]),
            horizon=float(need["horizon"]),
            control_period=float(need["control_period"]),
            periods=int(need["periods"]),
            warm_start=bool(need["warm_start"]),
            fell=bool(need["fell"]),
            fall_time=None if fall_time is None else float(fall_time),
            fall_reason=str(need["fall_reason"]),
            solve_seconds=_rows(need["solve_seconds"], source, "closed_loop.solve_seconds", None),
            subproblems=np.array(need["subproblems"], dtype=np.int64).reshape(-1),
            plan_balanced=tuple(None if b is None else bool(b) for b in need["plan_balanced"]),
            commanded_acceleration=_rows(need["commanded_acceleration"], source, "closed_loop.commanded_acceleration"),
            realized_acceleration=_rows(need["realized_acceleration"], source, "closed_loop.realized_acceleration"),
            shortfall=_rows(need["shortfall"], source, "closed_loop.shortfall", None),
            true_com=_rows(need["true_com"], source, "closed_loop.true_com"),
            true_velocity=_rows(need["true_velocity"], source, "closed_loop.true_velocity"),
            pushes=tuple(Push.from_dict(p, source, f"closed_loop.pushes[{i}]") for i, p in enumerate(pushes)),
            mass_error=float(need["mass_error"]),
            noise=float(need["noise"]),
            seed=int(need["seed"]),
            row_position_offset=None if offset is None else float(offset),
        )


@dataclass(frozen=True)
class Details:
    """The optional parts of a trajectory beyond its plan, verdict and solver history.

    Attributes:
        jerk_plan: What a jerk plan (``fppsca``) adds: jerks, reference, slacks, ...
        closed_loop: What a closed-loop run adds (the ``closed_loop`` block).
        stored_forces: The forces a loaded file stores (its ``contact_forces``, ``{name: (rows, 3)}`` [N]),
            ``None`` to derive them from the multipliers (:meth:`~baloco.trajectory.Trajectory.forces`).
        other_keys: Top-level keys of a loaded file that baloco does not know, written back unchanged.
    """

    jerk_plan: JerkPlanDetails | None = None
    closed_loop: ClosedLoopDetails | None = None
    stored_forces: Mapping[str, NDArray[np.float64]] | None = None
    other_keys: Mapping[str, Any] = field(default_factory=dict)
