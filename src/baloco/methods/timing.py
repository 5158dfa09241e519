"""Contact timing as a decision: the phase times a scenario gives as ranges, chosen by an outer search.

The switching times enter a method only through the per-sample contact sets
(:attr:`~baloco.model.Scenario.contact_sets`, the phase rule of :mod:`baloco.model.contacts`), and those change
only when a time crosses a sample: each free time (:func:`~baloco.model.timing.free_times`) therefore takes
the grid's times inside its range. :func:`choose_times` runs coordinate descent over them: from the
phases' times (a file's range: its middle), on the grid, each free time in turn is set to every time of its
range and kept where the plan's elastic objective (the check's sum |eps_i|^2, docs/diagnose.md) is lowest,
each plan warm-started from the best so far; sweeps repeat until a sweep improves nothing or a plan is
balanced. The chosen times are the trajectory's ``contact_times``, and the one verdict judges the plan on
the scenario made at them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..exceptions import ScenarioError
from ..model import Scenario
from ..model.timing import FreeTime, chosen_times, free_times, with_free_times
from ..trajectory import Trajectory

MAX_SWEEPS = 3  # coordinate-descent sweeps over the free times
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
    return min(times, key=lambda s: abs(s - t))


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
            if best.is_balanced:
                break
            for t in chosen.range.grid(scenario.dt):
                if abs(t - times[j]) < 1e-9:
                    continue
                trial = (*times[:j], t, *times[j + 1 :])
                try:
                    amended = with_free_times(scenario, free, trial)
                except ScenarioError:
                    continue  # an end before its start or overlapping phases: not a timing
                found = plan(amended, best)
                plans += 1
                objective = elastic_objective(found)
                if objective < value * (1 - IMPROVEMENT) or (found.is_balanced and not best.is_balanced):
                    times, made, best, value, improved = trial, amended, found, objective, True
                    if best.is_balanced:
                        break
        if not improved or best.is_balanced:
            break
    return TimingChoice(made, best, times, plans)
