"""A push map (small): the largest push that closed-loop MPC survives, with the hand on the wall and without.

One push time (mid single support, t = 2.25 s), one direction (left, towards the wall), a coarse bisection
(8 N s) up to 30 N s: four cells (closed loop and the open-loop plan replayed, with the hand and without), run in
this process. The full map (``baloco push-sweep walk-hand``) has 2 times x 3
directions at 2 N s, on every core. Writes push-map-walk-hand.{csv,md,json,png}.
Run: python examples/push_map.py [OUT_DIR]
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

from baloco.cli import main as baloco


def main(out: Path) -> int:
    code = baloco(
        [
            "push-sweep", "walk-hand", "--method", "aqp", "--time", "single=2.25", "--direction", "left",
            "--upper", "30", "--resolution", "8", "--workers", "1", "--quiet", "--out", str(out),
        ]
    )  # fmt: skip
    with (out / "push-map-walk-hand.csv").open(encoding="utf-8") as table:
        rows = list(csv.DictReader(table))
    for row in rows:
        print({key: row[key] for key in row if key in ("scenario", "method", "direction", "survived")})
    print(f"map written to {out / 'push-map-walk-hand.md'} ({len(rows)} cells)")
    return code


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output/push-map")))
