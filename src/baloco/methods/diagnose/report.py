"""What :func:`baloco.methods.diagnose.diagnose` returns: the :class:`Diagnosis` of a scenario and its repairs."""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from enum import Enum
from pathlib import Path
from typing import Any

from ...files import write_file
from ...model import Scenario
from ...model.write import save_scenario
from ...trajectory.details import jsonable


class DiagnosisStatus(str, Enum):
    """The outcome of a diagnosis.

    Attributes:
        DONE: The scenario as given is already planned done: nothing to repair.
        REPAIRED: At least one repair was found and its amended scenario verified done.
        UNREPAIRED: No repair within the search bounds makes the scenario done.
    """

    DONE = "done"
    REPAIRED = "repaired"
    UNREPAIRED = "unrepaired"


class Bound(str, Enum):
    """A limit of the problem that may keep a sample from balancing (:attr:`Binding.bound`)."""

    SUPPORT = "support"  # the contacts' cones themselves: where and when the contacts are made
    ACCELERATION = "acceleration"  # |a_i| <= max_acceleration
    REACH = "reach"  # a contact's reach
    COM_LIMITS = "com_limits"  # a robot's kinematic regions and height band (its torque limits with them)
    TORQUE_LIMITS = "torque_limits"  # a robot's ankle and wrist torque limits alone
    FORCE_LIMIT = "force_limit"  # max_force and grasps
    FINAL_CONDITIONS = "final_conditions"  # final velocity and acceleration


@dataclass(frozen=True)
class Binding:
    """How much one bound costs: the elastic objective with the bound relaxed.

    Attributes:
        bound: The bound relaxed.
        objective: The elastic objective sum |eps_i|^2 [N^2] of the plan with it relaxed.
        binds: Whether relaxing it lowers the objective by more than a tenth (it binds).
    """

    bound: Bound
    objective: float
    binds: bool


@dataclass(frozen=True)
class Sensitivity:
    """How much a small change of one contact phase lowers the elastic objective.

    Attributes:
        contact: The contact's name.
        phase: The phase's index in time order (as ``Scenario.move_phase`` takes it).
        change: What was tried (``move``, ``extend``, ``earlier``, ``remove``).
        objective: The elastic objective with that change [N^2] (``None`` when the change is not a valid
            scenario).
    """

    contact: str
    phase: int
    change: str
    objective: float | None


@dataclass(frozen=True)
class Repair:
    """One verified (or refused) change of the scenario.

    Attributes:
        kind: What is changed (``move_foothold``, ``extend_phase``, ``earlier_phase``, ``shift_phase``,
            ``keep_longer``, ``lower_final_velocity``, ``longer_duration``, ``lower_com``).
        target: What it is changed on (``right_foot phase 2``, ``com.final_velocity``, ...).
        amount: The smallest amount found [m, s or a fraction], within ``bound``.
        unit: The amount's unit (``m``, ``s``, ``fraction``).
        bound: The largest amount the search was allowed.
        direction: A unit direction of a move, ``None`` otherwise.
        words: The change in words (``move right_foot phase 2 by 4.1 cm toward x``).
        done: Whether the amended scenario was planned done by the independent check.
        file: The amended scenario's file name (beside ``diagnosis.json``), ``None`` until written.
        max_residual: The amended plan's largest residual [N].
        scenario: The amended scenario (not written to the JSON).
    """

    kind: str
    target: str
    amount: float
    unit: str
    bound: float
    direction: tuple[float, float, float] | None
    words: str
    done: bool
    max_residual: float
    file: str | None = None
    scenario: Scenario | None = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """The repair as ``diagnosis.json`` writes it."""
        return {
            "kind": self.kind,
            "target": self.target,
            "amount": self.amount,
            "unit": self.unit,
            "bound": self.bound,
            "direction": None if self.direction is None else list(self.direction),
            "words": self.words,
            "done": self.done,
            "max_residual": self.max_residual,
            "scenario": self.file,
        }


@dataclass(frozen=True)
class Diagnosis:
    """Why a scenario's plan is not done and the smallest verified repairs.

    Attributes:
        scenario: The scenario's name.
        method: The method planned with.
        status: :class:`DiagnosisStatus`.
        unbalanced_times: The sample times [s] the elastic plan cannot balance.
        residuals: The elastic plan's residual [N] at each of those times.
        objective: The elastic objective sum |eps_i|^2 [N^2] of the plan as given.
        reasons: The task verdict's reasons for the plan as given.
        bindings: Each bound present, relaxed in turn (:class:`Binding`).
        ranking: The contact phases by how much a small change of each lowers the objective, best first.
        repairs: The verified repairs, smallest first within each kind (:class:`Repair`).
        solves: How many plans the diagnosis made.
    """

    scenario: str
    method: str
    status: DiagnosisStatus
    unbalanced_times: tuple[float, ...]
    residuals: tuple[float, ...]
    objective: float
    reasons: tuple[str, ...]
    bindings: tuple[Binding, ...]
    ranking: tuple[Sensitivity, ...]
    repairs: tuple[Repair, ...]
    solves: int

    @property
    def binding(self) -> tuple[Bound, ...]:
        """The bounds that bind (:attr:`Binding.binds`), the support when none of the others does."""
        found = tuple(b.bound for b in self.bindings if b.binds)
        return found or (Bound.SUPPORT,)

    @property
    def reason(self) -> str:
        """The binding reason in words."""
        if self.status is DiagnosisStatus.DONE:
            return "the plan is already done"
        times = ", ".join(f"{t:g}" for t in self.unbalanced_times) or "none"
        bounds = ", ".join(b.value.replace("_", " ") for b in self.binding)
        return f"not balanced at t = {times} s; binding: {bounds}"

    def to_dict(self) -> dict[str, Any]:
        """The diagnosis as ``diagnosis.json`` writes it (docs/formats.md, "diagnosis.json")."""
        return {
            "format": "baloco-diagnosis/1",
            "scenario": self.scenario,
            "method": self.method,
            "status": self.status.value,
            "reason": self.reason,
            "reasons": list(self.reasons),
            "unbalanced_times": list(self.unbalanced_times),
            "residuals": list(self.residuals),
            "objective": self.objective,
            "binding": [b.value for b in self.binding],
            "bindings": [{"bound": b.bound.value, "objective": b.objective, "binds": b.binds} for b in self.bindings],
            "ranking": [
                {"contact": s.contact, "phase": s.phase, "change": s.change, "objective": s.objective}
                for s in self.ranking
            ],
            "repairs": [r.to_dict() for r in self.repairs],
            "solves": self.solves,
        }


def write_diagnosis(diagnosis: Diagnosis, folder: str | Path) -> Diagnosis:
    """Write ``diagnosis.json`` into ``folder`` (created) with each repair's amended scenario beside it
    (``repair-N-KIND.yaml``); returns the diagnosis with the repairs' file names set.

    Raises:
        OutputError: when a file cannot be written (the previous file is kept).
    """
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    repairs = []
    for n, repair in enumerate(diagnosis.repairs, start=1):
        name = f"repair-{n}-{repair.kind}.yaml"
        if repair.scenario is not None:
            save_scenario(repair.scenario, out / name)
        repairs.append(replace(repair, file=name))
    written = replace(diagnosis, repairs=tuple(repairs))
    write_file(out / "diagnosis.json", json.dumps(jsonable(written.to_dict()), indent=1) + "\n")
    return written
