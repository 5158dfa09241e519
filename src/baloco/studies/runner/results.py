"""What the studies measure and how they write it: claims beside measurements, timings, shared formatting.

Every section of ``baloco reproduce`` (:mod:`baloco.studies.paper.claims`, :mod:`baloco.studies.mpc.section`, ...)
adds to one :class:`Results`; :mod:`baloco.studies.paper.report` writes it as ``results.md`` and ``results.json``.
Study files are cleaned for JSON by :func:`baloco.trajectory.details.jsonable`, the trajectory format's own.
"""

from __future__ import annotations

import platform
import statistics
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...model import Scenario, weight
from ...trajectory import Trajectory
from ...trajectory.details import jsonable
from ...view import write_view

Progress = Callable[[str], None]


@dataclass(frozen=True)
class Claim:
    """One paper claim beside this run's measurement.

    Attributes:
        key: Short identifier, e.g. ``S3-J1-ratio``.
        paper: What the paper says.
        measured: What this run measured.
        holds: Whether the measurement supports the claim, ``None`` when not measured.
    """

    key: str
    paper: str
    measured: str
    holds: bool | None


@dataclass(frozen=True)
class Timing:
    """Wall times of repeated solves of one configuration.

    Attributes:
        label: What was solved, e.g. ``walk, 2 subproblems``.
        paper_ms: The paper's time [ms], ``None`` when it gives none.
        solver: The methods' own solve times (``solve_seconds``) [s].
        call: The method alone: the ``baloco.solve`` call with ``terminal=False`` (building the problem, the
            subproblems and the independent check, no certificate) [s].
        default: The default ``baloco.solve`` call, capturability certificate and contact warnings included [s],
            timed in turns with ``call``.
    """

    label: str
    paper_ms: float | None
    solver: list[float]
    call: list[float]
    default: list[float] = field(default_factory=list)

    @property
    def median_ms(self) -> float:
        """Median solver time [ms]."""
        return 1e3 * statistics.median(self.solver)


@dataclass(frozen=True)
class RunRecord:
    """What results.md and results.json say of one plan: its check verdict, in newtons and as a fraction of M|g|.

    Attributes:
        label: What was planned, e.g. ``walk, aqp, 2 subproblems (Fig. 2)``.
        scenario: The scenario's name.
        method: The planning method.
        status: The independent check's status (``balanced``, ``not_balanced``, ...).
        subproblems: How many convex subproblems the method solved.
        max_residual: The largest residual of the check [N].
        weight: The robot's weight M |g| [N], the paper's unit of residuals.
        unbalanced_times: The times of the rows the check does not balance [s].
        objectives: The method's objective after each subproblem.
    """

    label: str
    scenario: str
    method: str
    status: str
    subproblems: int
    max_residual: float
    weight: float
    unbalanced_times: list[float]
    objectives: list[float]

    @classmethod
    def of(cls, label: str, trajectory: Trajectory, scenario: Scenario) -> RunRecord:
        """The record of ``trajectory``, a plan of ``scenario``."""
        return cls(
            label,
            trajectory.scenario,
            trajectory.method,
            trajectory.status.value,
            len(trajectory.solver.iterations),
            float(trajectory.max_residual),
            weight(scenario),
            [float(t) for t in trajectory.verdict.unbalanced_times],
            [float(i.objective) for i in trajectory.solver.iterations],
        )

    @property
    def balanced(self) -> bool:
        """Whether the check balances every row."""
        return self.status == "balanced"

    @property
    def over_mg(self) -> float:
        """The largest residual as a fraction of M |g|."""
        return self.max_residual / self.weight


