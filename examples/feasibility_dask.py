"""A feasibility study on Dask (small): which CoM heights of ``stairs`` each grid cell plans, on 2 workers.

The study varies one key of the scenario (the reference's height above the stairs) over 4 values; each cell
is planned and judged independently and written to a CSV table as it arrives (``--resume`` continues an
interrupted study). With the ``studies`` extra the cells run on a local Dask cluster of 2 worker processes
(the same command takes ``--scheduler tcp://HOST:PORT`` for a cluster); without it, in this process.
Run: python examples/feasibility_dask.py [OUT_DIR]
"""

from __future__ import annotations

import csv
import importlib.util
import sys
from pathlib import Path

from baloco.cli import main as baloco


def main(out: Path) -> int:
    workers = "2" if importlib.util.find_spec("distributed") is not None else "1"
    vary = "reference.height=0.55:0.7:4"  # a foothold moved off the stairs' terrain would be an invalid cell
    code = baloco(["feasibility", "stairs", "--vary", vary, "--workers", workers, "--quiet", "--out", str(out)])
    with (out / "feasibility.csv").open(encoding="utf-8") as table:
        rows = list(csv.DictReader(table))
    for row in rows:
        print(f"  {row['cell']:45s} {row['status']:12s} on {row['worker']}")
    print(f"{len(rows)} cells on {workers} worker(s), table {out / 'feasibility.csv'}")
    return code


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output/feasibility")))
