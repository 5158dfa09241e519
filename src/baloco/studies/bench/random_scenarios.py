"""Seeded random scenarios for the optimality study: walks, stairs, hand contacts, and some infeasible by construction.

Every scenario is drawn from one ``numpy.random.Generator`` (:data:`SEED` by default) and written in the
scenario format, so the same seed gives the same files. Samples are dt = 0.1 s over at most 4 s (K <= 40), small
enough for twenty IPOPT starts per scenario. The kinds:

- ``walk``: 1-3 steps on flat ground or stairs (each step up 0-15 cm), random step length (0.1-0.6 m), width,
  timings (swing 0.3-0.9 s, double support 0.1-0.7 s), CoM height, friction (0.2-1) and acceleration bound
  (2-8 m/s^2); with probability 0.3 a hand on a side wall during one single support.
- ``shift``: double support only, the CoM moving between two points above the support polygon (J1 = 0 is
  attainable when the moves are slow).

Three kinds are infeasible by construction, each for a stated reason (:attr:`RandomScenario.infeasible_for` names
the problems that have no balanced solution):

- ``wall``: the only contact is one hand on a vertical wall (friction mu <= 0.6, max_acceleration <= 5 m/s^2).
  Each force is within mu of the wall's normal n, so holding the weight up, |M (g - a)_z| >= M (|g| - a_max),
  needs a push along n of at least M (|g| - a_max) / mu, i.e. |a . n| >= (|g| - a_max) / mu > a_max: no balanced
  motion, for problem (8) and problem (13) alike.
- ``slippery``: flat double support with friction mu <= 0.002 and the CoM asked to move D horizontally. Every
  force is within mu of vertical, so |a_horizontal| <= mu (|g| + a_max), and from rest the CoM covers at most
  mu (|g| + a_max) dt^2 K (K + 1) / 2 in K samples: D is chosen twice that. Infeasible for problem (8), whose final
  position is fixed; problem (13) only tracks it, and standing still is feasible.
- ``overstretched``: double support with the feet 2 r + 0.1 m apart and a reach r: no point is within r of
  both feet (triangle inequality), for either problem.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...model import Scenario, parse_scenario

SEED = 20151015  # ISRR 2015
COUNT = 50
DT = 0.1  # [s]
MAX_DURATION = 4.0  # [s]
MASS = 36.66  # [kg] Romeo
FOOT = [0.283, 0.1045]  # [m] the built-ins' sole
GRAVITY = 9.81  # [m/s^2]
INFEASIBLE_EVERY = 5  # one scenario in five is of an infeasible kind
BOTH = ("aqp", "fppsca")
INFEASIBLE = ("slippery", "overstretched", "wall")


@dataclass(frozen=True)
class RandomScenario:
    """One random scenario as a scenario-format mapping.

    Attributes:
        kind: ``walk``, ``shift``, ``slippery``, ``overstretched`` or ``wall``.
        mapping: The scenario in the scenario format.
        infeasible_for: Methods whose problem has no balanced solution, by construction.
        reason: Why, in words (empty when feasible or unknown).
    """

    kind: str
    mapping: dict[str, Any]
    infeasible_for: tuple[str, ...] = ()
    reason: str = ""

    @property
    def name(self) -> str:
        """The scenario's name, e.g. ``random-07-walk``."""
        return str(self.mapping["name"])

    def scenario(self) -> Scenario:
        """The parsed scenario (the same reader as a file)."""
        return parse_scenario(self.mapping, source=f"<{self.name}>")


@dataclass
class _Draw:
    """The shared drawing state of one generator."""

    rng: np.random.Generator
    phases: dict[str, list[dict[str, Any]]] = field(default_factory=dict)

    def uniform(self, low: float, high: float, digits: int = 3) -> float:
        return round(float(self.rng.uniform(low, high)), digits)

    def ticks(self, low: float, high: float) -> float:
        """A duration [s] between ``low`` and ``high``, a whole number of samples."""
        return round(DT * int(self.rng.integers(round(low / DT), round(high / DT) + 1)), 10)


def _foot(name: str, friction: float, phases: list[dict[str, Any]], reach: float | None = None) -> dict[str, Any]:
    out: dict[str, Any] = {"name": name, "shape": {"rectangle": FOOT}, "friction": friction, "phases": phases}
    if reach is not None:
        out["reach"] = reach
    return out


