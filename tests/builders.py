"""Scenario builders of the tests.

The builders write scenarios in the scenario format (``docs/formats.md``) and
parse them, so every test scenario goes through the same reader as a file:
:func:`scenario_data` gives the mapping, :func:`make_scenario` the parsed scenario,
:func:`foot`, :func:`point_contact` and :func:`phase_data` its contacts.
Test modules import them with ``from builders import ...``.
"""

from __future__ import annotations

import copy
import dataclasses
import errno
import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest

from baloco.model import Scenario, load_scenario, parse_scenario

QUICK = False
"""Whether this run is the quick loop, ``pytest -m "not slow"`` (tests/conftest.py sets it before collection)."""


def examples(n: int) -> int:
    """A property's ``max_examples``: ``n`` in the whole suite, a fifth of it (at least 5) in the quick loop."""
    return max(5, n // 5) if QUICK else n


MASS = 36.66  # [kg] Romeo, the paper's robot
FOOT = {"rectangle": [0.283, 0.1045]}  # [m] Romeo's sole, length x width


def phase_data(start: float, position: Sequence[float], end: float | None = None, **extra: Any) -> dict[str, Any]:
    """One phase mapping; ``end`` omitted when ``None`` (the horizon's end)."""
    out: dict[str, Any] = {"start": start, "position": [float(v) for v in position], **extra}
    if end is not None:
        out["end"] = end
    return out


def foot(
    name: str,
    position: Sequence[float] | None = None,
    friction: float | None = 0.8,
    phases: list[dict[str, Any]] | None = None,
    shape: dict[str, Any] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """A rectangular contact (Romeo's sole unless ``shape``), down from 0 at ``position`` unless ``phases``."""
    out: dict[str, Any] = {"name": name, "shape": shape or FOOT, **extra}
    if friction is not None:
        out["friction"] = friction
    out["phases"] = phases if phases is not None else [phase_data(0.0, position or (0.0, 0.0, 0.0))]
    return out


def point_contact(
    name: str,
    position: Sequence[float] | None = None,
    normal: Sequence[float] | None = None,
    friction: float | None = None,
    phases: list[dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """A single-point contact (a hand), made from 0 at ``position`` unless ``phases``."""
    out: dict[str, Any] = {"name": name, "shape": {"point": True}}
    if normal is not None:
        out["normal"] = [float(v) for v in normal]
    if friction is not None:
        out["friction"] = friction
    out["phases"] = phases if phases is not None else [phase_data(0.0, position or (0.0, 0.0, 0.0))]
    return out


def scenario_data(
    contacts: list[dict[str, Any]],
    *,
    mass: float = MASS,
    dt: float = 0.1,
    duration: float = 1.0,
    initial_position: Sequence[float] = (0.0, 0.0, 0.6),
    final_position: Sequence[float] | None = None,
    max_acceleration: float = 5.0,
    reference: list[tuple[float, Sequence[float]]] | None = None,
    name: str | None = None,
    **com: Any,
) -> dict[str, Any]:
    """A scenario mapping; ``reference`` as ``(t, position)`` waypoints, ``com`` any further ``com`` keys."""
    data: dict[str, Any] = {}
    if name is not None:
        data["name"] = name
    data["robot"] = {"mass": mass}
    data["timing"] = {"dt": dt, "duration": duration}
    block: dict[str, Any] = {"initial_position": [float(v) for v in initial_position]}
    if final_position is not None:
        block["final_position"] = [float(v) for v in final_position]
    block["max_acceleration"] = max_acceleration
    data["com"] = {**block, **com}
    if reference is not None:
        data["reference"] = {"waypoints": [{"t": t, "position": [float(v) for v in p]} for t, p in reference]}
    data["contacts"] = contacts
    return data


_READ: dict[str, Scenario] = {}  # the built-in scenarios read so far, by name


def builtin(name: str) -> Scenario:
    """The built-in scenario ``name``, equal to ``load_scenario(name)``: a new :class:`Scenario` of its own (its
    views and every cache keyed by it computed afresh) over the values of one reading per session, for tests
    where the scenario is the input, not the reader under test (the file reading is most of a load;
    tests/conftest.py checks at the end that no test changed the values in place)."""
    if name not in _READ:
        _READ[name] = load_scenario(name)
    return dataclasses.replace(_READ[name])


def builtins_read() -> dict[str, Scenario]:
    """The built-in scenarios :func:`builtin` has read, by name."""
    return dict(_READ)


def make_scenario(contacts: list[dict[str, Any]], source: str = "test", **options: Any) -> Scenario:
    """The parsed :func:`scenario_data` scenario."""
    return parse_scenario(scenario_data(contacts, **options), source=source)


def one_phase_scenario(start: float, end: float | None, dt: float = 0.1, duration: float = 1.0) -> Scenario:
    """One point contact active over the single phase [start, end) (no end: to the horizon's end)."""
    return make_scenario(
        [point_contact("foot", phases=[phase_data(start, (0.0, 0.0, 0.0), end)])],
        mass=1.0,
        dt=dt,
        duration=duration,
        initial_position=(0.0, 0.0, 1.0),
        max_acceleration=10.0,  # [m/s^2] at least |g|: the phase leaves flight samples
    )


SHORT: dict[str, Any] = scenario_data(  # a 1.6 s step of the left foot, for closed-loop runs
    [
        foot("left_foot", phases=[phase_data(0.0, (0.14, 0.1, 0.0), end=0.5), phase_data(1.0, (0.4, 0.1, 0.0))]),
        foot("right_foot", (0.14, -0.1, 0.0)),
    ],
    name="short-step",
    duration=1.6,
    initial_position=(0.14, 0.0, 0.6),
    final_position=(0.27, 0.0, 0.6),
)


SWAP_FEET = {"left_foot": "right_foot", "right_foot": "left_foot"}


def tamperings(data: dict[str, Any], row: int = 12) -> dict[str, tuple[dict[str, Any], str]]:
    """Tampered copies of a trajectory file's mapping ``data`` (a two-footed plan with ``contact_forces``),
    each with the key a bad-input error names (``"mass"``) or a words of the reason it is not done with.

    ``row`` is a single-support acceleration row of the plan (the walk's t = 1.2 s).
    """
    forces = data["contact_forces"]
    out: dict[str, tuple[dict[str, Any], str]] = {}

    def edit(name: str, expected: str, **keys: Any) -> None:
        out[name] = ({**copy.deepcopy(data), **keys}, expected)

    edit(
        "forces scaled 1.1",
        "valid force distribution",
        contact_forces={k: [[1.1 * f for f in r] for r in v] for k, v in forces.items()},
    )
    edit(
        "forces swapped between the feet",
        "valid force distribution",
        contact_forces={SWAP_FEET.get(k, k): v for k, v in forces.items()},
    )
    zeroed = copy.deepcopy(forces)
    for rows in zeroed.values():
        rows[row] = [0.0, 0.0, 0.0]
    edit("a row of forces zeroed", "valid force distribution", contact_forces=zeroed)
    moved = [[[p[0] + 0.05, p[1], p[2]] for p in r] for r in data["contact_points"]]
    edit("points moved 5 cm", "contact_points depart", contact_points=moved)
    one = copy.deepcopy(data["contact_points"])
    one[row] = [[p[0], p[1] + 0.3, p[2]] for p in one[row]]
    edit("one row moved 30 cm", "contact_points depart", contact_points=one)
    emptied = {key: [[] if i == row else r for i, r in enumerate(data[key])] for key in ("contact_points", "alpha")}
    names = [[] if i == row else r for i, r in enumerate(data["contact_names"])]
    edit("a row emptied", f"contact_names[{row}]", contact_names=names, **emptied)
    swapped = [[SWAP_FEET.get(n, n) for n in r] for r in data["contact_names"]]
    edit("names swapped", "contact_names[", contact_names=swapped)
    edit("negative multipliers", "alpha leaves its bounds", alpha=[[-a for a in r] for r in data["alpha"]])
    edit("mass doubled", "mass", mass=2 * data["mass"])
    edit("Moon gravity", "gravity", gravity=[0.0, 0.0, -1.62])
    out["contact_forces removed"] = ({k: v for k, v in data.items() if k != "contact_forces"}, "no contact_forces")
    return out


BAD_INPUT_TAMPERINGS = ("a row emptied", "names swapped", "mass doubled", "Moon gravity")
"""The tamperings of :func:`tamperings` that no plan of the scenario could be (bad input, exit 2)."""


def no_space(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make every file sync fail as on a full disk (``ENOSPC``: a delayed-allocation file system reports it
    when the data reaches the disk), so that a write in progress fails after some of its bytes went out."""

    def full(_descriptor: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)


def romeo_unseen_walk() -> dict[str, Any]:
    """A Romeo-sized walk not from baloco's files: two 0.15 m steps, elsewhere on the floor, turned by 0.3 rad."""
    yaw = 0.3
    forward = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    origin = np.array([1.0, -0.5, 0.0])

    def at(x: float, y: float, z: float = 0.0) -> list[float]:
        return [float(v) for v in origin + x * forward + y * left + np.array([0.0, 0.0, z])]

    foot = {"shape": {"rectangle": [0.25, 0.1]}, "friction": 0.7}
    return {
        "name": "unseen-walk",
        "robot": {"model": "romeo"},
        "timing": {"dt": 0.1, "duration": 3.4},
        "com": {"initial_position": at(0.0, 0.0, 0.65), "final_position": at(0.15, 0.0, 0.65), "max_acceleration": 4},
        "contacts": [
            {
                "name": "left_foot",
                **foot,
                "phases": [
                    {"start": 0.0, "end": 0.5, "position": at(0.0, 0.1), "yaw": yaw},
                    {"start": 1.2, "position": at(0.15, 0.1), "yaw": yaw},
                ],
            },
            {
                "name": "right_foot",
                **foot,
                "phases": [
                    {"start": 0.0, "end": 1.7, "position": at(0.0, -0.1), "yaw": yaw},
                    {"start": 2.4, "position": at(0.15, -0.1), "yaw": yaw},
                ],
            },
        ],
    }


FITTED_ROBOTS = {  # what a fitted walk takes from its robot: URDF mass [kg], ankles' y [m], sole, contact frames
    "romeo": {
        "mass": 40.52937,
        "y": 0.1,
        "sole": [0.08, 0.05],
        "contact_frames": {
            "left_foot": {"frame": "l_sole", "offset": [0.0, 0.0, 0.0]},
            "right_foot": {"frame": "r_sole", "offset": [0.0, 0.0, 0.0]},
        },
    },
    "talos": {"mass": 90.272192, "y": 0.085, "sole": [0.2, 0.12]},
}


def fitted_walk(robot: str, half_step: float, single: float, double: float, height: float) -> dict[str, Any]:
    """A three-step walk fitted to ``robot`` (``romeo`` or ``talos``, as its built-in walk: its mass, ankles and
    soles), not among baloco's files: the left foot ``half_step`` [m] ahead, the right one twice that, the left
    one joining it; each step ``single`` [s] of single support, ``double`` [s] of double support between them,
    the CoM at ``height`` [m] (times rounded to the 0.1 s grid)."""
    spec = FITTED_ROBOTS[robot]
    y, step = float(spec["y"]), round(half_step, 3)
    ticks = [0.8 if robot == "romeo" else 0.6]
    for gap in (single, double, single, double, single, ticks[0]):
        ticks.append(round(ticks[-1] + gap, 1))
    lift_left, down_left, lift_right, down_right, lift_last, down_last, end = ticks

    def sole(name: str, phases: list[dict[str, Any]]) -> dict[str, Any]:
        return {"name": name, "shape": {"rectangle": spec["sole"]}, "friction": 0.8, "phases": phases}

    start, goal = [0.0, 0.0, height], [2 * step, 0.0, height]
    robot_key: dict[str, Any] = {"model": robot, "mass": spec["mass"]}
    if "contact_frames" in spec:
        robot_key["contact_frames"] = spec["contact_frames"]
    return {
        "name": f"fitted-walk-{robot}",
        "robot": robot_key,
        "timing": {"dt": 0.1, "duration": end},
        "com": {"initial_position": start, "final_position": goal, "max_acceleration": 5.0},
        "reference": {"waypoints": [{"t": 0.0, "position": start}, {"t": end, "position": goal}]},
        "contacts": [
            sole(
                "left_foot",
                [
                    phase_data(0.0, (0.0, y, 0.0), lift_left),
                    phase_data(down_left, (step, y, 0.0), lift_last),
                    phase_data(down_last, (2 * step, y, 0.0)),
                ],
            ),
            sole(
                "right_foot", [phase_data(0.0, (0.0, -y, 0.0), lift_right), phase_data(down_right, (2 * step, -y, 0.0))]
            ),
        ],
    }


def romeo_standing(robot: Any, duration: float) -> Scenario:
    """A scenario with the robot's feet where its reference posture puts them and its CoM still above them
    (``robot``: a loaded :class:`baloco.robot.RobotModel`; needs pinocchio)."""
    import pinocchio as pin

    data = robot.model.createData()
    com = pin.centerOfMass(robot.model, data, robot.reference)
    pin.updateFramePlacements(robot.model, data)
    feet = []
    for name in ("left_foot", "right_foot"):
        centre, rotation = robot.frame(name).placement(data)
        yaw = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
        feet.append(foot(name, phases=[phase_data(0.0, (centre[0], centre[1], 0.0), yaw=yaw)]))
    return make_scenario(feet, mass=robot.mass, duration=duration, initial_position=com, final_position=com)
