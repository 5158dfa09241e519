"""Contact timing as a decision: the phase times a scenario gives as ranges, chosen by an outer search.

The switching times enter a method only through the per-sample contact sets
(:attr:`~baloco.model.Scenario.contact_sets`, the phase rule of :mod:`baloco.model.contacts`), and those
change only when a time crosses a sample: each free time (:func:`~baloco.model.timing.free_times`) therefore
takes the grid's times inside its range. :func:`choose_times` runs coordinate descent over them: from the
phases' times (a file's range: its middle), on the grid, each free time in turn is moved one period earlier,
and on while the plan's elastic objective (the check's sum |eps_i|^2, docs/diagnose.md) does not rise, keeping
the lowest; when that way lowered nothing, one period later and on (a line search on the grid that crosses
plateaus, such as a flight either way), each plan warm-started from the best so far; sweeps repeat (at most
:data:`MAX_SWEEPS`) until a sweep improves nothing, and the search stops at the first balanced plan. The
chosen times are the trajectory's ``contact_times``, and the one verdict judges the plan on the scenario made
at them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..exceptions import ScenarioError
from ..model import Scenario
from ..model.timing import FreeTime, chosen_times, free_times, with_free_times
from ..trajectory import Trajectory

MAX_SWEEPS = 2  # coordinate-descent sweeps over the free times
EXHAUSTIVE = 7  # a free time with at most this many grid times tries them all, else a line search
IMPROVEMENT = 1e-9  # [relative] a change of time is kept only when it lowers the objective by more


@dataclass(frozen=True)
class TimingChoice:
    """The outcome of :func:`choose_times`.

    Attributes:
        scenario: The scenario made at the chosen times (its ranges kept).
        plan: The plan of that scenario that the search kept (judged without a certificate).
        times: The chosen time of each free time [s], in :func:`~baloco.model.timing.free_times` order.
        plans: How many plans the search made.
    """

    scenario: Scenario
    plan: Trajectory
    times: tuple[float, ...]
    plans: int

    @property
    def contact_times(self) -> dict[str, tuple[tuple[float, float | None], ...]]:
        """The phase times of the contacts with a free time (the trajectory's ``contact_times``)."""
        return dict(chosen_times(self.scenario, free_times(self.scenario)))


def elastic_objective(plan: Trajectory) -> float:
    """sum |eps_i|^2 [N^2] of ``plan`` by the check's residuals (``inf`` before a check)."""
    residuals = plan.verdict.residuals
    return float("inf") if residuals is None else float(np.sum(np.square(np.nan_to_num(residuals, nan=1e30))))


def nominal_times(scenario: Scenario, free: tuple[FreeTime, ...]) -> tuple[float, ...]:
    """Each free time's grid time nearest the phase's time (a file's range: its middle)."""
    out = []
    for f in free:
        phase = scenario.contact(f.contact).phases[f.index]
        t = phase.end if f.end and phase.end is not None else phase.start
        out.append(_nearest(f.range.grid(scenario.dt), t))
    return tuple(out)


def _nearest(times: tuple[float, ...], t: float) -> float:
    return times[_nearest_index(times, t)]


def _nearest_index(times: tuple[float, ...], t: float) -> int:
    return min(range(len(times)), key=lambda k: abs(times[k] - t))


def choose_times(
    scenario: Scenario,
    plan: Callable[[Scenario, Trajectory | None], Trajectory],
    start: tuple[float, ...] | None = None,
) -> TimingChoice:
    """Coordinate descent over ``scenario``'s free times (see the module's docstring); ``plan(fixed,
    best)`` is the judged plan of the scenario made at some times, warm-started from the best plan so far
    (``None`` at first); ``start`` the times to start from (default :func:`nominal_times`).

    Raises:
        ScenarioError: when the starting times break the format's rules (overlapping phases).
    """
    free = free_times(scenario)
    times = nominal_times(scenario, free) if start is None else start
    made = with_free_times(scenario, free, times)
    best = plan(made, None)
    value, plans = elastic_objective(best), 1
    for _ in range(MAX_SWEEPS):
        improved = False
        for j, chosen in enumerate(free):
            grid = chosen.range.grid(scenario.dt)
            origin = _nearest_index(grid, times[j])
            for direction in (-1, 1):
                moved, here, level = False, origin, value
                while not best.is_balanced:
                    here += direction
                    if not 0 <= here < len(grid):
                        break
                    if len(grid) <= EXHAUSTIVE:
                        level = np.inf  # a small range: every time of it is tried, humps and all
                    trial = (*times[:j], grid[here], *times[j + 1 :])
                    try:
                        amended = with_free_times(scenario, free, trial)
                    except ScenarioError:
                        break  # an end before its start or overlapping phases: not a timing
                    found = plan(amended, best)
                    plans += 1
                    objective = elastic_objective(found)
                    if objective < value * (1 - IMPROVEMENT) or (found.is_balanced and not best.is_balanced):
                        times, made, best, value, moved = trial, amended, found, objective, True
                    elif objective > level * (1 + IMPROVEMENT):
                        break  # worse than the last time tried: the line search ends
                    level = objective  # no worse (a plateau, e.g. a flight either way): step on
                if moved:
                    improved = True
                    if len(grid) > EXHAUSTIVE:
                        break  # this way lowered it: the other way starts from higher ground
        if not improved or best.is_balanced:
            break
    return TimingChoice(made, best, times, plans)
