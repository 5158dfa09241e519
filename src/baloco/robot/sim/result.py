"""A simulation's record and verdict: the ``baloco-simulation/1`` file (simulation-format contract)."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...files import write_file

FORMAT = "baloco-simulation/1"
FALL_HEIGHT = 0.8  # the base below this fraction of its nominal height is a fall
FALL_TILT = math.radians(30.0)  # [rad] the trunk tilted more than this from vertical is a fall


@dataclass(frozen=True)
class SimTolerances:
    """What ``survived`` allows (the contract's defaults)."""

    com_error_max: float = 0.030  # [m]
    com_error_rms: float = 0.010  # [m]
    slip_max: float = 0.005  # [m] a stance contact's drift from where it touched down
    touchdown_error_max: float = 0.010  # [m] a touchdown's distance from its placement
    qp_failures: int = 0


@dataclass(frozen=True)
class Push:
    """An impulse [N s] on the trunk at ``t`` [s], spread over :data:`PUSH_DURATION`."""

    t: float
    impulse: tuple[float, float, float]


PUSH_DURATION = 0.05  # [s] a push's force is its impulse over this


@dataclass(frozen=True)
class Metrics:
    """A run's measures (each a maximum over the run unless it says otherwise)."""

    com_error_max: float
    com_error_rms: float
    slip_max: float
    touchdown_error_max: float
    torque_ratio_max: float
    qp_failures: int
    real_time_factor: float  # simulated time over the processor time the run took (engine and controller)
    slip_by_contact: dict[str, float] = field(default_factory=dict)  # each contact's slip_max [m]
    touchdown_error_by_contact: dict[str, float] = field(default_factory=dict)  # each contact's [m]


@dataclass(frozen=True)
class ExecuteVerdict:
    """What ``baloco execute``'s verdict said of the whole-body motion tracked: executable (kinematically and
    dynamically) or not, and why not."""

    executable: bool
    reasons: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The ``execute`` block of the simulation file."""
        return {"executable": self.executable, "reasons": list(self.reasons)}


@dataclass
class Simulation:
    """A simulated run at the controller's rate and its verdict (the fields of the simulation file)."""

    robot: str
    urdf: str
    engine: dict[str, Any]
    controller: dict[str, Any]
    perturbations: dict[str, Any]
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    tau: NDArray[np.float64]
    contact_wrenches: dict[str, NDArray[np.float64]]
    com: NDArray[np.float64]
    plan_com: NDArray[np.float64]
    fell: bool
    fall_time: float | None
    reasons: list[str]
    metrics: Metrics
    tolerances: SimTolerances = field(default_factory=SimTolerances)
    execute: ExecuteVerdict | None = None

    def failures(self) -> list[str]:
        """Why the run did not survive within the tolerances (empty: it survived)."""
        m, tol = self.metrics, self.tolerances
        out = list(self.reasons)
        checks = (
            ("CoM error max", m.com_error_max, tol.com_error_max, True),
            ("CoM error rms", m.com_error_rms, tol.com_error_rms, True),
            ("stance slip", m.slip_max, tol.slip_max, True),
            ("touchdown error", m.touchdown_error_max, tol.touchdown_error_max, True),
            ("QP failures", m.qp_failures, tol.qp_failures, False),
        )
        for name, value, limit, length in checks:
            if value > limit:
                out.append(
                    f"{name} {value * 1e3:.1f} mm > {limit * 1e3:.0f} mm" if length else f"{name} {value} > {limit}"
                )
        return out

    @property
    def survived(self) -> bool:
        """Whether it did not fall and tracked the plan within the tolerances."""
        return not self.fell and not self.failures()

    def to_dict(self) -> dict[str, Any]:
        """The ``baloco-simulation/1`` mapping."""

        def rows(values: NDArray[np.float64]) -> list[list[float]]:
            return [[float(x) for x in row] for row in values]

        return {
            "format": FORMAT,
            "robot": self.robot,
            "urdf": self.urdf,
            "engine": self.engine,
            "controller": self.controller,
            "perturbations": self.perturbations,
            "t": [float(x) for x in self.t],
            "q": rows(self.q),
            "v": rows(self.v),
            "tau": rows(self.tau),
            "contact_wrenches": {name: rows(w) for name, w in self.contact_wrenches.items()},
            "com": rows(self.com),
            "plan_com": rows(self.plan_com),
            "fell": self.fell,
            "fall_time": self.fall_time,
            "reasons": self.failures(),
            "metrics": asdict(self.metrics),
            "survived": self.survived,
            "tolerances": asdict(self.tolerances),
        } | ({} if self.execute is None else {"execute": self.execute.to_dict()})

    def save(self, path: str | Path) -> None:
        """Write the simulation file (atomically, :func:`baloco.files.write_file`)."""
        write_file(path, json.dumps(self.to_dict()) + "\n")
