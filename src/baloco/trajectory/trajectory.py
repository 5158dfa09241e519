"""Planned CoM trajectories and their file format (``baloco-trajectory/1``)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from enum import Enum
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
from numpy.typing import NDArray

from ..exceptions import TrajectoryFormatError
from ..model import Scenario
from ..model.positions import ContactPositions
from ..model.timing import PhaseTimes, with_phase_times
from .details import ClosedLoopDetails, JerkPlanDetails, finite_or_none, jsonable, nan_if_none
from .forces import per_contact, point_forces, read_forces
from .verdict import Task, Terminal

FORMAT = "baloco-trajectory/1"


class Status(str, Enum):
    """Whether the independent check found every sample dynamically balanced."""

    BALANCED = "balanced"
    NOT_BALANCED = "not_balanced"


class Discretization(str, Enum):
    """How the position, velocity and acceleration rows relate."""

    FINITE_DIFFERENCE = "finite-difference"
    JERK = "jerk"


class Termination(str, Enum):
    """Why a method stopped."""

    CONVERGED = "converged"
    SUBPROBLEM_LIMIT = "subproblem_limit"
    SOLVER_FAILED = "solver_failed"


@dataclass(frozen=True)
class Iteration:
    """One convex subproblem of a method.

    Attributes:
        objective: The method's objective after it (J1 for aqp, J2 for fppsca).
        max_violation_ratio: Largest balance or constraint violation after it, as a
            fraction of M |g| (dimensionless): aqp's largest residual ||eps_i|| / (M |g|),
            fppsca's largest facet slack (a violation of M (g - a) by that fraction of M |g|).
            Written to the file as ``iterations[].max_violation``.
        seconds: Its wall time [s].
        kind: Which subproblem, e.g. ``alpha`` or ``com`` for aqp.
    """

    objective: float
    max_violation_ratio: float
    seconds: float
    kind: str = ""


@dataclass(frozen=True)
class Trajectory:
    """A CoM trajectory with the contact multipliers behind it and how the solve went.

    Attributes:
        scenario: Name of the scenario it was planned for.
        method: Method that produced it (``aqp``, ``fppsca``, ...).
        discretization: How ``com``, ``com_velocity`` and ``com_acceleration`` relate.
        status: Verdict of the independent balance check.
        mass: Robot mass [kg].
        gravity: Gravity vector [m/s^2].
        dt: Sampling period [s].
        t: Sample times [s], ``(K+1,)``.
        com: CoM positions [m], ``(K+1, 3)``.
        com_velocity: CoM velocities [m/s], ``(K+1, 3)``.
        com_acceleration: CoM accelerations [m/s^2], ``(K, 3)`` for ``finite-difference``
            (aqp: a_i = (v_{i+1} - v_i) / dt needs x_{i+1}, so there is none at t_K) or
            ``(K+1, 3)`` for ``jerk`` (fppsca: the acceleration is a state of the triple
            integrator, known at every sample). Every per-row quantity (contact points,
            multipliers, forces) has one row per acceleration row.
        contact_points: Active contact points of each acceleration row [m].
        contact_names: Contact of each of those points.
        alpha: Force multiplier of each point (force = alpha (x - c)) [N/m].
        iterations: One record per convex subproblem.
        solve_seconds: Wall time of the whole solve [s].
        max_residual: Largest balance residual found by the check [N].
        unbalanced_times: Times of the samples that fail the check [s].
        termination: Why the method stopped.
        message: Human-readable reason, e.g. why a solve failed.
        residuals: The check's residual of each acceleration row [N], when it ran.
        jerk_plan: What a jerk plan (``fppsca``) adds: jerks, reference, slacks, ...
        closed_loop: What a closed-loop run adds (the ``closed_loop`` block).
        task: Whether the plan does the scenario's task, and why not.
        terminal: Capturability of the final state, with its certificate.
        other_keys: Top-level keys of a loaded file that baloco does not know, written back unchanged.
        contact_forces: The forces a loaded file stores (``{name: (rows, 3)}`` [N]), ``None`` to derive
            them from ``alpha`` (:meth:`forces`).
        contacts: The scenario's contact names, in order (the keys of :meth:`contact_force_table`).
        contact_positions: Where a scenario with regions had its region phases made (the file's
            ``contact_positions``), ``None`` for a scenario of fixed contacts.
        contact_times: When the contacts whose timing was adapted (a closed loop's ``step_timing``) made
            and broke each phase (the file's ``contact_times``), ``None`` when every contact kept the
            scenario's times.
    """

    scenario: str
    method: str
    discretization: Discretization
    status: Status
    mass: float
    gravity: NDArray[np.float64]
    dt: float
    t: NDArray[np.float64]
    com: NDArray[np.float64]
    com_velocity: NDArray[np.float64]
    com_acceleration: NDArray[np.float64]
    contact_points: list[NDArray[np.float64]]
    contact_names: list[list[str]]
    alpha: list[NDArray[np.float64]]
    iterations: list[Iteration] = field(default_factory=list)
    solve_seconds: float = 0.0
    max_residual: float = math.nan
    unbalanced_times: list[float] = field(default_factory=list)
    termination: Termination = Termination.CONVERGED
    message: str = ""
    residuals: NDArray[np.float64] | None = None
    jerk_plan: JerkPlanDetails | None = None
    closed_loop: ClosedLoopDetails | None = None
    task: Task | None = None
    terminal: Terminal | None = None
    other_keys: Mapping[str, Any] = field(default_factory=dict)
    contact_forces: Mapping[str, NDArray[np.float64]] | None = None
    contacts: tuple[str, ...] = ()
    contact_positions: ContactPositions | None = None
    contact_times: PhaseTimes | None = None

    @classmethod
    def planned(
        cls,
        scenario: Scenario,
        method: str,
        discretization: Discretization,
        com: NDArray[np.float64],
        com_velocity: NDArray[np.float64],
        com_acceleration: NDArray[np.float64],
        alpha: list[NDArray[np.float64]],
        **fields: Any,
    ) -> Trajectory:
        """A not-yet-judged trajectory on ``scenario``'s grid, with its contact points per acceleration row.

        On a scenario with regions the contact points are those of ``contact_positions`` (a field, default
        the regions' centres, :attr:`~baloco.model.Scenario.positions`), which the file then records; with
        ``contact_times`` (a field) the contacts are made at those times.
        """
        made = scenario
        if scenario.has_regions:
            chosen = fields.pop("contact_positions", None)
            fields["contact_positions"] = scenario.positions if chosen is None else chosen
            made = scenario.with_positions(fields["contact_positions"])
        if fields.get("contact_times") is not None:
            made = with_phase_times(made, fields["contact_times"])
        sets = made.contact_sets[: len(com_acceleration)]
        return cls(
            scenario=scenario.name,
            method=method,
            discretization=discretization,
            status=Status.NOT_BALANCED,
            mass=scenario.mass,
            gravity=scenario.gravity.copy(),
            dt=scenario.dt,
            t=scenario.times,
            com=com,
            com_velocity=com_velocity,
            com_acceleration=com_acceleration,
            contact_points=[s.points.copy() for s in sets],
            contact_names=[list(s.names) for s in sets],
            alpha=alpha,
            contacts=tuple(contact.name for contact in scenario.contacts),
            **fields,
        )

    def __repr__(self) -> str:
        closed = " closed loop" if self.closed_loop is not None else ""
        return (
            f"<Trajectory {self.scenario} {self.method}{closed}: {self.status.value}, {len(self.t)} samples "
            f"over {float(self.t[-1]):g} s, {len(self.iterations)} subproblems, max residual {self.max_residual:.3g} N>"
        )

    def point_forces(self) -> list[NDArray[np.float64]]:
        """The force on the robot of each active point, per acceleration row: ``(n_i, 3)`` [N], world
        frame, alpha_j (x_i - c_j), in the order of ``contact_points[i]``."""
        return point_forces(self.com, self.contact_points, self.alpha)

    def contact_force_table(self) -> dict[str, NDArray[np.float64]]:
        """The force on the robot of every contact: ``{name: (rows, 3)}`` [N], world frame, one row per
        acceleration row, zero while the contact is inactive; the stored ones for a loaded file that has them."""
        if self.contact_forces is not None:
            return {name: np.array(force) for name, force in self.contact_forces.items()}
        names = self.contacts or tuple(dict.fromkeys(n for row in self.contact_names for n in row))
        return per_contact(names, self.contact_names, self.point_forces())

    def forces(self, name: str) -> NDArray[np.float64]:
        """The force on the robot of contact ``name`` at each acceleration row, ``(rows, 3)`` [N], world frame.

        Raises:
            KeyError: when no contact has that name.
        """
        table = self.contact_force_table()
        if name not in table:
            raise KeyError(f"no contact {name!r}; contacts: {', '.join(table)}")
        return table[name]

    @property
    def flight_rows(self) -> NDArray[np.bool_]:
        """Acceleration rows with no active contact."""
        return np.array([len(points) == 0 for points in self.contact_points], dtype=bool)

    @property
    def is_balanced(self) -> bool:
        """Whether the independent check passed."""
        return self.status is Status.BALANCED

    def with_(self, **changes: Any) -> Trajectory:
        """A copy with some fields changed.

        Raises:
            TypeError: when a change names no field.
        """
        unknown = changes.keys() - _FIELDS
        if unknown:
            raise TypeError(f"Trajectory has no field {', '.join(sorted(unknown))}")
        copied = object.__new__(type(self))  # replace() runs __init__ on every field: judge() copies each plan twice
        copied.__dict__.update(self.__dict__)
        copied.__dict__.update(changes)
        return copied

    def to_dict(self) -> dict[str, Any]:
        """The trajectory as a ``baloco-trajectory/1`` mapping."""
        balance: dict[str, Any] = {
            "max_residual": finite_or_none(self.max_residual),
            "unbalanced_times": [float(t) for t in self.unbalanced_times],
        }
        if self.residuals is not None:
            balance["residuals"] = [finite_or_none(r) for r in self.residuals]
        data: dict[str, Any] = {
            "format": FORMAT,
            "scenario": self.scenario,
            "method": self.method,
            "discretization": self.discretization.value,
            "status": self.status.value,
            "termination": self.termination.value,
            "message": self.message,
            "mass": self.mass,
            "gravity": self.gravity.tolist(),
            "dt": self.dt,
            "t": self.t.tolist(),
            "com": self.com.tolist(),
            "com_velocity": self.com_velocity.tolist(),
            "com_acceleration": self.com_acceleration.tolist(),
            "contact_points": [p.tolist() for p in self.contact_points],
            "contact_names": [list(n) for n in self.contact_names],
            "alpha": [a.tolist() for a in self.alpha],
            "iterations": [
                {
                    "objective": finite_or_none(i.objective),
                    "max_violation": finite_or_none(i.max_violation_ratio),
                    "seconds": i.seconds,
                    "kind": i.kind,
                }
                for i in self.iterations
            ],
            "solve_seconds": self.solve_seconds,
            "balance": balance,
            "contact_forces": {name: force.tolist() for name, force in self.contact_force_table().items()},
        }
        if self.jerk_plan is not None:
            data.update(self.jerk_plan.to_dict())
        if self.closed_loop is not None:
            data["closed_loop"] = self.closed_loop.to_dict()
        if self.task is not None:
            data["task"] = self.task.to_dict()
        if self.terminal is not None:
            data["terminal"] = self.terminal.to_dict()
        if self.contact_positions is not None:
            data["contact_positions"] = self.contact_positions.to_dict()
        if self.contact_times is not None:
            data["contact_times"] = {name: [list(row) for row in rows] for name, rows in self.contact_times.items()}
        for key, value in self.other_keys.items():
            data[key] = jsonable(value)
        return data

    def save(self, path: str | Path) -> None:
        """Write the trajectory as JSON (``baloco-trajectory/1``)."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n", encoding="utf-8")

    @classmethod
    def from_dict(cls, data: Any, source: str = "<memory>") -> Trajectory:
        """Read a ``baloco-trajectory/1`` mapping.

        Raises:
            TrajectoryFormatError: naming ``source`` and the offending key.
        """
        error = jsonschema.exceptions.best_match(_VALIDATOR.iter_errors(data))
        if error is not None:
            parts = list(error.absolute_path)
            if error.validator == "required" and isinstance(error.instance, dict):
                parts.append(next(k for k in error.validator_value if k not in error.instance))
            path = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in parts).lstrip(".")
            raise TrajectoryFormatError(source, path, error.message)
        if data["format"] != FORMAT:
            raise TrajectoryFormatError(source, "format", f"expected {FORMAT!r}, got {data['format']!r}")
        k = len(data["t"]) - 1
        discretization = Discretization(data["discretization"])
        rows = k if discretization is Discretization.FINITE_DIFFERENCE else k + 1
        for key, n in (("com", k + 1), ("com_velocity", k + 1), ("com_acceleration", rows)):
            if len(data[key]) != n:
                raise TrajectoryFormatError(source, key, f"expected {n} rows, got {len(data[key])}")
        for key in ("contact_points", "contact_names", "alpha"):
            if len(data[key]) != rows:
                raise TrajectoryFormatError(source, key, f"expected one list per acceleration row ({rows})")
        for i, (pts, names, alpha) in enumerate(
            zip(data["contact_points"], data["contact_names"], data["alpha"], strict=True)
        ):
            if not len(pts) == len(names) == len(alpha):
                raise TrajectoryFormatError(
                    source, f"contact_points[{i}]", "expected contact_points, contact_names and alpha of equal length"
                )
        for key in ("t", "com", "com_velocity", "com_acceleration"):
            if not np.all(np.isfinite(np.array(data[key], dtype=float))):
                raise TrajectoryFormatError(source, key, "expected finite numbers (no NaN or Infinity)")
        for key in ("contact_points", "alpha"):
            for i, row in enumerate(data[key]):
                if not np.all(np.isfinite(np.array(row, dtype=float))):
                    raise TrajectoryFormatError(source, f"{key}[{i}]", "expected finite numbers (no NaN or Infinity)")
        balance = data["balance"]
        known = set(_SCHEMA["properties"]) | {"closed_loop", "contact_forces", "contact_positions", "contact_times"}
        if "com_jerk" in data:
            known |= set(JerkPlanDetails.KEYS)
        residuals = balance.get("residuals")
        return cls(
            scenario=data["scenario"],
            method=data["method"],
            discretization=discretization,
            status=Status(data["status"]),
            mass=float(data["mass"]),
            gravity=np.array(data["gravity"], dtype=float),
            dt=float(data["dt"]),
            t=np.array(data["t"], dtype=float),
            com=np.array(data["com"], dtype=float).reshape(-1, 3),
            com_velocity=np.array(data["com_velocity"], dtype=float).reshape(-1, 3),
            com_acceleration=np.array(data["com_acceleration"], dtype=float).reshape(-1, 3),
            contact_points=[np.array(p, dtype=float).reshape(-1, 3) for p in data["contact_points"]],
            contact_names=[list(n) for n in data["contact_names"]],
            alpha=[np.array(a, dtype=float) for a in data["alpha"]],
            iterations=[
                Iteration(
                    objective=nan_if_none(i.get("objective")),
                    max_violation_ratio=nan_if_none(i.get("max_violation")),
                    seconds=float(i.get("seconds", 0.0)),
                    kind=str(i.get("kind", "")),
                )
                for i in data["iterations"]
            ],
            solve_seconds=float(data["solve_seconds"]),
            max_residual=nan_if_none(balance.get("max_residual")),
            unbalanced_times=[float(t) for t in balance.get("unbalanced_times", [])],
            termination=Termination(data.get("termination", "converged")),
            message=str(data.get("message", "")),
            residuals=None if residuals is None else np.array([nan_if_none(r) for r in residuals]),
            jerk_plan=JerkPlanDetails.from_dict(data, source) if "com_jerk" in data else None,
            closed_loop=ClosedLoopDetails.from_dict(data["closed_loop"], source) if "closed_loop" in data else None,
            task=None if data.get("task") is None else Task.from_dict(data["task"], source),
            terminal=None if data.get("terminal") is None else Terminal.from_dict(data["terminal"], source),
            other_keys={key: value for key, value in data.items() if key not in known},
            contact_forces=None if "contact_forces" not in data else read_forces(data["contact_forces"], rows, source),
            contacts=tuple(data["contact_forces"]) if isinstance(data.get("contact_forces"), Mapping) else (),
            contact_positions=read_positions(data["contact_positions"], source)
            if "contact_positions" in data
            else None,
            contact_times=read_times(data["contact_times"], source) if "contact_times" in data else None,
        )

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory file.

        Raises:
            TrajectoryFormatError: when the file is missing, not JSON or not in the format.
        """
        source = str(path)
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise TrajectoryFormatError(source, "", "no such file") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise TrajectoryFormatError(source, "", f"cannot read the file: {exc}") from None
        except json.JSONDecodeError as exc:
            raise TrajectoryFormatError(source, "", f"expected JSON: {exc}") from None
        return cls.from_dict(data, source)


_FIELDS = frozenset(f.name for f in fields(Trajectory))

_SCHEMA: dict[str, Any] = json.loads(
    resources.files("baloco.trajectory").joinpath("schemas/trajectory.schema.json").read_text()
)
_VALIDATOR = jsonschema.Draft202012Validator(_SCHEMA)


def read_positions(data: Any, source: str) -> ContactPositions:
    """A file's ``contact_positions``: ``{name: [[x, y, z], ...]}`` of finite numbers.

    Raises:
        TrajectoryFormatError: at ``contact_positions`` or ``contact_positions.NAME[k]``.
    """
    if not isinstance(data, Mapping):
        raise TrajectoryFormatError(source, "contact_positions", "expected a mapping {contact: [[x, y, z], ...]}")
    for name, rows in data.items():
        if not isinstance(rows, list) or not rows:
            raise TrajectoryFormatError(
                source, f"contact_positions.{name}", "expected a list of positions [x, y, z], one per phase"
            )
        for k, row in enumerate(rows):
            numeric = (
                isinstance(row, list)
                and len(row) == 3
                and all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in row)
            )
            if not numeric:
                raise TrajectoryFormatError(
                    source, f"contact_positions.{name}[{k}]", "expected a list of 3 finite numbers [m]"
                )
    return ContactPositions({str(name): np.array(rows, dtype=float) for name, rows in data.items()})


def read_times(data: Any, source: str) -> PhaseTimes:
    """A file's ``contact_times``: ``{name: [[start, end], ...]}`` [s], ``end`` a number or ``null``.

    Raises:
        TrajectoryFormatError: at ``contact_times`` or ``contact_times.NAME[k]``.
    """
    if not isinstance(data, Mapping):
        raise TrajectoryFormatError(source, "contact_times", "expected a mapping {contact: [[start, end], ...]}")

    def seconds(value: Any) -> bool:
        return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value) and value >= 0

    out: dict[str, tuple[tuple[float, float | None], ...]] = {}
    for name, rows in data.items():
        if not isinstance(rows, list) or not rows:
            raise TrajectoryFormatError(
                source, f"contact_times.{name}", "expected a list of [start, end] pairs, one per phase"
            )
        for k, row in enumerate(rows):
            pair = isinstance(row, list) and len(row) == 2
            if not (pair and seconds(row[0]) and (row[1] is None or seconds(row[1]))):
                raise TrajectoryFormatError(
                    source, f"contact_times.{name}[{k}]", "expected [start, end]: times >= 0 [s], end null for none"
                )
        out[str(name)] = tuple((float(a), None if b is None else float(b)) for a, b in rows)
    return out