def _phase(start: float, position: list[float], end: float | None = None) -> dict[str, Any]:
    out: dict[str, Any] = {"start": round(start, 10), "position": [round(v, 4) for v in position]}
    if end is not None:
        out["end"] = round(end, 10)
    return out


def _mapping(
    name: str, duration: float, start: list[float], end: list[float], a_max: float, contacts: list[dict[str, Any]]
) -> dict[str, Any]:
    return {
        "name": name,
        "description": "random scenario of the optimality study (baloco.model.random_scenarios)",
        "robot": {"mass": MASS},
        "timing": {"dt": DT, "duration": round(duration, 10)},
        "com": {
            "initial_position": [round(v, 4) for v in start],
            "final_position": [round(v, 4) for v in end],
            "max_acceleration": a_max,
        },
        "contacts": contacts,
    }


def _walk(draw: _Draw, name: str) -> dict[str, Any]:
    """1-3 steps, possibly up stairs, possibly with a hand on a side wall during one single support."""
    width, length = draw.uniform(0.16, 0.3), draw.uniform(0.1, 0.6)
    rise = draw.uniform(0.05, 0.15) if draw.rng.random() < 0.3 else 0.0
    height, friction, a_max = draw.uniform(0.55, 0.75), draw.uniform(0.2, 1.0, 2), draw.uniform(2.0, 8.0, 1)
    feet = {"left_foot": [0.0, width / 2, 0.0], "right_foot": [0.0, -width / 2, 0.0]}
    phases: dict[str, list[dict[str, Any]]] = {n: [] for n in feet}
    since = dict.fromkeys(feet, 0.0)
    swing = "left_foot" if draw.rng.random() < 0.5 else "right_foot"
    t = draw.ticks(0.3, 0.7)
    steps = int(draw.rng.integers(1, 4))
    hand_step = int(draw.rng.integers(0, steps)) if draw.rng.random() < 0.3 else -1
    hand: dict[str, Any] | None = None
    for step in range(steps):
        if t + 0.9 + 0.7 + 0.3 > MAX_DURATION:  # the longest swing and double support, and the final stand
            break
        stance = "right_foot" if swing == "left_foot" else "left_foot"
        phases[swing].append(_phase(since[swing], feet[swing], t))
        swing_time = draw.ticks(0.3, 0.9)
        if step == hand_step:
            side = 1.0 if swing == "left_foot" else -1.0
            wall = [
                feet[stance][0] + length / 2,
                side * draw.uniform(0.4, 0.5),
                feet[stance][2] + draw.uniform(0.6, 0.9),
            ]
            hand = {
                "name": "hand",
                "shape": {"point": True},
                "normal": [0.0, -side, 0.0],
                "friction": draw.uniform(0.5, 0.9, 2),
                "phases": [_phase(t, wall, t + swing_time)],
            }
        feet[swing] = [feet[stance][0] + length, feet[swing][1], feet[stance][2] + rise]
        since[swing] = t + swing_time
        t += swing_time + draw.ticks(0.1, 0.7)
        swing = stance
    duration = min(MAX_DURATION, t + draw.ticks(0.3, 0.6))
    for foot_name, position in feet.items():
        phases[foot_name].append(_phase(since[foot_name], position))
    mid = [0.5 * (feet["left_foot"][k] + feet["right_foot"][k]) for k in range(3)]
    start = [draw.uniform(-0.02, 0.02), draw.uniform(-0.02, 0.02), height]
    end = [mid[0], mid[1], mid[2] + height]
    contacts = [_foot(n, friction, phases[n]) for n in feet]
    if hand is not None:
        contacts.append(hand)
    return _mapping(name, duration, start, end, a_max, contacts)


def _shift(draw: _Draw, name: str) -> dict[str, Any]:
    """Double support only; the CoM moves between two points above the support polygon."""
    width, offset = draw.uniform(0.16, 0.3), draw.uniform(0.0, 0.3)
    height, friction, a_max = draw.uniform(0.55, 0.75), draw.uniform(0.4, 1.0, 2), draw.uniform(4.0, 8.0, 1)
    left, right = [0.0, width / 2, 0.0], [offset, -width / 2, 0.0]
    duration = draw.ticks(2.0, MAX_DURATION)
    start = [draw.uniform(0.0, offset), draw.uniform(-width / 2, width / 2), height]
    end = [draw.uniform(0.0, offset), draw.uniform(-width / 2, width / 2), height]
    contacts = [_foot("left_foot", friction, [_phase(0.0, left)]), _foot("right_foot", friction, [_phase(0.0, right)])]
    return _mapping(name, duration, start, end, a_max, contacts)


