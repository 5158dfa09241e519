"""Write the stairs-romeo re-fit variants measured for issue 25 (none executable: the built-in is), for fit_robot.py.

    python benchmarks/stairs_romeo_variants.py OUT_DIR
    PYTHONPATH=src python benchmarks/fit_robot.py OUT_DIR/stairs-step-to-h0.05.yaml

Each variant climbs two solid stairs step-to (both feet on each stair, so no swing is longer than a tread), with
the soles as 0.08 x 0.05 m rectangles ahead of the ankles (`contact_frames` offset), the CoM reference over the
stance foot in single support and at the rear stair's height in the double supports across stairs, and the
right hand on a side rail during one swing. The treads hold the whole 0.283 m foot but its heel, which
overhangs the stair's nose. docs/robot.md ("stairs-romeo") gives what each measured and what binds.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import yaml

TOE = 0.197  # [m] Romeo's toe ahead of the ankle (l_sole), so a foot on the floor ends this far ahead
MASS = 40.52937


@dataclass(frozen=True)
class Variant:
    """One re-fit: stair rise and tread, the sole's offset ahead of the ankle, timing, CoM height, hand."""

    rise: float = 0.05
    tread: float = 0.21  # [m] also the feet's spacing across a stair
    riser: float = 0.203  # [m] x of stair 1's riser (the floor foot's toe at 0.197)
    offset: float = 0.04  # [m] sole centre ahead of the ankle
    height: float = 0.67  # [m] CoM reference above the stance stair in single support
    double: float = 0.8  # [s] double support on one stair
    cross: float = 1.0  # [s] double support across two stairs
    single: float = 1.5  # [s] single support
    reach: float | None = 0.70  # [m] each foot's `reach`
    hand_step: int | None = 0  # which swing (0-3) the right hand is on the rail; None: no hand
    hand: tuple[float, float, float] = (0.08, -0.28, 0.68)
    max_force: float | None = None
    sole: tuple[float, float] = (0.08, 0.05)  # [m] the sole rectangle's length and width
    lean: float | None = None  # [rad] robot.trunk_lean, the IK trunk's forward lean; None: upright


def scenario(v: Variant) -> dict[str, Any]:
    """The scenario mapping of a variant."""
    feet = {"left_foot": [v.offset, 0.1, 0.0], "right_foot": [v.offset, -0.1, 0.0]}
    starts = {"left_foot": 0.0, "right_foot": 0.0}
    phases: dict[str, list[dict[str, Any]]] = {"left_foot": [], "right_foot": []}
    waypoints = [(0.0, [v.offset, 0.0, v.height])]
    swings: list[tuple[float, float]] = []
    t = v.double
    for k in range(4):
        foot, other = ("left_foot", "right_foot") if k % 2 == 0 else ("right_foot", "left_foot")
        stair = k // 2 + 1
        phases[foot].append({"start": starts[foot], "end": round(t, 3), "position": feet[foot]})
        x, _, z = feet[other]
        waypoints.append((t, [x, 0.0, feet[foot][2] + v.height]))
        waypoints.append((t + v.single / 2, [x, 0.0, z + v.height]))
        waypoints.append((t + v.single, [x, 0.0, z + v.height]))
        swings.append((t, t + v.single))
        t += v.single
        feet[foot] = [round(stair * v.tread + v.offset, 4), feet[foot][1], round(stair * v.rise, 4)]
        starts[foot] = round(t, 3)
        t += v.double if abs(feet[foot][0] - x) < 1e-9 else v.cross
    for foot in phases:
        phases[foot].append({"start": starts[foot], "position": feet[foot]})
    end = round(starts["right_foot"] + v.double, 3)
    top = [2 * v.tread + v.offset, 0.0, 2 * v.rise + v.height]
    waypoints.append((end, top))
    sole: dict[str, Any] = {"shape": {"rectangle": list(v.sole)}, "friction": 0.8}
    if v.reach is not None:
        sole["reach"] = v.reach
    contacts: list[dict[str, Any]] = [{"name": n, **sole, "phases": phases[n]} for n in ("left_foot", "right_foot")]
    terrain: list[dict[str, Any]] = [
        {"box": {"center": [0.3, 0.0, -0.05], "size": [1.6, 1.2, 0.1]}},
        {"box": {"center": [v.riser + v.tread / 2, 0.0, v.rise / 2], "size": [v.tread, 1.0, v.rise]}},
        {"box": {"center": [v.riser + v.tread + 0.3, 0.0, v.rise], "size": [0.6, 1.0, 2 * v.rise]}},
    ]
    if v.hand_step is not None:
        start, stop = swings[v.hand_step]
        hand: dict[str, Any] = {"name": "right_hand", "shape": {"point": True}, "normal": [0.0, 1.0, 0.0]}
        phase = {"start": round(start, 3), "end": round(stop, 3), "position": list(v.hand)}
        hand |= {"friction": 0.8, "phases": [phase]}
        if v.max_force is not None:
            hand["max_force"] = v.max_force
        contacts.append(hand)
        x, y, z = v.hand
        terrain.append({"cylinder": {"from": [-0.3, y - 0.02, z], "to": [1.05, y - 0.02, z], "radius": 0.02}})
    frames = {n: {"frame": f"{n[0]}_sole", "offset": [v.offset, 0.0, 0.0]} for n in ("left_foot", "right_foot")}
    robot: dict[str, Any] = {"model": "romeo", "mass": MASS, "contact_frames": frames}
    if v.lean is not None:
        robot["trunk_lean"] = v.lean
    return {
        "name": "stairs-romeo",
        "description": f"stairs-romeo re-fit variant {asdict(v)}",
        "robot": robot,
        "timing": {"dt": 0.1, "duration": end},
        "com": {"initial_position": [v.offset, 0.0, v.height], "final_position": top, "max_acceleration": 5.0},
        "reference": {"waypoints": [{"t": round(s, 3), "position": [round(c, 4) for c in p]} for s, p in waypoints]},
        "contacts": contacts,
        "terrain": terrain,
    }


VARIANTS = {  # the measured ones (docs/robot.md, "stairs-romeo")
    "stairs-step-to-h0.05": Variant(),
    "stairs-step-to-h0.05-no-hand": replace(Variant(), hand_step=None),
    "stairs-step-to-h0.03-no-hand": replace(Variant(), rise=0.03, hand_step=None),
    "stairs-step-to-tread0.30-h0.08": Variant(rise=0.08, tread=0.3, riser=0.205, offset=0.0, reach=None),
    "stairs-step-to-h0.04-lean0.14": Variant(
        rise=0.04, riser=0.2, offset=0.03, single=2.0, hand_step=None, sole=(0.08, 0.06), lean=0.14
    ),
    "stairs-step-to-h0.05-lean0.14": Variant(
        rise=0.05, riser=0.2, offset=0.03, single=2.0, hand_step=None, sole=(0.08, 0.06), lean=0.14
    ),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name, variant in VARIANTS.items():
        path = args.out / f"{name}.yaml"
        path.write_text(yaml.safe_dump(scenario(variant), sort_keys=False))
        print(path)


if __name__ == "__main__":
    main()
