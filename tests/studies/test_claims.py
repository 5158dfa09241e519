"""The figures the docs quote from runs are those of a committed ``baloco reproduce`` run (``docs/results.json``,
``docs/results.md``), and that run is current; the speed figures, those of a committed ``baloco bench`` run
(``docs/bench.json``).

A quoted figure is marked where it stands, right after the number (or after its unit):

- ``16.9<!-- claim: numbers.grasp.survived.fppsca.grasp -->``: the figure equals the value at that path of
  docs/results.json (``bench:PATH``: of docs/bench.json), rounded as quoted (as many decimals, or significant
  digits in ``e`` notation). A path is dotted keys; ``[KEY]`` is a key holding dots or a list index,
  ``[field=value&other=value]`` the one list item whose fields have those values, a final ``#`` the length.
  ``*1e3`` after the path scales the value (m to mm, say), ``~20%`` accepts the figure within that relative
  tolerance (a time of the committed run);
- ``<!-- claim-table: TITLE -->`` on the line before a markdown table: every row of the table is a row of
  docs/results.md's section TITLE;
- ``<!-- input -->`` after a figure that is an input of the run (a push time, a bisection step), not a result;
- ``<!-- generated: NAME -->`` ... ``<!-- end generated: NAME -->``: a block that benchmarks/bench_tables.py
  (docs/benchmarks.md, from docs/bench.json) or benchmarks/robot_tables.py (docs/robot.md, from docs/results.json)
  writes, its figures marked as claims; ``--check`` says whether the block is still what the committed run gives
  (the words too: survived, met, the rows).

In every doc of :data:`QUOTING` every figure of the shapes runs quote (N ms, N s, N N s, N mm, N %, Nx) must be
marked. Refresh the run with ``baloco reproduce --out results && cp results/results.json results/results.md docs/``
and update the figures the test then names; ``PYTHONPATH=src python benchmarks/refresh_claims.py`` rewrites the marked
figures and the generated blocks (benchmarks/README.md).
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from baloco.studies.reproduce import reproduce
from baloco.studies.runner.results import median_p99_max

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
RESULTS_JSON = ROOT / "docs" / "results.json"
RESULTS_MD = ROOT / "docs" / "results.md"
BENCH_JSON = ROOT / "docs" / "bench.json"
SOURCES = {"": RESULTS_JSON, "bench:": BENCH_JSON}  # a claim's path prefix: the committed run it quotes

# Every doc but docs/results.md (which is the run) quotes only the committed runs: each figure of a run's shape in
# it is marked (a claim, or an input); earlier runs' figures belong to git history, not to the pages.
QUOTING = [path for path in DOCS if path != RESULTS_MD]
GENERATORS = ("benchmarks/bench_tables.py", "benchmarks/robot_tables.py")  # the scripts of the generated blocks

CLAIM = re.compile(
    r"<!-- claim: (?P<source>bench:)?(?P<path>.+?)(?: \*(?P<scale>[0-9.e+-]+))?(?: ~(?P<tolerance>[0-9.]+)%)? -->"
)
TABLE = re.compile(r"^<!-- claim-table: (?P<title>.+?) -->$")
BLOCK = re.compile(r"^<!-- (?P<end>end )?generated: (?P<name>[\w.-]+) -->$")
FIGURE = r"-?\d+(?:\.\d+)?(?:e[+-]?\d+)?"
QUOTED = re.compile(rf"(?P<figure>{FIGURE})(?: ?(?:N s|ms|mm|s|%|m|N|x))?$")
SHAPE = re.compile(rf"(?<![\w.=-])(?P<figure>{FIGURE})(?P<unit> ?(?:N s|ms|mm|s|%)(?![\w])|x(?![\w]))")
MARK = re.compile(r"\s*<!-- (?:claim: .+?|input) -->")
STEP = re.compile(r"\.?([^.\[\]#]+)|\[([^\]]*)\]|(#)")


@dataclass(frozen=True)
class Quote:
    """A marked figure: where it is, what it says, and the value it claims."""

    where: str
    figure: str
    path: str
    scale: float
    tolerance: float | None
    source: Path = RESULTS_JSON


@cache
def committed(source: Path) -> dict[str, Any]:
    """The committed run ``source`` (docs/results.json or docs/bench.json)."""
    data: dict[str, Any] = json.loads(source.read_text(encoding="utf-8"))
    return data


def resolve(data: Any, path: str) -> Any:
    """The value at ``path`` (the marker's syntax) of ``data``; KeyError naming the step that leads nowhere."""
    value = data
    for key, bracket, length in STEP.findall(path):
        if length:
            value = len(value)
        elif key:
            value = value[key]
        elif "=" in bracket and isinstance(value, list):
            wanted = [condition.split("=", 1) for condition in bracket.split("&")]
            found = [item for item in value if all(str(item.get(field)) == text for field, text in wanted)]
            if len(found) != 1:
                raise KeyError(f"{path}: {len(found)} items with {bracket}")
            value = found[0]
        else:
            value = value[int(bracket)] if isinstance(value, list) else value[bracket]
    return value


def rounded_as(figure: str, value: float) -> str:
    """``value`` written as ``figure`` is: as many decimals, or significant digits in ``e`` notation."""
    mantissa, _, exponent = figure.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return f"{value:.{decimals}e}" if exponent else f"{value:.{decimals}f}"


def agrees(quote: Quote, value: Any) -> bool:
    """Whether the quoted figure is the value (scaled, rounded as quoted, or within the tolerance)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or value is None:
        return False
    scaled = float(value) * quote.scale
    if quote.tolerance is not None:
        return abs(float(quote.figure) - scaled) <= quote.tolerance / 100 * abs(scaled)
    return math.isclose(float(rounded_as(quote.figure, scaled)), float(quote.figure), rel_tol=1e-12, abs_tol=0.0)


def lines_of(path: Path) -> Iterator[tuple[int, str]]:
    """Numbered lines of a doc outside fenced code blocks."""
    fenced = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if line.startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            yield number, line


def prose(line: str) -> str:
    """``line`` with its inline code spans blanked (same length): code quotes the syntax, not a figure."""
    return re.sub(r"`[^`]*`", lambda code: " " * len(code.group(0)), line)


def quotes() -> list[Quote]:
    """Every marked figure of README and docs/."""
    found = []
    for doc in DOCS:
        for number, text in lines_of(doc):
            line = prose(text)
            for match in CLAIM.finditer(line):
                before = QUOTED.search(line[: match.start()].rstrip())
                where = f"{doc.relative_to(ROOT)}:{number}"
                assert before is not None, f"{where}: no figure before {match.group(0)}"
                scale = float(match["scale"]) if match["scale"] else 1.0
                tolerance = float(match["tolerance"]) if match["tolerance"] else None
                source = SOURCES[match["source"] or ""]
                found.append(Quote(where, before["figure"], match["path"], scale, tolerance, source))
    return found


def heading_level(line: str) -> int:
    level = len(line) - len(line.lstrip("#"))
    return level if level and line[level : level + 1] == " " else 0


def section(lines: list[tuple[int, str]], heading: str) -> list[tuple[int, str]]:
    """The lines under the markdown ``heading`` (any level) up to the next heading of its level or higher."""
    for k, (_, line) in enumerate(lines):
        level = heading_level(line)
        if level and line[level:].strip() == heading:
            body = []
            for item in lines[k + 1 :]:
                other = heading_level(item[1])
                if other and other <= level:
                    break
                body.append(item)
            return body
    raise AssertionError(f"no section {heading!r}")


def table_rows(lines: list[str], start: int) -> list[str]:
    """The rows of the markdown table starting at or after ``start``, normalised (cells stripped)."""
    rows = []
    for line in lines[start:]:
        if line.startswith("|"):
            rows.append(normalised(line))
        elif rows or line.strip():
            break
    return rows


def normalised(row: str) -> str:
    return "|".join(cell.strip() for cell in re.split(r"(?<!\\)\|", MARK.sub("", row)))


def claim_tables() -> list[tuple[str, str, list[str]]]:
    """Every table of README and docs/ marked ``claim-table``: where, the results.md section, its rows."""
    found = []
    for doc in DOCS:
        lines = list(lines_of(doc))
        texts = [line for _, line in lines]
        for k, (number, line) in enumerate(lines):
            match = TABLE.match(line.strip())
            if match:
                found.append((f"{doc.relative_to(ROOT)}:{number}", match["title"], table_rows(texts, k + 1)))
    return found


def results_md_section(title: str) -> set[str]:
    lines = list(enumerate(RESULTS_MD.read_text(encoding="utf-8").splitlines(), start=1))
    return {normalised(line) for _, line in section(lines, title) if line.startswith("|")}


def test_every_marked_figure_is_the_committed_runs() -> None:
    """Each figure marked ``claim`` in README and docs/ is the value its path names in its committed run
    (docs/results.json, or docs/bench.json for ``bench:``), rounded as quoted (or within its stated tolerance)."""
    found = quotes()
    assert len(found) > 20
    wrong = []
    for quote in found:
        name = quote.source.relative_to(ROOT)
        try:
            value = resolve(committed(quote.source), quote.path)
        except (KeyError, IndexError, TypeError, ValueError, FileNotFoundError) as exc:
            wrong.append(f"{quote.where}: {name} {quote.path} leads nowhere ({exc})")
            continue
        if not agrees(quote, value):
            wrong.append(f"{quote.where}: quotes {quote.figure}, {name} has {value!r} at {quote.path}")
    assert not wrong, "\n".join(wrong)


def test_every_marked_table_is_in_the_committed_results_md() -> None:
    """Each table marked ``claim-table`` has every row (header included) in that section of docs/results.md."""
    tables = claim_tables()
    assert tables
    missing = []
    for where, title, rows in tables:
        assert rows, f"{where}: no table after the marker"
        known = results_md_section(title)
        missing += [f"{where}: not in results.md, {title}: {row}" for row in rows if row not in known]
    assert not missing, "\n".join(missing)


def test_no_unmarked_figure_in_the_quoting_sections() -> None:
    """In every doc of :data:`QUOTING`, outside marked tables and generated blocks, each figure shaped like a
    run's (N ms, N s, N N s, N mm, N %, Nx) is marked as a claim or an input."""
    unmarked = []
    for path in QUOTING:
        name = path.relative_to(ROOT).as_posix()
        lines = [item for item in lines_of(path) if not heading_level(item[1])]
        quoted_tables = set()
        inside = False
        for k, (number, line) in enumerate(lines):
            block = BLOCK.match(line.strip())
            if block is not None:
                inside = not block["end"]
            if block is not None or inside:
                quoted_tables.add(number)  # a generated block: its figures are claims, the rest --check's
            if TABLE.match(line.strip()):
                rows = len(table_rows([text for _, text in lines], k + 1))
                tail = [n for n, text in lines[k + 1 :] if text.startswith("|")][:rows]
                quoted_tables.update(tail)
        for number, line in lines:
            if number in quoted_tables or TABLE.match(line.strip()):
                continue
            text = prose(line)
            comments = [c.span() for c in re.finditer(r"<!--.*?-->", text)]
            for match in SHAPE.finditer(text):
                if any(a <= match.start() < b for a, b in comments) or text[: match.start()].endswith("= "):
                    continue  # a marker's own text, or a stated time or value (t = 2.2 s, dt = 0.1 s)
                if MARK.match(text[match.end() :]) or MARK.match(text[match.end("figure") :]):
                    continue
                unmarked.append(f"{name}:{number}: {match.group(0).strip()!r} in {line.strip()[:100]!r}")
    assert not unmarked, "unmarked figures:\n" + "\n".join(unmarked)


@pytest.mark.slow  # each script in a fresh interpreter (~0.6 s); the blocks change only with a committed run
@pytest.mark.parametrize("script", GENERATORS)
def test_the_generated_blocks_are_the_committed_runs(script: str) -> None:
    """Each generated block of docs/ is what its script writes from the committed run, words and rows included
    (the script's ``--check``, which exits 1 naming the block otherwise)."""
    done = subprocess.run(
        [sys.executable, str(ROOT / script), "--check"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr


def test_generated_blocks_stand_where_a_generator_checks_them() -> None:
    """Generated blocks stand only in the docs whose script checks them (a block elsewhere would go unchecked;
    each script refuses a block name it does not write)."""
    checked = {"docs/benchmarks.md", "docs/robot.md"}
    found = {
        f"{doc.relative_to(ROOT)}:{number}"
        for doc in DOCS
        if str(doc.relative_to(ROOT)) not in checked
        for number, line in lines_of(doc)
        if BLOCK.match(line.strip())
    }
    assert not found, f"generated blocks no script checks: {sorted(found)}"


def test_marker_reading_against_hand_made_cases() -> None:
    """The marker reading on known cases: rounding as quoted, e notation, scale, tolerance, selectors."""
    data = {"a": {"0.355": 1.25, "list": [{"k": "x, y (z)", "v": 0.0012345}]}, "n": [1, 2, 3]}
    assert resolve(data, "a[0.355]") == 1.25
    assert resolve(data, "a.list[k=x, y (z)].v") == 0.0012345
    assert resolve({"l": [{"a": 1, "b": True}, {"a": 1, "b": False}]}, "l[a=1&b=False]") == {"a": 1, "b": False}
    assert resolve(data, "n#") == 3 and resolve(data, "n[1]") == 2
    quote = Quote("here", "1.2", "p", 1.0, None)
    assert agrees(quote, 1.2049) and not agrees(quote, 1.25001)
    assert agrees(Quote("here", "1.23e-03", "p", 1.0, None), 0.0012345)
    assert agrees(Quote("here", "1.2", "p", 1e3, None), 0.0012) and not agrees(quote, True)
    assert agrees(Quote("here", "20", "p", 1.0, 20.0), 23.0) and not agrees(Quote("here", "20", "p", 1.0, 10.0), 23.0)
    marker = CLAIM.search("1.5<!-- claim: bench:headline.rows[K=45].ms *1e3 ~20% -->")
    assert marker is not None and SOURCES[marker["source"]] == BENCH_JSON
    assert (marker["path"], marker["scale"], marker["tolerance"]) == ("headline.rows[K=45].ms", "1e3", "20")
    plain = CLAIM.search("1.5<!-- claim: numbers.x -->")
    assert plain is not None and plain["source"] is None and plain["path"] == "numbers.x"


@given(st.lists(st.floats(min_value=0.0, max_value=1.0, allow_nan=False), min_size=1, max_size=200))
def test_the_percentile_never_exceeds_the_largest(values: list[float]) -> None:
    """The studies' p99 (numpy's linear interpolation) lies between the median and the largest value, as
    ``np.percentile`` computes it; an exclusive quantile would extrapolate past the largest of 45 periods."""
    median, p99, largest = median_p99_max(values)
    assert median <= p99 + 1e-15 and p99 <= largest
    assert p99 == pytest.approx(float(np.percentile(values, 99)))
    assert largest == max(values)


TIMING = re.compile(r"seconds|(^|_)ms$")  # keys of wall and processor times, which no second run repeats
UNMAPPED = ("push_map", "push_map_resolution", "push_map_cells")  # the push map's, which the fresh run leaves out
TIMING_CLAIMS = ("S3-time", "MPC-solve-time")
IDENTITY = ("label", "dt", "scenario", "method", "warm_start", "limits")  # what names an item of a list of runs


def differences(fresh: Any, committed: Any, where: str) -> Iterator[str]:
    """Where ``fresh`` and ``committed`` differ, ignoring times; a list of runs is compared item by item for
    the items ``fresh`` has (a shorter run measures fewer control periods)."""
    if isinstance(fresh, dict) and isinstance(committed, dict):
        for key, value in fresh.items():
            if TIMING.search(str(key)) or key in UNMAPPED:
                continue
            if key not in committed:
                yield f"{where}.{key}: not in docs/results.json"
            else:
                yield from differences(value, committed[key], f"{where}.{key}")
    elif isinstance(fresh, list) and isinstance(committed, list):
        if fresh and all(isinstance(item, dict) and "scenario" in item for item in fresh + committed):
            named = {tuple(item.get(k) for k in IDENTITY): item for item in committed}
            for item in fresh:
                name = tuple(item.get(k) for k in IDENTITY)
                if name not in named:
                    yield f"{where}[{name}]: not in docs/results.json"
                else:
                    yield from differences(item, named[name], f"{where}[{name}]")
        elif len(fresh) != len(committed):
            yield f"{where}: {len(fresh)} items, docs/results.json has {len(committed)}"
        else:
            for k, (a, b) in enumerate(zip(fresh, committed, strict=True)):
                yield from differences(a, b, f"{where}[{k}]")
    elif isinstance(fresh, float) and isinstance(committed, int | float) and not isinstance(committed, bool):
        if not math.isclose(fresh, committed, rel_tol=1e-6, abs_tol=1e-9):
            yield f"{where}: fresh {fresh!r}, docs/results.json {committed!r}"
    elif fresh != committed:
        yield f"{where}: fresh {fresh!r}, docs/results.json {committed!r}"


@pytest.mark.slow
def test_the_committed_run_is_current(tmp_path: Path) -> None:
    """A fresh run of reproduce's deterministic sections (the paper's, the contact regions, the closed loops at
    0.1 s, the whole-body execution, the grasp table) gives every number of docs/results.json but the times and
    the push map's (a minute more to run): the same runs, verdicts, subproblems and residuals."""
    path = reproduce(
        tmp_path / "run",
        repeats=1,
        push_map=None,
        control_periods=(0.1,),
        optimality=None,
        stairs=None,
    )
    fresh = json.loads((path.parent / "results.json").read_text(encoding="utf-8"))
    kept = committed(RESULTS_JSON)
    found = list(differences(fresh["runs"], kept["runs"], "runs"))
    found += differences(fresh["numbers"], kept["numbers"], "numbers")
    holds = {c["key"]: c["holds"] for c in kept["claims"]}
    found += [
        f"claim {c['key']}: holds {c['holds']}, docs/results.json {holds.get(c['key'])}"
        for c in fresh["claims"]
        if not c["key"].startswith(TIMING_CLAIMS) and holds.get(c["key"]) != c["holds"]
    ]
    assert not found, "docs/results.json is not current:\n" + "\n".join(found)