def slippery_reach(mu: float, a_max: float, samples: int) -> float:
    """The farthest the CoM can move horizontally from rest in ``samples`` samples with friction ``mu`` [m]."""
    return mu * (GRAVITY + a_max) * DT**2 * samples * (samples + 1) / 2


def _slippery(draw: _Draw, name: str) -> tuple[dict[str, Any], str]:
    mu, a_max, height = draw.uniform(0.0005, 0.002, 4), draw.uniform(4.0, 8.0, 1), draw.uniform(0.55, 0.75)
    duration = draw.ticks(2.0, 3.0)
    distance = 2 * slippery_reach(mu, a_max, round(duration / DT))
    contacts = [
        _foot("left_foot", mu, [_phase(0.0, [0.0, 0.1, 0.0])]),
        _foot("right_foot", mu, [_phase(0.0, [distance, -0.1, 0.0])]),
    ]
    reason = f"friction {mu:g} moves the CoM at most {distance / 2:.3g} m in {duration:g} s; asked {distance:.3g} m"
    return _mapping(name, duration, [0.0, 0.0, height], [distance, 0.0, height], a_max, contacts), reason


def _wall(draw: _Draw, name: str) -> tuple[dict[str, Any], str]:
    mu, a_max, height = draw.uniform(0.2, 0.6, 2), draw.uniform(4.0, 5.0, 1), draw.uniform(0.55, 0.75)
    duration = draw.ticks(2.0, 3.0)
    side = 1.0 if draw.rng.random() < 0.5 else -1.0
    hand = {
        "name": "hand",
        "shape": {"rectangle": [0.1, 0.1]},
        "normal": [0.0, -side, 0.0],
        "friction": mu,
        "phases": [_phase(0.0, [0.0, side * 0.4, height])],
    }
    start = [0.0, 0.0, height]
    end = [draw.uniform(-0.1, 0.1), 0.0, height]
    reason = f"a wall alone with friction {mu:g}: holding the weight needs |a| >= {(GRAVITY - a_max) / mu:.3g} m/s^2"
    return _mapping(name, duration, start, end, a_max, [hand]), reason


def _overstretched(draw: _Draw, name: str) -> tuple[dict[str, Any], str]:
    reach, friction, a_max = draw.uniform(0.6, 0.8), draw.uniform(0.4, 1.0, 2), draw.uniform(4.0, 8.0, 1)
    apart = 2 * reach + 0.1
    duration = draw.ticks(2.0, 3.0)
    contacts = [
        _foot("left_foot", friction, [_phase(0.0, [0.0, 0.1, 0.0])], reach),
        _foot("right_foot", friction, [_phase(0.0, [apart, -0.1, 0.0])], reach),
    ]
    start, end = [0.0, 0.0, reach / 2], [apart, 0.0, reach / 2]
    reason = f"feet {apart:.3g} m apart with reach {reach:g} m: no CoM within reach of both"
    return _mapping(name, duration, start, end, a_max, contacts), reason


def random_scenarios(count: int = COUNT, seed: int = SEED) -> list[RandomScenario]:
    """``count`` random scenarios drawn from ``seed``; scenario i is infeasible by construction when i % 5 == 4."""
    draw = _Draw(np.random.default_rng(seed))
    out: list[RandomScenario] = []
    for index in range(count):
        if index % INFEASIBLE_EVERY == INFEASIBLE_EVERY - 1:
            kind = INFEASIBLE[(index // INFEASIBLE_EVERY) % len(INFEASIBLE)]
        else:
            kind = "walk" if draw.rng.random() < 0.75 else "shift"
        name = f"random-{index:02d}-{kind}"
        if kind == "walk":
            out.append(RandomScenario(kind, _walk(draw, name)))
        elif kind == "shift":
            out.append(RandomScenario(kind, _shift(draw, name)))
        elif kind == "wall":
            mapping, reason = _wall(draw, name)
            out.append(RandomScenario(kind, mapping, BOTH, reason))
        elif kind == "slippery":
            mapping, reason = _slippery(draw, name)
            out.append(RandomScenario(kind, mapping, ("aqp",), reason))
        else:
            mapping, reason = _overstretched(draw, name)
            out.append(RandomScenario(kind, mapping, BOTH, reason))
    return out
