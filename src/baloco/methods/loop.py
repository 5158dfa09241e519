"""The bookkeeping every method's subproblem loop shares.

One meaning of the subproblem count in every method: ``subproblems=N``
solves exactly N subproblems (no early stop); otherwise the loop stops on the
method's own test, after at most ``max_subproblems``. The loop times each
subproblem, records it as an :class:`Iteration`, reports it to ``progress``,
turns a :class:`SolverError` (or numpy's ``LinAlgError``) into ``Termination.SOLVER_FAILED`` (the last
iterate is kept) and words the termination. It only builds the trajectory: its verdict is
:func:`baloco.methods.solve`'s, by the independent balance check.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import SolverError
from ..model import Scenario
from ..trajectory import Discretization, Iteration, SolverHistory, Termination, Trajectory

Progress = Callable[[Iteration], None]


@dataclass(frozen=True)
class Outcome:
    """What one subproblem step reports to the loop.

    Attributes:
        objective: The method's objective after it.
        max_violation_ratio: Largest violation after it, as a fraction of M |g|.
        kind: Which subproblem it was.
        converged: Whether the method's stopping test holds after it.
    """

    objective: float
    max_violation_ratio: float
    kind: str
    converged: bool


@dataclass
class SubproblemLoop:
    """Runs a method's subproblems and keeps what the trajectory records of them.

    Attributes:
        method: Name of the method, for its errors.
        subproblems: Exact number of subproblems, or ``None`` to stop on the method's test.
        max_subproblems: Cap when stopping on the method's test.
        progress: Called after every subproblem with its record.
    """

    method: str
    subproblems: int | None
    max_subproblems: int
    progress: Progress | None = None
    history: list[Iteration] = field(default_factory=list)
    termination: Termination = Termination.SUBPROBLEM_LIMIT
    failure: SolverError | None = None
    started: float = field(default_factory=time.perf_counter)

    @property
    def count(self) -> int:
        """How many subproblems the loop may solve."""
        return self.subproblems if self.subproblems is not None else self.max_subproblems

    def run(self, step: Callable[[int], Outcome]) -> None:
        """Call ``step(k)`` for k = 0, 1, ... until the count, the method's test or a solver failure."""
        for k in range(self.count):
            tick = time.perf_counter()
            try:
                outcome = step(k)
            except SolverError as error:
                self.termination, self.failure = Termination.SOLVER_FAILED, error
                return
            except np.linalg.LinAlgError as error:
                self.termination = Termination.SOLVER_FAILED
                self.failure = SolverError(self.method, f"numpy linear algebra: {error}")
                return
            record = Iteration(outcome.objective, outcome.max_violation_ratio, time.perf_counter() - tick, outcome.kind)
            self.history.append(record)
            if self.progress is not None:
                self.progress(record)
            if self.subproblems is None and outcome.converged:
                self.termination = Termination.CONVERGED
                return

    def message(self, unmet: Callable[[], str], fallback: str = "the first guess") -> str:
        """Why the loop stopped, in words.

        ``unmet()`` says which stopping test failed at the cap; ``fallback``
        names the trajectory returned when the first subproblem fails.
        """
        done = len(self.history)
        if self.failure is not None:
            kept = fallback if done == 0 else f"subproblem {done}'s"
            return f"subproblem {done + 1} failed ({self.failure.reason}); the trajectory is {kept}"
        if self.termination is Termination.CONVERGED:
            return ""
        if self.subproblems is not None:
            return f"stopped after the requested {self.subproblems} subproblems"
        return f"{done} subproblems (the cap): {unmet()}"

    def result(
        self,
        scenario: Scenario,
        method: str,
        discretization: Discretization,
        com: NDArray[np.float64],
        com_velocity: NDArray[np.float64],
        com_acceleration: NDArray[np.float64],
        alpha: list[NDArray[np.float64]],
        unmet: Callable[[], str],
        fallback: str = "the first guess",
        **details: Any,
    ) -> Trajectory:
        """The planned trajectory with the loop's records (not judged).

        ``unmet`` and ``fallback`` word the message (see :meth:`message`);
        ``details`` are further arguments of :meth:`Trajectory.planned` (e.g. ``jerk_plan``).
        """
        return Trajectory.planned(
            scenario,
            method,
            discretization,
            com=com,
            com_velocity=com_velocity,
            com_acceleration=com_acceleration,
            alpha=alpha,
            solver=SolverHistory(
                tuple(self.history), self.termination, self.message(unmet, fallback), time.perf_counter() - self.started
            ),
            **details,
        )
