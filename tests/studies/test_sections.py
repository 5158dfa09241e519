"""Oracles for a run made of sections (``baloco reproduce``): each section is kept as it finishes, an interrupted
run keeps what it finished, and a resumed run keeps the finished sections whose inputs are the same."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import pytest

from baloco.exceptions import OptionError
from baloco.studies.runner.results import Claim, Progress, Results, RunRecord, Timing
from baloco.studies.runner.sections import (
    STATE_FILE,
    Event,
    Finished,
    Section,
    SectionUpdate,
    Writer,
    read_state,
    run_sections,
)


class SectionInterruptedError(Exception):
    """Raised by a section to simulate a run stopped in it."""


def filled(name: str, value: float) -> Results:
    """A Results holding one of everything, named after ``name``."""
    return Results(
        claims=[Claim(f"{name}-claim", "paper", f"measured {value}", True)],
        timings=[Timing(name, None, [value], [value], [])],
        runs=[RunRecord(f"{name} run", "walk", "aqp", "balanced", 2, value, 359.6, [], [1.0, value])],
        figures=[(name, f"{name}.png")],
        views={f"{name}.png": f"{name}.html"},
        notes=[f"{name} note"],
        observations=[],
        numbers={name: {"value": value, "list": [value, 2 * value]}},
        sections=[(name.title(), [f"line of {name}"])],
    )


class Recorder:
    """Section compute functions that record their calls and can be told to raise."""

    def __init__(self) -> None:
        self.called: list[str] = []
        self.failing: set[str] = set()

    def section(self, name: str, value: float, options: dict[str, float] | None = None) -> Section:
        def compute(out: Path, results: Results, progress: Progress) -> None:
            self.called.append(name)
            if name in self.failing:
                raise SectionInterruptedError(name)
            (out / f"{name}.png").write_bytes(b"figure")
            progress(f"{name} step")
            results.extend(filled(name, value))

        return Section(name, name.title(), options or {}, 1.0, compute)


def writer(log: list[tuple[list[str], list[str]]]) -> Writer:
    def write(folder: Path, results: Results, done: Sequence[Finished], missing: Sequence[Section]) -> None:
        log.append(([item.name for item in done], [s.name for s in missing]))
        (folder / "report.json").write_text(json.dumps(results.to_dict()))

    return write


def test_results_read_back_equal() -> None:
    """A Results written by ``to_dict`` through JSON reads back equal to what was written."""
    results = filled("a", 0.125)
    assert Results.from_dict(json.loads(json.dumps(results.to_dict()))) == results


def test_an_interrupted_run_keeps_its_finished_sections(tmp_path: Path) -> None:
    """A run whose third section raises keeps the two before it: the state file holds them with what they
    measured, the reports were written after each, and the error reaches the caller."""
    recorder = Recorder()
    recorder.failing = {"c"}
    plan = [recorder.section(n, v) for n, v in (("a", 1.0), ("b", 2.0), ("c", 3.0), ("d", 4.0))]
    log: list[tuple[list[str], list[str]]] = []
    with pytest.raises(SectionInterruptedError):
        run_sections(tmp_path, plan, writer(log), lambda _line: None, lambda _u: None)
    state = read_state(tmp_path)
    assert list(state) == ["a", "b"]
    assert state["a"].results == filled("a", 1.0) and state["b"].results == filled("b", 2.0)
    assert log == [(["a"], ["b", "c", "d"]), (["a", "b"], ["c", "d"])]
    assert Results.from_dict(json.loads((tmp_path / "report.json").read_text())).numbers == {
        "a": {"value": 1.0, "list": [1.0, 2.0]},
        "b": {"value": 2.0, "list": [2.0, 4.0]},
    }
    assert recorder.called == ["a", "b", "c"]


def test_a_resumed_run_keeps_finished_sections_without_computing_them(tmp_path: Path) -> None:
    """Resumed, the sections the interrupted run finished are not computed again and their recorded result is
    identical; the rest are computed, and the joined result is that of an uninterrupted run."""
    recorder = Recorder()
    recorder.failing = {"c"}
    values = (("a", 1.0), ("b", 2.0), ("c", 3.0), ("d", 4.0))
    with pytest.raises(SectionInterruptedError):
        run_sections(tmp_path, [recorder.section(n, v) for n, v in values], writer([]), print, lambda _u: None)
    before = json.loads((tmp_path / STATE_FILE).read_text())
    recorder.failing, recorder.called = set(), []
    updates: list[SectionUpdate] = []
    joined = run_sections(
        tmp_path,
        [recorder.section(n, v) for n, v in values],
        writer([]),
        lambda _line: None,
        updates.append,
        read_state(tmp_path),
    )
    assert recorder.called == ["c", "d"]
    after = json.loads((tmp_path / STATE_FILE).read_text())
    assert after["sections"][:2] == before["sections"]
    assert [(u.section.name, u.event) for u in updates] == [
        ("a", Event.KEPT),
        ("b", Event.KEPT),
        ("c", Event.STARTED),
        ("c", Event.FINISHED),
        ("d", Event.STARTED),
        ("d", Event.FINISHED),
    ]
    fresh = Results()
    for name, value in values:
        fresh.extend(filled(name, value))
    assert joined == fresh


def test_a_section_whose_options_changed_is_computed_again(tmp_path: Path) -> None:
    """A finished section is kept only with the same options: changed, it is computed again, and a section the
    new run no longer has is dropped from the state."""
    recorder = Recorder()
    first = [recorder.section("a", 1.0, {"repeats": 2}), recorder.section("b", 2.0), recorder.section("c", 3.0)]
    run_sections(tmp_path, first, writer([]), lambda _line: None, lambda _u: None)
    recorder.called = []
    second = [recorder.section("a", 5.0, {"repeats": 3}), recorder.section("b", 2.0)]
    joined = run_sections(tmp_path, second, writer([]), lambda _line: None, lambda _u: None, read_state(tmp_path))
    assert recorder.called == ["a"]
    assert list(read_state(tmp_path)) == ["a", "b"]
    assert joined.numbers["a"]["value"] == 5.0 and "c" not in joined.numbers


def test_time_left_scales_the_estimates_by_the_measured_load(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The time left after a section is the estimates of the sections after it times the ratio of the measured
    times to the estimates so far (a section estimated at 1 s that took 2x gives 2x the rest)."""

    def section(out: Path, results: Results, progress: Progress) -> None:
        pass

    plan = [Section(n, n, {}, e, section) for n, e in (("a", 0.5), ("b", 3.0), ("c", 1.0))]
    updates: list[SectionUpdate] = []
    ticks = iter(range(100))  # each section reads the clock twice: 1 s per section
    monkeypatch.setattr("baloco.studies.runner.sections.time.perf_counter", lambda: float(next(ticks)))
    run_sections(tmp_path, plan, writer([]), lambda _line: None, updates.append)
    finished = [u for u in updates if u.event is Event.FINISHED]
    assert [u.seconds for u in finished] == [1.0, 1.0, 1.0]
    # after a: took 1 s for 0.5 s estimated, so factor 2 on b and c's 4 s
    assert finished[0].left() == pytest.approx(2.0 * 4.0)
    # after b: 2 s for 3.5 s estimated, factor 4/7 on c's 1 s
    assert finished[1].left() == pytest.approx(2.0 / 3.5 * 1.0)
    assert finished[2].left() == 0.0


