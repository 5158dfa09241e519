"""Free contact timing as a study: which scenarios become done when their touch-downs are the planner's.

For each case the scenario is planned as given (*fixed*) and with every touch-down (each phase start after t =
0) free within ``slack`` of its time (*free*, :mod:`baloco.methods.timing`): over the built-ins and three
families of walks, *shortened* (every phase time and the duration scaled down), *pushed* (an initial CoM
velocity, a push just before t = 0) and *far* (the middle left step moved forward). Both plans are judged by
the one verdict; the free one on the scenario made at the times it chose.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from typing import Any

import numpy as np

from ... import solve
from ...exceptions import BalocoError
from ...model import Scenario, builtin_names, load_scenario
from ...model.ranges import TIME_DIGITS, TimeRange
from ..runner.results import Results

TITLE = "Free contact timing"


# The walks whose free search ends not done, 30-46 s of search each on a quiet machine (2 of the 3 minutes of the
# full study): left out of the main job's study, whose headline (what free timing makes done, and that it loses
# nothing) the others carry.
MAIN_JOB_PUSHES = (0.8,)
MAIN_JOB_FAR = (1.8,)
FULL_ONLY_SECONDS = 160.0  # the cases --full adds, on a quiet machine: 159.5 s in the last quiet run of the study


@dataclass(frozen=True)
class TimingStudyOptions:
    """What the study plans.

    Attributes:
        slack: How far each touch-down may move either way [s].
        builtins: The built-in scenarios planned (default: all).
        shortened: The factors walk's phase times and duration are scaled by.
        pushes: The initial forward CoM velocities [m/s] of the pushed walks.
        far: The x [m] of the far walks' middle left step (walk's: 0.495 m).
        method: The planning method.
    """

    slack: float = 0.3
    builtins: tuple[str, ...] | None = None
    shortened: tuple[float, ...] = (0.5, 0.4, 0.3)
    pushes: tuple[float, ...] = (0.8, 0.9, 1.0)
    far: tuple[float, ...] = (1.8, 2.0, 2.2)
    method: str = "aqp"

    @classmethod
    def quick(cls) -> TimingStudyOptions:
        """A small study: two built-ins, one shortened walk, and the pushed and far walks of the main job (each
        made done by free timing)."""
        return cls(builtins=("walk", "walk-hand"), shortened=(0.4,), pushes=MAIN_JOB_PUSHES, far=MAIN_JOB_FAR)

    @classmethod
    def main_job(cls) -> TimingStudyOptions:
        """The study of ``baloco reproduce``: every built-in, every shortened walk, and the pushed and far walks
        that free timing makes done (0.8 m/s, x = 1.8 m); ``--full`` plans the whole study (:meth:`full_only`
        names what it adds)."""
        return cls(pushes=MAIN_JOB_PUSHES, far=MAIN_JOB_FAR)

    @classmethod
    def full_only(cls) -> tuple[str, ...]:
        """The cases of the whole study (``--full``) that the main job's leaves out."""
        main = set(case_names(cls.main_job()))
        return tuple(name for name in case_names(cls()) if name not in main)


@dataclass(frozen=True)
class TimingCase:
    """One scenario planned with fixed and with free touch-downs.

    Attributes:
        name: The case.
        family: ``builtin``, ``shortened``, ``pushed`` or ``far``.
        fixed_done: Whether the fixed plan's task is done.
        free_done: Whether the free plan's task is done.
        fixed_seconds: The fixed solve's wall time [s].
        free_seconds: The free solve's wall time [s] (its search included).
        moved: The touch-downs the free plan moved, in words.
    """

    name: str
    family: str
    fixed_done: bool
    free_done: bool
    fixed_seconds: float
    free_seconds: float
    moved: tuple[str, ...]


@dataclass(frozen=True)
class TimingStudy:
    """The study's cases and what they add up to.

    Attributes:
        cases: Every case planned.
        newly_done: The cases done with free timing and not with fixed timing.
        lost: The cases done with fixed timing and not with free timing (none expected).
        median_ratio: The median over the cases of the free solve's wall time over the fixed one's.
    """

    cases: tuple[TimingCase, ...]
    newly_done: tuple[str, ...]
    lost: tuple[str, ...]
    median_ratio: float


def free_touch_downs(scenario: Scenario, slack: float) -> Scenario:
    """``scenario`` with every phase start after t = 0 free within ``slack`` [s] (a range kept inside the
    horizon), each made at the scenario's time until the planner chooses."""
    out = scenario
    for contact in scenario.contacts:
        phases = list(contact.phases)
        for k, phase in enumerate(phases):
            if phase.start > 0 and phase.start_range is None:
                low = round(max(0.0, phase.start - slack), TIME_DIGITS)
                high = round(min(scenario.duration, phase.start + slack), TIME_DIGITS)
                phases[k] = replace(phase, start_range=TimeRange(low, high))
        out = out.with_contact(contact.with_phases(phases))
    return out


def shortened(factor: float) -> Scenario:
    """walk with every phase time and the duration scaled by ``factor``, on its grid."""
    walk = load_scenario("walk")
    dt = walk.dt

    def on_grid(t: float) -> float:
        return round(round(t * factor / dt) * dt, TIME_DIGITS)

    contacts = tuple(
        contact.with_phases(
            [replace(p, start=on_grid(p.start), end=None if p.end is None else on_grid(p.end)) for p in contact.phases]
        )
        for contact in walk.contacts
    )
    return replace(walk, duration=on_grid(walk.duration), contacts=contacts, name=f"walk x{factor:g}")


def pushed(velocity: float) -> Scenario:
    """walk starting with the CoM moving forward at ``velocity`` [m/s]."""
    walk = load_scenario("walk")
    return replace(walk, initial_velocity=np.array([velocity, 0.0, 0.0]), name=f"walk pushed {velocity:g} m/s")


