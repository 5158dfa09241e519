"""Generated blocks of the docs: text between ``<!-- generated: NAME -->`` and ``<!-- end generated: NAME -->``
that a script writes from a committed run (docs/results.json, docs/bench.json), every figure in it marked as a
claim (``figure<!-- claim: PATH -->``, tests/studies/test_claims.py), so that the claims test checks the figures
and ``--check`` the words around them (survived, met, the rows themselves).

Used by benchmarks/robot_tables.py (docs/robot.md) and benchmarks/bench_tables.py (docs/benchmarks.md).
"""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
BEGIN = re.compile(r"^<!-- generated: (?P<name>[\w.-]+) -->$")

Block = Callable[[dict[str, Any], list[str]], list[str]]  # (the run, the block's current lines) -> its new lines


class MissingDataError(Exception):
    """The committed run has no data for a block (a section it was run without)."""


def claim(value: float | int, path: str, digits: int = 2, scale: float = 1.0, source: str = "") -> str:
    """``value`` (times ``scale``) written with ``digits`` decimals and marked as the claim of ``path``
    (``source`` ``"bench:"`` for docs/bench.json)."""
    factor = f" *{scale:g}" if scale != 1.0 else ""
    figure = str(int(value)) if isinstance(value, int) and scale == 1.0 else f"{float(value) * scale:.{digits}f}"
    return f"{figure}<!-- claim: {source}{path}{factor} -->"


def read_run(path: Path) -> dict[str, Any]:
    """The committed run at ``path``, or exit 2 naming the file when it is missing or not JSON."""
    try:
        data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        print(f"{path}: cannot read the committed run ({exc})", file=sys.stderr)
        sys.exit(2)
    return data


def regenerate(text: str, blocks: Mapping[str, Block], data: dict[str, Any], where: str) -> tuple[str, list[str]]:
    """``text`` with each generated block of a name in ``blocks`` rewritten from ``data``; also the notes of
    blocks left as they were (no data for them in the run)."""
    lines = text.split("\n")
    out: list[str] = []
    notes: list[str] = []
    k = 0
    while k < len(lines):
        match = BEGIN.match(lines[k])
        out.append(lines[k])
        k += 1
        if match is None:
            continue
        name = match["name"]
        if name not in blocks:
            notes.append(f"{where}: block {name} is not one this script writes ({', '.join(blocks)})")
            continue
        end = f"<!-- end generated: {name} -->"
        try:
            stop = lines.index(end, k)
        except ValueError:
            raise SystemExit(f"{where}: block {name} has no {end!r}") from None
        current = lines[k:stop]
        try:
            new = ["", *blocks[name](data, [line for line in current if line.strip()]), ""]
        except MissingDataError as exc:
            notes.append(f"{where}: block {name} left as it was: {exc}")
            new = current
        out += [*new, end]
        k = stop + 1
    return "\n".join(out), notes


def main(doc: Path, source: Path, blocks: Mapping[str, Block], argv: list[str]) -> int:
    """Rewrite ``doc``'s generated blocks from ``source`` (``--results PATH`` reads another run); with
    ``--check`` write nothing and exit 1 when a block is not what ``source`` gives."""
    check = "--check" in argv
    if "--results" in argv:
        source = Path(argv[argv.index("--results") + 1])
    where = str(doc.relative_to(ROOT))
    text = doc.read_text(encoding="utf-8")
    new, notes = regenerate(text, blocks, read_run(source), where)
    for note in notes:
        print(note, file=sys.stderr)
    if check:
        if new != text or notes:
            print(f"{where}: generated blocks are not those of {source.name}: run python {argv[0]}", file=sys.stderr)
            return 1
        return 0
    if new != text:
        doc.write_text(new, encoding="utf-8")
        print(f"{where}: generated blocks rewritten from {source}")
    return 0
