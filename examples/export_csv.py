"""Reading a trajectory from C++ or ROS tooling: ``baloco export`` writes CSV and npz tables with units.

A plan of ``walk-hand`` is saved as JSON and exported with the command line, as a build script would. The CSV is
then read with nothing but a comma split (what a C++ loader does: one header row of ``name [unit]`` columns, one
row per sample, an empty cell where a sample has no value), and the npz with numpy (``numpy.load``, as a ROS node
in Python would). From the CSV alone, the contact forces and the CoM acceleration satisfy Newton's law,
sum F = M (a - g), to within the balance tolerance. Run: python examples/export_csv.py [OUT_DIR]
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

import baloco


def read_csv(path: Path) -> tuple[list[str], list[list[float]]]:
    """The header and the rows of an exported table, parsed by splitting on commas (NaN for an empty cell)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    header = lines[0].split(",")
    rows = [[float(cell) if cell else float("nan") for cell in line.split(",")] for line in lines[1:]]
    return header, rows


def main(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    scenario = baloco.load_scenario("walk-hand")
    plan = out / "walk-hand-aqp.json"
    baloco.solve(scenario).save(plan)
    for fmt in ("csv", "npz"):
        subprocess.run([sys.executable, "-m", "baloco", "export", str(plan), "--format", fmt], check=True)
    header, rows = read_csv(plan.with_suffix(".csv"))
    print(f"{plan.with_suffix('.csv').name}: {len(rows)} rows, columns {', '.join(header[:4])}, ...")
    column = {name: i for i, name in enumerate(header)}
    accel = [column[f"com_acceleration_{axis} [m/s^2]"] for axis in "xyz"]
    forces = [[column[name] for name in header if name.endswith(f"_f{axis} [N]")] for axis in "xyz"]
    gravity = np.asarray(scenario.gravity, dtype=float)
    worst = 0.0
    for row in rows:
        if np.isnan(row[accel[0]]):
            continue  # the last sample has no acceleration row
        total = np.array([sum(row[i] for i in forces[k]) for k in range(3)])
        worst = max(worst, float(np.linalg.norm(total - scenario.mass * (np.array([row[i] for i in accel]) - gravity))))
    tolerance = 1e-3 * scenario.mass * float(np.linalg.norm(gravity))
    print(f"Newton's law from the CSV: worst |sum F - M (a - g)| = {worst:.3g} N (tolerance {tolerance:.3g} N)")
    data = np.load(plan.with_suffix(".npz"))
    same = bool(np.allclose(data["table"], np.array(rows), equal_nan=True))
    print(f"npz arrays: {', '.join(sorted(data.files))}; the same table as the CSV: {same}")
    return 0 if worst <= tolerance and same else 3


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")))
