"""Planned CoM trajectories: :class:`Trajectory`, the result of every method and the content of a file."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario
from ..model.kept import per_scenario
from ..model.positions import ContactPositions
from ..model.timing import PhaseTimes, with_phase_times
from . import io
from .details import ClosedLoopDetails, Details, JerkPlanDetails
from .forces import force_table, point_forces
from .history import SolverHistory
from .record import Discretization, Record
from .verdict import Status, Task, Terminal, Verdict


@dataclass(frozen=True)
class Trajectory(Record):
    """A CoM trajectory with the contact multipliers behind it, the independent check's verdict on it and how
    the solve went; its fields are those of :class:`~baloco.trajectory.record.Record`.

    The plan's rows are its own fields (``t``, ``com``, ``com_velocity``, ``com_acceleration``,
    ``contact_points``, ``contact_names``, ``alpha``, ...); the judgement is one :class:`Verdict`
    (``verdict``), which :func:`baloco.balance.judge` replaces as a whole (:meth:`with_verdict`); the solve's
    records are ``solver`` (a :class:`SolverHistory`), and what a method, a controller or a file adds is
    ``details`` (a :class:`Details`). ``status``, ``max_residual``, ``task``, ``terminal`` and
    ``is_balanced`` read the verdict's.
    """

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
        *,
        solver: SolverHistory | None = None,
        jerk_plan: JerkPlanDetails | None = None,
        closed_loop: ClosedLoopDetails | None = None,
        contact_positions: ContactPositions | None = None,
        contact_times: PhaseTimes | None = None,
    ) -> Trajectory:
        """A not-yet-judged trajectory on ``scenario``'s grid, with its contact points per acceleration row.

        On a scenario with regions the contact points are those of ``contact_positions`` (default the
        regions' centres, :attr:`~baloco.model.Scenario.positions`), which the file then records; with
        ``contact_times`` the contacts are made at those times.
        """
        made = scenario
        if scenario.has_regions:
            contact_positions = scenario.positions if contact_positions is None else contact_positions
            made = scenario.with_positions(contact_positions)
        if contact_times is not None:
            made = with_phase_times(made, contact_times)
        rows = len(com_acceleration)
        sets = made.contact_sets[:rows]
        return cls(
            scenario=scenario.name,
            method=method,
            discretization=discretization,
            mass=scenario.mass,
            gravity=scenario.gravity.copy(),
            dt=scenario.dt,
            t=scenario.times,
            com=com,
            com_velocity=com_velocity,
            com_acceleration=com_acceleration,
            contact_points=list(_point_rows(made, rows)),
            contact_names=[list(s.names) for s in sets],
            alpha=alpha,
            contacts=tuple(contact.name for contact in scenario.contacts),
            contact_positions=contact_positions,
            contact_times=contact_times,
            solver=SolverHistory() if solver is None else solver,
            details=Details(jerk_plan=jerk_plan, closed_loop=closed_loop),
        )

    def __repr__(self) -> str:
        closed = " closed loop" if self.details.closed_loop is not None else ""
        return (
            f"<Trajectory {self.scenario} {self.method}{closed}: {self.status.value}, {len(self.t)} samples "
            f"over {float(self.t[-1]):g} s, {len(self.solver.iterations)} subproblems, "
            f"max residual {self.max_residual:.3g} N>"
        )

    @property
    def status(self) -> Status:
        """The verdict's status (``verdict.status``), read-only."""
        return self.verdict.status

    @property
    def max_residual(self) -> float:
        """The verdict's largest balance residual [N] (``verdict.max_residual``), read-only."""
        return self.verdict.max_residual

    @property
    def task(self) -> Task | None:
        """The verdict's task verdict (``verdict.task``), read-only."""
        return self.verdict.task

    @property
    def terminal(self) -> Terminal | None:
        """The verdict's capturability certificate (``verdict.terminal``), read-only."""
        return self.verdict.terminal

    @property
    def is_balanced(self) -> bool:
        """Whether the independent check passed (``verdict.is_balanced``)."""
        return self.verdict.is_balanced

    @property
    def flight_rows(self) -> NDArray[np.bool_]:
        """Acceleration rows with no active contact."""
        return np.array([len(points) == 0 for points in self.contact_points], dtype=bool)

    def point_forces(self) -> list[NDArray[np.float64]]:
        """The force on the robot of each active point, per acceleration row: ``(n_i, 3)`` [N], world
        frame, alpha_j (x_i - c_j), in the order of ``contact_points[i]``."""
        return point_forces(self.com, self.contact_points, self.alpha)

    def contact_force_table(self) -> dict[str, NDArray[np.float64]]:
        """The force on the robot of every contact: ``{name: (rows, 3)}`` [N], world frame, one row per
        acceleration row, zero while the contact is inactive; the stored ones for a loaded file that has them."""
        return force_table(self)

    def forces(self, name: str) -> NDArray[np.float64]:
        """The force on the robot of contact ``name`` at each acceleration row, ``(rows, 3)`` [N], world frame.

        Raises:
            KeyError: when no contact has that name.
        """
        table = self.contact_force_table()
        if name not in table:
            raise KeyError(f"no contact {name!r}; contacts: {', '.join(table)}")
        return table[name]

    def with_(self, **changes: Any) -> Trajectory:
        """A copy with some fields changed (the plan's, or a whole ``verdict``, ``solver`` or ``details``).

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

    def with_verdict(self, verdict: Verdict) -> Trajectory:
        """A copy judged by ``verdict`` (the old verdict dropped whole)."""
        return self.with_(verdict=verdict)

    def to_dict(self) -> dict[str, Any]:
        """The trajectory as a ``baloco-trajectory/1`` mapping (:func:`baloco.trajectory.io.to_dict`)."""
        return io.to_dict(self)

    def save(self, path: str | Path) -> None:
        """Write the trajectory as JSON (``baloco-trajectory/1``), whole or not at all: a failed write keeps
        the previous file and raises :class:`~baloco.exceptions.OutputError`; a link at ``path`` is replaced."""
        io.save(self, path)

    @classmethod
    def from_dict(cls, data: Any, source: str = "<memory>") -> Trajectory:
        """Read a ``baloco-trajectory/1`` mapping.

        Raises:
            TrajectoryFormatError: naming ``source`` and the offending key.
        """
        return io.from_dict(cls, data, source)

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory file.

        Raises:
            TrajectoryFormatError: when the file is missing, not JSON or not in the format.
        """
        return io.load(cls, path)


_FIELDS = frozenset(f.name for f in fields(Trajectory))


def _point_rows(scenario: Scenario, rows: int) -> tuple[NDArray[np.float64], ...]:
    """The points of each of ``scenario``'s first ``rows`` contact sets, one read-only copy per distinct set
    (rows of one phase share theirs), built once per scenario (a scenario does not change)."""
    return per_scenario(scenario, ("point rows", rows), lambda: _built_point_rows(scenario, rows))


def _built_point_rows(scenario: Scenario, rows: int) -> tuple[NDArray[np.float64], ...]:
    """The point rows of :func:`_point_rows`, built."""
    sets = scenario.contact_sets[:rows]
    copies = {id(s): s.points for s in sets}
    for name, points in copies.items():
        copies[name] = points.copy()
        copies[name].setflags(write=False)
    return tuple(copies[id(s)] for s in sets)
