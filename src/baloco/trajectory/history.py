"""How a method's solve went: its convex subproblems, why it stopped, and its wall time.

The ``termination``, ``message``, ``iterations`` and ``solve_seconds`` keys of
``baloco-trajectory/1`` (see ``docs/formats.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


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
class SolverHistory:
    """The solve behind a plan, as the method recorded it (none for a plan not made by a method).

    Attributes:
        iterations: One record per convex subproblem, in order.
        termination: Why the method stopped.
        message: Human-readable note, e.g. why a solve failed or how far the rows depart from their
            discretization (the independent check appends to it).
        seconds: Wall time of the whole solve [s] (the file's ``solve_seconds``).
    """

    iterations: tuple[Iteration, ...] = ()
    termination: Termination = Termination.CONVERGED
    message: str = ""
    seconds: float = 0.0

    def noted(self, note: str) -> SolverHistory:
        """This history with ``note`` appended to its message (after ``"; "`` when it has one)."""
        message = f"{self.message}; {note}" if self.message else note
        return SolverHistory(self.iterations, self.termination, message, self.seconds)
