"""Contact forces of a trajectory [N], world frame: the force on the robot of point j is alpha_j (x - c_j).

The trajectory file stores them per contact under ``contact_forces``
(``{name: [[fx, fy, fz], ...]}``, one row per acceleration row, zero rows
while the contact is inactive); see docs/formats.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import TrajectoryFormatError
from .record import Record


def point_forces(
    com: NDArray[np.float64], contact_points: Sequence[NDArray[np.float64]], alpha: Sequence[NDArray[np.float64]]
) -> list[NDArray[np.float64]]:
    """The force of every active point at each acceleration row, ``(n_i, 3)`` per row [N]."""
    return [
        a[:, None] * (com[i][None, :] - points) for i, (points, a) in enumerate(zip(contact_points, alpha, strict=True))
    ]


def per_contact(
    names: Sequence[str], contact_names: Sequence[Sequence[str]], forces: Sequence[NDArray[np.float64]]
) -> dict[str, NDArray[np.float64]]:
    """Sum the point ``forces`` of each row by contact: ``{name: (rows, 3)}`` [N], zero where a contact is inactive."""
    out = {name: np.zeros((len(forces), 3)) for name in names}
    for i, (row_names, row) in enumerate(zip(contact_names, forces, strict=True)):
        for name, force in zip(row_names, row, strict=True):
            out.setdefault(name, np.zeros((len(forces), 3)))[i] += force
    return out


def read_forces(data: Any, rows: int, source: str) -> dict[str, NDArray[np.float64]]:
    """The ``contact_forces`` mapping of a file: ``(rows, 3)`` finite arrays.

    Raises:
        TrajectoryFormatError: naming ``contact_forces.NAME`` when a value is not such an array.
    """
    if not isinstance(data, Mapping):
        raise TrajectoryFormatError(source, "contact_forces", "expected a mapping of contact names to force rows")
    out = {}
    for name, value in data.items():
        key = f"contact_forces.{name}"
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise TrajectoryFormatError(source, key, "expected a list of [fx, fy, fz] rows [N]") from None
        if array.shape != (rows, 3):
            raise TrajectoryFormatError(source, key, f"expected {rows} rows of 3 numbers, got shape {array.shape}")
        if not np.all(np.isfinite(array)):
            raise TrajectoryFormatError(source, key, "expected finite numbers (no NaN or Infinity)")
        out[str(name)] = array
    return out


def force_table(record: Record) -> dict[str, NDArray[np.float64]]:
    """The force on the robot of every contact of ``record``: ``{name: (rows, 3)}`` [N], world frame, one row
    per acceleration row, zero while the contact is inactive; the stored ones for a loaded file that has them."""
    stored = record.details.stored_forces
    if stored is not None:
        return {name: np.array(force) for name, force in stored.items()}
    names = record.contacts or tuple(dict.fromkeys(n for row in record.contact_names for n in row))
    return per_contact(names, record.contact_names, point_forces(record.com, record.contact_points, record.alpha))
