"""Rewrite the figures and tables that README and docs/ quote from the committed run after a fresh one.

Run after copying a fresh ``baloco reproduce`` run's results.json and results.md into docs/ (docs/studies.md,
"The main job"), or a fresh ``baloco bench`` run's bench.json: every figure marked ``<!-- claim: PATH -->`` is
rewritten from docs/results.json (``bench:PATH``: from docs/bench.json), rounded as it was quoted, and every row
of a table marked ``<!-- claim-table: TITLE -->`` that docs/results.md no longer has is replaced by the row of
that section sharing the most leading cells with it. First it rewrites the generated blocks of docs/benchmarks.md
(benchmarks/bench_tables.py, from docs/bench.json) and docs/robot.md (benchmarks/robot_tables.py, from
docs/results.json), leaving a block as it is, with a note, when its run lacks the data. Prose around the figures
is not touched: read the diff (``git diff docs README.md``) before committing, and let tests/studies/test_claims.py
name what is left.
Run: PYTHONPATH=src python benchmarks/refresh_claims.py
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "studies"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_tables  # noqa: E402  (the generated blocks, written before their figures are refreshed)
import robot_tables  # noqa: E402
from doc_blocks import read_run, regenerate  # noqa: E402
from test_claims import (  # noqa: E402  (the claims test's own reading of markers, not a second one)
    CLAIM,
    DOCS,
    QUOTED,
    RESULTS_MD,
    SOURCES,
    TABLE,
    committed,
    normalised,
    prose,
    resolve,
    rounded_as,
    section,
)


def refreshed_line(line: str) -> str:
    """``line`` with the figure before each claim marker rewritten from its committed run."""
    pieces, start = [], 0
    masked = prose(line)
    for match in CLAIM.finditer(masked):
        before = QUOTED.search(masked[: match.start()].rstrip())
        if before is None:
            continue
        try:
            value = resolve(committed(SOURCES[match["source"] or ""]), match["path"])
        except (KeyError, IndexError, TypeError, ValueError, FileNotFoundError):
            continue
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue
        scale = float(match["scale"]) if match["scale"] else 1.0
        if match["tolerance"]:
            tolerance = float(match["tolerance"]) / 100 * abs(value * scale)
            if abs(float(before["figure"]) - value * scale) <= tolerance:
                continue
        figure = rounded_as(before["figure"], float(value) * scale)
        pieces += [line[start : before.start("figure")], figure]
        start = before.end("figure")
    return "".join(pieces) + line[start:]


def results_rows(title: str) -> list[str]:
    """The table rows of docs/results.md's section ``title``, as written."""
    lines = list(enumerate(RESULTS_MD.read_text(encoding="utf-8").splitlines(), start=1))
    return [line for _, line in section(lines, title) if line.startswith("|")]


def closest(row: str, candidates: list[str]) -> str | None:
    """The candidate sharing the most leading cells with ``row`` (at least one), if only one does."""
    cells = normalised(row).split("|")
    best, score = [], 0
    for candidate in candidates:
        other = normalised(candidate).split("|")
        shared = next((k for k, (a, b) in enumerate(zip(cells, other, strict=False)) if a != b), len(cells))
        if shared > score:
            best, score = [candidate], shared
        elif shared == score and shared:
            best.append(candidate)
    return best[0] if score > 1 and len(best) == 1 else None


def refresh(doc: Path) -> int:
    """Rewrite ``doc``'s quoted figures and table rows; returns how many lines changed."""
    lines = doc.read_text(encoding="utf-8").splitlines(keepends=True)
    changed, fenced, title = 0, False, None
    for k, line in enumerate(lines):
        if line.startswith("```"):
            fenced = not fenced
        if fenced:
            continue
        marker = TABLE.match(line.strip())
        if marker:
            title = marker["title"]
            continue
        if title is not None and line.startswith("|"):
            rows = results_rows(title)
            if normalised(line) not in {normalised(r) for r in rows}:
                found = closest(line, rows)
                if found is not None:
                    lines[k], changed = found + "\n", changed + 1
            continue
        if title is not None and line.strip():
            title = None
        new = refreshed_line(line)
        if new != line:
            lines[k], changed = new, changed + 1
    doc.write_text("".join(lines), encoding="utf-8")
    return changed


def refresh_blocks() -> None:
    """Rewrite the generated blocks of docs/benchmarks.md and docs/robot.md from their committed runs."""
    for module, source in ((bench_tables, bench_tables.BENCH), (robot_tables, robot_tables.RESULTS)):
        if not source.exists():
            print(f"{source.relative_to(ROOT)} missing: the blocks of {module.DOC.name} left as they are")
            continue
        where = str(module.DOC.relative_to(ROOT))
        text = module.DOC.read_text(encoding="utf-8")
        new, notes = regenerate(text, module.BLOCKS, read_run(source), where)
        for note in notes:
            print(note)
        if new != text:
            module.DOC.write_text(new, encoding="utf-8")
            print(f"{where}: generated blocks rewritten from {source.relative_to(ROOT)}")


def main() -> int:
    refresh_blocks()
    for doc in DOCS:
        if doc != RESULTS_MD:
            count = refresh(doc)
            if count:
                print(f"{doc.relative_to(ROOT)}: {count} lines rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