def far(x: float) -> Scenario:
    """walk with the left foot's middle step at ``x`` [m]."""
    return load_scenario("walk").move_phase("left_foot", 1, position=[x, 0.1, 0.0])


def case_names(options: TimingStudyOptions) -> list[str]:
    """The names of the study's cases, in its order."""
    return [name for name, _family, _make in study_cases(options)]


def study_cases(options: TimingStudyOptions) -> list[tuple[str, str, Callable[[], Scenario]]]:
    """Each case of the study: its name, its family and how to make its scenario."""
    o = options
    cases: list[tuple[str, str, Callable[[], Scenario]]] = []
    for name in o.builtins if o.builtins is not None else tuple(builtin_names()):
        cases.append((name, "builtin", partial(load_scenario, name)))
    cases += [(f"walk x{f:g}", "shortened", partial(shortened, f)) for f in o.shortened]
    cases += [(f"walk pushed {v:g} m/s", "pushed", partial(pushed, v)) for v in o.pushes]
    cases += [(f"walk far step x = {x:g} m", "far", partial(far, x)) for x in o.far]
    return cases


def run_case(name: str, family: str, scenario: Scenario, options: TimingStudyOptions) -> TimingCase:
    """Plan ``scenario`` fixed and with its touch-downs free."""
    free = free_touch_downs(scenario, options.slack)
    tick = time.perf_counter()
    fixed_plan = solve(scenario, options.method)
    fixed_seconds = time.perf_counter() - tick
    tick = time.perf_counter()
    free_plan = solve(free, options.method)
    free_seconds = time.perf_counter() - tick
    moved = []
    for contact, rows in (free_plan.contact_times or {}).items():
        given = scenario.contact(contact)
        for k, (start, _end) in enumerate(rows):
            before = given.phases[given.listed.index(k)].start
            if abs(start - before) > 1e-9:
                moved.append(f"{contact}[{k}] {before:g} -> {start:g} s")
    return TimingCase(
        name,
        family,
        bool(fixed_plan.task and fixed_plan.task.done),
        bool(free_plan.task and free_plan.task.done),
        fixed_seconds,
        free_seconds,
        tuple(moved),
    )


def timing_study(
    options: TimingStudyOptions | None = None, progress: Callable[[str], None] | None = None
) -> tuple[TimingStudy, list[str]]:
    """Run the study; its result and its section of ``results.md`` (markdown lines)."""
    o = options or TimingStudyOptions()
    say = progress or (lambda _line: None)
    cases = study_cases(o)
    solve(load_scenario("walk"), o.method)  # compiled kernels loaded before the first timed solve
    found = []
    for name, family, make in cases:
        say(f"free timing: {name}")
        try:
            found.append(run_case(name, family, make(), o))
        except BalocoError as error:  # a built-in this method refuses (e.g. its robot extra missing)
            say(f"  skipped {name}: {error}")
    study = TimingStudy(
        tuple(found),
        tuple(c.name for c in found if c.free_done and not c.fixed_done),
        tuple(c.name for c in found if c.fixed_done and not c.free_done),
        statistics.median(c.free_seconds / c.fixed_seconds for c in found) if found else float("nan"),
    )
    return study, timing_markdown(study, o)


def timing_markdown(study: TimingStudy, options: TimingStudyOptions) -> list[str]:
    """The section's lines."""
    lines = [
        f"Each scenario planned with {options.method} as given (*fixed*) and with every touch-down free within "
        f"+-{options.slack:g} s (*free*: the planner's coordinate descent over the grid, docs/diagnose.md); both "
        "judged by the one verdict, the free plan at the times it chose. *shortened*: walk with every phase time "
        "and the duration scaled; *pushed*: walk with an initial forward CoM velocity; *far*: walk with its middle "
        "left step moved forward to x. Wall times of one run.",
        "",
        "| case | family | done (fixed / free) | fixed [ms] | free [ms] | free / fixed | touch-downs moved |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in study.cases:
        lines.append(
            f"| {c.name} | {c.family} | {'yes' if c.fixed_done else 'no'} / {'yes' if c.free_done else 'no'} | "
            f"{c.fixed_seconds * 1e3:.0f} | {c.free_seconds * 1e3:.0f} | {c.free_seconds / c.fixed_seconds:.2g} | "
            f"{'; '.join(c.moved) or '-'} |"
        )
    lines += [
        "",
        f"Done with free timing and not with fixed timing: {len(study.newly_done)} of {len(study.cases)} "
        f"({', '.join(study.newly_done) or 'none'}); done with fixed and not with free: {len(study.lost)} "
        f"({', '.join(study.lost) or 'none'}). Median cost ratio free / fixed: {study.median_ratio:.3g}.",
    ]
    if options == TimingStudyOptions.main_job():
        lines += [
            "",
            f"The main job leaves out {', '.join(TimingStudyOptions.full_only())}, whose searches end not done "
            f"(31-46 s each on a quiet 2-core machine); `baloco reproduce --full` plans them too, about "
            f"{FULL_ONLY_SECONDS / 60:.1f} minutes more.",
        ]
    return lines


def timing_section(results: Results, progress: Callable[[str], None], options: TimingStudyOptions) -> None:
    """Run the study and add its section and numbers to ``results``."""
    study, lines = timing_study(options, progress)
    results.sections.append((TITLE, lines))
    numbers: dict[str, Any] = {
        "cases": [c.__dict__ for c in study.cases],
        "newly_done": list(study.newly_done),
        "lost": list(study.lost),
        "median_ratio": study.median_ratio,
    }
    results.numbers["free_timing"] = numbers