@dataclass
class Results:
    """Everything :func:`reproduce` measured, for ``results.md`` and ``results.json``: one per section of the run,
    kept in the run's state file as :meth:`to_dict` writes it, and joined in the sections' order (:meth:`extend`).
    """

    claims: list[Claim] = field(default_factory=list)
    timings: list[Timing] = field(default_factory=list)
    runs: list[RunRecord] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)
    views: dict[str, str] = field(default_factory=dict)  # figure file -> its 3D viewer file
    notes: list[str] = field(default_factory=list)
    observations: list[str] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    sections: list[tuple[str, list[str]]] = field(default_factory=list)

    def add_run(self, label: str, trajectory: Trajectory, scenario: Scenario) -> RunRecord:
        """Record ``trajectory`` (a plan of ``scenario``) for the check table; returns the record."""
        record = RunRecord.of(label, trajectory, scenario)
        self.runs.append(record)
        return record

    def extend(self, other: Results) -> None:
        """Append everything ``other`` holds (its numbers replace those of the same key)."""
        self.claims += other.claims
        self.timings += other.timings
        self.runs += other.runs
        self.figures += other.figures
        self.views.update(other.views)
        self.notes += other.notes
        self.observations += other.observations
        self.numbers.update(other.numbers)
        self.sections += other.sections

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready mapping that :meth:`from_dict` reads back to an equal ``Results``."""
        return {
            "claims": [asdict(c) for c in self.claims],
            "timings": [asdict(t) for t in self.timings],
            "runs": [asdict(r) for r in self.runs],
            "figures": [list(f) for f in self.figures],
            "views": dict(self.views),
            "notes": list(self.notes),
            "observations": list(self.observations),
            "numbers": jsonable(self.numbers),
            "sections": [[title, list(lines)] for title, lines in self.sections],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Results:
        """The ``Results`` that :meth:`to_dict` wrote."""
        return cls(
            claims=[Claim(**c) for c in data["claims"]],
            timings=[Timing(**t) for t in data["timings"]],
            runs=[RunRecord(**r) for r in data["runs"]],
            figures=[(what, name) for what, name in data["figures"]],
            views=dict(data["views"]),
            notes=list(data["notes"]),
            observations=list(data["observations"]),
            numbers=dict(data["numbers"]),
            sections=[(title, list(lines)) for title, lines in data["sections"]],
        )


def add_figure(
    results: Results,
    what: str,
    png: Path,
    scenario: Scenario | None = None,
    trajectories: Sequence[Trajectory] = (),
    labels: Sequence[str] | None = None,
) -> None:
    """List figure ``png`` under ``what``; with a scenario, also write its 3D viewer beside it (``.html``)."""
    results.figures.append((what, png.name))
    if scenario is not None:
        view = write_view(png.with_suffix(".html"), scenario, list(trajectories), labels=labels, title=what)
        results.views[png.name] = view.name


def median_p99_max(values: Sequence[float]) -> tuple[float, float, float]:
    """Median, 99th percentile and largest of ``values``: the studies' one percentile (numpy's linear
    interpolation between order statistics, so never above the largest)."""
    array = np.asarray(values, dtype=float)
    return float(np.median(array)), float(np.percentile(array, 99)), float(np.max(array))


def mm(value: float) -> str:
    """A length [m] written in millimetres."""
    return f"{value * 1e3:.1f} mm"


def range_ms(seconds: Sequence[float]) -> str:
    """The range of ``seconds`` written in milliseconds, ``min–max``."""
    return f"{1e3 * min(seconds):.2f}\u2013{1e3 * max(seconds):.2f}"


def residual_text(residual: float, scenario_weight: float) -> str:
    """A residual [N] in newtons, with its fraction of M |g| (the paper's unit) beside it."""
    return f"{residual:.4g} N ({residual / scenario_weight:.4g} M|g|)"


def status_text(trajectory: Trajectory, scenario: Scenario) -> str:
    """The check's verdict on ``trajectory`` with its largest residual and the first failing times."""
    text = f"{trajectory.status.value} (max residual {residual_text(trajectory.max_residual, weight(scenario))}"
    if trajectory.verdict.unbalanced_times:
        text += ", failing at t = " + ", ".join(f"{t:g}" for t in trajectory.verdict.unbalanced_times[:6])
        text += " s" if len(trajectory.verdict.unbalanced_times) <= 6 else " ... s"
    return text + ")"


def cpu_name() -> str:
    """The CPU model of this machine, for the reports."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()
