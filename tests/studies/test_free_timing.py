"""The free-timing study: its scenarios are what they say, and its verdicts are the one solve's."""

from __future__ import annotations

import pytest

from baloco import solve
from baloco.model import builtin_names
from baloco.model.timing import free_times
from baloco.studies.feasibility.timing import (
    TimingStudyOptions,
    case_names,
    free_touch_downs,
    pushed,
    shortened,
    timing_study,
)
from builders import builtin


@pytest.mark.parametrize("name", builtin_names())
def test_every_touch_down_is_free_around_its_time(name: str) -> None:
    """Each phase start after t = 0 becomes a free start whose range holds its time, spans at most twice the
    slack and lies in [0, duration]; nothing else is free, and the phases keep their times."""
    scenario = builtin(name)
    free = free_touch_downs(scenario, 0.2)
    starts = [(c.name, k) for c in scenario.contacts for k, p in enumerate(c.phases) if p.start > 0]
    found = free_times(free)
    assert [(f.contact, f.index) for f in found] == starts and not any(f.end for f in found)
    for f in found:
        t = scenario.contact(f.contact).phases[f.index].start
        assert f.range.contains(t) and f.range.max - f.range.min <= 0.4 + 1e-9
        assert f.range.min >= 0 and f.range.max <= scenario.duration + 1e-9
        assert free.contact(f.contact).phases[f.index].start == t


def test_a_shortened_walk_scales_every_time_on_its_grid() -> None:
    """walk x0.5: the duration and every phase time are half walk's, rounded to the 0.1 s grid."""
    walk, short = builtin("walk"), shortened(0.5)
    assert short.duration == pytest.approx(round(walk.duration * 0.5 / 0.1) * 0.1)
    for a, b in zip(walk.contacts, short.contacts, strict=True):
        for p, q in zip(a.phases, b.phases, strict=True):
            assert q.start == pytest.approx(round(p.start * 0.5 / 0.1) * 0.1)


@pytest.mark.slow
def test_the_study_reports_the_solves_verdicts() -> None:
    """A small study: each case's fixed and free verdicts are those of a fresh solve of the same scenarios,
    and walk (done as given) stays done with nothing moved."""
    options = TimingStudyOptions(builtins=("walk",), shortened=(0.6,), pushes=(0.5,), far=())
    study, lines = timing_study(options)
    cases = {c.name: c for c in study.cases}
    assert cases["walk"].fixed_done and cases["walk"].free_done and not cases["walk"].moved
    for name, scenario in (("walk x0.6", shortened(0.6)), ("walk pushed 0.5 m/s", pushed(0.5))):
        fresh_fixed, fresh_free = solve(scenario), solve(free_touch_downs(scenario, options.slack))
        assert cases[name].fixed_done == bool(fresh_fixed.task and fresh_fixed.task.done)
        assert cases[name].free_done == bool(fresh_free.task and fresh_free.task.done)
    assert any(line.startswith("| walk x0.6 |") for line in lines)


def test_the_main_job_plans_the_whole_study_but_the_cases_full_adds() -> None:
    """The main job's study is the whole study's cases in its order without those :meth:`full_only` names, and
    it plans every built-in and every shortened walk."""
    whole, main_job = case_names(TimingStudyOptions()), case_names(TimingStudyOptions.main_job())
    added = TimingStudyOptions.full_only()
    assert added and set(added) <= set(whole)
    assert main_job == [name for name in whole if name not in added]
    assert set(builtin_names()) <= set(main_job)
    assert {f"walk x{f:g}" for f in TimingStudyOptions().shortened} <= set(main_job)


def test_the_section_estimate_adds_what_full_adds() -> None:
    """reproduce's estimate of the section is the main job's for its cases, that plus the time of the cases
    ``--full`` adds for the whole study, and in between for a study of some of those."""
    from baloco.studies.feasibility.timing import FULL_ONLY_SECONDS
    from baloco.studies.reproduce import ESTIMATES, timing_estimate

    main_job = timing_estimate(TimingStudyOptions.main_job())
    assert main_job == pytest.approx(ESTIMATES["free-timing"])
    assert timing_estimate(TimingStudyOptions()) == pytest.approx(main_job + FULL_ONLY_SECONDS)
    one_more = TimingStudyOptions(pushes=(0.8, 0.9), far=TimingStudyOptions.main_job().far)
    added = len(TimingStudyOptions.full_only())
    assert timing_estimate(one_more) == pytest.approx(main_job + FULL_ONLY_SECONDS / added)
