"""``diagnose``: why a scenario's plan is not done, and the smallest repairs that make it done, verified.

:func:`diagnose` plans the scenario (the elastic form: :mod:`.elastic`), relaxes each bound in turn to see
which binds, ranks the contact phases near the unbalanced samples by how much a small change of each lowers
the objective, and searches the repairs of the best ranked ones and of the whole task (:mod:`.repairs`):
every repair is the amended scenario planned done by the one solve and its independent check.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from functools import partial
from typing import Any

from ...exceptions import ScenarioError
from ...model import ComLimits, Scenario
from ...model.ranges import TIME_DIGITS
from ..registry import DEFAULT_METHOD
from .elastic import Planner, bindings, is_done, move_directions, objective, ranking, relevant_phases
from .repairs import Amendment, RepairBounds, axis_name, global_amendments, move, retimed, search, snapped
from .report import Binding, Bound, Diagnosis, DiagnosisStatus, Repair, Sensitivity, write_diagnosis

__all__ = [
    "Binding",
    "Bound",
    "Diagnosis",
    "DiagnosisStatus",
    "Repair",
    "RepairBounds",
    "Sensitivity",
    "diagnose",
    "write_diagnosis",
]


def _no_limits(_scenario: Scenario) -> ComLimits | None:
    return None


def diagnose(
    scenario: Scenario,
    method: str = DEFAULT_METHOD,
    *,
    limits_for: Callable[[Scenario], ComLimits | None] = _no_limits,
    robot: bool = False,
    bounds: RepairBounds | None = None,
    **options: Any,
) -> Diagnosis:
    """Diagnose ``scenario`` planned with ``method`` (its ``options``), within the CoM limits
    ``limits_for`` gives each (amended) scenario (a robot's, ``robot`` true: then the CoM heights are also
    lowered as a repair), the repairs searched within ``bounds``.

    Raises:
        OptionError: for an unknown method or a bad option.
    """
    b = bounds or RepairBounds()
    planner = Planner(method, limits_for, dict(options))
    plan = planner(scenario)
    name = scenario.name
    if is_done(plan):
        assert plan is not None
        return Diagnosis(name, method, DiagnosisStatus.DONE, (), (), objective(plan), (), (), (), (), planner.solves)
    base = objective(plan)
    times = () if plan is None else tuple(round(t, 9) for t in plan.verdict.unbalanced_times)
    residuals: tuple[float, ...] = ()
    if plan is not None and plan.verdict.residuals is not None:
        rows = [round(t / scenario.dt) for t in times]
        residuals = tuple(float(plan.verdict.residuals[i]) for i in rows)
    reasons = () if plan is None or plan.task is None else plan.task.reasons
    found_bindings = bindings(planner, scenario, base, robot)
    phases = relevant_phases(scenario, times or tuple(scenario.times))
    directions = {p: move_directions(scenario, plan, *p, times or tuple(scenario.times)) for p in phases}
    changes = {p: _small_changes(scenario, *p, directions[p], b) for p in phases}
    ranked = ranking(planner, scenario, changes)
    order = list(dict.fromkeys((s.contact, s.phase) for s in ranked))[: b.phases]
    amendments: list[Amendment] = []
    for name_k in order:
        tried: list[tuple[float, float, float]] = []
        for direction in directions[name_k]:
            raw = (float(direction[0]), float(direction[1]), float(direction[2]))
            for way in (snapped(direction), raw):
                if way not in tried:
                    tried.append(way)
                    amendments.append(move(scenario, *name_k, way, b.radius))
        amendments += retimed(scenario, *name_k, b.max_shift)
    amendments += global_amendments(scenario, b, robot)
    repairs: dict[str, Repair] = {}  # by words: two directions that snap to one axis make one repair
    for amendment in amendments:
        found = search(planner, amendment, b.steps)
        if found is not None and (found.words not in repairs or found.amount < repairs[found.words].amount):
            repairs[found.words] = found
    status = DiagnosisStatus.REPAIRED if repairs else DiagnosisStatus.UNREPAIRED
    return Diagnosis(
        name,
        method,
        status,
        times,
        residuals,
        base,
        tuple(reasons),
        found_bindings,
        ranked,
        tuple(repairs.values()),
        planner.solves,
    )


def _small_changes(
    scenario: Scenario, name: str, k: int, directions: list[Any], bounds: RepairBounds
) -> dict[str, Scenario | None]:
    """The small changes of phase ``k`` of ``name`` the ranking plans: a move by the radius along each of
    ``directions``, its end two periods later, its start two periods earlier, and the phase removed."""
    contact = scenario.contact(name)
    phase = contact.phases[k]
    tried: dict[str, Callable[[], Scenario]] = {}
    for direction in directions:
        tried[f"move toward {axis_name(direction)}"] = partial(
            scenario.move_phase, name, k, position=phase.position + bounds.radius * direction
        )
    if phase.end is not None:
        tried["extend"] = partial(scenario.move_phase, name, k, end=round(phase.end + 2 * scenario.dt, TIME_DIGITS))
    if phase.start > 0:
        earlier = round(max(0.0, phase.start - 2 * scenario.dt), TIME_DIGITS)
        tried["earlier"] = partial(scenario.move_phase, name, k, start=earlier)
    if len(contact.phases) > 1:
        kept = contact.phases[:k] + contact.phases[k + 1 :]
        tried["remove"] = lambda: scenario.with_contact(replace(contact, phases=kept))
    out: dict[str, Scenario | None] = {}
    for change, make in tried.items():
        try:
            out[change] = make()
        except ScenarioError:
            out[change] = None
    return out