def test_resume_without_a_state_file_is_an_option_error(tmp_path: Path) -> None:
    """A folder with no state file of a run cannot be resumed: OptionError naming ``resume`` and the file."""
    with pytest.raises(OptionError) as error:
        read_state(tmp_path)
    assert error.value.option == "resume" and STATE_FILE in error.value.expected


@pytest.mark.slow
def test_an_interrupted_reproduce_keeps_its_sections_and_resume_continues(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``reproduce`` stopped in its third section (Ctrl-C in the stepping-stones study) leaves results.md (marked
    incomplete) and results.json with the paper's two sections; resumed, those two are not computed again (their
    compute functions would raise), their recorded results are identical, and the third is computed."""
    import baloco.studies.reproduce as main_job

    out = tmp_path / "results"
    small = {"repeats": 1, "mpc": False, "whole_body": False, "grasp": False, "stairs": None, "optimality": None}
    stepping = main_job.stepping_section

    def stopped(results: Results, progress: Progress) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(main_job, "stepping_section", stopped)
    with pytest.raises(KeyboardInterrupt):
        main_job.reproduce(out, **small)  # type: ignore[arg-type]
    assert "Incomplete run" in (out / "results.md").read_text()
    data = json.loads((out / "results.json").read_text())
    assert [s["name"] for s in data["sections"]] == ["paper-3", "paper-4"]
    assert "S3-J1-ratio" in {c["key"] for c in data["claims"]}
    assert any(c["key"].startswith("S4-balanced") for c in data["claims"])
    before = json.loads((out / STATE_FILE).read_text())["sections"]

    def never(*_args: object) -> None:
        raise AssertionError("a finished section was computed again")

    monkeypatch.setattr(main_job, "stepping_section", stepping)
    monkeypatch.setattr(main_job, "section3", never)
    monkeypatch.setattr(main_job, "section4", never)
    main_job.reproduce(out, resume=True, **small)  # type: ignore[arg-type]
    after = json.loads((out / STATE_FILE).read_text())["sections"]
    assert after[:2] == before and [s["name"] for s in after] == ["paper-3", "paper-4", "stepping"]
    assert "Incomplete run" not in (out / "results.md").read_text()
    assert "fig2_walk_aqp.png" in json.loads((out / "results.json").read_text())["figures"]
