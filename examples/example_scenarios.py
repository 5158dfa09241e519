"""Every scenario of examples/scenarios/ solved with the method its file names.

Each file starts with a ``# method: NAME`` comment line, which ``baloco solve FILE`` reads as its default method
(``--method`` overrides it); the four files without ``com.final_position`` name fppsca, which plans towards the
reference instead. Prints one line per file and which were done. Run: python examples/example_scenarios.py
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import baloco

FOLDER = Path(__file__).parent / "scenarios"


def named_method(path: Path) -> str:
    """The method of a file's leading ``# method: NAME`` line."""
    match = re.match(r"#\s*method:\s*([\w-]+)", path.read_text(encoding="utf-8"))
    if match is None:
        raise SystemExit(f"{path}: expected a first line '# method: NAME'")
    return match.group(1)


def main() -> int:
    not_done = []
    for path in sorted(FOLDER.glob("*.yaml")):
        method = named_method(path)
        trajectory = baloco.solve(baloco.load_scenario(path), method=method)
        assert trajectory.task is not None
        print(f"{path.name:22s} {method:7s} {trajectory.status.value:12s} done {trajectory.task.done}")
        for reason in trajectory.task.reasons:
            print(f"    {reason}")
        if not trajectory.task.done:
            not_done.append(path.name)
    print("not done: " + (", ".join(not_done) if not_done else "none"))
    return 3 if not_done else 0


if __name__ == "__main__":
    sys.exit(main())
