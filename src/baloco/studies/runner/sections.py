"""A study run made of sections, each written as it finishes, so that an interrupted run keeps what it finished.

A :class:`Section` is one part of ``baloco reproduce``: a name, the inputs its result depends on (its options and
baloco's version), an estimate of its time, and the function that computes it into a fresh
:class:`~baloco.studies.runner.results.Results`. :func:`run_sections` computes the sections in order; after each it
writes the run's state file (:data:`STATE_FILE`: every finished section's inputs, time and results) and the
reports, each atomically (:func:`baloco.files.write_file`). With ``resume`` it reads the state file of an earlier
run and keeps each finished section whose inputs are the same (its compute function is not called), computing the
others.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from enum import Enum
from pathlib import Path
from typing import Any

from ... import __version__
from ...exceptions import OptionError
from ...files import write_file
from ...trajectory.details import jsonable
from .results import Progress, Results

STATE_FILE = "reproduce.json"
STATE_FORMAT = "baloco-reproduce-state/1"


@dataclass(frozen=True)
class Section:
    """One section of a run.

    Attributes:
        name: Its key in the state file, e.g. ``mpc``.
        title: What it computes, for progress lines.
        options: The inputs its result depends on besides baloco's version (JSON-ready).
        estimate: Its time on a quiet 2-core machine [s], for the estimate of the time left.
        compute: Fills a fresh ``Results`` (and writes its figures into the folder).
    """

    name: str
    title: str
    options: Mapping[str, Any]
    estimate: float
    compute: Callable[[Path, Results, Progress], None]

    @property
    def inputs(self) -> dict[str, Any]:
        """What a finished section must have been computed from to be kept by a resumed run."""
        return {"version": __version__, "options": jsonable(dict(self.options))}


class Event(Enum):
    """What a section update says."""

    STARTED = "started"
    FINISHED = "finished"
    KEPT = "kept"


@dataclass(frozen=True)
class SectionUpdate:
    """A section starting, finishing, or kept from an earlier run, with the estimate of the run's time left.

    Attributes:
        index: The section's place in the run, from 1.
        count: How many sections the run has.
        section: The section.
        event: What happened.
        seconds: The section's time [s] (finished or kept), ``None`` when it starts.
        started: When it started (``time.monotonic``).
        expected: Its estimated time on this machine [s]: its quiet-machine estimate times the load factor.
        after: The estimated time of the sections after it on this machine [s].
    """

    index: int
    count: int
    section: Section
    event: Event
    seconds: float | None
    started: float
    expected: float
    after: float

    def left(self, now: float | None = None) -> float:
        """Estimated time left in the run [s] at ``now`` (``time.monotonic``, default now)."""
        if self.event is not Event.STARTED:
            return self.after
        elapsed = (time.monotonic() if now is None else now) - self.started
        return max(self.expected - elapsed, 0.0) + self.after


@dataclass(frozen=True)
class Finished:
    """A finished section as the state file keeps it.

    Attributes:
        name: The section's name.
        inputs: What it was computed from (:attr:`Section.inputs`).
        seconds: Its time [s].
        results: What it measured.
    """

    name: str
    inputs: dict[str, Any]
    seconds: float
    results: Results

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping."""
        return {"name": self.name, "inputs": self.inputs, "seconds": self.seconds, "results": self.results.to_dict()}


def read_state(folder: Path) -> dict[str, Finished]:
    """The finished sections of the run in ``folder``, by name.

    Raises:
        OptionError: (option ``resume``) when ``folder`` holds no readable state file of a run.
    """
    path = folder / STATE_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != STATE_FORMAT:
            raise ValueError(f"format {data.get('format')!r}")
        return {
            item["name"]: Finished(
                item["name"], item["inputs"], float(item["seconds"]), Results.from_dict(item["results"])
            )
            for item in data["sections"]
        }
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise OptionError(
            "resume", f"a folder written by baloco reproduce, with a readable {STATE_FILE} ({path}: {exc})"
        ) from None


def _write_state(folder: Path, finished: Sequence[Finished]) -> None:
    data = {"format": STATE_FORMAT, "sections": [f.to_dict() for f in finished]}
    write_file(folder / STATE_FILE, json.dumps(data, indent=1) + "\n")


Writer = Callable[[Path, Results, Sequence[Finished], Sequence[Section]], None]


def run_sections(
    folder: Path,
    sections: Sequence[Section],
    write: Writer,
    progress: Progress,
    updates: Callable[[SectionUpdate], None],
    earlier: Mapping[str, Finished] | None = None,
) -> Results:
    """Compute ``sections`` in order into ``folder``; after each, write the state file and call ``write`` (the
    reports) with the joined results, the finished sections and those still to run. A section of ``earlier``
    (an earlier run's state) with the same inputs is kept, not computed. Returns the joined results."""
    done: list[Finished] = []
    measured = [0.0, 0.0]  # this run's computed sections: their times and their estimates, for the load factor

    def estimate(rest: Sequence[Section]) -> float:
        factor = measured[0] / measured[1] if measured[1] > 0 else 1.0
        return factor * sum(s.estimate for s in rest)

    for k, section in enumerate(sections):
        rest = sections[k + 1 :]
        kept = (earlier or {}).get(section.name)
        started = time.monotonic()
        if kept is not None and kept.inputs == section.inputs:
            done.append(kept)
            update = SectionUpdate(k + 1, len(sections), section, Event.KEPT, kept.seconds, started, 0.0, 0.0)
        else:
            updates(
                SectionUpdate(
                    k + 1, len(sections), section, Event.STARTED, None, started, estimate([section]), estimate(rest)
                )
            )
            fresh = Results()
            tick = time.perf_counter()
            section.compute(folder, fresh, progress)
            seconds = time.perf_counter() - tick
            # read back as the state file keeps it, so that a kept section reports exactly what a computed one does
            done.append(Finished(section.name, section.inputs, seconds, Results.from_dict(fresh.to_dict())))
            measured[0] += seconds
            measured[1] += section.estimate
            update = SectionUpdate(k + 1, len(sections), section, Event.FINISHED, seconds, started, 0.0, 0.0)
        _write_state(folder, done)
        write(folder, joined(done), done, rest)
        updates(replace(update, after=estimate(rest)))
    return joined(done)


def joined(finished: Sequence[Finished]) -> Results:
    """The results of ``finished`` joined in their order."""
    results = Results()
    for item in finished:
        results.extend(item.results)
    return results
