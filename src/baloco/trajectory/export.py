"""Tabular exports of a trajectory: one row per sample, for spreadsheets, pandas and numpy.

Columns: ``t [s]``, ``com_x..z [m]``, ``com_velocity_x..z [m/s]``,
``com_acceleration_x..z [m/s^2]``, then ``NAME_fx..fz [N]`` per contact (the
force on the robot, world frame). A ``finite-difference`` trajectory (aqp) has
no acceleration, hence no force, at its last sample t_K: those cells are empty
in the CSV and NaN in the npz table.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..files import write_file
from .trajectory import Trajectory

AXES = ("x", "y", "z")


def table(trajectory: Trajectory) -> tuple[list[str], NDArray[np.float64]]:
    """Column names (with units) and the ``(K+1, columns)`` table, NaN where a sample has no value."""
    samples = len(trajectory.t)
    forces = trajectory.contact_force_table()

    def padded(rows: NDArray[np.float64]) -> NDArray[np.float64]:
        out = np.full((samples, 3), np.nan)
        out[: len(rows)] = rows
        return out

    names = ["t [s]"]
    blocks = [trajectory.t[:, None]]
    for key, unit, rows in (
        ("com", "m", trajectory.com),
        ("com_velocity", "m/s", trajectory.com_velocity),
        ("com_acceleration", "m/s^2", trajectory.com_acceleration),
        *((f"{name}_f", "N", force) for name, force in forces.items()),
    ):
        sep = "" if key.endswith("_f") else "_"
        names += [f"{key}{sep}{axis} [{unit}]" for axis in AXES]
        blocks.append(padded(rows))
    return names, np.hstack(blocks)


def write_csv(trajectory: Trajectory, path: str | Path) -> Path:
    """Write :func:`table` as CSV (header row of column names with units; empty cell for no value)."""
    names, values = table(trajectory)
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(names)
    for row in values:
        writer.writerow(["" if np.isnan(v) else repr(float(v)) for v in row])
    return write_file(path, buffer.getvalue())


def write_npz(trajectory: Trajectory, path: str | Path) -> Path:
    """Write :func:`table` as ``table`` and ``columns``, plus ``t``, ``com``, ``com_velocity``,
    ``com_acceleration`` and ``force_NAME`` in their own shapes, and ``units`` (JSON) in an npz file."""
    names, values = table(trajectory)
    forces = trajectory.contact_force_table()
    units = {"t": "s", "com": "m", "com_velocity": "m/s", "com_acceleration": "m/s^2"}
    units.update({f"force_{name}": "N" for name in forces})
    arrays: dict[str, NDArray[np.generic]] = {
        "table": values,
        "columns": np.array(names),
        "t": trajectory.t,
        "com": trajectory.com,
        "com_velocity": trajectory.com_velocity,
        "com_acceleration": trajectory.com_acceleration,
        "units": np.array(json.dumps(units)),
    }
    arrays.update({f"force_{name}": force for name, force in forces.items()})
    return write_file(path, lambda stream: np.savez(stream, **arrays))  # type: ignore[arg-type]
