"""The trajectory file format ``baloco-trajectory/1``: a :class:`~baloco.trajectory.record.Record` as JSON.

The keys, their order and their meaning are those of docs/formats.md (the
project's copy of the trajectory contract); what this module writes it reads
back, and files of earlier releases load.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

import jsonschema
import numpy as np

from ..exceptions import TrajectoryFormatError
from ..files import write_file
from ..model.positions import ContactPositions
from ..model.schema import compile_schema
from ..model.timing import PhaseTimes
from .details import ClosedLoopDetails, Details, JerkPlanDetails, finite_or_none, jsonable, nan_if_none
from .forces import force_table, read_forces
from .history import Iteration, SolverHistory, Termination
from .record import Discretization, Record
from .verdict import BalanceMargins, Status, Task, Terminal, Verdict

FORMAT = "baloco-trajectory/1"

R = TypeVar("R", bound=Record)

SCHEMA: dict[str, Any] = json.loads(
    resources.files("baloco.trajectory").joinpath("schemas/trajectory.schema.json").read_text()
)
"""The JSON Schema of the format (``schemas/trajectory.schema.json``): structure only."""

_VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)
_VALID = compile_schema(SCHEMA)


def to_dict(record: Record) -> dict[str, Any]:
    """``record`` as a ``baloco-trajectory/1`` mapping, in the file's key order."""
    verdict, solver, details = record.verdict, record.solver, record.details
    balance: dict[str, Any] = {
        "max_residual": finite_or_none(verdict.max_residual),
        "unbalanced_times": [float(t) for t in verdict.unbalanced_times],
    }
    if verdict.residuals is not None:
        balance["residuals"] = [finite_or_none(r) for r in verdict.residuals]
    data: dict[str, Any] = {
        "format": FORMAT,
        "scenario": record.scenario,
        "method": record.method,
        "discretization": record.discretization.value,
        "status": verdict.status.value,
        "termination": solver.termination.value,
        "message": solver.message,
        "mass": record.mass,
        "gravity": record.gravity.tolist(),
        "dt": record.dt,
        "t": record.t.tolist(),
        "com": record.com.tolist(),
        "com_velocity": record.com_velocity.tolist(),
        "com_acceleration": record.com_acceleration.tolist(),
        "contact_points": [p.tolist() for p in record.contact_points],
        "contact_names": [list(n) for n in record.contact_names],
        "alpha": [a.tolist() for a in record.alpha],
        "iterations": [
            {
                "objective": finite_or_none(i.objective),
                "max_violation": finite_or_none(i.max_violation_ratio),
                "seconds": i.seconds,
                "kind": i.kind,
            }
            for i in solver.iterations
        ],
        "solve_seconds": solver.seconds,
        "balance": balance,
        "contact_forces": {name: force.tolist() for name, force in force_table(record).items()},
    }
    if details.jerk_plan is not None:
        data.update(details.jerk_plan.to_dict())
    if details.closed_loop is not None:
        data["closed_loop"] = details.closed_loop.to_dict()
    if verdict.task is not None:
        data["task"] = verdict.task.to_dict()
    if verdict.terminal is not None:
        data["terminal"] = verdict.terminal.to_dict()
    if verdict.margins is not None:
        data["balance_margin"] = verdict.margins.to_dict()
    if record.contact_positions is not None:
        data["contact_positions"] = record.contact_positions.to_dict()
    if record.contact_times is not None:
        data["contact_times"] = {name: [list(row) for row in rows] for name, rows in record.contact_times.items()}
    for key, value in details.other_keys.items():
        data[key] = jsonable(value)
    return data


def save(record: Record, path: str | Path) -> None:
    """Write ``record`` as JSON (``baloco-trajectory/1``), atomically (:func:`baloco.files.write_file`).

    Raises:
        OutputError: when the file cannot be written; a previous file there is kept.
    """
    write_file(path, json.dumps(to_dict(record), indent=1, allow_nan=False) + "\n")


def acceleration_rows(data: Any, source: str) -> int:
    """The number of acceleration rows of a mapping that passes the schema and names the format, its rows
    checked: lengths per ``t`` and ``discretization``, equal contact lists, finite numbers.

    Raises:
        TrajectoryFormatError: naming ``source`` and the offending key.
    """
    error = None if _VALID(data) else jsonschema.exceptions.best_match(_VALIDATOR.iter_errors(data))
    if error is not None:
        parts = list(error.absolute_path)
        if error.validator == "required" and isinstance(error.instance, dict):
            parts.append(next(k for k in error.validator_value if k not in error.instance))
        path = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in parts).lstrip(".")
        raise TrajectoryFormatError(source, path, error.message)
    if data["format"] != FORMAT:
        raise TrajectoryFormatError(source, "format", f"expected {FORMAT!r}, got {data['format']!r}")
    k = len(data["t"]) - 1
    rows = k if Discretization(data["discretization"]) is Discretization.FINITE_DIFFERENCE else k + 1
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
    return rows


def from_dict(cls: type[R], data: Any, source: str = "<memory>") -> R:
    """A ``cls`` read from a ``baloco-trajectory/1`` mapping.

    Raises:
        TrajectoryFormatError: naming ``source`` and the offending key.
    """
    rows = acceleration_rows(data, source)
    balance = data["balance"]
    residuals = balance.get("residuals")
    verdict = Verdict(
        status=Status(data["status"]),
        max_residual=nan_if_none(balance.get("max_residual")),
        unbalanced_times=tuple(float(t) for t in balance.get("unbalanced_times", [])),
        residuals=None if residuals is None else np.array([nan_if_none(r) for r in residuals]),
        task=None if data.get("task") is None else Task.from_dict(data["task"], source),
        terminal=None if data.get("terminal") is None else Terminal.from_dict(data["terminal"], source),
        margins=BalanceMargins.from_dict(data["balance_margin"], rows, source) if "balance_margin" in data else None,
    )
    solver = SolverHistory(
        iterations=tuple(
            Iteration(
                objective=nan_if_none(i.get("objective")),
                max_violation_ratio=nan_if_none(i.get("max_violation")),
                seconds=float(i.get("seconds", 0.0)),
                kind=str(i.get("kind", "")),
            )
            for i in data["iterations"]
        ),
        termination=Termination(data.get("termination", "converged")),
        message=str(data.get("message", "")),
        seconds=float(data["solve_seconds"]),
    )
    known = set(SCHEMA["properties"]) | {
        "closed_loop",
        "contact_forces",
        "contact_positions",
        "contact_times",
        "balance_margin",
    }
    if "com_jerk" in data:
        known |= set(JerkPlanDetails.KEYS)
    details = Details(
        jerk_plan=JerkPlanDetails.from_dict(data, source) if "com_jerk" in data else None,
        closed_loop=ClosedLoopDetails.from_dict(data["closed_loop"], source) if "closed_loop" in data else None,
        stored_forces=None if "contact_forces" not in data else read_forces(data["contact_forces"], rows, source),
        other_keys={key: value for key, value in data.items() if key not in known},
    )
    return cls(
        scenario=data["scenario"],
        method=data["method"],
        discretization=Discretization(data["discretization"]),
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
        contacts=tuple(data["contact_forces"]) if isinstance(data.get("contact_forces"), Mapping) else (),
        contact_positions=read_positions(data["contact_positions"], source) if "contact_positions" in data else None,
        contact_times=read_times(data["contact_times"], source) if "contact_times" in data else None,
        verdict=verdict,
        solver=solver,
        details=details,
    )


def load(cls: type[R], path: str | Path) -> R:
    """A ``cls`` read from a trajectory file.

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
    return from_dict(cls, data, source)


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
